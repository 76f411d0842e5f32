//! The exact engine against the report's brute force at 1000 ellipsoids,
//! the two timed in alternation so both see the same machine.
//!
//! On a shared machine the speed changes from second to second, and a
//! criterion run times one benchmark after the other: the brute force
//! (about 0.1 s a frame) and the exact engine (a few ms) are measured at
//! different moments, and their ratio moves with the load. Here each round
//! is a block of exact renders, one brute-force render, and another block
//! of exact renders, each block as long as half a brute-force render; the
//! round's ratio is the brute-force time over the mean exact time of the
//! two blocks around it. A load slows the brute force (a long stream of
//! multiply-adds) more than the exact engine (bound by branches and memory
//! latency), so the ratio rises with the load: the figure to quote is the
//! median of the least disturbed rounds, the quarter whose brute force ran
//! fastest; the median of all rounds is printed too.
//!
//! `cargo bench --bench ratio` (or `-- ROUNDS` for another number of rounds
//! than 15; with `RATIO_ROUNDS=1` in the environment every round is
//! printed).

use std::hint::black_box;
use std::time::Instant;

use ovoid::hidden::{Method, render};
use ovoid::script::Frame;

mod scenes;
use scenes::{cloud, crowd, options};

/// The mean seconds of `f` over `k` calls.
fn mean_of(k: usize, f: &mut impl FnMut()) -> f64 {
    let start = Instant::now();
    for _ in 0..k {
        f();
    }
    start.elapsed().as_secs_f64() / k as f64
}

/// The values, sorted.
fn sorted(v: impl Iterator<Item = f64>) -> Vec<f64> {
    let mut v: Vec<f64> = v.collect();
    v.sort_by(f64::total_cmp);
    v
}

/// The value at quantile `q` of sorted `v` (nearest rank).
fn quantile(v: &[f64], q: f64) -> f64 {
    v[((v.len() - 1) as f64 * q).round() as usize]
}

fn compare(name: &str, frame: &Frame, rounds: usize) {
    let (fast, slow) = (
        options(Method::Exact, true),
        options(Method::Report1974, false),
    );
    let mut exact = || {
        black_box(render(black_box(frame), &fast).expect("bench scene draws"));
    };
    let mut brute = || {
        black_box(render(black_box(frame), &slow).expect("bench scene draws"));
    };
    // Warm up, and size the exact blocks at half a brute-force render.
    let e0 = mean_of(20, &mut exact);
    let b0 = mean_of(1, &mut brute);
    let k = ((0.5 * b0 / e0).ceil() as usize).max(1);
    let n = frame.ellipsoids.len();
    println!("{name}/{n}: {rounds} rounds of {k} exact, 1 brute force, {k} exact");
    // (exact, brute-force) seconds of each round.
    let mut times = Vec::with_capacity(rounds);
    for _ in 0..rounds {
        let before = mean_of(k, &mut exact);
        let b = mean_of(1, &mut brute);
        let after = mean_of(k, &mut exact);
        let e = 0.5 * (before + after);
        times.push((e, b));
        if std::env::var_os("RATIO_ROUNDS").is_some() {
            println!(
                "    exact {:.3} ms, brute {:.1} ms: {:.1}×",
                e * 1e3,
                b * 1e3,
                b / e
            );
        }
    }
    let es = sorted(times.iter().map(|&(e, _)| e));
    let bs = sorted(times.iter().map(|&(_, b)| b));
    let ratios = sorted(times.iter().map(|&(e, b)| b / e));
    // The rounds least disturbed: the quarter with the fastest brute force
    // (a load slows the brute force more than the exact engine, so the
    // disturbed rounds overstate the ratio).
    times.sort_by(|x, y| x.1.total_cmp(&y.1));
    let calm = sorted(times[..rounds.div_ceil(4)].iter().map(|&(e, b)| b / e));
    let ms = |s: f64| s * 1e3;
    println!(
        "  exact  {:8.3} ms median ({:.3} – {:.3})",
        ms(quantile(&es, 0.5)),
        ms(es[0]),
        ms(es[es.len() - 1])
    );
    println!(
        "  brute  {:8.1} ms median ({:.1} – {:.1})",
        ms(quantile(&bs, 0.5)),
        ms(bs[0]),
        ms(bs[bs.len() - 1])
    );
    println!(
        "  brute ÷ exact: median {:.1}×, quartiles {:.1}× – {:.1}×, range {:.1}× – {:.1}×",
        quantile(&ratios, 0.5),
        quantile(&ratios, 0.25),
        quantile(&ratios, 0.75),
        ratios[0],
        ratios[ratios.len() - 1]
    );
    println!(
        "  least disturbed quarter (fastest brute force): median {:.1}× over {} rounds",
        quantile(&calm, 0.5),
        calm.len()
    );
}

fn main() {
    // `cargo bench` passes `--bench`; a bare number is the rounds.
    let rounds = std::env::args()
        .skip(1)
        .find_map(|a| a.parse::<usize>().ok())
        .unwrap_or(15)
        .max(1);
    compare("cloud", &cloud(1000), rounds);
    compare("crowd", &crowd(1000), rounds);
}
