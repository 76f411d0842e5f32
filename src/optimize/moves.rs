//! The moves of the improvement search on a [`Tour`]: 2-opt (a stretch
//! reversed), Or-opt (a run of up to [`MAX_RUN`] nodes moved, either way
//! round) and the double-bridge kick, with their gains.

use std::time::Instant;

use super::improve::{EPS, SplitMix};
use super::tour::Tour;

/// The longest run an Or-opt move carries.
pub(super) const MAX_RUN: usize = 3;

/// The longest run a kick moves, in nodes.
const KICK_RUN: u64 = 30;

/// A move found for a node: its gain (negative) and how to apply it.
#[derive(Debug, Clone, Copy)]
pub(super) enum Move {
    /// 2-opt on the edges leaving `p` and `q`.
    TwoOpt { p: u32, q: u32 },
    /// Move the run `s1..s2` between `p` and its successor, `reversed` or not.
    OrOpt {
        s1: u32,
        s2: u32,
        p: u32,
        reversed: bool,
    },
}

impl Tour {
    /// Gain of the 2-opt move on the edges leaving `p` and `q` (p ≠ q).
    pub(super) fn two_opt_delta(&self, p: u32, q: u32) -> f64 {
        let (b, d) = (self.succ(p), self.succ(q));
        let (xp, xq, nb, nd) = (self.exit(p), self.exit(q), self.entry(b), self.entry(d));
        xp.distance(xq) + nb.distance(nd) - xp.distance(nb) - xq.distance(nd)
    }

    /// The stretch a 2-opt on (p, q) reverses, shorter side.
    pub(super) fn two_opt_span(&self, p: u32, q: u32) -> usize {
        let len = self.fwd(self.succ(p), q) + 1;
        len.min(self.m - len)
    }

    /// Finds the best move involving node `x`, applies it, and returns the
    /// nodes whose edges changed; `None` if nothing improves.
    pub(super) fn improve_node(&mut self, x: u32) -> Option<(f64, Vec<u32>)> {
        let mut best: Option<(f64, Move)> = None;
        let mut offer = |d: f64, mv: Move| {
            if d < -EPS && best.is_none_or(|(b, _)| d < b) {
                best = Some((d, mv));
            }
        };
        // 2-opt from x's exit: new edge exit(x)–exit(c).
        let xx = self.exit(x);
        let g = xx.distance(self.entry(self.succ(x)));
        for c in self.neighbours(self.exit_ep(x)) {
            if self.point(c).distance(xx) >= g {
                break;
            }
            let cn = c / 2;
            if cn != x && self.is_exit(c) && self.two_opt_span(x, cn) <= self.max_span {
                offer(self.two_opt_delta(x, cn), Move::TwoOpt { p: x, q: cn });
            }
        }
        // 2-opt from x's entry: new edge entry(x)–entry(c).
        let nx = self.entry(x);
        let px = self.pred(x);
        let g = nx.distance(self.exit(px));
        for c in self.neighbours(self.entry_ep(x)) {
            if self.point(c).distance(nx) >= g {
                break;
            }
            let cn = c / 2;
            if cn != x && !self.is_exit(c) {
                let pc = self.pred(cn);
                if self.two_opt_span(px, pc) <= self.max_span {
                    offer(self.two_opt_delta(px, pc), Move::TwoOpt { p: px, q: pc });
                }
            }
        }
        // Or-opt: runs of 1..=3 nodes starting at x.
        if self.m >= 8 {
            let mut s2 = x;
            for len in 1..=MAX_RUN {
                if len > 1 {
                    s2 = self.succ(s2);
                }
                self.or_opt_candidates(x, s2, len, &mut offer);
            }
        }
        let (d, mv) = best?;
        Some((d, self.apply(mv)))
    }

    /// Runs improving moves from the queued nodes for at most `rounds`
    /// rounds (a round: the nodes queued when it starts; nodes touched by a
    /// move are queued for the next). Returns the total change in travel
    /// and whether the deadline stopped it.
    pub(super) fn run_queue(
        &mut self,
        queue: &mut Vec<u32>,
        queued: &mut [bool],
        rounds: u32,
        deadline: Option<Instant>,
    ) -> (f64, bool) {
        let mut total = 0.0;
        let mut checked = 0u32;
        for _ in 0..rounds {
            if queue.is_empty() {
                break;
            }
            let round = std::mem::take(queue);
            for (i, &x) in round.iter().enumerate() {
                queued[x as usize] = false;
                checked = checked.wrapping_add(1);
                if checked.is_multiple_of(64) && deadline.is_some_and(|d| Instant::now() >= d) {
                    // Leave the rest queued-flag-free for any caller.
                    for &y in &round[i + 1..] {
                        queued[y as usize] = false;
                    }
                    for &y in queue.iter() {
                        queued[y as usize] = false;
                    }
                    queue.clear();
                    return (total, true);
                }
                while let Some((d, touched)) = self.improve_node(x) {
                    total += d;
                    for y in touched {
                        if !queued[y as usize] {
                            queued[y as usize] = true;
                            queue.push(y);
                        }
                    }
                }
            }
        }
        for &y in queue.iter() {
            queued[y as usize] = false;
        }
        queue.clear();
        (total, false)
    }

    /// Swaps two short adjacent runs at a random place (a double bridge);
    /// returns the change in travel and the nodes whose edges changed.
    pub(super) fn kick(&mut self, rng: &mut SplitMix) -> (f64, Vec<u32>) {
        let m = self.m;
        let run = KICK_RUN.min((m as u64 - 2) / 2).max(1);
        let p = (rng.next() % m as u64) as usize;
        let lb = 1 + (rng.next() % run) as usize;
        let lc = 1 + (rng.next() % run) as usize;
        let at = |k: usize| self.tour[(p + k) % m];
        let (a, b1, b2) = (at(0), at(1), at(lb));
        let (c1, c2, d) = (at(lb + 1), at(lb + lc), at(lb + lc + 1));
        let dist = |x: u32, y: u32| self.exit(x).distance(self.entry(y));
        let delta =
            dist(a, c1) + dist(c2, b1) + dist(b2, d) - dist(a, b1) - dist(b2, c1) - dist(c2, d);
        let i = (p + 1) % m;
        self.reverse_at(i, lb + lc);
        self.reverse_at(i, lc);
        self.reverse_at((p + 1 + lc) % m, lb);
        (delta, vec![a, b1, b2, c1, c2, d])
    }

    /// Offers every Or-opt move of the run `s1..=s2` (`len` nodes).
    pub(super) fn or_opt_candidates(
        &self,
        s1: u32,
        s2: u32,
        len: usize,
        offer: &mut impl FnMut(f64, Move),
    ) {
        let (a, b) = (self.pred(s1), self.succ(s2));
        let pa = self.pred(a);
        if a == b || pa == b {
            return;
        }
        let (ns1, xs2) = (self.entry(s1), self.exit(s2));
        let (xa, nb) = (self.exit(a), self.entry(b));
        let gain = xa.distance(ns1) + xs2.distance(nb) - xa.distance(nb);
        if gain <= EPS {
            return;
        }
        let in_run = |y: u32| self.fwd(s1, y) < len;
        let mut consider = |p: u32, reversed: bool| {
            if in_run(p) || p == a || p == b || p == pa {
                return;
            }
            let span = self.fwd(s1, p);
            if span.min(self.m - span) > self.max_span {
                return;
            }
            let q = self.succ(p);
            let (xp, nq) = (self.exit(p), self.entry(q));
            let ins = if reversed {
                xp.distance(xs2) + ns1.distance(nq)
            } else {
                xp.distance(ns1) + xs2.distance(nq)
            } - xp.distance(nq);
            offer(
                ins - gain,
                Move::OrOpt {
                    s1,
                    s2,
                    p,
                    reversed,
                },
            );
        };
        for c in self.neighbours(self.entry_ep(s1)) {
            if self.point(c).distance(ns1) >= gain {
                break;
            }
            let cn = c / 2;
            if self.is_exit(c) {
                consider(cn, false); // exit(c) → run
            } else {
                consider(self.pred(cn), true); // reversed run → entry(c)
            }
        }
        for c in self.neighbours(self.exit_ep(s2)) {
            if self.point(c).distance(xs2) >= gain {
                break;
            }
            let cn = c / 2;
            if self.is_exit(c) {
                consider(cn, true); // exit(c) → reversed run
            } else {
                consider(self.pred(cn), false); // run → entry(c)
            }
        }
    }

    /// Applies `mv` and returns the nodes whose edges changed.
    pub(super) fn apply(&mut self, mv: Move) -> Vec<u32> {
        match mv {
            Move::TwoOpt { p, q } => {
                let (b, d) = (self.succ(p), self.succ(q));
                self.reverse_path(b, q);
                vec![p, b, q, d]
            }
            Move::OrOpt {
                s1,
                s2,
                p,
                reversed,
            } => {
                let (a, b, q) = (self.pred(s1), self.succ(s2), self.succ(p));
                self.move_run(s1, s2, p, reversed);
                vec![a, b, p, q, s1, s2]
            }
        }
    }
}
