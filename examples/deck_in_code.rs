//! A deck built in code: the figure and the script are strings, the
//! `include` is served from memory by a `MemoryLoader`, and the frames are
//! written as one SVG with each frame an Inkscape layer, to standard output.
//!
//! ```sh
//! cargo run --example deck_in_code > snowman.svg
//! ```

use std::error::Error;
use std::fmt::Write as _;

use ovoid::deck::{self, MemoryLoader};
use ovoid::output::svg::{self, SvgOptions};
use ovoid::render::{self, Layout, RenderOptions};

/// A snowman: three balls and a hat, joined in a column (units are cm).
const FIGURE: &str = "
ellipsoid base  30 28 30
ellipsoid belly 22 20 22
ellipsoid head  14 14 14
ellipsoid hat   10  8 10
joint waist base  0 26 0   belly 0 -18 0
joint neck  belly 0 18 0   head  0 -12 0
joint brim  head  0 12 0   hat   0  -6 0
";

fn main() -> Result<(), Box<dyn Error>> {
    // The script: stand the snowman on the ground in front of the eye, then
    // tip its head a little further in each of six frames.
    let mut script = String::from(
        "include \"snowman.deck\"\n\
         view 0 60 600\n\
         shift 0 0 600\n\
         ground\n\
         draw\n",
    );
    for _ in 0..5 {
        writeln!(script, "bend neck belly 6 z")?;
        writeln!(script, "draw")?;
    }

    // Includes are looked up relative to the deck's own name.
    let loader = MemoryLoader::new().with("snowman.deck", FIGURE);
    let deck = deck::parse_str(&script, "script.deck", &loader)?;

    let opts = RenderOptions {
        layout: Layout::Layers,
        ..RenderOptions::default()
    };
    let frames = render::render_frames(&deck, &opts)?;
    let sheets = render::compose(&frames, &opts)?;
    for sheet in &sheets {
        print!("{}", svg::sheet_to_string(sheet, &SvgOptions::default()));
    }
    eprintln!("{} frames, one layer each", frames.len());
    Ok(())
}
