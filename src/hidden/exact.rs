//! The exact engine (`--method exact`): the report's method made exact for
//! perspective and at every visibility change.
//!
//! 1. Every ellipsoid goes through the projective map about the eye
//!    ([`projective`](super::projective)); its orthographic profile there is
//!    the true perspective outline, and the report's z-parallel test is the
//!    test along the eye ray.
//! 2. Each outline is the analytic ellipse `X(t) = c + u·cos t + w·sin t`
//!    on the image's contour generator; Cohen's polygon gives its drawn
//!    points, at `t = k·2π/p` exactly.
//! 3. A grid over the outlines' boxes ([`broadphase`](super::broadphase)),
//!    then a depth test, gives each outline's candidate occluders, nearest
//!    first.
//! 4. For each candidate the places where visibility can change are the
//!    roots of two trigonometric quadratics ([`transition`](super::transition)),
//!    found by certified subdivision and Newton: exact to rounding and
//!    independent of the number of points, slivers between samples included.
//! 5. One point test per arc between consecutive roots (the report's test,
//!    √-free) decides the arc; visible arcs are drawn from their exact ends
//!    through the polygon points between.

use std::f64::consts::TAU;

use glam::{DMat2, DMat3, DVec2, DVec3};

use crate::figure::Ellipsoid;
use crate::geom::Polyline;
use crate::geom::conic::cohen_polygon;
use crate::script::Frame;

use super::broadphase::{Aabb, overlapping_pairs};
use super::error::HiddenError;
use super::options::EngineOptions;
use super::projective::{MapFailure, Mapped, map_ellipsoid};
use super::transition::TrigPoly;
use super::{Drawing, Rendered, Run, Stats};

/// Where an outline whose visibility cannot change is tested (radians).
const PROBE: f64 = 2.4;

/// One mapped ellipsoid as an occluder: `(x − c)ᵀM(x − c) = 1` and its
/// profile conic S.
#[derive(Debug, Clone, Copy)]
struct Occluder {
    centre: DVec3,
    m: DMat3,
    s: DMat2,
}

impl Occluder {
    /// Whether this ellipsoid hides the map-space point `q`: `q` is inside,
    /// or the z′-parallel line (the eye ray) meets the ellipsoid in front of
    /// `q`. With `A = m33`, `B = m13·d_x + m23·d_y`, `f = (d)ᵀM d − 1` and
    /// `D = B² − A·C`: hidden ⇔ `f < 0 ∨ (D > 0 ∧ A·d_z + B > 0)` — the
    /// report's "nearer root in front of the point", without the √.
    #[inline]
    fn hides(&self, q: DVec3) -> bool {
        let d = q - self.centre;
        let m = &self.m;
        let (m11, m12, m13) = (m.col(0).x, m.col(1).x, m.col(2).x);
        let (m22, m23, m33) = (m.col(1).y, m.col(2).y, m.col(2).z);
        let b = m13 * d.x + m23 * d.y;
        let c = m11 * d.x * d.x + 2.0 * m12 * d.x * d.y + m22 * d.y * d.y - 1.0;
        let f = m33 * d.z * d.z + 2.0 * b * d.z + c;
        if f < 0.0 {
            return true;
        }
        b * b - m33 * c > 0.0 && m33 * d.z + b > 0.0
    }
}

/// One outline: `X(t) = centre + u·cos t + w·sin t` in map space.
#[derive(Debug, Clone, Copy)]
pub struct Outline {
    /// The image ellipsoid's centre c′.
    pub centre: DVec3,
    /// X(0) − c′: Cohen's start point, lifted to the contour generator.
    pub u: DVec3,
    /// X(π/2) − c′.
    pub w: DVec3,
}

impl Outline {
    /// The outline of a mapped ellipsoid, parametrised so that Cohen's
    /// polygon point k is `X(k·2π/p)`: with `T = cos δ·I − sin δ·G`
    /// (`G = (ac − b²)^{−½}[[−b, −c], [a, b]]`), `T^k s₀ = cos(kδ)s₀ − sin(kδ)G s₀`.
    pub fn of(img: &Mapped) -> Self {
        let k = &img.conic;
        let s0 = k.start_point();
        let g = (k.a * k.c - k.b * k.b).sqrt().recip();
        let gs0 = DVec2::new(-k.b * s0.x - k.c * s0.y, k.a * s0.x + k.b * s0.y) * g;
        let w2 = -gs0;
        let m = &img.matrix;
        let (m13, m23, m33) = (m.col(2).x, m.col(2).y, m.col(2).z);
        let lift = |s: DVec2| DVec3::new(s.x, s.y, -(m13 * s.x + m23 * s.y) / m33);
        Self {
            centre: img.centre,
            u: lift(s0),
            w: lift(w2),
        }
    }

    /// X(t).
    #[inline]
    pub fn at(&self, t: f64) -> DVec3 {
        let (s, c) = t.sin_cos();
        self.centre + self.u * c + self.w * s
    }
}

/// The map's depth scale for a frame: the mean depth of the centres (any
/// positive constant gives the same drawing; this keeps M′ well
/// conditioned).
pub fn depth_scale(frame: &Frame) -> f64 {
    let n = frame.ellipsoids.len().max(1) as f64;
    let s = frame.ellipsoids.iter().map(|e| e.centre.z).sum::<f64>() / n;
    if s.is_finite() && s > 0.0 { s } else { 1.0 }
}

/// Map every ellipsoid of the frame, or the first one that cannot be.
pub fn map_frame(frame: &Frame) -> Result<Vec<Mapped>, HiddenError> {
    let view = frame.view;
    if !view.is_finite() || view.z == 0.0 {
        return Err(HiddenError::BadView {
            card: frame.card.clone(),
            frame: frame.index,
            view: format!("{}, {}, {}", view.x, view.y, view.z),
        });
    }
    let eye = DVec3::new(view.x, view.y, 0.0);
    let s = depth_scale(frame);
    frame
        .ellipsoids
        .iter()
        .map(|e| map_ellipsoid(e, eye, s).map_err(|f| map_error(frame, e, eye, f)))
        .collect()
}

fn map_error(frame: &Frame, e: &Ellipsoid, eye: DVec3, f: MapFailure) -> HiddenError {
    let (card, index, ellipsoid) = (frame.card.clone(), frame.index, e.name.clone());
    match f {
        MapFailure::Degenerate => HiddenError::Degenerate {
            card,
            frame: index,
            ellipsoid,
        },
        MapFailure::EyeInside => HiddenError::EyeInside {
            card,
            frame: index,
            ellipsoid,
            eye: format!("{}, {}, {}", eye.x, eye.y, eye.z),
        },
        MapFailure::NotInFront { z_min, z_max } => HiddenError::NotInFront {
            card,
            frame: index,
            ellipsoid,
            z_min,
            z_max,
        },
    }
}

/// For each outline, the ellipsoids that may hide part of it, nearest
/// front first: outline boxes overlap (grid broadphase) and the occluder's
/// front is nearer than the outline's ellipsoid's back. Also returns the
/// number of box-overlapping pairs.
pub fn candidates(images: &[Mapped]) -> (Vec<Vec<u32>>, usize) {
    let boxes: Vec<Aabb> = images.iter().map(Mapped::outline_box).collect();
    let mut cands = vec![Vec::new(); images.len()];
    let mut pairs = 0;
    overlapping_pairs(&boxes, |i, j| {
        pairs += 1;
        if images[j].z_front() < images[i].z_back() {
            cands[i].push(j as u32);
        }
        if images[i].z_front() < images[j].z_back() {
            cands[j].push(i as u32);
        }
    });
    for c in &mut cands {
        c.sort_unstable_by(|&a, &b| {
            images[a as usize]
                .z_front()
                .total_cmp(&images[b as usize].z_front())
        });
    }
    (cands, pairs)
}

/// How much of an outline is visible.
#[derive(Debug, Clone, PartialEq)]
pub enum Visibility {
    /// All of it.
    Whole,
    /// None of it.
    Hidden,
    /// These arcs `[t_a, t_b]` of the parameter (0 ≤ t_a < 2π, t_a < t_b ≤ t_a + 2π).
    Arcs(Vec<(f64, f64)>),
}

/// Reusable buffers for [`visibility`].
#[derive(Debug, Default)]
pub struct Scratch {
    breaks: Vec<f64>,
    active: Vec<usize>,
    hidden: Vec<bool>,
}

/// The visible arcs of `outline` (of ellipsoid `i`) against the candidate
/// occluders `cands` (nearest first).
fn visibility(
    outline: &Outline,
    cands: &[u32],
    occ: &[Occluder],
    stats: &mut Stats,
    scratch: &mut Scratch,
) -> Visibility {
    let Scratch {
        breaks,
        active,
        hidden,
    } = scratch;
    breaks.clear();
    active.clear();
    for &j in cands {
        let j = j as usize;
        let o = &occ[j];
        stats.pairs += 1;
        let d0 = outline.centre - o.centre;
        // Wholly outside j's outline: j hides none of it.
        if TrigPoly::conic_outside(&o.s, d0, outline.u, outline.w) {
            continue;
        }
        let gd = TrigPoly::conic(&o.s, d0, outline.u, outline.w);
        // Wholly outside j's outline: j hides none of it.
        if gd.constant_sign() == Some(1.0) {
            continue;
        }
        let before = breaks.len();
        stats.evaluations += gd.roots(breaks);
        // Never inside j's outline (no crossing, and outside at PROBE): j
        // hides none of it, whatever its surface does.
        if breaks.len() == before && gd.eval(PROBE) > 0.0 {
            continue;
        }
        let gf = TrigPoly::quadric(&o.m, d0, outline.u, outline.w);
        if gd.is_negligible() && gf.is_negligible() {
            // The outline lies on j's surface and on j's outline (j is the
            // same ellipsoid): j grazes it everywhere and hides none of it.
            continue;
        }
        stats.evaluations += gf.roots(breaks);
        if breaks.len() == before {
            // Visibility against j is the same all round: one test, at a
            // parameter no symmetric pose puts a tangency on (t = 0 is an
            // axis intercept, where symmetric figures touch).
            stats.tests += 1;
            if o.hides(outline.at(PROBE)) {
                return Visibility::Hidden;
            }
            continue;
        }
        active.push(j);
    }
    if breaks.is_empty() {
        return Visibility::Whole;
    }
    breaks.sort_unstable_by(f64::total_cmp);
    breaks.dedup_by(|a, b| (*a - *b).abs() < 1e-15);
    let n = breaks.len();
    hidden.clear();
    let mut last: Option<usize> = None;
    for k in 0..n {
        let (a, b) = (
            breaks[k],
            if k + 1 < n {
                breaks[k + 1]
            } else {
                breaks[0] + TAU
            },
        );
        let q = outline.at(0.5 * (a + b));
        let mut h = false;
        if let Some(l) = last {
            stats.tests += 1;
            h = occ[l].hides(q);
        }
        if !h {
            for &j in active.iter() {
                if Some(j) == last {
                    continue;
                }
                stats.tests += 1;
                if occ[j].hides(q) {
                    h = true;
                    last = Some(j);
                    break;
                }
            }
        }
        hidden.push(h);
    }
    let Some(first_change) = (0..n).find(|&k| hidden[k] != hidden[(k + n - 1) % n]) else {
        return if hidden[0] {
            Visibility::Hidden
        } else {
            Visibility::Whole
        };
    };
    // Walk once round from a change, gathering maximal visible stretches.
    let mut arcs = Vec::new();
    let mut open: Option<f64> = None;
    for step in 0..=n {
        let k = (first_change + step) % n;
        let t = breaks[k] + if first_change + step >= n { TAU } else { 0.0 };
        let changes = hidden[k] != hidden[(k + n - 1) % n];
        if step > 0 && !changes {
            continue;
        }
        stats.transitions += usize::from(step < n && changes);
        match open.take() {
            Some(start) => {
                arcs.push((start, t));
            }
            None if step < n && !hidden[k] => open = Some(t),
            None => {}
        }
    }
    for arc in &mut arcs {
        if arc.0 >= TAU {
            arc.0 -= TAU;
            arc.1 -= TAU;
        }
    }
    arcs.retain(|(a, b)| b - a > 1e-12);
    if arcs.is_empty() {
        Visibility::Hidden
    } else {
        Visibility::Arcs(arcs)
    }
}

/// Draw one frame by the exact method (one thread).
pub fn render(frame: &Frame, opts: &EngineOptions) -> Result<Rendered, HiddenError> {
    render_with(frame, opts, false)
}

/// Draw one frame by the exact method, the outlines shared out over
/// rayon's threads when `parallel` (same drawing, same counts, in the same
/// order).
pub fn render_with(
    frame: &Frame,
    opts: &EngineOptions,
    parallel: bool,
) -> Result<Rendered, HiddenError> {
    let images = map_frame(frame)?;
    let occ: Vec<Occluder> = images
        .iter()
        .map(|m| Occluder {
            centre: m.centre,
            m: m.matrix,
            s: m.conic.matrix(),
        })
        .collect();
    let (cands, _) = candidates(&images);
    let job = Job {
        frame,
        opts,
        images: &images,
        occ: &occ,
        cands: &cands,
    };
    let mut stats = Stats {
        outlines: images.len(),
        ..Stats::default()
    };
    let mut runs = Vec::new();
    if parallel {
        use rayon::prelude::*;
        let parts: Vec<Result<(Vec<Run>, Stats), HiddenError>> = (0..images.len())
            .into_par_iter()
            .with_min_len(64)
            .map_init(Scratch::default, |scratch, i| {
                let mut st = Stats::default();
                let mut out = Vec::new();
                job.outline(i, &mut st, scratch, &mut out)?;
                Ok((out, st))
            })
            .collect();
        for part in parts {
            let (out, st) = part?;
            runs.extend(out);
            add(&mut stats, &st);
        }
    } else {
        let mut scratch = Scratch::default();
        for i in 0..images.len() {
            job.outline(i, &mut stats, &mut scratch, &mut runs)?;
        }
    }
    stats.runs = runs.len();
    Ok(Rendered {
        drawing: Drawing { runs },
        warnings: Vec::new(),
        stats,
    })
}

fn add(total: &mut Stats, s: &Stats) {
    total.points += s.points;
    total.tests += s.tests;
    total.hidden_points += s.hidden_points;
    total.pairs += s.pairs;
    total.transitions += s.transitions;
    total.evaluations += s.evaluations;
}

/// What every outline of a frame shares.
struct Job<'a> {
    frame: &'a Frame,
    opts: &'a EngineOptions,
    images: &'a [Mapped],
    occ: &'a [Occluder],
    cands: &'a [Vec<u32>],
}

impl Job<'_> {
    /// Outline `i`'s visible runs, pushed onto `runs`.
    fn outline(
        &self,
        i: usize,
        stats: &mut Stats,
        scratch: &mut Scratch,
        runs: &mut Vec<Run>,
    ) -> Result<(), HiddenError> {
        let (frame, img) = (self.frame, &self.images[i]);
        let dz = frame.view.z;
        let beta = img.conic.semi_axes().0 * dz.abs();
        let p = self.opts.sampling.points_in(frame, beta)?;
        stats.points += p;
        let outline = Outline::of(img);
        let vis = visibility(&outline, &self.cands[i], self.occ, stats, scratch);
        let c2 = img.centre.truncate();
        let pic = |s: DVec2| (c2 + s) * dz;
        let degenerate = || HiddenError::Degenerate {
            card: frame.card.clone(),
            frame: frame.index,
            ellipsoid: frame.ellipsoids[i].name.clone(),
        };
        match vis {
            Visibility::Hidden => stats.hidden_points += p,
            Visibility::Whole => {
                let pts: Vec<DVec2> = cohen_polygon(&img.conic, p).into_iter().map(pic).collect();
                if !pts.iter().all(|q| q.is_finite()) {
                    return Err(degenerate());
                }
                runs.push(Run {
                    ellipsoid: i,
                    line: Polyline::closed(pts),
                });
            }
            Visibility::Arcs(arcs) => {
                let samples = cohen_polygon(&img.conic, p);
                let mut drawn = 0;
                for (a, b) in arcs {
                    let pts = arc_points(&outline, &samples, a, b, dz);
                    drawn += pts.len() - 2;
                    if !pts.iter().all(|q| q.is_finite()) {
                        return Err(degenerate());
                    }
                    runs.push(Run {
                        ellipsoid: i,
                        line: Polyline::open(pts),
                    });
                }
                stats.hidden_points += p.saturating_sub(drawn);
            }
        }
        Ok(())
    }
}

/// The outlines alone, with no hidden-line work: every ellipsoid mapped and
/// its Cohen polygon generated on the picture plane (the bare cost the
/// visibility work is measured against; also a drawing with hidden lines
/// kept).
pub fn outlines(frame: &Frame, opts: &EngineOptions) -> Result<Vec<Vec<DVec2>>, HiddenError> {
    let images = map_frame(frame)?;
    let dz = frame.view.z;
    images
        .iter()
        .map(|img| {
            let beta = img.conic.semi_axes().0 * dz.abs();
            let p = opts.sampling.points_in(frame, beta)?;
            let c2 = img.centre.truncate();
            Ok(cohen_polygon(&img.conic, p)
                .into_iter()
                .map(|s| (c2 + s) * dz)
                .collect())
        })
        .collect()
}

/// The picture-plane points of the arc `[a, b]`: its exact ends and the
/// polygon points strictly between.
fn arc_points(outline: &Outline, samples: &[DVec2], a: f64, b: f64, dz: f64) -> Vec<DVec2> {
    let p = samples.len();
    let delta = TAU / p as f64;
    let end = |t: f64| {
        let (s, c) = t.sin_cos();
        (outline.centre.truncate() + outline.u.truncate() * c + outline.w.truncate() * s) * dz
    };
    let gap = 1e-7 * delta;
    let mut pts = Vec::with_capacity(((b - a) / delta) as usize + 3);
    pts.push(end(a));
    let mut k = (a / delta).floor() as usize;
    loop {
        let t = k as f64 * delta;
        if t > b - gap {
            break;
        }
        if t > a + gap {
            pts.push((outline.centre.truncate() + samples[k % p]) * dz);
        }
        k += 1;
    }
    pts.push(end(b));
    pts
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hidden::projective::map_ellipsoid;

    #[test]
    fn cohen_points_lie_at_their_parameter() {
        let e = Ellipsoid {
            name: "e".into(),
            centre: DVec3::new(2.0, 1.0, 30.0),
            axes: DVec3::new(4.0, 1.0, 2.0),
            rotation: DMat3::from_rotation_x(0.4) * DMat3::from_rotation_z(1.0),
        };
        let img = map_ellipsoid(&e, DVec3::ZERO, 30.0).unwrap();
        let o = Outline::of(&img);
        let p = 37;
        let pts = cohen_polygon(&img.conic, p);
        let scale = img.half.max_element();
        for (k, s) in pts.iter().enumerate() {
            let x = o.at(k as f64 * TAU / p as f64);
            assert!((x.truncate() - (img.centre.truncate() + *s)).length() < 1e-12 * scale);
            // On the image ellipsoid and on its contour generator.
            let d = x - img.centre;
            assert!((d.dot(img.matrix * d) - 1.0).abs() < 1e-12);
            assert!((img.matrix * d).z.abs() < 1e-9 * (img.matrix * d).length());
        }
    }
}
