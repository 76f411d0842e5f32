//! The line stage a G-code device (Grbl or Marlin) shares: a line is taken
//! from the receive buffer once it is complete and there is room in the
//! planner (or, for a command that waits for the planner, once the moves
//! before it are done), executed by the simulator's machine, and answered
//! `ok` when it enters the planner (or when a waiting command is done).

use std::collections::VecDeque;

use super::wire::Wire;
use crate::device::{DeviceProfile, GcodeSpec};
use crate::protocol::gcode;
use crate::sim::gcode::GcodePlotter;
use crate::sim::{SimReport, default_placement};

/// Blocks the planner holds (Grbl and Marlin: 16).
const PLANNER_BLOCKS: usize = 16;

/// A line taken from the buffer.
#[derive(Debug)]
pub(super) struct Line {
    /// The line, trimmed (framing still on).
    pub text: String,
    /// When it is parsed.
    pub parse: f64,
    /// Whether it waits for the planner to empty.
    pub sync: bool,
}

/// Whether a line waits for the moves before it (a dwell, a spindle or
/// servo change, `M400`, `M110`, a program pause `M0`): by its words, so
/// `M30`, `M300` and `G40` are not taken for `M3` or `G4`.
pub(super) fn waits_for_planner(line: &[u8]) -> bool {
    gcode::words(line).iter().any(|w| {
        w.is(b'G', 4.0)
            || w.is(b'M', 3.0)
            || w.is(b'M', 5.0)
            || w.is(b'M', 400.0)
            || w.is(b'M', 110.0)
            || is_program_pause(w)
    })
}

/// `M0`, the program pause.
pub(super) fn is_program_pause(w: &gcode::Word) -> bool {
    w.is(b'M', 0.0)
}

/// The line stage.
#[derive(Debug)]
pub(super) struct Lines {
    machine: GcodePlotter,
    /// End times of the planned blocks.
    planner: VecDeque<f64>,
    parse_after: f64,
}

impl Lines {
    pub fn new(profile: &DeviceProfile, spec: GcodeSpec) -> Self {
        Lines {
            machine: GcodePlotter::new(profile, spec, default_placement(profile)),
            planner: VecDeque::new(),
            parse_after: 0.0,
        }
    }

    /// The next complete line that can be parsed by `now`, taken out of
    /// the buffer.
    pub fn next(&mut self, w: &mut Wire, now: f64) -> Option<Line> {
        let end = w.input.iter().position(|&(b, _)| b == b'\n')?;
        let complete = w.input[end].1;
        while self.planner.front().is_some_and(|&e| e <= now) {
            self.planner.pop_front();
        }
        let raw: Vec<u8> = w.input.iter().take(end).map(|&(b, _)| b).collect();
        let sync = waits_for_planner(&raw);
        let room = if sync {
            w.exec_free
        } else if self.planner.len() >= PLANNER_BLOCKS {
            self.planner[self.planner.len() - PLANNER_BLOCKS]
        } else {
            f64::NEG_INFINITY
        };
        let parse = complete.max(room).max(self.parse_after);
        if parse > now {
            return None;
        }
        w.input.drain(..=end);
        Some(Line {
            text: String::from_utf8_lossy(&raw).trim().to_string(),
            parse,
            sync,
        })
    }

    /// Execute `cmd` (the line without its framing) and answer `ok`;
    /// returns when the `ok` goes out.
    pub fn run(&mut self, w: &mut Wire, line: &Line, cmd: &str, ok: &[u8]) -> f64 {
        let start = w.exec_free.max(line.parse);
        let at = w.executed.len();
        w.executed.extend_from_slice(cmd.as_bytes());
        w.executed.push(b'\n');
        let seconds = self.machine.feed(&w.executed[at..]);
        let end = w.execute_for(start, seconds);
        let ok_at = if line.sync { end } else { line.parse };
        if line.sync {
            self.parse_after = end;
        } else {
            self.planner.push_back(end);
        }
        w.reply(ok_at, ok);
        ok_at
    }

    /// Planner blocks free at `t` (Marlin's ADVANCED_OK `P`).
    pub fn planner_free(&self, t: f64) -> usize {
        let held = self.planner.iter().filter(|&&e| e > t).count();
        PLANNER_BLOCKS.saturating_sub(held)
    }

    /// A reset at `t`: the planner is emptied (the record goes on).
    pub fn reset(&mut self, t: f64) {
        self.planner.clear();
        self.parse_after = t;
    }

    /// The end: seconds still owed for the last chain, and the record.
    pub fn finish(mut self) -> (f64, SimReport) {
        let owed = self.machine.finish();
        (owed, self.machine.report())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_whole_words_wait_for_the_planner() {
        for l in [
            "G4 P0",
            "g4p0.1",
            "M3 S1000",
            "M5",
            "N3 M400*12",
            "M110 N0",
            "M0",
            "m00",
        ] {
            assert!(waits_for_planner(l.as_bytes()), "{l}");
        }
        for l in [
            "M30",
            "M300 S440 P100",
            "G40",
            "G1 X3 Y4",
            "M280 P0 S30",
            "G0 X4",
        ] {
            assert!(!waits_for_planner(l.as_bytes()), "{l}");
        }
    }
}
