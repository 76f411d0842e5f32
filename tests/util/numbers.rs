//! Small numeric helpers: a fixed pseudo-random sequence and the distance
//! from a point to a segment.

use glam::DVec2;

/// A fixed sequence of numbers in [0, 1) from `seed` (a 64-bit linear
/// congruential generator, its top 53 bits).
pub fn lcg(seed: u64) -> impl FnMut() -> f64 {
    let mut s = seed;
    move || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (s >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// The distance from `p` to the segment `u`–`v` (to `u` if it has no length).
pub fn seg_dist(p: DVec2, (u, v): (DVec2, DVec2)) -> f64 {
    let d = v - u;
    let t = if d.length_squared() > 0.0 {
        ((p - u).dot(d) / d.length_squared()).clamp(0.0, 1.0)
    } else {
        0.0
    };
    p.distance(u + d * t)
}
