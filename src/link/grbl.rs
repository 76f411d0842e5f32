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

use super::driver::{Driver, read_replies};
use super::error::LinkError;
use super::stream::CancelToken;
use super::transport::Io;

/// The sync point.
pub const SYNC: &[u8] = b"G4 P0\n";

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

/// What a Grbl `error:N` means (Grbl 1.1 error codes).
pub fn error_meaning(n: u32) -> &'static str {
    match n {
        1 => "G-code words consist of a letter and a value; the letter was not found",
        2 => "numeric value format is not valid or missing an expected value",
        3 => "Grbl '$' system command was not recognized or supported",
        4 => "negative value received for an expected positive value",
        5 => "homing cycle is not enabled via settings",
        6 => "minimum step pulse time must be greater than 3 µs",
        7 => "EEPROM read failed; reset and restored to default values",
        8 => "Grbl '$' command cannot be used unless Grbl is IDLE",
        9 => "G-code locked out during alarm or jog state",
        10 => "soft limits cannot be enabled without homing also enabled",
        11 => "max characters per line exceeded; the line was not processed",
        13 => "safety door detected as opened and door state initiated",
        14 => "build info or startup line exceeded EEPROM line length limit",
        15 => "jog target exceeds machine travel",
        16 => "jog command with no '=' or contains prohibited G-code",
        17 => "laser mode requires PWM output",
        20 => "unsupported or invalid G-code command found in block",
        21 => "more than one G-code command from the same modal group found in block",
        22 => "feed rate has not yet been set or is undefined",
        23 => "G-code command in block requires an integer value",
        24 => "two G-code commands that both require the use of the XYZ axis words",
        25 => "a G-code word was repeated in the block",
        26 => "a G-code command implicitly or explicitly requires XYZ axis words, none found",
        27 => "N line number value is not within the valid range of 1 - 9,999,999",
        28 => "a G-code command was sent, but is missing some required P or L value words",
        29 => "Grbl supports six work coordinate systems G54-G59",
        30 => "the G53 G-code command requires either a G0 seek or G1 feed motion mode",
        31 => "there are unused axis words in the block and G80 motion mode cancel is active",
        32 => "a G2 or G3 arc was commanded but there are no XYZ axis words in the plane",
        33 => "the motion command has an invalid target",
        34 => "arc radius definition error",
        35 => "a G2 or G3 arc in offset mode has no IJK words in the plane",
        36 => "there are unused, leftover G-code words that aren't used by any command",
        37 => "G43.1 dynamic tool length offset is not assigned to a configured tool length axis",
        38 => "tool number greater than max supported value",
        _ => "unknown Grbl error",
    }
}

/// What a Grbl `ALARM:N` means.
pub fn alarm_meaning(n: u32) -> &'static str {
    match n {
        1 => "hard limit triggered; machine position is likely lost, re-homing is recommended",
        2 => "soft limit: the target exceeds the machine travel; position retained, unlock with $X",
        3 => "reset while in motion; position is likely lost, re-homing is recommended",
        4 => "probe fail: the probe is not in the expected initial state",
        5 => "probe fail: the probe did not contact the workpiece",
        6 => "homing fail: reset during the homing cycle",
        7 => "homing fail: safety door opened during the homing cycle",
        8 => "homing fail: pull-off failed to clear the limit switch",
        9 => "homing fail: could not find the limit switch",
        _ => "unknown Grbl alarm",
    }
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
        self.poll_with(io, done, true)
    }

    fn poll_with(
        &mut self,
        io: &mut Io,
        done: &mut Vec<usize>,
        wait: bool,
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
        io.write_all(b"?")?;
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

    fn poll(&mut self, io: &mut Io, done: &mut Vec<usize>, wait: bool) -> Result<(), LinkError> {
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
        let _ = io.write_all(b"!");
        std::thread::sleep(Duration::from_millis(50));
        let _ = io.write_all(&[0x18]);
        let _ = io.drain();
    }
}
