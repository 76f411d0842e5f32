//! Grbl 1.1 streaming: character counting against the receive buffer.
//!
//! Grbl answers every line with `ok` or `error:N` once it has parsed it
//! (queued in the planner, not drawn). The host keeps the byte lengths of
//! the lines not yet answered and never lets their sum exceed the receive
//! buffer less one byte. Real-time `?` (status) is picked off by the serial
//! interrupt and not counted. A sync point is `G4 P0`: Grbl answers a dwell
//! only after the planner has emptied. A start-up banner mid-job means the
//! controller reset (its position is lost); `ALARM:N` locks it until `$X`,
//! which the link sends only when the user allows it.

use std::collections::VecDeque;
use std::time::{Duration, Instant};

use super::driver::{Driver, Wait, read_replies};
use super::error::LinkError;
use super::stream::CancelToken;
use super::transport::Io;

/// The sync point (see [`crate::protocol::grbl::LINK_SYNC`]).
pub use crate::protocol::grbl::LINK_SYNC as SYNC;
use crate::protocol::grbl::{FEED_HOLD, SOFT_RESET, STATUS};
pub use crate::protocol::grbl::{alarm_meaning, error_meaning};

/// A Grbl driver.
#[derive(Debug)]
pub struct Grbl {
    rx_size: usize,
    inflight: VecDeque<(usize, Option<usize>)>,
    inflight_bytes: usize,
    syncs: usize,
    state: Option<String>,
    unlock: bool,
    cancel: CancelToken,
    pending_done: Vec<usize>,
}

impl Grbl {
    /// A driver for a receive buffer of `rx_size` bytes.
    pub fn new(rx_size: usize, unlock: bool, cancel: CancelToken) -> Self {
        Grbl {
            rx_size,
            inflight: VecDeque::new(),
            inflight_bytes: 0,
            syncs: 0,
            state: None,
            unlock,
            cancel,
            pending_done: Vec::new(),
        }
    }

    fn handle(&mut self, line: &str, done: &mut Vec<usize>) -> Result<(), LinkError> {
        if line == "ok" {
            let Some((len, tag)) = self.inflight.pop_front() else {
                return Err(LinkError::Garbage(format!(
                    "{line} with no line outstanding"
                )));
            };
            self.inflight_bytes -= len;
            if let Some(t) = tag {
                self.syncs -= 1;
                done.push(t);
            }
        } else if let Some(n) = line.strip_prefix("error:") {
            let n: u32 = n.trim().parse().unwrap_or(0);
            return Err(LinkError::Device {
                code: format!("error:{n}"),
                meaning: error_meaning(n).to_string(),
            });
        } else if let Some(n) = line.strip_prefix("ALARM:") {
            let n: u32 = n.trim().parse().unwrap_or(0);
            return Err(LinkError::Device {
                code: format!("ALARM:{n}"),
                meaning: alarm_meaning(n).to_string(),
            });
        } else if line.starts_with("Grbl ") {
            return Err(LinkError::Reset {
                banner: line.to_string(),
            });
        } else if let Some(s) = line.strip_prefix('<') {
            let state = s.split(['|', '>', ':']).next().unwrap_or("").to_string();
            self.state = Some(state);
        } else if line.starts_with('[') {
            log::info!("grbl: {line}");
        } else {
            return Err(LinkError::Garbage(line.to_string()));
        }
        Ok(())
    }

    fn poll_once(&mut self, io: &mut Io, done: &mut Vec<usize>) -> Result<(), LinkError> {
        self.poll_with(io, done, Wait::ForReply)
    }

    fn poll_with(
        &mut self,
        io: &mut Io,
        done: &mut Vec<usize>,
        wait: Wait,
    ) -> Result<(), LinkError> {
        read_replies(io, &self.cancel, wait)?;
        while let Some(line) = io.next_line() {
            self.handle(&line, done)?;
        }
        if !self.inflight.is_empty() {
            io.check_silence("an 'ok' from Grbl")?;
        }
        Ok(())
    }

    /// Ask for the status until it comes; returns the state word.
    fn status(&mut self, io: &mut Io, done: &mut Vec<usize>) -> Result<String, LinkError> {
        self.state = None;
        io.write_all(&[STATUS])?;
        io.expect_reply();
        let t0 = Instant::now();
        loop {
            self.poll_once(io, done)?;
            if let Some(s) = self.state.take() {
                return Ok(s);
            }
            if t0.elapsed() > io.timeout {
                return Err(LinkError::Timeout {
                    seconds: t0.elapsed().as_secs_f64(),
                    waiting: "a status report from Grbl".into(),
                });
            }
        }
    }
}

impl Driver for Grbl {
    fn start(&mut self, io: &mut Io) -> Result<(), LinkError> {
        let mut done = Vec::new();
        // A banner at this point is the reset caused by opening the port;
        // nothing was drawn yet, so it is not an error.
        let state = loop {
            match self.status(io, &mut done) {
                Err(LinkError::Reset { .. }) => continue,
                other => break other?,
            }
        };
        if state.starts_with("Alarm") {
            if !self.unlock {
                return Err(LinkError::Locked { state });
            }
            self.send(io, b"$X\n")?;
            while !self.inflight.is_empty() {
                self.poll_once(io, &mut done)?;
            }
        }
        Ok(())
    }

    fn send(&mut self, io: &mut Io, bytes: &[u8]) -> Result<(), LinkError> {
        let len = bytes.len();
        if len > self.rx_size - 1 {
            return Err(LinkError::Config(format!(
                "a {len}-byte line does not fit Grbl's {}-byte receive buffer",
                self.rx_size
            )));
        }
        let mut done = Vec::new();
        while self.inflight_bytes + len > self.rx_size - 1 {
            self.poll_once(io, &mut done)?;
        }
        self.pending_done.append(&mut done);
        if self.inflight.is_empty() {
            io.expect_reply();
        }
        io.write_all(bytes)?;
        self.inflight.push_back((len, None));
        self.inflight_bytes += len;
        Ok(())
    }

    fn sync(&mut self, io: &mut Io, tag: usize) -> Result<(), LinkError> {
        self.send(io, SYNC)?;
        if let Some(last) = self.inflight.back_mut() {
            last.1 = Some(tag);
        }
        self.syncs += 1;
        Ok(())
    }

    fn poll(&mut self, io: &mut Io, done: &mut Vec<usize>, wait: Wait) -> Result<(), LinkError> {
        done.append(&mut self.pending_done);
        self.poll_with(io, done, wait)
    }

    fn pending(&self) -> usize {
        self.syncs
    }

    fn finish(&mut self, io: &mut Io) -> Result<(), LinkError> {
        let mut done = Vec::new();
        while !self.inflight.is_empty() {
            self.poll_once(io, &mut done)?;
        }
        loop {
            let s = self.status(io, &mut done)?;
            if s == "Idle" {
                return Ok(());
            }
            if s.starts_with("Alarm") {
                return Err(LinkError::Locked { state: s });
            }
            std::thread::sleep(Duration::from_millis(20));
        }
    }

    fn abort(&mut self, io: &mut Io, _pen_up: &[u8]) {
        // Feed hold, then soft reset: Grbl stops the spindle (the pen servo
        // lifts) and discards its buffers. The position is lost.
        let _ = io.write_all(&[FEED_HOLD]);
        std::thread::sleep(Duration::from_millis(50));
        let _ = io.write_all(&[SOFT_RESET]);
        let _ = io.drain();
    }
}
