//! What can go wrong on a serial link, in words a plotter operator can act on.

use std::path::PathBuf;

/// A link failure. Every variant that ends a running job is reported with
/// the journal written and the command to resume (see [`super::Stopped`]).
#[derive(Debug, thiserror::Error)]
pub enum LinkError {
    /// The port could not be opened or configured.
    #[error("cannot open {port}: {message}")]
    Open {
        /// The port path.
        port: String,
        /// Why.
        message: String,
    },
    /// A read or write on the port failed: the cable, adapter or device went
    /// away.
    #[error("lost the connection to the device ({0})")]
    Disconnected(String),
    /// The device did not answer in time.
    #[error("the device stopped answering: no reply for {seconds:.1} s while {waiting}")]
    Timeout {
        /// How long the link waited.
        seconds: f64,
        /// What it was waiting for.
        waiting: String,
    },
    /// The device answers but makes no room for more bytes (its buffer
    /// reports too little free, XOFF held, no ACK) for longer than the
    /// timeout, and reports no pause that would explain it.
    #[error("the device took no more bytes for {seconds:.1} s: waiting for {waiting}")]
    Stalled {
        /// How long the link waited.
        seconds: f64,
        /// What it was waiting for.
        waiting: String,
    },
    /// The device reported an error.
    #[error("the device reported {code}: {meaning}")]
    Device {
        /// The code as the device gave it (`error:22`, `HP-GL error 3`).
        code: String,
        /// What it means.
        meaning: String,
    },
    /// The device reset itself (a start-up banner mid-job): its position is
    /// lost.
    #[error("the device reset itself mid-job (it printed {banner:?}); its position is lost")]
    Reset {
        /// The banner line.
        banner: String,
    },
    /// The device is locked (Grbl alarm) and unlocking was not allowed.
    #[error("the device is in alarm state ({state}); check it, then run again with --unlock")]
    Locked {
        /// The state line.
        state: String,
    },
    /// A reply that makes no sense here.
    #[error("unexpected reply from the device: {0:?}")]
    Garbage(String),
    /// The user interrupted the job.
    #[error("interrupted by the user{}", if *.immediate { " (stopped at once)" } else { "" })]
    Cancelled {
        /// Whether the stop was immediate (second Ctrl-C).
        immediate: bool,
    },
    /// The journal could not be read, written or does not fit the job.
    #[error("journal {}: {message}", path.display())]
    Journal {
        /// The journal file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// The job cannot be sent with these settings.
    #[error("{0}")]
    Config(String),
}

impl LinkError {
    /// Whether the job may be resumed after this error (the device may
    /// need attention first).
    pub fn resumable(&self) -> bool {
        !matches!(self, LinkError::Open { .. } | LinkError::Config(_))
    }
}

/// A port I/O error: timeouts stay timeouts, everything else is a
/// disconnect.
pub(crate) fn io_error(e: std::io::Error) -> LinkError {
    LinkError::Disconnected(e.to_string())
}
