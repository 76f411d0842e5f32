//! The simulated Marlin: line numbers and checksums checked as
//! `queue.cpp` does (a bad line is refused, the receive buffer emptied, the
//! line asked for again), `M110` setting the line number, a kill on an
//! injected error, and every other line through the shared line stage.

use super::device::Firmware;
use super::lines::Lines;
use super::wire::{Reset, Wire};
use crate::device::{DeviceProfile, GcodeSpec};
use crate::protocol::marlin;
use crate::sim::SimReport;

/// Marlin's own state.
#[derive(Debug)]
pub(super) struct Marlin {
    lines: Lines,
    last_n: i64,
}

impl Marlin {
    pub fn new(profile: &DeviceProfile, spec: GcodeSpec) -> Self {
        Marlin {
            lines: Lines::new(profile, spec),
            last_n: 0,
        }
    }

    /// Refuse a line: the error and resend request, the buffer emptied.
    fn refuse(&mut self, w: &mut Wire, at: f64, why: &str) {
        w.reply(at, marlin::refusal(why, self.last_n).as_bytes());
        w.input.clear();
    }
}

impl Firmware for Marlin {
    fn receive(&mut self, w: &mut Wire, b: u8, t: f64) {
        w.push_input(b, t);
    }

    fn execute(&mut self, w: &mut Wire, now: f64) {
        while !w.halted {
            let Some(line) = self.lines.next(w, now) else {
                return;
            };
            let at = line.parse;
            // Marlin skips empty lines without a reply (Grbl answers ok).
            if line.text.is_empty() {
                continue;
            }
            let mut cmd = line.text.clone();
            match marlin::unframe(line.text.as_bytes()) {
                None if line.text.contains('*') => {
                    self.refuse(w, at, marlin::NO_LINE_NUMBER);
                    continue;
                }
                None => {}
                Some(framed) => {
                    let (checksum_ok, n, command) = match framed {
                        Ok(f) => (f.checksum_ok, f.number, f.command),
                        Err(_) => (false, -1, &b""[..]),
                    };
                    if !checksum_ok || n != self.last_n + 1 {
                        let why = if checksum_ok {
                            marlin::LINE_NUMBER_MISMATCH
                        } else {
                            marlin::CHECKSUM_MISMATCH
                        };
                        self.refuse(w, at, why);
                        continue;
                    }
                    self.last_n = n;
                    cmd = String::from_utf8_lossy(command).trim().to_string();
                }
            }
            if let Some(n) = marlin::set_line_number(cmd.as_bytes()) {
                self.last_n = n;
                w.reply(at, b"ok\n");
                continue;
            }
            if w.next_command_fails() {
                w.fired
                    .push(format!("device error at command {}", w.commands - 1));
                w.reply(at, b"Error:Printer halted. kill() called!\n");
                w.halted = true;
                continue;
            }
            self.lines.run(w, &line, &cmd, b"ok\n");
        }
    }

    fn reset(&mut self, w: &mut Wire, t: f64, why: &str, kind: Reset) {
        let (t, _) = w.reset(t, why, kind);
        self.lines.reset(t);
        self.last_n = 0;
        w.reply(t, b"start\n");
    }

    fn finish(self: Box<Self>, _w: &Wire) -> (f64, SimReport) {
        self.lines.finish()
    }
}
