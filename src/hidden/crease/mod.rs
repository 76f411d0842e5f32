//! Creases: the visible parts of the curves where two ellipsoids
//! interpenetrate (the exact engine, on unless `creases` is off).
//!
//! Everything happens in map space (`hidden::projective`), where every
//! ellipsoid is again an ellipsoid, eye rays are z′-parallel lines and the
//! picture-plane point is `d_z·(x′, y′)`; the map sends the curve where two
//! ellipsoids meet to the curve where their images meet.
//!
//! 1. Pairs: outline boxes that overlap (`hidden::broadphase`), depth ranges
//!    that overlap, and no separating plane across the centres.
//! 2. In the first ellipsoid's frame (it the unit sphere) the critical
//!    points of the second's equation on the sphere tell whether the
//!    surfaces cross at all (the least and greatest values are among them)
//!    and give a point on every loop ([`seeds`]).
//! 3. Each loop is traced with points placed by the outlines' chord
//!    tolerance on the page ([`trace`]).
//! 4. A point is drawn when the eye ray reaches it before entering any
//!    ellipsoid: it faces the eye on both its own surfaces (`∇F·e_z′ < 0`)
//!    and no third ellipsoid hides it (the outlines' own test). Each visible
//!    run ends where visibility changes, found by Newton along the curve on
//!    the test that changes sign, kept in its bracket by regula falsi (each
//!    trial point Newton-projected back onto both surfaces), to rounding —
//!    on the cutting outline, a third ellipsoid's or one of the pair's own.

pub(crate) mod seeds;
pub(crate) mod trace;

use glam::{DVec2, DVec3};

use crate::geom::Polyline;
use crate::script::Frame;

use super::broadphase::{Aabb, overlapping_pairs};
use super::exact::{Occluder, Ray};
use super::options::{Parallelism, Sampling};
use super::projective::Mapped;
use super::runs::{Stretch, indices, stretches};
use super::{HiddenError, Run, RunKind, Stats};

use trace::{Loop, Pair};

/// The most loops taken from one pair: the curve where two ellipsoids meet
/// has two at most.
const MAX_LOOPS: usize = 2;
/// F at a critical point closer to 0 than this is a touching point.
const TOUCH: f64 = 1e-12;
/// Regula falsi steps for a facing test's extremum within a chord.
const EXTREMUM_STEPS: usize = 40;
/// Bisection steps for a visibility change along a chord.
const BISECT: usize = 64;

/// What the crease work of a frame is given (map-space ellipsoids in the
/// engine's work order).
pub(crate) struct CreaseJob<'a> {
    /// The frame (for errors and the picture scale).
    pub frame: &'a Frame,
    /// The mapped ellipsoids.
    pub images: &'a [Mapped],
    /// The same as occluders.
    pub occ: &'a [Occluder],
    /// The frame's index of each, when not in its order.
    pub index: Option<&'a [u32]>,
    /// Points per outline or tolerance.
    pub sampling: Sampling,
}

impl CreaseJob<'_> {
    fn own(&self, i: usize) -> usize {
        self.index.map_or(i, |ix| ix[i] as usize)
    }

    /// The visible crease runs of the frame, pairs in deck order, each run
    /// carrying the first of its two ellipsoids (deck order).
    pub fn runs(
        &self,
        parallelism: Parallelism,
        stats: &mut Stats,
    ) -> Result<Vec<Run>, HiddenError> {
        let n = self.images.len();
        let boxes: Vec<Aabb> = self.images.iter().map(Mapped::outline_box).collect();
        let mut edges: Vec<(u32, u32)> = Vec::new();
        let mut pairs: Vec<(usize, usize)> = Vec::new();
        overlapping_pairs(&boxes, |i, j| {
            edges.push((i as u32, j as u32));
            let (a, b) = (&self.images[i], &self.images[j]);
            if a.z_front() <= b.z_back() && b.z_front() <= a.z_back() && !apart(a, b) {
                // The first in deck order is the pair's first.
                if self.own(i) < self.own(j) {
                    pairs.push((i, j));
                } else {
                    pairs.push((j, i));
                }
            }
        });
        pairs.sort_unstable_by_key(|&(a, b)| (self.own(a), self.own(b)));
        // Each ellipsoid's overlapping neighbours, in the order found, as
        // one flat list (`flat[start[i]..start[i + 1]]`).
        let mut start = vec![0usize; n + 1];
        for &(i, j) in &edges {
            start[i as usize + 1] += 1;
            start[j as usize + 1] += 1;
        }
        for i in 0..n {
            start[i + 1] += start[i];
        }
        let mut fill = start.clone();
        let mut flat = vec![0u32; start[n]];
        for &(i, j) in &edges {
            let (i, j) = (i as usize, j as usize);
            flat[fill[i]] = j as u32;
            fill[i] += 1;
            flat[fill[j]] = i as u32;
            fill[j] += 1;
        }
        let neighbours = |i: usize| &flat[start[i]..start[i + 1]];
        stats.crease_pairs += pairs.len();
        let one = |scratch: &mut Scratch,
                   &(a, b): &(usize, usize)|
         -> Result<(Vec<Run>, usize), HiddenError> {
            let mut out = Vec::new();
            let loops = self.pair(a, b, neighbours(a), scratch, &mut out)?;
            Ok((out, loops))
        };
        let parts: Vec<Result<(Vec<Run>, usize), HiddenError>> = match parallelism {
            Parallelism::Serial => {
                let mut scratch = Scratch::default();
                pairs.iter().map(|p| one(&mut scratch, p)).collect()
            }
            Parallelism::Rayon => {
                use rayon::prelude::*;
                pairs
                    .par_iter()
                    .with_min_len(16)
                    .map_init(Scratch::default, one)
                    .collect()
            }
        };
        let mut runs = Vec::new();
        for part in parts {
            let (out, loops) = part?;
            stats.crease_loops += loops;
            runs.extend(out);
        }
        stats.creases += runs.len();
        stats.crease_points += runs.iter().map(|r| r.line.points.len()).sum::<usize>();
        Ok(runs)
    }

    /// The chord tolerance on the page for the pair's crease: the
    /// tolerance itself, or for p points per outline the chord error of
    /// the smaller outline's polygon, `β(1 − cos(π/p))`.
    fn tolerance(&self, a: usize, b: usize) -> Result<f64, HiddenError> {
        let dz = self.frame.view.z.abs();
        let beta = |i: usize| self.images[i].conic.semi_axes().0 * dz;
        let small = beta(a).min(beta(b));
        let eps = match self.sampling {
            Sampling::Tolerance(e) => e,
            Sampling::Points(_) => {
                let p = self.sampling.points_in(self.frame, small)?;
                small * (1.0 - (std::f64::consts::PI / p as f64).cos())
            }
        };
        if !(eps > 0.0 && eps.is_finite()) {
            return Err(HiddenError::BadSampling {
                card: self.frame.card.clone(),
                frame: self.frame.index,
                sampling: self.sampling.to_string(),
            });
        }
        // Far below any pen, and never so fine that a loop needs more
        // points than an outline may have.
        Ok(eps.max(small * 1e-9))
    }

    /// The visible runs of the crease of ellipsoids `a` (the first) and
    /// `b`, pushed onto `out`; returns the loops traced.
    fn pair(
        &self,
        a: usize,
        b: usize,
        neighbours: &[u32],
        scratch: &mut Scratch,
        out: &mut Vec<Run>,
    ) -> Result<usize, HiddenError> {
        let Scratch {
            refined,
            tangents,
            qs,
            others,
            masks,
            pts: wpts,
            flags,
            spts,
            smasks,
            causes,
            vals,
            order,
            crossings,
        } = scratch;
        let (ia, ib) = (&self.images[a], &self.images[b]);
        let dz = self.frame.view.z;
        let Some(pair) = Pair::new(ia.centre, &ia.matrix, ib.centre, &ib.matrix, dz) else {
            return Ok(0);
        };
        let facing = [
            Facing::of(&pair, &self.occ[a]),
            Facing::of(&pair, &self.occ[b]),
        ];
        let eps = self.tolerance(a, b)?;
        let loops = loops_of(&pair, eps, &facing, (vals, order, crossings));
        for lp in &loops {
            refine(&pair, lp, &facing, tangents, refined);
            let pts = &refined[..];
            qs.clear();
            qs.extend(pts.iter().map(|&y| pair.map(y)));
            // The third ellipsoids that may hide part of this loop: near
            // enough in the picture and in front of its farthest point.
            let (mut lo, mut hi) = (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY));
            let mut zmax = f64::NEG_INFINITY;
            for q in qs.iter() {
                lo = lo.min(q.truncate());
                hi = hi.max(q.truncate());
                zmax = zmax.max(q.z);
            }
            others.clear();
            others.extend(
                neighbours
                    .iter()
                    .map(|&k| k as usize)
                    .filter(|&k| k != b && k != a)
                    .filter(|&k| {
                        let img = &self.images[k];
                        let (blo, bhi) = img.outline_box();
                        img.z_front() < zmax
                            && blo.x <= hi.x
                            && lo.x <= bhi.x
                            && blo.y <= hi.y
                            && lo.y <= bhi.y
                    }),
            );
            // Nearest first, so that when there are more than the mask
            // has bits for, the nearest have bits of their own.
            if others.len() > 61 {
                others.sort_unstable_by(|&x, &y| {
                    self.images[x]
                        .z_front()
                        .total_cmp(&self.images[y].z_front())
                });
            }
            let vis = Visible {
                occ: self.occ,
                a,
                b,
                others,
            };
            masks.clear();
            masks.extend(qs.iter().map(|&q| vis.mask(q)));
            slivers(&pair, &vis, pts, masks, spts, smasks);
            windows(&pair, &vis, spts, smasks, wpts, flags);
            let (pts, flags) = (&wpts[..], &flags[..]);
            let first = self.own(a);
            let with = self.own(b);
            let page = |y: DVec3| pair.page(y);
            let mut push = |points: Vec<DVec2>, closed: bool| {
                if points.len() >= 2 && points.iter().all(|p| p.is_finite()) {
                    out.push(Run {
                        ellipsoid: first,
                        line: if closed {
                            Polyline::closed(points)
                        } else {
                            Polyline::open(points)
                        },
                        kind: RunKind::Crease { with },
                    });
                }
            };
            let n = pts.len();
            for stretch in stretches(flags) {
                match stretch {
                    Stretch::Whole => push(pts.iter().map(|&y| page(y)).collect(), true),
                    Stretch::Open { start, len } => {
                        let before = (start + n - 1) % n;
                        let last = (start + len - 1) % n;
                        let after = (last + 1) % n;
                        let mut line = Vec::with_capacity(len + 2);
                        line.push(page(cut(&pair, &vis, pts[before], pts[start], causes)));
                        line.extend(indices(stretch, n).map(|k| page(pts[k])));
                        line.push(page(cut(&pair, &vis, pts[after], pts[last], causes)));
                        push(line, false);
                    }
                }
            }
        }
        Ok(loops.len())
    }
}

/// Whether two mapped ellipsoids are certainly apart: the plane across the
/// line of their centres separates them (each one's reach along it, the
/// support function `√(eᵀM⁻¹e)`, falls short).
fn apart(a: &Mapped, b: &Mapped) -> bool {
    let e = b.centre - a.centre;
    let reach = |m: &Mapped| e.dot(m.inverse * e).max(0.0).sqrt();
    e.length_squared() > (reach(a) + reach(b)) * (1.0 + 1e-9)
}

/// The loops of the pair's curve (points in A's frame), each traced to the
/// page tolerance `eps`. None when the surfaces do not cross (apart, one
/// inside the other, the same, or touching).
///
/// Where one of the pair's surfaces is turned away from the eye (by
/// `facing`), the curve is hidden and traced with longer steps.
fn loops_of(
    pair: &Pair,
    eps: f64,
    facing: &[Facing; 2],
    (vals, order, first): (&mut Vec<f64>, &mut Vec<usize>, &mut Vec<DVec3>),
) -> Vec<Loop> {
    let mut hidden_at = [(DVec3::ZERO, 0.0); 2];
    let mut nh = 0;
    for f in facing {
        let l = f.k.length();
        if l > 0.0 && l.is_finite() {
            hidden_at[nh] = (f.k / l, f.k0 / l);
            nh += 1;
        }
    }
    let hidden = &hidden_at[..nh];
    let cps = seeds::critical_points(&pair.n, pair.b);
    vals.clear();
    vals.extend(cps.iter().map(|&y| pair.f(y)));
    let lo = vals.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = vals.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let mut loops: Vec<Loop> = Vec::new();
    if !(lo < -TOUCH && hi > TOUCH) {
        return loops;
    }
    // The first crossing along a great circle from a critical point lies
    // on a loop. They are taken from the critical points farthest
    // from zero first (the least and the greatest, whose loops there
    // always are), until as many loops are traced as the critical points
    // say there are; should that fail, every crossing along two circles
    // from each is tried.
    let expect = seeds::loop_count(&pair.n, pair.b, &cps, vals).unwrap_or(MAX_LOOPS);
    order.clear();
    order.extend((0..cps.len()).filter(|&i| vals[i].abs() > TOUCH));
    order.sort_by(|&i, &j| vals[j].abs().total_cmp(&vals[i].abs()));
    let mut failed = false;
    for &i in order.iter() {
        if loops.len() >= expect {
            break;
        }
        let c = cps[i];
        let (d1, _) = seeds::tangents(c);
        first.clear();
        seeds::circle_crossings(&pair.n, pair.b, c, d1, first);
        first.truncate(1);
        failed |= trace_seeds(pair, eps, hidden, first, &mut loops);
    }
    if (failed || loops.len() < expect) && loops.len() < MAX_LOOPS {
        let mut all = Vec::new();
        for &i in order.iter() {
            let (d1, d2) = seeds::tangents(cps[i]);
            seeds::circle_crossings(&pair.n, pair.b, cps[i], d1, &mut all);
            seeds::circle_crossings(&pair.n, pair.b, cps[i], d2, &mut all);
        }
        trace_seeds(pair, eps, hidden, &all, &mut loops);
    }
    loops
}

/// Whether a crease point faces the eye on one of its two surfaces, as a
/// linear function of y (A's frame): `g = n·(x − c)` with `n = M e_z′`,
/// the z′ part of the outward normal (negative facing the eye), and
/// `x = c_A + L⁻ᵀy`.
struct Facing {
    k: DVec3,
    k0: f64,
}

impl Facing {
    fn of(pair: &Pair, o: &Occluder) -> Self {
        let n = o.m.col(2);
        Self {
            k: pair.to_map.transpose() * n,
            k0: n.dot(pair.ca - o.centre),
        }
    }

    fn at(&self, y: DVec3) -> f64 {
        self.k.dot(y) + self.k0
    }
}

/// The loop `pts` with a point added inside every chord along which one
/// of the pair's own facing tests turns back across zero between its ends
/// (the crease just touching an outline of its own: a visible or hidden
/// sliver shorter than the chord): where, by its slopes at the ends, that
/// test has an extremum within the chord, the extremum is found (the root
/// of its slope along the curve) and kept when its sign differs from the
/// ends'.
fn refine(
    pair: &Pair,
    lp: &Loop,
    facing: &[Facing; 2],
    tangents: &mut Vec<Option<DVec3>>,
    out: &mut Vec<DVec3>,
) {
    let pts = &lp.pts;
    let n = pts.len();
    tangents.clear();
    tangents.extend(pts.iter().map(|&y| pair.tangent(y)));
    out.clear();
    for k in 0..n {
        let (a, b) = (pts[k], pts[(k + 1) % n]);
        out.push(a);
        let (Some(ta), Some(tb)) = (tangents[k], tangents[(k + 1) % n]) else {
            continue;
        };
        // At most one extremum per facing test.
        let mut extra = [(0.0, DVec3::ZERO); 2];
        let mut ne = 0;
        for f in facing {
            let (ga, gb) = (f.at(a), f.at(b));
            let (da, db) = (f.k.dot(ta), f.k.dot(tb));
            // Same sign at both ends, heading towards zero from a and away
            // from it into b.
            if !(ga * gb > 0.0 && da * ga < 0.0 && db * gb > 0.0) {
                continue;
            }
            // g is linear in y with slope |k| along the unit-speed curve,
            // so between the ends it stays above (|ga| + |gb| − |k|·arc)/2,
            // the arc at most 4 % longer than the chord at the turning the
            // tracer allows: no turn back across zero when that is positive.
            let kl = f.k.length();
            if ga.abs() + gb.abs() > 1.04 * kl * (b - a).length() {
                continue;
            }
            // Nor when the curve, straying from the chord by about its bow,
            // stays farther from zero than that.
            if ga.abs().min(gb.abs()) > 4.0 * kl * lp.bow[k] {
                continue;
            }
            // The extremum: where the slope k·t along the curve, of
            // opposite signs at the ends, vanishes.
            let sign = ga.signum();
            if let Some((s, y)) = extremum(pair, (a, da), (b, db), |_, t| f.k.dot(t))
                && sign * f.at(y) < 0.0
            {
                extra[ne] = (s, y);
                ne += 1;
            }
        }
        let extra = &mut extra[..ne];
        extra.sort_by(|x, y| x.0.total_cmp(&y.0));
        out.extend(extra.iter().map(|e| e.1));
    }
}

/// The point across the chord `a`–`b` where a test's slope along the
/// curve (`slope(y, t)` at the curve's point y with unit tangent t), `da`
/// at a and `db` at b of opposite signs, vanishes: regula falsi (Illinois
/// variant) on the fraction of the chord, each trial point projected onto
/// the curve; with its fraction, if a trial point was found.
fn extremum(
    pair: &Pair,
    (a, da): (DVec3, f64),
    (b, db): (DVec3, f64),
    slope: impl Fn(DVec3, DVec3) -> f64,
) -> Option<(f64, DVec3)> {
    let slope_at = |s: f64| {
        let y = pair.on_chord(a, b, s)?;
        Some((slope(y, pair.tangent(y)?), y))
    };
    let (mut s0, mut d0, mut s1, mut d1) = (0.0, da, 1.0, db);
    let mut side = 0;
    let mut at = None;
    for _ in 0..EXTREMUM_STEPS {
        let s = (s0 * d1 - s1 * d0) / (d1 - d0);
        if !(s > s0 && s < s1) {
            break;
        }
        let Some((d, y)) = slope_at(s) else { break };
        at = Some((s, y));
        if d == 0.0 || s1 - s0 < 1e-12 {
            break;
        }
        if (d < 0.0) == (d0 < 0.0) {
            (s0, d0) = (s, d);
            if side == 1 {
                d1 *= 0.5;
            }
            side = 1;
        } else {
            (s1, d1) = (s, d);
            if side == -1 {
                d0 *= 0.5;
            }
            side = -1;
        }
    }
    at
}

/// The points `pts` (with what hides each, `masks`) with a hidden point
/// added inside every chord whose two ends are visible but along which
/// the curve dips into a third ellipsoid, or behind its outline, and out
/// again (a hidden sliver shorter than the chord, such as where the
/// crease passes through a third ellipsoid near its surface): for each
/// third ellipsoid, where its inside test `1 − (q − c)ᵀM(q − c)` or its
/// outline test (each positive within) is negative at both ends and, by
/// its slopes there, rises from a and falls into b, the extremum between
/// is found ([`extremum`]) and kept when something hides it.
fn slivers(
    pair: &Pair,
    vis: &Visible<'_>,
    pts: &[DVec3],
    masks: &[u64],
    out: &mut Vec<DVec3>,
    out_masks: &mut Vec<u64>,
) {
    let n = pts.len();
    out.clear();
    out_masks.clear();
    let mut extra: Vec<(f64, DVec3, u64)> = Vec::new();
    for k in 0..n {
        out.push(pts[k]);
        out_masks.push(masks[k]);
        if masks[k] != 0 || masks[(k + 1) % n] != 0 || vis.others.is_empty() {
            continue;
        }
        let (a, b) = (pts[k], pts[(k + 1) % n]);
        let (Some(ta), Some(tb)) = (pair.tangent(a), pair.tangent(b)) else {
            continue;
        };
        let (qa, qb) = (pair.map(a), pair.map(b));
        // The map-space velocities along the curve at the ends.
        let (va, vb) = (pair.to_map * ta, pair.to_map * tb);
        extra.clear();
        for &j in vis.others {
            for c in [Cause::Inside(j), Cause::Behind(j)] {
                let (ga, gb) = (c.value(vis.occ, qa), c.value(vis.occ, qb));
                let da = c.gradient(vis.occ, qa).dot(va);
                let db = c.gradient(vis.occ, qb).dot(vb);
                if !(ga < 0.0 && gb < 0.0 && da > 0.0 && db < 0.0) {
                    continue;
                }
                let slope =
                    |y: DVec3, t: DVec3| c.gradient(vis.occ, pair.map(y)).dot(pair.to_map * t);
                if let Some((s, y)) = extremum(pair, (a, da), (b, db), slope) {
                    let m = vis.mask(pair.map(y));
                    if m != 0 {
                        extra.push((s, y, m));
                    }
                }
            }
        }
        extra.sort_by(|x, y| x.0.total_cmp(&y.0));
        for &(_, y, m) in &extra {
            out.push(y);
            out_masks.push(m);
        }
    }
}

/// The loops through `seeds` not on one already in `loops`, traced and
/// added (up to [`MAX_LOOPS`]); whether a trace failed.
fn trace_seeds(
    pair: &Pair,
    eps: f64,
    hidden: &[(DVec3, f64)],
    seeds: &[DVec3],
    loops: &mut Vec<Loop>,
) -> bool {
    let mut failed = false;
    for &seed in seeds {
        if loops.len() >= MAX_LOOPS {
            break;
        }
        // Polished onto the sphere and B (the roots are to rounding
        // already; this makes them so for the tracer's tests too).
        let Some(t) = pair.tangent(seed) else {
            continue;
        };
        let Some(seed) = pair.project(seed, t, 1e-3) else {
            continue;
        };
        if loops.iter().any(|l| pair.on_loop(&l.pts, seed)) {
            continue;
        }
        match pair.trace(seed, eps, hidden) {
            Some(l) => loops.push(l),
            None => failed = true,
        }
    }
    failed
}

/// Buffers reused from loop to loop and pair to pair (one set per worker),
/// so that a loop's visibility costs no allocation once they have grown.
#[derive(Default)]
struct Scratch {
    /// The loop's points with the facing tests' extrema ([`refine`]).
    refined: Vec<DVec3>,
    /// The curve's tangent at each traced point ([`refine`]).
    tangents: Vec<Option<DVec3>>,
    /// The refined points in map space.
    qs: Vec<DVec3>,
    /// The third ellipsoids that may hide part of the loop.
    others: Vec<usize>,
    /// What hides each refined point.
    masks: Vec<u64>,
    /// The refined points with the third ellipsoids' slivers added
    /// ([`slivers`]).
    spts: Vec<DVec3>,
    /// What hides each of those.
    smasks: Vec<u64>,
    /// The points with the windows added ([`windows`]).
    pts: Vec<DVec3>,
    /// Whether each of those is visible.
    flags: Vec<bool>,
    /// What hides a run end's hidden side ([`cut`]).
    causes: Vec<Cause>,
    /// F at the pair's critical points ([`loops_of`]).
    vals: Vec<f64>,
    /// The critical points off zero, farthest from it first.
    order: Vec<usize>,
    /// A seed's crossings along a great circle.
    crossings: Vec<DVec3>,
}

/// The visibility of a crease point of ellipsoids a and b.
struct Visible<'a> {
    occ: &'a [Occluder],
    a: usize,
    b: usize,
    others: &'a [usize],
}

impl Visible<'_> {
    /// Whether the eye ray reaches map-space point `q` (on both surfaces)
    /// before entering any ellipsoid: it faces the eye on a and on b, and
    /// no other ellipsoid hides it.
    fn at(&self, q: DVec3) -> bool {
        let faces = |i: usize| {
            let o = &self.occ[i];
            (o.m * (q - o.centre)).z <= 0.0
        };
        faces(self.a) && faces(self.b) && !self.others.iter().any(|&k| self.occ[k].hides(q))
    }

    /// What hides `q`, as bits (0 when visible): a's surface turned away
    /// (bit 0), b's (bit 1), the third ellipsoid `others[i]` (bit 2 + i;
    /// all from the 62nd on share bit 63).
    fn mask(&self, q: DVec3) -> u64 {
        let turned = |i: usize| {
            let o = &self.occ[i];
            (o.m * (q - o.centre)).z > 0.0
        };
        let mut m = u64::from(turned(self.a)) | (u64::from(turned(self.b)) << 1);
        for (i, &k) in self.others.iter().enumerate() {
            if self.occ[k].hides(q) {
                m |= 1 << (i + 2).min(63);
            }
        }
        m
    }
}

/// How deep [`windows`] halves a chord looking for a visible point.
const WINDOW_DEPTH: usize = 24;

/// The loop's points with their visibility, with a visible point added
/// inside every chord whose two ends are hidden by different things (a
/// window between, say, one ellipsoid's outline and another's, shorter
/// than the chord): the chord is halved, keeping halves whose ends are
/// still hidden by different things, until a visible point is met.
fn windows(
    pair: &Pair,
    vis: &Visible<'_>,
    pts: &[DVec3],
    masks: &[u64],
    out: &mut Vec<DVec3>,
    flags: &mut Vec<bool>,
) {
    let n = pts.len();
    out.clear();
    flags.clear();
    for k in 0..n {
        out.push(pts[k]);
        flags.push(masks[k] == 0);
        let (ma, mb) = (masks[k], masks[(k + 1) % n]);
        if ma != 0 && mb != 0 && ma & mb == 0 {
            let (a, b) = (pts[k], pts[(k + 1) % n]);
            if let Some(y) = window(pair, vis, a, b, (0.0, ma), (1.0, mb), WINDOW_DEPTH) {
                out.push(y);
                flags.push(true);
            }
        }
    }
}

/// A visible point of the curve across the chord `a`–`b` between the
/// fractions `lo` and `hi` (each with what hides it), if halving finds one.
fn window(
    pair: &Pair,
    vis: &Visible<'_>,
    a: DVec3,
    b: DVec3,
    lo: (f64, u64),
    hi: (f64, u64),
    depth: usize,
) -> Option<DVec3> {
    if depth == 0 {
        return None;
    }
    let s = 0.5 * (lo.0 + hi.0);
    let y = pair.on_chord(a, b, s)?;
    let m = vis.mask(pair.map(y));
    if m == 0 {
        return Some(y);
    }
    if lo.1 & m == 0
        && let Some(y) = window(pair, vis, a, b, lo, (s, m), depth - 1)
    {
        return Some(y);
    }
    if m & hi.1 == 0 {
        return window(pair, vis, a, b, (s, m), hi, depth - 1);
    }
    None
}

/// What can make a crease point hidden, as a function of the map-space
/// point whose sign change is the visibility change.
#[derive(Debug, Clone, Copy)]
enum Cause {
    /// The surface of this ellipsoid of the pair turned away from the eye:
    /// `(M(q − c))_z′`, positive hidden.
    Turned(usize),
    /// Inside this third ellipsoid: `1 − (q − c)ᵀM(q − c)`, positive hidden.
    Inside(usize),
    /// Behind this third ellipsoid's outline (outside it): the eye ray's
    /// discriminant `B² − A·C`, positive hidden.
    Behind(usize),
}

impl Cause {
    fn value(self, occ: &[Occluder], q: DVec3) -> f64 {
        match self {
            Cause::Turned(i) => {
                let o = &occ[i];
                (o.m * (q - o.centre)).z
            }
            Cause::Inside(k) => {
                let o = &occ[k];
                let d = q - o.centre;
                1.0 - d.dot(o.m * d)
            }
            Cause::Behind(k) => occ[k].ray(q).discriminant(),
        }
    }
}

impl Cause {
    /// Whether crossing this test's zero at `q` changes visibility: always,
    /// but for an outline crossed in front of its ellipsoid (the eye ray
    /// there grazes it beyond q, `m₃₃d_z + b ≤ 0`).
    fn changes_visibility(self, occ: &[Occluder], q: DVec3) -> bool {
        match self {
            Cause::Behind(k) => occ[k].ray(q).in_front(),
            Cause::Turned(_) | Cause::Inside(_) => true,
        }
    }

    /// The gradient of [`Cause::value`] in map space.
    fn gradient(self, occ: &[Occluder], q: DVec3) -> DVec3 {
        match self {
            Cause::Turned(i) => occ[i].m.col(2),
            Cause::Inside(k) => {
                let o = &occ[k];
                o.m * (q - o.centre) * -2.0
            }
            Cause::Behind(k) => {
                let m = &occ[k].m;
                let (m11, m12, m13) = (m.col(0).x, m.col(1).x, m.col(2).x);
                let (m22, m23, m33) = (m.col(1).y, m.col(2).y, m.col(2).z);
                let Ray { d, b, .. } = occ[k].ray(q);
                DVec3::new(
                    2.0 * (b * m13 - m33 * (m11 * d.x + m12 * d.y)),
                    2.0 * (b * m23 - m33 * (m12 * d.x + m22 * d.y)),
                    0.0,
                )
            }
        }
    }
}

/// The point where visibility changes on the curve between the traced
/// points `from` (hidden) and `to` (visible): for each thing hiding
/// `from` whose test changes sign along the chord, the root of that test
/// along the curve (regula falsi, Illinois variant, each trial point
/// projected onto the curve), the one nearest `to` kept; bisection on the
/// whole test should none change sign.
fn cut(pair: &Pair, vis: &Visible<'_>, from: DVec3, to: DVec3, causes: &mut Vec<Cause>) -> DVec3 {
    // The chord sampled from its visible end back to the first hidden
    // sample (so a change nearer `to` than another is not passed over):
    // first along the straight chord (within its bow of the curve), the
    // bracket found there checked on the curve; sampled on the curve
    // should the check fail.
    let ((s0, y0), (s1, y1)) = bracket_on_chord(pair, vis, from, to)
        .unwrap_or_else(|| bracket_on_curve(pair, vis, from, to));
    let (qh, qv) = (pair.map(y0), pair.map(y1));
    causes.clear();
    for i in [vis.a, vis.b] {
        let c = Cause::Turned(i);
        if c.value(vis.occ, qh) > 0.0 {
            causes.push(c);
        }
    }
    for &k in vis.others {
        if vis.occ[k].hides(qh) {
            let inside = Cause::Inside(k);
            if inside.value(vis.occ, qh) > 0.0 {
                causes.push(inside);
                // Inside, and within the outline: the curve may come out
                // of k behind it, then come out from behind its outline.
                if Cause::Behind(k).value(vis.occ, qh) > 0.0 {
                    causes.push(Cause::Behind(k));
                }
            } else {
                causes.push(Cause::Behind(k));
            }
        }
    }
    let mut best: Option<(f64, DVec3)> = None;
    for &c in causes.iter() {
        let (g0, g1) = (c.value(vis.occ, qh), c.value(vis.occ, qv));
        if !(g0 > 0.0 && g1 <= 0.0) {
            continue;
        }
        if let Some((s, y)) = falsi(pair, vis.occ, c, (from, to), (s0, g0), (s1, g1, y1))
            && best.is_none_or(|b| s > b.0)
            && c.changes_visibility(vis.occ, pair.map(y))
        {
            best = Some((s, y));
        }
    }
    best.map_or_else(|| bisect(pair, vis, from, to), |b| b.1)
}

/// The change of visibility nearest `to` across the chord `from` (hidden)
/// – `to` (visible), bracketed by the straight chord's samples: the
/// fractions and curve points either side, when the curve's points there
/// are hidden and visible as the chord's are.
type Bracket = ((f64, DVec3), (f64, DVec3));

fn bracket_on_chord(pair: &Pair, vis: &Visible<'_>, from: DVec3, to: DVec3) -> Option<Bracket> {
    let d = to - from;
    let n = CUT_SAMPLES as f64;
    let i = (1..CUT_SAMPLES)
        .rev()
        .find(|&i| !vis.at(pair.map(from + d * (i as f64 / n))))
        .unwrap_or(0);
    let lo = if i == 0 {
        (0.0, from)
    } else {
        let s = i as f64 / n;
        let y = pair.on_chord(from, to, s)?;
        if vis.at(pair.map(y)) {
            return None;
        }
        (s, y)
    };
    let hi = if i + 1 == CUT_SAMPLES {
        (1.0, to)
    } else {
        let s = (i + 1) as f64 / n;
        let y = pair.on_chord(from, to, s)?;
        if !vis.at(pair.map(y)) {
            return None;
        }
        (s, y)
    };
    Some((lo, hi))
}

/// The same bracket from the curve's own samples, from `to` back.
fn bracket_on_curve(pair: &Pair, vis: &Visible<'_>, from: DVec3, to: DVec3) -> Bracket {
    let (mut lo, mut hi) = ((0.0, from), (1.0, to));
    for i in (1..CUT_SAMPLES).rev() {
        let s = i as f64 / CUT_SAMPLES as f64;
        let Some(y) = pair.on_chord(from, to, s) else {
            break;
        };
        if vis.at(pair.map(y)) {
            hi = (s, y);
        } else {
            lo = (s, y);
            break;
        }
    }
    (lo, hi)
}

/// Samples of a chord [`cut`] looks at before refining.
const CUT_SAMPLES: usize = 8;

/// The root of cause `c` along the curve across the chord `from`–`to`,
/// bracketed by the fractions `s0` (value `g0 > 0`) and `s1` (value
/// `g1 ≤ 0`, point `y1`): (fraction, point), the point on the visible side.
/// Newton along the curve (its point across the chord at s moves along
/// the tangent t at `|d|²/(t·d)` per unit of s, d the chord), kept inside
/// the bracket by regula falsi.
fn falsi(
    pair: &Pair,
    occ: &[Occluder],
    c: Cause,
    (from, to): (DVec3, DVec3),
    (mut s0, mut g0): (f64, f64),
    (mut s1, mut g1, mut y1): (f64, f64, DVec3),
) -> Option<(f64, DVec3)> {
    if g1 == 0.0 {
        return Some((s1, y1));
    }
    let d = to - from;
    let mut s = (s0 * g1 - s1 * g0) / (g1 - g0);
    for _ in 0..BISECT {
        if !(s > s0 && s < s1) {
            s = 0.5 * (s0 + s1);
            if !(s > s0 && s < s1) {
                break;
            }
        }
        let y = pair.on_chord(from, to, s)?;
        let q = pair.map(y);
        let g = c.value(occ, q);
        if g <= 0.0 {
            (s1, g1, y1) = (s, g, y);
            if g == 0.0 {
                break;
            }
        } else {
            (s0, g0) = (s, g);
        }
        if s1 - s0 < 1e-14 {
            break;
        }
        let newton = pair.tangent(y).and_then(|t| {
            let slope = c.gradient(occ, q).dot(pair.to_map * t) * d.length_squared() / t.dot(d);
            let n = s - g / slope;
            n.is_finite().then_some(n)
        });
        s = match newton {
            // At the root to rounding: done on the visible side, else
            // stepped just across it.
            Some(n) if (n - s).abs() < 1e-13 => {
                if g <= 0.0 {
                    break;
                }
                s + 3.0 * (n - s)
            }
            Some(n) => n,
            None => (s0 * g1 - s1 * g0) / (g1 - g0),
        };
    }
    Some((s1, y1))
}

/// The visibility change across the chord `from` (hidden) – `to`
/// (visible) by bisection on the whole test.
fn bisect(pair: &Pair, vis: &Visible<'_>, from: DVec3, to: DVec3) -> DVec3 {
    let (mut lo, mut hi) = (0.0, 1.0); // lo: not visible, hi: visible
    let mut best = to;
    for _ in 0..BISECT {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        match pair.on_chord(from, to, mid) {
            Some(y) => {
                if vis.at(pair.map(y)) {
                    hi = mid;
                    best = y;
                } else {
                    lo = mid;
                }
            }
            None => break,
        }
    }
    best
}
