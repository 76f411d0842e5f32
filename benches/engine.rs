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
use std::time::Duration;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use ovoid::hidden::{EngineOptions, Method, Parallelism, Sampling, exact, render};
use ovoid::script::Frame;

mod scenes;
use scenes::{cloud, crowd, figure, ln_scene, options};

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
            exact::render_with(
                black_box(f),
                &options(Method::Exact, true),
                Parallelism::Rayon,
            )
            .expect("draws")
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
        creases: false,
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
        b.iter(|| exact::render_with(black_box(&ln), &opts, Parallelism::Rayon).expect("draws"))
    });
    group.finish();
}

criterion_group!(benches, engine);
criterion_main!(benches);
