//! A point on every loop of the curve where a quadric meets the unit sphere.
//!
//! In ellipsoid A's own frame (A the unit sphere `|y| = 1`) ellipsoid B is
//! `F(y) = (y − b)ᵀN(y − b) − 1 = 0`. The curve `F = 0` on the sphere has at
//! most two loops. Each loop bounds, on one side, a disc holding no other
//! loop; F keeps one sign on that disc and vanishes on its edge, so it has
//! an extremum inside — a critical point of F on the sphere. Every great
//! circle through that point leaves the disc across the loop, so the sign
//! changes of F along two great circles through every critical point
//! (roots of a trigonometric quadratic, as on an outline) give at least one
//! point on every loop.
//!
//! The critical points solve `N(y − b) = μy`, `|y| = 1`: in N's eigenbasis
//! (`N = QΛQᵀ`, `z = Qᵀy`, `w = ΛQᵀb`) `z_i = w_i/(λ_i − μ)` with the
//! secular equation `Σ w_i²/(λ_i − μ)² = 1`, convex between its poles, so
//! every root is bracketed and found by bisection; a pole that vanishes
//! (`w_i = 0`) adds the critical points at `μ = λ_i`.

use glam::{DMat3, DVec3};

use crate::hidden::transition::{Root, TrigPoly};

/// The eigenvalues and (column) eigenvectors of a symmetric 3×3 matrix, by
/// cyclic Jacobi rotations (bounded sweeps).
pub(crate) fn eigen(a: &DMat3) -> (DVec3, DMat3) {
    let mut m = [
        a.col(0).to_array(),
        a.col(1).to_array(),
        a.col(2).to_array(),
    ];
    let mut v = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    for _sweep in 0..64 {
        let off = m[0][1].abs() + m[0][2].abs() + m[1][2].abs();
        let diag = m[0][0].abs() + m[1][1].abs() + m[2][2].abs();
        if !(off > 1e-300 && off > 1e-18 * diag) {
            break;
        }
        for (p, q) in [(0, 1), (0, 2), (1, 2)] {
            let apq = m[p][q];
            if apq == 0.0 {
                continue;
            }
            let theta = (m[q][q] - m[p][p]) / (2.0 * apq);
            let t = theta.signum() / (theta.abs() + (theta * theta + 1.0).sqrt());
            let t = if theta == 0.0 { 1.0 } else { t };
            let c = (t * t + 1.0).sqrt().recip();
            let s = t * c;
            // m ← Jᵀ m J with J the rotation in the (p, q) plane.
            for row in &mut m {
                let (mkp, mkq) = (row[p], row[q]);
                row[p] = c * mkp - s * mkq;
                row[q] = s * mkp + c * mkq;
            }
            let (mut rp, mut rq) = (m[p], m[q]);
            for (x, y) in rp.iter_mut().zip(rq.iter_mut()) {
                let (a, b) = (*x, *y);
                *x = c * a - s * b;
                *y = s * a + c * b;
            }
            (m[p], m[q]) = (rp, rq);
            for row in &mut v {
                let (vp, vq) = (row[p], row[q]);
                row[p] = c * vp - s * vq;
                row[q] = s * vp + c * vq;
            }
        }
    }
    // v[row][col]: column k is eigenvector k.
    let q = DMat3::from_cols(
        DVec3::new(v[0][0], v[1][0], v[2][0]),
        DVec3::new(v[0][1], v[1][1], v[2][1]),
        DVec3::new(v[0][2], v[1][2], v[2][2]),
    );
    (DVec3::new(m[0][0], m[1][1], m[2][2]), q)
}

/// The critical points of `F(y) = (y − b)ᵀN(y − b) − 1` on `|y| = 1` (up to
/// a few more than there are, never fewer in general position; see the
/// module notes), each a unit vector.
pub(crate) fn critical_points(n: &DMat3, b: DVec3) -> Vec<DVec3> {
    let (lam, q) = eigen(n);
    let l = lam.to_array();
    let bz = (q.transpose() * b).to_array();
    let w: [f64; 3] = [l[0] * bz[0], l[1] * bz[1], l[2] * bz[2]];
    let scale = l.iter().map(|x| x.abs()).fold(0.0, f64::max).max(1e-300);
    let wtot = w.iter().map(|x| x * x).sum::<f64>().sqrt();
    let tiny = 1e-13 * (scale + wtot);
    let mut out = Vec::with_capacity(8);
    let mut push = |z: [f64; 3]| {
        let y = q * DVec3::from_array(z);
        let len = y.length();
        if len.is_finite() && len > 0.5 {
            out.push(y / len);
        }
    };
    let mut poles_at = [0usize; 3];
    let mut np = 0;
    for (i, wi) in w.iter().enumerate() {
        if wi.abs() > tiny {
            poles_at[np] = i;
            np += 1;
        }
    }
    let poles = &poles_at[..np];
    // h, h′ and h″ at μ together (one reciprocal a pole).
    let hs = |mu: f64| -> (f64, f64, f64) {
        let (mut h0, mut h1, mut h2) = (0.0, 0.0, 0.0);
        for &i in poles {
            let r = (l[i] - mu).recip();
            let t = w[i] * w[i] * r * r;
            h0 += t;
            h1 += 2.0 * t * r;
            h2 += 6.0 * t * r * r;
        }
        (h0, h1, h2)
    };
    let h = |mu: f64| hs(mu).0;
    let z_of = |mu: f64| -> [f64; 3] {
        let mut z = [0.0; 3];
        for &i in poles {
            z[i] = w[i] / (l[i] - mu);
        }
        z
    };
    // h(μ) = 1 on (lo, hi), h − 1 changing sign there: solved as
    // `1 − h^{−½} = 0`, of the same sign, which is linear in μ near a
    // pole that dominates (Newton converges in a few steps).
    let solve = |lo: f64, hi: f64, rising: bool| {
        root_in(
            |mu| {
                let (hv, dh, _) = hs(mu);
                let r = hv.sqrt();
                (1.0 - r.recip(), 0.5 * dh / (hv * r))
            },
            lo,
            hi,
            rising,
        )
    };
    let mut pl_at = [0.0f64; 3];
    for (k, &i) in poles.iter().enumerate() {
        pl_at[k] = l[i];
    }
    pl_at[..np].sort_by(f64::total_cmp);
    let mut npl = 0;
    for k in 0..np {
        if npl == 0 || (pl_at[k] - pl_at[npl - 1]).abs() > 1e-15 * scale {
            pl_at[npl] = pl_at[k];
            npl += 1;
        }
    }
    let pl = &pl_at[..npl];
    if let (Some(&first), Some(&last)) = (pl.first(), pl.last()) {
        // Outside the poles h is monotone from 0 to ∞: one root each side.
        let reach = 1.01 * wtot + 1e-300;
        let below = |x: f64| x - reach.max(1e-15 * x.abs());
        push(z_of(solve(below(first), first, true)));
        let above = |x: f64| x + reach.max(1e-15 * x.abs());
        push(z_of(solve(last, above(last), false)));
        // Between two poles h is convex: its minimum, then a root either
        // side of it when the minimum is below 1.
        for pair in pl.windows(2) {
            let (a, b) = (pair[0], pair[1]);
            // h′ rises from −∞ to ∞ between the poles. Any point where h
            // is below 1 parts the two roots as well as the minimum does,
            // so the search stops at the first (a zero value ends it).
            let m = root_in(
                |mu| {
                    let (h0, h1, h2) = hs(mu);
                    if h0 < 1.0 { (0.0, 1.0) } else { (h1, h2) }
                },
                a,
                b,
                true,
            );
            if h(m) < 1.0 {
                push(z_of(solve(a, m, false)));
                push(z_of(solve(m, b, true)));
            } else if h(m) - 1.0 < 1e-9 {
                // A double root (F tangent to a level): the minimum itself.
                push(z_of(m));
            }
        }
    }
    // μ = λ_i where w_i vanishes: z_j = w_j/(λ_j − λ_i) off λ_i's
    // eigenspace, and the rest of the unit length along it.
    for i in 0..3 {
        if w[i].abs() > tiny {
            continue;
        }
        let same = |j: usize| (l[j] - l[i]).abs() <= 1e-12 * scale;
        if (0..3).any(|j| same(j) && w[j].abs() > tiny) {
            continue;
        }
        let mut z = [0.0; 3];
        let mut r2 = 1.0;
        for j in 0..3 {
            if !same(j) {
                z[j] = w[j] / (l[j] - l[i]);
                r2 -= z[j] * z[j];
            }
        }
        if r2 >= -1e-12 {
            z[i] = r2.max(0.0).sqrt();
            push(z);
            z[i] = -z[i];
            push(z);
        }
    }
    // With no pole at all (b = 0) the eigenvectors are the critical points.
    if poles.is_empty() {
        for i in 0..3 {
            let mut z = [0.0; 3];
            z[i] = 1.0;
            push(z);
            z[i] = -1.0;
            push(z);
        }
    }
    out
}

/// How many loops the curve `F = 0` has on the sphere, from the critical
/// points `cps` of F (values `vals`), when they are all non-degenerate
/// and off the zero level: by Morse theory the open set `F < 0` has Euler
/// characteristic (minima − saddles + maxima there), 1 for a disc (one
/// loop), 0 for an annulus or 2 for two discs (two loops). A critical
/// point's kind is the sign pattern of `N − μI` (μ its multiplier,
/// `N(y − b) = μy`) across the sphere's tangent plane. `None` when a
/// point is degenerate, or the points do not add up to the sphere's
/// characteristic 2 (one missing or repeated).
pub(crate) fn loop_count(n: &DMat3, b: DVec3, cps: &[DVec3], vals: &[f64]) -> Option<usize> {
    let (mut all, mut below) = (0i32, 0i32);
    for (k, (&c, &v)) in cps.iter().zip(vals).enumerate() {
        if cps[..k].iter().any(|&e| (e - c).length_squared() < 1e-16) {
            // The same point twice (the same root found two ways).
            continue;
        }
        if v.abs() <= 1e-12 {
            return None;
        }
        let mu = c.dot(*n * (c - b));
        let (u, w) = tangents(c);
        let h = |p: DVec3, q: DVec3| p.dot(*n * q) - mu * p.dot(q);
        let (huu, huw, hww) = (h(u, u), h(u, w), h(w, w));
        let det = huu * hww - huw * huw;
        let scale = huu.abs() + hww.abs() + huw.abs();
        if det.abs() <= 1e-9 * scale * scale || det.is_nan() {
            return None;
        }
        let kind = if det < 0.0 { -1 } else { 1 };
        all += kind;
        if v < 0.0 {
            below += kind;
        }
    }
    match (all, below) {
        (2, 1) => Some(1),
        (2, 0 | 2) => Some(2),
        _ => None,
    }
}

/// The root of `f` (given as value and slope) in the open interval
/// (lo, hi), over which f changes sign once (rising or not): Newton,
/// kept inside the bracket by bisection (bounded steps).
fn root_in(f: impl Fn(f64) -> (f64, f64), mut lo: f64, mut hi: f64, rising: bool) -> f64 {
    let mut x = 0.5 * (lo + hi);
    for _ in 0..200 {
        let (v, d) = f(x);
        if v == 0.0 || !v.is_finite() {
            break;
        }
        if (v < 0.0) == rising {
            lo = x;
        } else {
            hi = x;
        }
        let newton = x - v / d;
        // Converged: the step is at rounding (a further one would follow
        // the rounding noise of v, and of the bracket with it).
        if (newton - x).abs() <= 1e-12 * x.abs() {
            if newton > lo && newton < hi {
                x = newton;
            }
            break;
        }
        let next = if newton > lo && newton < hi {
            newton
        } else {
            0.5 * (lo + hi)
        };
        if next == x || !(next > lo && next < hi) {
            break;
        }
        x = next;
    }
    x
}

/// Two unit vectors orthogonal to the unit vector `c` and to each other.
pub(crate) fn tangents(c: DVec3) -> (DVec3, DVec3) {
    let d1 = c.any_orthonormal_vector();
    (d1, c.cross(d1))
}

/// The sign changes of F along the great circle `c·cos t + d·sin t` (c, d
/// orthonormal), pushed onto `out` as points of the sphere.
pub(crate) fn circle_crossings(n: &DMat3, b: DVec3, c: DVec3, d: DVec3, out: &mut Vec<DVec3>) {
    let g = TrigPoly::quadric(n, -b, c, d);
    let mut roots: Vec<Root> = Vec::new();
    g.roots(&mut roots);
    out.extend(roots.iter().map(|r| c * r.c + d * r.s));
}

#[cfg(test)]
mod tests {
    use super::*;

    fn f(n: &DMat3, b: DVec3, y: DVec3) -> f64 {
        (y - b).dot(*n * (y - b)) - 1.0
    }

    #[test]
    fn jacobi_diagonalises() {
        let r = DMat3::from_rotation_x(0.7) * DMat3::from_rotation_z(1.9);
        let a = r * DMat3::from_diagonal(DVec3::new(3.0, 0.5, 9.0)) * r.transpose();
        let (l, q) = eigen(&a);
        let back = q * DMat3::from_diagonal(l) * q.transpose();
        for k in 0..3 {
            assert!((back.col(k) - a.col(k)).length() < 1e-12);
        }
        let mut s = l.to_array();
        s.sort_by(f64::total_cmp);
        assert!((s[0] - 0.5).abs() < 1e-12 && (s[2] - 9.0).abs() < 1e-12);
    }

    #[test]
    fn critical_points_are_stationary_and_include_the_extremes() {
        // Random quadrics: every point returned is stationary on the sphere
        // (the gradient is along y), and no sample of the sphere is below
        // the least value found or above the greatest.
        let mut rnd = crate::test_rng::units(3);
        for _ in 0..200 {
            let r = DMat3::from_rotation_x(rnd() * 6.0) * DMat3::from_rotation_y(rnd() * 6.0);
            let l = DVec3::new(0.2 + rnd() * 4.0, 0.2 + rnd() * 4.0, 0.2 + rnd() * 4.0);
            let n = r * DMat3::from_diagonal(l) * r.transpose();
            let b = DVec3::new(rnd() - 0.5, rnd() - 0.5, rnd() - 0.5) * 3.0;
            let cps = critical_points(&n, b);
            assert!(cps.len() >= 2);
            for y in &cps {
                let g = n * (*y - b);
                let tangential = g - *y * g.dot(*y);
                assert!(
                    tangential.length() < 1e-7 * (1.0 + g.length()),
                    "{tangential}"
                );
            }
            let lo = cps
                .iter()
                .map(|y| f(&n, b, *y))
                .fold(f64::INFINITY, f64::min);
            let hi = cps
                .iter()
                .map(|y| f(&n, b, *y))
                .fold(f64::NEG_INFINITY, f64::max);
            for k in 0..2000 {
                let (t, p) = (
                    k as f64 * 0.618_034 * std::f64::consts::TAU,
                    (k as f64 + 0.5) / 2000.0,
                );
                let zc = 1.0 - 2.0 * p;
                let rr = (1.0 - zc * zc).sqrt();
                let y = DVec3::new(rr * t.cos(), rr * t.sin(), zc);
                let v = f(&n, b, y);
                assert!(v >= lo - 1e-9 && v <= hi + 1e-9, "{v} outside {lo}..{hi}");
            }
        }
    }

    fn count(n: &DMat3, b: DVec3) -> Option<usize> {
        let cps = critical_points(n, b);
        let vals: Vec<f64> = cps.iter().map(|&y| f(n, b, y)).collect();
        loop_count(n, b, &cps, &vals)
    }

    #[test]
    fn the_critical_points_count_the_loops() {
        // A sphere of radius 0.8 centred 1.2 away: one circle.
        let small = DMat3::IDENTITY * (1.0 / 0.64);
        assert_eq!(count(&small, DVec3::new(0.3, 1.1, -0.3)), Some(1));
        // A rod through the unit sphere (semi-axes 2, 0.5, 0.6 about its
        // centre): a loop round each end.
        let rod = DMat3::from_diagonal(DVec3::new(0.25, 4.0, 1.0 / 0.36));
        assert_eq!(count(&rod, DVec3::ZERO), Some(2));
        let r = DMat3::from_rotation_x(0.4) * DMat3::from_rotation_z(0.9);
        assert_eq!(
            count(&(r * rod * r.transpose()), DVec3::new(0.05, -0.1, 0.02)),
            Some(2)
        );
        // A symmetric rod (a circle of critical points): not counted.
        let round = DMat3::from_diagonal(DVec3::new(0.25, 4.0, 4.0));
        assert_eq!(count(&round, DVec3::ZERO), None);
    }

    #[test]
    fn concentric_and_symmetric_cases_give_points() {
        // b = 0, and a repeated eigenvalue with b along the axis.
        let n = DMat3::from_diagonal(DVec3::new(2.0, 2.0, 0.5));
        assert!(critical_points(&n, DVec3::ZERO).len() >= 6);
        let cps = critical_points(&n, DVec3::new(0.0, 0.0, 0.7));
        // The poles (0, 0, ±1) are among them.
        assert!(cps.iter().any(|y| (y.z - 1.0).abs() < 1e-12));
        assert!(cps.iter().any(|y| (y.z + 1.0).abs() < 1e-12));
    }
}
