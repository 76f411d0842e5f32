//! The arctangent without a branch, for the lanes of the closed form.
//!
//! `atan x` for x of either sign and any size: with `a = |x|`, the
//! argument is brought into [0, 1] by `atan a = π/2 − atan(1/a)`, then into
//! [−tan(π/8), tan(π/8)] by `atan b = π/4 + atan((b − 1)/(b + 1))`; there
//! `atan z = z + z·w·P(w)`, `w = z²`, P of degree 10 (interpolating the
//! smooth part `(atan √w / √w − 1)/w` at Chebyshev nodes). Every step is
//! worked whichever way the tests go, and the tests choose between the
//! results, so N arguments side by side compile to vector operations. The
//! error is within about two units in the last place of `f64::atan`
//! (tested below), and the result is finite and in [−π/2, π/2] for every
//! argument but NaN.

use std::f64::consts::{FRAC_PI_2, FRAC_PI_4};

/// P's coefficients, constant term first.
const P: [f64; 11] = [
    -0.3333333333333333,
    0.1999999999999552,
    -0.14285714284666542,
    0.11111111015256361,
    -0.09090904578123903,
    0.07692183190826087,
    -0.06664511447381948,
    0.0585814891280221,
    -0.0508544973794026,
    0.03923165829558719,
    -0.01917688711906226,
];

/// tan(π/8) = √2 − 1.
const TAN_PI_8: f64 = 0.414_213_562_373_095_03;

/// atan x (see the module notes).
#[inline(always)]
pub fn atan(x: f64) -> f64 {
    let a = x.abs();
    // min(a, 1/a): a itself up to 1, else its reciprocal (1/∞ = 0, and
    // 1/0 = ∞ is not chosen).
    let flip = a > 1.0;
    let b = if flip { a.recip() } else { a };
    let turn = b > TAN_PI_8;
    let z = if turn { (b - 1.0) / (b + 1.0) } else { b };
    let w = z * z;
    let mut p = P[10];
    for &k in P[..10].iter().rev() {
        p = p * w + k;
    }
    let r = z + z * w * p + if turn { FRAC_PI_4 } else { 0.0 };
    let r = if flip { FRAC_PI_2 - r } else { r };
    r.copysign(x)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// |atan x − f64::atan x| within `ulps` of the result's size (and of
    /// the smallest normal, for results near zero).
    fn close(x: f64, ulps: f64) -> bool {
        let (got, want) = (atan(x), x.atan());
        (got - want).abs() <= ulps * f64::EPSILON * want.abs().max(f64::MIN_POSITIVE)
    }

    #[test]
    fn edges_and_exact_values() {
        assert_eq!(atan(0.0).to_bits(), 0.0f64.to_bits());
        assert_eq!(atan(-0.0).to_bits(), (-0.0f64).to_bits());
        assert_eq!(atan(f64::INFINITY), FRAC_PI_2);
        assert_eq!(atan(f64::NEG_INFINITY), -FRAC_PI_2);
        assert!(atan(f64::NAN).is_nan());
        for x in [
            1.0,
            -1.0,
            TAN_PI_8,
            1.0 / TAN_PI_8,
            1e-300,
            5e-324,
            1e300,
            f64::MAX,
        ] {
            assert!(close(x, 2.0), "{x}: {} against {}", atan(x), x.atan());
        }
    }

    #[test]
    fn dense_sweep_within_two_ulps() {
        // Every magnitude from 1e-8 to 1e8, and both sides of each switch.
        let mut x = 1e-8;
        while x < 1e8 {
            for s in [1.0, -1.0] {
                assert!(close(s * x, 2.0), "{}", s * x);
            }
            x *= 1.000_37;
        }
        for edge in [1.0, TAN_PI_8] {
            for k in -200..=200 {
                let x = edge + k as f64 * f64::EPSILON;
                assert!(close(x, 2.0), "{x}");
                assert!(close(1.0 / x, 2.0), "{}", 1.0 / x);
            }
        }
    }

    proptest! {
        #[test]
        fn any_finite_argument(x in proptest::num::f64::NORMAL | proptest::num::f64::SUBNORMAL | proptest::num::f64::ZERO) {
            prop_assert!(close(x, 2.0), "{}: {} against {}", x, atan(x), x.atan());
            prop_assert!(atan(x).abs() <= FRAC_PI_2);
        }
    }
}
