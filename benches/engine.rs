//! The 1974 engine on a human-like figure and on clouds of 100, 1000 and
//! 5000 random ellipsoids, each with the report's bounding-circle pretest
//! and with the brute force (every point against every other ellipsoid) as
//! the in-run baseline. p = 64 points per outline throughout.

use std::hint::black_box;
use std::sync::Arc;
use std::time::Duration;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use glam::{DMat3, DVec3};
use ovoid::deck::Span;
use ovoid::figure::Ellipsoid;
use ovoid::hidden::{EngineOptions, Sampling, render};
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

fn options(pretest: bool) -> EngineOptions {
    EngineOptions {
        sampling: Sampling::Points(P),
        pretest,
        ..EngineOptions::default()
    }
}

fn bench_scene(c: &mut Criterion, name: &str, f: &Frame, samples: usize) {
    for pretest in [true, false] {
        let r = render(f, &options(pretest)).expect("bench scene draws");
        eprintln!(
            "{name} pretest={pretest}: {} ellipsoids, {} points, {} tests, {} hidden, {} runs",
            f.ellipsoids.len(),
            r.stats.points,
            r.stats.tests,
            r.stats.hidden_points,
            r.stats.runs
        );
    }
    let mut group = c.benchmark_group(name);
    group.sample_size(samples);
    group.warm_up_time(Duration::from_millis(500));
    group.measurement_time(Duration::from_secs(3));
    for (label, pretest) in [("pretest", true), ("brute", false)] {
        group.bench_with_input(BenchmarkId::new(label, f.ellipsoids.len()), f, |b, f| {
            b.iter(|| render(black_box(f), &options(pretest)).expect("draws"))
        });
    }
    group.finish();
}

fn engine(c: &mut Criterion) {
    bench_scene(c, "figure", &figure(), 30);
    bench_scene(c, "cloud", &cloud(100), 20);
    bench_scene(c, "cloud", &cloud(1000), 10);
    // 5000 brute force takes seconds per frame: criterion's minimum of 10 samples.
    bench_scene(c, "cloud", &cloud(5000), 10);
}

criterion_group!(benches, engine);
criterion_main!(benches);
