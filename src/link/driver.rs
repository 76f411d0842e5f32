//! What every protocol driver does for the sender loop.

use super::error::LinkError;
use super::stream::CancelToken;
use super::transport::Io;

/// How long [`Driver::poll`] waits for replies.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Wait {
    /// Wait a little (the port's timeout) for a reply to come.
    ForReply,
    /// Take only what has already arrived.
    ArrivedOnly,
}

/// A protocol driver: flow control, sync points, replies.
pub trait Driver {
    /// Configure the device (handshake, line numbers) and check it answers.
    fn start(&mut self, io: &mut Io) -> Result<(), LinkError>;
    /// Send one command's bytes, waiting as flow control requires.
    fn send(&mut self, io: &mut Io, bytes: &[u8]) -> Result<(), LinkError>;
    /// Send a sync point: its tag is reported by [`Driver::poll`] once the
    /// device has executed everything before it.
    fn sync(&mut self, io: &mut Io, tag: usize) -> Result<(), LinkError>;
    /// A sync point the sender offers before a command: `tag` is what it
    /// would confirm (the start of the stroke the command is in), `boundary`
    /// whether the command starts a stroke. The driver sends it when it
    /// helps and cannot hold the line up, and returns whether it did. By
    /// default every stroke boundary gets one; an HP-GL plotter answers one
    /// request at a time and, while a sync's answer is due, the link learns
    /// no room, so in query and ENQ/ACK modes its driver leaves a boundary
    /// out rather than wait for that answer. One left out costs nothing:
    /// the next one confirms the rest.
    fn offer_sync(&mut self, io: &mut Io, tag: usize, boundary: bool) -> Result<bool, LinkError> {
        if boundary {
            self.sync(io, tag)?;
        }
        Ok(boundary)
    }
    /// Read and handle replies; append the tags of confirmed sync points.
    /// `wait` says whether to wait a little for a reply to come.
    fn poll(&mut self, io: &mut Io, done: &mut Vec<usize>, wait: Wait) -> Result<(), LinkError>;
    /// Sync points sent and not yet confirmed.
    fn pending(&self) -> usize;
    /// What the operator should be told since the last call (the device
    /// holding the job up, and going on again).
    fn take_notes(&mut self) -> Vec<String> {
        Vec::new()
    }
    /// After the last sync point: wait until the device is idle.
    fn finish(&mut self, io: &mut Io) -> Result<(), LinkError>;
    /// Stop at once: discard what the device holds, then send `pen_up`.
    fn abort(&mut self, io: &mut Io, pen_up: &[u8]);
}

/// Fail with `Cancelled { immediate: true }` after a second interrupt.
pub(crate) fn check_immediate(cancel: &CancelToken) -> Result<(), LinkError> {
    if cancel.immediate() {
        Err(LinkError::Cancelled { immediate: true })
    } else {
        Ok(())
    }
}

/// Read the device's replies — waiting for some, or only what has already
/// arrived — unless an immediate stop has been asked for.
pub(crate) fn read_replies(io: &mut Io, cancel: &CancelToken, wait: Wait) -> Result<(), LinkError> {
    check_immediate(cancel)?;
    match wait {
        Wait::ForReply => io.fill()?,
        Wait::ArrivedOnly => io.fill_ready()?,
    };
    Ok(())
}
