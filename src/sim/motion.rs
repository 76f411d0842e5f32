//! The motion record: every pen-down stroke and pen-up move the simulated
//! device makes, in device units (page mm through [`MotionRecord::to_page`]),
//! and the running totals and clock.

use glam::{DVec2, DVec3};

use super::time::Planner;
use crate::device::clip::ClipRect;
use crate::device::{DeviceProfile, Placement};

/// One pen-down chain.
#[derive(Debug, Clone, PartialEq)]
pub struct Stroke {
    /// The pen that drew it (0 when none was selected).
    pub pen: u32,
    /// 0-based sheet (advanced by a sheet feeder).
    pub sheet: u32,
    /// Visited points, device units.
    pub points: Vec<DVec2>,
}

/// One pen-up move.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Travel {
    /// 0-based sheet.
    pub sheet: u32,
    /// Start, device units.
    pub from: DVec2,
    /// End, device units.
    pub to: DVec2,
}

/// What the simulated device did.
#[derive(Debug, Clone, PartialEq)]
pub struct MotionRecord {
    /// Pen-down strokes, in order.
    pub strokes: Vec<Stroke>,
    /// Pen-up moves, in order.
    pub travels: Vec<Travel>,
    /// The paper the record lies on (device units ↔ page mm).
    pub placement: Placement,
    /// Pen-down distance, mm.
    pub pen_down_mm: f64,
    /// Pen-up distance, mm.
    pub pen_up_mm: f64,
    /// Times the pen was lowered.
    pub pen_downs: usize,
    /// Pen selections that picked a different pen (storing it not counted).
    pub pen_changes: usize,
    /// Pauses for the operator (`M0`, `M1`).
    pub pauses: usize,
    /// Pen changes made by the operator (a one-pen device's job pausing
    /// for the pen of the next colour); also counted in `pauses`.
    pub operator_pen_changes: usize,
    /// Seconds spent on pen changes: a carousel's pen selections, and the
    /// moves parking the pen for the operator's (their own time not counted).
    pub pen_change_s: f64,
    /// Sheets used (1 + page advances).
    pub sheets: u32,
}

impl MotionRecord {
    /// A device point in page mm.
    pub fn to_page(&self, d: DVec2) -> DVec2 {
        self.placement.to_page(d)
    }

    /// The strokes in page mm.
    pub fn strokes_mm(&self) -> Vec<Vec<DVec2>> {
        self.strokes
            .iter()
            .map(|s| s.points.iter().map(|&p| self.to_page(p)).collect())
            .collect()
    }
}

/// Builds a [`MotionRecord`] and the clock while an interpreter runs.
#[derive(Debug)]
pub struct Recorder {
    /// The record so far.
    pub record: MotionRecord,
    /// The clock.
    pub planner: Planner,
    unit_mm: f64,
    /// Current position: x, y in device units, z in mm.
    pub pos: DVec3,
    /// Whether the pen touches the paper.
    pub pen_down: bool,
    /// The selected pen.
    pub pen: u32,
    open: bool,
    /// Where pen-down motion is recorded; outside it the device cannot draw
    /// (HP-GL hard clip) or draws off the paper (G-code).
    pub clip: ClipRect,
    /// Pen-down segments that crossed `clip`.
    pub clip_events: usize,
}

impl Recorder {
    /// A recorder for `profile` on the paper of `placement`.
    pub fn new(profile: &DeviceProfile, placement: Placement) -> Self {
        let clip = placement.clip;
        Recorder {
            record: MotionRecord {
                strokes: Vec::new(),
                travels: Vec::new(),
                placement,
                pen_down_mm: 0.0,
                pen_up_mm: 0.0,
                pen_downs: 0,
                pen_changes: 0,
                pauses: 0,
                operator_pen_changes: 0,
                pen_change_s: 0.0,
                sheets: 1,
            },
            planner: Planner::with_blocks(
                profile.motion.junction_deviation_mm,
                profile.motion.planner_blocks,
            ),
            unit_mm: profile.unit_mm,
            pos: DVec3::ZERO,
            pen_down: false,
            pen: 0,
            open: false,
            clip,
            clip_events: 0,
        }
    }

    /// Lower or raise the pen (no time; the caller adds settle time).
    pub fn set_pen(&mut self, down: bool) {
        if down == self.pen_down {
            return;
        }
        self.pen_down = down;
        if down {
            self.record.pen_downs += 1;
            self.start_stroke_if_inside();
        } else {
            self.open = false;
        }
    }

    fn start_stroke_if_inside(&mut self) {
        let p = self.pos.truncate();
        if self.clip.contains(p) {
            self.record.strokes.push(Stroke {
                pen: self.pen,
                sheet: self.record.sheets - 1,
                points: vec![p],
            });
            self.open = true;
        } else {
            self.clip_events += 1;
            self.open = false;
        }
    }

    /// Select pen `n` (0 stores the pen); returns whether it changed.
    pub fn select_pen(&mut self, n: u32) -> bool {
        self.set_pen(false);
        let changed = n != self.pen;
        if changed && n != 0 {
            self.record.pen_changes += 1;
        }
        self.pen = n;
        changed
    }

    /// Move to `to` (x, y device units; z mm) with speed limit `v` mm/s and
    /// acceleration `a` mm/s².
    pub fn move_to(&mut self, to: DVec3, v: f64, a: f64) {
        let from = self.pos;
        if to == from {
            return;
        }
        let delta_mm = DVec3::new(
            (to.x - from.x) * self.unit_mm,
            (to.y - from.y) * self.unit_mm,
            to.z - from.z,
        );
        self.planner.push(delta_mm, v, a);
        let (a2, b2) = (from.truncate(), to.truncate());
        let xy_mm = (b2 - a2).length() * self.unit_mm;
        self.pos = to;
        if a2 == b2 {
            return;
        }
        if !self.pen_down {
            self.record.pen_up_mm += xy_mm;
            self.record.travels.push(Travel {
                sheet: self.record.sheets - 1,
                from: a2,
                to: b2,
            });
            return;
        }
        self.record.pen_down_mm += xy_mm;
        if self.open && self.clip.contains(b2) {
            if let Some(s) = self.record.strokes.last_mut() {
                s.points.push(b2);
            }
            return;
        }
        // The segment crosses the clip border.
        self.clip_events += 1;
        match self.clip.clip_params(a2, b2) {
            None => self.open = false,
            Some((t0, t1)) => {
                let p0 = (a2 + (b2 - a2) * t0).clamp(self.clip.min, self.clip.max);
                let p1 = (a2 + (b2 - a2) * t1).clamp(self.clip.min, self.clip.max);
                if !self.open || t0 > 0.0 {
                    self.record.strokes.push(Stroke {
                        pen: self.pen,
                        sheet: self.record.sheets - 1,
                        points: vec![p0],
                    });
                }
                if let Some(s) = self.record.strokes.last_mut() {
                    s.points.push(p1);
                }
                self.open = t1 >= 1.0;
            }
        }
    }

    /// Wait `seconds` (the planner comes to rest first).
    pub fn dwell(&mut self, seconds: f64) {
        self.planner.dwell(seconds);
    }

    /// Bring the planner to rest (a sync point or a blocking command).
    pub fn stop(&mut self) {
        self.planner.stop();
    }

    /// The next sheet (sheet feeder).
    pub fn new_sheet(&mut self) {
        self.set_pen(false);
        self.planner.stop();
        self.record.sheets += 1;
    }
}
