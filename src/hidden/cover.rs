//! The part of an outline's parameter circle [0, 2π) already known hidden,
//! as a union of closed arcs: once it is the whole circle the outline is
//! hidden and the remaining occluders need not be looked at. The arcs'
//! ends are roots (with their cosine and sine), so when nothing but the
//! cover hides the outline its visible arcs are the cover's gaps.

use std::f64::consts::TAU;

use std::hint::select_unpredictable;

use super::transition::Root;

/// A union of closed arcs of [0, 2π), kept as sorted disjoint intervals.
#[derive(Debug, Default, Clone)]
pub struct Cover {
    spans: Vec<(Root, Root)>,
}

/// t = 0 and t = 2π, where an arc through 0 is split.
const START: Root = Root {
    t: 0.0,
    c: 1.0,
    s: 0.0,
};
const END: Root = Root {
    t: TAU,
    c: 1.0,
    s: 0.0,
};

impl Cover {
    /// Empty it.
    pub fn clear(&mut self) {
        self.spans.clear();
    }

    /// Add the arc from `a` to `b` going forward (`a`, `b` in [0, 2π];
    /// `b < a` wraps through 0).
    pub fn add(&mut self, a: Root, b: Root) {
        if b.t < a.t {
            self.insert(a, END);
            self.insert(START, b);
        } else {
            self.insert(a, b);
        }
    }

    /// Add the arcs between consecutive `roots` (sorted, in [0, 2π), an
    /// even number of them) on which a function that changes sign at each
    /// of them is negative: from `roots[0]` to `roots[1]` when
    /// `first_negative`, else from `roots[1]` to `roots[2]`, and every other
    /// arc on round the circle.
    pub fn add_alternating(&mut self, roots: &[Root], first_negative: bool) {
        let n = roots.len();
        let start = usize::from(!first_negative);
        for k in (start..n).step_by(2) {
            self.add(roots[k], roots[(k + 1) % n]);
        }
    }

    fn insert(&mut self, a: Root, b: Root) {
        // The first span ending at or after a, and the first starting after b.
        // (Counted, not searched: there are few spans, and a search's
        // steps are branches on random outcomes.)
        let lo = self.spans.iter().filter(|s| s.1.t < a.t).count();
        let hi = self.spans.iter().filter(|s| s.0.t <= b.t).count();
        if lo == hi {
            self.spans.insert(lo, (a, b));
        } else {
            let (first, last) = (self.spans[lo].0, self.spans[hi - 1].1);
            let merged = (
                select_unpredictable(first.t < a.t, first, a),
                select_unpredictable(last.t > b.t, last, b),
            );
            self.spans.drain(lo + 1..hi);
            self.spans[lo] = merged;
        }
    }

    /// Whether nothing is covered.
    pub fn is_empty(&self) -> bool {
        self.spans.is_empty()
    }

    /// Whether the arcs cover the whole circle.
    pub fn is_full(&self) -> bool {
        matches!(self.spans.as_slice(), [(a, b)] if a.t <= 0.0 && b.t >= TAU)
    }

    /// Whether `t` (in [0, 2π)) is covered.
    pub fn contains(&self, t: f64) -> bool {
        let k = self.spans.partition_point(|s| s.1.t < t);
        k < self.spans.len() && self.spans[k].0.t <= t
    }

    /// The arcs not covered, `[t_a, t_b]` with 0 ≤ t_a < 2π and
    /// t_a < t_b ≤ t_a + 2π, in order, leaving out any no longer than
    /// 1e-12; none for an empty cover.
    #[cfg(test)] // a reference for the tests
    pub fn gaps(&self) -> Vec<(Root, Root)> {
        let mut gaps = Vec::with_capacity(self.spans.len());
        self.gaps_into(&mut gaps);
        gaps
    }

    /// [`gaps`](Self::gaps), pushed onto `gaps`.
    pub fn gaps_into(&self, gaps: &mut Vec<(Root, Root)>) {
        let n = self.spans.len();
        for k in 0..n {
            let a = self.spans[k].1;
            let mut b = self.spans[(k + 1) % n].0;
            if k + 1 == n {
                b.t += TAU;
            }
            if b.t - a.t > 1e-12 {
                gaps.push(if a.t >= TAU {
                    (Root { t: a.t - TAU, ..a }, Root { t: b.t - TAU, ..b })
                } else {
                    (a, b)
                });
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn random_arcs_match_a_dense_grid() {
        let mut rnd = crate::test_rng::units(3);
        const N: usize = 2000;
        for round in 0..300 {
            let mut cover = Cover::default();
            let mut grid = [false; N];
            let arcs = 1 + round % 7;
            for _ in 0..arcs {
                let a = rnd() * TAU;
                let len = rnd() * TAU * if round % 2 == 0 { 0.3 } else { 1.0 };
                let b = (a + len) % TAU;
                cover.add(Root::at(a), Root::at(b));
                for (i, g) in grid.iter_mut().enumerate() {
                    let t = (i as f64 + 0.5) * TAU / N as f64;
                    let along = (t - a).rem_euclid(TAU);
                    *g |= along <= len;
                }
            }
            for (i, g) in grid.iter().enumerate() {
                let t = (i as f64 + 0.5) * TAU / N as f64;
                assert_eq!(cover.contains(t), *g, "round {round}, t = {t}");
            }
            assert_eq!(cover.is_full(), grid.iter().all(|g| *g), "round {round}");
            for w in cover.spans.windows(2) {
                assert!(w[0].1.t < w[1].0.t, "{:?}", cover.spans);
            }
            // The gaps are exactly the uncovered grid points, and their
            // ends carry their own cosine and sine.
            let gaps = cover.gaps();
            for (i, g) in grid.iter().enumerate() {
                let t = (i as f64 + 0.5) * TAU / N as f64;
                let open = gaps
                    .iter()
                    .any(|(a, b)| (a.t..=b.t).contains(&t) || (a.t..=b.t).contains(&(t + TAU)));
                assert_eq!(open, !*g, "round {round}, t = {t}: {gaps:?}");
            }
            for (a, b) in &gaps {
                assert!((0.0..TAU).contains(&a.t) && a.t < b.t && b.t <= a.t + TAU);
                for r in [a, b] {
                    assert!((r.c - r.t.cos()).abs() < 1e-12 && (r.s - r.t.sin()).abs() < 1e-12);
                }
            }
        }
    }

    #[test]
    fn alternating_arcs_wrap_round() {
        let mut c = Cover::default();
        // Negative on [1, 2] and [3, 6] (wrapping no), then on [5, 0.5] wrapping.
        let r = |ts: &[f64]| ts.iter().map(|&t| Root::at(t)).collect::<Vec<_>>();
        c.add_alternating(&r(&[1.0, 2.0, 3.0, 6.0]), true);
        assert!(c.contains(1.5) && !c.contains(2.5) && c.contains(4.0) && !c.contains(6.1));
        c.add_alternating(&r(&[0.5, 5.0]), false);
        assert!(c.contains(6.1) && c.contains(0.2) && !c.contains(0.7) && !c.contains(2.5));
        assert!(!c.is_full());
        assert_eq!(c.gaps().len(), 2);
        c.add(Root::at(0.4), Root::at(3.5));
        assert!(c.is_full() && c.gaps().is_empty());
    }
}
