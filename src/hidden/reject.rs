//! Cheap exact tests, made before any root isolation, that an occluder
//! cannot change an outline's visibility, or hides all of it.
//!
//! On the picture plane (map x′, y′) each outline bounds the region
//! `(x − c)ᵀS(x − c) ≤ 1` ([`Footprint`]). Its support function along a
//! direction n is `h(n) = √(nᵀS⁻¹n)`, so two regions are disjoint when some
//! n has `n·(c_b − c_a) > h_a(n) + h_b(n)` ([`separated`]); region a lies in
//! region b when `|c_a − c_b|_S_b + max_{x ∈ a − c_a} |x|_S_b < 1`, the
//! second term `√λ_max(S_b·S_a⁻¹)` ([`inside`]). Both are sufficient
//! conditions only, with a relative margin of [`MARGIN`] so rounding can
//! never turn a touching pair into a "disjoint" one.
//!
//! In depth, outline i is the curve `X(t)` on its contour generator, whose
//! z′ ranges over `c_z ± √(u_z² + w_z²)`; an occluder's image ranges over
//! its front and back. An occluder whose front is not nearer than the
//! curve's farthest point hides none of it; one whose back is nearer than
//! the curve's nearest point cannot meet the curve, so only its outline
//! matters (see `exact::visibility`).

use glam::{DMat2, DVec2};

/// The relative safety margin of the tests.
pub const MARGIN: f64 = 1e-9;

/// An outline's region on the picture plane: `(x − centre)ᵀS(x − centre) ≤ 1`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Footprint {
    /// The centre (map x′, y′).
    pub centre: DVec2,
    /// S, symmetric positive definite.
    pub s: DMat2,
    /// S⁻¹.
    pub inv: DMat2,
    /// det S.
    pub det: f64,
}

impl Footprint {
    /// The region of the conic S (symmetric positive definite) about `centre`.
    pub fn new(centre: DVec2, s: DMat2) -> Self {
        Self {
            centre,
            s,
            inv: s.inverse(),
            det: s.determinant(),
        }
    }

    /// `h(n)²  = nᵀS⁻¹n`: the squared half-width along the unit normal n,
    /// times |n|².
    #[inline]
    fn support2(&self, n: DVec2) -> f64 {
        n.dot(self.inv * n)
    }
}

/// Whether the closed regions of `a` and `b` are certainly disjoint: a
/// separating line normal to the line of centres d, to `S_a d` or to
/// `S_b d` (the last two are the tangent lines of a and b facing the other).
///
/// Along n the gap is `n·d > (h_a + h_b)(1 + MARGIN)`; squared, with
/// `L = (n·d)²/(1 + MARGIN)² − h_a² − h_b²`, it is `n·d > 0`, `L > 0` and
/// `L² > 4h_a²h_b²`: no square root, and the three normals tried without a
/// branch (which of them separates is random). The margin is far above the
/// rounding of L, so a touching pair is never called disjoint.
pub fn separated(a: &Footprint, b: &Footprint) -> bool {
    const SHRINK: f64 = 1.0 / ((1.0 + MARGIN) * (1.0 + MARGIN));
    let d = b.centre - a.centre;
    let gap = |n: DVec2| {
        let along = n.dot(d);
        let (ha2, hb2) = (a.support2(n), b.support2(n));
        let l = along * along * SHRINK - ha2 - hb2;
        (along > 0.0) & (l > 0.0) & (l * l > 4.0 * ha2 * hb2)
    };
    gap(d) | gap(a.s * d) | gap(b.s * d)
}

/// Whether the closed region of `a` lies certainly strictly inside the
/// region of `b`.
pub fn inside(a: &Footprint, b: &Footprint) -> bool {
    // λ_max ≥ √(λ₁λ₂) = √(det S_b / det S_a) ≥ 1 when a is no smaller
    // than b, and off ≥ 1 when a's centre is not inside b: then a cannot
    // be inside. (Both in one branch, taken far less often than either.)
    let d = a.centre - b.centre;
    let off2 = d.dot(b.s * d);
    if !((b.det < a.det) & (off2 < 1.0)) {
        return false;
    }
    let off = off2.sqrt();
    // λ_max of X = S_b·S_a⁻¹ (similar to a symmetric positive definite
    // matrix, so its eigenvalues are real and positive).
    let x = b.s * a.inv;
    let half = 0.5 * (x.col(0).x + x.col(1).y);
    let det = x.determinant();
    let lmax = half + (half * half - det).max(0.0).sqrt();
    off + lmax.sqrt() < 1.0 - MARGIN
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use std::f64::consts::TAU;

    /// A footprint with semi-axes (p, q) turned by θ.
    fn footprint(c: DVec2, p: f64, q: f64, th: f64) -> Footprint {
        let r = DMat2::from_angle(th);
        let d = DMat2::from_diagonal(DVec2::new(1.0 / (p * p), 1.0 / (q * q)));
        Footprint::new(c, r * d * r.transpose())
    }

    /// Points of a's boundary and interior (dense polar sampling, from its
    /// own parametrisation, not from S⁻¹).
    fn samples(c: DVec2, p: f64, q: f64, th: f64) -> Vec<DVec2> {
        let r = DMat2::from_angle(th);
        let mut v = Vec::new();
        for k in 0..720 {
            let t = TAU * k as f64 / 720.0;
            for rho in [1.0, 0.999, 0.5, 0.0] {
                v.push(c + r * DVec2::new(p * t.cos(), q * t.sin()) * rho);
            }
        }
        v
    }

    fn value(f: &Footprint, x: DVec2) -> f64 {
        let d = x - f.centre;
        d.dot(f.s * d)
    }

    #[test]
    fn clear_cases_are_decided() {
        let a = footprint(DVec2::ZERO, 2.0, 1.0, 0.3);
        // Far apart: separated, neither inside.
        let b = footprint(DVec2::new(10.0, 0.0), 1.0, 3.0, -0.2);
        assert!(separated(&a, &b) && separated(&b, &a));
        assert!(!inside(&a, &b) && !inside(&b, &a));
        // Overlapping: neither.
        let b = footprint(DVec2::new(2.5, 0.0), 1.0, 1.0, 0.0);
        assert!(!separated(&a, &b));
        // Small in big.
        let s = footprint(DVec2::new(0.3, 0.1), 0.2, 0.1, 1.0);
        assert!(inside(&s, &a) && !inside(&a, &s) && !separated(&a, &s));
        // Thin, long, side by side and parallel: the line of centres alone
        // would not separate them, the tangent lines do.
        let a = footprint(DVec2::ZERO, 10.0, 0.5, 0.0);
        let b = footprint(DVec2::new(3.0, 1.2), 10.0, 0.5, 0.0);
        assert!(separated(&a, &b));
        // Touching circles are not called disjoint, equal ones not inside.
        let a = footprint(DVec2::ZERO, 1.0, 1.0, 0.0);
        let b = footprint(DVec2::new(2.0, 0.0), 1.0, 1.0, 0.0);
        assert!(!separated(&a, &b));
        assert!(!inside(&a, &a));
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(400))]

        #[test]
        fn the_tests_never_contradict_dense_sampling(
            cx in -4.0..4.0f64, cy in -4.0..4.0f64,
            p1 in 0.05..3.0f64, q1 in 0.05..3.0f64, t1 in 0.0..TAU,
            p2 in 0.05..3.0f64, q2 in 0.05..3.0f64, t2 in 0.0..TAU,
        ) {
            let a = footprint(DVec2::ZERO, p1, q1, t1);
            let b = footprint(DVec2::new(cx, cy), p2, q2, t2);
            let sa = samples(DVec2::ZERO, p1, q1, t1);
            let sb = samples(DVec2::new(cx, cy), p2, q2, t2);
            if separated(&a, &b) {
                // No point of either region lies in the other.
                prop_assert!(sa.iter().all(|x| value(&b, *x) > 1.0));
                prop_assert!(sb.iter().all(|x| value(&a, *x) > 1.0));
            }
            if inside(&a, &b) {
                prop_assert!(sa.iter().all(|x| value(&b, *x) < 1.0));
            }
            if inside(&b, &a) {
                prop_assert!(sb.iter().all(|x| value(&a, *x) < 1.0));
            }
        }
    }
}
