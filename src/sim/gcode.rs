//! G-code interpreter for the simulated plotter, Grbl 1.1 or Marlin, one
//! line at a time ([`GcodePlotter`]; lines and words read by
//! [`crate::protocol::gcode`], Marlin frames by [`crate::protocol::marlin`]).
//!
//! Grbl, as `protocol.c`/`gcode.c` read a line: whitespace and `(…)`/`;`
//! comments are dropped, letters upper-cased; more than 79 kept characters
//! is `error:11`; a letter without a number `error:2`; a non-letter where a
//! word should start `error:1`; an unknown G/M code or word letter
//! `error:20`; a repeated word `error:25`; two motion codes `error:21`;
//! `G1` with no feed ever set `error:22`; a target outside the machine
//! travel raises `ALARM:2` and locks the machine (`error:9`) until `$X`.
//! Marlin: `N…*cs` line numbers and checksums are checked, unknown
//! commands are echoed and skipped, moves outside the travel are clamped
//! (software endstops).
//!
//! Pen state follows the profile's mechanism: a spindle servo is down when
//! its S value is nearer the profile's down value, a Z pen when Z is below
//! the midpoint of its up and down heights, an `M280` servo when its angle
//! is nearer the down angle.

use glam::DVec3;

use super::grbl::GrblReader;
use super::marlin::MarlinReader;
use super::motion::Recorder;
use super::{DeviceCode, DeviceMessage, SimReport, Step};
use crate::device::{
    DeviceProfile, Dialect, GcodePen, GcodeSpec, Placement, ServoPen, SpindlePen, ZPen,
};
use crate::protocol::gcode::Word;
use crate::protocol::grbl::{alarm, error};

/// The simulated G-code machine (Grbl or Marlin): executes one line at a
/// time ([`GcodePlotter::line`]) or the bytes it is fed
/// ([`GcodePlotter::feed`]).
#[derive(Debug)]
pub struct GcodePlotter {
    state: Gcode,
    reader: Reader,
    /// The line under way (fed without its newline yet).
    pending: Vec<u8>,
    /// Bytes fed, newlines fed, lines executed.
    fed: usize,
    newlines: usize,
    commands: usize,
    words: Vec<Word>,
}

/// The machine state Grbl and Marlin share.
#[derive(Debug)]
pub(super) struct Gcode {
    profile: DeviceProfile,
    dialect: Dialect,
    pen: GcodePen,
    pub(super) rec: Recorder,
    pub(super) messages: Vec<DeviceMessage>,
    /// Position in work coordinates = machine - offset.
    offset: DVec3,
    absolute: bool,
    inches: bool,
    motion: u8,
    feed: Option<f64>,
    spindle_on: bool,
    spindle_s: f64,
    servo_angle: Option<f64>,
}

impl GcodePlotter {
    /// A machine for `profile`, whose G-code machine is `gcode`
    /// ([`DeviceProfile::gcode`]), on the paper of `placement`, just
    /// switched on.
    pub fn new(profile: &DeviceProfile, gcode: GcodeSpec, placement: Placement) -> Self {
        let dialect = gcode.dialect;
        GcodePlotter {
            reader: match dialect {
                Dialect::Grbl => Reader::Grbl(GrblReader::default()),
                Dialect::Marlin => Reader::Marlin(MarlinReader::default()),
            },
            state: Gcode {
                profile: profile.clone(),
                dialect,
                pen: gcode.pen,
                rec: Recorder::new(profile, placement),
                messages: Vec::new(),
                offset: DVec3::ZERO,
                absolute: true,
                inches: false,
                motion: 0,
                feed: None,
                spindle_on: false,
                spindle_s: 0.0,
                servo_angle: None,
            },
            pending: Vec::new(),
            fed: 0,
            newlines: 0,
            commands: 0,
            words: Vec::with_capacity(8),
        }
    }

    /// Execute the lines `bytes` complete (a line ends at `\n`); their
    /// seconds.
    pub fn feed(&mut self, bytes: &[u8]) -> f64 {
        let mut t = 0.0;
        let mut rest = bytes;
        while let Some(p) = rest.iter().position(|&b| b == b'\n') {
            let at = self.fed - self.pending.len();
            self.fed += p + 1;
            let line = self.newlines + 1;
            self.newlines += 1;
            t += if self.pending.is_empty() {
                self.line(&rest[..p], at, line).seconds
            } else {
                let mut raw = std::mem::take(&mut self.pending);
                raw.extend_from_slice(&rest[..p]);
                let s = self.line(&raw, at, line).seconds;
                raw.clear();
                self.pending = raw;
                s
            };
            rest = &rest[p + 1..];
        }
        self.fed += rest.len();
        self.pending.extend_from_slice(rest);
        t
    }

    /// The end of the input: a last line without a newline, the note on
    /// pen-down moves off the paper, the rest of the last chain; their
    /// seconds.
    pub fn finish(&mut self) -> f64 {
        let before = self.state.rec.planner.charged();
        if !self.pending.is_empty() {
            let raw = std::mem::take(&mut self.pending);
            let at = self.fed - raw.len();
            self.line(&raw, at, self.newlines + 1);
        }
        let g = &mut self.state;
        if g.rec.clip_events > 0 {
            let k = g.rec.clip_events;
            g.rec.clip_events = 0;
            g.messages.push(DeviceMessage {
                offset: self.fed,
                line: self.newlines + 1,
                code: DeviceCode::Note,
                text: format!("{k} pen-down move(s) left the paper's drawing area"),
            });
        }
        g.rec.stop();
        g.rec.planner.charged() - before
    }

    /// Execute one line (`raw`, without its newline; a `\r` at its end is
    /// dropped) found at byte `offset`, 1-based `line`.
    pub fn line(&mut self, raw: &[u8], offset: usize, line: usize) -> Step {
        let raw = raw.strip_suffix(b"\r").unwrap_or(raw);
        let g = &mut self.state;
        let before = g.rec.planner.charged();
        let first = g.messages.len();
        self.commands += 1;
        let result = match &mut self.reader {
            Reader::Grbl(r) => r.line(g, raw, &mut self.words),
            Reader::Marlin(r) => r.line(g, raw, &mut self.words),
        };
        if let Err((code, text)) = result {
            g.messages.push(DeviceMessage {
                offset,
                line,
                code,
                text,
            });
        }
        Step {
            seconds: g.rec.planner.charged() - before,
            messages: first..g.messages.len(),
        }
    }

    /// Everything the machine reported so far.
    pub fn messages(&self) -> &[DeviceMessage] {
        &self.state.messages
    }

    /// Lines executed so far.
    pub fn commands(&self) -> usize {
        self.commands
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
        let g = self.state;
        SimReport::of(g.rec, g.messages, self.fed, self.commands)
    }
}

/// A line's outcome: the error the device reports for it, if any.
pub(super) type LineResult = Result<(), (DeviceCode, String)>;

/// A Grbl `error:N` with `text`.
pub(super) fn grbl(code: u8, text: &str) -> (DeviceCode, String) {
    (DeviceCode::Grbl(code), text.to_string())
}

/// The dialect's reader of lines, with the state only it keeps.
#[derive(Debug)]
enum Reader {
    Grbl(GrblReader),
    Marlin(MarlinReader),
}

impl Gcode {
    /// Execute one parsed line (the parts Grbl and Marlin share).
    pub(super) fn execute(&mut self, words: &[Word]) -> LineResult {
        let grbl_d = self.dialect == Dialect::Grbl;
        let unsupported = |w: &Word| -> (DeviceCode, String) {
            let text = format!("unsupported command {}{}", w.letter as char, w.value);
            if grbl_d {
                (DeviceCode::Grbl(error::UNSUPPORTED_COMMAND), text)
            } else {
                (
                    DeviceCode::MarlinUnknown,
                    format!("Unknown command: \"{}{}\"", w.letter as char, w.value),
                )
            }
        };
        let mut motion: Option<u8> = None;
        let mut non_modal: Option<f64> = None;
        let mut m_codes: Vec<u32> = Vec::new();
        let (mut x, mut y, mut z) = (None, None, None);
        let (mut f, mut p, mut s, mut i_, mut j_) = (None, None, None, None, None);
        let mut seen = [false; 26];
        for w in words {
            match w.letter {
                b'G' => {
                    let code = (w.value * 10.0).round() as i64;
                    match code {
                        0 | 10 | 20 | 30 if motion.is_some() && grbl_d => {
                            return Err(grbl(
                                error::MODAL_GROUP_VIOLATION,
                                "modal group violation",
                            ));
                        }
                        0 | 10 | 20 | 30 => motion = Some((code / 10) as u8),
                        40 | 280 | 920 | 100 | 300 | 530 | 281 | 301 | 921 => {
                            non_modal = Some(code as f64 / 10.0)
                        }
                        900 => self.absolute = true,
                        910 => self.absolute = false,
                        200 if grbl_d => self.inches = true,
                        210 => self.inches = false,
                        170 | 180 | 190 | 400 | 490 | 540 | 550 | 560 | 570 | 580 | 590 | 610
                        | 800 | 911 | 930 | 940 | 431 => {}
                        _ => return Err(unsupported(w)),
                    }
                }
                b'M' => {
                    let code = w.value.round() as u32;
                    let known = if grbl_d {
                        matches!(code, 0 | 1 | 2 | 30 | 3 | 4 | 5 | 7 | 8 | 9 | 56)
                    } else {
                        let spindle =
                            matches!(self.pen, GcodePen::Spindle(_)) && matches!(code, 3..=5);
                        spindle
                            || matches!(
                                code,
                                0 | 1
                                    | 17
                                    | 18
                                    | 84
                                    | 82
                                    | 83
                                    | 105
                                    | 106
                                    | 107
                                    | 110
                                    | 111
                                    | 114
                                    | 115
                                    | 117
                                    | 119
                                    | 280
                                    | 400
                                    | 420
                                    | 500..=503
                            )
                    };
                    if !known || w.value.fract() != 0.0 {
                        return Err(unsupported(w));
                    }
                    m_codes.push(code);
                }
                b'T' if !grbl_d => {}
                letter => {
                    let k = usize::from(letter - b'A');
                    if grbl_d
                        && !matches!(
                            letter,
                            b'F' | b'I'
                                | b'J'
                                | b'K'
                                | b'L'
                                | b'N'
                                | b'P'
                                | b'R'
                                | b'S'
                                | b'T'
                                | b'X'
                                | b'Y'
                                | b'Z'
                        )
                    {
                        return Err(unsupported(w));
                    }
                    if grbl_d && seen[k] {
                        return Err(grbl(error::WORD_REPEATED, "repeated word"));
                    }
                    seen[k] = true;
                    let v = Some(w.value);
                    match letter {
                        b'X' => x = v,
                        b'Y' => y = v,
                        b'Z' => z = v,
                        b'F' => f = v,
                        b'P' => p = v,
                        b'S' => s = v,
                        b'I' => i_ = v,
                        b'J' => j_ = v,
                        _ => {}
                    }
                }
            }
        }
        // Order of execution (Grbl gcode.c): feed, spindle, dwell, motion.
        let unit = if self.inches { 25.4 } else { 1.0 };
        if let Some(f) = f {
            if f < 0.0 {
                return Err(if grbl_d {
                    grbl(error::NEGATIVE_VALUE, "negative value")
                } else {
                    (DeviceCode::Marlin, "negative feed".into())
                });
            }
            // Grbl treats F0 as no feed (error:22 on G1); Marlin ignores F <= 0.
            if f > 0.0 {
                self.feed = Some(f * unit);
            } else if grbl_d {
                self.feed = None;
            }
        }
        if let Some(s) = s
            && !m_codes.contains(&280)
        {
            self.spindle_s = s;
        }
        for &m in &m_codes {
            match m {
                3 | 4 => {
                    self.rec.stop();
                    self.spindle_on = true;
                }
                5 => {
                    self.rec.stop();
                    self.spindle_on = false;
                }
                0 | 1 => {
                    self.rec.stop();
                    self.rec.record.pauses += 1;
                }
                2 | 30 => {
                    // Program end: Grbl restores G1 G90 and stops the spindle.
                    self.rec.stop();
                    self.absolute = true;
                    self.motion = 1;
                    self.spindle_on = false;
                }
                400 => self.rec.stop(),
                280 => {
                    if let (GcodePen::M280(ServoPen { servo, .. }), Some(pv), Some(sv)) =
                        (&self.pen, p, s)
                        && pv.round() as u32 == *servo
                    {
                        self.servo_angle = Some(sv);
                    }
                    // Marlin's M280 does not wait for the planner: the pen
                    // moves while earlier motion still runs. Writers must
                    // send M400 first; the model applies it at this point.
                }
                _ => {}
            }
        }
        self.update_servo_pen();
        if let Some(code) = non_modal {
            if code == 4.0 {
                let Some(pv) = p else {
                    return Err(if grbl_d {
                        grbl(error::VALUE_WORD_MISSING, "G4 needs P")
                    } else {
                        (DeviceCode::Marlin, "G4 needs P or S".into())
                    });
                };
                let secs = if grbl_d { pv } else { pv / 1000.0 };
                self.rec.dwell(secs.max(0.0));
                return Ok(());
            }
            if code == 92.0 {
                let w = self.rec.pos - self.offset;
                let target = DVec3::new(
                    x.map_or(w.x, |v| v * unit / self.profile.unit_mm),
                    y.map_or(w.y, |v| v * unit / self.profile.unit_mm),
                    z.map_or(w.z, |v| v * unit),
                );
                self.offset = self.rec.pos - target;
                return Ok(());
            }
            if code == 28.0 {
                let home = DVec3::new(0.0, 0.0, self.rec.pos.z);
                return self.move_machine(home, true);
            }
            return Ok(());
        }
        if let Some(m) = motion {
            self.motion = m;
        }
        if x.is_none() && y.is_none() && z.is_none() {
            return Ok(());
        }
        let rapid = self.motion == 0;
        if !rapid && self.feed.is_none() && grbl_d {
            return Err(grbl(error::UNDEFINED_FEED_RATE, "feed rate undefined"));
        }
        let cur = self.rec.pos - self.offset;
        let ax = |v: Option<f64>, c: f64, scale: f64, abs: bool| match v {
            Some(v) if abs => v * scale,
            Some(v) => c + v * scale,
            None => c,
        };
        let xy_scale = unit / self.profile.unit_mm;
        let target_w = DVec3::new(
            ax(x, cur.x, xy_scale, self.absolute),
            ax(y, cur.y, xy_scale, self.absolute),
            ax(z, cur.z, unit, self.absolute),
        );
        let target = target_w + self.offset;
        if self.motion == 2 || self.motion == 3 {
            return self.arc(
                target,
                i_.unwrap_or(0.0) * xy_scale,
                j_.unwrap_or(0.0) * xy_scale,
            );
        }
        self.move_machine(target, rapid)
    }

    fn update_servo_pen(&mut self) {
        let down = match &self.pen {
            GcodePen::Spindle(SpindlePen { down_s, up_s, .. }) => {
                let s = if self.spindle_on { self.spindle_s } else { 0.0 };
                let up = up_s.unwrap_or(0.0);
                self.spindle_on && (s - down_s).abs() < (s - up).abs()
            }
            GcodePen::M280(ServoPen {
                down_angle,
                up_angle,
                ..
            }) => self
                .servo_angle
                .is_some_and(|a| (a - down_angle).abs() < (a - up_angle).abs()),
            _ => return,
        };
        self.rec.set_pen(down);
    }

    /// Move in machine coordinates, checking the travel.
    fn move_machine(&mut self, mut target: DVec3, rapid: bool) -> LineResult {
        let m = &self.profile.motion;
        if let (Some(tx), Some(ty)) = (m.travel_x, m.travel_y) {
            let eps = 1e-9;
            let outside = target.x < tx[0] - eps
                || target.x > tx[1] + eps
                || target.y < ty[0] - eps
                || target.y > ty[1] + eps;
            if outside {
                match self.dialect {
                    Dialect::Grbl => {
                        // The Grbl reader raises the alarm.
                        self.rec.stop();
                        return Err((
                            DeviceCode::GrblAlarm(alarm::SOFT_LIMIT),
                            "soft limit: target exceeds machine travel".into(),
                        ));
                    }
                    Dialect::Marlin => {
                        target.x = target.x.clamp(tx[0], tx[1]);
                        target.y = target.y.clamp(ty[0], ty[1]);
                        self.messages.push(DeviceMessage {
                            offset: 0,
                            line: 0,
                            code: DeviceCode::Note,
                            text: "move clamped by software endstops".into(),
                        });
                    }
                }
            }
        }
        let cap = m.travel_speed_mm_s.max(m.draw_speed_mm_s);
        let (v, a) = if rapid {
            (m.travel_speed_mm_s, m.travel_accel_mm_s2)
        } else {
            let f = self.feed.unwrap_or(m.draw_speed_mm_s * 60.0) / 60.0;
            (
                f.min(cap),
                if self.rec.pen_down {
                    m.draw_accel_mm_s2
                } else {
                    m.travel_accel_mm_s2
                },
            )
        };
        if let GcodePen::Z(ZPen { down_z, up_z, .. }) = self.pen {
            let mid = (down_z + up_z) * 0.5;
            let (was, will) = (self.rec.pos.z <= mid, target.z <= mid);
            if was && !will {
                self.rec.set_pen(false);
            }
            self.rec.move_to(target, v, a);
            if !was && will {
                self.rec.set_pen(true);
            }
        } else {
            self.rec.move_to(target, v, a);
        }
        Ok(())
    }

    /// G2/G3 with centre offsets, flattened to 0.5 mm chords.
    fn arc(&mut self, target: DVec3, i: f64, j: f64) -> LineResult {
        let start = self.rec.pos;
        let c = start.truncate() + glam::DVec2::new(i, j);
        let r0 = (start.truncate() - c).length();
        let r1 = (target.truncate() - c).length();
        if r0 == 0.0 || (r0 - r1).abs() > 0.005 / self.profile.unit_mm + 0.002 * r0 {
            return Err(if self.dialect == Dialect::Grbl {
                grbl(error::INVALID_TARGET, "invalid arc target")
            } else {
                (DeviceCode::Marlin, "invalid arc".into())
            });
        }
        let a0 = (start.y - c.y).atan2(start.x - c.x);
        let mut a1 = (target.y - c.y).atan2(target.x - c.x);
        let cw = self.motion == 2;
        if cw && a1 >= a0 {
            a1 -= std::f64::consts::TAU;
        } else if !cw && a1 <= a0 {
            a1 += std::f64::consts::TAU;
        }
        let len = (a1 - a0).abs() * r0 * self.profile.unit_mm;
        let n = ((len / 0.5).ceil() as usize).clamp(1, 10_000);
        for k in 1..=n {
            let t = k as f64 / n as f64;
            let p = if k == n {
                target
            } else {
                let a = a0 + (a1 - a0) * t;
                DVec3::new(
                    c.x + r0 * a.cos(),
                    c.y + r0 * a.sin(),
                    start.z + (target.z - start.z) * t,
                )
            };
            self.move_machine(p, false)?;
        }
        Ok(())
    }
}
