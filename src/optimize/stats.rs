//! What a plot costs: drawn length, travel, lifts.

use std::fmt;

use glam::DVec2;

use crate::geom::Polyline;

/// Plotting statistics of a list of polylines drawn in order.
///
/// The pen starts at `home`, draws every non-empty polyline in order (a
/// closed one back to its first point), lifting after each, and returns home.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PlotStats {
    /// Length drawn with the pen down, mm.
    pub pen_down: f64,
    /// Travel with the pen up, mm, including home → first and last → home.
    pub pen_up: f64,
    /// Travel with the pen up between polylines only (home legs excluded,
    /// the figure vpype's `stat` reports), mm.
    pub pen_up_between: f64,
    /// Pen lifts: one after every non-empty polyline.
    pub lifts: usize,
    /// Non-empty polylines.
    pub polylines: usize,
    /// Stored vertices (a closed polyline's first point counted once).
    pub points: usize,
}

impl std::ops::Add for PlotStats {
    type Output = PlotStats;

    /// The sum of two statistics (e.g. of two layers).
    fn add(self, o: PlotStats) -> PlotStats {
        PlotStats {
            pen_down: self.pen_down + o.pen_down,
            pen_up: self.pen_up + o.pen_up,
            pen_up_between: self.pen_up_between + o.pen_up_between,
            lifts: self.lifts + o.lifts,
            polylines: self.polylines + o.polylines,
            points: self.points + o.points,
        }
    }
}

impl PlotStats {
    /// The statistics of drawing `lines` in order from and back to `home`.
    pub fn of(lines: &[Polyline], home: DVec2) -> Self {
        let mut s = PlotStats::default();
        let mut pen = home;
        for line in lines.iter().filter(|l| !l.points.is_empty()) {
            let first = line.points[0];
            let leg = pen.distance(first);
            s.pen_up += leg;
            if s.polylines > 0 {
                s.pen_up_between += leg;
            }
            s.pen_down += line.length();
            s.polylines += 1;
            s.lifts += 1;
            s.points += line.points.len();
            pen = line.stroke_points().last().unwrap_or(first);
        }
        s.pen_up += pen.distance(home);
        s
    }
}

impl fmt::Display for PlotStats {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "pen-down {:.1} mm, pen-up {:.1} mm ({:.1} mm between lines), {} lifts, {} polylines, {} points",
            self.pen_down,
            self.pen_up,
            self.pen_up_between,
            self.lifts,
            self.polylines,
            self.points
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hand_computed_two_lines() {
        // Home (0,0) → (3,4): 5 up; draw 10 along x; (13,4) → square at
        // (13,0): 4 up; square side 1: 4 down; back home from (13,0): 13 up.
        let lines = vec![
            Polyline::open(vec![DVec2::new(3.0, 4.0), DVec2::new(13.0, 4.0)]),
            Polyline::closed(vec![
                DVec2::new(13.0, 0.0),
                DVec2::new(14.0, 0.0),
                DVec2::new(14.0, 1.0),
                DVec2::new(13.0, 1.0),
            ]),
            Polyline::open(vec![]),
        ];
        let s = PlotStats::of(&lines, DVec2::ZERO);
        assert!((s.pen_down - 14.0).abs() < 1e-12, "{s}");
        assert!((s.pen_up - 22.0).abs() < 1e-12, "{s}");
        assert!((s.pen_up_between - 4.0).abs() < 1e-12, "{s}");
        assert_eq!((s.lifts, s.polylines, s.points), (2, 2, 6));
    }

    #[test]
    fn nothing_costs_nothing() {
        assert_eq!(
            PlotStats::of(&[], DVec2::new(5.0, 5.0)),
            PlotStats::default()
        );
    }
}
