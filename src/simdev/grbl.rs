//! The simulated Grbl: real-time bytes picked off on arrival (`?` status,
//! `!` hold, `~` resume, Ctrl-X reset), `$` system commands, the alarm lock,
//! and every other line through the shared line stage.

use super::device::Firmware;
use super::lines::Lines;
use super::wire::{Reset, Wire};
use crate::device::{DeviceProfile, GcodeSpec};
use crate::protocol::gcode;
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
    /// Whether the report [`super::Faults::status_head_lost_after`] asks to
    /// damage is damaged already.
    status_damaged: bool,
    /// An `M0` under way: from when the machine holds (the moves before it
    /// done). Grbl 1.1h's main loop stays in the suspend until a cycle start
    /// (`~`), and only then answers the `M0` line's `ok`.
    program_pause: Option<f64>,
}

impl Grbl {
    pub fn new(profile: &DeviceProfile, spec: GcodeSpec, start_in_alarm: bool) -> Self {
        Grbl {
            lines: Lines::new(profile, spec),
            alarm: start_in_alarm,
            hold: false,
            answer_lost: false,
            status_damaged: false,
            program_pause: None,
        }
    }
}

/// Whether a fault set for `at` bytes received fires now: once that many
/// have come and it has not fired yet (`fired`), noted as `what`.
fn fire_once(w: &mut Wire, fired: &mut bool, at: Option<u64>, what: &str) -> bool {
    if *fired || at.is_none_or(|n| w.received < n) {
        return false;
    }
    *fired = true;
    w.fired.push(format!("{what} after {} bytes", w.received));
    true
}

impl Firmware for Grbl {
    fn receive(&mut self, w: &mut Wire, b: u8, t: f64) {
        match b {
            grbl::STATUS => {
                let pausing = self.program_pause.is_some_and(|from| t < from);
                let state = if self.alarm {
                    "Alarm"
                } else if self.hold && !pausing {
                    "Hold:0"
                } else if w.exec_free > t || !w.input.is_empty() {
                    "Run"
                } else {
                    "Idle"
                };
                let report = grbl::status_report(state);
                let at = w.opts.faults.status_head_lost_after;
                if fire_once(w, &mut self.status_damaged, at, "status report's head lost") {
                    // `<State|` gone: the line carries `MPos:…|FS:0,0>`.
                    let tail = report.find("MPos:").map_or("", |i| &report[i..]);
                    w.reply(t, tail.as_bytes());
                } else {
                    w.reply(t, report.as_bytes());
                }
            }
            grbl::FEED_HOLD => self.hold = true,
            // A cycle start before the pause has begun is for nothing held.
            grbl::CYCLE_START => match self.program_pause {
                Some(from) if t < from => {}
                Some(_) => {
                    self.program_pause = None;
                    self.hold = false;
                    w.reply(t, b"ok\r\n");
                }
                None => self.hold = false,
            },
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
            let lose_at = w.opts.faults.lose_answer_after;
            let lose = fire_once(w, &mut self.answer_lost, lose_at, "answer lost");
            let pause = gcode::words(line.text.as_bytes())
                .iter()
                .any(super::lines::is_program_pause);
            if pause {
                // The moves before it done, Grbl holds (a feed hold) and
                // answers the line at the cycle start.
                let from = self.lines.run(w, &line, &line.text, b"");
                self.program_pause = Some(from);
                self.hold = true;
                continue;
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
        self.program_pause = None;
        self.alarm |= moving;
        w.reply(t, grbl::BANNER);
    }

    fn finish(self: Box<Self>, _w: &Wire) -> (f64, SimReport) {
        self.lines.finish()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::device::DeviceRegistry;
    use crate::simdev::SimOptions;

    fn grbl() -> (Wire, Grbl) {
        let p = DeviceRegistry::builtin()
            .unwrap()
            .get("grbl-servo")
            .unwrap()
            .clone();
        let spec = p.gcode().expect("a G-code profile");
        let opts = SimOptions::default();
        let w = Wire::new(opts, p.serial.buffer_bytes, p.serial.baud);
        (w, Grbl::new(&p, spec, false))
    }

    fn send(w: &mut Wire, g: &mut Grbl, bytes: &[u8], t: f64) {
        for &b in bytes {
            g.receive(w, b, t);
        }
    }

    fn replies(w: &Wire) -> Vec<(f64, String)> {
        w.out
            .iter()
            .filter(|o| !o.1.is_empty())
            .map(|o| (o.0, String::from_utf8_lossy(&o.1).trim().to_string()))
            .collect()
    }

    #[test]
    fn m0_holds_after_the_moves_before_it_and_answers_at_the_cycle_start() {
        // Grbl 1.1h, gcode.c "[21. Program flow]": M0 waits for the planner
        // to empty, then a feed hold; the main loop stays suspended (no
        // `ok`, no further line) until `~`. M1 is ignored.
        let (mut w, mut g) = grbl();
        send(&mut w, &mut g, b"G1 X20 F600\nM0\nG1 X40\n", 0.0);
        g.execute(&mut w, 0.5);
        // The move's `ok` at once; nothing for M0 yet, and X40 not taken.
        assert_eq!(replies(&w).len(), 1);
        let move_end = w.exec_free;
        assert!(move_end > 1.0, "a 20 mm move at 600 mm/min takes 2 s");
        g.execute(&mut w, move_end + 10.0);
        assert_eq!(replies(&w).len(), 1, "M0 answered before the cycle start");
        let before = w.exec_free;
        // While the move runs the state is Run; once it is done, Hold:0.
        send(&mut w, &mut g, b"?", 0.6);
        send(&mut w, &mut g, b"?", move_end + 1.0);
        let r = replies(&w);
        assert!(r[1].1.starts_with("<Run"), "{:?}", r[1]);
        assert!(r[2].1.starts_with("<Hold:0"), "{:?}", r[2]);
        // A cycle start: the `ok` for M0, then the next line runs.
        send(&mut w, &mut g, b"~", move_end + 5.0);
        g.execute(&mut w, move_end + 5.0);
        let r = replies(&w);
        assert_eq!(r[3].1, "ok");
        assert!(
            (move_end + 5.0..move_end + 5.01).contains(&r[3].0),
            "{:?}",
            r[3]
        );
        assert_eq!(r[4].1, "ok");
        assert!(w.exec_free > before, "X40 ran after the cycle start");
    }

    #[test]
    fn a_cycle_start_before_the_pause_begins_holds_nothing() {
        let (mut w, mut g) = grbl();
        send(&mut w, &mut g, b"G1 X20 F600\nM0\n", 0.0);
        g.execute(&mut w, 0.1);
        send(&mut w, &mut g, b"~", 0.2);
        g.execute(&mut w, 100.0);
        assert_eq!(replies(&w).len(), 1, "still paused: {:?}", replies(&w));
    }
}
