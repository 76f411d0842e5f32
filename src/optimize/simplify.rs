//! Dropping vertices that do not change the drawing (Douglas–Peucker).
//!
//! A vertex is dropped only when it and every other vertex between the two
//! kept neighbours lie within the tolerance of the segment joining those
//! neighbours (distance to the *segment*, not its line, so a spike that
//! doubles back is kept). The simplified polyline is then within the
//! tolerance of the original and the original within the tolerance of it:
//! their Hausdorff distance is at most the tolerance. End points are always
//! kept; a closed polyline keeps its first point and stays closed.

use glam::DVec2;

use crate::geom::Polyline;

/// Simplifies every polyline to within `tolerance` mm.
pub fn simplify_all(lines: Vec<Polyline>, tolerance: f64) -> Vec<Polyline> {
    lines.into_iter().map(|l| simplify(&l, tolerance)).collect()
}

/// `line` with the vertices dropped that move it by at most `tolerance` mm.
pub fn simplify(line: &Polyline, tolerance: f64) -> Polyline {
    let pts = &line.points;
    let tol = tolerance.max(0.0);
    if line.closed {
        if pts.len() < 3 {
            return line.clone();
        }
        // Split the loop at its first point and the vertex farthest from it,
        // and simplify the two halves as open chains.
        let far = (1..pts.len())
            .max_by(|&a, &b| {
                pts[a]
                    .distance_squared(pts[0])
                    .total_cmp(&pts[b].distance_squared(pts[0]))
                    .then(b.cmp(&a))
            })
            .unwrap_or(1);
        let mut ring: Vec<DVec2> = pts.clone();
        ring.push(pts[0]);
        let mut keep = vec![false; ring.len()];
        mark(&ring[..=far], tol, &mut keep[..=far]);
        mark(&ring[far..], tol, &mut keep[far..]);
        let mut out: Vec<DVec2> = ring
            .iter()
            .zip(&keep)
            .filter(|&(_, &k)| k)
            .map(|(&p, _)| p)
            .collect();
        out.pop(); // the repeated first point
        Polyline::closed(out)
    } else {
        if pts.len() < 3 {
            return line.clone();
        }
        let mut keep = vec![false; pts.len()];
        mark(pts, tol, &mut keep);
        Polyline::open(
            pts.iter()
                .zip(&keep)
                .filter(|&(_, &k)| k)
                .map(|(&p, _)| p)
                .collect(),
        )
    }
}

/// Marks in `keep` the vertices of the open chain `pts` that Douglas–Peucker
/// keeps at `tol`, both ends included.
fn mark(pts: &[DVec2], tol: f64, keep: &mut [bool]) {
    let n = pts.len();
    if n == 0 {
        return;
    }
    keep[0] = true;
    keep[n - 1] = true;
    let tol2 = tol * tol;
    let mut stack = vec![(0usize, n - 1)];
    while let Some((a, b)) = stack.pop() {
        if b <= a + 1 {
            continue;
        }
        let (mut worst, mut at) = (-1.0f64, a);
        for i in a + 1..b {
            let d2 = seg_dist2(pts[i], pts[a], pts[b]);
            if d2 > worst {
                worst = d2;
                at = i;
            }
        }
        if worst > tol2 {
            keep[at] = true;
            stack.push((a, at));
            stack.push((at, b));
        }
    }
}

/// Squared distance from `p` to the segment `a`–`b`.
pub fn seg_dist2(p: DVec2, a: DVec2, b: DVec2) -> f64 {
    let ab = b - a;
    let len2 = ab.length_squared();
    let t = if len2 > 0.0 {
        ((p - a).dot(ab) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (a + ab * t).distance_squared(p)
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::dvec2 as v;

    #[test]
    fn collinear_and_wobble_vertices_go_corner_stays() {
        // An L: along x with a 0.004 mm wobble, then a right-angle corner.
        let l = Polyline::open(vec![
            v(0.0, 0.0),
            v(1.0, 0.004),
            v(2.0, 0.0),
            v(3.0, 0.0),
            v(3.0, 1.0),
            v(3.0, 2.0),
        ]);
        let s = simplify(&l, 0.01);
        assert_eq!(
            s,
            Polyline::open(vec![v(0.0, 0.0), v(3.0, 0.0), v(3.0, 2.0)])
        );
    }

    #[test]
    fn deviation_just_over_tolerance_is_kept() {
        let l = Polyline::open(vec![v(0.0, 0.0), v(1.0, 0.011), v(2.0, 0.0)]);
        assert_eq!(simplify(&l, 0.01), l);
    }

    #[test]
    fn spike_that_doubles_back_is_kept() {
        // Out along x to 2 and back to 1: every vertex lies on the x axis,
        // but dropping (2,0) would lose the stretch from 1 to 2.
        let l = Polyline::open(vec![v(0.0, 0.0), v(2.0, 0.0), v(1.0, 0.0)]);
        assert_eq!(simplify(&l, 0.01), l);
    }

    #[test]
    fn closed_square_with_midpoints_keeps_its_corners_and_stays_closed() {
        let sq = Polyline::closed(vec![
            v(0.0, 0.0),
            v(0.5, 0.0),
            v(1.0, 0.0),
            v(1.0, 0.5),
            v(1.0, 1.0),
            v(0.5, 1.0),
            v(0.0, 1.0),
            v(0.0, 0.5),
        ]);
        let s = simplify(&sq, 0.01);
        assert_eq!(
            s,
            Polyline::closed(vec![v(0.0, 0.0), v(1.0, 0.0), v(1.0, 1.0), v(0.0, 1.0)])
        );
    }

    #[test]
    fn short_lines_are_untouched() {
        let seg = Polyline::open(vec![v(0.0, 0.0), v(1e-6, 0.0)]);
        assert_eq!(simplify(&seg, 0.01), seg);
        let tri = Polyline::closed(vec![v(0.0, 0.0), v(1.0, 0.0)]);
        assert_eq!(simplify(&tri, 0.01), tri);
    }
}
