//! The part of an outline's parameter circle [0, 2π) already known hidden,
//! as a union of closed arcs: once it is the whole circle the outline is
//! hidden and the remaining occluders need not be looked at.

use std::f64::consts::TAU;

use super::transition::Root;

/// A union of closed arcs of [0, 2π), kept as sorted disjoint intervals.
#[derive(Debug, Default, Clone)]
pub struct Cover {
    spans: Vec<(f64, f64)>,
}

impl Cover {
    /// Empty it.
    pub fn clear(&mut self) {
        self.spans.clear();
    }

    /// Add the arc from `a` to `b` going forward (`a`, `b` in [0, 2π];
    /// `b < a` wraps through 0).
    pub fn add(&mut self, a: f64, b: f64) {
        if b < a {
            self.insert(a, TAU);
            self.insert(0.0, b);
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
            self.add(roots[k].t, roots[(k + 1) % n].t);
        }
    }

    fn insert(&mut self, a: f64, b: f64) {
        // The first span ending at or after a, and the first starting after b.
        let lo = self.spans.partition_point(|s| s.1 < a);
        let hi = self.spans.partition_point(|s| s.0 <= b);
        if lo == hi {
            self.spans.insert(lo, (a, b));
        } else {
            let merged = (a.min(self.spans[lo].0), b.max(self.spans[hi - 1].1));
            self.spans.drain(lo + 1..hi);
            self.spans[lo] = merged;
        }
    }

    /// Whether the arcs cover the whole circle.
    pub fn is_full(&self) -> bool {
        matches!(self.spans.as_slice(), [(a, b)] if *a <= 0.0 && *b >= TAU)
    }

    /// Whether `t` (in [0, 2π)) is covered.
    pub fn contains(&self, t: f64) -> bool {
        let k = self.spans.partition_point(|s| s.1 < t);
        k < self.spans.len() && self.spans[k].0 <= t
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn random_arcs_match_a_dense_grid() {
        let mut rng = crate::test_rng::Lcg::new(3);
        let mut rnd = || rng.unit();
        const N: usize = 2000;
        for round in 0..300 {
            let mut cover = Cover::default();
            let mut grid = [false; N];
            let arcs = 1 + round % 7;
            for _ in 0..arcs {
                let a = rnd() * TAU;
                let len = rnd() * TAU * if round % 2 == 0 { 0.3 } else { 1.0 };
                let b = (a + len) % TAU;
                cover.add(a, b);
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
                assert!(w[0].1 < w[1].0, "{:?}", cover.spans);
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
        c.add(0.4, 3.5);
        assert!(c.is_full());
    }
}
