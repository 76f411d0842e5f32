//! The hidden-line engines on a human-like figure, on crowds of such
//! figures and on random clouds of 100 to 50 000 ellipsoids, and on the
//! reference notes' 1000-sphere scene of fogleman/ln.
//!
//! * `exact`: the exact engine (projective map, certified transitions,
//!   grid broadphase).
//! * `pretest`: the report's 1974 method with its bounding-circle pretest
//!   (pairs found through the grid).
//! * `brute`: the report's brute force (every point against every other
//!   ellipsoid), the in-run baseline; run only up to 1000 ellipsoids (at
//!   10 000 it would make 6.4·10⁹ tests, minutes per frame).
//! * `exact_par`: the same, the outlines of the frame shared over rayon's
//!   threads (2 cores here).
//! * `outlines`: the bare cost of generating the outlines (map + Cohen
//!   polygon), no hidden-line work.
//!
//! p = 64 points per outline unless said otherwise. Keep runs short:
//! `cargo bench --bench engine -- --warm-up-time 1 --measurement-time 3`.

use std::hint::black_box;
use std::sync::Arc;
use std::time::Duration;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use glam::{DMat3, DVec3};
use ovoid::deck::Span;
use ovoid::figure::Ellipsoid;
use ovoid::hidden::{EngineOptions, Method, Sampling, exact, render};
use ovoid::script::Frame;

const P: usize = 64;

/// The report's elementary rotations about x, y, z (printed rows).
fn rot(axis: usize, phi: f64) -> DMat3 {
    let (s, c) = phi.sin_cos();
    let rows = match axis {
        0 => [[1.0, 0.0, 0.0], [0.0, c, s], [0.0, -s, c]],
        1 => [[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]],
        _ => [[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]],
    };
    DMat3::from_cols_array_2d(&rows).transpose()
}

fn ell(name: &str, centre: DVec3, axes: DVec3, rotation: DMat3) -> Ellipsoid {
    Ellipsoid {
        name: name.to_string(),
        centre,
        axes,
        rotation,
    }
}

fn frame(view: DVec3, ellipsoids: Vec<Ellipsoid>) -> Frame {
    Frame {
        index: 1,
        card: Span {
            file: Arc::from("bench.deck"),
            line: 1,
            col: 1,
        },
        view,
        ellipsoids,
    }
}

/// A standing figure of 20 ellipsoids (centimetres), turned 30° about y,
/// 5 m in front of the eye: head, neck, chest, waist, pelvis, and per side
/// upper arm, forearm, hand, thigh, shin, foot, plus two eyes and a nose.
fn figure() -> Frame {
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
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }

    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
}

/// n random ellipsoids (semi-axes 2–18) in front of the eye, spread over a
/// square whose side is chosen so their outlines cover it about 3 times.
fn cloud(n: usize) -> Frame {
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
fn crowd(n: usize) -> Frame {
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
fn ln_scene(n: usize) -> Frame {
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

fn options(method: Method, pretest: bool) -> EngineOptions {
    EngineOptions {
        method,
        sampling: Sampling::Points(P),
        pretest,
    }
}

const EXACT: (&str, Method, bool) = ("exact", Method::Exact, true);
const PRETEST: (&str, Method, bool) = ("pretest", Method::Report1974, true);
const BRUTE: (&str, Method, bool) = ("brute", Method::Report1974, false);

fn bench_scene(c: &mut Criterion, name: &str, f: &Frame, samples: usize, with_brute: bool) {
    let n = f.ellipsoids.len();
    let mut runs = vec![EXACT, PRETEST];
    if with_brute {
        runs.push(BRUTE);
    }
    for &(label, method, pretest) in &runs {
        let r = render(f, &options(method, pretest)).expect("bench scene draws");
        eprintln!(
            "{name}/{n} {label}: {} points, {} pairs, {} tests, {} evaluations, {} hidden, {} runs",
            r.stats.points,
            r.stats.pairs,
            r.stats.tests,
            r.stats.evaluations,
            r.stats.hidden_points,
            r.stats.runs
        );
    }
    let mut group = c.benchmark_group(name);
    group.sample_size(samples);
    group.warm_up_time(Duration::from_millis(500));
    group.measurement_time(Duration::from_secs(3));
    for &(label, method, pretest) in &runs {
        group.bench_with_input(BenchmarkId::new(label, n), f, |b, f| {
            b.iter(|| render(black_box(f), &options(method, pretest)).expect("draws"))
        });
    }
    group.bench_with_input(BenchmarkId::new("exact_par", n), f, |b, f| {
        b.iter(|| {
            exact::render_with(black_box(f), &options(Method::Exact, true), true).expect("draws")
        })
    });
    group.bench_with_input(BenchmarkId::new("outlines", n), f, |b, f| {
        b.iter(|| exact::outlines(black_box(f), &options(Method::Exact, true)).expect("draws"))
    });
    group.finish();
}

fn engine(c: &mut Criterion) {
    bench_scene(c, "figure", &figure(), 30, true);
    for n in [100, 1000, 10_000, 50_000] {
        let samples = if n >= 10_000 { 10 } else { 20 };
        bench_scene(c, "cloud", &cloud(n), samples, n <= 1000);
        bench_scene(c, "crowd", &crowd(n), samples, n <= 1000);
    }
    // The ln scene, drawn to 0.01 mm (chord tolerance; transitions exact).
    let ln = ln_scene(1000);
    let opts = EngineOptions {
        method: Method::Exact,
        sampling: Sampling::Tolerance(0.01),
        pretest: true,
    };
    let r = render(&ln, &opts).expect("ln scene draws");
    eprintln!(
        "ln/1000 exact 0.01 mm: {} points, {} pairs, {} tests, {} runs",
        r.stats.points, r.stats.pairs, r.stats.tests, r.stats.runs
    );
    let mut group = c.benchmark_group("ln");
    group.sample_size(20);
    group.warm_up_time(Duration::from_millis(500));
    group.measurement_time(Duration::from_secs(3));
    group.bench_function("exact_0.01mm/1000", |b| {
        b.iter(|| render(black_box(&ln), &opts).expect("draws"))
    });
    group.bench_function("exact_par_0.01mm/1000", |b| {
        b.iter(|| exact::render_with(black_box(&ln), &opts, true).expect("draws"))
    });
    group.finish();
}

criterion_group!(benches, engine);
criterion_main!(benches);
