//! The report's pretest: which ellipsoids can possibly obscure which.
//!
//! If the longest semi-axes are `h_i`, `h_j` and the centres `u_i`, `u_j`,
//! then `(h_i + h_j)² < (u_ix − u_jx)² + (u_iy − u_jy)²` means the two
//! bounding circles (in world x, y, orthographic like the visibility test)
//! do not overlap, so neither can obscure the other.
//!
//! The criterion is the report's; only the way pairs are found changed: a
//! sweep over the circles' bounding squares ([`broadphase`](super::broadphase))
//! proposes the pairs whose squares touch, and the circle test decides
//! each. Circles that overlap have touching squares, so the tags are
//! exactly those of trying every pair (checked by a test), in O(n) for
//! scenes of bounded overlap instead of O(n²).

use glam::DVec2;

use super::broadphase::{Aabb, overlapping_pairs};
use crate::figure::Ellipsoid;

/// Whether the report's test lets `i` and `j` possibly obscure each other
/// (their bounding circles touch or overlap in x, y).
pub fn may_obscure(i: &Ellipsoid, j: &Ellipsoid) -> bool {
    let h = i.max_axis() + j.max_axis();
    let dx = i.centre.x - j.centre.x;
    let dy = i.centre.y - j.centre.y;
    h * h >= dx * dx + dy * dy
}

/// For each ellipsoid, the others (0-based, ascending) tagged as able to
/// obscure it. With `pretest` false every other ellipsoid is tagged (the
/// report's brute force).
pub fn tags(ellipsoids: &[Ellipsoid], pretest: bool) -> Vec<Vec<usize>> {
    let n = ellipsoids.len();
    if !pretest {
        return (0..n)
            .map(|i| (0..n).filter(|&j| j != i).collect())
            .collect();
    }
    let mut tags = vec![Vec::new(); n];
    // Squares round the circles, widened by a hair so rounding can never
    // separate squares whose circles the test counts as touching.
    let boxes: Vec<Aabb> = ellipsoids
        .iter()
        .map(|e| {
            let c = DVec2::new(e.centre.x, e.centre.y);
            let h = e.max_axis() * (1.0 + 1e-9) + c.abs().max_element() * 1e-12;
            (c - DVec2::splat(h), c + DVec2::splat(h))
        })
        .collect();
    overlapping_pairs(&boxes, |i, j| {
        if may_obscure(&ellipsoids[i], &ellipsoids[j]) {
            tags[i].push(j);
            tags[j].push(i);
        }
    });
    for t in &mut tags {
        t.sort_unstable();
    }
    tags
}

/// The report's all-pairs loop, kept as the reference for [`tags`].
#[cfg(test)] // a reference for the tests
pub fn tags_all_pairs(ellipsoids: &[Ellipsoid]) -> Vec<Vec<usize>> {
    let n = ellipsoids.len();
    let mut tags = vec![Vec::new(); n];
    for i in 0..n {
        for j in (i + 1)..n {
            if may_obscure(&ellipsoids[i], &ellipsoids[j]) {
                tags[i].push(j);
                tags[j].push(i);
            }
        }
    }
    tags
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::{DMat3, DVec3};

    fn sphere(x: f64, y: f64, z: f64, r: f64) -> Ellipsoid {
        Ellipsoid {
            name: "s".into(),
            centre: DVec3::new(x, y, z),
            axes: DVec3::splat(r),
            rotation: DMat3::IDENTITY,
        }
    }

    #[test]
    fn circles_apart_in_xy_are_not_tagged_whatever_the_depth() {
        let s = [
            sphere(0.0, 0.0, 10.0, 1.0),
            sphere(3.0, 0.0, 50.0, 1.0),  // 3 > 2: apart
            sphere(0.0, 1.5, 90.0, 1.0),  // 1.5 < 2: overlap
            sphere(-1.2, 1.6, 20.0, 1.0), // distance exactly 2: touching, tagged
        ];
        let t = tags(&s, true);
        assert_eq!(t[0], vec![2, 3]);
        assert_eq!(t[1], Vec::<usize>::new());
        assert_eq!(t[2], vec![0, 3]);
        let all = tags(&s, false);
        assert_eq!(all[1], vec![0, 2, 3]);
        assert_eq!(t, tags_all_pairs(&s));
    }

    #[test]
    fn the_grid_tags_exactly_what_all_pairs_tag() {
        let mut rnd = crate::test_rng::units(3);
        for n in [0, 1, 2, 30, 300] {
            let mut s: Vec<Ellipsoid> = (0..n)
                .map(|_| sphere(rnd() * 200.0 - 100.0, rnd() * 50.0, 10.0, 0.1 + rnd() * 8.0))
                .collect();
            if n > 4 {
                // Exactly touching circles, on a slant.
                s[0] = sphere(0.0, 0.0, 10.0, 1.0);
                s[1] = sphere(-1.2, 1.6, 30.0, 1.0);
                s[2] = sphere(3.0, 4.0, 30.0, 4.0);
            }
            assert_eq!(tags(&s, true), tags_all_pairs(&s), "n = {n}");
        }
    }
}
