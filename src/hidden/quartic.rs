//! The sign changes of a transition polynomial
//! `g(t) = k₀ + k₁cos t + k₂sin t + k₃cos 2t + k₄sin 2t` without
//! subdivision: through the tangent half-angle it is a quartic, whose real
//! roots are isolated by its derivatives.
//!
//! 1. Of the eight points `t = m·π/4`, take t* where |g| is largest. The
//!    discrete mean of g² over them is its exact mean (g² has degree 4 < 8),
//!    so `|g(t*)| ≥ rms g ≥ (Σ|k|)/√10`: far from zero.
//! 2. Shift the parameter by φ = t* − π (a multiple of π/4, so the new
//!    coefficients are the old ones turned by φ and 2φ) and put
//!    `x = tan(τ/2)`, `τ = t − φ`. Then `(1 + x²)²·g = P(x)`, a quartic with
//!    the same sign as g whose leading coefficient is g(t*): its roots are
//!    bounded (Cauchy: `|x| < 1 + max|b_i|` ≤ about 20 after dividing by it).
//! 3. Where it is well conditioned, P's roots come in closed form
//!    ([`ferrari`](super::ferrari)), accepted only if they agree with the
//!    signs of P at the samples' images (an odd number of roots between
//!    two knots of opposite sign, an even number otherwise). Else:
//!    P″ is a quadratic: its roots split the line where P′ is monotone, so
//!    each sign change of P′ between them brackets exactly one root of P′,
//!    found by Newton kept inside the bracket. Those roots split the line
//!    where P is monotone; each sign change of P between them brackets one
//!    root of P, found the same way. Every root reported is a certified
//!    sign change of P (its bracket ends have opposite signs); a pair of
//!    roots can be missed only within rounding of a critical point where P
//!    is itself at rounding level — a tangency, or a sliver far below any
//!    drawing tolerance, as with subdivision.
//! 4. `t = φ + 2·atan x`.
//!
//! Evaluations of P and P′ are a few multiply-adds each, with no
//! trigonometry; one `atan` per root: for the closed form's, the
//! branch-free [`atan`](super::atan) of all four candidate roots of every
//! lane, worked side by side (cheaper than one library call per real root,
//! each a long dependent chain); for the search's, `f64::atan`.

use std::f64::consts::{FRAC_1_SQRT_2, FRAC_PI_4, TAU};

use std::array::from_fn;

use super::atan::atan;
use super::ferrari::Lanes;
use super::transition::Root;

/// cos and sin of `m·π/4`, m = 0 … 7.
const CS: [(f64, f64); 8] = [
    (1.0, 0.0),
    (FRAC_1_SQRT_2, FRAC_1_SQRT_2),
    (0.0, 1.0),
    (-FRAC_1_SQRT_2, FRAC_1_SQRT_2),
    (-1.0, 0.0),
    (-FRAC_1_SQRT_2, -FRAC_1_SQRT_2),
    (0.0, -1.0),
    (FRAC_1_SQRT_2, -FRAC_1_SQRT_2),
];

/// `tan(τ/2)` at the samples τ = ±π/4, ±π/2, ±3π/4 and 0.
const SAMPLE_X: [f64; 7] = [
    -1.0 - std::f64::consts::SQRT_2,
    -1.0,
    1.0 - std::f64::consts::SQRT_2,
    0.0,
    std::f64::consts::SQRT_2 - 1.0,
    1.0,
    1.0 + std::f64::consts::SQRT_2,
];

/// The most bracketed-Newton steps per root (bisection halves the bracket
/// at every step that Newton would leave it, so 200 is never reached).
const MAX_STEPS: usize = 200;

/// The sign changes of g in [0, 2π), in increasing order, pushed onto
/// `out`, and the number of evaluations made; `None` (and nothing pushed)
/// when the coefficients are not finite or g is zero at every sample.
pub fn roots(k: &[f64; 5], out: &mut Vec<Root>) -> Option<usize> {
    roots_with(k, out, true).map(|(evals, _)| evals)
}

/// Up to N polynomials' closed forms, worked side by side
/// ([`ferrari::real_roots_lanes`](super::ferrari::real_roots_lanes)): the
/// solution is a long chain of square roots and divisions, so several
/// chains interleaved take little longer than one.
#[derive(Debug, Clone)]
pub struct Batch<const N: usize> {
    /// Each lane's quartic (a stand-in, (x² + 1)², where it has none).
    b: [[f64; 4]; N],
    bound: [f64; N],
    /// P at `SAMPLE_X`.
    values: [[f64; 7]; N],
    /// φ = m·π/4.
    m: [usize; N],
    /// Whether the lane has a quartic.
    valid: [bool; N],
    answers: Lanes<N>,
    /// atan of each root in `answers` (of all four, real or not, worked
    /// side by side).
    atans: [[f64; 4]; N],
}

impl<const N: usize> Default for Batch<N> {
    fn default() -> Self {
        Self {
            b: [[0.0; 4]; N],
            bound: [0.0; N],
            values: [[0.0; 7]; N],
            m: [0; N],
            valid: [false; N],
            answers: Lanes::default(),
            atans: [[0.0; 4]; N],
        }
    }
}

impl<const N: usize> Batch<N> {
    /// Work the closed forms of the polynomials `ks`: each made a monic
    /// quartic in `x = tan(τ/2)`, `τ = t − φ` (steps 1 and 2 of the module
    /// notes), then solved. Lane by lane, with no branch.
    #[inline(always)]
    pub fn solve(&mut self, ks: &[[f64; 5]; N]) {
        let mut g = [[0.0f64; 8]; N];
        let mut best = [(0usize, 0.0f64); N];
        for (m, &(c, s)) in CS.iter().enumerate() {
            for l in 0..N {
                let k = &ks[l];
                let v = k[0] + k[1] * c + k[2] * s + k[3] * (c * c - s * s) + k[4] * (2.0 * s * c);
                g[l][m] = v;
                // A select, not a branch (which sample is largest is random).
                let larger = v.abs() > best[l].1.abs();
                best[l] = (
                    if larger { m } else { best[l].0 },
                    if larger { v } else { best[l].1 },
                );
            }
        }
        for l in 0..N {
            let k = &ks[l];
            // φ = t* − π = (m + 4)·π/4.
            let m = (best[l].0 + 4) % 8;
            let (c1, s1) = CS[m];
            let (c2, s2) = CS[(2 * m) % 8];
            let k0 = k[0];
            let k1 = k[1] * c1 + k[2] * s1;
            let k2 = k[2] * c1 - k[1] * s1;
            let k3 = k[3] * c2 + k[4] * s2;
            let k4 = k[4] * c2 - k[3] * s2;
            // (1 + x²)²g = a₄x⁴ + a₃x³ + a₂x² + a₁x + a₀, made monic; a₄ = g(t*).
            let inv = (k0 - k1 + k3).recip();
            let b = [
                (k0 + k1 + k3) * inv,
                (2.0 * k2 + 4.0 * k4) * inv,
                (2.0 * k0 - 6.0 * k3) * inv,
                (2.0 * k2 - 4.0 * k4) * inv,
            ];
            // A quartic only if g is not zero at every sample and all is
            // finite; else a harmless stand-in, (x² + 1)², is worked.
            let valid =
                best[l].1.is_finite() && best[l].1 != 0.0 && b.iter().all(|v| v.is_finite());
            self.valid[l] = valid;
            self.b[l] = if valid { b } else { [1.0, 0.0, 2.0, 0.0] };
            self.bound[l] = 1.0 + self.b[l].iter().fold(0.0f64, |m, v| m.max(v.abs()));
            self.m[l] = m;
            // P at the images x = tan(τ/2) of the seven other samples,
            // known from the samples already made: P = (1 + x²)²·g/a₄.
            // Sample i is at τ = (i − 3)·π/4, t = φ + τ.
            for (i, (v, &x)) in self.values[l].iter_mut().zip(&SAMPLE_X).enumerate() {
                let w = 1.0 + x * x;
                *v = w * w * g[l][(m + 5 + i) % 8] * inv;
            }
        }
        super::ferrari::real_roots_lanes(&self.b, &self.bound, &mut self.answers);
        for (at, xs) in self.atans.iter_mut().zip(&self.answers.xs) {
            for (a, &x) in at.iter_mut().zip(xs) {
                *a = atan(x);
            }
        }
    }

    /// Lane l's roots, pushed onto `out` in increasing order, with the
    /// evaluations made; `None` (nothing pushed) where the closed form does
    /// not answer (ill-conditioned, not finite, or not agreeing with the
    /// samples) and [`roots`] must be asked.
    #[inline(always)]
    pub fn push(&self, l: usize, out: &mut Vec<Root>) -> Option<usize> {
        let a = &self.answers;
        let (xs, n) = (&a.xs[l], a.n[l]);
        if !(self.valid[l] && a.ok[l] && agrees(xs, n, &self.values[l], self.bound[l])) {
            return None;
        }
        let start = out.len();
        for (&x, &at) in xs[..n].iter().zip(&self.atans[l]) {
            out.push(root_from(self.m[l], x, at));
        }
        let found = &mut out[start..];
        if let [a, b] = found {
            // The common case, two roots: ordered by a select, not a branch.
            let swap = b.t < a.t;
            let (lo, hi) = (if swap { *b } else { *a }, if swap { *a } else { *b });
            (*a, *b) = (lo, hi);
        } else {
            found.sort_unstable_by(|a, b| a.t.total_cmp(&b.t));
        }
        Some(8 + a.evals[l])
    }
}

/// [`roots`], trying the closed form first only when `closed_form`; also
/// whether the closed form gave the answer.
fn roots_with(k: &[f64; 5], out: &mut Vec<Root>, closed_form: bool) -> Option<(usize, bool)> {
    let mut batch = Batch::<1>::default();
    batch.solve(&[*k]);
    if !batch.valid[0] {
        return None;
    }
    if closed_form && let Some(evals) = batch.push(0, out) {
        return Some((evals, true));
    }
    let start = out.len();
    let samples = from_fn(|i| (SAMPLE_X[i], batch.values[0][i]));
    let (b, bound, m) = (&batch.b[0], batch.bound[0], batch.m[0]);
    let evals = 8 + search(b, bound, &samples, &mut |x| out.push(root_at(m, x)));
    out[start..].sort_unstable_by(|a, b| a.t.total_cmp(&b.t));
    Some((evals, false))
}

/// The root of g at the root x of P, φ = m·π/4: `t = φ + 2·atan x` in
/// [0, 2π).
#[inline(always)]
fn root_at(m: usize, x: f64) -> Root {
    root_from(m, x, x.atan())
}

/// [`root_at`], given `atan_x` = atan x.
#[inline(always)]
fn root_from(m: usize, x: f64, atan_x: f64) -> Root {
    let t = m as f64 * FRAC_PI_4 + 2.0 * atan_x;
    // cos and sin of τ = 2·atan x, rational in x, turned by φ.
    let d = (1.0 + x * x).recip();
    let (ct, st) = ((1.0 - x * x) * d, 2.0 * x * d);
    let (cp, sp) = CS[m];
    // Into [0, 2π) without a branch: t ± 2π or t + 0.
    let turns = f64::from(u8::from(t < 0.0)) - f64::from(u8::from(t >= TAU));
    Root {
        t: t + TAU * turns,
        c: cp * ct - sp * st,
        s: sp * ct + cp * st,
    }
}

/// The sign changes of the monic quartic b (roots inside (−bound, bound))
/// by isolation through its derivatives (see the module notes), each passed
/// to `push`; `samples` are P's known values at the sample images. Returns
/// the evaluations made.
fn search(
    b: &[f64; 4],
    bound: f64,
    samples: &[(f64, f64); 7],
    push: &mut impl FnMut(f64),
) -> usize {
    let mut evals = 0;
    let value = |x: f64| (((x + b[3]) * x + b[2]) * x + b[1]) * x + b[0];
    let slope = |x: f64| ((4.0 * x + 3.0 * b[3]) * x + 2.0 * b[2]) * x + b[1];
    let bend = |x: f64| (12.0 * x + 6.0 * b[3]) * x + 2.0 * b[2];
    let p = |x: f64| [value(x), slope(x), bend(x)];
    let dp = |x: f64| [slope(x), bend(x), 24.0 * x + 6.0 * b[3]];
    // P″/12 = x² + (b₃/2)x + b₂/6: its roots split (−B, B), which holds
    // every root of P, into pieces where P is convex or concave.
    let (h, q) = (0.25 * b[3], b[2] / 6.0);
    let disc = h * h - q;
    let concave = if disc > 0.0 {
        let r = disc.sqrt();
        // −h ∓ r without cancellation: the larger root from the sum, the
        // other from the product q.
        let big = if h > 0.0 { -h - r } else { -h + r };
        let small = if big != 0.0 { q / big } else { 0.0 };
        (big.min(small), big.max(small))
    } else {
        (f64::NAN, f64::NAN)
    };
    // The pieces: split at the turning points of P′ and, to start every
    // search close, at the images x = tan(τ/2) of the other seven samples,
    // where P = (1 + x²)²·g/a₄ is known from the samples already made.
    // Each knot is (x, P(x)).
    let mut knots = [(0.0f64, 0.0f64); 11];
    knots[0] = (-bound, value(-bound));
    let mut n = 1;
    let mut add = |x: f64, v: f64| {
        if x > -bound && x < bound {
            knots[n] = (x, v);
            n += 1;
        }
    };
    // Merge the two sorted lists (NaN, no turning points, merges last and
    // is left out).
    let turns = [concave.0, concave.1];
    let mut e = 0;
    for &(x, v) in samples {
        while e < 2 && turns[e] <= x {
            add(turns[e], value(turns[e]));
            evals += 1;
            e += 1;
        }
        add(x, v);
    }
    for &x in &turns[e..] {
        add(x, value(x));
        evals += 1;
    }
    knots[n] = (bound, value(bound));
    evals += 2;
    let knots = &knots[..=n];
    for w in knots.windows(2) {
        let ((a, fa), (b, fb)) = (w[0], w[1]);
        if (fa < 0.0) != (fb < 0.0) {
            // One root, searched from the secant point.
            let x0 = secant(a, fa, b, fb);
            let (x, e) = solve(&p, a, b, fa < 0.0, x0, p(x0));
            evals += e + 1;
            push(x);
            continue;
        }
        // σ = −1 where P is concave (between the roots of P″), +1 where
        // convex.
        let mid = 0.5 * (a + b);
        let sigma = if mid > concave.0 && mid < concave.1 {
            -1.0
        } else {
            1.0
        };
        if sigma * fa <= 0.0 {
            continue;
        }
        // Convex and positive at both ends (or concave and negative),
        // turning inside: two roots when the turning point (the root of
        // P′, monotone here) is on the other side of zero.
        let (da, db) = (slope(a), slope(b));
        evals += 2;
        if sigma * da < 0.0 && sigma * db > 0.0 {
            let x0 = secant(a, da, b, db);
            let (mid, e) = solve(&dp, a, b, da < 0.0, x0, dp(x0));
            let fm = value(mid);
            evals += e + 2;
            if (fm < 0.0) != (fa < 0.0) {
                let x0 = secant(a, fa, mid, fm);
                let (x, e) = solve(&p, a, mid, fa < 0.0, x0, p(x0));
                push(x);
                let y0 = secant(mid, fm, b, fb);
                let (y, f) = solve(&p, mid, b, fm < 0.0, y0, p(y0));
                push(y);
                evals += e + f + 2;
            }
        }
    }
    evals
}

/// Whether the roots `xs[..n]` agree with P's signs at the sample knots
/// inside (−bound, bound): P > 0 at −bound, so P is negative at a knot
/// exactly when an odd number of roots lie below it; and no root is on a
/// knot. Written without branches (the outcomes are random, and a
/// mispredicted branch costs more than the whole test).
#[inline(always)]
fn agrees(xs: &[f64; 4], n: usize, values: &[f64; 7], bound: f64) -> bool {
    let r: [f64; 4] = std::array::from_fn(|i| if i < n { xs[i] } else { f64::INFINITY });
    let mut ok = true;
    for (&x, &v) in SAMPLE_X.iter().zip(values) {
        let mut below = 0u32;
        let mut on = false;
        for &root in &r {
            below += u32::from(root < x);
            on |= root == x;
        }
        let outside = x.abs() >= bound;
        ok &= outside | (!on & ((below & 1 == 1) == (v < 0.0)));
    }
    ok
}

/// Where the chord from (a, fa) to (b, fb) crosses zero, or the midpoint
/// should that not lie strictly inside.
#[inline]
fn secant(a: f64, fa: f64, b: f64, fb: f64) -> f64 {
    let x = a - fa * ((b - a) / (fb - fa));
    if x > a && x < b { x } else { 0.5 * (a + b) }
}

/// The root of `f` (value, first and second derivatives) in `[lo, hi]`,
/// where it changes sign (`lo_neg`: it is negative at lo), from `x` (its
/// values `v`): Halley's steps kept inside the bracket, bisection when one
/// would leave it. Returns the root and the evaluations made.
fn solve(
    f: &impl Fn(f64) -> [f64; 3],
    mut lo: f64,
    mut hi: f64,
    lo_neg: bool,
    mut x: f64,
    mut v: [f64; 3],
) -> (f64, usize) {
    let mut evals = 0;
    for _ in 0..MAX_STEPS {
        if v[0] == 0.0 {
            return (x, evals);
        }
        // Halley's step (cubic convergence); stop when Newton's step is
        // below 1e-9 of the scale (the error left after a step is then at
        // rounding level; Halley's own step is also small near a turning
        // point, far from any root, so it is not the test).
        let step = 2.0 * v[0] * v[1] / (2.0 * v[1] * v[1] - v[0] * v[2]);
        let next = x - step;
        if v[0].abs() <= 1e-9 * (1.0 + x.abs()) * v[1].abs() {
            return (if next >= lo && next <= hi { next } else { x }, evals);
        }
        x = if next > lo && next < hi {
            next
        } else {
            0.5 * (lo + hi)
        };
        if hi - lo <= 4.0 * f64::EPSILON * (1.0 + x.abs()) {
            return (x, evals);
        }
        v = f(x);
        evals += 1;
        if (v[0] < 0.0) == lo_neg {
            lo = x;
        } else {
            hi = x;
        }
    }
    (x, evals)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn eval(k: &[f64; 5], t: f64) -> f64 {
        k[0] + k[1] * t.cos() + k[2] * t.sin() + k[3] * (2.0 * t).cos() + k[4] * (2.0 * t).sin()
    }

    fn closed(k: [f64; 5]) -> Vec<f64> {
        let mut v = Vec::new();
        roots(&k, &mut v).expect("finite");
        for r in &v {
            // The cosine and sine agree with t.
            assert!(
                (r.c - r.t.cos()).abs() < 1e-14 && (r.s - r.t.sin()).abs() < 1e-14,
                "{r:?}"
            );
        }
        v.iter().map(|r| r.t).collect()
    }

    /// Sign changes of g over a dense grid of n points.
    fn dense(k: &[f64; 5], n: usize) -> usize {
        (0..n)
            .filter(|&i| {
                let a = eval(k, TAU * i as f64 / n as f64);
                let b = eval(k, TAU * (i + 1) as f64 / n as f64);
                (a < 0.0) != (b < 0.0)
            })
            .count()
    }

    #[test]
    fn known_roots_are_found_exactly() {
        // 0.25 + cos t: cos t = −¼.
        let r = closed([0.25, 1.0, 0.0, 0.0, 0.0]);
        let t0 = (-0.25f64).acos();
        assert_eq!(r.len(), 2, "{r:?}");
        assert!((r[0] - t0).abs() < 1e-14 && (r[1] - (TAU - t0)).abs() < 1e-14);
        // sin 2t: zeros at the samples themselves, kπ/2.
        let r = closed([0.0, 0.0, 0.0, 0.0, 1.0]);
        assert_eq!(r.len(), 4, "{r:?}");
        for (i, t) in r.iter().enumerate() {
            let want = i as f64 * std::f64::consts::FRAC_PI_2;
            assert!((t - want).abs() < 1e-14, "{r:?}");
        }
        // The near-biquadratic quartic of the reference notes: 4 roots.
        let k = [0.3, 1e-9, -1e-9, 0.7, 1e-10];
        let r = closed(k);
        assert_eq!(r.len(), 4, "{r:?}");
        assert!(r.iter().all(|&t| eval(&k, t).abs() < 1e-14));
        // A tangency (double root at π) and a constant: no sign change.
        assert!(closed([1.0, 1.0, 0.0, 0.0, 0.0]).is_empty());
        assert!(closed([2.0, 0.0, 0.0, 0.0, 0.0]).is_empty());
        // Nothing to work on.
        assert!(roots(&[0.0; 5], &mut Vec::new()).is_none());
        assert!(roots(&[f64::NAN, 1.0, 0.0, 0.0, 0.0], &mut Vec::new()).is_none());
    }

    #[test]
    fn random_polynomials_match_dense_sign_scanning() {
        let mut rnd = crate::test_rng::signed_units(99);
        for i in 0..3000 {
            // Every third one with coefficients of very different sizes.
            let scale = |r: f64| {
                if i % 3 == 0 {
                    r * 10f64.powf(4.0 * r)
                } else {
                    r
                }
            };
            let k = [
                scale(rnd()),
                scale(rnd()),
                scale(rnd()),
                scale(rnd()),
                scale(rnd()),
            ];
            let r = closed(k);
            assert_eq!(r.len(), dense(&k, 20_000), "{k:?} {r:?}");
            let size: f64 = k.iter().map(|v| v.abs()).sum();
            for w in r.windows(2) {
                assert!(w[0] < w[1], "{k:?} {r:?}");
            }
            for &t in &r {
                assert!((0.0..TAU).contains(&t));
                assert!(eval(&k, t).abs() < 1e-13 * size, "{k:?} {t}");
                // A true sign change: opposite signs just either side.
                let (a, b) = (eval(&k, t - 1e-7), eval(&k, t + 1e-7));
                assert!((a < 0.0) != (b < 0.0), "{k:?} {t}");
            }
        }
    }

    #[test]
    fn the_closed_form_and_the_search_agree() {
        // Outline-like polynomials (a constant term near the others' size,
        // so most have real roots) and raw random ones.
        let mut rng = crate::test_rng::Lcg::new(7);
        let mut closed = 0;
        for i in 0..20_000 {
            let k: [f64; 5] = std::array::from_fn(|_| rng.signed());
            let k = if i % 2 == 0 {
                [k[0] * 0.5, k[1], k[2], 0.3 * k[3], 0.3 * k[4]]
            } else {
                k
            };
            let (mut fast, mut slow) = (Vec::new(), Vec::new());
            let (_, answered) = roots_with(&k, &mut fast, true).expect("finite");
            roots_with(&k, &mut slow, false).expect("finite");
            assert_eq!(fast.len(), slow.len(), "{k:?} {fast:?} {slow:?}");
            for (a, b) in fast.iter().zip(&slow) {
                assert!((a.t - b.t).abs() < 1e-11, "{k:?} {fast:?} {slow:?}");
            }
            closed += usize::from(answered);
        }
        // The closed form is the common path, not a rarity.
        assert!(closed > 19_000, "{closed}");
    }

    #[test]
    fn close_root_pairs_are_kept() {
        // g = cos t − cos ε: roots at ±ε, a visible sliver 2ε wide, for ε
        // down to 1e-6.
        for e in [1e-2f64, 1e-4, 1e-6] {
            let k = [-e.cos(), 1.0, 0.0, 0.0, 0.0];
            let r = closed(k);
            assert_eq!(r.len(), 2, "{e}: {r:?}");
            assert!(
                (r[0] - e).abs() < 1e-9 && (r[1] - (TAU - e)).abs() < 1e-9,
                "{r:?}"
            );
        }
    }
}
