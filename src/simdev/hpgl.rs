//! The simulated HP-GL plotter: device-control instructions (`ESC .`)
//! picked off and answered on arrival, bypassing the buffer; the handshakes
//! they configure (Xon/Xoff thresholds, ENQ/ACK blocks); the buffer parsed
//! with the one HP-GL tokenizer whenever the plotter is free, each
//! instruction executed by the simulator's machine as soon as it is
//! complete, `OA` and `OE` answered when the parser reaches them.

use super::device::Firmware;
use super::wire::{Reset, Wire};
use crate::device::DeviceProfile;
use crate::protocol::hpgl::{ACK, At, ENQ, EscLexer, EscStep, Lexer, Token, XOFF, XON};
use crate::sim::hpgl::HpglPlotter;
use crate::sim::{SimReport, default_placement};

/// The parser and executor side.
#[derive(Debug)]
struct Exec {
    machine: HpglPlotter,
    /// Bytes parsed since the end of the last instruction, and the parse
    /// offset of the first of them.
    raw: Vec<u8>,
    raw_start: usize,
    /// The error `OE` reports.
    hpgl_error: u32,
}

/// The plotter's own state.
#[derive(Debug)]
pub(super) struct Hpgl {
    /// Device-control sequences on arrival.
    esc: EscLexer,
    /// The parser of the buffer.
    lexer: Lexer,
    exec: Exec,
    /// Xon/Xoff: (threshold, the free room at which XON is sent).
    xon_xoff: Option<(usize, usize)>,
    xoff_char_set: bool,
    xon_char_set: bool,
    xoff_sent: bool,
    enq_block: Option<usize>,
    enq_pending: bool,
    /// The error `ESC.E` reports.
    io_error: u32,
}

impl Hpgl {
    pub fn new(profile: &DeviceProfile) -> Self {
        Hpgl {
            esc: EscLexer::new(),
            lexer: Lexer::new(),
            exec: Exec {
                machine: HpglPlotter::new(profile, default_placement(profile)),
                raw: Vec::new(),
                raw_start: 0,
                hpgl_error: 0,
            },
            xon_xoff: None,
            xoff_char_set: false,
            xon_char_set: false,
            xoff_sent: false,
            enq_block: None,
            enq_pending: false,
            io_error: 0,
        }
    }

    fn device_control(&mut self, w: &mut Wire, letter: u8, params: &[u8], t: f64) {
        let text = String::from_utf8_lossy(params).to_string();
        let p: Vec<Option<usize>> = text.split(';').map(|s| s.trim().parse().ok()).collect();
        let at = |i: usize| p.get(i).copied().flatten();
        match letter {
            b'B' => w.reply(t, format!("{}\r", w.free()).as_bytes()),
            b'E' => {
                let f = format!("{}\r", self.io_error);
                self.io_error = 0;
                w.reply(t, f.as_bytes());
            }
            b'L' => w.reply(t, format!("{}\r", w.cap).as_bytes()),
            b'K' => {
                // Abort graphics: the buffer and the instruction being
                // parsed are discarded (a half-read `PD` must not draw).
                w.input.clear();
                self.lexer.discard_partial();
                self.exec.raw_start += self.exec.raw.len();
                self.exec.raw.clear();
            }
            b'R' => {
                self.xon_xoff = None;
                self.enq_block = None;
                self.xoff_char_set = false;
                self.xon_char_set = false;
            }
            b'H' | b'I' => {
                let block = at(0).unwrap_or(80).clamp(1, w.cap);
                if at(1).is_some_and(|c| c != 0) {
                    self.enq_block = Some(block);
                } else if at(2).is_some_and(|c| c == XON as usize) {
                    self.xon_char_set = true;
                    self.xon_xoff = Some((block, (block + 1).max(w.cap.min(128))));
                }
            }
            b'N' if at(1).is_some_and(|c| c == XOFF as usize) => self.xoff_char_set = true,
            _ => {}
        }
    }
}

impl Exec {
    /// A token the parser completed at `t` (the plotter free).
    fn token(&mut self, w: &mut Wire, tok: &Token<'_>, t: f64) {
        let mnemonic = match tok {
            Token::Instruction(i) => i.mnemonic,
            Token::Label { .. } => *b"LB",
            // Errors and separators: nothing to execute.
            _ => return,
        };
        let end = tok.end().unwrap_or(self.raw_start);
        let n = end.saturating_sub(self.raw_start).min(self.raw.len());
        let bytes: Vec<u8> = self.raw.drain(..n).collect();
        self.raw_start = end;
        if w.next_command_fails() {
            self.hpgl_error = 1;
            w.fired
                .push(format!("HP-GL error 1 at command {}", w.commands - 1));
        }
        match &mnemonic {
            b"OA" => {
                w.exec_free = t;
                w.reply(t, b"0,0,0\r");
            }
            b"OE" => {
                w.reply(t, format!("{}\r", self.hpgl_error).as_bytes());
                self.hpgl_error = 0;
            }
            _ => {
                w.executed.extend_from_slice(&bytes);
                let d = self.machine.execute(tok).seconds;
                w.execute_for(t, d);
            }
        }
    }
}

impl Firmware for Hpgl {
    fn receive(&mut self, w: &mut Wire, b: u8, t: f64) {
        let here = At { offset: 0, line: 1 };
        let control = match self.esc.feed(b, here) {
            EscStep::NotMine => None,
            EscStep::Pending => return,
            EscStep::Control { letter, params, .. } => Some((letter, params.to_vec())),
            EscStep::Error { error, .. } => {
                self.io_error = u32::from(error.number().1);
                return;
            }
        };
        if let Some((letter, params)) = control {
            return self.device_control(w, letter, &params, t);
        }
        match b {
            ENQ if self.enq_block.is_some() => {
                if w.free() >= self.enq_block.unwrap_or(0) {
                    w.reply(t, &[ACK]);
                } else {
                    self.enq_pending = true;
                }
            }
            _ => {
                if !w.push_input(b, t) {
                    self.io_error = 16;
                }
            }
        }
    }

    fn after_receive(&mut self, w: &mut Wire, t: f64) {
        if let (Some((thr, on)), true, true) =
            (self.xon_xoff, self.xon_char_set, self.xoff_char_set)
        {
            let free = w.free();
            if !self.xoff_sent && free < thr {
                self.xoff_sent = true;
                w.reply(t, &[XOFF]);
            } else if self.xoff_sent && free >= on.min(w.cap) {
                self.xoff_sent = false;
                w.reply(t, &[XON]);
            }
        }
        if self.enq_pending && w.free() >= self.enq_block.unwrap_or(0) {
            self.enq_pending = false;
            w.reply(t, &[ACK]);
        }
    }

    fn execute(&mut self, w: &mut Wire, now: f64) {
        // The plotter parses its buffer a byte at a time while it is free;
        // an instruction is executed as soon as it is complete.
        while w.exec_free <= now {
            let Some((b, arrived)) = w.input.pop_front() else {
                return;
            };
            let t = w.exec_free.max(arrived);
            self.exec.raw.push(b);
            let Hpgl { lexer, exec, .. } = self;
            lexer.feed(b, &mut |tok| exec.token(w, &tok, t));
            self.after_receive(w, t);
        }
    }

    fn reset(&mut self, w: &mut Wire, t: f64, why: &str, kind: Reset) {
        w.reset(t, why, kind);
        w.halted = true;
    }

    fn power_cycle(&mut self, w: &mut Wire, t: f64) {
        w.reset(t, "power cycle", Reset::Reboot);
        w.halted = false;
        self.esc = EscLexer::new();
        // The parse offsets go on counting (the messages' offsets are the
        // bytes parsed over the whole session).
        self.lexer.discard_partial();
        self.exec.machine.switch_on();
        self.exec.raw_start += self.exec.raw.len();
        self.exec.raw.clear();
        self.exec.hpgl_error = 0;
        self.xon_xoff = None;
        self.xoff_char_set = false;
        self.xon_char_set = false;
        self.xoff_sent = false;
        self.enq_block = None;
        self.enq_pending = false;
        self.io_error = 0;
    }

    fn holds_wire(&self) -> bool {
        self.xoff_sent
    }

    fn xon_xoff(&self) -> bool {
        self.xon_xoff.is_some()
    }

    fn finish(mut self: Box<Self>, w: &Wire) -> (f64, SimReport) {
        // An instruction still unterminated in the parser is not executed.
        let owed = self.exec.machine.end(self.lexer.here());
        let mut report = self.exec.machine.report();
        report.bytes = w.executed.len();
        (owed, report)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::device::DeviceRegistry;
    use crate::simdev::SimOptions;

    #[test]
    fn device_control_is_answered_on_arrival_output_on_execution() {
        let p = DeviceRegistry::builtin()
            .unwrap()
            .get("hp7475a")
            .unwrap()
            .clone();
        let mut w = Wire::new(SimOptions::default(), p.serial.buffer_bytes, p.serial.baud);
        let mut h = Box::new(Hpgl::new(&p));
        let bytes = b"IN;SP1;\x1b.BPU100,100;PD200,200;OA;OE;";
        for (i, &b) in bytes.iter().enumerate() {
            let t = i as f64 * w.byte_time;
            if w.arrive(t) {
                h.receive(&mut w, b, t);
            }
            h.after_receive(&mut w, t);
        }
        // ESC.B came before anything was parsed: the buffer held "IN;SP1;".
        let free = format!("{}\r", p.serial.buffer_bytes - 7);
        assert_eq!(w.out.len(), 1);
        assert_eq!(w.out[0].1, free.as_bytes());
        h.execute(&mut w, f64::INFINITY);
        let replies: Vec<&[u8]> = w.out.iter().map(|o| &o.1[..]).collect();
        assert_eq!(replies, [free.as_bytes(), b"0,0,0\r", b"0\r"]);
        // The OA reply comes after the moves before it.
        assert!(w.out[1].0 >= w.exec_free && w.exec_free > 0.0);
        assert_eq!(w.executed, b"IN;SP1;PU100,100;PD200,200;");
        assert_eq!(w.commands, 6);
        let (_, report) = h.finish(&w);
        assert_eq!(report.record.strokes.len(), 1);
        assert_eq!(report.bytes, w.executed.len());
        assert_eq!(report.commands, 4);
    }
}
