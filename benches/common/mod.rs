//! Random segment sets for the optimizer benchmarks (shared by
//! `benches/optimize.rs` and `examples/optimize_table.rs`).

use glam::DVec2;
use ovoid::geom::Polyline;

/// A small reproducible generator (SplitMix64).
pub struct Rng(u64);

impl Rng {
    /// A generator from `seed`.
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `[lo, hi)`.
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        let u = (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        lo + (hi - lo) * u
    }
}

/// `n` segments, start uniform in [10,290]×[10,190] mm, direction uniform,
/// length uniform in [1,10] mm. With `clustered`, starts gather around 20
/// random centres (spread ≈ 6 mm, kept inside the same box).
pub fn segments(n: usize, seed: u64, clustered: bool) -> Vec<Polyline> {
    let mut rng = Rng::new(seed);
    let centres: Vec<DVec2> = (0..20)
        .map(|_| DVec2::new(rng.uniform(30.0, 270.0), rng.uniform(30.0, 170.0)))
        .collect();
    (0..n)
        .map(|_| {
            let start = if clustered {
                let c = centres[(rng.next_u64() % 20) as usize];
                // Sum of four uniforms: roughly normal, σ ≈ 6 mm.
                let mut d = DVec2::ZERO;
                for _ in 0..4 {
                    d += DVec2::new(rng.uniform(-10.0, 10.0), rng.uniform(-10.0, 10.0));
                }
                (c + d * 0.5).clamp(DVec2::new(10.0, 10.0), DVec2::new(290.0, 190.0))
            } else {
                DVec2::new(rng.uniform(10.0, 290.0), rng.uniform(10.0, 190.0))
            };
            let a = rng.uniform(0.0, std::f64::consts::TAU);
            let len = rng.uniform(1.0, 10.0);
            Polyline::open(vec![start, start + DVec2::new(a.cos(), a.sin()) * len])
        })
        .collect()
}
