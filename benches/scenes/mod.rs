//! The generated scenes the engine benchmarks share: a human-like figure,
//! crowds of such figures, random clouds and the reference notes' scene of
//! fogleman/ln.

#![allow(dead_code)]

use std::sync::Arc;

use glam::{DMat3, DVec3};
use ovoid::deck::Span;
use ovoid::figure::Ellipsoid;
use ovoid::hidden::{EngineOptions, Method, Sampling};
use ovoid::script::Frame;

/// Points per outline.
pub const P: usize = 64;

/// The report's elementary rotations about x, y, z (printed rows).
pub fn rot(axis: usize, phi: f64) -> DMat3 {
    let (s, c) = phi.sin_cos();
    let rows = match axis {
        0 => [[1.0, 0.0, 0.0], [0.0, c, s], [0.0, -s, c]],
        1 => [[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]],
        _ => [[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]],
    };
    DMat3::from_cols_array_2d(&rows).transpose()
}

pub fn ell(name: &str, centre: DVec3, axes: DVec3, rotation: DMat3) -> Ellipsoid {
    Ellipsoid {
        name: name.to_string(),
        centre,
        axes,
        rotation,
    }
}

pub fn frame(view: DVec3, ellipsoids: Vec<Ellipsoid>) -> Frame {
    Frame {
        index: 1,
        card: Span {
            file: Arc::from("bench.deck"),
            line: 1,
            col: 1,
        },
        view,
        ellipsoids,
        colours: Vec::new(),
    }
}

/// A standing figure of 20 ellipsoids (centimetres), turned 30° about y,
/// 5 m in front of the eye: head, neck, chest, waist, pelvis, and per side
/// upper arm, forearm, hand, thigh, shin, foot, plus two eyes and a nose.
pub fn figure() -> Frame {
    let turn = rot(1, 0.5);
    let at = DVec3::new(0.0, 0.0, 500.0);
    let mut parts = vec![
        (
            "head",
            DVec3::new(0.0, 165.0, 0.0),
            DVec3::new(9.0, 12.0, 10.0),
            DMat3::IDENTITY,
        ),
        (
            "neck",
            DVec3::new(0.0, 150.0, 0.0),
            DVec3::new(5.0, 6.0, 5.0),
            DMat3::IDENTITY,
        ),
        (
            "chest",
            DVec3::new(0.0, 128.0, 0.0),
            DVec3::new(18.0, 18.0, 11.0),
            DMat3::IDENTITY,
        ),
        (
            "waist",
            DVec3::new(0.0, 108.0, 0.0),
            DVec3::new(14.0, 10.0, 10.0),
            DMat3::IDENTITY,
        ),
        (
            "pelvis",
            DVec3::new(0.0, 94.0, 0.0),
            DVec3::new(17.0, 10.0, 11.0),
            DMat3::IDENTITY,
        ),
        (
            "nose",
            DVec3::new(0.0, 164.0, -10.0),
            DVec3::new(1.5, 3.0, 2.0),
            DMat3::IDENTITY,
        ),
    ];
    for side in [-1.0f64, 1.0] {
        let s = |x: f64| x * side;
        parts.extend([
            (
                "eye",
                DVec3::new(s(3.5), 168.0, -8.5),
                DVec3::splat(1.5),
                DMat3::IDENTITY,
            ),
            (
                "upper arm",
                DVec3::new(s(22.0), 126.0, 0.0),
                DVec3::new(5.0, 15.0, 5.0),
                rot(2, s(0.15)),
            ),
            (
                "forearm",
                DVec3::new(s(26.0), 98.0, -4.0),
                DVec3::new(4.0, 13.0, 4.0),
                rot(0, 0.3),
            ),
            (
                "hand",
                DVec3::new(s(27.0), 80.0, -9.0),
                DVec3::new(2.0, 7.0, 4.0),
                rot(0, 0.3),
            ),
            (
                "thigh",
                DVec3::new(s(9.0), 68.0, 0.0),
                DVec3::new(7.5, 22.0, 7.5),
                DMat3::IDENTITY,
            ),
            (
                "shin",
                DVec3::new(s(9.0), 26.0, 2.0),
                DVec3::new(5.5, 21.0, 5.5),
                DMat3::IDENTITY,
            ),
            (
                "foot",
                DVec3::new(s(9.0), 3.0, -6.0),
                DVec3::new(4.5, 3.0, 12.0),
                DMat3::IDENTITY,
            ),
        ]);
    }
    let es = parts
        .into_iter()
        .map(|(name, c, axes, r)| ell(name, at + turn.transpose() * c, axes, r * turn))
        .collect();
    frame(DVec3::new(0.0, 90.0, 100.0), es)
}

/// A tiny deterministic generator (64-bit LCG), so the scenes are the same
/// on every run without another dependency.
pub struct Lcg(u64);

impl Lcg {
    pub fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }

    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
}

/// n random ellipsoids (semi-axes 2–18) in front of the eye, spread over a
/// square whose side is chosen so their outlines cover it about 3 times.
pub fn cloud(n: usize) -> Frame {
    let mut g = Lcg(0x5eed_0000 + n as u64);
    let mean_area = std::f64::consts::PI * 10.0 * 10.0;
    let half = (n as f64 * mean_area / 12.0).sqrt();
    let es = (0..n)
        .map(|k| {
            let centre = DVec3::new(
                g.range(-half, half),
                g.range(-half, half),
                g.range(400.0, 1200.0),
            );
            let axes = DVec3::new(g.range(2.0, 18.0), g.range(2.0, 18.0), g.range(2.0, 18.0));
            let r =
                rot(0, g.range(0.0, 6.3)) * rot(1, g.range(0.0, 6.3)) * rot(2, g.range(0.0, 6.3));
            ell(&format!("e{k}"), centre, axes, r)
        })
        .collect();
    frame(DVec3::new(0.0, 0.0, 400.0), es)
}

/// About n ellipsoids as n/20 figures standing in tiered rows, like a
/// stand seen from the front: each row a little higher and further back,
/// each figure turned at random about y.
pub fn crowd(n: usize) -> Frame {
    let one = figure();
    let per = one.ellipsoids.len();
    let figures = n.div_ceil(per);
    let cols = ((figures as f64 * 2.0).sqrt().ceil() as usize).max(1);
    let rows = figures.div_ceil(cols);
    let mut g = Lcg(0xc0ffee + n as u64);
    let width = cols as f64 * 70.0;
    let depth = 400.0 + width.max(rows as f64 * 170.0);
    let mut es = Vec::with_capacity(figures * per);
    for k in 0..figures {
        let (row, col) = (k / cols, k % cols);
        let turn = rot(1, g.range(-1.5, 1.5));
        let at = DVec3::new(
            col as f64 * 70.0 - 0.5 * width + g.range(-10.0, 10.0),
            row as f64 * 150.0,
            depth + row as f64 * 40.0 + g.range(-10.0, 10.0),
        );
        // The figure frame stands at z = 500 with its feet at y = 0.
        for e in &one.ellipsoids {
            let local = e.centre - DVec3::new(0.0, 0.0, 500.0);
            let mut e = e.clone();
            e.centre = at + turn.transpose() * local;
            e.rotation *= turn;
            es.push(e);
        }
    }
    es.truncate(n);
    let mid_y = rows as f64 * 75.0 + 90.0;
    frame(DVec3::new(0.0, mid_y, 400.0), es)
}

/// The reference notes' fogleman/ln scene: 1000 spheres, centres uniform
/// in [−3, 3]³, radii uniform in [0.15, 0.45], seen from (8, 8, 8) towards
/// the origin, fovy 50° on a 1920 × 1200 picture scaled to 297 mm wide
/// (so picture units are mm).
pub fn ln_scene(n: usize) -> Frame {
    let mut g = Lcg(1);
    let eye = DVec3::splat(8.0);
    let forward = (-eye).normalize();
    let right = forward.cross(DVec3::Z).normalize();
    let up = right.cross(forward);
    let focal_px = 600.0 / (25.0f64.to_radians()).tan();
    let dz = focal_px * 297.0 / 1920.0;
    let es = (0..n)
        .map(|k| {
            let w = DVec3::new(g.range(-3.0, 3.0), g.range(-3.0, 3.0), g.range(-3.0, 3.0)) - eye;
            let r = g.range(0.15, 0.45);
            ell(
                &format!("s{k}"),
                DVec3::new(w.dot(right), w.dot(up), w.dot(forward)),
                DVec3::splat(r),
                DMat3::IDENTITY,
            )
        })
        .collect();
    frame(DVec3::new(0.0, 0.0, dz), es)
}

/// p = [`P`] points per outline, the method and pretest given.
pub fn options(method: Method, pretest: bool) -> EngineOptions {
    EngineOptions {
        method,
        sampling: Sampling::Points(P),
        pretest,
        creases: false,
    }
}
