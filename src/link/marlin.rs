//! Marlin streaming: `N<line> <command>*<checksum>`, one line in flight.
//!
//! Marlin answers `ok` when a line is queued. A corrupted line brings
//! `Error:checksum mismatch…` / `Error:Line Number is not Last Line
//! Number+1…`, then `Resend: N` and an `ok` that acknowledges nothing: the
//! host sends line N again (go-back-N; with one line in flight that is the
//! last line). `busy: processing` keeps a long command from timing out.
//! `M110 N0` sets the line number at start; `M400` is the sync point (its
//! `ok` comes once the planner is empty).

use std::collections::VecDeque;

use super::driver::{Driver, check_immediate};
use super::error::LinkError;
use super::stream::CancelToken;
use super::transport::Io;

/// The sync point.
pub const SYNC: &[u8] = b"M400\n";

/// The Marlin checksum: XOR of every byte before `*`.
pub fn checksum(bytes: &[u8]) -> u8 {
    bytes.iter().fold(0, |a, &b| a ^ b)
}

/// `N<n> <cmd>*<cs>\n`.
pub fn frame(n: u64, cmd: &[u8]) -> Vec<u8> {
    let cmd = cmd.strip_suffix(b"\n").unwrap_or(cmd);
    let mut v = format!("N{n} ").into_bytes();
    v.extend_from_slice(cmd);
    let cs = checksum(&v);
    v.extend_from_slice(format!("*{cs}\n").as_bytes());
    v
}

/// A Marlin driver.
#[derive(Debug)]
pub struct Marlin {
    next_n: u64,
    /// Frames sent and not yet acknowledged (line number, frame, tag).
    inflight: VecDeque<(u64, Vec<u8>, Option<usize>)>,
    skip_ok: usize,
    syncs: usize,
    cancel: CancelToken,
    done: Vec<usize>,
    kicked: bool,
}

impl Marlin {
    /// A driver.
    pub fn new(cancel: CancelToken) -> Self {
        Marlin {
            next_n: 1,
            inflight: VecDeque::new(),
            skip_ok: 0,
            syncs: 0,
            cancel,
            done: Vec::new(),
            kicked: false,
        }
    }

    fn handle(&mut self, io: &mut Io, line: &str) -> Result<(), LinkError> {
        if line == "ok" || line.starts_with("ok ") {
            if self.skip_ok > 0 {
                self.skip_ok -= 1;
                return Ok(());
            }
            let Some((_, _, tag)) = self.inflight.pop_front() else {
                return Err(LinkError::Garbage(format!(
                    "{line} with no line outstanding"
                )));
            };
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
            let Some(at) = self.inflight.iter().position(|f| f.0 == n) else {
                return Err(LinkError::Device {
                    code: format!("Resend: {n}"),
                    meaning: "Marlin asked for a line the host no longer holds".into(),
                });
            };
            let frames: Vec<Vec<u8>> = self.inflight.iter().skip(at).map(|f| f.1.clone()).collect();
            // Lines after N are discarded by Marlin; with one line in
            // flight there are none.
            for f in frames {
                io.write_all(&f)?;
            }
            io.expect_reply();
        } else if let Some(e) = line.strip_prefix("Error:") {
            let transmission = ["checksum", "Line Number", "No Checksum", "No Line Number"]
                .iter()
                .any(|k| e.contains(k));
            if !transmission {
                return Err(LinkError::Device {
                    code: "Error".into(),
                    meaning: e.trim().to_string(),
                });
            }
        } else if line.starts_with("busy:") || line.starts_with("echo:") || line.starts_with("//") {
            log::debug!("marlin: {line}");
        } else if line.starts_with("T:") || line.starts_with(" T:") || line.starts_with("X:") {
            // Temperature or position reports.
        } else if line == "start" || line.starts_with("Marlin ") {
            return Err(LinkError::Reset {
                banner: line.to_string(),
            });
        } else {
            return Err(LinkError::Garbage(line.to_string()));
        }
        Ok(())
    }

    fn poll_once(&mut self, io: &mut Io) -> Result<(), LinkError> {
        self.poll_with(io, true)
    }

    fn poll_with(&mut self, io: &mut Io, wait: bool) -> Result<(), LinkError> {
        check_immediate(&self.cancel)?;
        if wait {
            io.fill()?;
        } else {
            io.fill_ready()?;
        }
        while let Some(line) = io.next_line() {
            self.kicked = false;
            self.handle(io, &line)?;
        }
        if !self.inflight.is_empty() {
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
        while !self.inflight.is_empty() {
            self.poll_once(io)?;
        }
        let n = self.next_n;
        self.next_n += 1;
        let f = frame(n, cmd);
        io.expect_reply();
        io.write_all(&f)?;
        self.inflight.push_back((n, f, tag));
        Ok(())
    }
}

impl Driver for Marlin {
    fn start(&mut self, io: &mut Io) -> Result<(), LinkError> {
        // Unnumbered, so it is accepted whatever line Marlin expects.
        io.expect_reply();
        io.write_all(b"M110 N0\n")?;
        self.inflight.push_back((0, Vec::new(), None));
        while !self.inflight.is_empty() {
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

    fn poll(&mut self, io: &mut Io, done: &mut Vec<usize>, wait: bool) -> Result<(), LinkError> {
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
        // Quick stop (discard the planner), then lift the pen.
        let _ = io.write_all(b"M410\n");
        for line in pen_up.split_inclusive(|&b| b == b'\n') {
            if !line.starts_with(b"M400") {
                let _ = io.write_all(line);
            }
        }
        let _ = io.drain();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn checksum_of_a_known_line() {
        // "N1 G28": N=0x4e ^ '1'=0x31 ^ ' '=0x20 ^ 'G'=0x47 ^ '2'=0x32 ^ '8'=0x38.
        let x = 0x4eu8 ^ 0x31 ^ 0x20 ^ 0x47 ^ 0x32 ^ 0x38;
        assert_eq!(frame(1, b"G28\n"), format!("N1 G28*{x}\n").into_bytes());
    }
}
