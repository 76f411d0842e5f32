//! Exact clipping of point chains to an axis-aligned rectangle
//! (Liang–Barsky per segment), splitting a chain where it leaves the
//! rectangle.

use glam::DVec2;

/// An axis-aligned clip rectangle, `min` ≤ `max`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClipRect {
    /// Lower-left corner.
    pub min: DVec2,
    /// Upper-right corner.
    pub max: DVec2,
}

impl ClipRect {
    /// Whether `p` lies inside or on the border.
    pub fn contains(&self, p: DVec2) -> bool {
        p.x >= self.min.x && p.x <= self.max.x && p.y >= self.min.y && p.y <= self.max.y
    }

    /// The part of segment `a`–`b` inside the rectangle, as parameters
    /// `(t0, t1)` with `0 ≤ t0 ≤ t1 ≤ 1`, or `None` when it misses.
    pub fn clip_params(&self, a: DVec2, b: DVec2) -> Option<(f64, f64)> {
        let d = b - a;
        let mut t0 = 0.0f64;
        let mut t1 = 1.0f64;
        for (p, q) in [
            (-d.x, a.x - self.min.x),
            (d.x, self.max.x - a.x),
            (-d.y, a.y - self.min.y),
            (d.y, self.max.y - a.y),
        ] {
            if p == 0.0 {
                if q < 0.0 {
                    return None;
                }
            } else {
                let r = q / p;
                if p < 0.0 {
                    t0 = t0.max(r);
                } else {
                    t1 = t1.min(r);
                }
                if t0 > t1 {
                    return None;
                }
            }
        }
        Some((t0, t1))
    }

    /// The pieces of the chain `points` that lie inside, in order. A single
    /// point is kept when inside. Cut points lie exactly on the border.
    pub fn clip_chain(&self, points: &[DVec2]) -> Vec<Vec<DVec2>> {
        let mut out: Vec<Vec<DVec2>> = Vec::new();
        if points.len() == 1 {
            if self.contains(points[0]) {
                out.push(vec![points[0]]);
            }
            return out;
        }
        let mut cur: Vec<DVec2> = Vec::new();
        for w in points.windows(2) {
            let (a, b) = (w[0], w[1]);
            match self.clip_params(a, b) {
                None => {
                    if !cur.is_empty() {
                        out.push(std::mem::take(&mut cur));
                    }
                }
                Some((t0, t1)) => {
                    let pa = if t0 > 0.0 {
                        self.snap(a + (b - a) * t0)
                    } else {
                        a
                    };
                    let pb = if t1 < 1.0 {
                        self.snap(a + (b - a) * t1)
                    } else {
                        b
                    };
                    if t0 > 0.0 && !cur.is_empty() {
                        out.push(std::mem::take(&mut cur));
                    }
                    if cur.is_empty() {
                        cur.push(pa);
                    }
                    cur.push(pb);
                    if t1 < 1.0 {
                        out.push(std::mem::take(&mut cur));
                    }
                }
            }
        }
        if !cur.is_empty() {
            out.push(cur);
        }
        out
    }

    /// Clamp a computed cut point onto the rectangle (removes rounding
    /// error of the interpolation).
    fn snap(&self, p: DVec2) -> DVec2 {
        p.clamp(self.min, self.max)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::dvec2 as v;
    use proptest::prelude::*;

    const R: ClipRect = ClipRect {
        min: DVec2::new(0.0, 0.0),
        max: DVec2::new(10.0, 10.0),
    };

    #[test]
    fn chain_leaving_and_reentering_splits_in_two() {
        // From inside, out through x = 10, back in through x = 10.
        let pieces = R.clip_chain(&[v(5.0, 5.0), v(15.0, 5.0), v(15.0, 8.0), v(5.0, 8.0)]);
        assert_eq!(
            pieces,
            vec![
                vec![v(5.0, 5.0), v(10.0, 5.0)],
                vec![v(10.0, 8.0), v(5.0, 8.0)]
            ]
        );
    }

    #[test]
    fn segment_crossing_whole_rectangle_keeps_middle() {
        let pieces = R.clip_chain(&[v(-5.0, 5.0), v(15.0, 5.0)]);
        assert_eq!(pieces, vec![vec![v(0.0, 5.0), v(10.0, 5.0)]]);
        let diag = R.clip_chain(&[v(-10.0, -10.0), v(20.0, 20.0)]);
        assert_eq!(diag, vec![vec![v(0.0, 0.0), v(10.0, 10.0)]]);
    }

    #[test]
    fn outside_chain_and_point_vanish() {
        assert!(R.clip_chain(&[v(11.0, 0.0), v(20.0, 5.0)]).is_empty());
        assert!(R.clip_chain(&[v(-1.0, 5.0)]).is_empty());
        assert_eq!(R.clip_chain(&[v(1.0, 5.0)]), vec![vec![v(1.0, 5.0)]]);
    }

    proptest! {
        #[test]
        fn clipped_points_lie_inside_and_on_the_original_segments(
            pts in proptest::collection::vec((-20.0f64..30.0, -20.0f64..30.0), 1..12)
        ) {
            let pts: Vec<DVec2> = pts.into_iter().map(|(x, y)| v(x, y)).collect();
            for piece in R.clip_chain(&pts) {
                for p in &piece {
                    prop_assert!(R.contains(*p));
                    // Every kept point lies on some input segment (or is an input point).
                    let on = pts.windows(2).any(|w| {
                        let (a, b) = (w[0], w[1]);
                        let d = b - a;
                        let t = if d.length_squared() > 0.0 { ((*p - a).dot(d) / d.length_squared()).clamp(0.0, 1.0) } else { 0.0 };
                        (a + d * t).distance(*p) < 1e-9
                    }) || pts.contains(p);
                    prop_assert!(on);
                }
            }
        }
    }
}
