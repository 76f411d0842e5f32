//! The G-code writer (Grbl and Marlin dialects).
//!
//! Per sheet: `G21` (mm), `G90` (absolute), the profile's start lines, pen
//! up; per stroke `G0` to its start, pen down (servo `M3 S…`, a Z move, or
//! `M400` + `M280 P… S…`) followed by a settle dwell, `G1 … F…` through its
//! points, pen up and dwell; then the end lines. Dwell units differ: Grbl
//! reads `G4 P` as seconds, Marlin as milliseconds. Numbers have the
//! profile's fixed decimals and are rounded on absolute positions; lines
//! stay within the firmware's line limit (Grbl: 80 bytes with the newline).

use glam::DVec2;

use super::fmt::{push_fixed, push_short, quantize};
use super::job::{CommandKind, Job, JobOptions};
use super::mapping::DeviceSheet;
use super::profile::{
    DeviceProfile, Dialect, GcodePen, GcodeSpec, Protocol, ServoPen, SpindlePen, ZPen,
};
use crate::protocol::{grbl, marlin};

/// Write the G-code job for sheets already mapped to `profile`, whose
/// G-code machine is `gcode` ([`DeviceProfile::gcode`]).
pub fn write_gcode(
    sheets: &[DeviceSheet],
    profile: &DeviceProfile,
    gcode: GcodeSpec,
    _opts: &JobOptions,
) -> Job {
    let GcodeSpec {
        dialect,
        decimals,
        pen,
    } = gcode;
    let sync: &[u8] = match dialect {
        Dialect::Grbl => grbl::JOB_SYNC,
        Dialect::Marlin => marlin::SYNC,
    };
    let mut w = Writer {
        job: Job::new(Protocol::Gcode, profile.sheet_feeder),
        dialect,
        decimals,
        pen,
        feed: None,
        line: Vec::with_capacity(64),
        pts: Vec::new(),
    };
    let draw_f = profile.motion.draw_speed_mm_s * 60.0;
    let mut stroke = 0u32;
    // The colour of the pen in the holder (a coloured job's first layer's
    // is put in before the job starts).
    let mut holder: Option<crate::colour::Rgb> = None;
    for (si, sheet) in sheets.iter().enumerate() {
        if si > 0 {
            w.job.push(CommandKind::Sync, sync, None);
            w.job.push(CommandKind::Pause, b"", None);
        }
        let first = w.job.commands.len();
        w.feed = None;
        w.job.push(CommandKind::Setup, b"G21\n", None);
        w.job.push(CommandKind::Setup, b"G90\n", None);
        for s in profile.start.iter().chain(&sheet.placement.paper.start) {
            w.push_line(CommandKind::Setup, s.as_bytes(), None);
        }
        w.pen(false, None);
        for layer in &sheet.layers {
            if layer.lines.is_empty() {
                continue;
            }
            // G-code has no pen select: every new colour is a pen change,
            // the pen parked first.
            if let Some(colour) = layer.colour {
                if holder.is_some_and(|h| h != colour) {
                    if let Some(k) = sheet.placement.paper.park {
                        w.line.clear();
                        w.line.extend_from_slice(b"G0");
                        w.xy((quantize(k[0], w.decimals), quantize(k[1], w.decimals)));
                        w.emit(CommandKind::End, None);
                    }
                    w.job.push(CommandKind::Sync, sync, None);
                    // The colour in a comment, for whoever runs the file:
                    // Grbl and Marlin both drop `;` to the end of the line.
                    let pause = format!("M0 ; put in the {colour} pen\n");
                    w.job.push(
                        CommandKind::ChangePen {
                            pen: layer.pen,
                            colour,
                        },
                        pause.as_bytes(),
                        None,
                    );
                }
                holder = Some(colour);
            }
            for line in &layer.lines {
                w.stroke(line, stroke, draw_f);
                stroke += 1;
            }
        }
        if let Some(k) = sheet.placement.paper.park {
            w.line.clear();
            w.line.extend_from_slice(b"G0");
            w.xy((quantize(k[0], w.decimals), quantize(k[1], w.decimals)));
            w.emit(CommandKind::End, None);
        }
        for s in &profile.end {
            w.push_line(CommandKind::End, s.as_bytes(), None);
        }
        let end = w.job.commands.len();
        w.job.sheets.push(first..end);
    }
    w.job.push(CommandKind::Sync, sync, None);
    w.job.strokes = stroke;
    w.job
}

struct Writer {
    job: Job,
    dialect: Dialect,
    decimals: u32,
    pen: GcodePen,
    /// The modal feed (mm/min) the firmware holds, when known.
    feed: Option<f64>,
    line: Vec<u8>,
    pts: Vec<(i64, i64)>,
}

impl Writer {
    fn push_line(&mut self, kind: CommandKind, text: &[u8], stroke: Option<u32>) {
        self.line.clear();
        self.line.extend_from_slice(text);
        self.line.push(b'\n');
        self.job.push(kind, &self.line, stroke);
    }

    fn emit(&mut self, kind: CommandKind, stroke: Option<u32>) {
        self.line.push(b'\n');
        self.job.push(kind, &self.line, stroke);
        self.line.clear();
    }

    fn dwell(&mut self, kind: CommandKind, seconds: f64, stroke: Option<u32>) {
        if seconds <= 0.0 {
            return;
        }
        self.line.clear();
        self.line.extend_from_slice(b"G4 P");
        match self.dialect {
            Dialect::Grbl => push_short(&mut self.line, seconds),
            Dialect::Marlin => push_short(&mut self.line, (seconds * 1000.0).round()),
        }
        self.emit(kind, stroke);
    }

    /// Raise (`down == false`) or lower the pen, with its dwell.
    fn pen(&mut self, down: bool, stroke: Option<u32>) {
        let kind = if down {
            CommandKind::PenDown
        } else {
            CommandKind::PenUp
        };
        self.line.clear();
        let pen = self.pen;
        match &pen {
            GcodePen::Spindle(SpindlePen { down_s, up_s, .. }) => {
                match (down, up_s) {
                    (true, _) => {
                        self.line.extend_from_slice(b"M3 S");
                        push_short(&mut self.line, *down_s);
                    }
                    (false, Some(u)) => {
                        self.line.extend_from_slice(b"M3 S");
                        push_short(&mut self.line, *u);
                    }
                    (false, None) => self.line.extend_from_slice(b"M5"),
                }
                self.emit(kind, stroke);
            }
            GcodePen::Z(ZPen {
                down_z,
                up_z,
                z_feed_mm_min,
                ..
            }) => {
                if down {
                    self.line.extend_from_slice(b"G1 Z");
                    push_fixed(
                        &mut self.line,
                        quantize(*down_z, self.decimals),
                        self.decimals,
                    );
                    self.line.extend_from_slice(b" F");
                    push_short(&mut self.line, *z_feed_mm_min);
                    self.feed = Some(*z_feed_mm_min);
                } else {
                    self.line.extend_from_slice(b"G0 Z");
                    push_fixed(
                        &mut self.line,
                        quantize(*up_z, self.decimals),
                        self.decimals,
                    );
                }
                self.emit(kind, stroke);
            }
            GcodePen::M280(ServoPen {
                servo,
                down_angle,
                up_angle,
                ..
            }) => {
                self.line.extend_from_slice(b"M400");
                self.emit(kind, stroke);
                self.line.extend_from_slice(b"M280 P");
                push_short(&mut self.line, f64::from(*servo));
                self.line.extend_from_slice(b" S");
                push_short(&mut self.line, if down { *down_angle } else { *up_angle });
                self.emit(kind, stroke);
            }
        }
        let d = if down {
            self.pen.down_delay_s()
        } else {
            self.pen.up_delay_s()
        };
        self.dwell(kind, d, stroke);
    }

    fn xy(&mut self, p: (i64, i64)) {
        self.line.extend_from_slice(b" X");
        push_fixed(&mut self.line, p.0, self.decimals);
        self.line.extend_from_slice(b" Y");
        push_fixed(&mut self.line, p.1, self.decimals);
    }

    fn stroke(&mut self, line: &[DVec2], stroke: u32, draw_f: f64) {
        self.pts.clear();
        for p in line {
            let q = (quantize(p.x, self.decimals), quantize(p.y, self.decimals));
            if self.pts.last() != Some(&q) {
                self.pts.push(q);
            }
        }
        if self.pts.is_empty() {
            return;
        }
        let pts = std::mem::take(&mut self.pts);
        let s = Some(stroke);
        self.line.clear();
        self.line.extend_from_slice(b"G0");
        self.xy(pts[0]);
        self.emit(CommandKind::Travel, s);
        self.pen(true, s);
        for &p in &pts[1..] {
            self.line.extend_from_slice(b"G1");
            self.xy(p);
            if self.feed != Some(draw_f) {
                self.line.extend_from_slice(b" F");
                push_short(&mut self.line, draw_f);
                self.feed = Some(draw_f);
            }
            self.emit(CommandKind::Draw, s);
        }
        self.pen(false, s);
        self.pts = pts;
    }
}
