//! HP-GL/1 interpreter for the simulated plotter, one instruction at a
//! time ([`HpglPlotter`]).
//!
//! The bytes are read by the one HP-GL tokenizer
//! ([`crate::protocol::hpgl`]); this executes its tokens. Errors follow the
//! 7470A list: 1 instruction not recognised (or an unpaired letter), 2 wrong
//! number of parameters (an odd count in PU/PD/PA/PR: the pairs before it
//! are still plotted), 3 parameter out of range or illegal character (the
//! instruction is ignored); device-control `ESC .` sequences are not
//! HP-GL and are skipped (I/O errors 11 and 12 for bad ones).

use glam::{DVec2, DVec3};

use super::motion::Recorder;
use super::{DeviceCode, DeviceMessage, SimReport, Step};
use crate::device::{self, DeviceProfile, Placement};
use crate::protocol::hpgl::{At, Instruction, Lexer, MAX_COORDINATE, Token};

/// Instructions the simulator accepts but does not draw.
const NOT_DRAWN: &[&[u8; 2]] = &[
    b"CI", b"AA", b"AR", b"EA", b"ER", b"RA", b"RR", b"WG", b"EW", b"FT", b"PT", b"UC", b"XT",
    b"YT",
];
/// Instructions with no effect on the drawing here (setup and output).
const NO_EFFECT: &[&[u8; 2]] = &[
    b"OA", b"OC", b"OD", b"OE", b"OF", b"OG", b"OH", b"OI", b"OL", b"OO", b"OP", b"OS", b"OW",
    b"LT", b"CS", b"CA", b"SS", b"SA", b"SI", b"SR", b"SL", b"DI", b"DR", b"TL", b"CP", b"SM",
    b"CT", b"VA", b"VN", b"DC", b"DP", b"IM", b"IW", b"PS", b"RO", b"AS", b"FS", b"GM", b"KY",
    b"NR", b"EC", b"CV", b"BF", b"PB", b"LO", b"ES",
];

/// The simulated HP-GL plotter: executes one token at a time
/// ([`HpglPlotter::execute`]) or the bytes it is fed ([`HpglPlotter::feed`]).
#[derive(Debug)]
pub struct HpglPlotter {
    lexer: Lexer,
    state: Hpgl,
}

#[derive(Debug)]
struct Hpgl {
    rec: Recorder,
    profile: DeviceProfile,
    relative: bool,
    draw_speed: f64,
    /// P1, P2 (plotter units) and, when scaling is on, the user window.
    p1: DVec2,
    p2: DVec2,
    scale: Option<[f64; 4]>,
    messages: Vec<DeviceMessage>,
    commands: usize,
}

impl HpglPlotter {
    /// A plotter for `profile` on the paper of `placement`, just switched on.
    pub fn new(profile: &DeviceProfile, placement: Placement) -> Self {
        let clip = placement.clip;
        HpglPlotter {
            lexer: Lexer::new(),
            state: Hpgl {
                rec: Recorder::new(profile, placement),
                profile: profile.clone(),
                relative: false,
                draw_speed: profile.motion.draw_speed_mm_s,
                p1: clip.min,
                p2: clip.max,
                scale: None,
                messages: Vec::new(),
                commands: 0,
            },
        }
    }

    /// Switched off and on again: the state `IN` gives (defaults, pen up)
    /// and an empty parser; what was drawn stays on the paper.
    pub fn switch_on(&mut self) {
        self.lexer = Lexer::new();
        self.state.defaults();
        self.state.rec.set_pen(false);
    }

    /// Lex and execute `bytes`; the seconds the instructions they completed
    /// take.
    pub fn feed(&mut self, bytes: &[u8]) -> f64 {
        let HpglPlotter { lexer, state } = self;
        let mut t = 0.0;
        lexer.feed_all(bytes, &mut |tok| t += state.execute(&tok).seconds);
        t
    }

    /// The end of the input: the instruction under way, the clip note and the
    /// rest of the last chain of moves; their seconds.
    pub fn finish(&mut self) -> f64 {
        let HpglPlotter { lexer, state } = self;
        let mut t = 0.0;
        lexer.finish(&mut |tok| t += state.execute(&tok).seconds);
        t + self.end(self.lexer.here())
    }

    /// Execute one token (lexed elsewhere, e.g. by a device reading its
    /// buffer).
    pub fn execute(&mut self, tok: &Token<'_>) -> Step {
        self.state.execute(tok)
    }

    /// The end of the input at `at`: the clip note and the rest of the last
    /// chain; its seconds.
    pub fn end(&mut self, at: At) -> f64 {
        let h = &mut self.state;
        let before = h.rec.planner.charged();
        if h.rec.clip_events > 0 {
            let n = h.rec.clip_events;
            h.rec.clip_events = 0;
            h.msg(
                at.offset,
                at.line,
                DeviceCode::Note,
                format!("{n} pen-down move(s) crossed the hard-clip limits and were clipped"),
            );
        }
        h.rec.stop();
        h.rec.planner.charged() - before
    }

    /// Everything the plotter reported so far.
    pub fn messages(&self) -> &[DeviceMessage] {
        &self.state.messages
    }

    /// Instructions read so far.
    pub fn commands(&self) -> usize {
        self.state.commands
    }

    /// The operator's turn: a pause of the job that the device is not told
    /// of (no bytes), counted as the device's own pauses are.
    pub fn operator_pause(&mut self) {
        self.state.rec.stop();
        self.state.rec.record.pauses += 1;
    }

    /// The record so far, to add the operator's part to.
    pub(crate) fn record_mut(&mut self) -> &mut super::MotionRecord {
        &mut self.state.rec.record
    }

    /// The operator put in the next sheet (no sheet feeder).
    pub fn next_sheet(&mut self) {
        self.state.rec.new_sheet();
    }

    /// What it did, as a report over the bytes it was fed.
    pub fn report(self) -> SimReport {
        let h = self.state;
        SimReport::of(h.rec, h.messages, self.lexer.position(), h.commands)
    }
}

impl Hpgl {
    fn msg(&mut self, at: usize, line: usize, code: DeviceCode, text: String) {
        self.messages.push(DeviceMessage {
            offset: at,
            line,
            code,
            text,
        });
    }

    fn execute(&mut self, tok: &Token<'_>) -> Step {
        let before = self.rec.planner.charged();
        let first = self.messages.len();
        match tok {
            Token::Instruction(i) => {
                self.commands += 1;
                self.instruction(i);
            }
            Token::Label {
                at, text_offset, ..
            } => {
                self.commands += 1;
                self.msg(
                    *text_offset,
                    at.line,
                    DeviceCode::Note,
                    "LB label accepted but not drawn by the simulator".into(),
                );
            }
            Token::Error { at, error } => {
                let code = match error.number() {
                    (false, n) => DeviceCode::Hpgl(n),
                    (true, n) => DeviceCode::HpglIo(n),
                };
                self.msg(at.offset, at.line, code, error.to_string());
            }
            Token::DeviceControl { .. } | Token::Separator { .. } => {}
        }
        Step {
            seconds: self.rec.planner.charged() - before,
            messages: first..self.messages.len(),
        }
    }

    fn instruction(&mut self, i: &Instruction<'_>) {
        let (m, at, line) = (i.mnemonic, i.at.offset, i.at.line);
        let name = i.name();
        if m == *b"DT" {
            // The lexer took the terminator.
            return;
        }
        if i.bad_params {
            return self.msg(
                at,
                line,
                DeviceCode::Hpgl(3),
                format!("{name}: parameter out of range or illegal character"),
            );
        }
        let params = i.params;
        let n = params.len();
        match &m {
            b"IN" => {
                self.defaults();
                self.rec.set_pen(false);
            }
            b"DF" => self.defaults(),
            b"SP" => {
                let pen = params.first().copied().unwrap_or(0.0);
                if n > 1 {
                    return self.msg(
                        at,
                        line,
                        DeviceCode::Hpgl(2),
                        "SP takes one parameter".into(),
                    );
                }
                if pen < 0.0 || pen.trunc() > f64::from(self.profile.pens) {
                    return self.msg(
                        at,
                        line,
                        DeviceCode::Hpgl(3),
                        format!("SP {pen}: no such pen"),
                    );
                }
                self.rec.stop();
                if self.rec.select_pen(pen.trunc() as u32)
                    && let device::Machine::Hpgl(device::HpglMachine { pen_change_s, .. }) =
                        self.profile.machine
                {
                    self.rec.dwell(pen_change_s);
                    // Storing the pen (SP0) is no change of pen.
                    if pen.trunc() >= 1.0 {
                        self.rec.record.pen_change_s += pen_change_s;
                    }
                }
            }
            b"PU" | b"PD" => {
                let down = m == *b"PD";
                self.pen(down);
                self.plot(at, line, &name, params);
            }
            b"PA" | b"PR" => {
                self.relative = m == *b"PR";
                self.plot(at, line, &name, params);
            }
            b"PG" | b"AF" | b"AH" if self.profile.sheet_feeder => {
                self.rec.new_sheet();
            }
            b"VS" => match params.first().copied() {
                None => self.draw_speed = self.profile.motion.draw_speed_mm_s,
                Some(v) if v > 0.0 && v <= 128.0 => {
                    self.draw_speed = (v * 10.0).min(self.profile.motion.draw_speed_mm_s)
                }
                Some(v) => self.msg(
                    at,
                    line,
                    DeviceCode::Hpgl(3),
                    format!("VS {v}: out of range"),
                ),
            },
            b"IP" => match n {
                0 => {
                    self.p1 = self.rec.clip.min;
                    self.p2 = self.rec.clip.max;
                }
                2 | 4 => {
                    let old = self.p2 - self.p1;
                    self.p1 = DVec2::new(params[0], params[1]);
                    self.p2 = if n == 4 {
                        DVec2::new(params[2], params[3])
                    } else {
                        self.p1 + old
                    };
                }
                _ => self.msg(
                    at,
                    line,
                    DeviceCode::Hpgl(2),
                    "IP takes 0, 2 or 4 parameters".into(),
                ),
            },
            b"SC" => match n {
                0 => self.scale = None,
                4 if params[0] != params[1] && params[2] != params[3] => {
                    self.scale = Some([params[0], params[1], params[2], params[3]]);
                }
                4 => self.msg(
                    at,
                    line,
                    DeviceCode::Hpgl(3),
                    "SC: empty user window".into(),
                ),
                _ => self.msg(
                    at,
                    line,
                    DeviceCode::Hpgl(2),
                    "SC takes 0 or 4 parameters".into(),
                ),
            },
            _ if NOT_DRAWN.contains(&&m) => self.msg(
                at,
                line,
                DeviceCode::Note,
                format!("{name} accepted but not drawn by the simulator"),
            ),
            _ if NO_EFFECT.contains(&&m) => {
                if m == *b"OA" {
                    self.rec.stop();
                }
            }
            _ => self.msg(
                at,
                line,
                DeviceCode::Hpgl(1),
                format!("instruction '{name}' not recognised"),
            ),
        }
    }

    fn defaults(&mut self) {
        self.relative = false;
        self.scale = None;
        self.draw_speed = self.profile.motion.draw_speed_mm_s;
        self.p1 = self.rec.clip.min;
        self.p2 = self.rec.clip.max;
    }

    fn pen(&mut self, down: bool) {
        if down == self.rec.pen_down {
            return;
        }
        self.rec.stop();
        self.rec.set_pen(down);
        let d = if down {
            self.profile.pen().down_delay_s()
        } else {
            self.profile.pen().up_delay_s()
        };
        self.rec.dwell(d);
    }

    /// Move through the parameter pairs with the current pen and mode.
    fn plot(&mut self, at: usize, line: usize, name: &str, params: &[f64]) {
        let n = params.len();
        let pairs = n / 2;
        for k in 0..pairs {
            let (x, y) = (params[2 * k], params[2 * k + 1]);
            let target = self.target(x, y);
            if target.x.abs() > MAX_COORDINATE || target.y.abs() > MAX_COORDINATE {
                self.msg(
                    at,
                    line,
                    DeviceCode::Hpgl(6),
                    format!("{name}: position overflow"),
                );
                return;
            }
            let (v, a) = if self.rec.pen_down {
                (self.draw_speed, self.profile.motion.draw_accel_mm_s2)
            } else {
                (
                    self.profile.motion.travel_speed_mm_s,
                    self.profile.motion.travel_accel_mm_s2,
                )
            };
            self.rec.move_to(DVec3::new(target.x, target.y, 0.0), v, a);
        }
        if n % 2 == 1 {
            self.msg(
                at,
                line,
                DeviceCode::Hpgl(2),
                format!("{name}: odd number of coordinates"),
            );
        }
    }

    fn target(&self, x: f64, y: f64) -> DVec2 {
        let mut d = DVec2::new(x, y);
        if let Some([x0, x1, y0, y1]) = self.scale {
            let k = DVec2::new(
                (self.p2.x - self.p1.x) / (x1 - x0),
                (self.p2.y - self.p1.y) / (y1 - y0),
            );
            d = if self.relative {
                d * k
            } else {
                self.p1 + (d - DVec2::new(x0, y0)) * k
            };
        }
        let here = self.rec.pos.truncate();
        let t = if self.relative { here + d } else { d };
        // Plotter units are integers: the firmware rounds user units.
        if self.scale.is_some() { t.round() } else { t }
    }
}
