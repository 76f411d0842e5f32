//! Prints the optimizer's speed and quality table (time, pen-up travel,
//! lifts) on random segment sets: `cargo run --release --example
//! optimize_table [-- --million]`.

#[path = "../benches/common/mod.rs"]
mod common;

use std::time::Instant;

use ovoid::optimize::{Improve, OptimizeOptions, optimize};

/// CPU seconds used by this process so far (user + system), from
/// `/proc/self/stat`; wall time is unreliable on a shared machine.
fn cpu() -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    let after = stat.rsplit(')').next().unwrap_or("");
    let f: Vec<f64> = after
        .split_whitespace()
        .filter_map(|x| x.parse().ok())
        .collect();
    // Fields after the command: state is skipped by the parse; utime and
    // stime are the 12th and 13th numbers.
    if f.len() > 12 {
        (f[10] + f[11]) / 100.0
    } else {
        0.0
    }
}

fn main() {
    let million = std::env::args().any(|a| a == "--million");
    let mut sizes: Vec<usize> = std::env::var("N").map_or(vec![1_000usize, 10_000, 100_000], |v| {
        v.split(",").filter_map(|x| x.parse().ok()).collect()
    });
    if million {
        sizes.push(1_000_000);
    }
    let greedy = OptimizeOptions {
        join_tolerance: None,
        simplify_tolerance: None,
        improve: Improve::None,
        ..OptimizeOptions::default()
    };
    let improved = OptimizeOptions {
        improve: Improve::Passes(1000),
        max_span: std::env::var("SPAN")
            .ok()
            .and_then(|k| k.parse().ok())
            .unwrap_or(50_000),
        kicks_per_line: std::env::var("KICKS")
            .ok()
            .and_then(|k| k.parse().ok())
            .unwrap_or(1.0),
        greedy_matching: std::env::var("GM").map_or(true, |v| v == "1"),
        neighbours: std::env::var("K")
            .ok()
            .and_then(|k| k.parse().ok())
            .unwrap_or(14),
        ..greedy.clone()
    };
    println!(
        "| set | N | greedy wall / CPU s | greedy+improve wall / CPU s | greedy pen-up mm (between) | improved pen-up mm (between) | change | lifts |"
    );
    println!("|---|---|---|---|---|---|---|---|");
    for clustered in [false, true] {
        for &n in &sizes {
            let lines = common::segments(n, 42, clustered);
            let (t, c) = (Instant::now(), cpu());
            let g = optimize(lines.clone(), &greedy);
            let (tg, cg) = (t.elapsed().as_secs_f64(), cpu() - c);
            // 1M: a one-shot run under a time budget (the whole run must
            // stay under 30 s), not a pass budget.
            let budget = if n >= 1_000_000 {
                OptimizeOptions {
                    improve: Improve::TimeBudget(std::time::Duration::from_secs(18)),
                    ..improved.clone()
                }
            } else {
                improved.clone()
            };
            let (t, c) = (Instant::now(), cpu());
            let o = optimize(lines, &budget);
            let (ti, ci) = (t.elapsed().as_secs_f64(), cpu() - c);
            println!(
                "| {} | {} | {:.3} / {:.2} | {:.3} / {:.2} | {:.0} ({:.0}) | {:.0} ({:.0}) | {:+.1} % | {} |",
                if clustered { "clustered" } else { "uniform" },
                n,
                tg,
                cg,
                ti,
                ci,
                g.after.pen_up,
                g.after.pen_up_between,
                o.after.pen_up,
                o.after.pen_up_between,
                100.0 * (o.after.pen_up / g.after.pen_up - 1.0),
                o.after.lifts
            );
        }
    }
}
