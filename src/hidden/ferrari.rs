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

/// The real roots (sign changes) of P, ascending, all inside
/// `(−bound, bound)`, each polished by one Newton step; with the number of
/// evaluations of P made. `None` when the case is ill-conditioned (see the
/// module notes).
pub fn real_roots(b: &[f64; 4], bound: f64) -> Option<([f64; 4], usize, usize)> {
    let [b0, b1, b2, b3] = *b;
    let value = |x: f64| (((x + b3) * x + b2) * x + b1) * x + b0;
    let slope = |x: f64| ((4.0 * x + 3.0 * b3) * x + 2.0 * b2) * x + b1;
    // Depressed: x = y − a.
    let a = 0.25 * b3;
    let a2 = a * a;
    let p = b2 - 6.0 * a2;
    let q = b1 - 2.0 * a * b2 + 8.0 * a2 * a;
    let r = b0 - a * b1 + a2 * b2 - 3.0 * a2 * a2;
    let m = resolvent_root(p, q, r)?;
    let terms = 1.0 + p.abs() + r.abs().sqrt();
    // (Comparisons written so that a NaN refuses.)
    let clear = m > TINY * terms;
    if !clear {
        return None;
    }
    let s = (2.0 * m).sqrt();
    let h = q / (2.0 * s);
    let base = 0.5 * p + m;
    // The discriminants s² − 4(base ∓ h).
    let scale = 2.0 * (p.abs() + m) + 4.0 * h.abs();
    let (da, db) = (2.0 * m - 4.0 * (base - h), 2.0 * m - 4.0 * (base + h));
    if da.abs() <= TINY * scale || db.abs() <= TINY * scale {
        return None;
    }
    // y² + sy + (base − h) and y² − sy + (base + h): the root of larger
    // size first, the other from the product (no cancellation). All four
    // are worked out and polished, the real ones kept by masks and the
    // others set to +∞ before sorting, with no branch on which are real
    // (that is random, and a mispredicted branch costs more than the
    // arithmetic).
    let real = [da > 0.0, da > 0.0, db > 0.0, db > 0.0];
    let n = 2 * usize::from(da > 0.0) + 2 * usize::from(db > 0.0);
    let big_a = -0.5 * (s + da.max(0.0).sqrt());
    let big_b = 0.5 * (s + db.max(0.0).sqrt());
    let mut xs = [
        big_a - a,
        (base - h) / big_a - a,
        big_b - a,
        (base + h) / big_b - a,
    ];
    let mut ok = true;
    for (x, &real) in xs.iter_mut().zip(&real) {
        let (v, d) = (value(*x), slope(*x));
        let step = v / d;
        let small = step.abs() <= 1e-6 * (1.0 + x.abs());
        *x -= step;
        let inside = x.abs() < bound;
        ok &= !real | (small & inside);
        *x = if real { *x } else { f64::INFINITY };
    }
    if !ok {
        return None;
    }
    // A sorting network (the real roots are finite, so min and max order
    // them; +∞ goes last).
    for (i, j) in [(0, 1), (2, 3), (0, 2), (1, 3), (1, 2)] {
        let (lo, hi) = (xs[i].min(xs[j]), xs[i].max(xs[j]));
        (xs[i], xs[j]) = (lo, hi);
    }
    // Distinct, and P negative, positive, negative between them.
    // (Evaluations counted as those whose results are used: the masked
    // ones are made too, but only so as not to branch.)
    let mut evals = n;
    for k in 0..3 {
        let (x0, x1) = (xs[k], xs[k + 1]);
        let apart = x1 - x0 > 1e-7 * (1.0 + x0.abs().max(x1.abs()));
        let v = value(0.5 * (x0 + x1));
        let sign = (v < 0.0) == (k % 2 == 0) && v != 0.0;
        let used = k + 1 < n;
        evals += usize::from(used);
        ok &= !used | (apart & sign);
    }
    if !ok {
        return None;
    }
    Some((xs, n, evals))
}

/// The largest real root of `m³ + pm² + (p²/4 − r)m − q²/8`, polished by a
/// Newton step; `None` if it is not finite.
fn resolvent_root(p: f64, q: f64, r: f64) -> Option<f64> {
    let (c2, c1, c0) = (p, 0.25 * p * p - r, -0.125 * q * q);
    // m = z − p/3: z³ + P z + Q.
    let big_p = -p * p / 12.0 - r;
    let big_q = -p * p * p / 108.0 + p * r / 3.0 - 0.125 * q * q;
    let disc = 0.25 * big_q * big_q + big_p * big_p * big_p / 27.0;
    let z = if disc > 0.0 {
        let u = -big_q.signum() * cbrt(0.5 * big_q.abs() + disc.sqrt());
        if u == 0.0 { 0.0 } else { u - big_p / (3.0 * u) }
    } else {
        let rho = (-big_p / 3.0).max(0.0).sqrt();
        if rho == 0.0 {
            0.0
        } else {
            let c = (-0.5 * big_q / (rho * rho * rho)).clamp(-1.0, 1.0);
            2.0 * rho * (c.acos() / 3.0).cos()
        }
    };
    let mut m = z - p / 3.0;
    let f = ((m + c2) * m + c1) * m + c0;
    let d = (3.0 * m + 2.0 * c2) * m + c1;
    if d != 0.0 {
        let step = f / d;
        if step.is_finite() {
            m -= step;
        }
    }
    m.is_finite().then_some(m)
}

/// ∛x for x > 0: a first guess from the exponent (its high word divided
/// by three, fdlibm's bias added; within about 1/32), then two Halley
/// steps, each tripling the digits. (The root is polished by Newton on the
/// resolvent afterwards.) `f64::cbrt` for anything not normal.
#[inline]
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
