//! A tiny deterministic generator for the unit tests (a 64-bit LCG), so
//! their random cases are the same on every run without another
//! dependency.

/// Knuth's MMIX linear congruential generator.
pub struct Lcg(u64);

impl Lcg {
    /// The generator started at `seed`.
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }

    /// Uniform in [0, 1), from the top 53 bits.
    pub fn unit(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in [−1, 1).
    pub fn signed(&mut self) -> f64 {
        self.unit() * 2.0 - 1.0
    }
}

/// A draw of [`Lcg::unit`] from a generator started at `seed`, as a closure.
pub fn units(seed: u64) -> impl FnMut() -> f64 {
    let mut rng = Lcg::new(seed);
    move || rng.unit()
}

/// A draw of [`Lcg::signed`] from a generator started at `seed`, as a closure.
pub fn signed_units(seed: u64) -> impl FnMut() -> f64 {
    let mut rng = Lcg::new(seed);
    move || rng.signed()
}
