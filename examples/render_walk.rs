//! The library from Rust: read `decks/walk.deck`, draw its first twelve
//! frames with hidden lines removed, and write them as one contact sheet,
//! both as SVG (to plot) and as a PNG preview (to look at).
//!
//! ```sh
//! cargo run --example render_walk            # writes out/walk-sheet.svg and .png
//! cargo run --example render_walk -- my.deck  # any other deck
//! ```

use std::error::Error;
use std::path::{Path, PathBuf};

use ovoid::deck;
use ovoid::output::preview::{self, PreviewOptions};
use ovoid::output::svg::{self, SvgOptions};
use ovoid::page::Tile;
use ovoid::render::{self, Layout, RenderOptions};

fn main() -> Result<(), Box<dyn Error>> {
    let path = std::env::args().nth(1).map_or_else(
        || Path::new(env!("CARGO_MANIFEST_DIR")).join("decks/walk.deck"),
        PathBuf::from,
    );
    // Parsing reports every mistake with file:line:col.
    let deck = deck::parse_file(&path)?;

    // Frames 1 to 12, tiled 3 × 4 on A4, every frame sharing one scale.
    let opts = RenderOptions {
        frames: Some("1-12".parse()?),
        layout: Layout::Tile(Tile { cols: 3, rows: 4 }),
        ..RenderOptions::default()
    };
    let frames = render::render_frames(&deck, &opts)?;
    for f in &frames {
        for w in &f.warnings {
            eprintln!("warning: {w}");
        }
    }
    let sheets = render::compose(&frames, &opts)?;
    let sheet = sheets.first().ok_or("the deck drew nothing")?;

    std::fs::create_dir_all("out")?;
    let svg_text = svg::sheet_to_string(sheet, &SvgOptions::default());
    std::fs::write("out/walk-sheet.svg", svg_text)?;

    let image = preview::sheet_image(sheet, &PreviewOptions::default())?;
    std::fs::write("out/walk-sheet.png", preview::encode_png(&image)?)?;

    let strokes: usize = sheet.layers.iter().map(|l| l.lines.len()).sum();
    println!(
        "{} frames, {strokes} polylines → out/walk-sheet.svg, out/walk-sheet.png ({} x {} px)",
        frames.len(),
        image.width,
        image.height
    );
    Ok(())
}
