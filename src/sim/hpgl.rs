//! HP-GL/1 interpreter for the simulated plotter.
//!
//! Syntax as the firmware reads it: a two-letter mnemonic (either case),
//! parameters separated by commas or spaces, terminated by `;` or by the
//! next mnemonic; `LB` text runs to the label terminator (ETX unless `DT`
//! changed it); `ESC .` device-control sequences are not HP-GL and are
//! skipped. Errors follow the 7470A list: 1 instruction not recognised
//! (or an unpaired letter), 2 wrong number of parameters (an odd count in
//! PU/PD/PA/PR: the pairs before it are still plotted), 3 parameter out of
//! range or illegal character (the instruction is ignored).

use glam::{DVec2, DVec3};

use super::motion::Recorder;
use super::{DeviceCode, DeviceMessage, LineCounter, SimReport};
use crate::device::profile::HPGL_MAX;
use crate::device::{DeviceProfile, HpglMachine, Machine, Placement};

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

struct Hpgl<'a> {
    bytes: &'a [u8],
    i: usize,
    rec: Recorder,
    profile: &'a DeviceProfile,
    relative: bool,
    label_term: u8,
    draw_speed: f64,
    /// P1, P2 (plotter units) and, when scaling is on, the user window.
    p1: DVec2,
    p2: DVec2,
    scale: Option<[f64; 4]>,
    messages: Vec<DeviceMessage>,
    lines: LineCounter,
    params: Vec<f64>,
    commands: usize,
}

/// Run HP-GL `bytes` on the simulated `profile`.
pub fn run(bytes: &[u8], profile: &DeviceProfile, placement: Placement) -> SimReport {
    let clip = placement.clip;
    let mut h = Hpgl {
        bytes,
        i: 0,
        rec: Recorder::new(profile, placement),
        profile,
        relative: false,
        label_term: 0x03,
        draw_speed: profile.motion.draw_speed_mm_s,
        p1: clip.min,
        p2: clip.max,
        scale: None,
        messages: Vec::new(),
        lines: LineCounter::default(),
        params: Vec::new(),
        commands: 0,
    };
    h.run();
    if h.rec.clip_events > 0 {
        let n = h.rec.clip_events;
        h.note(
            bytes.len(),
            format!("{n} pen-down move(s) crossed the hard-clip limits and were clipped"),
        );
    }
    let time_s = h.rec.planner.total();
    SimReport {
        record: h.rec.record,
        messages: h.messages,
        time_s,
        bytes: bytes.len(),
        commands: h.commands,
    }
}

impl Hpgl<'_> {
    fn msg(&mut self, at: usize, code: DeviceCode, text: String) {
        let line = self.lines.line_of(self.bytes, at);
        self.messages.push(DeviceMessage {
            offset: at,
            line,
            code,
            text,
        });
    }

    fn note(&mut self, at: usize, text: String) {
        self.msg(at, DeviceCode::Note, text);
    }

    fn peek(&self) -> Option<u8> {
        self.bytes.get(self.i).copied()
    }

    fn run(&mut self) {
        while let Some(b) = self.peek() {
            let at = self.i;
            if b == 0x1b {
                self.device_control();
            } else if b.is_ascii_alphabetic() {
                self.i += 1;
                match self.peek() {
                    Some(c) if c.is_ascii_alphabetic() => {
                        self.i += 1;
                        let m = [b.to_ascii_uppercase(), c.to_ascii_uppercase()];
                        self.commands += 1;
                        self.instruction(at, m);
                    }
                    _ => self.msg(
                        at,
                        DeviceCode::Hpgl(1),
                        format!("unpaired letter '{}'", b as char),
                    ),
                }
            } else if b == b';' || b == b',' || b.is_ascii_whitespace() || b.is_ascii_control() {
                self.i += 1;
            } else {
                self.i += 1;
                self.msg(
                    at,
                    DeviceCode::Hpgl(3),
                    format!("illegal character 0x{b:02x}"),
                );
            }
        }
    }

    /// `ESC . X [params] :` — not HP-GL; skipped.
    fn device_control(&mut self) {
        let at = self.i;
        self.i += 1;
        if self.peek() != Some(b'.') {
            // The invalid byte is consumed with the ESC.
            if self.peek().is_some() {
                self.i += 1;
            }
            self.msg(at, DeviceCode::HpglIo(11), "invalid byte after ESC".into());
            return;
        }
        self.i += 1;
        let Some(x) = self.peek() else { return };
        self.i += 1;
        if b"@HIMNPST".contains(&x.to_ascii_uppercase()) {
            // Parameters up to the mandatory ':' terminator.
            while let Some(c) = self.peek() {
                self.i += 1;
                if c == b':' {
                    break;
                }
                if c == 0x1b {
                    self.i -= 1;
                    self.msg(
                        at,
                        DeviceCode::HpglIo(12),
                        "device-control instruction not terminated by ':'".into(),
                    );
                    break;
                }
            }
        } else if self.peek() == Some(b':') {
            self.i += 1;
        }
    }

    /// Read numeric parameters up to the terminator. `Err(())` after an
    /// illegal character or a number out of range (error 3 reported).
    fn read_params(&mut self, at: usize, m: [u8; 2]) -> Result<(), ()> {
        self.params.clear();
        let mut bad = false;
        loop {
            while matches!(self.peek(), Some(b' ' | b',' | b'\t' | b'\r' | b'\n')) {
                self.i += 1;
            }
            match self.peek() {
                None => break,
                Some(b';') => {
                    self.i += 1;
                    break;
                }
                Some(c) if c.is_ascii_alphabetic() || c == 0x1b => break,
                Some(c) if c.is_ascii_digit() || c == b'-' || c == b'+' || c == b'.' => {
                    let s = self.i;
                    self.i += 1;
                    while matches!(self.peek(), Some(b'0'..=b'9' | b'.')) {
                        self.i += 1;
                    }
                    let text = std::str::from_utf8(&self.bytes[s..self.i]).unwrap_or("");
                    match text.parse::<f64>() {
                        Ok(v) if v.abs() <= HPGL_MAX + 0.9999 => self.params.push(v),
                        _ => bad = true,
                    }
                }
                Some(_) => {
                    // Illegal character inside the parameters: skip to the terminator.
                    bad = true;
                    while let Some(c) = self.peek() {
                        if c == b';' || c.is_ascii_alphabetic() {
                            break;
                        }
                        self.i += 1;
                    }
                }
            }
        }
        if bad {
            let name = String::from_utf8_lossy(&m).into_owned();
            self.msg(
                at,
                DeviceCode::Hpgl(3),
                format!("{name}: parameter out of range or illegal character"),
            );
            return Err(());
        }
        Ok(())
    }

    fn instruction(&mut self, at: usize, m: [u8; 2]) {
        match &m {
            b"LB" => return self.label(),
            b"DT" => {
                // The next byte is the new label terminator.
                if let Some(t) = self.peek() {
                    self.i += 1;
                    self.label_term = if t == b';' { 0x03 } else { t };
                    if self.peek() == Some(b';') {
                        self.i += 1;
                    }
                }
                return;
            }
            _ => {}
        }
        if self.read_params(at, m).is_err() {
            return;
        }
        let n = self.params.len();
        let name = String::from_utf8_lossy(&m).into_owned();
        match &m {
            b"IN" => {
                self.defaults();
                self.rec.set_pen(false);
            }
            b"DF" => self.defaults(),
            b"SP" => {
                let pen = self.params.first().copied().unwrap_or(0.0);
                if n > 1 {
                    return self.msg(at, DeviceCode::Hpgl(2), "SP takes one parameter".into());
                }
                if pen < 0.0 || pen.trunc() > f64::from(self.profile.pens) {
                    return self.msg(at, DeviceCode::Hpgl(3), format!("SP {pen}: no such pen"));
                }
                self.rec.stop();
                if self.rec.select_pen(pen.trunc() as u32)
                    && let Machine::Hpgl(HpglMachine { pen_change_s, .. }) = self.profile.machine
                {
                    self.rec.dwell(pen_change_s);
                }
            }
            b"PU" | b"PD" => {
                let down = m == *b"PD";
                self.pen(down);
                self.plot(at, &name);
            }
            b"PA" | b"PR" => {
                self.relative = m == *b"PR";
                self.plot(at, &name);
            }
            b"PG" | b"AF" | b"AH" if self.profile.sheet_feeder => {
                self.rec.new_sheet();
            }
            b"VS" => match self.params.first().copied() {
                None => self.draw_speed = self.profile.motion.draw_speed_mm_s,
                Some(v) if v > 0.0 && v <= 128.0 => {
                    self.draw_speed = (v * 10.0).min(self.profile.motion.draw_speed_mm_s)
                }
                Some(v) => self.msg(at, DeviceCode::Hpgl(3), format!("VS {v}: out of range")),
            },
            b"IP" => match n {
                0 => {
                    self.p1 = self.rec.clip.min;
                    self.p2 = self.rec.clip.max;
                }
                2 | 4 => {
                    let old = self.p2 - self.p1;
                    self.p1 = DVec2::new(self.params[0], self.params[1]);
                    self.p2 = if n == 4 {
                        DVec2::new(self.params[2], self.params[3])
                    } else {
                        self.p1 + old
                    };
                }
                _ => self.msg(
                    at,
                    DeviceCode::Hpgl(2),
                    "IP takes 0, 2 or 4 parameters".into(),
                ),
            },
            b"SC" => match n {
                0 => self.scale = None,
                4 if self.params[0] != self.params[1] && self.params[2] != self.params[3] => {
                    self.scale = Some([
                        self.params[0],
                        self.params[1],
                        self.params[2],
                        self.params[3],
                    ]);
                }
                4 => self.msg(at, DeviceCode::Hpgl(3), "SC: empty user window".into()),
                _ => self.msg(at, DeviceCode::Hpgl(2), "SC takes 0 or 4 parameters".into()),
            },
            _ if NOT_DRAWN.contains(&&m) => self.note(
                at,
                format!("{name} accepted but not drawn by the simulator"),
            ),
            _ if NO_EFFECT.contains(&&m) => {
                if m == *b"OA" {
                    self.rec.stop();
                }
            }
            _ => self.msg(
                at,
                DeviceCode::Hpgl(1),
                format!("instruction '{name}' not recognised"),
            ),
        }
    }

    fn defaults(&mut self) {
        self.relative = false;
        self.scale = None;
        self.label_term = 0x03;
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
    fn plot(&mut self, at: usize, name: &str) {
        let n = self.params.len();
        let pairs = n / 2;
        for k in 0..pairs {
            let (x, y) = (self.params[2 * k], self.params[2 * k + 1]);
            let target = self.target(x, y);
            if target.x.abs() > HPGL_MAX || target.y.abs() > HPGL_MAX {
                self.msg(
                    at,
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

    fn label(&mut self) {
        let at = self.i;
        while let Some(c) = self.peek() {
            self.i += 1;
            if c == self.label_term {
                break;
            }
        }
        self.note(
            at,
            "LB label accepted but not drawn by the simulator".into(),
        );
    }
}
