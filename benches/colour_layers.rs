//! Planning a layer per colour (a pen each, drawn one after another) against
//! planning the same lines as one layer: the pen-up travel each plan needs
//! (the figure that matters, printed as ratios) and the time each takes.
//! Two ratios: per colour against one layer (the target was at most
//! 1.10; with every colour spread over the sheet it cannot be met, since
//! each pen must cross the sheet once: see benches/README.md), and per
//! colour against the lines in the engine's order, unplanned (what the
//! optimizer gains, kept when planning per colour).
//!
//! Scenes: the bundled `wave_colour.deck` (four colours) as a contact sheet
//! of its 14 frames; and 2 000 random segments (see `common`) dealt at
//! random into four colours, the worst case (every colour spread over the
//! whole sheet).
//!
//! `cargo bench --bench colour_layers -- --warm-up-time 1 --measurement-time 3`

mod common;

use std::hint::black_box;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use ovoid::colour::Rgb;
use ovoid::geom::Polyline;
use ovoid::optimize::{OptimizeOptions, PlotStats, optimize_sheet};
use ovoid::page::{Layer, Paper, Sheet, Tile};
use ovoid::render::{self, Layout, RenderOptions};

/// The contact sheet of the wave in colour: a layer per colour.
fn wave_sheet() -> Sheet {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("decks/wave_colour.deck");
    let deck = ovoid::deck::parse_file(&path).expect("the bundled deck parses");
    let opts = RenderOptions {
        layout: Layout::Tile(Tile { cols: 4, rows: 4 }),
        optimize: None,
        ..RenderOptions::default()
    };
    let frames = render::render_frames(&deck, &opts).expect("the deck renders");
    render::layout(&frames, &opts).expect("laid out").remove(0)
}

/// Random segments dealt into four colours.
fn random_sheet() -> Sheet {
    let colours = [
        Rgb::new(0, 0, 0),
        Rgb::new(200, 40, 40),
        Rgb::new(20, 20, 200),
        Rgb::new(20, 160, 20),
    ];
    let mut rng = common::Rng::new(18);
    let mut lines: Vec<Vec<Polyline>> = vec![Vec::new(); 4];
    for l in common::segments(2_000, 18, false) {
        lines[(rng.next_u64() % 4) as usize].push(l);
    }
    Sheet {
        paper: Paper::new("a4", 297.0, 210.0),
        layers: lines
            .into_iter()
            .zip(colours)
            .enumerate()
            .map(|(i, (lines, c))| {
                let mut layer = Layer::new(format!("{} {c}", i + 1), lines);
                layer.colour = Some(c);
                layer.number = Some(i + 1);
                layer
            })
            .collect(),
    }
}

/// The same lines as one uncoloured layer.
fn one_layer(sheet: &Sheet) -> Sheet {
    Sheet {
        paper: sheet.paper.clone(),
        layers: vec![Layer::new("all", sheet.lines().cloned().collect())],
    }
}

/// Pen-up travel of a sheet drawn layer after layer, from home and back.
fn pen_up(sheet: &Sheet) -> f64 {
    let all: Vec<Polyline> = sheet.lines().cloned().collect();
    PlotStats::of(&all, OptimizeOptions::default().home).pen_up
}

fn bench_colour_layers(c: &mut Criterion) {
    let opts = OptimizeOptions::default();
    let mut g = c.benchmark_group("colour_layers");
    g.sample_size(10);
    for (name, sheet) in [("wave_colour", wave_sheet()), ("random4", random_sheet())] {
        let single = one_layer(&sheet);
        let (per, _) = optimize_sheet(&sheet, &opts);
        let (one, _) = optimize_sheet(&single, &opts);
        let (a, b, raw) = (pen_up(&per), pen_up(&one), pen_up(&sheet));
        println!(
            "{name}: pen-up travel per colour layer {a:.0} mm, one layer {b:.0} mm, unplanned {raw:.0} mm: \
             per colour / one layer {:.3}, per colour / unplanned {:.3}",
            a / b,
            a / raw
        );
        g.bench_with_input(BenchmarkId::new("per_colour", name), &sheet, |bch, s| {
            bch.iter(|| black_box(optimize_sheet(s, &opts)))
        });
        g.bench_with_input(BenchmarkId::new("one_layer", name), &single, |bch, s| {
            bch.iter(|| black_box(optimize_sheet(s, &opts)))
        });
    }
    g.finish();
}

criterion_group!(benches, bench_colour_layers);
criterion_main!(benches);
