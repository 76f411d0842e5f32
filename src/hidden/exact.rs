//! The exact engine (`--method exact`): the report's method made exact for
//! perspective and at every visibility change.
//!
//! 1. Every ellipsoid goes through the projective map about the eye
//!    (`hidden::projective`); its orthographic profile there is
//!    the true perspective outline, and the report's z-parallel test is the
//!    test along the eye ray.
//! 2. Each outline is the analytic ellipse `X(t) = c + u·cos t + w·sin t`
//!    on the image's contour generator; Cohen's polygon gives its drawn
//!    points, at `t = k·2π/p` exactly.
//! 3. A sweep over the outlines' boxes (`hidden::broadphase`),
//!    then a depth test, gives each outline's candidate occluders, nearest
//!    first.
//! 4. For each candidate the places where visibility can change are the
//!    roots of two trigonometric quadratics (`hidden::transition`),
//!    in closed form where well conditioned (several candidates' side by
//!    side), else by certified search: exact to rounding and independent
//!    of the number of points, slivers between samples included.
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
use super::cover::Cover;
use super::crease::CreaseJob;
use super::error::{HiddenError, degenerate_why};
use super::options::{EngineOptions, Parallelism};
use super::projective::{MapFailure, Mapped, map_ellipsoid};
use super::reject::{Footprint, inside, separated};
use super::transition::{Root, TrigPoly};
use super::{Drawing, Rendered, Run, RunKind, Stats};

/// Where an outline whose visibility cannot change is tested (radians).
const PROBE: f64 = 2.4;

/// One mapped ellipsoid as an occluder: `(x − c)ᵀM(x − c) = 1` and its
/// profile conic S.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Occluder {
    /// The image's centre c′.
    pub centre: DVec3,
    /// The image's matrix M′.
    pub m: DMat3,
    s: DMat2,
    /// The image's farthest z′ (its nearest is kept with the candidates).
    back: f64,
    /// M⁻¹, for the support function `h(n) = √(nᵀM⁻¹n)`.
    inv: DMat3,
}

impl Occluder {
    /// The occluder of a mapped ellipsoid.
    fn of(m: &Mapped) -> Self {
        Self {
            centre: m.centre,
            m: m.matrix,
            s: m.conic.matrix(),
            back: m.z_back(),
            inv: m.inverse,
        }
    }

    /// Whether this ellipsoid hides the map-space point `q`: `q` is inside,
    /// or the z′-parallel line (the eye ray) meets the ellipsoid in front of
    /// `q`. With `A = m33`, `B = m13·d_x + m23·d_y`, `f = (d)ᵀM d − 1` and
    /// `D = B² − A·C`: hidden ⇔ `f < 0 ∨ (D > 0 ∧ A·d_z + B > 0)` — the
    /// report's "nearer root in front of the point", without the √.
    #[inline]
    pub fn hides(&self, q: DVec3) -> bool {
        let t = self.ray(q);
        let f = t.a * t.d.z * t.d.z + 2.0 * t.b * t.d.z + t.c;
        if f < 0.0 {
            return true;
        }
        t.discriminant() > 0.0 && t.in_front()
    }

    /// The terms of the eye-ray test at `q` that [`Occluder::hides`] uses.
    #[inline]
    pub(crate) fn ray(&self, q: DVec3) -> Ray {
        let d = q - self.centre;
        let m = &self.m;
        let (m11, m12, m13) = (m.col(0).x, m.col(1).x, m.col(2).x);
        let (m22, m23, m33) = (m.col(1).y, m.col(2).y, m.col(2).z);
        Ray {
            d,
            a: m33,
            b: m13 * d.x + m23 * d.y,
            c: m11 * d.x * d.x + 2.0 * m12 * d.x * d.y + m22 * d.y * d.y - 1.0,
        }
    }
}

/// The eye ray through a point against one occluder: `d = q − centre`,
/// `A = m33`, `B = m13·d_x + m23·d_y`, `C` the quadratic form in `d_x, d_y`
/// less 1 (see [`Occluder::hides`]).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Ray {
    pub d: DVec3,
    pub a: f64,
    pub b: f64,
    pub c: f64,
}

impl Ray {
    /// `D = B² − A·C`: positive when the ray meets the ellipsoid (the
    /// point lies within its outline on the page).
    #[inline]
    pub fn discriminant(&self) -> f64 {
        self.b * self.b - self.a * self.c
    }

    /// Whether the ray's meeting with the ellipsoid lies in front of the
    /// point (`A·d_z + B > 0`).
    #[inline]
    pub fn in_front(&self) -> bool {
        self.a * self.d.z + self.b > 0.0
    }
}

/// One outline: `X(t) = centre + u·cos t + w·sin t` in map space.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Outline {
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

    /// The nearest and farthest z′ of the curve: `c_z ∓ √(u_z² + w_z²)`.
    pub fn depth(&self) -> (f64, f64) {
        // (Not hypot: these are lengths of a drawing, far from overflow.)
        let r = (self.u.z * self.u.z + self.w.z * self.w.z).sqrt();
        (self.centre.z - r, self.centre.z + r)
    }

    /// X(t), given (cos t, sin t).
    #[inline]
    pub fn at_cs(&self, (c, s): (f64, f64)) -> DVec3 {
        self.centre + self.u * c + self.w * s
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
pub(crate) fn depth_scale(frame: &Frame) -> f64 {
    let n = frame.ellipsoids.len().max(1) as f64;
    let s = frame.ellipsoids.iter().map(|e| e.centre.z).sum::<f64>() / n;
    if s.is_finite() && s > 0.0 { s } else { 1.0 }
}

/// Map every ellipsoid of the frame, or the first one that cannot be.
pub(crate) fn map_frame(frame: &Frame) -> Result<Vec<Mapped>, HiddenError> {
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
            why: degenerate_why(e.centre, e.axes, e.rotation),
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
/// front first (see [`candidates`]).
#[derive(Debug, Clone, Default)]
pub(crate) struct Candidates {
    /// Outline i's candidates are `list[start[i]..start[i + 1]]`.
    start: Vec<u32>,
    /// Candidates, as indices into `order`, ascending (so nearest front
    /// first).
    list: Vec<u32>,
    /// The ellipsoids sorted by the front of their image.
    order: Vec<u32>,
    /// Their fronts, in that order.
    front: Vec<f64>,
}

impl Candidates {
    /// Outline i's candidates, nearest front first, each with its front.
    pub fn of(&self, i: usize) -> impl Iterator<Item = (usize, f64)> + '_ {
        let (a, b) = (self.start[i] as usize, self.start[i + 1] as usize);
        self.list[a..b]
            .iter()
            .map(|&r| (self.order[r as usize] as usize, self.front[r as usize]))
    }
}

/// For each outline, the ellipsoids that may hide part of it, nearest
/// front first: outline boxes overlap (`overlapping_pairs`), the outline regions
/// are not certainly disjoint (`separated`), and the occluder's front is
/// nearer than the outline curve's farthest point (`far[i]`). Also returns
/// the number of box-overlapping pairs.
pub(crate) fn candidates(
    images: &[Mapped],
    feet: &[Footprint],
    far: &[f64],
) -> (Candidates, usize) {
    let n = images.len();
    let boxes: Vec<Aabb> = images.iter().map(Mapped::outline_box).collect();
    let fronts: Vec<f64> = images.iter().map(Mapped::z_front).collect();
    let mut keyed: Vec<(f64, u32)> = fronts.iter().copied().zip(0..n as u32).collect();
    keyed.sort_unstable_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    let order: Vec<u32> = keyed.iter().map(|&(_, i)| i).collect();
    let front: Vec<f64> = keyed.iter().map(|&(f, _)| f).collect();
    let mut rank = vec![0u32; n];
    for (r, &i) in order.iter().enumerate() {
        rank[i as usize] = r as u32;
    }
    // (outline, rank of candidate) entries, then a counting sort by outline.
    // Which of a pair's two entries are kept is random, so both are
    // written whatever the answer and kept by advancing the count (a
    // mispredicted branch costs more than the stores and the `separated`
    // test made for every pair).
    let mut entries: Vec<(u32, u32)> = vec![(0, 0); 8 * n];
    let mut kept = 0;
    let mut pairs = 0;
    overlapping_pairs(&boxes, |i, j| {
        pairs += 1;
        if entries.len() < kept + 2 {
            entries.resize(2 * entries.len() + 2, (0, 0));
        }
        let apart = separated(&feet[i], &feet[j]);
        let (ij, ji) = (fronts[j] < far[i], fronts[i] < far[j]);
        entries[kept] = (i as u32, rank[j]);
        kept += usize::from(ij & !apart);
        entries[kept] = (j as u32, rank[i]);
        kept += usize::from(ji & !apart);
    });
    entries.truncate(kept);
    // Two counting sorts, by rank and then (stably) by outline, so each
    // outline's candidates come out nearest front first with no sort of
    // their own.
    let (by_rank, _) = counting_sort(&entries, n, |e| e.1);
    let (by_outline, start) = counting_sort(&by_rank, n, |e| e.0);
    let list = by_outline.iter().map(|&(_, r)| r).collect();
    (
        Candidates {
            start,
            list,
            order,
            front,
        },
        pairs,
    )
}

/// `items` ordered by `key` (below `n`), stably, with where each key's
/// items start (`start[k]..start[k + 1]`, n + 1 offsets).
fn counting_sort<T: Copy>(items: &[T], n: usize, key: impl Fn(&T) -> u32) -> (Vec<T>, Vec<u32>) {
    let mut start = vec![0u32; n + 1];
    for x in items {
        start[key(x) as usize + 1] += 1;
    }
    for k in 0..n {
        start[k + 1] += start[k];
    }
    let mut fill = start.clone();
    let mut out = items.to_vec();
    for &x in items {
        let k = &mut fill[key(&x) as usize];
        out[*k as usize] = x;
        *k += 1;
    }
    (out, start)
}

/// Where an ellipsoid lies against the plane of an outline curve.
enum Side {
    /// Wholly on the eye's side.
    Front,
    /// Wholly on the far side.
    Back,
    /// It meets the plane (or too nearly to tell).
    Both,
}

/// Which side of the plane of `outline` (through its centre, normal
/// `n = u × w`) the occluder lies on: its centre's offset against its
/// reach `√(nᵀM⁻¹n)` along n. The eye's side is where z′ decreases.
#[inline]
fn plane_side(outline: &Outline, o: &Occluder) -> Side {
    let n = outline.u.cross(outline.w);
    let off = n.dot(o.centre - outline.centre);
    let reach = n.dot(o.inv * n).max(0.0).sqrt();
    if off.abs() <= reach * (1.0 + 1e-9) + 1e-300 || n.z == 0.0 {
        Side::Both
    } else if (off > 0.0) == (n.z < 0.0) {
        Side::Front
    } else {
        Side::Back
    }
}

/// How much of an outline is visible.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Visibility {
    /// All of it.
    Whole,
    /// None of it.
    Hidden,
    /// These arcs `[t_a, t_b]` of the parameter (0 ≤ t_a < 2π, t_a < t_b ≤ t_a + 2π),
    /// each end with its cosine and sine.
    Arcs(Vec<(Root, Root)>),
}

/// Reusable buffers for the visibility work of one outline.
#[derive(Debug, Default)]
pub(crate) struct Scratch {
    /// The buffer of the last [`Visibility::Arcs`], handed back for reuse.
    arcs: Vec<(Root, Root)>,
    /// The occluders whose outline crossings are wanted (and whether each
    /// lies wholly in front), with their outlines' polynomials.
    pending: Vec<(usize, bool)>,
    polys: Vec<TrigPoly>,
    breaks: Vec<Root>,
    active: Vec<usize>,
    hidden: Vec<bool>,
    cover: Cover,
}

/// The visible arcs of `outline` (of ellipsoid `i`, its region `me`)
/// against the candidate occluders `cands` (nearest front first), whose
/// regions are `feet`.
fn visibility(
    outline: &Outline,
    me: &Footprint,
    cands: impl Iterator<Item = (usize, f64)>,
    occ: &[Occluder],
    feet: &[Footprint],
    stats: &mut Stats,
    scratch: &mut Scratch,
) -> Visibility {
    let Scratch {
        arcs: spare,
        pending,
        polys,
        breaks,
        active,
        hidden,
        cover,
    } = scratch;
    breaks.clear();
    active.clear();
    cover.clear();
    let (near, far) = outline.depth();
    // First the tests that need no roots, giving the occluders whose
    // outline crossings are wanted (with g, their outline's polynomial);
    // then those crossings, found a few at a time side by side, and what
    // they mean, occluder by occluder.
    pending.clear();
    polys.clear();
    for (j, front) in cands {
        // The candidates come nearest front first: from here on none is
        // nearer than the curve's farthest point, so none hides any of it.
        if front >= far {
            break;
        }
        let o = &occ[j];
        stats.pairs += 1;
        // j's outline lies inside this one: the curve is wholly outside
        // j's outline and j hides none of it.
        if inside(&feet[j], me) {
            continue;
        }
        // j lies wholly in front of the curve — nearer than its nearest
        // point, or on the eye's side of the plane the curve lies in (the
        // contour generator's, normal n = M_i e₃): the curve cannot meet
        // j's surface, so a point is hidden exactly when it is inside j's
        // outline. Wholly on the far side of that plane, j hides none of it.
        let mut in_front = o.back <= near;
        if !in_front {
            match plane_side(outline, o) {
                Side::Front => in_front = true,
                Side::Back => continue,
                Side::Both => {}
            }
        }
        if in_front && inside(me, &feet[j]) {
            stats.tests += 1;
            return Visibility::Hidden;
        }
        // (Pairs whose outlines are certainly disjoint were left out by
        // `candidates`; a bound on g alone, tried here, never caught one
        // more in the benchmark scenes.)
        pending.push((j, in_front));
        polys.push(TrigPoly::conic(
            &o.s,
            outline.centre - o.centre,
            outline.u,
            outline.w,
        ));
    }
    // The crossings of every occluder of a batch go onto `breaks` at once,
    // occluder k's from `ends[k − 1]` (the batch's start for the first) to
    // `ends[k]`.
    let mut ends = [0; 4];
    let mut batch_start = 0;
    for (k, (&(j, in_front), gd)) in pending.iter().zip(polys.iter()).enumerate() {
        let o = &occ[j];
        let lane = k % 4;
        if lane == 0 {
            batch_start = breaks.len();
            let few = &polys[k..polys.len().min(k + 4)];
            stats.evaluations += TrigPoly::roots_of_few(few, breaks, &mut ends);
        }
        let from = if lane == 0 {
            batch_start
        } else {
            ends[lane - 1]
        };
        let crossings = from..ends[lane];
        if crossings.is_empty() {
            // Never crossing j's outline: outside it at PROBE, j hides none
            // of the curve, whatever its surface does; inside it with j in
            // front, j hides all of it.
            if gd.eval(PROBE) > 0.0 {
                continue;
            }
            if in_front {
                stats.tests += 1;
                return Visibility::Hidden;
            }
        } else if in_front {
            // j hides exactly the arcs inside its outline: once those of
            // the occluders in front cover the circle, the outline is hidden.
            let new = &breaks[crossings];
            if new.len() % 2 == 0 {
                // g is negative from new[0] to new[1] when it is positive
                // before new[0], at t = 0 (no trigonometry), unless g(0) is
                // too near zero for its sign to be trusted.
                let g0 = gd.eval_cs(1.0, 0.0);
                let first_negative = if g0.abs() > 1e-9 * gd.scale() {
                    g0 > 0.0
                } else {
                    gd.eval(0.5 * (new[0].t + new[1].t)) < 0.0
                };
                cover.add_alternating(new, first_negative);
                if cover.is_full() {
                    stats.tests += 1;
                    return Visibility::Hidden;
                }
                // All j hides is in the cover: no point need be tested
                // against it.
                continue;
            }
            active.push(j);
            continue;
        }
        let d0 = outline.centre - o.centre;
        let gf = TrigPoly::quadric(&o.m, d0, outline.u, outline.w);
        if gd.is_negligible() && gf.is_negligible() {
            // The outline lies on j's surface and on j's outline (j is the
            // same ellipsoid): j grazes it everywhere and hides none of it.
            continue;
        }
        let before = breaks.len();
        stats.evaluations += gf.roots(breaks);
        if crossings.is_empty() && breaks.len() == before {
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
    if active.is_empty() {
        // Only the cover hides anything (roots not among its ends came
        // from occluders found to hide nothing): the visible arcs are its
        // gaps.
        if cover.is_empty() {
            return Visibility::Whole;
        }
        let mut arcs = std::mem::take(spare);
        arcs.clear();
        cover.gaps_into(&mut arcs);
        stats.transitions += 2 * arcs.len();
        return if arcs.is_empty() {
            Visibility::Hidden
        } else {
            Visibility::Arcs(arcs)
        };
    }
    breaks.sort_unstable_by(|a, b| a.t.total_cmp(&b.t));
    breaks.dedup_by(|a, b| (a.t - b.t).abs() < 1e-15);
    let n = breaks.len();
    hidden.clear();
    let mut last: Option<usize> = None;
    for k in 0..n {
        let (a, b) = (breaks[k], breaks[(k + 1) % n]);
        let tb = if k + 1 < n { b.t } else { b.t + TAU };
        let mid = 0.5 * (a.t + tb);
        if cover.contains(if mid >= TAU { mid - TAU } else { mid }) {
            hidden.push(true);
            continue;
        }
        let q = outline.at_cs(mid_cs(&a, &b, tb - a.t, mid));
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
    let mut arcs = std::mem::take(spare);
    arcs.clear();
    let mut open: Option<Root> = None;
    for step in 0..=n {
        let k = (first_change + step) % n;
        let mut t = breaks[k];
        t.t += if first_change + step >= n { TAU } else { 0.0 };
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
        if arc.0.t >= TAU {
            arc.0.t -= TAU;
            arc.1.t -= TAU;
        }
    }
    arcs.retain(|(a, b)| b.t - a.t > 1e-12);
    if arcs.is_empty() {
        Visibility::Hidden
    } else {
        Visibility::Arcs(arcs)
    }
}

/// (cos, sin) at the middle `mid` of the arc from `a` to `b` (of length
/// `len` < 2π), from the ends' without trigonometry: their normalised sum,
/// turned half round for an arc longer than π (sin_cos for a half circle).
#[inline]
fn mid_cs(a: &Root, b: &Root, len: f64, mid: f64) -> (f64, f64) {
    let (c, s) = (a.c + b.c, a.s + b.s);
    let r2 = c * c + s * s;
    if r2 < 1e-6 {
        let (s, c) = mid.sin_cos();
        return (c, s);
    }
    let k = r2.sqrt().recip()
        * if len > std::f64::consts::PI {
            -1.0
        } else {
            1.0
        };
    (c * k, s * k)
}

/// Draw one frame by the exact method (one thread).
pub fn render(frame: &Frame, opts: &EngineOptions) -> Result<Rendered, HiddenError> {
    render_with(frame, opts, Parallelism::Serial)
}

/// Draw one frame by the exact method, the outlines on this thread or
/// shared out over rayon's threads as `parallelism` says (same drawing,
/// same counts, in the same order).
pub fn render_with(
    frame: &Frame,
    opts: &EngineOptions,
    parallelism: Parallelism,
) -> Result<Rendered, HiddenError> {
    render_ordered(frame, opts, parallelism, ORDER_FROM)
}

/// [`render_with`], the outlines taken in picture order when the frame has
/// at least `order_from` of them.
fn render_ordered(
    frame: &Frame,
    opts: &EngineOptions,
    parallelism: Parallelism,
    order_from: usize,
) -> Result<Rendered, HiddenError> {
    let mut images = map_frame(frame)?;
    // Work on the outlines in picture order, so an outline's occluders lie
    // near it in memory (a frame's ellipsoids come in any order); `index`
    // maps back to the frame's own.
    let index = (images.len() >= order_from).then(|| spatial_order(&images));
    if let Some(index) = &index {
        images = index.iter().map(|&i| images[i as usize]).collect();
    }
    let occ: Vec<Occluder> = images.iter().map(Occluder::of).collect();
    let curves: Vec<Outline> = images.iter().map(Outline::of).collect();
    let feet: Vec<Footprint> = images
        .iter()
        .map(|m| Footprint::new(m.centre.truncate(), m.conic.matrix()))
        .collect();
    let far: Vec<f64> = curves.iter().map(|c| c.depth().1).collect();
    let (cands, _) = candidates(&images, &feet, &far);
    let job = Job {
        frame,
        index: index.as_deref(),
        opts,
        images: &images,
        curves: &curves,
        feet: &feet,
        occ: &occ,
        cands: &cands,
    };
    let mut stats = Stats {
        outlines: images.len(),
        ..Stats::default()
    };
    let mut runs = Vec::with_capacity(images.len());
    if parallelism == Parallelism::Rayon {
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
    if index.is_some() {
        // Back to the frame's order (an outline's runs stay in order).
        runs.sort_by_key(|r| r.ellipsoid);
    }
    if opts.creases {
        let creases = CreaseJob {
            frame,
            images: &images,
            occ: &occ,
            index: index.as_deref(),
            sampling: opts.sampling,
        };
        runs.extend(creases.runs(parallelism, &mut stats)?);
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

/// Below this many ellipsoids a frame's data sits in cache whatever its
/// order, and [`spatial_order`] is not worth its sort.
const ORDER_FROM: usize = 2048;

/// The order of the outlines along a Z-order (Morton) curve through their
/// centres on the picture plane.
fn spatial_order(images: &[Mapped]) -> Vec<u32> {
    let (mut lo, mut hi) = (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY));
    for m in images {
        let c = m.centre.truncate();
        if c.is_finite() {
            lo = lo.min(c);
            hi = hi.max(c);
        }
    }
    let scale = 65535.0 / (hi - lo).max_element().max(f64::MIN_POSITIVE);
    // Spread the low 16 bits of v to the even bits.
    let spread = |v: u32| {
        let v = (v | (v << 8)) & 0x00ff_00ff;
        let v = (v | (v << 4)) & 0x0f0f_0f0f;
        let v = (v | (v << 2)) & 0x3333_3333;
        (v | (v << 1)) & 0x5555_5555
    };
    let code = |m: &Mapped| {
        // Not finite (never met after a successful map): last.
        let q = ((m.centre.truncate() - lo) * scale).clamp(DVec2::ZERO, DVec2::splat(65535.0));
        if q.is_finite() {
            spread(q.x as u32) | (spread(q.y as u32) << 1)
        } else {
            u32::MAX
        }
    };
    let mut keyed: Vec<(u32, u32)> = images
        .iter()
        .enumerate()
        .map(|(i, m)| (code(m), i as u32))
        .collect();
    keyed.sort_unstable();
    keyed.into_iter().map(|(_, i)| i).collect()
}

/// What every outline of a frame shares.
struct Job<'a> {
    frame: &'a Frame,
    /// The frame's index of each outline, when they are not in its order.
    index: Option<&'a [u32]>,
    opts: &'a EngineOptions,
    images: &'a [Mapped],
    curves: &'a [Outline],
    feet: &'a [Footprint],
    occ: &'a [Occluder],
    cands: &'a Candidates,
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
        let own = self.index.map_or(i, |index| index[i] as usize);
        let dz = frame.view.z;
        let beta = img.conic.semi_axes().0 * dz.abs();
        let p = self.opts.sampling.points_in(frame, beta)?;
        stats.points += p;
        let outline = &self.curves[i];
        let vis = visibility(
            outline,
            &self.feet[i],
            self.cands.of(i),
            self.occ,
            self.feet,
            stats,
            scratch,
        );
        let c2 = img.centre.truncate();
        let pic = |s: DVec2| (c2 + s) * dz;
        let degenerate = || {
            let e = &frame.ellipsoids[own];
            HiddenError::Degenerate {
                card: frame.card.clone(),
                frame: frame.index,
                ellipsoid: e.name.clone(),
                why: degenerate_why(e.centre, e.axes, e.rotation),
            }
        };
        match vis {
            Visibility::Hidden => stats.hidden_points += p,
            Visibility::Whole => {
                let pts: Vec<DVec2> = cohen_polygon(&img.conic, p).into_iter().map(pic).collect();
                if !pts.iter().all(|q| q.is_finite()) {
                    return Err(degenerate());
                }
                runs.push(Run {
                    ellipsoid: own,
                    line: Polyline::closed(pts),
                    kind: RunKind::Outline,
                });
            }
            Visibility::Arcs(arcs) => {
                let mut drawn = 0;
                let step = (TAU / p as f64).sin_cos();
                for &(a, b) in &arcs {
                    let pts = arc_points(outline, p, step, a, b, dz);
                    drawn += pts.len() - 2;
                    if !pts.iter().all(|q| q.is_finite()) {
                        return Err(degenerate());
                    }
                    runs.push(Run {
                        ellipsoid: own,
                        line: Polyline::open(pts),
                        kind: RunKind::Outline,
                    });
                }
                stats.hidden_points += p.saturating_sub(drawn);
                scratch.arcs = arcs;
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
/// polygon points strictly between, `X(k·δ)` (δ = 2π/p, `step` its sine
/// and cosine). Only the visible points are made: from the first, by
/// Cohen's recurrence written in the outline's frame (u, w) — there
/// `s_k = u·cos kδ + w·sin kδ` ([`Outline::of`]) and T is the turn of
/// (cos kδ, sin kδ) by δ — so the points are the polygon's, to rounding.
fn arc_points(
    outline: &Outline,
    p: usize,
    step: (f64, f64),
    a: Root,
    b: Root,
    dz: f64,
) -> Vec<DVec2> {
    let delta = TAU / p as f64;
    let (ta, tb) = (a.t, b.t);
    let (c0, u, w) = (
        outline.centre.truncate(),
        outline.u.truncate(),
        outline.w.truncate(),
    );
    let end = |r: &Root| (c0 + u * r.c + w * r.s) * dz;
    let gap = 1e-7 * delta;
    // The polygon points strictly inside: k·δ in (t_a + gap, t_b − gap].
    let mut first = (ta / delta).floor() as i64;
    while (first as f64) * delta <= ta + gap {
        first += 1;
    }
    let mut last = (tb / delta).ceil() as i64;
    while last >= first && (last as f64) * delta > tb - gap {
        last -= 1;
    }
    let inner = (last - first + 1).max(0) as usize;
    let mut pts = Vec::with_capacity(inner + 2);
    pts.push(end(&a));
    if inner > 0 {
        let (mut s, mut c) = (first as f64 * delta).sin_cos();
        let (sd, cd) = step;
        for _ in 0..inner {
            pts.push((c0 + u * c + w * s) * dz);
            (c, s) = (c * cd - s * sd, s * cd + c * sd);
        }
    }
    pts.push(end(&b));
    pts
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hidden::projective::map_ellipsoid;

    #[test]
    fn picture_order_changes_nothing_but_the_work_order() {
        // A random cloud: drawn in the frame's order and in picture order,
        // the runs are the same, run for run, and come in the frame's order.
        let mut rnd = crate::test_rng::units(5);
        let ellipsoids = (0..300)
            .map(|k| Ellipsoid {
                name: format!("e{k}"),
                centre: DVec3::new(
                    rnd() * 200.0 - 100.0,
                    rnd() * 200.0 - 100.0,
                    300.0 + rnd() * 300.0,
                ),
                axes: DVec3::new(2.0 + rnd() * 12.0, 2.0 + rnd() * 12.0, 2.0 + rnd() * 12.0),
                rotation: DMat3::from_rotation_x(rnd() * 6.0) * DMat3::from_rotation_z(rnd() * 6.0),
            })
            .collect();
        let frame = Frame {
            index: 1,
            card: crate::deck::Span {
                file: std::sync::Arc::from("t.deck"),
                line: 1,
                col: 1,
            },
            view: DVec3::new(0.0, 0.0, 300.0),
            ellipsoids,
            colours: Vec::new(),
        };
        let opts = EngineOptions::default();
        let plain = render_ordered(&frame, &opts, Parallelism::Serial, usize::MAX).unwrap();
        let ordered = render_ordered(&frame, &opts, Parallelism::Serial, 0).unwrap();
        let (a, b) = (&plain.drawing.runs, &ordered.drawing.runs);
        assert!(a.len() > 100, "{} runs", a.len());
        assert_eq!(a.len(), b.len());
        // Outlines first, in the frame's order; then the creases, by pair.
        let outlines: Vec<&Run> = a.iter().filter(|r| !r.is_crease()).collect();
        assert!(
            outlines
                .windows(2)
                .all(|w| w[0].ellipsoid <= w[1].ellipsoid)
        );
        assert!(a.iter().skip(outlines.len()).all(Run::is_crease));
        for (ra, rb) in a.iter().zip(b) {
            assert_eq!(ra.ellipsoid, rb.ellipsoid);
            assert_eq!(ra.line.points.len(), rb.line.points.len());
            for (p, q) in ra.line.points.iter().zip(&rb.line.points) {
                assert!((*p - *q).length() < 1e-9, "{p} {q}");
            }
        }
        assert_eq!(plain.stats.hidden_points, ordered.stats.hidden_points);
    }

    #[test]
    fn spatial_order_is_a_permutation_along_the_picture() {
        let images: Vec<Mapped> = (0..64)
            .map(|k| {
                let e = Ellipsoid {
                    name: "e".into(),
                    // Reversed rows: picture order is not the frame's.
                    centre: DVec3::new(f64::from(7 - k % 8), f64::from(7 - k / 8), 40.0),
                    axes: DVec3::splat(0.2),
                    rotation: DMat3::IDENTITY,
                };
                map_ellipsoid(&e, DVec3::ZERO, 40.0).unwrap()
            })
            .collect();
        let order = spatial_order(&images);
        let mut seen = order.clone();
        seen.sort_unstable();
        assert_eq!(seen, (0..64).collect::<Vec<u32>>());
        // The lowest-left centre comes first, the top-right one last.
        assert_eq!(order[0], 63);
        assert_eq!(order[63], 0);
    }

    #[test]
    fn the_plane_test_agrees_with_point_tests_round_the_curve() {
        // Random pairs: when j is called wholly behind the curve's plane,
        // no point of the curve is hidden by it; wholly in front, a point is
        // hidden exactly when it is inside j's outline.
        let mut rnd = crate::test_rng::units(17);
        let (mut front, mut back) = (0, 0);
        for _ in 0..400 {
            let mut e = || Ellipsoid {
                name: "e".into(),
                centre: DVec3::new(rnd() * 6.0 - 3.0, rnd() * 6.0 - 3.0, 20.0 + rnd() * 6.0),
                axes: DVec3::new(0.3 + rnd() * 2.0, 0.3 + rnd() * 2.0, 0.3 + rnd() * 2.0),
                rotation: DMat3::from_rotation_x(rnd() * 6.0)
                    * DMat3::from_rotation_y(rnd() * 6.0)
                    * DMat3::from_rotation_z(rnd() * 6.0),
            };
            let (a, b) = (e(), e());
            let (ia, ib) = (
                map_ellipsoid(&a, DVec3::ZERO, 22.0).unwrap(),
                map_ellipsoid(&b, DVec3::ZERO, 22.0).unwrap(),
            );
            let (curve, o) = (Outline::of(&ia), Occluder::of(&ib));
            let side = plane_side(&curve, &o);
            for k in 0..720 {
                let q = curve.at(k as f64 * TAU / 720.0);
                let d = (q - ib.centre).truncate();
                let inside_outline = ib.conic.eval(d) < 1.0 - 1e-9;
                let outside_outline = ib.conic.eval(d) > 1.0 + 1e-9;
                match side {
                    Side::Back => assert!(!o.hides(q)),
                    Side::Front if inside_outline => assert!(o.hides(q)),
                    Side::Front if outside_outline => assert!(!o.hides(q)),
                    _ => {}
                }
            }
            match side {
                Side::Front => front += 1,
                Side::Back => back += 1,
                Side::Both => {}
            }
        }
        // Both verdicts were reached often enough to mean something.
        assert!(front > 40 && back > 40, "{front} {back}");
    }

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
