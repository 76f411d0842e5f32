//! Tracing the loops of the curve where two ellipsoids meet, in the first
//! one's frame: there it is the unit sphere `|y| = 1` and the second is
//! `F(y) = (y − b)ᵀN(y − b) − 1 = 0`.
//!
//! Each loop is marched from a seed ([`super::seeds`]): a second-order
//! predictor step along the tangent `t = y × ∇F` and the curvature vector
//! ([`Pair::frame_at`]), then Newton onto both surfaces within the plane
//! across the step ([`Pair::project`]). A step is kept when its chord's
//! sagitta on the page (the page is an affine image of y, so the page
//! curve's curvature follows from t and the curvature vector) is within
//! the tolerance at both its ends and the tangent turns less than
//! [`MAX_TURN`]; the next step is sized from the curvature at the point
//! reached, and shortened when a step fails. Where one of the pair's
//! surfaces is certainly turned away, steps are sized by the distance to
//! the visible side instead. Every loop is bounded in steps.

use glam::{DMat3, DVec2, DVec3};

/// The most the tangent may turn in one step (cosine of 36.9°).
const MAX_TURN: f64 = 0.54;
/// The turn a step aims at (radians).
const TURN: f64 = 0.6;
/// The longest step (on the unit sphere).
const MAX_STEP: f64 = 0.6;
/// The share of the tolerance a step aims at.
const AIM: f64 = 0.7;
/// The share of a hidden point's distance from the visible side a step
/// may take (the chord is shorter than its arc by under 2 % at the
/// turning [`MAX_TURN`] allows).
const SLACK: f64 = 0.9;
/// The shortest step before a loop is given up.
const MIN_STEP: f64 = 1e-10;
/// The most points on one loop.
const MAX_POINTS: usize = crate::hidden::MAX_POINTS;
/// The most attempted steps on one loop (kept or halved).
const MAX_TRIES: usize = 400_000;

/// One traced loop of the curve.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Loop {
    /// Its points in y space (the first not repeated at the end).
    pub pts: Vec<DVec3>,
    /// For each chord (point k to k + 1, the last back to the first), the
    /// distance in y space from its middle to the curve across it.
    pub bow: Vec<f64>,
}

/// The curve at one of its points: tangent t, curvature vector k, and
/// their page images v and a.
#[derive(Debug, Clone, Copy)]
struct Local {
    y: DVec3,
    t: DVec3,
    k: DVec3,
    v: DVec2,
    a: DVec2,
}

/// Two mapped ellipsoids in the first one's frame.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Pair {
    /// B's matrix in A's frame.
    pub n: DMat3,
    /// B's centre in A's frame.
    pub b: DVec3,
    /// A's centre (map space).
    pub ca: DVec3,
    /// `L⁻ᵀ`: map space `x = c_A + L⁻ᵀy`, where `M_A = LLᵀ`.
    pub to_map: DMat3,
    /// The picture-plane scale d_z.
    pub dz: f64,
}

/// The lower Cholesky factor of a symmetric positive definite matrix, or
/// `None`.
fn cholesky(m: &DMat3) -> Option<DMat3> {
    let a = |r: usize, c: usize| m.col(c)[r];
    let l00 = a(0, 0).sqrt();
    let l10 = a(1, 0) / l00;
    let l20 = a(2, 0) / l00;
    let l11 = (a(1, 1) - l10 * l10).sqrt();
    let l21 = (a(2, 1) - l20 * l10) / l11;
    let l22 = (a(2, 2) - l20 * l20 - l21 * l21).sqrt();
    let l = DMat3::from_cols(
        DVec3::new(l00, l10, l20),
        DVec3::new(0.0, l11, l21),
        DVec3::new(0.0, 0.0, l22),
    );
    (l.is_finite() && l00 > 0.0 && l11 > 0.0 && l22 > 0.0).then_some(l)
}

impl Pair {
    /// A = `(x − ca)ᵀma(x − ca) = 1` and B likewise, seen on a picture
    /// plane of scale `dz`; `None` when A's matrix is not positive definite.
    pub fn new(ca: DVec3, ma: &DMat3, cb: DVec3, mb: &DMat3, dz: f64) -> Option<Self> {
        let l = cholesky(ma)?;
        let li = l.inverse();
        let n = li * *mb * li.transpose();
        let b = l.transpose() * (cb - ca);
        let p = Self {
            n,
            b,
            ca,
            to_map: li.transpose(),
            dz,
        };
        (n.is_finite() && b.is_finite()).then_some(p)
    }

    /// F(y).
    #[inline]
    pub fn f(&self, y: DVec3) -> f64 {
        let d = y - self.b;
        d.dot(self.n * d) - 1.0
    }

    /// The map-space point of y.
    #[inline]
    pub fn map(&self, y: DVec3) -> DVec3 {
        self.ca + self.to_map * y
    }

    /// The picture-plane point of y.
    #[inline]
    pub fn page(&self, y: DVec3) -> DVec2 {
        self.map(y).truncate() * self.dz
    }

    /// The unit tangent `y × ∇F` at y, or `None` where the two surfaces
    /// touch (the gradients are parallel).
    #[inline]
    pub fn tangent(&self, y: DVec3) -> Option<DVec3> {
        let g = self.n * (y - self.b);
        let t = y.cross(g);
        let len = t.length();
        (len > 1e-12 * g.length() && len.is_finite()).then(|| t / len)
    }

    /// The point of the curve in the plane through `p` normal to the unit
    /// vector `nrm`, by Newton from p on `|y|² − 1 = 0`, `F = 0`,
    /// `(y − p)·nrm = 0`; `None` when it does not converge within `reach`
    /// of p.
    pub fn project(&self, p: DVec3, nrm: DVec3, reach: f64) -> Option<DVec3> {
        let mut y = p;
        let reach2 = reach * reach;
        let mut last = f64::INFINITY;
        for _ in 0..24 {
            let d = y - self.b;
            let g = self.n * d;
            // The Jacobian's rows are 2y, 2g and nrm; its inverse's columns
            // are the cross products of pairs of rows over the determinant
            // (the factors 2 taken into the residual).
            let (c0, c1, c2) = (g.cross(nrm), nrm.cross(y), y.cross(g));
            let det = y.dot(c0);
            if !(det.abs() > 1e-300 && det.is_finite()) {
                return None;
            }
            let (r0, r1, r2) = (
                0.5 * (y.dot(y) - 1.0),
                0.5 * (d.dot(g) - 1.0),
                (y - p).dot(nrm),
            );
            let step = (c0 * r0 + c1 * r1 + c2 * r2) * det.recip();
            y -= step;
            let off = (y - p).length_squared();
            if off > reach2 || off.is_nan() {
                return None;
            }
            // Newton converges quadratically: after a step this small the
            // error left is at rounding.
            let len2 = step.length_squared();
            if len2 <= 1e-18 {
                return Some(y);
            }
            // Nor need the next step be taken when, from this step and the
            // one before (each about c times the square of the one before
            // once within reach of the root), it would be at rounding:
            // about c·|step|², with a margin of four.
            if len2 <= 1e-12 && last <= 1e-4 && 4.0 * len2.sqrt() / last * len2 <= 4e-15 {
                return Some(y);
            }
            last = len2;
        }
        let ok = (y.dot(y) - 1.0).abs() < 1e-11 && self.f(y).abs() < 1e-9;
        ok.then_some(y)
    }

    /// The curve's point across the chord from `a` to `b` at the fraction
    /// `s` (projected within the plane normal to the chord).
    pub fn on_chord(&self, a: DVec3, b: DVec3, s: f64) -> Option<DVec3> {
        let d = b - a;
        let len = d.length();
        if len <= 0.0 || len.is_nan() {
            return Some(a);
        }
        self.project(a + d * s, d / len, 2.0 * len + 1e-9)
    }

    /// The curve's unit tangent and curvature vector at `y` (a point of
    /// it), or `None` where the two surfaces touch. The curvature vector
    /// `k = y″` (arc length in y space) solves `y·k = −1` (the sphere's
    /// second derivative along the curve), `g·k = −tᵀNt` (B's, with
    /// `g = N(y − b)`) and `t·k = 0`.
    #[inline]
    pub fn frame_at(&self, y: DVec3) -> Option<(DVec3, DVec3)> {
        let g = self.n * (y - self.b);
        let t = y.cross(g);
        let len = t.length();
        if !(len > 1e-12 * g.length() && len.is_finite()) {
            return None;
        }
        let t = t / len;
        let (c0, c1) = (g.cross(t), t.cross(y));
        let det = y.dot(c0);
        let k = -(c0 + c1 * t.dot(self.n * t)) / det;
        k.is_finite().then_some((t, k))
    }

    /// The curve at `y` (a point of it): tangent, curvature vector and
    /// their page images; `None` where the two surfaces touch.
    #[inline]
    fn local(&self, y: DVec3) -> Option<Local> {
        let (t, k) = self.frame_at(y)?;
        let s = self.dz.abs();
        Some(Local {
            y,
            t,
            k,
            v: (self.to_map * t).truncate() * s,
            a: (self.to_map * k).truncate() * s,
        })
    }

    /// The loop through `seed`, with no chord's sagitta on the page above
    /// `eps`; `None` when the march fails (a touching point on the way, or
    /// too many steps).
    ///
    /// Along a step of y-length h the page curve is `c(s) = c₀ + vs + as²/2`
    /// to second order (v and a the page images of the tangent and the
    /// curvature vector); it strays from its chord C by `|a⊥C|h²/8` when
    /// it runs one way along C all the step (`v·C > 0` at both ends), and
    /// from the chord's points at the same fraction by `|a|h²/8` always.
    /// A step is kept when that sagitta, the larger of the estimates with
    /// the curvatures at its two ends, is within the tolerance; each is
    /// sized to aim at [`AIM`] of it, the curve's point found from the
    /// second-order predictor `y + th + kh²/2` by Newton across the step.
    ///
    /// Where the curve is certainly hidden, the tolerance does not matter:
    /// `hidden` holds planes `k·y + k₀ = 0` (k a unit vector) with the
    /// points of positive `k·y + k₀` hidden (a surface of the pair turned
    /// away from the eye). A point at distance m on the hidden side of one
    /// stays there for an arc of length m (the curve has unit speed), so
    /// the step may be up to [`SLACK`]·m there, turning allowing.
    pub fn trace(&self, seed: DVec3, eps: f64, hidden: &[(DVec3, f64)]) -> Option<Loop> {
        let slack = |y: DVec3| {
            hidden
                .iter()
                .map(|&(k, k0)| k.dot(y) + k0)
                .fold(f64::NEG_INFINITY, f64::max)
        };
        // The step the tolerance allows from a point, and within TURN of
        // tangent turning; longer where it is hidden by m.
        let step_at = |p: &Local, m: f64| -> f64 {
            let (vl, al) = (p.v.length(), p.a.length());
            let across = if vl > 0.0 {
                p.v.perp_dot(p.a).abs() / vl
            } else {
                al
            };
            let mut h = (8.0 * AIM * eps / across.max(1e-300)).sqrt();
            // The page curve may turn back within the step (v + as
            // against v, a slowing it to a stop within h): then all of a
            // counts.
            let slowing = -p.v.dot(p.a);
            if slowing > 0.0 && vl * vl < slowing * h {
                h = (8.0 * AIM * eps / al.max(1e-300)).sqrt();
            }
            let by_turn = TURN / p.k.length().max(1e-300);
            let h = h.min(by_turn).min(MAX_STEP);
            // (The chord comes out a little longer than the step.)
            let hidden = 0.9 * SLACK * m;
            if hidden > h {
                hidden.min(by_turn).min(MAX_STEP)
            } else {
                h
            }
        };
        // The page sagitta of the chord from p to q, of y-length len.
        let sagitta = |p: &Local, q: &Local, len: f64| -> f64 {
            let c = (self.to_map * (q.y - p.y)).truncate();
            let one_way = p.v.dot(c) > 0.0 && q.v.dot(c) > 0.0;
            let a = if one_way {
                let cl = c.length();
                c.perp_dot(p.a).abs().max(c.perp_dot(q.a).abs()) / cl
            } else {
                p.a.length().max(q.a.length())
            };
            0.125 * a * len * len
        };
        let first = self.local(seed)?;
        let mut here = first;
        // Room for a typical loop, so that it is not grown step by step.
        let mut pts = Vec::with_capacity(32);
        pts.push(seed);
        let mut bow = Vec::with_capacity(32);
        let mut m = slack(seed);
        let mut h = step_at(&here, m);
        let mut travelled = 0.0;
        for _ in 0..MAX_TRIES {
            if pts.len() > MAX_POINTS {
                return None;
            }
            let (y, t) = (here.y, here.t);
            let to_start = seed - y;

            // The seed lies within this step's reach along the tangent
            // (the step would pass it): the loop closes on it.
            let ahead = to_start.dot(t);
            let closing = pts.len() >= 3
                && travelled > 2.0 * to_start.length()
                && ahead > 0.0
                && ahead <= h
                && to_start.length() <= 2.0 * h;
            let next = if closing {
                Some(first)
            } else {
                self.project(y + t * h + here.k * (0.5 * h * h), t, 2.0 * h)
                    .and_then(|nx| self.local(nx))
            };
            let good = next.and_then(|nx| {
                let len = (nx.y - y).length();
                if nx.t.dot(t) < MAX_TURN || len <= 0.0 || len.is_nan() || len > 2.0 * h {
                    return None;
                }
                Some((nx, len, sagitta(&here, &nx, len)))
            });
            match good {
                Some((nx, len, sag)) if sag <= eps || len <= SLACK * m => {
                    bow.push(0.125 * here.k.length().max(nx.k.length()) * len * len);
                    if closing {
                        return Some(Loop { pts, bow });
                    }
                    pts.push(nx.y);
                    travelled += len;
                    here = nx;
                    m = slack(here.y);
                    h = step_at(&here, m);
                }
                // Sagitta goes as the step squared; the step shrinks by a
                // tenth at least (the chord may come out longer than h).
                Some((_, len, sag)) => {
                    let f = (h / len) * (AIM * eps / sag).sqrt();
                    h *= if f < 0.9 { f.max(0.1) } else { 0.9 };
                }
                None => h *= 0.5,
            }
            if h < MIN_STEP {
                return None;
            }
        }
        None
    }

    /// Whether `y` (a point of the curve) lies on the traced loop `pts`:
    /// projected across the nearest chord, the curve comes back to y.
    pub fn on_loop(&self, pts: &[DVec3], y: DVec3) -> bool {
        let n = pts.len();
        let mut best = (f64::INFINITY, 0, 0.0);
        for k in 0..n {
            let (a, b) = (pts[k], pts[(k + 1) % n]);
            let d = b - a;
            let s = ((y - a).dot(d) / d.length_squared().max(1e-300)).clamp(0.0, 1.0);
            let dist = (a + d * s - y).length();
            if dist < best.0 {
                best = (dist, k, s);
            }
        }
        if !best.0.is_finite() {
            return false;
        }
        let (_, k, s) = best;
        self.on_chord(pts[k], pts[(k + 1) % n], s)
            .is_some_and(|q| (q - y).length() < 1e-7)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Unit sphere A and a sphere of radius 0.8 centred 1.2 along `axis`
    /// (picture scale 1, eye rays along z): the curve is the circle at
    /// `x0 = (1 + 1.2² − 0.64)/2.4` along the axis, radius `√(1 − x0²)`.
    fn two_spheres(axis: DVec3) -> (Pair, f64, f64) {
        let pair = Pair::new(
            DVec3::ZERO,
            &DMat3::IDENTITY,
            axis * 1.2,
            &(DMat3::IDENTITY * (1.0 / 0.64)),
            1.0,
        )
        .unwrap();
        let x0: f64 = (1.0 + 1.44 - 0.64) / 2.4;
        (pair, x0, (1.0 - x0 * x0).sqrt())
    }

    /// The largest distance on the page (x, y) from the arc of the circle
    /// between each two consecutive points to their chord, the circle
    /// being `x0·axis + r(cos φ·u + sin φ·w)`.
    fn page_sagitta(pts: &[DVec3], x0: f64, r: f64, axis: DVec3, u: DVec3, w: DVec3) -> f64 {
        let angle = |p: DVec3| (p - axis * x0).dot(w).atan2((p - axis * x0).dot(u));
        let mut worst: f64 = 0.0;
        for k in 0..pts.len() {
            let (a, b) = (pts[k], pts[(k + 1) % pts.len()]);
            let (pa, pb) = (a.truncate(), b.truncate());
            let (fa, mut fb) = (angle(a), angle(b));
            // The short way round, as the tracer went.
            if fb - fa > std::f64::consts::PI {
                fb -= std::f64::consts::TAU;
            } else if fa - fb > std::f64::consts::PI {
                fb += std::f64::consts::TAU;
            }
            for i in 1..64 {
                let f = fa + (fb - fa) * i as f64 / 64.0;
                let q = (axis * x0 + (u * f.cos() + w * f.sin()) * r).truncate();
                let d = pb - pa;
                let s = ((q - pa).dot(d) / d.length_squared().max(1e-300)).clamp(0.0, 1.0);
                worst = worst.max((pa + d * s - q).length());
            }
        }
        worst
    }

    #[test]
    fn two_spheres_trace_their_circle() {
        // Seen face on (the circle's plane is the page's): a chord's
        // sagitta on the page is the circle's, r(1 − cos θ/2), within 1e-4,
        // and not many more points than that needs.
        let (pair, x0, r) = two_spheres(DVec3::Z);
        let seed = DVec3::new(r, 0.0, x0);
        let traced = pair.trace(seed, 1e-4, &[]).unwrap();
        assert_eq!(traced.bow.len(), traced.pts.len());
        let pts = traced.pts;
        for p in &pts {
            assert!((p.z - x0).abs() < 1e-12, "{p}");
            assert!((p.truncate().length() - r).abs() < 1e-12);
        }
        let need = (std::f64::consts::PI / (1.0 - 1e-4 / r).acos()).ceil() as usize;
        assert!(
            pts.len() >= need && pts.len() < 2 * need,
            "{} {need}",
            pts.len()
        );
        let sag = page_sagitta(&pts, x0, r, DVec3::Z, DVec3::X, DVec3::Y);
        assert!(sag <= 1e-4 * (1.0 + 1e-6), "{sag}");
        assert!(pair.on_loop(&pts, DVec3::new(-r, 0.0, x0)));
        assert!(!pair.on_loop(&pts, DVec3::new(0.0, 0.0, 1.0)));
    }

    #[test]
    fn a_circle_seen_edge_on_keeps_the_page_tolerance() {
        // The same circle in the plane x = x0, which the eye sees edge on:
        // on the page it is a segment run to and fro, bowing from its
        // chords only where it turns back (y = ±r). Every chord is within
        // the tolerance there too, and the straight runs take long steps.
        let (pair, x0, r) = two_spheres(DVec3::X);
        // Seeded away from a turning back, so that the steps straddle both.
        let seed = DVec3::new(x0, r * 0.9f64.cos(), r * 0.9f64.sin());
        let traced = pair.trace(seed, 1e-4, &[]).unwrap();
        let pts = traced.pts;
        let sag = page_sagitta(&pts, x0, r, DVec3::X, DVec3::Y, DVec3::Z);
        assert!(sag <= 1e-4 * (1.0 + 1e-6), "{sag}");
        let face_on = (std::f64::consts::PI / (1.0 - 1e-4 / r).acos()).ceil() as usize;
        assert!(pts.len() < face_on, "{} {face_on}", pts.len());
    }
}

#[cfg(test)]
mod closing {
    use super::*;
    use crate::hidden::crease::seeds;

    #[test]
    fn a_loop_closes_on_a_seed_a_step_would_pass() {
        // A pair from the walk deck (frame 16, knee and shin): from one of
        // its seeds the march went on round the loop for ever, each round
        // stepping over the seed (it was nearer along the tangent than the
        // step but farther than the step in a straight line).
        let pair = Pair {
            n: DMat3::from_cols(
                DVec3::new(2.0577560327939914, -0.740203007804649, -0.09434912981917713),
                DVec3::new(-0.7402030078046491, 1.3078409500608177, 0.3108961440926637),
                DVec3::new(-0.09434912981917713, 0.3108961440926636, 2.2240824390605463),
            ),
            b: DVec3::new(
                -0.2832185796740419,
                -1.7391069319245527,
                -0.13084055718369442,
            ),
            ca: DVec3::new(
                -0.02981803936250794,
                -0.009055824443888886,
                -0.004507124870186687,
            ),
            to_map: DMat3::from_cols(
                DVec3::new(0.004915109020947999, -0.0, 0.0),
                DVec3::new(-0.0014002182866497703, 0.013676060113943895, 0.0),
                DVec3::new(
                    -0.00040596047196445387,
                    0.002492539810366437,
                    0.004854130541289475,
                ),
            ),
            dz: 1700.0,
        };
        let mut found = Vec::new();
        for c in seeds::critical_points(&pair.n, pair.b) {
            let (d1, d2) = seeds::tangents(c);
            seeds::circle_crossings(&pair.n, pair.b, c, d1, &mut found);
            seeds::circle_crossings(&pair.n, pair.b, c, d2, &mut found);
        }
        assert!(found.len() >= 4);
        for s in found {
            let n = pair.trace(s, 0.0759, &[]).map(|l| l.pts.len());
            assert!(n.is_some_and(|n| (10..40).contains(&n)), "{s}: {n:?}");
        }
    }
}
