//! The real roots of a monic quartic in closed form (Ferrari), for the
//! well-conditioned cases only: `None` whenever the answer could depend on
//! rounding, so the caller can fall back to a certified search.
//!
//! `P(x) = x⁴ + b₃x³ + b₂x² + b₁x + b₀`. With `x = y − b₃/4` it is
//! `y⁴ + py² + qy + r`, and for any root m of the resolvent cubic
//! `m³ + pm² + (p²/4 − r)m − q²/8` with `m > 0` it factors as
//! `(y² + sy + p/2 + m − h)(y² − sy + p/2 + m + h)`, `s = √(2m)`,
//! `h = q/(2s)`. The largest root m of the resolvent is never negative (the
//! cubic is −q²/8 ≤ 0 at zero), so only its nearness to zero, where h is
//! 0/0, is refused.
//!
//! Refused too, to leave them to the certified search: a quadratic factor
//! whose discriminant is within rounding of zero (a double root, a
//! tangency of the outlines), roots that a Newton step moves by more than
//! rounding would or that fall together, and any result whose signs do not
//! alternate between consecutive roots.

/// A discriminant or resolvent root this small against the terms it is
/// made of is within reach of rounding.
const TINY: f64 = 1e-9;

use std::array::from_fn;

/// The real roots (sign changes) of P, ascending, all inside
/// `(−bound, bound)`, each polished by one Newton step; with the number of
/// evaluations of P made. `None` when the case is ill-conditioned (see the
/// module notes).
#[cfg(test)] // a reference for the tests
pub fn real_roots(b: &[f64; 4], bound: f64) -> Option<([f64; 4], usize, usize)> {
    let mut r = Lanes::default();
    real_roots_lanes(&[*b], &[bound], &mut r);
    r.ok[0].then_some((r.xs[0], r.n[0], r.evals[0]))
}

/// The answers of [`real_roots_lanes`], lane by lane.
#[derive(Debug, Clone, Copy)]
pub struct Lanes<const N: usize> {
    /// The roots, ascending, +∞ past the real ones.
    pub xs: [[f64; 4]; N],
    /// How many are real.
    pub n: [usize; N],
    /// The evaluations of P made.
    pub evals: [usize; N],
    /// Whether the lane is answered (else it was refused as
    /// ill-conditioned).
    pub ok: [bool; N],
}

impl<const N: usize> Default for Lanes<N> {
    fn default() -> Self {
        Self {
            xs: [[0.0; 4]; N],
            n: [0; N],
            evals: [0; N],
            ok: [false; N],
        }
    }
}

/// [`real_roots`] for N quartics at once, worked side by side: each step
/// is one operation on every lane (the solution is a long chain of square
/// roots and divisions, so chains interleaved take little longer than
/// one).
#[inline(always)]
pub fn real_roots_lanes<const N: usize>(b: &[[f64; 4]; N], bound: &[f64; N], out: &mut Lanes<N>) {
    let value = |l: usize, x: f64| {
        let [b0, b1, b2, b3] = b[l];
        (((x + b3) * x + b2) * x + b1) * x + b0
    };
    let slope = |l: usize, x: f64| {
        let [_, b1, b2, b3] = b[l];
        ((4.0 * x + 3.0 * b3) * x + 2.0 * b2) * x + b1
    };
    // Depressed: x = y − a.
    let a: [f64; N] = from_fn(|l| 0.25 * b[l][3]);
    let a2: [f64; N] = from_fn(|l| a[l] * a[l]);
    let p: [f64; N] = from_fn(|l| b[l][2] - 6.0 * a2[l]);
    let q: [f64; N] = from_fn(|l| b[l][1] - 2.0 * a[l] * b[l][2] + 8.0 * a2[l] * a[l]);
    let r: [f64; N] = from_fn(|l| b[l][0] - a[l] * b[l][1] + a2[l] * b[l][2] - 3.0 * a2[l] * a2[l]);
    let m = resolvent_roots(&p, &q, &r);
    // (Comparisons written so that a NaN refuses.)
    let mut ok: [bool; N] = from_fn(|l| m[l] > TINY * (1.0 + p[l].abs() + r[l].abs().sqrt()));
    let s: [f64; N] = from_fn(|l| (2.0 * m[l]).sqrt());
    let h: [f64; N] = from_fn(|l| q[l] / (2.0 * s[l]));
    let base: [f64; N] = from_fn(|l| 0.5 * p[l] + m[l]);
    // The discriminants s² − 4(base ∓ h).
    let da: [f64; N] = from_fn(|l| 2.0 * m[l] - 4.0 * (base[l] - h[l]));
    let db: [f64; N] = from_fn(|l| 2.0 * m[l] - 4.0 * (base[l] + h[l]));
    for l in 0..N {
        let scale = 2.0 * (p[l].abs() + m[l]) + 4.0 * h[l].abs();
        ok[l] &= da[l].abs() > TINY * scale && db[l].abs() > TINY * scale;
    }
    // y² + sy + (base − h) and y² − sy + (base + h): the root of larger
    // size first, the other from the product (no cancellation). All four
    // are worked out and polished, the real ones kept by masks and the
    // others set to +∞ before sorting, with no branch on which are real
    // (that is random, and a mispredicted branch costs more than the
    // arithmetic).
    let big_a: [f64; N] = from_fn(|l| -0.5 * (s[l] + da[l].max(0.0).sqrt()));
    let big_b: [f64; N] = from_fn(|l| 0.5 * (s[l] + db[l].max(0.0).sqrt()));
    let mut xs: [[f64; 4]; N] = from_fn(|l| {
        [
            big_a[l] - a[l],
            (base[l] - h[l]) / big_a[l] - a[l],
            big_b[l] - a[l],
            (base[l] + h[l]) / big_b[l] - a[l],
        ]
    });
    for l in 0..N {
        let real = [da[l] > 0.0, da[l] > 0.0, db[l] > 0.0, db[l] > 0.0];
        for (x, &real) in xs[l].iter_mut().zip(&real) {
            let step = value(l, *x) / slope(l, *x);
            let small = step.abs() <= 1e-6 * (1.0 + x.abs());
            *x -= step;
            let inside = x.abs() < bound[l];
            ok[l] &= !real | (small & inside);
            *x = if real { *x } else { f64::INFINITY };
        }
        // A sorting network (the real roots are finite, so min and max
        // order them; +∞ goes last).
        let x = &mut xs[l];
        for (i, j) in [(0, 1), (2, 3), (0, 2), (1, 3), (1, 2)] {
            let (lo, hi) = (x[i].min(x[j]), x[i].max(x[j]));
            (x[i], x[j]) = (lo, hi);
        }
    }
    let n: [usize; N] = from_fn(|l| 2 * usize::from(da[l] > 0.0) + 2 * usize::from(db[l] > 0.0));
    let mut evals = n;
    for l in 0..N {
        // Distinct, and P negative, positive, negative between them.
        // (Evaluations counted as those whose results are used: the masked
        // ones are made too, but only so as not to branch.)
        let x = &xs[l];
        for k in 0..3 {
            let (x0, x1) = (x[k], x[k + 1]);
            let apart = x1 - x0 > 1e-7 * (1.0 + x0.abs().max(x1.abs()));
            let v = value(l, 0.5 * (x0 + x1));
            let sign = (v < 0.0) == (k % 2 == 0) && v != 0.0;
            let used = k + 1 < n[l];
            evals[l] += usize::from(used);
            ok[l] &= !used | (apart & sign);
        }
    }
    *out = Lanes { xs, n, evals, ok };
}

/// The largest real root of `m³ + pm² + (p²/4 − r)m − q²/8` on each lane,
/// polished by a Newton step (NaN if it is not finite).
#[inline(always)]
fn resolvent_roots<const N: usize>(p: &[f64; N], q: &[f64; N], r: &[f64; N]) -> [f64; N] {
    // m = z − p/3: z³ + P z + Q.
    let big_p: [f64; N] = from_fn(|l| -p[l] * p[l] * (1.0 / 12.0) - r[l]);
    let big_q: [f64; N] = from_fn(|l| {
        -p[l] * p[l] * p[l] * (1.0 / 108.0) + p[l] * r[l] * (1.0 / 3.0) - 0.125 * q[l] * q[l]
    });
    let disc: [f64; N] =
        from_fn(|l| 0.25 * big_q[l] * big_q[l] + big_p[l] * big_p[l] * big_p[l] * (1.0 / 27.0));
    // One real root (the common case) by Cardano, worked on every lane.
    let u: [f64; N] = from_fn(|l| -big_q[l].signum() * cbrt(0.5 * big_q[l].abs() + disc[l].sqrt()));
    let mut z: [f64; N] = from_fn(|l| {
        if u[l] == 0.0 {
            0.0
        } else {
            u[l] - big_p[l] / (3.0 * u[l])
        }
    });
    for l in 0..N {
        if disc[l] <= 0.0 {
            // Three real roots: the largest, by the trigonometric form.
            let rho = (-big_p[l] / 3.0).max(0.0).sqrt();
            z[l] = if rho == 0.0 {
                0.0
            } else {
                let c = (-0.5 * big_q[l] / (rho * rho * rho)).clamp(-1.0, 1.0);
                2.0 * rho * (c.acos() / 3.0).cos()
            };
        }
    }
    from_fn(|l| {
        let (c2, c1, c0) = (p[l], 0.25 * p[l] * p[l] - r[l], -0.125 * q[l] * q[l]);
        let m = z[l] - p[l] / 3.0;
        let f = ((m + c2) * m + c1) * m + c0;
        let d = (3.0 * m + 2.0 * c2) * m + c1;
        let step = f / d;
        let m = if d != 0.0 && step.is_finite() {
            m - step
        } else {
            m
        };
        if m.is_finite() { m } else { f64::NAN }
    })
}

/// ∛x for x > 0: a first guess from the exponent (its high word divided
/// by three, fdlibm's bias added; within about 1/32), then two Halley
/// steps, each tripling the digits. (The root is polished by Newton on the
/// resolvent afterwards.) `f64::cbrt` for anything not normal.
#[inline(always)]
fn cbrt(x: f64) -> f64 {
    if !x.is_normal() || x < 0.0 {
        return x.cbrt();
    }
    let hi = (x.to_bits() >> 32) as u32;
    let mut y = f64::from_bits(u64::from(hi / 3 + 715_094_163) << 32);
    for _ in 0..2 {
        let y3 = y * y * y;
        y *= (y3 + 2.0 * x) / (2.0 * y3 + x);
    }
    y
}

#[cfg(test)]
mod tests {
    use super::*;

    /// b₀ … b₃ of Π(x − xᵢ) over four roots.
    fn roots_of(xs: &[f64; 4]) -> [f64; 4] {
        // poly[k]: the coefficient of x^k.
        let mut poly = [1.0, 0.0, 0.0, 0.0, 0.0];
        for (deg, &x) in xs.iter().enumerate() {
            let mut next = [0.0f64; 5];
            for k in 0..=deg {
                next[k + 1] += poly[k];
                next[k] -= x * poly[k];
            }
            poly = next;
        }
        [poly[0], poly[1], poly[2], poly[3]]
    }

    #[test]
    fn cube_roots_are_exact_to_rounding() {
        let mut x = 1e-290;
        while x < 1e290 {
            for f in [1.0, 1.7, 2.9, 5.3, 7.99] {
                let v = x * f;
                let y = cbrt(v);
                assert!((y - v.cbrt()).abs() <= 1e-14 * v.cbrt(), "{v}: {y}");
            }
            x *= 1e7;
        }
        assert_eq!(cbrt(0.0), 0.0);
        assert_eq!(cbrt(8.0), 2.0);
    }

    #[test]
    fn four_known_roots() {
        let b = roots_of(&[-2.0, -0.5, 0.25, 3.0]);
        let (xs, n, _) = real_roots(&b, 20.0).expect("well conditioned");
        assert_eq!(n, 4);
        for (x, want) in xs.iter().zip([-2.0, -0.5, 0.25, 3.0]) {
            assert!((x - want).abs() < 1e-13, "{xs:?}");
        }
    }

    #[test]
    fn two_real_roots_and_a_complex_pair() {
        // (x − 1)(x + 0.3)(x² + 2x + 5).
        let mut b = [0.0; 4];
        // Expand by hand: (x² − 0.7x − 0.3)(x² + 2x + 5).
        b[3] = 2.0 - 0.7;
        b[2] = 5.0 - 1.4 - 0.3;
        b[1] = -3.5 - 0.6;
        b[0] = -1.5;
        let (xs, n, _) = real_roots(&b, 20.0).expect("well conditioned");
        assert_eq!(n, 2);
        assert!((xs[0] + 0.3).abs() < 1e-13 && (xs[1] - 1.0).abs() < 1e-13);
        // No real roots: (x² + 1)(x² − 2x + 3).
        let (_, n, _) = real_roots(&[3.0, -2.0, 4.0, -2.0], 20.0).expect("conditioned");
        assert_eq!(n, 0);
    }

    #[test]
    fn ill_conditioned_cases_are_refused() {
        // A double root (a tangency): (x − 1)²(x + 2)(x − 3).
        assert!(real_roots(&roots_of(&[1.0, 1.0, -2.0, 3.0]), 20.0).is_none());
        // Biquadratics (q = 0): the resolvent's largest root is
        // max(0, −p/2 + √r). x⁴ − 5x² + 4 = (x² − 1)(x² − 4) has m = 4.5 and
        // is solved; (x² + 1)(x² + 4) has m = 0, where h = q/2s is 0/0:
        // refused.
        let (_, n, _) = real_roots(&[4.0, 0.0, -5.0, 0.0], 20.0).expect("m > 0");
        assert_eq!(n, 4);
        assert!(real_roots(&[4.0, 0.0, 5.0, 0.0], 20.0).is_none());
    }
}
