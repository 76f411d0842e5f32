//! Property tests of the optimizer against independent checks: the strokes
//! drawn (as a multiset of undirected segments, or by Hausdorff distance),
//! and the pen-up travel compared with the input and with greedy alone.

use glam::DVec2;
use ovoid::geom::Polyline;
use ovoid::optimize::{Improve, OptimizeOptions, PlotStats, optimize};
use proptest::prelude::*;

use crate::util::{lcg, seg_dist};

/// An undirected segment as sortable bits.
type Seg = ([u64; 2], [u64; 2]);

fn key(p: DVec2) -> [u64; 2] {
    // +0.0 so that -0.0 and 0.0 compare equal.
    [(p.x + 0.0).to_bits(), (p.y + 0.0).to_bits()]
}

/// Every segment the pen draws, direction ignored.
fn segments(lines: &[Polyline]) -> Vec<Seg> {
    let mut out = Vec::new();
    for l in lines {
        let pts: Vec<DVec2> = l.stroke_points().collect();
        for w in pts.windows(2) {
            let (a, b) = (key(w[0]), key(w[1]));
            out.push(if a <= b { (a, b) } else { (b, a) });
        }
    }
    out.sort_unstable();
    out
}

fn seg_len(s: &Seg) -> f64 {
    let a = DVec2::new(f64::from_bits(s.0[0]), f64::from_bits(s.0[1]));
    let b = DVec2::new(f64::from_bits(s.1[0]), f64::from_bits(s.1[1]));
    a.distance(b)
}

/// Single points (dots), sorted.
fn dots(lines: &[Polyline]) -> Vec<[u64; 2]> {
    let mut d: Vec<[u64; 2]> = lines
        .iter()
        .filter(|l| l.points.len() == 1)
        .map(|l| key(l.points[0]))
        .collect();
    d.sort_unstable();
    d
}

/// Polylines on a coarse grid, so that many ends coincide exactly: open and
/// closed, some dots, some consecutive repeats.
fn grid_lines(max: usize) -> impl Strategy<Value = Vec<Polyline>> {
    let line = (
        prop::collection::vec((0i32..12, 0i32..12), 1..6),
        any::<bool>(),
    )
        .prop_map(|(pts, closed)| {
            let pts: Vec<DVec2> = pts
                .into_iter()
                .map(|(x, y)| DVec2::new(f64::from(x) * 2.5, f64::from(y) * 2.5))
                .collect();
            Polyline {
                closed: closed && pts.len() >= 3,
                points: pts,
            }
        });
    prop::collection::vec(line, 0..max)
}

/// Polylines anywhere, with ends that sometimes nearly meet.
fn float_lines(max: usize) -> impl Strategy<Value = Vec<Polyline>> {
    let line = (
        prop::collection::vec((0.0f64..50.0, 0.0f64..50.0), 2..5),
        any::<bool>(),
    )
        .prop_map(|(pts, closed)| Polyline {
            closed: closed && pts.len() >= 3,
            points: pts.into_iter().map(|(x, y)| DVec2::new(x, y)).collect(),
        });
    (
        prop::collection::vec(line, 1..max),
        prop::collection::vec((0usize..100, 0.0f64..0.04, 0.0f64..6.3), 0..10),
    )
        .prop_map(|(mut lines, nudges)| {
            // Start some lines within 0.04 mm of another line's end.
            for (k, r, a) in nudges {
                let n = lines.len();
                let (from, to) = (k % n, (k / 7 + 1) % n);
                if from == to || lines[to].closed {
                    continue;
                }
                let end = *lines[from].points.last().unwrap_or(&DVec2::ZERO);
                lines[to].points[0] = end + DVec2::new(a.cos(), a.sin()) * r;
            }
            lines
        })
}

fn opts(simplify: Option<f64>) -> OptimizeOptions {
    OptimizeOptions {
        simplify_tolerance: simplify,
        improve: Improve::Passes(20),
        ..OptimizeOptions::default()
    }
}

/// The largest distance from a point of a segment in `a` to the nearest
/// segment of `b`, sampling each segment of `a` at 33 points.
fn directed_hausdorff(a: &[Polyline], b: &[Polyline]) -> f64 {
    let segs = |ls: &[Polyline]| -> Vec<(DVec2, DVec2)> {
        ls.iter()
            .flat_map(|l| {
                let p: Vec<DVec2> = l.stroke_points().collect();
                if p.len() == 1 {
                    vec![(p[0], p[0])]
                } else {
                    p.windows(2).map(|w| (w[0], w[1])).collect()
                }
            })
            .collect()
    };
    let (sa, sb) = (segs(a), segs(b));
    let dist = |p: DVec2| {
        sb.iter()
            .map(|&s| seg_dist(p, s))
            .fold(f64::INFINITY, f64::min)
    };
    let mut worst: f64 = 0.0;
    for &(u, v) in &sa {
        for i in 0..=32 {
            worst = worst.max(dist(u.lerp(v, f64::from(i) / 32.0)));
        }
    }
    worst
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 96, failure_persistence: None, ..ProptestConfig::default() })]

    /// Simplify off, ends meeting exactly: the same segments, exactly.
    #[test]
    fn same_segments_exactly(lines in grid_lines(40), passes in 0u32..4) {
        let o = optimize(lines.clone(), &OptimizeOptions { improve: Improve::Passes(passes), ..opts(None) });
        prop_assert_eq!(segments(&o.lines), segments(&lines));
        prop_assert_eq!(dots(&o.lines), dots(&lines));
    }

    /// Simplify off, ends nearly meeting: every input segment is drawn
    /// exactly, and anything else is a join gap no longer than the tolerance.
    #[test]
    fn near_joins_add_only_short_gaps(lines in float_lines(30)) {
        let o = optimize(lines.clone(), &opts(None));
        let want = segments(&lines);
        let got = segments(&o.lines);
        let mut extra = Vec::new();
        let mut i = 0;
        for s in &got {
            while i < want.len() && want[i] < *s {
                prop_assert!(false, "input segment {:?} not drawn", want[i]);
                i += 1;
            }
            if i < want.len() && want[i] == *s {
                i += 1;
            } else {
                extra.push(*s);
            }
        }
        prop_assert_eq!(i, want.len(), "some input segments not drawn");
        for s in &extra {
            prop_assert!(seg_len(s) <= 0.05 + 1e-12, "extra segment {:?} of {}", s, seg_len(s));
        }
    }

    /// Simplify on: the drawing moves by at most the tolerance either way.
    #[test]
    fn simplified_within_hausdorff_tolerance(walks in prop::collection::vec(
        (0.0f64..40.0, 0.0f64..40.0, prop::collection::vec((-0.3f64..0.3, -0.3f64..0.3), 1..30), any::<bool>()), 1..6),
        tol in 0.01f64..0.4,
    ) {
        let lines: Vec<Polyline> = walks.into_iter().map(|(x, y, steps, closed)| {
            let mut p = DVec2::new(x, y);
            let mut pts = vec![p];
            for (dx, dy) in steps { p += DVec2::new(dx, dy); pts.push(p); }
            Polyline { closed: closed && pts.len() >= 3, points: pts }
        }).collect();
        let o = optimize(lines.clone(), &OptimizeOptions { join_tolerance: Some(0.0), ..opts(Some(tol)) });
        prop_assert!(directed_hausdorff(&lines, &o.lines) <= tol + 1e-9);
        prop_assert!(directed_hausdorff(&o.lines, &lines) <= tol + 1e-9);
        let closed_in = lines.iter().filter(|l| l.closed).count();
        let closed_out = o.lines.iter().filter(|l| l.closed).count();
        prop_assert!(closed_out >= closed_in, "closed polylines stay closed");
    }

    /// Pen-up travel never grows, and improvement never loses to greedy.
    #[test]
    fn travel_never_worse(lines in prop_oneof![grid_lines(60), float_lines(60)], hx in 0.0f64..30.0, hy in 0.0f64..30.0) {
        let home = DVec2::new(hx, hy);
        let base = OptimizeOptions { home, ..opts(Some(0.01)) };
        let improved = optimize(lines.clone(), &base);
        let greedy = optimize(lines.clone(), &OptimizeOptions { improve: Improve::None, ..base.clone() });
        let before = PlotStats::of(&lines, home).pen_up;
        prop_assert!(improved.after.pen_up <= before + 1e-9, "{} > before {}", improved.after.pen_up, before);
        prop_assert!(improved.after.pen_up <= greedy.after.pen_up + 1e-9,
            "{} > greedy {}", improved.after.pen_up, greedy.after.pen_up);
        // The reported figures are those of the lines returned.
        prop_assert_eq!(improved.after, PlotStats::of(&improved.lines, home));
        prop_assert!((improved.before.pen_up - before).abs() < 1e-12);
    }

    /// The same input gives the same output.
    #[test]
    fn deterministic(lines in float_lines(40)) {
        let a = optimize(lines.clone(), &opts(Some(0.01)));
        let b = optimize(lines, &opts(Some(0.01)));
        prop_assert_eq!(a, b);
    }
}

#[test]
fn improvement_beats_greedy_on_a_random_set() {
    // 2 000 short segments from a fixed generator: the improved order must
    // travel clearly less than greedy (a loose bound; the benchmarks measure).
    let mut rnd = lcg(7);
    let lines: Vec<Polyline> = (0..2000)
        .map(|_| {
            let a = DVec2::new(10.0 + 280.0 * rnd(), 10.0 + 180.0 * rnd());
            let t = rnd() * std::f64::consts::TAU;
            let len = 1.0 + 9.0 * rnd();
            Polyline::open(vec![a, a + DVec2::new(t.cos(), t.sin()) * len])
        })
        .collect();
    let base = OptimizeOptions {
        join_tolerance: None,
        simplify_tolerance: None,
        improve: Improve::Passes(50),
        ..OptimizeOptions::default()
    };
    let improved = optimize(lines.clone(), &base);
    let greedy = optimize(
        lines,
        &OptimizeOptions {
            improve: Improve::None,
            ..base
        },
    );
    assert!(
        improved.after.pen_up < 0.85 * greedy.after.pen_up,
        "{} vs greedy {}",
        improved.after.pen_up,
        greedy.after.pen_up
    );
    assert_eq!(improved.after.lifts, 2000);
}
