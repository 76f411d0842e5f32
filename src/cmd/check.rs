//! `ovoid check`: validate a deck and describe its figure.

use std::fmt::Write as _;
use std::path::PathBuf;

use anyhow::Result;
use clap::Args;

use ovoid::colour::Palette;
use ovoid::figure::Figure;
use ovoid::render::{Detail, FrameRange, FrameStream, RenderOptions};
use ovoid::script;

use super::progress::Progress;
use super::render::load_deck;

/// `ovoid check DECK`
#[derive(Debug, Args)]
pub struct CheckArgs {
    /// The deck file.
    pub deck: PathBuf,
    /// Only check these frames (1-based): A-B, A-, -B or A. The cards before
    /// them still run, since they pose the figure.
    #[arg(long, value_name = "A-B", allow_hyphen_values = true)]
    pub frames: Option<FrameRange>,
}

/// Run `ovoid check`: parse, build the figure, run every card and pose every
/// frame through the engine at low detail, so that every error a render
/// would meet is found here too. The frames are drawn one batch at a time
/// and only their warnings are counted, so memory stays the same however
/// many frames the deck makes; a long run shows its progress.
pub fn run(args: &CheckArgs, quiet: bool) -> Result<()> {
    let deck = load_deck(&args.deck)?;
    let figure = Figure::new(&deck)?;
    let count = script::frame_count(&deck);
    let opts = RenderOptions {
        detail: Detail::Points(16),
        frames: args.frames,
        ..RenderOptions::default()
    };
    // A deck `render` refuses (no `draw`, an empty file) is refused here
    // too, with the same message.
    let stream = FrameStream::new(&deck, &opts)?;
    let mut progress = Progress::new("checking", stream.len(), quiet);
    let mut warnings = 0usize;
    let t0 = std::time::Instant::now();
    // The colours drawn, in order of first use, with the ellipsoids drawn
    // in each (a name once).
    let mut palette = Palette::new();
    let mut painted: Vec<Vec<usize>> = Vec::new();
    for frame in stream.iter() {
        let frame = frame?;
        warnings += frame.warnings.len();
        if frame.frame.coloured() {
            for e in frame.drawn_ellipsoids() {
                let n = palette.see(frame.frame.colour(e));
                painted.resize(palette.len(), Vec::new());
                if !painted[n - 1].contains(&e) {
                    painted[n - 1].push(e);
                }
            }
        }
        progress.tick();
    }
    drop(progress);
    log::debug!(
        "posed and drew {} frame(s) at 16 points an outline in {:.1} ms",
        stream.len(),
        t0.elapsed().as_secs_f64() * 1e3
    );
    let mut out = String::new();
    let _ = writeln!(out, "{}: ok", args.deck.display());
    let _ = writeln!(out, "ellipsoids: {}", figure.ellipsoids().len());
    for (i, e) in figure.ellipsoids().iter().enumerate() {
        let _ = writeln!(
            out,
            "  {:>3} {:<14} axes {:>8.3} {:>8.3} {:>8.3}   centre {:>9.3} {:>9.3} {:>9.3}",
            i + 1,
            e.name,
            e.axes.x,
            e.axes.y,
            e.axes.z,
            e.centre.x,
            e.centre.y,
            e.centre.z
        );
    }
    let _ = writeln!(out, "joints: {}", figure.joints().len());
    for (i, j) in figure.joints().iter().enumerate() {
        let [a, b] = j.ellipsoids;
        let _ = writeln!(
            out,
            "  {:>3} {:<14} {} – {}   at {:>9.3} {:>9.3} {:>9.3}",
            i + 1,
            j.name,
            figure.ellipsoids()[a].name,
            figure.ellipsoids()[b].name,
            j.position.x,
            j.position.y,
            j.position.z
        );
    }
    if script::has_colour(&deck.actions) {
        let _ = writeln!(
            out,
            "colours: {} (pens in order of first use)",
            palette.len()
        );
        for (i, (colour, ellipsoids)) in palette.colours().iter().zip(&painted).enumerate() {
            let names: Vec<&str> = ellipsoids
                .iter()
                .map(|&e| figure.ellipsoids()[e].name.as_str())
                .collect();
            let _ = writeln!(out, "  {:>3} {colour}  {}", i + 1, names.join(", "));
        }
    }
    let _ = writeln!(out, "frames: {count}");
    for a in script::animate_blocks(&deck) {
        let last = a.first.saturating_add(a.block.frames - 1);
        let _ = write!(
            out,
            "  animate {}: frames {}-{last}",
            a.span.file_line(),
            a.first
        );
        if a.runs > 1 {
            let _ = write!(out, ", then {} more times", a.runs - 1);
        }
        // The sequences it calls, in order of first call, with how often.
        let mut calls: Vec<(&str, usize)> = Vec::new();
        for c in &a.block.calls {
            match calls.iter_mut().find(|(n, _)| *n == c.name) {
                Some((_, times)) => *times += 1,
                None => calls.push((&c.name, 1)),
            }
        }
        if !calls.is_empty() {
            let listed: Vec<String> = calls
                .iter()
                .map(|&(name, times)| match times {
                    1 => name.to_string(),
                    t => format!("{name} ({t} times)"),
                })
                .collect();
            let _ = write!(out, "; calls {}", listed.join(", "));
        }
        let _ = writeln!(out);
    }
    if args.frames.is_some() {
        let (first, last) = stream.range();
        let _ = writeln!(
            out,
            "checked: frames {first}-{last} ({} frames)",
            stream.len()
        );
    }
    if warnings > 0 {
        let _ = writeln!(out, "warnings: {warnings} (run `ovoid render` to see them)");
    }
    print!("{out}");
    Ok(())
}
