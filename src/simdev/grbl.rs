//! The simulated Grbl: real-time bytes picked off on arrival (`?` status,
//! `!` hold, `~` resume, Ctrl-X reset), `$` system commands, the alarm lock,
//! and every other line through the shared line stage.

use super::device::Firmware;
use super::lines::Lines;
use super::wire::{Reset, Wire};
use crate::device::{DeviceProfile, GcodeSpec};
use crate::protocol::grbl::{self, error};
use crate::sim::SimReport;

/// Grbl's own state.
#[derive(Debug)]
pub(super) struct Grbl {
    lines: Lines,
    alarm: bool,
    hold: bool,
    /// Whether the answer [`super::Faults::lose_answer_after`] asks to lose
    /// is lost already.
    answer_lost: bool,
}

impl Grbl {
    pub fn new(profile: &DeviceProfile, spec: GcodeSpec, start_in_alarm: bool) -> Self {
        Grbl {
            lines: Lines::new(profile, spec),
            alarm: start_in_alarm,
            hold: false,
            answer_lost: false,
        }
    }
}

impl Firmware for Grbl {
    fn receive(&mut self, w: &mut Wire, b: u8, t: f64) {
        match b {
            grbl::STATUS => {
                let state = if self.alarm {
                    "Alarm"
                } else if self.hold {
                    "Hold:0"
                } else if w.exec_free > t || !w.input.is_empty() {
                    "Run"
                } else {
                    "Idle"
                };
                w.reply(t, grbl::status_report(state).as_bytes());
            }
            grbl::FEED_HOLD => self.hold = true,
            grbl::CYCLE_START => self.hold = false,
            grbl::SOFT_RESET => self.reset(w, t, "soft reset", Reset::Soft),
            _ => {
                w.push_input(b, t);
            }
        }
    }

    fn execute(&mut self, w: &mut Wire, now: f64) {
        while !self.hold && !w.halted {
            let Some(line) = self.lines.next(w, now) else {
                return;
            };
            let fails = w.next_command_fails();
            let at = line.parse;
            if line.text.starts_with('$') {
                if line.text == "$X" {
                    self.alarm = false;
                    w.reply(at, format!("{}\r\nok\r\n", grbl::UNLOCKED).as_bytes());
                } else if line.text == "$" {
                    w.reply(at, format!("{}\r\nok\r\n", grbl::HELP).as_bytes());
                } else if line.text == "$I" {
                    w.reply(at, format!("{}\r\nok\r\n", grbl::BUILD_INFO).as_bytes());
                } else {
                    w.reply(at, b"ok\r\n");
                }
                continue;
            }
            if self.alarm {
                w.reply(at, format!("error:{}\r\n", error::ALARM_LOCK).as_bytes());
                continue;
            }
            if fails {
                w.fired
                    .push(format!("device error at command {}", w.commands - 1));
                w.reply(
                    at,
                    format!("error:{}\r\n", error::UNSUPPORTED_COMMAND).as_bytes(),
                );
                continue;
            }
            let lose = !self.answer_lost
                && w.opts
                    .faults
                    .lose_answer_after
                    .is_some_and(|n| w.received >= n);
            if lose {
                self.answer_lost = true;
                w.fired
                    .push(format!("answer lost after {} bytes", w.received));
            }
            let ok: &[u8] = if lose { b"" } else { b"ok\r\n" };
            let ok_at = self.lines.run(w, &line, &line.text, ok);
            if w.opts.chatty {
                w.reply(ok_at, grbl::status_report("Run").as_bytes());
            }
        }
    }

    fn reset(&mut self, w: &mut Wire, t: f64, why: &str, kind: Reset) {
        let (t, moving) = w.reset(t, why, kind);
        self.lines.reset(t);
        self.hold = false;
        self.alarm |= moving;
        w.reply(t, grbl::BANNER);
    }

    fn finish(self: Box<Self>, _w: &Wire) -> (f64, SimReport) {
        self.lines.finish()
    }
}
