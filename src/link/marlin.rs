//! Marlin streaming: `N<line> <command>*<checksum>`, several lines in
//! flight within the receive buffer.
//!
//! Marlin answers `ok` when a line has been taken off its command queue,
//! so every line not yet acknowledged is in its receive buffer or its
//! command queue: keeping the unacknowledged bytes under the receive
//! buffer's size can never overflow it (the same counting Grbl senders
//! use), and the device always has the next lines at hand.
//!
//! A corrupted line brings `Error:checksum mismatch…` / `Error:Line Number
//! is not Last Line Number+1…`; Marlin then empties its receive buffer and
//! asks `Resend: N`, followed by an `ok` that acknowledges nothing. Lines
//! that were still on the wire are refused the same way, each with its
//! own `Resend: N`. So the host waits until the line has been quiet for a
//! moment (every refusal in), then sends line N and those after it again
//! (go-back-N). `busy: processing` keeps a long command from timing out.
//! `M110 N0` sets the line number at start; `M400` is the sync point (its
//! `ok` comes once the planner is empty).
//!
//! Getting in step: every connection starts with an empty line (it ends
//! any line an earlier connection left half-sent), `M110 N0` and `M115`,
//! whose `FIRMWARE_NAME:` answer no other line has: every `ok` before it
//! is an earlier line's, and counting starts after the `ok` that follows
//! it. Many boards reset as the port opens and print their boot banner
//! (`start`, the version, `echo:` lines) first, losing what was sent while
//! the bootloader ran: a banner before the first line of the job is
//! acknowledged is such a boot, so the link waits until the board has been
//! quiet for a moment and gets in step again (the job's lines sent so far,
//! lost, are sent again). A banner later is a reset mid-job.

use std::collections::VecDeque;
use std::time::{Duration, Instant};

use super::driver::{Driver, Wait, read_replies};
use super::error::LinkError;
use super::stream::CancelToken;
use super::transport::Io;

use crate::protocol::marlin::{FIRMWARE_NAME, IN_STEP, is_transmission_error};
pub use crate::protocol::marlin::{SYNC, frame};

/// How long a booting board must be quiet before the link gets in step
/// (less when the timeout is shorter).
const BOOT_QUIET: Duration = Duration::from_millis(300);

/// Whether `line` is part of Marlin's boot banner (`MarlinCore.cpp`
/// `setup()`: `start`, then `Marlin <version>`, in older versions
/// `echo:Marlin <version>`).
fn is_banner(line: &str) -> bool {
    line == "start" || line.starts_with("Marlin ") || line.starts_with("echo:Marlin ")
}

/// A Marlin driver.
#[derive(Debug)]
pub struct Marlin {
    next_n: u64,
    /// Frames sent and not yet acknowledged (line number, frame, tag).
    inflight: VecDeque<(u64, Vec<u8>, Option<usize>)>,
    /// Bytes of `inflight`.
    inflight_bytes: usize,
    /// Most unacknowledged bytes: the receive buffer less one.
    window: usize,
    /// A resend asked for (line number) and when the last request came.
    resend: Option<(u64, Instant)>,
    /// How long the line must be quiet before resending.
    settle: Duration,
    skip_ok: usize,
    syncs: usize,
    cancel: CancelToken,
    done: Vec<usize>,
    kicked: bool,
    /// A line of this job has been acknowledged: a banner now is a reset.
    acked: bool,
    /// The board is booting (its banner came before any line was
    /// acknowledged): wait until it is quiet, then get in step.
    booting: bool,
    /// Getting in step: every answer until [`IN_STEP`]'s is an earlier
    /// line's.
    flushing: bool,
    /// `FIRMWARE_NAME:` came: the next `ok` is [`IN_STEP`]'s.
    version_seen: bool,
    /// Once in step, send the frames held again (a boot lost them).
    replay: bool,
}

/// How long to wait for every refusal of a bad line to come in: a full
/// window crossing the line twice, and then some.
fn settle(window: usize, baud: u32) -> Duration {
    Duration::from_secs_f64(2.0 * window as f64 * 10.0 / f64::from(baud.max(1)))
        + Duration::from_millis(20)
}

impl Marlin {
    /// A driver for a receive buffer of `rx_size` bytes at `baud`.
    pub fn new(rx_size: usize, baud: u32, cancel: CancelToken) -> Self {
        let window = rx_size.saturating_sub(1).max(1);
        Marlin {
            next_n: 1,
            inflight: VecDeque::new(),
            inflight_bytes: 0,
            window,
            resend: None,
            settle: settle(window, baud),
            skip_ok: 0,
            syncs: 0,
            cancel,
            done: Vec::new(),
            kicked: false,
            acked: false,
            booting: false,
            flushing: false,
            version_seen: false,
            replay: false,
        }
    }

    /// Get in step: end a half-sent line, set the line number, ask for the
    /// firmware's name.
    fn get_in_step(&mut self, io: &mut Io) -> Result<(), LinkError> {
        self.flushing = true;
        self.version_seen = false;
        self.skip_ok = 0;
        self.resend = None;
        io.expect_reply();
        io.write_all(b"\nM110 N0\n")?;
        io.write_all(IN_STEP)
    }

    /// An answer while getting in step.
    fn handle_flushing(&mut self, io: &mut Io, line: &str) -> Result<(), LinkError> {
        if line.starts_with(FIRMWARE_NAME) {
            self.version_seen = true;
        } else if (line == "ok" || line.starts_with("ok ")) && self.version_seen {
            self.flushing = false;
            self.version_seen = false;
            if std::mem::take(&mut self.replay) {
                let frames: Vec<Vec<u8>> = self.inflight.iter().map(|f| f.1.clone()).collect();
                for f in frames {
                    io.write_all(&f)?;
                }
                io.expect_reply();
            }
        } else if let Some(e) = line.strip_prefix("Error:")
            && !is_transmission_error(e)
        {
            return Err(LinkError::Device {
                code: "Error".into(),
                meaning: e.trim().to_string(),
            });
        } else {
            // An earlier line's answer, its refusal or a resend request.
            log::debug!("marlin: getting in step: {line}");
        }
        Ok(())
    }

    fn handle(&mut self, io: &mut Io, line: &str) -> Result<(), LinkError> {
        if is_banner(line) {
            if self.acked {
                return Err(LinkError::Reset {
                    banner: line.to_string(),
                });
            }
            // A boot as the port opened: what was sent is lost.
            log::debug!("marlin: booting: {line}");
            self.booting = true;
            return Ok(());
        }
        if self.booting {
            log::debug!("marlin: booting: {line}");
            return Ok(());
        }
        if self.flushing {
            return self.handle_flushing(io, line);
        }
        if line == "ok" || line.starts_with("ok ") {
            if self.skip_ok > 0 {
                self.skip_ok -= 1;
                return Ok(());
            }
            let Some((n, f, tag)) = self.inflight.pop_front() else {
                return Err(LinkError::Garbage(format!(
                    "{line} with no line outstanding"
                )));
            };
            self.acked |= n > 0;
            self.inflight_bytes -= f.len();
            if let Some(t) = tag {
                self.syncs -= 1;
                self.done.push(t);
            }
        } else if let Some(rest) = line
            .strip_prefix("Resend:")
            .or_else(|| line.strip_prefix("rs "))
        {
            let n: u64 = rest
                .trim()
                .parse()
                .map_err(|_| LinkError::Garbage(line.to_string()))?;
            // The ok that follows acknowledges the request, not a line.
            self.skip_ok += 1;
            if !self.inflight.iter().any(|f| f.0 == n) {
                return Err(LinkError::Device {
                    code: format!("Resend: {n}"),
                    meaning: "Marlin asked for a line the host no longer holds".into(),
                });
            }
            // Lines still on the wire will be refused too: resend once the
            // line is quiet.
            self.resend = Some((n, Instant::now()));
            io.expect_reply();
        } else if let Some(e) = line.strip_prefix("Error:") {
            if !is_transmission_error(e) {
                return Err(LinkError::Device {
                    code: "Error".into(),
                    meaning: e.trim().to_string(),
                });
            }
        } else if line.starts_with("busy:")
            || line.starts_with("echo:")
            || line.starts_with("//")
            || line.starts_with("Cap:")
            || line.starts_with(FIRMWARE_NAME)
        {
            log::debug!("marlin: {line}");
        } else if line.starts_with("T:") || line.starts_with(" T:") || line.starts_with("X:") {
            // Temperature or position reports.
        } else {
            return Err(LinkError::Garbage(line.to_string()));
        }
        Ok(())
    }

    fn poll_once(&mut self, io: &mut Io) -> Result<(), LinkError> {
        self.poll_with(io, Wait::ForReply)
    }

    fn poll_with(&mut self, io: &mut Io, wait: Wait) -> Result<(), LinkError> {
        read_replies(io, &self.cancel, wait)?;
        while let Some(line) = io.next_line() {
            self.kicked = false;
            self.handle(io, &line)?;
        }
        if self.booting && io.quiet_for() >= BOOT_QUIET.min(io.timeout / 3) {
            // The banner is over: the board reads lines now.
            self.booting = false;
            self.replay = !self.inflight.is_empty();
            self.get_in_step(io)?;
        }
        if self.booting {
            return Ok(());
        }
        if let Some((n, at)) = self.resend
            && at.elapsed() >= self.settle
            && io.last_heard.elapsed() >= self.settle
        {
            self.resend = None;
            let frames: Vec<Vec<u8>> = self
                .inflight
                .iter()
                .skip_while(|f| f.0 != n)
                .map(|f| f.1.clone())
                .collect();
            for f in frames {
                io.write_all(&f)?;
            }
            io.expect_reply();
        }
        if self.flushing {
            io.check_silence("the answer to M115 from Marlin")?;
        } else if !self.inflight.is_empty() {
            // A newline lost to line noise leaves Marlin waiting for the end
            // of the line: one newline completes it, and Marlin asks for the
            // line again (checksum mismatch, resend).
            if !self.kicked && io.last_heard.elapsed() > io.timeout / 4 {
                self.kicked = true;
                io.write_all(b"\n")?;
            }
            io.check_silence("an 'ok' from Marlin")?;
        }
        Ok(())
    }

    fn send_tagged(
        &mut self,
        io: &mut Io,
        cmd: &[u8],
        tag: Option<usize>,
    ) -> Result<(), LinkError> {
        let n = self.next_n;
        let f = frame(n, cmd);
        while self.booting
            || self.flushing
            || !self.inflight.is_empty()
                && (self.resend.is_some() || self.inflight_bytes + f.len() > self.window)
        {
            self.poll_once(io)?;
        }
        self.next_n += 1;
        if self.inflight.is_empty() {
            io.expect_reply();
        }
        io.write_all(&f)?;
        self.inflight_bytes += f.len();
        self.inflight.push_back((n, f, tag));
        Ok(())
    }
}

impl Driver for Marlin {
    fn start(&mut self, io: &mut Io) -> Result<(), LinkError> {
        if let Some(baud) = io.baud() {
            self.settle = settle(self.window, baud);
        }
        // Unnumbered, so they are accepted whatever line Marlin expects.
        self.get_in_step(io)?;
        while self.flushing || self.booting {
            self.poll_once(io)?;
        }
        self.next_n = 1;
        Ok(())
    }

    fn send(&mut self, io: &mut Io, bytes: &[u8]) -> Result<(), LinkError> {
        self.send_tagged(io, bytes, None)
    }

    fn sync(&mut self, io: &mut Io, tag: usize) -> Result<(), LinkError> {
        self.send_tagged(io, SYNC, Some(tag))?;
        self.syncs += 1;
        Ok(())
    }

    fn poll(&mut self, io: &mut Io, done: &mut Vec<usize>, wait: Wait) -> Result<(), LinkError> {
        let r = self.poll_with(io, wait);
        done.append(&mut self.done);
        r
    }

    fn pending(&self) -> usize {
        self.syncs
    }

    fn finish(&mut self, io: &mut Io) -> Result<(), LinkError> {
        while !self.inflight.is_empty() {
            self.poll_once(io)?;
        }
        Ok(())
    }

    fn abort(&mut self, io: &mut Io, pen_up: &[u8]) {
        // Quick stop (discard the planner), then lift the pen: only into
        // room the receive buffer has, since a stalled Marlin reads
        // nothing and bytes beyond its buffer would be lost half-way.
        let mut bytes = b"M410\n".to_vec();
        for line in pen_up.split_inclusive(|&b| b == b'\n') {
            if !line.starts_with(b"M400") {
                bytes.extend_from_slice(line);
            }
        }
        let until = Instant::now() + io.timeout.min(Duration::from_secs(1));
        while self.inflight_bytes + bytes.len() > self.window && Instant::now() < until {
            if self.poll_with(io, Wait::ForReply).is_err() {
                break;
            }
        }
        if self.inflight_bytes + bytes.len() <= self.window {
            let _ = io.write_all(&bytes);
            let _ = io.drain();
        } else {
            log::warn!(
                "marlin: no room in the receive buffer to stop; the device keeps what it holds"
            );
        }
    }
}
