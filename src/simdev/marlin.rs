//! The simulated Marlin: line numbers and checksums checked as
//! `queue.cpp` does (a bad line is refused, the receive buffer emptied, the
//! line asked for again), `M110` setting the line number, `M115` answered,
//! a kill on an injected error, the boot banner of `MarlinCore.cpp`'s
//! `setup()` after a reboot (and, with [`SimOptions::boot_on_open`], as
//! the port opens), `ok` plain or with ADVANCED_OK's fields, host action
//! commands at byte counts, and every other line through the shared line
//! stage.
//!
//! [`SimOptions::boot_on_open`]: super::SimOptions::boot_on_open

use super::device::Firmware;
use super::lines::Lines;
use super::wire::{Reset, Wire};
use crate::device::{DeviceProfile, GcodeSpec};
use crate::protocol::marlin;
use crate::sim::SimReport;

/// The boot banner as Marlin 2.1 prints it (`setup()`: `start`, the reset
/// reason, the version, then `echo:` lines), before the settings report.
const BANNER: &[u8] = b"start\nExternal Reset\nMarlin 2.1.2.1\n\
echo: Last Updated: 2023-08-16 | Author: (default config)\n\
echo: Compiled: Aug 16 2023\n\
echo: Free Memory: 4186  PlannerBufferBytes: 1344\n";

/// The settings report that follows (EEPROM read): a moment later.
const SETTINGS: &[u8] = b"echo:V86 stored settings retrieved (581 bytes; crc 41423)\n\
echo:; Steps per unit:\n\
echo: M92 X80.00 Y80.00 Z400.00\n\
echo:; Max feedrates (units/s):\n\
echo: M203 X300.00 Y300.00 Z5.00\n\
echo:; Max Acceleration (units/s2):\n\
echo: M201 X3000.00 Y3000.00 Z100.00\n\
echo:No SD card\n";

/// Simulated seconds from the banner to the settings report.
const SETTINGS_AFTER_S: f64 = 0.05;

/// What `M115` answers before its `ok`.
const FIRMWARE: &[u8] = b"FIRMWARE_NAME:Marlin 2.1.2.1 (Aug 16 2023) \
SOURCE_CODE_URL:github.com/MarlinFirmware/Marlin PROTOCOL_VERSION:1.0 \
MACHINE_TYPE:Plotter EXTRUDER_COUNT:0\nCap:EEPROM:1\nCap:HOST_ACTION_COMMANDS:1\n";

/// Free command-queue slots reported in ADVANCED_OK's `B`: this model
/// keeps no command queue apart from the receive buffer, so one slot of
/// Marlin's four (BUFSIZE) is taken, the line being answered.
const QUEUE_FREE: usize = 3;

/// What `M118 [E1] [A1] text` prints (`M118.cpp`: `E1` puts `echo:`
/// before the text, `A1` `//`), or `None` for another command.
fn m118(cmd: &str) -> Option<String> {
    let rest = cmd.strip_prefix("M118")?;
    if rest.starts_with(|c: char| c.is_ascii_digit()) {
        return None;
    }
    let mut rest = rest.trim_start();
    let mut prefix = String::new();
    loop {
        let (word, after) = rest.split_once(' ').unwrap_or((rest, ""));
        match word {
            "E1" => prefix.push_str("echo:"),
            "A1" => prefix.insert_str(0, "//"),
            "P0" | "P1" | "P2" | "E0" | "A0" => {}
            _ => break,
        }
        rest = after.trim_start();
    }
    Some(format!("{prefix}{rest}\n"))
}

/// Marlin's own state.
#[derive(Debug)]
pub(super) struct Marlin {
    lines: Lines,
    last_n: i64,
    /// The boot as the port opened has been done (or is not wanted).
    opened: bool,
    /// Host actions sent so far.
    actions_sent: usize,
}

impl Marlin {
    pub fn new(profile: &DeviceProfile, spec: GcodeSpec) -> Self {
        Marlin {
            lines: Lines::new(profile, spec),
            last_n: 0,
            opened: false,
            actions_sent: 0,
        }
    }

    /// The `ok` for a line numbered `n` (if it was) parsed at `at`.
    fn ok(&self, w: &Wire, n: Option<i64>, at: f64, moves: bool) -> Vec<u8> {
        if !w.opts.advanced_ok {
            return b"ok\n".to_vec();
        }
        let p = self
            .lines
            .planner_free(at)
            .saturating_sub(usize::from(moves));
        let n = n.map(|n| format!(" N{n}")).unwrap_or_default();
        format!("ok{n} P{p} B{QUEUE_FREE}\n").into_bytes()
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
        // The printer's own buttons: host action commands, in the order given.
        while let Some((at, name)) = w.opts.faults.host_actions.get(self.actions_sent)
            && *at <= w.received
        {
            let text = format!("{}{name}\n", marlin::ACTION);
            w.fired.push(format!("host action {name}"));
            w.reply(t, text.as_bytes());
            self.actions_sent += 1;
        }
    }

    fn execute(&mut self, w: &mut Wire, now: f64) {
        if !self.opened {
            self.opened = true;
            if w.opts.boot_on_open {
                self.reset(w, now, "boot on open", Reset::Reboot);
            }
        }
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
            let mut number = None;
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
                    number = Some(n);
                    cmd = String::from_utf8_lossy(command).trim().to_string();
                }
            }
            if let Some(n) = marlin::set_line_number(cmd.as_bytes()) {
                self.last_n = n;
                let ok = self.ok(w, number, at, false);
                w.reply(at, &ok);
                continue;
            }
            if let Some(text) = m118(&cmd) {
                let mut answer = text.into_bytes();
                answer.extend_from_slice(&self.ok(w, number, at, false));
                w.reply(at, &answer);
                continue;
            }
            if crate::protocol::gcode::words(cmd.as_bytes())
                .first()
                .is_some_and(|w| w.is(b'M', 115.0))
            {
                let mut answer = FIRMWARE.to_vec();
                answer.extend_from_slice(&self.ok(w, number, at, false));
                w.reply(at, &answer);
                continue;
            }
            if w.next_command_fails() {
                w.fired
                    .push(format!("device error at command {}", w.commands - 1));
                w.reply(at, b"Error:Printer halted. kill() called!\n");
                w.halted = true;
                continue;
            }
            let ok = self.ok(w, number, at, !line.sync);
            self.lines.run(w, &line, &cmd, &ok);
        }
    }

    fn reset(&mut self, w: &mut Wire, t: f64, why: &str, kind: Reset) {
        let (t, _) = w.reset(t, why, kind);
        // Lines are read only once setup() is done (after the settings).
        self.lines.reset(t + SETTINGS_AFTER_S);
        self.last_n = 0;
        w.reply(t, BANNER);
        w.reply(t + SETTINGS_AFTER_S, SETTINGS);
    }

    fn finish(self: Box<Self>, _w: &Wire) -> (f64, SimReport) {
        self.lines.finish()
    }
}

#[cfg(test)]
mod tests {
    use super::m118;

    #[test]
    fn m118_prints_its_text_with_the_prefixes_asked_for() {
        assert_eq!(m118("M118 E1 ovoid3").as_deref(), Some("echo:ovoid3\n"));
        assert_eq!(m118("M118 hello").as_deref(), Some("hello\n"));
        assert_eq!(
            m118("M118 A1 action:pause").as_deref(),
            Some("//action:pause\n")
        );
        assert_eq!(m118("M1180"), None);
        assert_eq!(m118("G1 X1"), None);
    }
}
