//! Optimizer benchmarks on random segment sets (see `common`): greedy order
//! alone (the in-run baseline), greedy + improvement, and joining.
//!
//! `cargo bench --bench optimize -- --warm-up-time 1 --measurement-time 3`
//! (or `--quick`). The 1M-segment figure is a one-shot measurement: run
//! `cargo run --release --example optimize_table -- --million`.

mod common;

use std::hint::black_box;

use criterion::{BatchSize, BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use ovoid::optimize::{Improve, OptimizeOptions, optimize};

fn order_only(improve: Improve) -> OptimizeOptions {
    OptimizeOptions {
        join_tolerance: None,
        simplify_tolerance: None,
        improve,
        ..OptimizeOptions::default()
    }
}

fn bench_order(c: &mut Criterion) {
    for (name, clustered) in [("uniform", false), ("clustered", true)] {
        let mut g = c.benchmark_group(format!("order/{name}"));
        g.sample_size(10);
        for n in [1_000usize, 10_000, 100_000] {
            let lines = common::segments(n, 42, clustered);
            g.throughput(Throughput::Elements(n as u64));
            let greedy = order_only(Improve::None);
            g.bench_with_input(BenchmarkId::new("greedy", n), &lines, |b, lines| {
                b.iter_batched(
                    || lines.clone(),
                    |ls| black_box(optimize(ls, &greedy)),
                    BatchSize::LargeInput,
                )
            });
            let improved = order_only(Improve::Passes(1000));
            g.bench_with_input(BenchmarkId::new("greedy+improve", n), &lines, |b, lines| {
                b.iter_batched(
                    || lines.clone(),
                    |ls| black_box(optimize(ls, &improved)),
                    BatchSize::LargeInput,
                )
            });
        }
        g.finish();
    }
}

fn bench_join(c: &mut Criterion) {
    // Segments cut into two touching halves: joining must find every pair.
    let mut g = c.benchmark_group("join");
    g.sample_size(10);
    for n in [10_000usize, 100_000] {
        let halves: Vec<_> = common::segments(n, 7, false)
            .into_iter()
            .flat_map(|l| {
                let (a, b) = (l.points[0], l.points[1]);
                let m = (a + b) * 0.5;
                [
                    ovoid::geom::Polyline::open(vec![m, b]),
                    ovoid::geom::Polyline::open(vec![a, m]),
                ]
            })
            .collect();
        g.throughput(Throughput::Elements(halves.len() as u64));
        g.bench_with_input(BenchmarkId::new("join", n), &halves, |b, ls| {
            b.iter_batched(
                || ls.clone(),
                |ls| black_box(ovoid::optimize::join::join(ls, 0.05)),
                BatchSize::LargeInput,
            )
        });
    }
    g.finish();
}

criterion_group!(benches, bench_order, bench_join);
criterion_main!(benches);
