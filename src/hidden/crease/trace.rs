//! Tracing the loops of the curve where two ellipsoids meet, in the first
//! one's frame: there it is the unit sphere `|y| = 1` and the second is
//! `F(y) = (y − b)ᵀN(y − b) − 1 = 0`.
//!
//! Each loop is marched from a seed ([`super::seeds`]): a predictor step
//! along the tangent `y × ∇F`, then Newton onto both surfaces within the
//! plane across the step ([`Pair::project`]). A step is kept when its
//! chord's sagitta on the page (the curve's point across the chord's
//! middle against the chord's middle; the page is an affine image of y) is
//! within the tolerance and the tangent turns less than [`MAX_TURN`]; it is
//! halved otherwise, grown when well within. Every loop is bounded in steps.

use glam::{DMat3, DVec2, DVec3};

/// The most the tangent may turn in one step (cosine of 30°).
const MAX_TURN: f64 = 0.866;
/// The longest step (on the unit sphere).
const MAX_STEP: f64 = 0.25;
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
        for _ in 0..24 {
            let g = self.n * (y - self.b);
            let r = DVec3::new(y.dot(y) - 1.0, (y - self.b).dot(g) - 1.0, (y - p).dot(nrm));
            // The Jacobian's rows are 2y, 2g and nrm; its inverse's columns
            // are the cross products of pairs of rows over the determinant.
            let (r0, r1) = (y * 2.0, g * 2.0);
            let (c0, c1, c2) = (r1.cross(nrm), nrm.cross(r0), r0.cross(r1));
            let det = r0.dot(c0);
            if det.abs() <= 1e-300 || !det.is_finite() {
                return None;
            }
            let step = (c0 * r.x + c1 * r.y + c2 * r.z) / det;
            y -= step;
            if !y.is_finite() || (y - p).length() > reach {
                return None;
            }
            // Newton converges quadratically: after a step this small the
            // error left is at rounding.
            if step.length() <= 1e-9 {
                break;
            }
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

    /// The page distance between two points of y space.
    #[inline]
    fn page_gap(&self, a: DVec3, b: DVec3) -> f64 {
        (self.to_map * (a - b)).truncate().length() * self.dz.abs()
    }

    /// The loop through `seed`, with no chord's sagitta on the page above
    /// `eps`; `None` when the march fails (a touching point on the way, or
    /// too many steps).
    pub fn trace(&self, seed: DVec3, eps: f64) -> Option<Loop> {
        let mut t = self.tangent(seed)?;
        let mut y = seed;
        let mut pts = vec![seed];
        let mut bow = Vec::new();
        let mut h: f64 = 0.05;
        let mut travelled = 0.0;
        for _ in 0..MAX_TRIES {
            if pts.len() > MAX_POINTS {
                return None;
            }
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
                Some(seed)
            } else {
                self.project(y + t * h, t, h)
            };
            let good = next.and_then(|nx| {
                let tn = self.tangent(nx)?;
                let chord = nx - y;
                let len = chord.length();
                if tn.dot(t) < MAX_TURN || len <= 0.0 || len.is_nan() || len > 2.0 * h {
                    return None;
                }
                let mid = 0.5 * (y + nx);
                let on = self.project(mid, chord / len, len)?;
                Some((nx, tn, self.page_gap(on, mid), len, (on - mid).length()))
            });
            // The sagitta goes as the step squared: the next step aims at
            // half the tolerance.
            let grow = |sag: f64| (0.7 * (eps / sag.max(1e-300)).sqrt()).clamp(0.2, 2.0);
            match good {
                Some((nx, tn, sag, len, off)) if sag <= eps => {
                    bow.push(off);
                    if closing {
                        return Some(Loop { pts, bow });
                    }
                    pts.push(nx);
                    travelled += len;
                    y = nx;
                    t = tn;
                    h = (h * grow(sag)).min(MAX_STEP);
                }
                Some((_, _, sag, _, _)) => h *= grow(sag).min(0.9),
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

    #[test]
    fn two_spheres_trace_their_circle() {
        // Unit sphere A and a sphere of radius 0.8 centred 1.2 along x: the
        // curve is the circle x = (1 + 1.2² − 0.64)/2.4, radius √(1 − x²).
        let pair = Pair::new(
            DVec3::ZERO,
            &DMat3::IDENTITY,
            DVec3::new(1.2, 0.0, 0.0),
            &(DMat3::IDENTITY * (1.0 / 0.64)),
            1.0,
        )
        .unwrap();
        let x0: f64 = (1.0 + 1.44 - 0.64) / 2.4;
        let r = (1.0 - x0 * x0).sqrt();
        let seed = DVec3::new(x0, r, 0.0);
        let traced = pair.trace(seed, 1e-4).unwrap();
        assert_eq!(traced.bow.len(), traced.pts.len());
        let pts = traced.pts;
        for p in &pts {
            assert!((p.x - x0).abs() < 1e-12, "{p}");
            assert!((DVec2::new(p.y, p.z).length() - r).abs() < 1e-12);
        }
        // The sagitta of a chord of angle θ is r(1 − cos θ/2): within 1e-4,
        // and not many more points than that needs.
        let need = (std::f64::consts::PI / (1.0 - 1e-4 / r).acos()).ceil() as usize;
        assert!(
            pts.len() >= need && pts.len() < 3 * need,
            "{} {need}",
            pts.len()
        );
        assert!(pair.on_loop(&pts, DVec3::new(x0, -r, 0.0)));
        assert!(!pair.on_loop(&pts, DVec3::new(x0, 0.0, 1.0)));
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
            let n = pair.trace(s, 0.0759).map(|l| l.pts.len());
            assert!(n.is_some_and(|n| (10..40).contains(&n)), "{s}: {n:?}");
        }
    }
}
