//! The simulated HP-GL plotter, with the real plotter's timing:
//!
//! * device-control instructions (`ESC .`) are picked off on arrival,
//!   bypassing the buffer, and answered at once (`ESC.B`, `ESC.E`,
//!   `ESC.O`, `ESC.L`); the handshakes they configure (Xon/Xoff
//!   thresholds, ENQ/ACK blocks) act on the buffer;
//! * the buffer is parsed a byte at a time at the parse rate
//!   ([`super::SimOptions::parse_rate`]) with the one HP-GL tokenizer,
//!   never more than one instruction ahead of the one executing; each
//!   instruction is executed by the simulator's machine once the one
//!   before it is done;
//! * output instructions (`OA`, `OE`, `OS`, `OI`, `OC`, `OF`, `OH`, `OP`,
//!   `OW`) are answered when the parser executes them, after the moves
//!   before them;
//! * every answer goes out on the one line, after the one before it,
//!   each byte taking its time at the baud;
//! * an output request that comes while an earlier answer is still being
//!   sent is refused as the real plotter refuses it (`ESC.E` then reports
//!   10 and its answer is lost), or queued ([`super::OutputOverlap`]);
//! * a pause (VIEW pressed, paper lever raised, a jam) stops parsing and
//!   drawing while device-control instructions are still answered, and
//!   `ESC.O` says why (7470A interfacing manual, `ESC.O`: 8 buffer empty,
//!   16 VIEW pressed, 32 paper lever and pinch wheels raised).

use std::collections::VecDeque;

use super::device::Firmware;
use super::wire::{Reset, Wire};
use super::{OutputOverlap, PauseKind};
use crate::device::DeviceProfile;
use crate::protocol::hpgl::{
    ACK, At, ENQ, EscLexer, EscStep, IO_ERROR_OVERLAP, Lexer, STATUS_EMPTY, STATUS_LEVER,
    STATUS_VIEW, Token, XOFF, XON,
};
use crate::sim::hpgl::HpglPlotter;
use crate::sim::{SimReport, default_placement};

/// The HP-GL output instructions: answered when the parser executes them.
const OUTPUT: &[&[u8; 2]] = &[
    b"OA", b"OC", b"OE", b"OF", b"OH", b"OI", b"OP", b"OS", b"OW",
];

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
    /// Seconds to parse one byte.
    parse_time: f64,
    /// When the parser has finished the byte before.
    parse_free: f64,
    /// When the last instruction parsed starts executing: the parser reads
    /// no further before then (it holds one instruction ahead).
    held_until: f64,
    /// The model's id for `OI`.
    model: String,
}

/// A pause of the plotter (VIEW, paper lever, jam): from, until.
#[derive(Debug, Clone, Copy)]
struct Pause {
    kind: PauseKind,
    from: f64,
    until: f64,
}

/// The output side: answers waiting for their time, when the last one
/// sent is done, and what an overlapping request gets.
#[derive(Debug)]
struct Output {
    overlap: OutputOverlap,
    /// Output instructions' answers, and when each is ready (once the
    /// moves before the instruction are done).
    pending: VecDeque<(f64, Vec<u8>)>,
    /// When the last answer sent has left the plotter.
    busy_until: f64,
    /// The error `ESC.E` reports.
    io_error: u32,
}

impl Output {
    /// Whether a request made at `t` is refused: another answer is
    /// pending or still on the line. and overlaps are refused.
    fn refuses(&mut self, w: &mut Wire, t: f64, what: &str) -> bool {
        let busy = !self.pending.is_empty() || t < self.busy_until;
        if busy && self.overlap == OutputOverlap::Refused {
            self.io_error = IO_ERROR_OVERLAP;
            w.fired.push(format!(
                "{what} refused at {t:.4} s: another answer was still pending (ESC.E 10)"
            ));
            return true;
        }
        false
    }

    /// A device-control answer, made at `t`: on the line.at once.
    fn answer_now(&mut self, w: &mut Wire, t: f64, bytes: &[u8], what: &str) {
        if !self.refuses(w, t, what) {
            self.busy_until = self.busy_until.max(w.reply(t, bytes));
        }
    }

    /// An output instruction parsed at `t`, answered at `ready`.
    fn request(&mut self, w: &mut Wire, t: f64, ready: f64, bytes: Vec<u8>, what: &str) {
        if !self.refuses(w, t, what) {
            self.pending.push_back((ready, bytes));
        }
    }

    /// Send the answers ready by `now`; when the last one sent is done.
    fn flush(&mut self, w: &mut Wire, now: f64) -> Option<f64> {
        let mut last = None;
        while self.pending.front().is_some_and(|p| p.0 <= now) {
            let Some((ready, bytes)) = self.pending.pop_front() else {
                break;
            };
            let done = w.reply(ready, &bytes);
            self.busy_until = self.busy_until.max(done);
            last = Some(done);
        }
        last
    }
}

/// The plotter's own state.
#[derive(Debug)]
pub(super) struct Hpgl {
    /// Device-control sequences on arrival.
    esc: EscLexer,
    /// The parser of the buffer.
    lexer: Lexer,
    exec: Exec,
    out: Output,
    /// Xon/Xoff: (threshold, the free room at which XON is sent).
    xon_xoff: Option<(usize, usize)>,
    xoff_char_set: bool,
    xon_char_set: bool,
    xoff_sent: bool,
    enq_block: Option<usize>,
    enq_pending: bool,
    /// The injected pause, once it has begun.
    pause: Option<Pause>,
}

impl Hpgl {
    pub fn new(profile: &DeviceProfile, opts: &super::SimOptions) -> Self {
        let rate = if opts.parse_rate.is_finite() && opts.parse_rate > 0.0 {
            opts.parse_rate
        } else {
            super::DEFAULT_PARSE_RATE
        };
        Hpgl {
            esc: EscLexer::new(),
            lexer: Lexer::new(),
            exec: Exec {
                machine: HpglPlotter::new(profile, default_placement(profile)),
                raw: Vec::new(),
                raw_start: 0,
                hpgl_error: 0,
                parse_time: 1.0 / rate,
                parse_free: 0.0,
                held_until: 0.0,
                model: profile
                    .model
                    .split_whitespace()
                    .last()
                    .unwrap_or("7475A")
                    .to_string(),
            },
            out: Output {
                overlap: opts.overlap,
                pending: VecDeque::new(),
                busy_until: 0.0,
                io_error: 0,
            },
            xon_xoff: None,
            xoff_char_set: false,
            xon_char_set: false,
            xoff_sent: false,
            enq_block: None,
            enq_pending: false,
            pause: None,
        }
    }

    /// The pause in force at `t`, if any.
    fn paused_at(&self, t: f64) -> Option<Pause> {
        self.pause.filter(|p| p.from <= t && t < p.until)
    }

    /// `ESC.O`: buffer empty, VIEW pressed, paper lever raised.
    fn status(&self, w: &Wire, t: f64) -> u32 {
        let empty = if w.input.is_empty() { STATUS_EMPTY } else { 0 };
        let paused = match self.paused_at(t).map(|p| p.kind) {
            Some(PauseKind::View) => STATUS_VIEW,
            Some(PauseKind::PaperLever) => STATUS_LEVER,
            Some(PauseKind::Jam) | None => 0,
        };
        empty + paused
    }

    fn device_control(&mut self, w: &mut Wire, letter: u8, params: &[u8], t: f64) {
        let text = String::from_utf8_lossy(params).to_string();
        let p: Vec<Option<usize>> = text.split(';').map(|s| s.trim().parse().ok()).collect();
        let at = |i: usize| p.get(i).copied().flatten();
        match letter {
            b'B' => {
                let f = format!("{}\r", w.free());
                self.out.answer_now(w, t, f.as_bytes(), "ESC.B");
            }
            b'E' => {
                // Read before the request itself can set it.
                let f = format!("{}\r", self.out.io_error);
                if !self.out.refuses(w, t, "ESC.E") {
                    self.out.io_error = 0;
                    self.out.answer_now(w, t, f.as_bytes(), "ESC.E");
                }
            }
            b'L' => {
                let f = format!("{}\r", w.cap);
                self.out.answer_now(w, t, f.as_bytes(), "ESC.L");
            }
            b'O' => {
                let f = format!("{}\r", self.status(w, t));
                self.out.answer_now(w, t, f.as_bytes(), "ESC.O");
            }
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

    /// Start the injected pause once its byte count is reached.
    fn maybe_pause(&mut self, w: &mut Wire, t: f64) {
        let f = &w.opts.faults;
        if self.pause.is_some() || f.pause_after.is_none_or(|n| w.received < n) {
            return;
        }
        let until = f
            .pause_ms
            .map_or(f64::INFINITY, |ms| t + ms as f64 / 1000.0 * w.opts.speed);
        let kind = f.pause_kind;
        w.fired
            .push(format!("pause ({kind:?}) after {} bytes", w.received));
        self.pause = Some(Pause {
            kind,
            from: t,
            until,
        });
    }
}

impl Exec {
    /// A token the parser completed at `t`.
    fn token(&mut self, w: &mut Wire, out: &mut Output, tok: &Token<'_>, t: f64) {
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
        // Executed once the instruction before it is done.
        let start = t.max(w.exec_free);
        self.held_until = start;
        if OUTPUT.contains(&&mnemonic) {
            w.exec_free = start;
            let what = String::from_utf8_lossy(&mnemonic).to_string();
            w.outputs.push((what.clone(), w.executed.len()));
            let answer = match &mnemonic {
                b"OE" => {
                    let e = self.hpgl_error;
                    self.hpgl_error = 0;
                    format!("{e}\r")
                }
                b"OS" => format!("{}\r", 8 + 16 + if self.hpgl_error > 0 { 32 } else { 0 }),
                b"OI" => format!("{}\r", self.model),
                b"OF" => "40,40\r".to_string(),
                b"OA" | b"OC" => "0,0,0\r".to_string(),
                _ => "0,0,10000,7500\r".to_string(),
            };
            out.request(w, t, start, answer.into_bytes(), &what);
        } else {
            w.executed.extend_from_slice(&bytes);
            let d = self.machine.execute(tok).seconds;
            w.execute_for(start, d);
        }
    }
}

impl Firmware for Hpgl {
    fn receive(&mut self, w: &mut Wire, b: u8, t: f64) {
        if w.halted {
            // Reset for good: it takes nothing more.
            return;
        }
        // The parser first catches up with the time this byte arrives, so
        // that answers go on the line.in the order they are made.
        self.execute(w, t);
        self.maybe_pause(w, t);
        let here = At { offset: 0, line: 1 };
        let control = match self.esc.feed(b, here) {
            EscStep::NotMine => None,
            EscStep::Pending => return,
            EscStep::Control { letter, params, .. } => Some((letter, params.to_vec())),
            EscStep::Error { error, .. } => {
                self.out.io_error = u32::from(error.number().1);
                return;
            }
        };
        if let Some((letter, params)) = control {
            return self.device_control(w, letter, &params, t);
        }
        match b {
            ENQ if self.enq_block.is_some() => {
                if w.free() >= self.enq_block.unwrap_or(0) {
                    w.control(t, ACK);
                } else {
                    self.enq_pending = true;
                }
            }
            _ => {
                if !w.push_input(b, t) {
                    self.out.io_error = 16;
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
                w.control(t, XOFF);
            } else if self.xoff_sent && free >= on.min(w.cap) {
                self.xoff_sent = false;
                w.control(t, XON);
            }
        }
        if self.enq_pending && w.free() >= self.enq_block.unwrap_or(0) {
            self.enq_pending = false;
            w.control(t, ACK);
        }
    }

    fn execute(&mut self, w: &mut Wire, now: f64) {
        if w.halted {
            return;
        }
        // The plotter parses its buffer a byte at a time, one instruction
        // ahead of the one executing; a complete instruction is executed
        // once the one before it is done.
        loop {
            if let Some(done) = self.out.flush(w, now)
                && self.out.overlap == OutputOverlap::Queued
            {
                // This model's executor waits for its answer to be sent.
                w.exec_free = w.exec_free.max(done);
                self.exec.held_until = self.exec.held_until.max(done);
            }
            if self.out.overlap == OutputOverlap::Queued && !self.out.pending.is_empty() {
                return;
            }
            let Some(&(b, arrived)) = w.input.front() else {
                return;
            };
            let mut t0 = self.exec.parse_free.max(arrived).max(self.exec.held_until);
            if let Some(p) = self.paused_at(t0) {
                t0 = p.until;
            }
            if !t0.is_finite() {
                return;
            }
            let t = t0 + self.exec.parse_time;
            if t > now {
                return;
            }
            w.input.pop_front();
            self.exec.parse_free = t;
            self.exec.raw.push(b);
            let Hpgl {
                lexer, exec, out, ..
            } = self;
            lexer.feed(b, &mut |tok| exec.token(w, out, &tok, t));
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
        self.out.pending.clear();
        self.out.busy_until = t;
        self.out.io_error = 0;
        self.exec.parse_free = t;
        self.exec.held_until = t;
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

    fn profile() -> DeviceProfile {
        DeviceRegistry::builtin()
            .unwrap()
            .get("hp7475a")
            .unwrap()
            .clone()
    }

    /// Feed `bytes` one per byte time at the profile's baud, then let the
    /// plotter run to the end.
    fn feed(opts: SimOptions, bytes: &[u8]) -> (Wire, Box<Hpgl>) {
        let p = profile();
        let mut w = Wire::new(opts.clone(), p.serial.buffer_bytes, p.serial.baud);
        let mut h = Box::new(Hpgl::new(&p, &opts));
        for (i, &b) in bytes.iter().enumerate() {
            let t = (i + 1) as f64 * w.byte_time;
            if w.arrive(t) {
                h.receive(&mut w, b, t);
            }
            h.after_receive(&mut w, t);
        }
        h.execute(&mut w, f64::INFINITY);
        (w, h)
    }

    fn replies(w: &Wire) -> Vec<String> {
        w.out
            .iter()
            .map(|o| String::from_utf8_lossy(&o.1).to_string())
            .collect()
    }

    #[test]
    fn device_control_is_answered_on_arrival_output_on_execution() {
        let p = profile();
        // A slow parser: nothing is parsed by the time ESC.B arrives.
        let opts = SimOptions {
            parse_rate: 1.0,
            overlap: OutputOverlap::Queued,
            ..SimOptions::default()
        };
        let (w, h) = feed(opts, b"IN;SP1;\x1b.BPU100,100;PD200,200;OA;OE;");
        let free = format!("{}\r", p.serial.buffer_bytes - 7);
        assert_eq!(replies(&w), [free.as_str(), "0,0,0\r", "0\r"]);
        // ESC.B is answered as it arrives: 10 bytes in, and its 5 bytes later
        // on the line.
        assert!((w.out[0].0 - (10.0 + 5.0) * w.byte_time).abs() < 1e-9);
        // The OA answer comes after the moves before it, each parsed at one
        // byte a second.
        assert!(w.out[1].0 > 27.0 && w.out[1].0 >= w.busy);
        assert_eq!(w.executed, b"IN;SP1;PU100,100;PD200,200;");
        assert_eq!(w.commands, 6);
        let (_, report) = h.finish(&w);
        assert_eq!(report.record.strokes.len(), 1);
        assert_eq!(report.bytes, w.executed.len());
        assert_eq!(report.commands, 4);
    }

    #[test]
    fn answers_share_one_line_at_the_baud() {
        let opts = SimOptions {
            overlap: OutputOverlap::Queued,
            ..SimOptions::default()
        };
        let (w, _) = feed(opts, b"IN;OA;OE;OI;");
        assert_eq!(replies(&w), ["0,0,0\r", "0\r", "7475A\r"]);
        // Each answer starts only when the one before has been sent.
        for k in 1..w.out.len() {
            let len = w.out[k].1.len() as f64;
            assert!(w.out[k].0 - w.out[k - 1].0 >= len * w.byte_time - 1e-12);
        }
    }

    #[test]
    fn an_output_request_overlapping_an_answer_is_refused_with_io_error_10() {
        // As the 7475A: OE comes while OA's answer is on the line.
        let opts = SimOptions {
            overlap: OutputOverlap::Refused,
            ..SimOptions::default()
        };
        let (w, _) = feed(opts.clone(), b"IN;OA;OE;");
        assert_eq!(replies(&w), ["0,0,0\r"]);
        // ESC.E, once the OA answer is sent, reports it (and clears it).
        let (w, _) = feed(opts, b"IN;OA;OE;..........\x1b.E..........\x1b.E");
        let r = replies(&w);
        assert_eq!(r[0], "0,0,0\r");
        assert_eq!(&r[1..], ["10\r", "0\r"]);
    }

    #[test]
    fn a_pause_holds_the_parser_and_esc_o_says_why() {
        let opts = SimOptions {
            speed: 1.0,
            faults: crate::simdev::Faults {
                pause_after: Some(4),
                pause_ms: None,
                pause_kind: PauseKind::PaperLever,
                ..Default::default()
            },
            ..SimOptions::default()
        };
        let (w, _) = feed(opts, b"IN;PU100,100;PD200,200;\x1b.O");
        // Nothing after the fourth byte is parsed; ESC.O: buffer not
        // empty, paper lever raised.
        assert_eq!(w.executed, b"IN;");
        assert_eq!(replies(&w), ["32\r"]);
    }
}
