//! Plotter backends at one million points: the HP-GL and G-code writers
//! and the simulated plotter, plus the HP-GL size of a walk-like drawing
//! against an absolute-coordinates-only encoding written in the same run.
//!
//! Run briefly: `cargo bench --bench backends -- --warm-up-time 1 --measurement-time 3`.

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use glam::DVec2;
use ovoid::device::{DeviceRegistry, JobOptions, write_job};
use ovoid::geom::Polyline;
use ovoid::page::{Layer, Paper, Sheet};
use ovoid::sim::simulate;

const POINTS: usize = 1_000_000;
const PER_LINE: usize = 1000;

/// A deterministic random walk (steps 0.2–1.2 mm) inside `lo..hi`, cut into
/// polylines of `PER_LINE` points; each polyline starts where the walk is.
fn walk(paper: Paper, lo: DVec2, hi: DVec2) -> Sheet {
    let mut state = 0x9e37_79b9_7f4a_7c15u64;
    let mut rnd = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut p = (lo + hi) * 0.5;
    let mut heading = 0.0f64;
    let mut lines = Vec::with_capacity(POINTS / PER_LINE);
    for _ in 0..POINTS / PER_LINE {
        let mut pts = Vec::with_capacity(PER_LINE);
        for _ in 0..PER_LINE {
            pts.push(p);
            heading += (rnd() - 0.5) * 1.2;
            let step = 0.2 + rnd();
            let mut q = p + DVec2::new(heading.cos(), heading.sin()) * step;
            if q.x < lo.x || q.x > hi.x || q.y < lo.y || q.y > hi.y {
                heading += std::f64::consts::PI;
                q = q.clamp(lo, hi);
            }
            p = q;
        }
        // Jump a little between polylines, like separate outlines.
        p = (p + DVec2::new(rnd() - 0.5, rnd() - 0.5) * 20.0).clamp(lo, hi);
        lines.push(Polyline::open(pts));
    }
    Sheet {
        paper,
        layers: vec![Layer::new("walk", lines)],
    }
}

/// The baseline: `PU x,y;PD x,y,...;` absolute integer coordinates only.
fn absolute_only(sheet: &Sheet, origin: DVec2, unit: f64) -> Vec<u8> {
    use std::io::Write;
    let mut out = b"IN;SP1;".to_vec();
    for line in sheet.lines() {
        let pts: Vec<(i64, i64)> = line
            .stroke_points()
            .map(|p| {
                let d = (p - origin) / unit;
                (d.x.round() as i64, d.y.round() as i64)
            })
            .collect();
        let _ = write!(out, "PU{},{};PD", pts[0].0, pts[0].1);
        for (i, q) in pts[1..].iter().enumerate() {
            let _ = write!(out, "{}{},{}", if i > 0 { "," } else { "" }, q.0, q.1);
        }
        out.push(b';');
    }
    out.extend_from_slice(b"PU;SP0;IN;");
    out
}

fn backends(c: &mut Criterion) {
    let reg = DeviceRegistry::builtin().expect("built-in profiles");
    let hp = reg.get("hp7550a").expect("hp7550a");
    let grbl = reg.get("grbl-servo").expect("grbl-servo");
    let a3 = hp.paper("a3").expect("a3");
    let o = DVec2::new(a3.origin_mm[0], a3.origin_mm[1]);
    let hp_sheet = walk(
        Paper {
            name: "a3".into(),
            width: 420.0,
            height: 297.0,
        },
        o + DVec2::new(a3.x_range[0], a3.y_range[0]) * hp.unit_mm,
        o + DVec2::new(a3.x_range[1], a3.y_range[1]) * hp.unit_mm,
    );
    let g_sheet = walk(
        Paper {
            name: "a4".into(),
            width: 297.0,
            height: 210.0,
        },
        DVec2::new(5.0, 5.0),
        DVec2::new(292.0, 205.0),
    );
    let opts = JobOptions::default();
    let hp_job = write_job(std::slice::from_ref(&hp_sheet), hp, &opts).expect("hp job");
    let g_job = write_job(std::slice::from_ref(&g_sheet), grbl, &opts).expect("gcode job");
    let hp_bytes = hp_job.files().remove(0);
    let g_bytes = g_job.files().remove(0);
    let baseline = absolute_only(&hp_sheet, o, hp.unit_mm);
    let points = hp_sheet.lines().map(|l| l.points.len()).sum::<usize>() as f64;
    println!(
        "HP-GL walk, {points} points: {:.2} B/point (PA/PR per stroke) vs {:.2} B/point absolute-only baseline = {:.3}x; G-code {:.2} B/point",
        hp_bytes.len() as f64 / points,
        baseline.len() as f64 / points,
        hp_bytes.len() as f64 / baseline.len() as f64,
        g_bytes.len() as f64 / points,
    );

    let mut g = c.benchmark_group("backends_1M_points");
    g.sample_size(10);
    g.bench_function("baseline_absolute_only_hpgl", |b| {
        b.iter(|| black_box(absolute_only(&hp_sheet, o, hp.unit_mm)))
    });
    g.bench_function("write_hpgl", |b| {
        b.iter(|| black_box(write_job(std::slice::from_ref(&hp_sheet), hp, &opts)))
    });
    g.bench_function("write_gcode", |b| {
        b.iter(|| black_box(write_job(std::slice::from_ref(&g_sheet), grbl, &opts)))
    });
    g.bench_function("simulate_hpgl", |b| {
        b.iter(|| black_box(simulate(&hp_bytes, hp)))
    });
    g.bench_function("simulate_gcode", |b| {
        b.iter(|| black_box(simulate(&g_bytes, grbl)))
    });
    g.finish();
}

criterion_group!(benches, backends);
criterion_main!(benches);
