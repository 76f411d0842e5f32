//! Running a deck's actions: frames copied out versus frames stepped over.

use std::hint::black_box;
use std::sync::Arc;

use criterion::{Criterion, criterion_group, criterion_main};
use glam::DVec3;
use ovoid::deck::{Action, ActionCard, Axis, Deck, EllipsoidCard, JointCard, RotateCentre, Span};
use ovoid::script::frames;

/// A 16-ellipsoid figure (a binary tree of joints) and 1000 frames, each
/// after a bend, a rotation about an ellipsoid and a shift.
fn deck() -> Deck {
    let span = Span {
        file: Arc::from("bench.deck"),
        line: 1,
        col: 1,
    };
    let n = 16;
    let ellipsoids = (0..n)
        .map(|i| EllipsoidCard {
            name: format!("e{i}"),
            axes: DVec3::new(0.3, 1.0, 0.4),
            span: span.clone(),
        })
        .collect();
    let joints = (1..n)
        .map(|i| JointCard {
            name: format!("j{i}"),
            ellipsoids: [(i - 1) / 2, i],
            offsets: [DVec3::new(0.1, -1.0, 0.0), DVec3::new(0.0, 1.0, 0.0)],
            span: span.clone(),
        })
        .collect();
    let card = |action| ActionCard {
        action,
        span: span.clone(),
    };
    let body = vec![
        card(Action::Bend {
            joint: 2,
            ellipsoid: 1,
            angle: 5.0,
            axis: Axis::X,
        }),
        card(Action::Rotate {
            angle: 3.0,
            axis: Axis::Y,
            centre: RotateCentre::Ellipsoid(0),
        }),
        card(Action::Shift(DVec3::new(0.01, 0.0, 0.0))),
        card(Action::Draw),
    ];
    Deck {
        ellipsoids,
        joints,
        actions: vec![
            card(Action::View(DVec3::new(0.0, 2.0, 30.0))),
            card(Action::Repeat { count: 1000, body }),
        ],
    }
}

fn bench(c: &mut Criterion) {
    let d = deck();
    let mut group = c.benchmark_group("script_1000_frames");
    group.bench_function("collect_frames", |b| {
        b.iter(|| {
            let frames: Vec<_> = frames(black_box(&d)).unwrap().map(Result::unwrap).collect();
            black_box(frames.len())
        })
    });
    group.bench_function("skip_frames", |b| {
        b.iter(|| {
            let mut s = frames(black_box(&d)).unwrap();
            let mut last = 0;
            while let Some(i) = s.skip_frame() {
                last = i.unwrap();
            }
            black_box(last)
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
