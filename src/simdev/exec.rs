//! How long the simulated device takes for each command: the time model of
//! [`crate::sim::time`] (trapezoids, junction speeds, pen settle times),
//! charged command by command.
//!
//! Within a chain of moves each move is charged at its cruise time
//! (length ÷ speed); when the chain comes to rest (pen change, dwell, sync)
//! the command that stops it is charged the rest of the chain's planned
//! time, so the total equals the time model's.

use glam::DVec3;

use crate::device::{DeviceProfile, PenLift, Protocol};
use crate::protocol::hpgl::instructions;
use crate::sim::time::Planner;

/// The executor's state.
#[derive(Debug)]
pub struct Executor {
    profile: DeviceProfile,
    planner: Planner,
    planned: f64,
    cruise: f64,
    pos: DVec3,
    relative: bool,
    pen_down: bool,
    pen: u32,
    draw_speed: f64,
    feed: Option<f64>,
    absolute: bool,
}

impl Executor {
    /// An executor for `profile`.
    pub fn new(profile: &DeviceProfile) -> Self {
        Executor {
            profile: profile.clone(),
            planner: Planner::new(profile.motion.junction_deviation_mm),
            planned: 0.0,
            cruise: 0.0,
            pos: DVec3::ZERO,
            relative: false,
            pen_down: false,
            pen: 0,
            draw_speed: profile.motion.draw_speed_mm_s,
            feed: None,
            absolute: true,
        }
    }

    /// Bring the chain to rest; returns the time still owed for it.
    fn stop(&mut self) -> f64 {
        let t = self.planner.total();
        let owed = (t - self.planned - self.cruise).max(0.0);
        self.planned = t;
        self.cruise = 0.0;
        owed
    }

    fn dwell(&mut self, s: f64) -> f64 {
        let owed = self.stop();
        self.planner.dwell(s);
        self.planned = self.planner.total();
        owed + s.max(0.0)
    }

    fn move_to(&mut self, to: DVec3, v: f64, a: f64) -> f64 {
        let u = self.profile.unit_mm;
        let d = DVec3::new(
            (to.x - self.pos.x) * u,
            (to.y - self.pos.y) * u,
            to.z - self.pos.z,
        );
        self.pos = to;
        let len = d.length();
        if len <= 1e-12 || v <= 0.0 || a <= 0.0 {
            return 0.0;
        }
        self.planner.push(d, v, a);
        let t = len / v;
        self.cruise += t;
        t
    }

    /// Seconds to execute `cmd`: one HP-GL instruction group or one G-code
    /// line (line number and checksum already removed).
    pub fn exec(&mut self, cmd: &[u8]) -> f64 {
        match self.profile.protocol {
            Protocol::Hpgl => self.hpgl(cmd),
            Protocol::Gcode => self.gcode(cmd),
        }
    }

    /// Seconds still owed at the end (the last chain).
    pub fn finish(&mut self) -> f64 {
        self.stop()
    }

    fn hpgl(&mut self, cmd: &[u8]) -> f64 {
        let m = self.profile.motion.clone();
        let mut t = 0.0;
        for (mn, params) in instructions(cmd) {
            match &mn {
                b"IN" => {
                    t += self.pen_to(false);
                    self.relative = false;
                    self.draw_speed = m.draw_speed_mm_s;
                }
                b"SP" => {
                    t += self.stop();
                    let n = params.first().map_or(0, |&p| p.max(0.0) as u32);
                    self.pen_down = false;
                    if n != self.pen {
                        self.pen = n;
                        if let PenLift::Hpgl { pen_change_s, .. } = self.profile.pen {
                            t += self.dwell(pen_change_s);
                        }
                    }
                }
                b"VS" => {
                    self.draw_speed = params
                        .first()
                        .map_or(m.draw_speed_mm_s, |&v| (v * 10.0).min(m.draw_speed_mm_s))
                }
                b"PA" | b"PR" | b"PU" | b"PD" => {
                    match &mn {
                        b"PA" => self.relative = false,
                        b"PR" => self.relative = true,
                        b"PU" => t += self.pen_to(false),
                        _ => t += self.pen_to(true),
                    }
                    for p in params.chunks_exact(2) {
                        let to = if self.relative {
                            DVec3::new(self.pos.x + p[0], self.pos.y + p[1], 0.0)
                        } else {
                            DVec3::new(p[0], p[1], 0.0)
                        };
                        let (v, a) = if self.pen_down {
                            (self.draw_speed, m.draw_accel_mm_s2)
                        } else {
                            (m.travel_speed_mm_s, m.travel_accel_mm_s2)
                        };
                        t += self.move_to(to, v, a);
                    }
                }
                b"PG" => t += self.pen_to(false) + self.stop(),
                b"OA" | b"OE" => t += self.stop(),
                _ => {}
            }
        }
        t
    }

    fn pen_to(&mut self, down: bool) -> f64 {
        if down == self.pen_down {
            return 0.0;
        }
        self.pen_down = down;
        let d = if down {
            self.profile.pen.down_delay_s()
        } else {
            self.profile.pen.up_delay_s()
        };
        self.dwell(d)
    }

    fn gcode(&mut self, line: &[u8]) -> f64 {
        let m = self.profile.motion.clone();
        let mut words: Vec<(u8, f64)> = Vec::new();
        let text = String::from_utf8_lossy(line).to_ascii_uppercase();
        let text = text.split(';').next().unwrap_or("");
        let b = text.as_bytes();
        let mut i = 0;
        while i < b.len() {
            if b[i].is_ascii_alphabetic() {
                let l = b[i];
                i += 1;
                let s = i;
                while i < b.len() && matches!(b[i], b'0'..=b'9' | b'.' | b'-' | b'+') {
                    i += 1;
                }
                if let Ok(v) = text[s..i].parse::<f64>() {
                    words.push((l, v));
                }
            } else {
                i += 1;
            }
        }
        let get = |l: u8| words.iter().find(|w| w.0 == l).map(|w| w.1);
        let mut t = 0.0;
        if let Some(f) = get(b'F') {
            self.feed = Some(f);
        }
        for &(l, v) in &words {
            if l == b'M' {
                match v as u32 {
                    3..=5 | 0 | 1 | 2 | 30 | 400 => t += self.stop(),
                    _ => {}
                }
            }
        }
        let g: Vec<f64> = words.iter().filter(|w| w.0 == b'G').map(|w| w.1).collect();
        for &gv in &g {
            if gv == 90.0 {
                self.absolute = true;
            } else if gv == 91.0 {
                self.absolute = false;
            } else if gv == 4.0 {
                let p = get(b'P').unwrap_or(0.0);
                let secs = match self.profile.dialect {
                    Some(crate::device::Dialect::Marlin) => p / 1000.0,
                    _ => p,
                };
                return t + self.dwell(secs);
            }
        }
        let motion = g.iter().find(|&&v| v == 0.0 || v == 1.0).copied();
        let (x, y, z) = (get(b'X'), get(b'Y'), get(b'Z'));
        if (x.is_some() || y.is_some() || z.is_some()) && motion.is_some()
            || motion.is_none() && (x.is_some() || y.is_some())
        {
            let rapid = motion == Some(0.0);
            let u = self.profile.unit_mm;
            let to = if self.absolute {
                DVec3::new(
                    x.map_or(self.pos.x, |v| v / u),
                    y.map_or(self.pos.y, |v| v / u),
                    z.unwrap_or(self.pos.z),
                )
            } else {
                self.pos + DVec3::new(x.unwrap_or(0.0) / u, y.unwrap_or(0.0) / u, z.unwrap_or(0.0))
            };
            let cap = m.travel_speed_mm_s.max(m.draw_speed_mm_s);
            let (v, a) = if rapid {
                (m.travel_speed_mm_s, m.travel_accel_mm_s2)
            } else {
                let f = self.feed.unwrap_or(m.draw_speed_mm_s * 60.0) / 60.0;
                (f.min(cap), m.draw_accel_mm_s2)
            };
            t += self.move_to(to, v, a);
        }
        t
    }
}
