//! An independent visibility oracle for the hidden-line engines, written
//! without any of the engine's code: outlines from the contour generator
//! (ellipsoid ∩ polar plane of the eye), visibility by casting the segment
//! from each outline point to the eye against every other ellipsoid.
#![allow(dead_code)]

use std::collections::HashMap;

use glam::{DMat3, DVec2, DVec3};
use ovoid::figure::Ellipsoid;
use ovoid::hidden::Drawing;
use ovoid::script::Frame;

/// One ellipsoid in eye coordinates (eye at the origin, looking along +z).
pub struct Posed {
    /// Centre, eye coordinates.
    pub c: DVec3,
    /// `(x − c)ᵀ M (x − c) = 1`.
    pub m: DMat3,
    /// `L⁻¹` with `M = LᵀL`: `x = c + L⁻¹ y` for `|y| = 1`.
    pub l_inv: DMat3,
}

impl Posed {
    /// The ellipsoid `e` seen from the eye (d_x, d_y, 0).
    pub fn new(e: &Ellipsoid, view: DVec3) -> Self {
        let c = e.centre - DVec3::new(view.x, view.y, 0.0);
        // rotation R takes world to body; surface x = c + Rᵀ diag(v) s.
        let l_inv = e.rotation.transpose() * DMat3::from_diagonal(e.axes);
        let v = DMat3::from_diagonal(e.axes.map(|a| 1.0 / (a * a)));
        let m = e.rotation.transpose() * v * e.rotation;
        Self { c, m, l_inv }
    }

    /// `(x − c)ᵀM(x − c) − 1`.
    pub fn value(&self, x: DVec3) -> f64 {
        let d = x - self.c;
        d.dot(self.m * d) - 1.0
    }

    /// The contour generator seen from the origin, `n` points: in the body
    /// frame where the ellipsoid is the unit sphere and the eye is at `e`,
    /// the circle `y·e = 1`, `|y| = 1` (centre e/|e|², radius √(1 − 1/|e|²)).
    pub fn contour(&self, n: usize) -> Vec<DVec3> {
        let l = self.l_inv.inverse();
        let e = l * (-self.c);
        let e2 = e.length_squared();
        let centre = e / e2;
        let rho = (1.0 - 1.0 / e2).sqrt();
        let axis = e.normalize();
        let a = axis.any_orthonormal_vector();
        let b = axis.cross(a);
        (0..n)
            .map(|k| {
                let th = std::f64::consts::TAU * k as f64 / n as f64;
                self.c + self.l_inv * (centre + (a * th.cos() + b * th.sin()) * rho)
            })
            .collect()
    }

    /// Whether this ellipsoid hides the point `x` from the eye: `x` is
    /// inside, or the segment from `x` to the eye enters the ellipsoid.
    pub fn hides(&self, x: DVec3) -> bool {
        let q = x - self.c;
        let dir = -x;
        let a = dir.dot(self.m * dir);
        let b = q.dot(self.m * dir);
        let c = q.dot(self.m * q) - 1.0;
        if c < 0.0 {
            return true;
        }
        let disc = b * b - a * c;
        if disc <= 0.0 {
            return false;
        }
        let t1 = (-b - disc.sqrt()) / a;
        t1 > 0.0 && t1 < 1.0
    }
}

/// A picture-plane point of an eye-coordinate point.
pub fn picture(x: DVec3, dz: f64) -> DVec2 {
    DVec2::new(x.x / x.z, x.y / x.z) * dz
}

/// Each outline densely sampled and classified.
pub struct Truth {
    /// Per ellipsoid: (picture point, visible).
    pub outlines: Vec<Vec<(DVec2, bool)>>,
    /// The largest side of the box around every outline.
    pub extent: f64,
    /// The posed ellipsoids.
    pub posed: Vec<Posed>,
    /// The picture plane's distance.
    pub dz: f64,
}

impl Truth {
    /// Whether the picture point `q`, taken as a point of ellipsoid `i`'s
    /// outline, is on that outline (to 1e-9 in the quadric's value) and
    /// visible: the eye ray through `q` touches the ellipsoid where its
    /// quadric is least, `x = λ·r`, `λ = rᵀMc / rᵀMr`.
    pub fn visible_at(&self, i: usize, q: DVec2) -> bool {
        let p = &self.posed[i];
        let ray = DVec3::new(q.x / self.dz, q.y / self.dz, 1.0);
        let x = ray * (ray.dot(p.m * p.c) / ray.dot(p.m * ray));
        p.value(x).abs() < 1e-9
            && !self
                .posed
                .iter()
                .enumerate()
                .any(|(j, o)| j != i && o.hides(x))
    }
}

/// The largest side of the box around every outline of the frame
/// (picture units).
pub fn extent(frame: &Frame) -> f64 {
    let (mut lo, mut hi) = (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY));
    for e in &frame.ellipsoids {
        for x in Posed::new(e, frame.view).contour(256) {
            let q = picture(x, frame.view.z);
            lo = lo.min(q);
            hi = hi.max(q);
        }
    }
    (hi - lo).max_element()
}

/// The oracle's answer for a frame: each outline sampled so that
/// neighbouring points are at most `spacing_of_extent` × the frame's
/// extent apart on the picture plane.
pub fn truth(frame: &Frame, spacing_of_extent: f64) -> Truth {
    let posed: Vec<Posed> = frame
        .ellipsoids
        .iter()
        .map(|e| Posed::new(e, frame.view))
        .collect();
    let dz = frame.view.z;
    let coarse: Vec<Vec<DVec2>> = posed
        .iter()
        .map(|p| p.contour(256).iter().map(|&x| picture(x, dz)).collect())
        .collect();
    let (mut lo, mut hi) = (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY));
    for q in coarse.iter().flatten() {
        lo = lo.min(*q);
        hi = hi.max(*q);
    }
    let extent = (hi - lo).max_element();
    let spacing = extent * spacing_of_extent;
    let outlines = posed
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let c = &coarse[i];
            let perimeter: f64 = (0..c.len())
                .map(|k| c[k].distance(c[(k + 1) % c.len()]))
                .sum();
            let n = ((perimeter * 1.1 / spacing).ceil() as usize).clamp(256, 400_000);
            p.contour(n)
                .into_iter()
                .map(|x| {
                    let hidden = posed.iter().enumerate().any(|(j, o)| j != i && o.hides(x));
                    (picture(x, dz), !hidden)
                })
                .collect()
        })
        .collect();
    Truth {
        outlines,
        extent,
        posed,
        dz,
    }
}

/// Points bucketed by a square cell, for "is any point within r" queries.
pub struct PointGrid {
    cell: f64,
    map: HashMap<(i64, i64), Vec<DVec2>>,
}

impl PointGrid {
    /// An empty grid with cells of side `cell`.
    pub fn new(cell: f64) -> Self {
        Self {
            cell,
            map: HashMap::new(),
        }
    }

    fn key(&self, p: DVec2) -> (i64, i64) {
        (
            (p.x / self.cell).floor() as i64,
            (p.y / self.cell).floor() as i64,
        )
    }

    /// Add a point.
    pub fn insert(&mut self, p: DVec2) {
        let k = self.key(p);
        self.map.entry(k).or_default().push(p);
    }

    /// Whether a point lies within `r ≤ cell` of `p`.
    pub fn near(&self, p: DVec2, r: f64) -> bool {
        let (kx, ky) = self.key(p);
        for dx in -1..=1 {
            for dy in -1..=1 {
                if let Some(v) = self.map.get(&(kx + dx, ky + dy))
                    && v.iter().any(|q| q.distance_squared(p) <= r * r)
                {
                    return true;
                }
            }
        }
        false
    }
}

/// The engine's ink of ellipsoid `i`'s outline, resampled every `step`.
pub fn ink(drawing: &Drawing, i: usize, step: f64) -> Vec<DVec2> {
    let mut out = Vec::new();
    for run in drawing
        .runs
        .iter()
        .filter(|r| r.ellipsoid == i && !r.is_crease())
    {
        let pts: Vec<DVec2> = run.line.stroke_points().collect();
        if pts.len() == 1 {
            out.push(pts[0]);
        }
        for w in pts.windows(2) {
            let n = ((w[0].distance(w[1]) / step).ceil() as usize).max(1);
            for k in 0..=n {
                out.push(w[0].lerp(w[1], k as f64 / n as f64));
            }
        }
    }
    out
}

/// Compare a drawing with the oracle to tolerance `tol` (picture units):
/// every visible oracle point must be within `tol` of the engine's ink of
/// its ellipsoid ("covers the visible outline"), and every point of ink
/// within `tol` of a visible oracle point of its ellipsoid, or of a vertex
/// of a run that the oracle, asked at that very point, finds on the
/// outline and visible (so slivers shorter than the oracle's spacing are
/// judged too): "nothing hidden". Returns a description of the first
/// failure.
pub fn compare(drawing: &Drawing, truth: &Truth, tol: f64) -> Result<(), String> {
    for (i, outline) in truth.outlines.iter().enumerate() {
        let mut inked = PointGrid::new(tol);
        let drawn = ink(drawing, i, tol / 4.0);
        for &q in &drawn {
            inked.insert(q);
        }
        let mut visible = PointGrid::new(tol);
        for &(q, v) in outline {
            if v {
                visible.insert(q);
            }
        }
        for run in drawing
            .runs
            .iter()
            .filter(|r| r.ellipsoid == i && !r.is_crease())
        {
            for &q in &run.line.points {
                if truth.visible_at(i, q) {
                    visible.insert(q);
                }
            }
        }
        let missing = outline
            .iter()
            .filter(|(q, v)| *v && !inked.near(*q, tol))
            .count();
        if missing > 0 {
            let first = outline
                .iter()
                .find(|(q, v)| *v && !inked.near(*q, tol))
                .map(|p| p.0);
            return Err(format!(
                "ellipsoid {i}: {missing} of {} visible oracle points not drawn (first {first:?})",
                outline.len()
            ));
        }
        let spurious: Vec<&DVec2> = drawn.iter().filter(|q| !visible.near(**q, tol)).collect();
        if !spurious.is_empty() {
            return Err(format!(
                "ellipsoid {i}: {} of {} ink points hidden or off the outline (first {:?})",
                spurious.len(),
                drawn.len(),
                spurious[0]
            ));
        }
    }
    for run in &drawing.runs {
        if !run.line.points.iter().all(|p| p.is_finite()) {
            return Err(format!("run of {} has non-finite points", run.ellipsoid));
        }
    }
    Ok(())
}
