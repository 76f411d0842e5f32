//! Where visibility can change along an outline: the roots of two
//! trigonometric polynomials of degree 2 per occluder, found by certified
//! subdivision (reference notes §3d).
//!
//! Along outline i, `X(t) = c_i + u·cos t + w·sin t` (map space). For an
//! occluder j put `d(t) = X(t) − c_j`. Visibility against j can change only
//! where
//!
//! * `dᵀM_j d − 1 = 0`: the outline pierces j's surface, or
//! * `d_xyᵀS_j d_xy − 1 = 0` (S_j j's profile conic): the outline crosses
//!   j's outline,
//!
//! and each of these is `g(t) = k₀ + k₁cos t + k₂sin t + k₃cos 2t + k₄sin 2t`.
//!
//! Roots are isolated by subdividing [0, 2π), with g and g′ known at both
//! ends of each interval and L₂ = |k₁| + |k₂| + 4(|k₃| + |k₄|) ≥ max|g″|:
//!
//! * no root, when g(a), g(b) have one sign and the Taylor lower bounds from
//!   both ends stay on that side over their halves:
//!   `|g(a)| ± g′(a)·h/2 − L₂h²/8 > 0` and the same from b;
//! * exactly one root, when g changes sign and g′ cannot vanish:
//!   g′(a), g′(b) of one sign with `|g′(a)| + |g′(b)| > L₂·h`.
//!
//! A lone sign change is then polished by Newton kept inside the bracket. An interval narrower than
//! [`MIN_WIDTH`] that is neither certified nor changes sign holds only a
//! tangency (an even root), which never changes visibility, or two simple
//! roots closer than [`MIN_WIDTH`] — a sliver far below any drawing
//! tolerance — and is left out.

use glam::{DMat2, DMat3, DVec3};

use super::quartic::Batch;

/// The narrowest interval subdivision goes to (radians of the outline's
/// parameter).
pub const MIN_WIDTH: f64 = 1e-12;

/// A root: the parameter t in [0, 2π) with its cosine and sine (so the
/// point there needs no trigonometry).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Root {
    /// t.
    pub t: f64,
    /// cos t.
    pub c: f64,
    /// sin t.
    pub s: f64,
}

impl Root {
    /// The root at `t`, its cosine and sine computed.
    pub fn at(t: f64) -> Self {
        let (s, c) = t.sin_cos();
        Self { t, c, s }
    }
}

/// `k₀ + k₁cos t + k₂sin t + k₃cos 2t + k₄sin 2t`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrigPoly {
    /// The coefficients k₀ … k₄.
    pub k: [f64; 5],
}

impl TrigPoly {
    /// `dᵀNd − 1` along `d(t) = d₀ + u cos t + w sin t`, N symmetric 3×3.
    pub fn quadric(n: &DMat3, d0: DVec3, u: DVec3, w: DVec3) -> Self {
        Self::of_form(|x, y| x.dot(*n * y), d0, u, w)
    }

    /// `d_xyᵀSd_xy − 1` (only the x, y parts), S symmetric 2×2.
    pub fn conic(s: &DMat2, d0: DVec3, u: DVec3, w: DVec3) -> Self {
        Self::of_form(|x, y| x.truncate().dot(*s * y.truncate()), d0, u, w)
    }

    /// `ip(d, d) − 1` along `d(t) = d₀ + u cos t + w sin t`, for a symmetric
    /// bilinear form `ip`: with cos²t = (1 + cos 2t)/2, sin²t = (1 − cos 2t)/2
    /// and 2 sin t cos t = sin 2t.
    #[inline(always)]
    fn of_form(ip: impl Fn(DVec3, DVec3) -> f64, d0: DVec3, u: DVec3, w: DVec3) -> Self {
        let (dd, du, dw) = (ip(d0, d0), ip(d0, u), ip(d0, w));
        let (uu, ww, uw) = (ip(u, u), ip(w, w), ip(u, w));
        Self {
            k: [
                dd - 1.0 + 0.5 * (uu + ww),
                2.0 * du,
                2.0 * dw,
                0.5 * (uu - ww),
                uw,
            ],
        }
    }

    /// g(t), given (cos t, sin t).
    #[inline]
    pub fn eval_cs(&self, c: f64, s: f64) -> f64 {
        let k = &self.k;
        let c2 = c * c - s * s;
        let s2 = 2.0 * s * c;
        k[0] + k[1] * c + k[2] * s + k[3] * c2 + k[4] * s2
    }

    /// g(t).
    pub fn eval(&self, t: f64) -> f64 {
        let (s, c) = t.sin_cos();
        self.eval_cs(c, s)
    }

    /// (g(t), g′(t)).
    pub fn eval_d(&self, t: f64) -> (f64, f64) {
        let (s, c) = t.sin_cos();
        let k = &self.k;
        let c2 = c * c - s * s;
        let s2 = 2.0 * s * c;
        (
            k[0] + k[1] * c + k[2] * s + k[3] * c2 + k[4] * s2,
            -k[1] * s + k[2] * c - 2.0 * k[3] * s2 + 2.0 * k[4] * c2,
        )
    }

    /// The sign of g where it has no root at all: `Some(sign)` when
    /// `|k₀| > |k₁| + |k₂| + |k₃| + |k₄|`.
    pub fn constant_sign(&self) -> Option<f64> {
        let k = &self.k;
        let rest = k[1].abs() + k[2].abs() + k[3].abs() + k[4].abs();
        (k[0].abs() > rest).then(|| k[0].signum())
    }

    /// Whether g is zero to rounding (every coefficient below 1e-9).
    pub fn is_negligible(&self) -> bool {
        self.k.iter().all(|k| k.abs() < 1e-9)
    }

    /// (g, g′) given (cos t, sin t).
    #[inline]
    fn eval_cs_d(&self, c: f64, s: f64) -> (f64, f64) {
        let k = &self.k;
        let c2 = c * c - s * s;
        let s2 = 2.0 * s * c;
        (
            k[0] + k[1] * c + k[2] * s + k[3] * c2 + k[4] * s2,
            -k[1] * s + k[2] * c - 2.0 * k[3] * s2 + 2.0 * k[4] * c2,
        )
    }

    /// The sign changes of g in [0, 2π), in increasing order, pushed onto
    /// `out`. Returns the number of g evaluations made. Through the tangent
    /// half-angle ([`quartic`](super::quartic)); by certified subdivision
    /// ([`roots_subdivided`](Self::roots_subdivided)) should that fail.
    pub fn roots(&self, out: &mut Vec<Root>) -> usize {
        if !self.worth_solving() {
            return 0;
        }
        super::quartic::roots(&self.k, out).unwrap_or_else(|| self.roots_subdivided(out))
    }

    /// [`roots`](Self::roots) of up to four polynomials at once, their
    /// closed forms worked side by side ([`Batch`]): polynomial i's roots
    /// are pushed onto `out` after those of the ones before it, and end at
    /// `ends[i]`. Returns the evaluations made.
    pub fn roots_of_few(polys: &[TrigPoly], out: &mut Vec<Root>, ends: &mut [usize; 4]) -> usize {
        match polys.len() {
            0 => 0,
            1 => side_by_side::<1>(polys, out, ends),
            2 => side_by_side::<2>(polys, out, ends),
            _ => side_by_side::<4>(polys, out, ends),
        }
    }

    /// `Σ|k_i|`, a bound on |g|.
    pub fn scale(&self) -> f64 {
        self.k.iter().map(|x| x.abs()).sum::<f64>()
    }

    /// Whether g can have a sign change at all and is finite.
    fn worth_solving(&self) -> bool {
        let scale = self.scale();
        self.constant_sign().is_none() && scale.is_finite() && scale > 1e-300
    }

    /// [`roots`](Self::roots) by certified subdivision (see the module
    /// notes).
    pub fn roots_subdivided(&self, out: &mut Vec<Root>) -> usize {
        let k = &self.k;
        if !self.worth_solving() {
            return 0;
        }
        let l2 = k[1].abs() + k[2].abs() + 4.0 * (k[3].abs() + k[4].abs());
        let mut iso = Isolate {
            g: self,
            l2,
            evals: 0,
            out,
        };
        // Eight starting intervals, their ends at multiples of π/4 (cos and
        // sin from a table).
        const START: usize = 8;
        const R: f64 = std::f64::consts::FRAC_1_SQRT_2;
        const CS: [(f64, f64); 8] = [
            (1.0, 0.0),
            (R, R),
            (0.0, 1.0),
            (-R, R),
            (-1.0, 0.0),
            (-R, -R),
            (0.0, -1.0),
            (R, -R),
        ];
        let h = std::f64::consts::TAU / START as f64;
        let nodes: [Node; START] = std::array::from_fn(|i| {
            let (c, s) = CS[i];
            let (g, d) = self.eval_cs_d(c, s);
            Node {
                t: i as f64 * h,
                c,
                s,
                g,
                d,
            }
        });
        iso.evals += START;
        for i in 0..START {
            let mut b = nodes[(i + 1) % START];
            b.t = (i + 1) as f64 * h;
            iso.interval(nodes[i], b, 0);
        }
        iso.evals
    }
}

/// A point of the parameter with its cosine, sine, g and g′.
#[derive(Debug, Clone, Copy)]
struct Node {
    t: f64,
    c: f64,
    s: f64,
    g: f64,
    d: f64,
}

struct Isolate<'a> {
    g: &'a TrigPoly,
    l2: f64,
    evals: usize,
    out: &'a mut Vec<Root>,
}

impl Isolate<'_> {
    /// `[a, b]`, b − a < π: the midpoint's cosine and sine come from the
    /// normalised sum of the ends', with no trigonometry.
    fn interval(&mut self, a: Node, b: Node, depth: u32) {
        let h = b.t - a.t;
        let q = self.l2 * h * h / 8.0;
        if (a.g < 0.0) != (b.g < 0.0) {
            // g′ keeps one sign over [a, b]: the only root.
            let monotone = (a.d < 0.0) == (b.d < 0.0) && a.d.abs() + b.d.abs() > self.l2 * h;
            if monotone || h < MIN_WIDTH || depth > 80 {
                let t = self.polish(a, b);
                self.out.push(Root::at(t));
                return;
            }
        } else {
            // Lower bounds of |g| from each end over its half.
            let sg = if a.g < 0.0 { -1.0 } else { 1.0 };
            let from_a = sg * (a.g + a.d * 0.5 * h) - q;
            let from_b = sg * (b.g - b.d * 0.5 * h) - q;
            if from_a > 0.0 && from_b > 0.0 {
                return;
            }
            if h < MIN_WIDTH || depth > 80 {
                // A tangency, or a sliver narrower than MIN_WIDTH.
                return;
            }
        }
        let (cm, sm) = (a.c + b.c, a.s + b.s);
        let k = (cm * cm + sm * sm).sqrt().recip();
        let (c, s) = (cm * k, sm * k);
        let (g, d) = self.g.eval_cs_d(c, s);
        self.evals += 1;
        let m = Node {
            t: 0.5 * (a.t + b.t),
            c,
            s,
            g,
            d,
        };
        self.interval(a, m, depth + 1);
        self.interval(m, b, depth + 1);
    }

    /// The root in `[a, b]` where g changes sign: Newton from the secant
    /// point, kept inside the bracket (bisection when it would leave). The
    /// iterates are `a + δ` with cos δ, sin δ from their Taylor series
    /// (b − a ≤ π/4), turned from a's cosine and sine: no trigonometry.
    fn polish(&mut self, a: Node, b: Node) -> f64 {
        let (mut lo, mut glo, mut hi) = (0.0, a.g, b.t - a.t);
        let mut x = hi * (a.g / (a.g - b.g));
        if !(x > lo && x < hi) {
            x = 0.5 * (lo + hi);
        }
        let eval = |x: f64| {
            if x.abs() <= 0.8 {
                let (sd, cd) = sin_cos_small(x);
                self.g.eval_cs_d(a.c * cd - a.s * sd, a.s * cd + a.c * sd)
            } else {
                self.g.eval_d(a.t + x)
            }
        };
        for _ in 0..100 {
            let (g, dg) = eval(x);
            self.evals += 1;
            if g == 0.0 {
                return a.t + x;
            }
            if (g < 0.0) == (glo < 0.0) {
                lo = x;
                glo = g;
            } else {
                hi = x;
            }
            let newton = x - g / dg;
            if newton > lo && newton < hi {
                let step = (newton - x).abs();
                // Newton converges quadratically: once the step is below
                // 1e-8 the error left after it is ~1e-16.
                if step < 1e-8 {
                    return a.t + newton;
                }
                x = newton;
            } else {
                x = 0.5 * (lo + hi);
            }
            if hi - lo <= 1e-15 {
                break;
            }
        }
        a.t + x
    }
}

/// `1/((2k)(2k+1))` and `1/((2k−1)(2k))` for k = 1 … 10: the ratios of
/// consecutive Taylor terms of sin and cos.
const SIN_STEP: [f64; 10] = taylor_steps(0);
const COS_STEP: [f64; 10] = taylor_steps(1);

const fn taylor_steps(shift: usize) -> [f64; 10] {
    let mut out = [0.0; 10];
    let mut k = 1;
    while k <= 10 {
        let (a, b) = ((2 * k - shift) as f64, (2 * k + 1 - shift) as f64);
        out[k - 1] = 1.0 / (a * b);
        k += 1;
    }
    out
}

/// (sin x, cos x) for |x| ≤ 0.8 from Taylor series to x²¹ / x²⁰ (the next
/// terms are below 1e-22), by Horner's rule with the ratios of consecutive
/// terms precomputed (no division).
#[inline]
fn sin_cos_small(x: f64) -> (f64, f64) {
    let x2 = x * x;
    let mut s = 1.0;
    let mut c = 1.0;
    // sin x = x(1 − x²/(2·3)(1 − x²/(4·5)(…))), cos x = 1 − x²/(1·2)(1 − x²/(3·4)(…)).
    for k in (0..10).rev() {
        s = 1.0 - x2 * SIN_STEP[k] * s;
        c = 1.0 - x2 * COS_STEP[k] * c;
    }
    (x * s, c)
}

/// [`TrigPoly::roots_of_few`] on N lanes (lanes past the last polynomial
/// are worked on copies of it and dropped).
///
/// Compiled twice, for baseline x86-64 and for AVX2 (with FMA, which every
/// AVX2 processor has), the version chosen on the first call: the lanes'
/// arithmetic, written side by side, then runs four wide. It is the same
/// operations in the same order (no product is fused), so the same roots to
/// the bit. Only what is inlined into it is compiled for AVX2, which is why
/// `Batch::solve`/`push`, `ferrari::real_roots_lanes` and their helpers are
/// `#[inline(always)]`.
#[multiversion::multiversion(targets("x86_64+avx2+fma"))]
fn side_by_side<const N: usize>(
    polys: &[TrigPoly],
    out: &mut Vec<Root>,
    ends: &mut [usize; 4],
) -> usize {
    let n = polys.len().min(N);
    let mut batch = Batch::<N>::default();
    batch.solve(&std::array::from_fn(|i| polys[i.min(n - 1)].k));
    let mut evals = 0;
    for (i, p) in polys[..n].iter().enumerate() {
        if p.worth_solving() {
            evals += match batch.push(i, out) {
                Some(e) => e,
                None => p.roots(out),
            };
        }
        ends[i] = out.len();
    }
    evals
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::TAU;

    /// The roots both ways; they must agree.
    fn roots(p: &TrigPoly) -> Vec<f64> {
        let (mut v, mut w) = (Vec::new(), Vec::new());
        p.roots(&mut v);
        p.roots_subdivided(&mut w);
        for r in v.iter().chain(&w) {
            assert!((r.c - r.t.cos()).abs() < 1e-15 && (r.s - r.t.sin()).abs() < 1e-15);
        }
        let (v, w): (Vec<f64>, Vec<f64>) = (
            v.iter().map(|r| r.t).collect(),
            w.iter().map(|r| r.t).collect(),
        );
        assert_eq!(v.len(), w.len(), "{p:?}: {v:?} vs {w:?}");
        for (a, b) in v.iter().zip(&w) {
            assert!((a - b).abs() < 1e-9, "{p:?}: {v:?} vs {w:?}");
        }
        v
    }

    #[test]
    fn a_shifted_circle_crosses_the_unit_circle_at_known_angles() {
        // d(t) = (0.5, 0, 0) + (cos t, sin t, 0): |d|² − 1 = 0.25 + cos t,
        // zero at cos t = −¼.
        let n = DMat3::IDENTITY;
        let p = TrigPoly::quadric(&n, DVec3::new(0.5, 0.0, 0.0), DVec3::X, DVec3::Y);
        let r = roots(&p);
        let t0 = (-0.25f64).acos();
        assert_eq!(r.len(), 2, "{r:?}");
        assert!((r[0] - t0).abs() < 1e-14, "{r:?}");
        assert!((r[1] - (TAU - t0)).abs() < 1e-14, "{r:?}");
    }

    #[test]
    fn small_angle_sine_and_cosine_are_exact() {
        for i in 0..=160 {
            let x = -0.8 + 0.01 * i as f64;
            let (s, c) = sin_cos_small(x);
            assert!(
                (s - x.sin()).abs() < 2e-16 && (c - x.cos()).abs() < 2e-16,
                "{x}"
            );
        }
    }

    #[test]
    fn near_biquadratic_roots_are_not_dropped() {
        // The reference notes' troublesome pelvis/chest quartic, as a trig
        // polynomial: g = k0 + k3 cos 2t with tiny odd terms: 4 roots.
        let p = TrigPoly {
            k: [0.3, 1e-9, -1e-9, 0.7, 1e-10],
        };
        let r = roots(&p);
        assert_eq!(r.len(), 4, "{r:?}");
        for t in r {
            assert!(p.eval(t).abs() < 1e-14);
        }
        // A tangency (double root) gives no sign change and no root.
        let p = TrigPoly {
            k: [1.0, 1.0, 0.0, 0.0, 0.0],
        };
        assert!(roots(&p).is_empty());
        // Identically zero: nothing.
        assert!(roots(&TrigPoly { k: [0.0; 5] }).is_empty());
    }

    #[test]
    fn a_few_side_by_side_match_each_alone() {
        // Batches of one to four (and an empty one), with polynomials of no
        // root, with zero coefficients and with a non-finite one among
        // them: each polynomial's roots are those it has on its own.
        let mut rnd = crate::test_rng::signed_units(77);
        for round in 0..400 {
            let len = round % 5;
            let polys: Vec<TrigPoly> = (0..len)
                .map(|i| match (round + i) % 7 {
                    0 => TrigPoly {
                        k: [3.0, rnd(), rnd(), rnd() * 0.5, rnd() * 0.5],
                    },
                    1 => TrigPoly { k: [0.0; 5] },
                    2 if round % 3 == 0 => TrigPoly {
                        k: [rnd(), f64::NAN, rnd(), rnd(), rnd()],
                    },
                    _ => TrigPoly {
                        k: [rnd(), rnd(), rnd(), rnd(), rnd()],
                    },
                })
                .collect();
            let (mut out, mut ends) = (Vec::new(), [usize::MAX; 4]);
            TrigPoly::roots_of_few(&polys, &mut out, &mut ends);
            let mut from = 0;
            for (i, p) in polys.iter().enumerate() {
                let mut alone = Vec::new();
                p.roots(&mut alone);
                assert_eq!(
                    &out[from..ends[i]],
                    &alone[..],
                    "round {round}, polynomial {i}"
                );
                from = ends[i];
            }
            assert_eq!(out.len(), from);
        }
    }

    #[test]
    fn random_polynomials_match_dense_sign_changes() {
        let mut rnd = crate::test_rng::signed_units(12345);
        for _ in 0..500 {
            let p = TrigPoly {
                k: [rnd(), rnd(), rnd(), rnd(), rnd()],
            };
            let r = roots(&p);
            let n = 20000;
            let mut dense = 0;
            for i in 0..n {
                let a = p.eval(TAU * i as f64 / n as f64);
                let b = p.eval(TAU * (i + 1) as f64 / n as f64);
                if (a < 0.0) != (b < 0.0) {
                    dense += 1;
                }
            }
            assert_eq!(r.len(), dense, "{p:?} {r:?}");
            for w in r.windows(2) {
                assert!(w[0] < w[1]);
            }
            for t in &r {
                assert!(p.eval(*t).abs() < 1e-12, "{p:?} {t}");
            }
        }
    }
}
