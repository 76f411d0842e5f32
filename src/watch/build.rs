//! One build of the watched deck: read it (and its includes), draw every
//! frame as `render` does, and keep each frame's SVG — the text `render`
//! writes for it — with the numbers and the pen-up travel the page shows.
//! A deck with errors gives them located, with the line each is on.

use std::path::{Path, PathBuf};
use std::time::Instant;

use glam::DVec2;
use serde::Serialize;

use ovoid::colour::Palette;
use ovoid::deck::{self, DeckError};
use ovoid::device::{DeviceProfile, JobOptions};
use ovoid::geom::Rect;
use ovoid::output::preview::{device as plotted, travel};
use ovoid::output::svg::{self, SvgOptions};
use ovoid::page::{PageMap, Scaling, Sheet};
use ovoid::render::{self, Detail, Layout, RenderError, RenderOptions};

use super::files::Recording;

/// What stays the same from build to build: the deck, how to draw it, and
/// the plotter (if any) whose plot time is estimated.
#[derive(Debug, Clone)]
pub struct Setup {
    /// The deck file, as the user named it.
    pub deck: PathBuf,
    /// The render options (fitted to the device's reach when there is one).
    pub opts: RenderOptions,
    /// The SVG style, as `render`'s flags give it.
    pub svg: SvgOptions,
    /// The plotter and its job options.
    pub device: Option<(DeviceProfile, JobOptions)>,
}

/// One frame's numbers.
#[derive(Debug, Clone, Serialize)]
pub struct FrameInfo {
    /// The frame's number in the deck (1-based).
    pub index: usize,
    /// Polylines drawn.
    pub lines: usize,
    /// Pen-down length, mm (with a device, as the simulated device drew it).
    pub pen_down_mm: f64,
    /// Pen-up length, mm (from the pen's home; with a device, its own moves).
    pub pen_up_mm: f64,
    /// Estimated plot time on the device, seconds.
    pub time_s: Option<f64>,
}

/// A frame as the page gets it.
#[derive(Debug, Clone)]
pub struct Frame {
    /// Its numbers.
    pub info: FrameInfo,
    /// The SVG `render` writes for it.
    pub svg: String,
    /// Its pen-up moves and where each line starts, in the SVG's
    /// coordinates (mm, y down), as JSON.
    pub travel: String,
}

/// A located problem with the deck, as the page shows it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Problem {
    /// The file, as the user named it (`None` for a problem of the whole deck).
    pub file: Option<String>,
    /// 1-based line (0: none).
    pub line: u32,
    /// 1-based column, in characters (0: none).
    pub col: u32,
    /// What is wrong.
    pub message: String,
    /// A suggestion.
    pub help: Option<String>,
    /// The text of the line, when it could be read.
    pub source: Option<String>,
}

/// A build that drew every frame.
#[derive(Debug, Clone)]
pub struct Built {
    /// The frames, in order.
    pub frames: Vec<Frame>,
    /// Warnings of the engine and of the simulated plotter, each once.
    pub warnings: Vec<String>,
    /// How long the build took, ms.
    pub elapsed_ms: f64,
}

/// How a build ended.
#[derive(Debug)]
pub enum Outcome {
    /// Every frame drawn.
    Built(Built),
    /// The deck has errors (or cannot be drawn): what to show.
    Failed(Vec<Problem>),
    /// A newer save came first: nothing to show.
    Cancelled,
}

/// A build's outcome and the files the deck was read from (to follow,
/// whatever the outcome).
#[derive(Debug)]
pub struct Build {
    /// How it ended.
    pub outcome: Outcome,
    /// The deck file and every file it included (or tried to).
    pub files: Vec<PathBuf>,
}

/// Build the deck; `cancelled` is asked between frames and stops the build
/// when it says so.
pub fn build(setup: &Setup, cancelled: &dyn Fn() -> bool) -> Build {
    let t0 = Instant::now();
    let rec = Recording::default();
    let parsed = parse(&setup.deck, &rec);
    let mut files = rec.paths();
    if files.is_empty() {
        files.push(setup.deck.clone());
    }
    let outcome = match parsed {
        Err(e) => Outcome::Failed(deck_problems(&e, &rec)),
        Ok(deck) => match draw(&deck, setup, cancelled) {
            Ok(Some(mut built)) => {
                built.elapsed_ms = t0.elapsed().as_secs_f64() * 1e3;
                Outcome::Built(built)
            }
            Ok(None) => Outcome::Cancelled,
            Err(e) => Outcome::Failed(render_problems(&e, &rec)),
        },
    };
    Build { outcome, files }
}

/// Parse the deck at `path` as `ovoid render` does, through `rec`.
fn parse(path: &Path, rec: &Recording) -> Result<deck::Deck, DeckError> {
    use ovoid::deck::SourceLoader as _;
    match rec.load(path) {
        // The same parse as `deck::parse_file`, whose loader is the file system's.
        Ok(text) => deck::parse_str(&text, &path.to_string_lossy(), rec),
        // Its message for a deck that cannot be read.
        Err(_) => deck::parse_file(path),
    }
}

/// Every frame drawn and written as SVG; `None` when cancelled.
fn draw(
    deck: &deck::Deck,
    setup: &Setup,
    cancelled: &dyn Fn() -> bool,
) -> Result<Option<Built>, RenderError> {
    let opts = &setup.opts;
    let Some(stream) = settled(deck, opts, cancelled)? else {
        return Ok(None);
    };
    let Some(frames) = stream.hold_unless(cancelled)? else {
        return Ok(None);
    };
    let mut warnings = Vec::new();
    for f in &frames {
        for w in &f.warnings {
            let w = w.to_string();
            if !warnings.contains(&w) {
                warnings.push(w);
            }
        }
    }
    let map = render::held_page_map(&frames, opts)?;
    let mut out = Vec::with_capacity(frames.len());
    // The colours numbered in order of first use over the frames, as
    // `render` numbers them for its files.
    let mut palette = Palette::new();
    for frame in &frames {
        if cancelled() {
            return Ok(None);
        }
        let sheet = render::frame_sheet(frame, &map, opts, &mut palette);
        let sheet = render::optimize_sheets(vec![sheet.clone()], opts)
            .0
            .into_iter()
            .next()
            .unwrap_or(sheet);
        out.push(frame_out(frame.frame.index, &sheet, setup, &mut warnings)?);
    }
    Ok(Some(Built {
        frames: out,
        warnings,
        elapsed_ms: 0.0,
    }))
}

/// The frames to draw, with the points per outline settled as
/// [`render::FrameStream::held`] settles them; `None` when cancelled. For
/// a tolerance on a fitted page that takes a first pass over every frame
/// (at 64 points, to find the drawing's extent): made here frame by frame,
/// so that a newer save stops it too, and given to the stream as the scale
/// it finds.
fn settled<'a>(
    deck: &'a deck::Deck,
    opts: &RenderOptions,
    cancelled: &dyn Fn() -> bool,
) -> Result<Option<render::FrameStream<'a>>, RenderError> {
    let plan = render::FrameStream::plan(deck, opts)?;
    plan.check_held()?;
    if !matches!(
        (opts.detail, opts.scaling, opts.layout),
        (Detail::ToleranceMm(_), Scaling::Fit, Layout::PerFrame)
    ) {
        return Ok(Some(plan.settle(opts)?));
    }
    let mut bounds: Option<Rect> = None;
    for frame in plan.iter() {
        if cancelled() {
            return Ok(None);
        }
        for b in frame?.drawing.runs.iter().filter_map(|r| r.line.bounds()) {
            bounds = Some(bounds.map_or(b, |u| u.union(b)));
        }
    }
    let area = opts.paper.inset(opts.margin)?;
    let scale = PageMap::new(bounds, area, Scaling::Fit)?.scale;
    let fixed = RenderOptions {
        scaling: Scaling::Scale(scale),
        ..opts.clone()
    };
    Ok(Some(plan.settle(&fixed)?))
}

/// A frame's SVG, numbers and travel.
fn frame_out(
    index: usize,
    sheet: &Sheet,
    setup: &Setup,
    warnings: &mut Vec<String>,
) -> Result<Frame, RenderError> {
    let drawn: Vec<_> = sheet.lines().filter(|l| l.points.len() > 1).collect();
    let pen_down: f64 = drawn.iter().map(|l| l.length()).sum();
    let (moves, starts, pen_down, pen_up, time_s) = match &setup.device {
        Some((profile, job)) => {
            let plot = plotted::simulate_sheet(sheet, profile, job)?;
            for e in &plot.device_errors {
                let w = format!("the simulated {} reported {e}", profile.model);
                if !warnings.contains(&w) {
                    warnings.push(w);
                }
            }
            // What the device draws, rounded to its units, is what counts.
            (
                plot.moves,
                plot.starts,
                plot.pen_down_mm,
                plot.pen_up_mm,
                Some(plot.time_s),
            )
        }
        None => {
            let moves = travel::pen_up_moves(drawn.iter().copied(), DVec2::ZERO);
            let starts = moves.iter().map(|m| m.to).collect();
            let up = travel::total_length(&moves);
            (moves, starts, pen_down, up, None)
        }
    };
    let h = sheet.paper.height;
    let flip = |p: DVec2| [round3(p.x), round3(h - p.y)];
    let travel = serde_json::json!({
        "moves": moves
            .iter()
            .filter(|m| m.length() > 0.0)
            .map(|m| [flip(m.from), flip(m.to)])
            .collect::<Vec<_>>(),
        "starts": starts.iter().map(|&p| flip(p)).collect::<Vec<_>>(),
    })
    .to_string();
    Ok(Frame {
        info: FrameInfo {
            index,
            lines: drawn.len(),
            pen_down_mm: pen_down,
            pen_up_mm: pen_up,
            time_s,
        },
        svg: svg::sheet_to_string(sheet, &setup.svg),
        travel,
    })
}

/// `v` to 1 µm.
fn round3(v: f64) -> f64 {
    (v * 1000.0).round() / 1000.0
}

/// The device's hard-clip area on the paper, in SVG coordinates (x, y of
/// the top-left corner, width, height; mm).
pub fn clip_area(setup: &Setup) -> Option<[f64; 4]> {
    let (profile, job) = setup.device.as_ref()?;
    let r: Rect =
        ovoid::device::drawable_area(profile, &setup.opts.paper, job.paper.as_deref()).ok()?;
    let h = setup.opts.paper.height;
    Some([
        round3(r.min.x),
        round3(h - r.max.y),
        round3(r.max.x - r.min.x),
        round3(r.max.y - r.min.y),
    ])
}

/// The deck's diagnostics, each with its line's text.
fn deck_problems(e: &DeckError, rec: &Recording) -> Vec<Problem> {
    e.diagnostics
        .iter()
        .map(|d| {
            let file = d.span.file.to_string();
            Problem {
                source: source_line(rec, &file, d.span.line),
                file: Some(file),
                line: d.span.line,
                col: d.span.col,
                message: d.message.clone(),
                help: d.help.clone(),
            }
        })
        .collect()
}

/// A render error's lines, each located when it starts with
/// `file:line:col: ` (as the script's and the engine's errors do).
fn render_problems(e: &RenderError, rec: &Recording) -> Vec<Problem> {
    if let RenderError::Hidden(h) = e {
        let span = h.card();
        let file = span.file.to_string();
        return vec![Problem {
            source: source_line(rec, &file, span.line),
            file: Some(file),
            line: span.line,
            col: span.col,
            message: format!("frame {}: {}", h.frame(), h.message()),
            help: Some(h.help().to_string()),
        }];
    }
    e.to_string()
        .lines()
        .filter(|l| !l.trim().is_empty())
        .map(|line| located(line, rec))
        .collect()
}

/// One line of an error message, its place taken apart when it has one.
fn located(line: &str, rec: &Recording) -> Problem {
    let whole = || Problem {
        file: None,
        line: 0,
        col: 0,
        message: line.trim().trim_start_matches("error: ").to_string(),
        help: None,
        source: None,
    };
    let Some(end) = crate::cmd::located_prefix(line) else {
        return whole();
    };
    let mut parts = line[..end].rsplitn(3, ':');
    let (Some(col), Some(row), Some(file)) = (parts.next(), parts.next(), parts.next()) else {
        return whole();
    };
    let (Ok(col), Ok(row)) = (col.parse(), row.parse()) else {
        return whole();
    };
    let message = line[end + 2..]
        .trim_start_matches("error: ")
        .trim()
        .to_string();
    Problem {
        source: source_line(rec, file, row),
        file: Some(file.to_string()),
        line: row,
        col,
        message,
        help: None,
    }
}

/// Line `line` (1-based) of the file the parser knew as `file`.
fn source_line(rec: &Recording, file: &str, line: u32) -> Option<String> {
    let text = rec.text(file)?;
    let n = usize::try_from(line).ok()?.checked_sub(1)?;
    text.lines().nth(n).map(str::to_string)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn setup(deck: &Path) -> Setup {
        Setup {
            deck: deck.to_path_buf(),
            opts: RenderOptions::default(),
            svg: SvgOptions::default(),
            device: None,
        }
    }

    const BALL: &str = "ellipsoid ball 20 30 15\nview 0 0 400\nshift 0 0 400\ndraw\n\
                        rotate 30 y ball\ndraw\n";

    #[test]
    fn a_misspelt_card_is_located_with_its_line() {
        let dir = tempfile::tempdir().unwrap();
        let deck = dir.path().join("a.deck");
        std::fs::write(
            &deck,
            "ellipsoid ball 20 30 15\nview 0 0 400\nshfit 0 0 400\ndraw\n",
        )
        .unwrap();
        let b = build(&setup(&deck), &|| false);
        let Outcome::Failed(p) = b.outcome else {
            panic!("a deck with an unknown card builds: {:?}", b.outcome)
        };
        assert_eq!(p[0].file.as_deref(), Some(&*deck.to_string_lossy()));
        assert_eq!((p[0].line, p[0].col), (3, 1));
        assert!(p[0].message.contains("shfit"), "{:?}", p[0]);
        assert_eq!(p[0].source.as_deref(), Some("shfit 0 0 400"));
    }

    #[test]
    fn an_error_in_an_included_file_is_shown_with_that_files_line() {
        let dir = tempfile::tempdir().unwrap();
        let deck = dir.path().join("a.deck");
        std::fs::write(&deck, "include \"fig.deck\"\nview 0 0 400\ndraw\n").unwrap();
        std::fs::write(dir.path().join("fig.deck"), "ellipsoid ball 20 x 15\n").unwrap();
        let b = build(&setup(&deck), &|| false);
        assert!(b.files.iter().any(|f| f.ends_with("fig.deck")));
        let Outcome::Failed(p) = b.outcome else {
            panic!("a bad number builds")
        };
        assert!(p[0].file.as_deref().unwrap().ends_with("fig.deck"), "{p:?}");
        assert_eq!((p[0].line, p[0].col), (1, 19));
        assert_eq!(p[0].source.as_deref(), Some("ellipsoid ball 20 x 15"));
    }

    #[test]
    fn a_draw_before_view_is_located_at_the_draw_card() {
        let dir = tempfile::tempdir().unwrap();
        let deck = dir.path().join("a.deck");
        std::fs::write(&deck, "ellipsoid ball 20 30 15\ndraw\nview 0 0 400\n").unwrap();
        let Outcome::Failed(p) = build(&setup(&deck), &|| false).outcome else {
            panic!("draw before view builds")
        };
        assert_eq!((p[0].line, p[0].col), (2, 1), "{p:?}");
        assert_eq!(p[0].source.as_deref(), Some("draw"));
    }

    #[test]
    fn frames_are_the_svg_render_writes_and_a_cancel_stops_the_build() {
        let dir = tempfile::tempdir().unwrap();
        let deck = dir.path().join("a.deck");
        std::fs::write(&deck, BALL).unwrap();
        let Outcome::Built(b) = build(&setup(&deck), &|| false).outcome else {
            panic!("the ball does not build")
        };
        assert_eq!(b.frames.len(), 2);
        assert!(b.frames[0].svg.starts_with("<svg"));
        assert!(b.frames[0].info.lines >= 1 && b.frames[0].info.pen_down_mm > 0.0);
        assert!(matches!(
            build(&setup(&deck), &|| true).outcome,
            Outcome::Cancelled
        ));
    }
}
