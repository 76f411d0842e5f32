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
