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
//! sent after the bad one may still be on the wire, or in the receive
//! buffer waiting for room in the planner, and are refused (or, cut by an
//! emptying, answered as stray fragments) later, each refusal emptying the
//! buffer again. So after a resend request no `ok` is counted, and nothing
//! is sent until the line has been quiet for a moment; then the link gets
//! in step again (below), which fits beside the lines still in the buffer,
//! and only once its answer comes — every line before it read, refused or
//! dropped, the buffer empty — are lines N and after sent again
//! (go-back-N). `busy: processing` keeps a long command from timing out.
//! `M400` is the sync point (its `ok` comes once the planner is empty).
//!
//! Getting in step: an empty line (it ends any line half-sent, by an
//! earlier connection or cut by noise), `M110 N<last>` at the start, and
//! `M118 E1 ovoid<k>`, whose answer `echo:ovoid<k>` (a new k each time) no
//! other line has: every `ok` before it is an earlier line's, the `ok`
//! after it is its own, and counting starts there. A refusal while getting
//! in step may have emptied the buffer of it, so then it is sent again
//! with the next k once the line is quiet. Many boards reset as the port
//! opens and print their boot banner (`start`, the version, `echo:` lines)
//! first, losing what was sent while the bootloader ran: a banner before
//! the first line of the job is acknowledged is such a boot, so the link
//! waits until the board has been quiet for a moment and gets in step
//! again (the job's lines sent so far, lost, are sent again). A banner
//! later is a reset mid-job.
//!
//! `ok N<line> P<planner> B<queue>` (ADVANCED_OK) is checked against the
//! line due. `Error:` lines: a transmission refusal is followed by a
//! resend request; a kill (`Printer halted. kill() called!`, thermal
//! faults) stops the job; any other is told to the operator, and Marlin
//! goes on. Host action commands from the printer's own buttons:
//! `//action:pause` holds the job at the next stroke boundary (the pen is
//! up there) and keeps the link alive with `M105` while it waits, without
//! a timeout as long as Marlin answers; `//action:resume` goes on;
//! `//action:cancel` stops the job as a first Ctrl-C does.

use std::collections::VecDeque;
use std::time::{Duration, Instant};

use super::driver::{Driver, Wait, read_replies};
use super::error::LinkError;
use super::stream::CancelToken;
use super::transport::Io;

use crate::protocol::marlin::{
    FIRMWARE_NAME, host_action, is_fatal_error, is_transmission_error, ok_line_number,
};
pub use crate::protocol::marlin::{SYNC, frame};

/// How long a booting board must be quiet before the link gets in step
/// (less when the timeout is shorter).
const BOOT_QUIET: Duration = Duration::from_millis(300);

/// While paused on the printer with nothing outstanding, how often the
/// link asks for the temperature to know Marlin is still there.
const KEEPALIVE: Duration = Duration::from_millis(250);

/// What it sends then (its answer is `ok T:…`).
const KEEPALIVE_CMD: &[u8] = b"M105\n";

/// Bytes of the window kept free for getting in step beside the lines
/// still in the buffer after a resend request: twice `\nM118 E1 ov<k>\n`
/// (it is sent again when noise cut the first).
const STEP_ROOM: usize = 36;

/// The token getting in step asks Marlin to echo.
const STEP_TOKEN: &str = "ov";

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
    /// A resend asked for: when the last refusal came; the link gets in
    /// step once the line has been quiet since.
    resend: Option<Instant>,
    /// How long the line must be quiet before resending.
    settle: Duration,
    syncs: usize,
    cancel: CancelToken,
    done: Vec<usize>,
    kicked: bool,
    /// A line of this job has been acknowledged: a banner now is a reset.
    acked: bool,
    /// The board is booting (its banner came before any line was
    /// acknowledged): wait until it is quiet, then get in step.
    booting: bool,
    /// Getting in step: every answer until the token's is an earlier
    /// line's.
    flushing: bool,
    /// The token last asked for (its number).
    step: u64,
    /// Its echo came: the next `ok` is its own.
    step_seen: bool,
    /// Getting in step sets the line number (at the start, after a boot).
    step_m110: bool,
    /// Once in step: the lines before this one are acknowledged (Marlin
    /// asked for it), it and those after it are sent again.
    step_from: u64,
    /// Paused on the printer (`//action:pause`).
    paused: bool,
    /// What to tell the operator.
    notes: Vec<String>,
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
        let window = rx_size.saturating_sub(1 + STEP_ROOM).max(1);
        Marlin {
            next_n: 1,
            inflight: VecDeque::new(),
            inflight_bytes: 0,
            window,
            resend: None,
            settle: settle(window, baud),
            syncs: 0,
            cancel,
            done: Vec::new(),
            kicked: false,
            acked: false,
            booting: false,
            flushing: false,
            step: 0,
            step_seen: false,
            step_m110: false,
            step_from: 1,
            paused: false,
            notes: Vec::new(),
        }
    }

    /// Get in step: end a half-sent line, set the line number at the
    /// start (`m110`), and ask for a new token.
    fn get_in_step(&mut self, io: &mut Io, m110: bool) -> Result<(), LinkError> {
        io.expect_reply();
        self.step_m110 = m110;
        self.ask_step(io)
    }

    /// Send the in-step lines with a new token (again, when noise cut the
    /// last: the silence clock goes on).
    fn ask_step(&mut self, io: &mut Io) -> Result<(), LinkError> {
        self.flushing = true;
        self.resend = None;
        self.step += 1;
        self.step_seen = false;
        let mut bytes = b"\n".to_vec();
        if self.step_m110 {
            bytes.extend_from_slice(format!("M110 N{}\n", self.step_from - 1).as_bytes());
        }
        bytes.extend_from_slice(format!("M118 E1 {STEP_TOKEN}{}\n", self.step).as_bytes());
        io.write_all(&bytes)
    }

    /// An answer while getting in step.
    fn handle_flushing(&mut self, io: &mut Io, line: &str) -> Result<(), LinkError> {
        if line
            .strip_prefix("echo:")
            .and_then(|t| t.strip_prefix(STEP_TOKEN))
            .is_some_and(|k| k.trim() == self.step.to_string())
        {
            self.step_seen = true;
        } else if (line == "ok" || line.starts_with("ok ")) && self.step_seen {
            self.in_step(io)?;
        } else if line.starts_with("Resend:") || line.starts_with("rs ") {
            // A refusal of a line before the token: it may have emptied the
            // buffer of the token's line too. Ask again once quiet.
            self.resend = Some(Instant::now());
            io.expect_reply();
        } else if let Some(e) = line.strip_prefix("Error:")
            && is_fatal_error(e)
        {
            return Err(LinkError::Device {
                code: "Error".into(),
                meaning: e.trim().to_string(),
            });
        } else if let Some(action) = host_action(line) {
            self.on_action(action);
        } else {
            // An earlier line's answer or refusal, a fragment's.
            log::debug!("marlin: getting in step: {line}");
        }
        Ok(())
    }

    /// In step: the lines before `step_from` were read (Marlin asked for
    /// it), the buffer is empty; send it and the lines after it again.
    fn in_step(&mut self, io: &mut Io) -> Result<(), LinkError> {
        self.flushing = false;
        self.step_seen = false;
        while self.inflight.front().is_some_and(|f| f.0 < self.step_from) {
            self.acknowledge();
        }
        let frames: Vec<Vec<u8>> = self.inflight.iter().map(|f| f.1.clone()).collect();
        for f in frames {
            io.write_all(&f)?;
        }
        io.expect_reply();
        Ok(())
    }

    /// The oldest line held is acknowledged.
    fn acknowledge(&mut self) -> Option<u64> {
        let (n, f, tag) = self.inflight.pop_front()?;
        self.acked |= n > 0;
        self.inflight_bytes -= f.len();
        if let Some(t) = tag {
            self.syncs -= 1;
            self.done.push(t);
        }
        Some(n)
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
            self.on_ok(line)?;
        } else if let Some(rest) = line
            .strip_prefix("Resend:")
            .or_else(|| line.strip_prefix("rs "))
        {
            let n: u64 = rest
                .trim()
                .parse()
                .map_err(|_| LinkError::Garbage(line.to_string()))?;
            self.on_resend(io, n)?;
        } else if let Some(e) = line.strip_prefix("Error:") {
            let e = e.trim();
            if is_fatal_error(e) {
                return Err(LinkError::Device {
                    code: "Error".into(),
                    meaning: e.to_string(),
                });
            }
            if !is_transmission_error(e) {
                // Marlin goes on after it (the command's ok follows).
                self.notes.push(format!("Marlin reported an error: {e}"));
            }
        } else if let Some(action) = host_action(line) {
            self.on_action(action);
        } else if let Some(what) = line.strip_prefix("echo:Unknown command") {
            self.notes.push(format!(
                "Marlin does not know a command of the job{what} — it goes on"
            ));
        } else if line.starts_with("busy:")
            || line.starts_with("echo:")
            || line.starts_with("//")
            || line.starts_with("Cap:")
            || line.starts_with(FIRMWARE_NAME)
            || line == "wait"
        {
            log::debug!("marlin: {line}");
        } else if line.starts_with("T:") || line.starts_with(" T:") || line.starts_with("X:") {
            // Temperature or position reports.
        } else {
            return Err(LinkError::Garbage(line.to_string()));
        }
        Ok(())
    }

    /// An `ok`: the oldest line held is acknowledged. With ADVANCED_OK it
    /// names the line it answers.
    fn on_ok(&mut self, line: &str) -> Result<(), LinkError> {
        let Some(due) = self.inflight.front().map(|f| f.0) else {
            return Err(LinkError::Garbage(format!(
                "{line} with no line outstanding"
            )));
        };
        if let Some(k) = ok_line_number(line)
            && k != due
        {
            return Err(LinkError::Garbage(format!(
                "{line} while line {due} was due"
            )));
        }
        self.acknowledge();
        Ok(())
    }

    /// `Resend: n` (its plain `ok` follows).
    fn on_resend(&mut self, io: &mut Io, n: u64) -> Result<(), LinkError> {
        // Marlin asks for the line after the last it took: one held, or
        // the next one to send (a stray newline or fragment was refused).
        let oldest = self.inflight.front().map_or(self.next_n, |f| f.0);
        if n < oldest || n > self.next_n {
            return Err(LinkError::Device {
                code: format!("Resend: {n}"),
                meaning: "Marlin asked for a line the host no longer holds".into(),
            });
        }
        // Lines sent after it are refused too, or dropped, but may still be
        // in the receive buffer: no ok counts until in step again.
        self.step_from = n;
        self.step_m110 = false;
        self.flushing = true;
        self.step_seen = false;
        self.resend = Some(Instant::now());
        io.expect_reply();
        Ok(())
    }

    /// A host action command from the printer's own buttons.
    fn on_action(&mut self, action: &str) {
        match action {
            "pause" | "paused" if !self.paused => {
                self.paused = true;
                self.notes.push(
                    "Marlin: paused on the printer — the stroke in progress ends, then \
                     the job waits until it is resumed there"
                        .into(),
                );
            }
            "resume" | "resumed" if self.paused => {
                self.paused = false;
                self.notes
                    .push("Marlin: resumed on the printer — the job goes on".into());
            }
            "cancel" => {
                self.paused = false;
                self.notes.push(
                    "Marlin: cancelled on the printer — the job stops at the end of the \
                     stroke in progress, as after Ctrl-C"
                        .into(),
                );
                if !self.cancel.requested() {
                    self.cancel.request();
                }
            }
            other => log::debug!("marlin: host action {other}"),
        }
    }

    /// Paused on the printer: hold, keeping the link alive with `M105`
    /// while nothing else is outstanding; fails only when Marlin stops
    /// answering.
    fn hold(&mut self, io: &mut Io) -> Result<(), LinkError> {
        while self.paused && !self.cancel.requested() {
            if self.inflight.is_empty()
                && !self.flushing
                && !self.booting
                && io.quiet_for() >= KEEPALIVE.min(io.timeout / 3)
            {
                let n = self.next_n;
                self.next_n += 1;
                let f = frame(n, KEEPALIVE_CMD);
                io.expect_reply();
                io.write_all(&f)?;
                self.inflight_bytes += f.len();
                self.inflight.push_back((n, f, None));
            }
            self.poll_once(io)?;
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
            self.step_from = 1;
            self.get_in_step(io, true)?;
        }
        if self.booting {
            return Ok(());
        }
        if let Some(at) = self.resend
            && at.elapsed() >= self.settle
            && io.last_heard.elapsed() >= self.settle
        {
            // Every refusal is in: get in step beside what the buffer
            // still holds.
            self.get_in_step(io, self.step_m110)?;
        }
        if self.flushing && self.resend.is_none() {
            // Noise may have cut the in-step lines: ask once more.
            if !self.kicked && io.last_heard.elapsed() > io.timeout / 4 {
                self.kicked = true;
                self.ask_step(io)?;
            }
            io.check_silence("Marlin's answer to M118")?;
        } else if !self.inflight.is_empty() && !self.flushing {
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
            || !self.inflight.is_empty() && self.inflight_bytes + f.len() > self.window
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
        self.step_from = 1;
        self.get_in_step(io, true)?;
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
        // A stroke boundary: paused on the printer, nothing more goes.
        self.hold(io)?;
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

    fn take_notes(&mut self) -> Vec<String> {
        std::mem::take(&mut self.notes)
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
