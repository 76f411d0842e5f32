//! Plot-time model: trapezoidal velocity profiles over chains of segments
//! with Grbl-style junction speeds.
//!
//! * Each segment has a length `L`, a speed limit `v` and an acceleration
//!   `a`. It is entered at `vi` and left at `vf`; it accelerates at `a` to
//!   `v`, cruises and decelerates, or — when too short — reaches only the
//!   peak `vp = sqrt((2aL + vi² + vf²) / 2)` (a triangle profile).
//! * Cornering (junction deviation, as Grbl): between unit directions `d1`
//!   and `d2`, with `s = sin(θ/2) = sqrt((1 + d1·d2) / 2)` where θ is the
//!   angle between `-d1` and `d2`, the junction speed is
//!   `sqrt(a·δ·s / (1 − s))` (δ = junction deviation, `a` the smaller
//!   acceleration), capped by both segments' speed limits: a straight
//!   continuation keeps full speed, a reversal stops.
//! * A chain starts and ends at rest; [`Planner::stop`] ends a chain (pen
//!   lift, dwell, mode change).
//! * Look-ahead: with a planner of `k` blocks (Grbl and Marlin: 15 usable),
//!   a segment is left no faster than the pen could still stop within the
//!   `k − 1` segments after it, as the firmware plans to rest at the end of
//!   its buffer; without a limit the whole chain is planned at once.
//! * Charged command by command ([`Planner::charged`]): each move at its
//!   cruise time (length ÷ speed) while its chain runs, the rest of the
//!   chain's planned time on the command that brings it to rest.

use glam::DVec3;

/// One straight move.
#[derive(Debug, Clone, Copy)]
struct Seg {
    len: f64,
    dir: DVec3,
    v: f64,
    a: f64,
}

/// Accumulates plot time.
#[derive(Debug, Clone)]
pub struct Planner {
    junction_deviation: f64,
    blocks: Option<usize>,
    prefix: Vec<f64>,
    chain: Vec<Seg>,
    total: f64,
    /// The chain under way at cruise speed (length ÷ speed limit).
    cruise: f64,
    entry: Vec<f64>,
}

impl Planner {
    /// A planner with the given junction deviation (mm) and whole-chain
    /// look-ahead.
    pub fn new(junction_deviation: f64) -> Self {
        Self::with_blocks(junction_deviation, None)
    }

    /// A planner that looks `blocks` segments ahead (`None`: the whole chain).
    pub fn with_blocks(junction_deviation: f64, blocks: Option<usize>) -> Self {
        Planner {
            junction_deviation,
            blocks: blocks.map(|b| b.max(1)),
            prefix: Vec::new(),
            chain: Vec::new(),
            total: 0.0,
            cruise: 0.0,
            entry: Vec::new(),
        }
    }

    /// Add a move by `delta` (mm) at speed limit `v` (mm/s) and
    /// acceleration `a` (mm/s²). Zero-length moves are ignored.
    pub fn push(&mut self, delta: DVec3, v: f64, a: f64) {
        let len = delta.length();
        let usable = len > 1e-12 && v > 0.0 && a > 0.0;
        if !usable {
            return;
        }
        self.chain.push(Seg {
            len,
            dir: delta / len,
            v,
            a,
        });
        self.cruise += len / v;
    }

    /// Come to rest: plan and time the current chain.
    pub fn stop(&mut self) {
        if self.chain.is_empty() {
            return;
        }
        let n = self.chain.len();
        // Look-ahead window: prefix sums of 2·a·L, so the speed from which the
        // pen stops over segments m..m+k-1 is sqrt(prefix[m+k-1] - prefix[m]).
        self.prefix.clear();
        if self.blocks.is_some() {
            self.prefix.push(0.0);
            let mut acc = 0.0;
            for s in &self.chain {
                acc += 2.0 * s.a * s.len;
                self.prefix.push(acc);
            }
        }
        // Backward pass: the highest entry speed of each segment from which
        // the rest of the chain can still stop.
        self.entry.clear();
        self.entry.resize(n, 0.0);
        let mut exit = 0.0f64;
        for i in (0..n).rev() {
            let s = self.chain[i];
            let junction = if i == 0 {
                0.0
            } else {
                let p = self.chain[i - 1];
                let j = junction_speed(p.dir, s.dir, p.a.min(s.a), self.junction_deviation)
                    .min(p.v)
                    .min(s.v);
                match self.blocks {
                    // Entering segment i, the buffer ends at segment i-1+k-1.
                    Some(k) => j.min(
                        (self.prefix[(i - 1 + k).min(n)] - self.prefix[i])
                            .max(0.0)
                            .sqrt(),
                    ),
                    None => j,
                }
            };
            let e = junction.min((exit * exit + 2.0 * s.a * s.len).sqrt());
            self.entry[i] = e;
            exit = e;
        }
        // Forward pass: limit by what acceleration allows, then time each.
        let mut vi = 0.0f64;
        for i in 0..n {
            let s = self.chain[i];
            let vi_i = vi.min(self.entry[i]);
            let next_entry = if i + 1 < n { self.entry[i + 1] } else { 0.0 };
            let vf = next_entry.min((vi_i * vi_i + 2.0 * s.a * s.len).sqrt());
            self.total += trapezoid_time(s.len, vi_i, vf, s.v, s.a);
            vi = vf;
        }
        self.chain.clear();
        self.cruise = 0.0;
    }

    /// Stop and wait `seconds`.
    pub fn dwell(&mut self, seconds: f64) {
        self.stop();
        if seconds.is_finite() && seconds > 0.0 {
            self.total += seconds;
        }
    }

    /// Total time so far, seconds (plans the pending chain to rest).
    pub fn total(&mut self) -> f64 {
        self.stop();
        self.total
    }

    /// Time charged so far without planning: the chains at rest in full, the
    /// chain under way at its cruise time (each move length ÷ speed limit).
    /// Charged command by command, the rest of a chain's planned time falls
    /// on the command that brings it to rest, so the charges add up to
    /// [`Planner::total`].
    pub fn charged(&self) -> f64 {
        self.total + self.cruise
    }
}

/// Junction speed between unit directions `d1` then `d2` (see the module
/// docs); infinite for a straight continuation, 0 for a reversal.
pub fn junction_speed(d1: DVec3, d2: DVec3, a: f64, deviation: f64) -> f64 {
    let s = ((1.0 + d1.dot(d2)) * 0.5).clamp(0.0, 1.0).sqrt();
    if s >= 1.0 - 1e-12 {
        return f64::INFINITY;
    }
    (a * deviation * s / (1.0 - s)).sqrt()
}

/// Time to cover `len` entering at `vi`, leaving at `vf`, with speed limit
/// `v` and acceleration `a` (assumes `vi`, `vf` are reachable).
pub fn trapezoid_time(len: f64, vi: f64, vf: f64, v: f64, a: f64) -> f64 {
    let vi = vi.min(v);
    let vf = vf.min(v);
    let d_acc = (v * v - vi * vi) / (2.0 * a);
    let d_dec = (v * v - vf * vf) / (2.0 * a);
    if d_acc + d_dec <= len {
        (v - vi) / a + (v - vf) / a + (len - d_acc - d_dec) / v
    } else {
        let vp = ((2.0 * a * len + vi * vi + vf * vf) * 0.5)
            .sqrt()
            .max(vi.max(vf));
        (vp - vi) / a + (vp - vf) / a
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn straight_continuation_does_not_slow_down() {
        // Two collinear 50 mm halves take as long as one 100 mm move.
        let mut p = Planner::new(0.05);
        p.push(DVec3::new(50.0, 0.0, 0.0), 50.0, 200.0);
        p.push(DVec3::new(50.0, 0.0, 0.0), 50.0, 200.0);
        assert!((p.total() - 2.25).abs() < 1e-9);
    }

    #[test]
    fn two_block_lookahead_caps_speed_at_what_one_segment_can_stop() {
        // k = 2: each junction at most w = sqrt(2aL). First and last legs take
        // w/a; middle legs rise from w to sqrt(3aL) and back.
        let (l, a, n): (f64, f64, usize) = (1.0, 200.0, 10);
        let w = (2.0 * a * l).sqrt();
        let want = 2.0 * w / a + (n - 2) as f64 * 2.0 * ((3.0 * a * l).sqrt() - w) / a;
        let mut p = Planner::with_blocks(0.05, Some(2));
        for _ in 0..n {
            p.push(DVec3::new(l, 0.0, 0.0), 1000.0, a);
        }
        assert!((p.total() - want).abs() < 1e-9, "{} vs {want}", p.total());
        // Without the limit the same chain is one 10 mm triangle.
        let mut q = Planner::new(0.05);
        for _ in 0..n {
            q.push(DVec3::new(l, 0.0, 0.0), 1000.0, a);
        }
        assert!((q.total() - 2.0 * (a * 10.0f64).sqrt() / a).abs() < 1e-9);
    }

    #[test]
    fn reversal_stops() {
        let a = DVec3::X;
        assert_eq!(junction_speed(a, -a, 100.0, 0.01), 0.0);
    }
}
