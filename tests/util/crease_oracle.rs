//! An independent oracle for the creases, sharing no code with the engine:
//! in eye coordinates (no projective map), the curve where ellipsoids A and
//! B meet is found by scanning A's surface along three families of
//! meridians (about the three axes of A's body frame), a dense sign scan of B's
//! quadric along each with bisection at every sign change; each point is
//! judged by casting the segment to the eye against every ellipsoid (its
//! own two by the direction of the ray against their normals).
#![allow(dead_code)]

use glam::{DMat3, DVec2, DVec3};
use ovoid::hidden::Drawing;
use ovoid::script::Frame;

use super::oracle::{PointGrid, Posed, picture};

/// Points of the curve where `a` and `b` meet (eye coordinates), from
/// `meridians` meridians of each of three families, each scanned at
/// `steps` points.
pub fn curve(a: &Posed, b: &Posed, meridians: usize, steps: usize) -> Vec<DVec3> {
    let mut out = Vec::new();
    let f = |y: DVec3| b.value(a.c + a.l_inv * y);
    for basis in [
        DMat3::IDENTITY,
        // The other families' poles along body x and y (where two
        // families' meridians run parallel, the third's cross them).
        DMat3::from_cols(DVec3::Y, DVec3::Z, DVec3::X),
        DMat3::from_cols(DVec3::Z, DVec3::X, DVec3::Y),
    ] {
        for i in 0..meridians {
            let phi = std::f64::consts::TAU * (i as f64 + 0.5) / meridians as f64;
            let (sp, cp) = phi.sin_cos();
            let at = |th: f64| {
                let (st, ct) = th.sin_cos();
                basis * DVec3::new(st * cp, st * sp, ct)
            };
            let mut prev = (0.0, f(at(0.0)));
            for k in 1..=steps {
                let th = std::f64::consts::PI * k as f64 / steps as f64;
                let v = f(at(th));
                if (v < 0.0) != (prev.1 < 0.0) {
                    let (mut lo, mut hi) = (prev.0, th);
                    let lo_neg = prev.1 < 0.0;
                    for _ in 0..60 {
                        let mid = 0.5 * (lo + hi);
                        if (f(at(mid)) < 0.0) == lo_neg {
                            lo = mid;
                        } else {
                            hi = mid;
                        }
                    }
                    out.push(a.c + a.l_inv * at(0.5 * (lo + hi)));
                }
                prev = (th, v);
            }
        }
    }
    out
}

/// Whether the eye ray reaches `x`, a point where ellipsoids `a` and `b`
/// meet, before entering any ellipsoid: the segment from x toward the eye
/// leaves a and b at once (it points out of each, `(x − c)ᵀM(−x) ≥ 0`) and
/// no other ellipsoid holds x or meets the segment.
pub fn visible(posed: &[Posed], a: usize, b: usize, x: DVec3) -> bool {
    let leaves = |p: &Posed| (x - p.c).dot(p.m * -x) >= 0.0;
    leaves(&posed[a])
        && leaves(&posed[b])
        && !posed
            .iter()
            .enumerate()
            .any(|(k, p)| k != a && k != b && p.hides(x))
}

/// The oracle's crease points of one pair.
pub struct PairTruth {
    /// The first of the pair (deck order).
    pub a: usize,
    /// The second.
    pub b: usize,
    /// (picture point, visible).
    pub points: Vec<(DVec2, bool)>,
}

/// Every pair's crease points, `meridians` × `steps` per family.
pub fn truth(frame: &Frame, meridians: usize, steps: usize) -> (Vec<Posed>, Vec<PairTruth>) {
    let posed: Vec<Posed> = frame
        .ellipsoids
        .iter()
        .map(|e| Posed::new(e, frame.view))
        .collect();
    let dz = frame.view.z;
    let mut pairs = Vec::new();
    for a in 0..posed.len() {
        for b in a + 1..posed.len() {
            let pts = curve(&posed[a], &posed[b], meridians, steps);
            if pts.is_empty() {
                continue;
            }
            pairs.push(PairTruth {
                a,
                b,
                points: pts
                    .iter()
                    .map(|&x| (picture(x, dz), visible(&posed, a, b, x)))
                    .collect(),
            });
        }
    }
    (posed, pairs)
}

/// The point where a and b meet seen at picture point q, if there is one:
/// the eye ray through q meets a at two points; the one on b.
pub fn unproject(posed: &[Posed], a: usize, b: usize, q: DVec2, dz: f64) -> Option<DVec3> {
    let r = DVec3::new(q.x / dz, q.y / dz, 1.0);
    let p = &posed[a];
    let (aa, bb, cc) = (r.dot(p.m * r), r.dot(p.m * p.c), p.c.dot(p.m * p.c) - 1.0);
    let disc = (bb * bb - aa * cc).max(0.0).sqrt();
    [(bb - disc) / aa, (bb + disc) / aa]
        .into_iter()
        .map(|l| r * l)
        .min_by(|x, y| {
            posed[b]
                .value(*x)
                .abs()
                .total_cmp(&posed[b].value(*y).abs())
        })
}

/// The engine's crease ink of pair (a, b), resampled every `step`.
pub fn ink(drawing: &Drawing, a: usize, b: usize, step: f64) -> Vec<DVec2> {
    let mut out = Vec::new();
    for run in &drawing.runs {
        if run.kind != (ovoid::hidden::RunKind::Crease { with: b }) || run.ellipsoid != a {
            continue;
        }
        let pts: Vec<DVec2> = run.line.stroke_points().collect();
        for w in pts.windows(2) {
            let n = ((w[0].distance(w[1]) / step).ceil() as usize).max(1);
            for k in 0..=n {
                out.push(w[0].lerp(w[1], k as f64 / n as f64));
            }
        }
    }
    out
}

/// Compare the drawing's creases with the oracle's to `tol` (picture
/// units): every visible oracle point lies within tol of the pair's ink;
/// every ink point within tol of a visible oracle point of the pair, or of
/// a run vertex the oracle itself finds (unprojected onto the curve) to be
/// on both surfaces and visible; no crease run of a pair the oracle finds
/// no curve for. Returns the first failure.
pub fn compare(
    drawing: &Drawing,
    frame: &Frame,
    truth: &[PairTruth],
    posed: &[Posed],
    tol: f64,
) -> Result<(), String> {
    let dz = frame.view.z;
    for run in drawing.runs.iter().filter(|r| r.is_crease()) {
        let ovoid::hidden::RunKind::Crease { with } = run.kind else {
            continue;
        };
        if !truth.iter().any(|t| t.a == run.ellipsoid && t.b == with) {
            return Err(format!(
                "a crease of {} and {with}, where the oracle finds none",
                run.ellipsoid
            ));
        }
        if !run.line.points.iter().all(|p| p.is_finite()) {
            return Err("non-finite crease point".into());
        }
    }
    for t in truth {
        let drawn = ink(drawing, t.a, t.b, tol / 4.0);
        let mut inked = PointGrid::new(tol);
        for &q in &drawn {
            inked.insert(q);
        }
        let mut seen = PointGrid::new(tol);
        for &(q, v) in &t.points {
            if v {
                seen.insert(q);
            }
        }
        for run in drawing.runs.iter().filter(|r| {
            r.ellipsoid == t.a && r.kind == (ovoid::hidden::RunKind::Crease { with: t.b })
        }) {
            for &q in &run.line.points {
                if let Some(x) = unproject(posed, t.a, t.b, q, dz) {
                    let on = posed[t.a].value(x).abs() < 1e-7 && posed[t.b].value(x).abs() < 1e-7;
                    if on && visible(posed, t.a, t.b, x) {
                        seen.insert(q);
                    }
                }
            }
        }
        let missing: Vec<DVec2> = t
            .points
            .iter()
            .filter(|(q, v)| *v && !inked.near(*q, tol))
            .map(|p| p.0)
            .collect();
        if !missing.is_empty() {
            return Err(format!(
                "crease {}–{}: {} of {} visible oracle points not drawn (first {:?})",
                t.a,
                t.b,
                missing.len(),
                t.points.len(),
                missing[0]
            ));
        }
        let spurious: Vec<&DVec2> = drawn.iter().filter(|q| !seen.near(**q, tol)).collect();
        if !spurious.is_empty() {
            return Err(format!(
                "crease {}–{}: {} of {} ink points hidden or off the curve (first {:?})",
                t.a,
                t.b,
                spurious.len(),
                drawn.len(),
                spurious[0]
            ));
        }
    }
    Ok(())
}

/// The picture-plane distance from q to the outline of `p` (the image of
/// its contour generator), from a dense sampling refined by golden-section
/// search on the contour's parameter.
pub fn outline_distance(p: &Posed, q: DVec2, dz: f64) -> f64 {
    let n = 4096;
    let pts = p.contour(n);
    let at = |th: f64| {
        // The contour generator: Posed::contour's circle at any angle.
        let l = p.l_inv.inverse();
        let e = l * (-p.c);
        let e2 = e.length_squared();
        let centre = e / e2;
        let rho = (1.0 - 1.0 / e2).sqrt();
        let axis = e.normalize();
        let u = axis.any_orthonormal_vector();
        let w = axis.cross(u);
        picture(
            p.c + p.l_inv * (centre + (u * th.cos() + w * th.sin()) * rho),
            dz,
        )
    };
    let (k, _) = pts
        .iter()
        .enumerate()
        .map(|(k, x)| (k, picture(*x, dz).distance(q)))
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .unwrap_or((0, 0.0));
    let step = std::f64::consts::TAU / n as f64;
    let (mut lo, mut hi) = ((k as f64 - 1.5) * step, (k as f64 + 1.5) * step);
    let g = 0.618_033_988_749_894_8;
    for _ in 0..120 {
        let (m1, m2) = (hi - g * (hi - lo), lo + g * (hi - lo));
        if at(m1).distance(q) < at(m2).distance(q) {
            hi = m2;
        } else {
            lo = m1;
        }
    }
    at(0.5 * (lo + hi)).distance(q)
}
