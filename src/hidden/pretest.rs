//! The report's pretest: which ellipsoids can possibly obscure which.
//!
//! If the longest semi-axes are `h_i`, `h_j` and the centres `u_i`, `u_j`,
//! then `(h_i + h_j)² < (u_ix − u_jx)² + (u_iy − u_jy)²` means the two
//! bounding circles (in world x, y, orthographic like the visibility test)
//! do not overlap, so neither can obscure the other.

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
    let mut tags = vec![Vec::new(); n];
    for i in 0..n {
        for j in (i + 1)..n {
            if !pretest || may_obscure(&ellipsoids[i], &ellipsoids[j]) {
                tags[i].push(j);
                tags[j].push(i);
            }
        }
    }
    for t in &mut tags {
        t.sort_unstable();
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
    }
}
