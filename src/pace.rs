//! The shares of a paced action (deck language 2): how much of the whole
//! action each frame of its range performs.
//!
//! A range of n frames gives its k-th frame (1-based) a weight w_k:
//! `linear` and `every` 1, `accelerate` k, `decelerate` n + 1 − k, `smooth`
//! min(k, n + 1 − k). The share of frame k is w_k / T, T the sum of the
//! weights. To make the shares of a range add up to exactly the whole, an
//! amount A is cut as differences of cumulative amounts,
//! `A·W_k/T − A·W_{k−1}/T` with `W_k = w_1 + … + w_k`, the last cumulative
//! amount being A itself: the shares then telescope to A (up to the
//! rounding of each difference, far below 1e-12 relative for any range a
//! deck can draw). The weights are whole numbers, summed in closed form in
//! u128, so any range of up to 2^64 frames is exact in the weights.

use crate::deck::Pace;

/// `1 + 2 + … + m`.
fn triangle(m: u128) -> u128 {
    m * (m + 1) / 2
}

/// The cumulative weight `W_k` of the first `k` of `n` frames (`k <= n`).
fn cumulative(pace: Pace, k: u64, n: u64) -> u128 {
    let (k, n) = (u128::from(k.min(n)), u128::from(n));
    match pace {
        Pace::Linear | Pace::Every => k,
        Pace::Accelerate => triangle(k),
        Pace::Decelerate => triangle(n) - triangle(n - k),
        Pace::Smooth => {
            // Weights 1, 2, …, h, then back down, symmetric: w_j = w_{n+1-j}.
            let h = n.div_ceil(2);
            if k <= h {
                triangle(k)
            } else {
                total(Pace::Smooth, n) - triangle(n - k)
            }
        }
    }
}

/// The sum of the weights of a range of `n` frames, `T` (or `S`).
fn total(pace: Pace, n: impl Into<u128>) -> u128 {
    let n128: u128 = n.into();
    match pace {
        Pace::Linear | Pace::Every => n128,
        Pace::Accelerate | Pace::Decelerate => triangle(n128),
        Pace::Smooth => {
            let h = n128.div_ceil(2);
            triangle(h) + triangle(n128 - h)
        }
    }
}

/// The part of `amount` done by the end of frame `k` of `n`: exactly
/// `amount` at `k = n`, 0 at `k = 0`.
fn done(pace: Pace, amount: f64, k: u64, n: u64) -> f64 {
    if k >= n {
        return amount;
    }
    let w = cumulative(pace, k, n) as f64;
    let t = total(pace, n) as f64;
    amount * w / t
}

/// The part of `amount` (an angle, a distance) that frame `k` (1-based) of
/// a range of `n` frames performs; `every` performs the whole at every
/// frame.
pub fn share_of(pace: Pace, amount: f64, k: u64, n: u64) -> f64 {
    if pace == Pace::Every {
        return amount;
    }
    done(pace, amount, k, n) - done(pace, amount, k - 1, n)
}

/// The share s of frame `k` of `n`, as a fraction of the whole action
/// (1 at every frame for `every`): `grow F` grows by `F^s`.
pub fn fraction(pace: Pace, k: u64, n: u64) -> f64 {
    share_of(pace, 1.0, k, n)
}

/// How far a moving `view` goes at frame `k` of `n`, as a fraction of the
/// way still left to its target: `w_k / (w_k + … + w_n)`, exactly 1 at the
/// last frame. `every` moves as `linear` (its shares are all equal).
pub fn view_step(pace: Pace, k: u64, n: u64) -> f64 {
    if k >= n {
        return 1.0;
    }
    let before = cumulative(pace, k - 1, n);
    let upto = cumulative(pace, k, n);
    let left = total(pace, n) - before;
    (upto - before) as f64 / left as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    const PACES: [Pace; 4] = [
        Pace::Linear,
        Pace::Accelerate,
        Pace::Decelerate,
        Pace::Smooth,
    ];

    /// The weights as DECKS.md writes them, one by one.
    fn weight(pace: Pace, k: u64, n: u64) -> u64 {
        match pace {
            Pace::Linear | Pace::Every => 1,
            Pace::Accelerate => k,
            Pace::Decelerate => n + 1 - k,
            Pace::Smooth => k.min(n + 1 - k),
        }
    }

    #[test]
    fn closed_forms_match_the_weights_summed() {
        for pace in PACES {
            for n in 1..40u64 {
                let mut sum = 0u128;
                for k in 1..=n {
                    sum += u128::from(weight(pace, k, n));
                    assert_eq!(cumulative(pace, k, n), sum, "{pace:?} k={k} n={n}");
                }
                assert_eq!(total(pace, n), sum, "{pace:?} n={n}");
            }
        }
    }

    #[test]
    fn shares_of_the_page() {
        // accelerate over 4: 1/10, 2/10, 3/10, 4/10.
        let acc: Vec<f64> = (1..=4)
            .map(|k| share_of(Pace::Accelerate, 10.0, k, 4))
            .collect();
        assert_eq!(acc, [1.0, 2.0, 3.0, 4.0]);
        let dec: Vec<f64> = (1..=4)
            .map(|k| share_of(Pace::Decelerate, 10.0, k, 4))
            .collect();
        assert_eq!(dec, [4.0, 3.0, 2.0, 1.0]);
        // smooth over 5: 1 2 3 2 1 of 9.
        let smooth: Vec<f64> = (1..=5).map(|k| share_of(Pace::Smooth, 9.0, k, 5)).collect();
        assert_eq!(smooth, [1.0, 2.0, 3.0, 2.0, 1.0]);
        let linear: Vec<f64> = (1..=12)
            .map(|k| share_of(Pace::Linear, 30.0, k, 12))
            .collect();
        assert!(linear.iter().all(|&s| s == 2.5));
        assert_eq!(share_of(Pace::Every, 7.0, 3, 5), 7.0);
        assert_eq!(fraction(Pace::Every, 1, 9), 1.0);
    }

    #[test]
    fn shares_add_up_to_the_whole() {
        for pace in PACES {
            for n in [1u64, 2, 3, 7, 12, 97, 1000] {
                for amount in [30.0, -17.3, 1e-3, 123_456.789] {
                    let sum: f64 = (1..=n).map(|k| share_of(pace, amount, k, n)).sum();
                    assert!(
                        ((sum - amount) / amount).abs() < 1e-12,
                        "{pace:?} n={n}: {sum} != {amount}"
                    );
                }
            }
        }
    }

    #[test]
    fn view_steps_reach_the_target() {
        for pace in PACES {
            assert_eq!(view_step(pace, 5, 5), 1.0);
            // Following the steps moves the whole way, each frame the share
            // of the whole way the pace gives it.
            let n = 6;
            let mut d = 0.0f64;
            for k in 1..=n {
                let before = d;
                d += view_step(pace, k, n) * (1.0 - d);
                let expect = fraction(pace, k, n);
                assert!((d - before - expect).abs() < 1e-15, "{pace:?} k={k}");
            }
        }
        assert_eq!(view_step(Pace::Linear, 1, 4), 0.25);
        assert_eq!(view_step(Pace::Linear, 3, 4), 0.5);
    }
}
