//! The greedy order (on the 2-d tree) against a plain O(n²) reference
//! written here from the definition: from the pen, take the polyline whose
//! entry is nearest, ties to the smallest (squared distance, polyline index,
//! entry), where an open polyline has entries start (0) and end (1, drawn
//! reversed) and a closed one, with reloop, every vertex (rotated to start
//! there), without reloop only its first point.

use glam::DVec2;
use ovoid::geom::Polyline;
use ovoid::optimize::order::greedy;
use proptest::prelude::*;

use crate::util::lcg;

fn reference(lines: &[Polyline], home: DVec2, reloop: bool) -> Vec<Polyline> {
    let lines: Vec<&Polyline> = lines.iter().filter(|l| !l.points.is_empty()).collect();
    let mut done = vec![false; lines.len()];
    let mut pen = home;
    let mut out = Vec::new();
    for _ in 0..lines.len() {
        let mut best: Option<(f64, usize, usize)> = None;
        for (i, l) in lines.iter().enumerate() {
            if done[i] {
                continue;
            }
            let entries: Vec<(usize, DVec2)> = if l.closed && reloop {
                l.points.iter().copied().enumerate().collect()
            } else if l.closed || l.points.len() == 1 {
                vec![(0, l.points[0])]
            } else {
                vec![(0, l.points[0]), (1, *l.points.last().unwrap())]
            };
            for (e, p) in entries {
                let d2 = (p - pen).length_squared();
                let c = (d2, i, e);
                if best.is_none_or(|b| c.0 < b.0 || (c.0 == b.0 && (c.1, c.2) < (b.1, b.2))) {
                    best = Some(c);
                }
            }
        }
        let (_, i, e) = best.unwrap();
        done[i] = true;
        let mut l = lines[i].clone();
        if l.closed {
            l.points.rotate_left(e);
            pen = l.points[0];
        } else {
            if e == 1 {
                l.points.reverse();
            }
            pen = *l.points.last().unwrap();
        }
        out.push(l);
    }
    out
}

fn lines(grid: bool) -> impl Strategy<Value = Vec<Polyline>> {
    let coord = move |v: f64| if grid { (v * 4.0).round() / 2.0 } else { v };
    prop::collection::vec(
        (
            prop::collection::vec((0.0f64..20.0, 0.0f64..20.0), 1..5),
            any::<bool>(),
        ),
        0..80,
    )
    .prop_map(move |ls| {
        ls.into_iter()
            .map(|(pts, closed)| Polyline {
                closed: closed && pts.len() >= 3,
                points: pts
                    .into_iter()
                    .map(|(x, y)| DVec2::new(coord(x), coord(y)))
                    .collect(),
            })
            .collect()
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 128, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn greedy_equals_reference_uniform(ls in lines(false), reloop in any::<bool>(), hx in -5.0f64..25.0) {
        let home = DVec2::new(hx, 0.0);
        prop_assert_eq!(greedy(ls.clone(), home, reloop), reference(&ls, home, reloop));
    }

    /// On a half-millimetre lattice many entries tie exactly.
    #[test]
    fn greedy_equals_reference_with_ties(ls in lines(true), reloop in any::<bool>()) {
        prop_assert_eq!(greedy(ls.clone(), DVec2::ZERO, reloop), reference(&ls, DVec2::ZERO, reloop));
    }
}

#[test]
fn star_of_segments_sharing_an_end() {
    // Eight segments out of (5,5): every one ties at the centre after the
    // first; the reference and the tree must agree on all choices.
    let c = DVec2::new(5.0, 5.0);
    let ls: Vec<Polyline> = (0..8)
        .map(|k| {
            let a = f64::from(k) * std::f64::consts::FRAC_PI_4;
            Polyline::open(vec![c + DVec2::new(a.cos(), a.sin()) * 3.0, c])
        })
        .collect();
    let got = greedy(ls.clone(), DVec2::ZERO, true);
    assert_eq!(got, reference(&ls, DVec2::ZERO, true));
    assert_eq!(got.len(), 8);
}

#[test]
fn greedy_equals_reference_on_two_thousand_segments() {
    let mut rnd = lcg(99);
    let ls: Vec<Polyline> = (0..2000)
        .map(|i| {
            // Half uniform, half in a 5 mm cluster.
            let a = if i % 2 == 0 {
                DVec2::new(280.0 * rnd(), 180.0 * rnd())
            } else {
                DVec2::new(100.0 + 5.0 * rnd(), 50.0 + 5.0 * rnd())
            };
            let t = rnd() * std::f64::consts::TAU;
            Polyline::open(vec![
                a,
                a + DVec2::new(t.cos(), t.sin()) * (1.0 + 9.0 * rnd()),
            ])
        })
        .collect();
    assert_eq!(
        greedy(ls.clone(), DVec2::ZERO, true),
        reference(&ls, DVec2::ZERO, true)
    );
}
