//! The exact engine with creases (the default) against `--no-creases` in
//! the same run: a frame of each bundled figure deck (the human's walk and
//! the dog's trot) at the CLI's default tolerance scale, the bench figure,
//! and a 1000-ellipsoid crowd of figures whose neighbours interpenetrate at
//! every joint.
//!
//! Before the criterion groups, each scene is timed in alternating blocks
//! (with, without, with, …) and the median ratio of the rounds is printed,
//! so both see the same machine load.
//!
//! `cargo bench --bench creases -- --warm-up-time 1 --measurement-time 3`.

use std::hint::black_box;
use std::time::{Duration, Instant};

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use ovoid::hidden::{EngineOptions, Method, Sampling, render};
use ovoid::script::Frame;

mod scenes;
use scenes::{crowd, figure};

/// The exact engine at a tolerance (picture units), creases on or off.
fn opts(tol: f64, creases: bool) -> EngineOptions {
    EngineOptions {
        method: Method::Exact,
        sampling: Sampling::Tolerance(tol),
        pretest: true,
        creases,
    }
}

/// Frame `index` of a bundled deck.
fn deck_frame(name: &str, index: usize) -> Frame {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(name);
    let deck = ovoid::deck::parse_file(&path).expect("bundled deck parses");
    ovoid::script::frames(&deck)
        .expect("deck runs")
        .nth(index - 1)
        .expect("frame exists")
        .expect("frame poses")
}

/// The scenes, each with a tolerance of about 1/4000 of its size (0.05 mm
/// on an A4 page, the CLI's default).
fn scenes() -> Vec<(&'static str, Frame, f64)> {
    let size = |f: &Frame| {
        let r = render(f, &opts(1.0, false)).expect("draws");
        let (mut lo, mut hi) = (
            glam::DVec2::splat(f64::INFINITY),
            glam::DVec2::splat(f64::NEG_INFINITY),
        );
        for p in r.drawing.runs.iter().flat_map(|r| r.line.points.iter()) {
            lo = lo.min(*p);
            hi = hi.max(*p);
        }
        (hi - lo).max_element()
    };
    let mut out = Vec::new();
    for (name, f) in [
        ("walk", deck_frame("decks/walk.deck", 13)),
        ("dog_trot", deck_frame("decks/dog_trot.deck", 5)),
        ("figure", figure()),
        ("crowd", crowd(1000)),
    ] {
        let tol = size(&f) / 4000.0;
        out.push((name, f, tol));
    }
    out
}

/// The median over rounds of (time with creases) / (time without), each
/// round a block of each, blocks about 20 ms long.
fn ratio(f: &Frame, tol: f64, rounds: usize) -> (f64, f64, f64) {
    let (with, without) = (opts(tol, true), opts(tol, false));
    let time = |o: &EngineOptions, k: usize| {
        let t = Instant::now();
        for _ in 0..k {
            black_box(render(black_box(f), o).expect("draws"));
        }
        t.elapsed().as_secs_f64() / k as f64
    };
    let one = time(&with, 1).max(1e-6);
    let k = ((0.02 / one).ceil() as usize).clamp(1, 10_000);
    let mut rs: Vec<(f64, f64, f64)> = (0..rounds)
        .map(|_| {
            let a = time(&with, k);
            let b = time(&without, k);
            (a / b, a, b)
        })
        .collect();
    rs.sort_by(|x, y| x.0.total_cmp(&y.0));
    rs[rs.len() / 2]
}

fn creases(c: &mut Criterion) {
    let scenes = scenes();
    for (name, f, tol) in &scenes {
        let r = render(f, &opts(*tol, true)).expect("draws");
        let (q, a, b) = ratio(f, *tol, 9);
        eprintln!(
            "{name}/{}: {} crease runs ({} points) from {} loops of {} pairs; with creases {:.3} ms, without {:.3} ms: ratio {q:.2}",
            f.ellipsoids.len(),
            r.stats.creases,
            r.stats.crease_points,
            r.stats.crease_loops,
            r.stats.crease_pairs,
            a * 1e3,
            b * 1e3
        );
    }
    let mut group = c.benchmark_group("creases");
    group.sample_size(20);
    group.warm_up_time(Duration::from_millis(500));
    group.measurement_time(Duration::from_secs(2));
    for (name, f, tol) in &scenes {
        for (label, on) in [("with", true), ("without", false)] {
            group.bench_with_input(BenchmarkId::new(label, name), f, |b, f| {
                b.iter(|| render(black_box(f), &opts(*tol, on)).expect("draws"))
            });
        }
    }
    group.finish();
}

criterion_group!(benches, creases);
criterion_main!(benches);
