//! Improving an order: 2-opt with segment reversal and Or-opt moves.
//!
//! The plot is a cycle home → line → … → line → home. Each line is a node
//! with an entry and an exit point (equal for a closed polyline, and for
//! home); a node may be drawn flipped, which swaps them. Reversing a stretch
//! of the cycle flips every node in it, so the pen-up cost inside the stretch
//! is unchanged and a 2-opt move only changes the two pen-up moves at its
//! ends. Or-opt moves a run of up to three nodes elsewhere, either way round,
//! by shifting the nodes on the shorter side.
//!
//! Candidates come from neighbour lists (the `k` nearest end points of every
//! end point) and a move is tried only when one of its new pen-up moves is
//! shorter than the one it replaces. Nodes touched by a move are queued for
//! the next pass. Each applied move shortens the travel by more than
//! [`EPS`], so the result is never worse than the start; the tour is held in
//! an array and the shorter side of a stretch is reversed.

use std::time::Instant;

use glam::DVec2;

use super::Improve;
use super::tour::Tour;

/// The least gain (mm) a move must bring.
pub const EPS: f64 = 1e-9;

/// Limits on the improvement search.
#[derive(Debug, Clone, Copy)]
pub struct Limits {
    /// Passes or time.
    pub budget: Improve,
    /// Neighbours per end point.
    pub neighbours: usize,
    /// The longest stretch (in nodes) a move may reverse or carry a run across.
    pub max_span: usize,
    /// Perturbation kicks after the local search (0: none).
    pub kicks: usize,
    /// Start from a greedy matching of end points instead of the given order.
    pub greedy_edge_start: bool,
}

/// Improves the order of `nodes` (each `(entry, exit)` as drawn, in drawing
/// order) from and back to `home`. Returns the new order as `(index into
/// nodes, flipped)`.
///
/// First a local search to a local optimum (or the budget); then, with
/// [`Limits::kicks`] and at most 20 000 nodes, an iterated local search: each kick swaps two short
/// adjacent runs of the order (a double bridge), the touched nodes are
/// searched again, and the result is kept only if the whole is shorter —
/// otherwise every change is undone. Kicks come from a fixed-seed generator,
/// so a pass budget gives the same result every time.
pub fn improve(nodes: &[(DVec2, DVec2)], home: DVec2, limits: &Limits) -> Vec<(u32, bool)> {
    let n = nodes.len();
    let identity = || (0..n as u32).map(|i| (i, false)).collect();
    let max_passes = match limits.budget {
        Improve::None => return identity(),
        Improve::Passes(p) => p,
        Improve::TimeBudget(_) => u32::MAX,
    };
    let deadline = match limits.budget {
        Improve::TimeBudget(d) => Some(Instant::now() + d),
        _ => None,
    };
    if n < 4 || max_passes == 0 {
        return identity();
    }
    let mut t = Tour::new(
        nodes,
        home,
        limits.neighbours.max(1),
        limits.max_span.max(2),
    );
    if limits.greedy_edge_start {
        t.start_from_greedy_matching();
    }
    let m = t.m;
    let mut queue: Vec<u32> = t.tour.clone();
    let mut queued = vec![true; m];
    let timed_out = t.run_queue(&mut queue, &mut queued, max_passes, deadline).1;
    // Repairs after a kick are confined to KICK_SPAN-long stretches; on much
    // longer orders they rarely find anything (measured: +0.1 % at 100k for
    // 15 % more time), so kicks are for small drawings only.
    if timed_out || !(12..=KICK_MAX_NODES).contains(&m) {
        return t.order();
    }
    // Iterated local search with local double-bridge kicks.
    queue.clear();
    queued.fill(false);
    t.max_span = t.max_span.min(KICK_SPAN);
    let mut rng = SplitMix(0x0_5eed_0001 ^ m as u64);
    for k in 0..limits.kicks {
        if k % 16 == 0 && deadline.is_some_and(|d| Instant::now() >= d) {
            break;
        }
        t.log = Some(Vec::new());
        let (kick, touched) = t.kick(&mut rng);
        enqueue(&mut queue, &mut queued, touched);
        let (gain, _) = t.run_queue(&mut queue, &mut queued, u32::MAX, None);
        let log = t.log.take().unwrap_or_default();
        if kick + gain >= -EPS {
            t.undo(&log);
        }
    }
    t.order()
}

/// The longest stretch a move may reverse while repairing a kick.
const KICK_SPAN: usize = 1000;
/// Kicks are skipped on orders longer than this.
const KICK_MAX_NODES: usize = 20 * KICK_SPAN;

/// A small reproducible generator (SplitMix64).
pub(super) struct SplitMix(pub(super) u64);

impl SplitMix {
    pub(super) fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
}

/// Queue every polyline in `ys` that is not queued already.
fn enqueue(queue: &mut Vec<u32>, queued: &mut [bool], ys: impl IntoIterator<Item = u32>) {
    for y in ys {
        if !queued[y as usize] {
            queued[y as usize] = true;
            queue.push(y);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::dvec2 as v;

    /// Travel of an order, computed directly from the input nodes.
    fn travel(nodes: &[(DVec2, DVec2)], home: DVec2, order: &[(u32, bool)]) -> f64 {
        let mut pen = home;
        let mut t = 0.0;
        for &(i, f) in order {
            let (a, b) = nodes[i as usize];
            let (inn, out) = if f { (b, a) } else { (a, b) };
            t += pen.distance(inn);
            pen = out;
        }
        t + pen.distance(home)
    }

    fn limits(passes: u32) -> Limits {
        Limits {
            budget: Improve::Passes(passes),
            neighbours: 8,
            max_span: usize::MAX,
            kicks: 500,
            greedy_edge_start: true,
        }
    }

    fn random_nodes(n: usize, seed: u64) -> Vec<(DVec2, DVec2)> {
        let mut rng = SplitMix(seed);
        let mut u = || (rng.next() >> 11) as f64 / (1u64 << 53) as f64;
        (0..n)
            .map(|_| {
                let a = v(u() * 100.0, u() * 100.0);
                (a, a + v(u() * 4.0 - 2.0, u() * 4.0 - 2.0))
            })
            .collect()
    }

    /// Travel of the tour's current state, from its own arrays.
    fn tour_travel(t: &Tour) -> f64 {
        (0..t.m)
            .map(|i| {
                let (a, b) = (t.tour[i], t.tour[(i + 1) % t.m]);
                t.exit(a).distance(t.entry(b))
            })
            .sum()
    }

    #[test]
    fn kicks_and_moves_are_undone_exactly() {
        let nodes = random_nodes(200, 3);
        let mut t = Tour::new(&nodes, DVec2::ZERO, 8, usize::MAX);
        let mut rng = SplitMix(1);
        let mut queue = Vec::new();
        let mut queued = vec![false; t.m];
        for _ in 0..200 {
            let (tour, flip, before) = (t.tour.clone(), t.flip.clone(), tour_travel(&t));
            t.log = Some(Vec::new());
            let (kick, touched) = t.kick(&mut rng);
            enqueue(&mut queue, &mut queued, touched);
            let (gain, _) = t.run_queue(&mut queue, &mut queued, u32::MAX, None);
            // The reported change is the real one.
            assert!((tour_travel(&t) - (before + kick + gain)).abs() < 1e-6);
            let log = t.log.take().unwrap();
            t.undo(&log);
            assert_eq!(t.tour, tour);
            assert_eq!(t.flip, flip);
            for (i, &n) in t.tour.iter().enumerate() {
                assert_eq!(t.pos[n as usize] as usize, i);
            }
        }
    }

    #[test]
    fn greedy_matching_start_is_a_permutation() {
        let nodes = random_nodes(500, 9);
        let mut t = Tour::new(&nodes, v(50.0, 50.0), 8, usize::MAX);
        let identity = tour_travel(&t);
        t.start_from_greedy_matching();
        let mut seen = t.tour.clone();
        seen.sort_unstable();
        assert_eq!(seen, (0..t.m as u32).collect::<Vec<_>>());
        assert_eq!(t.tour[0], t.m as u32 - 1, "the order starts at home");
        assert!(tour_travel(&t) < identity * 0.2);
    }

    #[test]
    fn uncrosses_a_zigzag() {
        // Four unit segments on a line, given in a crossing order: the
        // optimum draws them left to right, 1 mm lifts, and back home.
        let nodes = vec![
            (v(0.0, 0.0), v(1.0, 0.0)),
            (v(4.0, 0.0), v(5.0, 0.0)),
            (v(2.0, 0.0), v(3.0, 0.0)),
            (v(6.0, 0.0), v(7.0, 0.0)),
        ];
        let before = travel(
            &nodes,
            DVec2::ZERO,
            &[(0, false), (1, false), (2, false), (3, false)],
        );
        let order = improve(&nodes, DVec2::ZERO, &limits(10));
        let after = travel(&nodes, DVec2::ZERO, &order);
        assert!((before - 16.0).abs() < 1e-12, "{before}");
        assert!((after - 10.0).abs() < 1e-9, "{after} {order:?}");
        let mut ids: Vec<u32> = order.iter().map(|&(i, _)| i).collect();
        ids.sort_unstable();
        assert_eq!(ids, vec![0, 1, 2, 3]);
    }

    #[test]
    fn never_worse_on_a_grid_of_segments() {
        // A deterministic pseudo-random set; the result must be a permutation
        // with travel not above the start's.
        let mut rnd = crate::test_rng::units(12345);
        let nodes: Vec<(DVec2, DVec2)> = (0..300)
            .map(|_| {
                let a = v(rnd() * 100.0, rnd() * 100.0);
                (a, a + v(rnd() * 4.0 - 2.0, rnd() * 4.0 - 2.0))
            })
            .collect();
        let id: Vec<(u32, bool)> = (0..300).map(|i| (i, false)).collect();
        let before = travel(&nodes, DVec2::ZERO, &id);
        let order = improve(&nodes, DVec2::ZERO, &limits(50));
        let after = travel(&nodes, DVec2::ZERO, &order);
        assert!(after < before * 0.5, "{before} → {after}");
        let mut ids: Vec<u32> = order.iter().map(|&(i, _)| i).collect();
        ids.sort_unstable();
        assert_eq!(ids, (0..300).collect::<Vec<_>>());
    }
}
