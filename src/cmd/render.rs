//! `ovoid render`: a deck's frames as SVG pages or a JSON dump.

use std::path::{Path, PathBuf};

use anyhow::Result;
use clap::{Args, ValueEnum};

use ovoid::deck;
use ovoid::device::{DeviceProfile, JobOptions, PenMap, Protocol};
use ovoid::hidden::Method;
use ovoid::output::files::{self, OutputFile, StagedFiles};
use ovoid::output::{json, svg};
use ovoid::page::{Paper, Scaling, Tile};
use ovoid::render::{
    self, Detail, DeviceJob, DeviceRender, FrameRange, Layout, RenderOptions, RenderedFrame,
};

use super::UsageError;
use super::devices::registry;
use super::optimize::{OptimizeFlags, print_stats};
use super::progress::Progress;

/// Output formats of `render`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Format {
    /// SVG pages in mm: a file per frame, or one file with --layers or --tile.
    Svg,
    /// The JSON frame dump: posed ellipsoids and visible runs on the picture plane.
    Json,
    /// HP-GL for an HP-GL plotter (`--device`): a file per sheet, or one for a sheet feeder.
    Hpgl,
    /// G-code for a GRBL or Marlin plotter (`--device`): a file per sheet.
    Gcode,
}

/// Hidden-line methods.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum MethodArg {
    /// Exact: true perspective outlines, visibility along the eye rays,
    /// each visible run ending exactly where it is cut, and the creases where
    /// ellipsoids interpenetrate (unless --no-creases).
    Exact,
    /// The report's method: orthographic profile and z-parallel visibility
    /// test (it never draws creases).
    #[value(name = "1974")]
    Report1974,
}

impl From<MethodArg> for Method {
    fn from(m: MethodArg) -> Self {
        match m {
            MethodArg::Exact => Method::Exact,
            MethodArg::Report1974 => Method::Report1974,
        }
    }
}

/// Arguments shared by every command that draws a deck.
#[derive(Debug, Args)]
pub struct DrawArgs {
    /// Only these frames (1-based): A-B, A-, -B or A.
    #[arg(long, value_name = "A-B", allow_hyphen_values = true)]
    pub frames: Option<FrameRange>,
    /// Hidden-line method.
    #[arg(long, value_enum, default_value = "exact")]
    pub method: MethodArg,
    /// Leave out the creases (the curves where ellipsoids interpenetrate,
    /// drawn by the exact method; the 1974 method never draws them).
    #[arg(long)]
    pub no_creases: bool,
    /// Points on every outline (instead of --tolerance).
    #[arg(long, value_name = "N", conflicts_with = "tolerance", value_parser = clap::value_parser!(u32).range(3..=ovoid::hidden::MAX_POINTS as i64))]
    pub points: Option<u32>,
    /// Largest chord error of an outline on the page, in mm.
    #[arg(long, value_name = "MM", default_value_t = 0.05)]
    pub tolerance: f64,
    /// Paper: a4, a3, a5, letter, legal, tabloid (add -landscape to turn it), or WxHmm.
    #[arg(long, default_value = "a4")]
    pub paper: Paper,
    /// Margin around the drawing (and each tile), mm.
    #[arg(long, value_name = "MM", default_value_t = 10.0, value_parser = non_negative_mm)]
    pub margin: f64,
    /// Fixed scale in mm per model unit, the line of sight at the page centre
    /// (default: fit all frames to the page).
    #[arg(long, value_name = "MM_PER_UNIT")]
    pub scale: Option<f64>,
    /// One page with each frame an Inkscape layer.
    #[arg(long, conflicts_with = "tile")]
    pub layers: bool,
    /// A contact sheet: frames tiled COLSxROWS on each page.
    #[arg(long, value_name = "COLSxROWS")]
    pub tile: Option<Tile>,
    /// Keep the engine's order of the visible runs: no joining, reordering or
    /// simplifying for the pen.
    #[arg(long)]
    pub no_optimize: bool,
    #[command(flatten)]
    pub optimize: OptimizeFlags,
}

impl DrawArgs {
    /// The library's options for these arguments.
    pub fn options(&self) -> Result<RenderOptions> {
        if !(self.tolerance.is_finite() && self.tolerance > 0.0) {
            return Err(UsageError(format!(
                "--tolerance must be a positive number of mm, not {}",
                self.tolerance
            ))
            .into());
        }
        Ok(RenderOptions {
            method: self.method.into(),
            creases: !self.no_creases,
            detail: match self.points {
                Some(n) => Detail::Points(n as usize),
                None => Detail::ToleranceMm(self.tolerance),
            },
            frames: self.frames,
            paper: self.paper.clone(),
            margin: self.margin,
            scaling: self.scale.map_or(Scaling::Fit, Scaling::Scale),
            layout: match (self.layers, self.tile) {
                (true, _) => Layout::Layers,
                (false, Some(t)) => Layout::Tile(t),
                (false, None) => Layout::PerFrame,
            },
            optimize: if self.no_optimize {
                None
            } else {
                Some(self.optimize.options()?)
            },
            ..RenderOptions::default()
        })
    }
}

/// Arguments that choose a plotter.
#[derive(Debug, Args)]
pub struct DeviceArgs {
    /// The plotter profile (`ovoid devices` lists them).
    #[arg(long, short = 'd', value_name = "NAME")]
    pub device: Option<String>,
    /// Also load every `*.toml` profile in this directory.
    #[arg(long, value_name = "DIR")]
    pub devices: Option<PathBuf>,
    /// Clip the drawing exactly to the plotter's hard-clip area instead of
    /// refusing a drawing that does not fit.
    #[arg(long)]
    pub clip: bool,
    /// Draw each layer (each frame, with --layers or --tile) with the next
    /// pen in the carousel instead of pen 1 throughout.
    #[arg(long)]
    pub pen_per_layer: bool,
    /// For a deck with colour cards: which pen draws which colour, e.g.
    /// "#c82828=2,#1414c8=3"; colours left out take the free pens in order
    /// of first use.
    #[arg(long, value_name = "COLOUR=PEN,…")]
    pub pens: Option<PenMap>,
    /// More colours than the plotter has pens: the colours past its stalls
    /// share the last one, the job pausing for you to swap the pen in it.
    #[arg(long)]
    pub swap_pens: bool,
}

impl DeviceArgs {
    /// The job options these flags ask for.
    pub fn job_options(&self) -> JobOptions {
        JobOptions {
            clip: self.clip,
            pen_per_layer: self.pen_per_layer,
            pens: self.pens.clone().unwrap_or_default(),
            swap_pens: self.swap_pens,
            ..JobOptions::default()
        }
    }
}

/// A device job for the deck at `deck`, drawn as `draw` says: the
/// library's [`render::device_job`], with the deck read from its file and
/// the engine's warnings printed once the frames are drawn.
pub fn deck_job(
    deck: &Path,
    draw: &DrawArgs,
    profile: &DeviceProfile,
    job_options: &JobOptions,
) -> Result<DeviceJob> {
    let steps = DeviceRender::new(&draw.options()?, profile, job_options)?;
    let deck = load_deck(deck)?;
    let frames = steps.frames(&deck)?;
    report_warnings(&frames);
    Ok(steps.job(frames)?)
}

/// `ovoid render DECK [-o OUT] …`
#[derive(Debug, Args)]
pub struct RenderArgs {
    /// The deck file.
    pub deck: PathBuf,
    /// Where to write: a path stem for per-frame files (OUT-0001.svg …), a file
    /// for --layers, --tile or JSON, or - for standard output. Default: the
    /// deck's name in the current directory.
    #[arg(short, long, value_name = "OUT")]
    pub output: Option<PathBuf>,
    /// Output format.
    #[arg(long, value_enum, default_value = "svg")]
    pub format: Format,
    /// Stroke width in the SVG, mm.
    #[arg(long, value_name = "MM", default_value_t = 0.3)]
    pub stroke_width: f64,
    /// Print to standard error: per frame, the hidden-line engine's figures
    /// (ellipsoids, outline points, runs, visibility tests made, time); then
    /// the pen's figures (pen-down and pen-up length, lifts, polylines,
    /// points) before and after optimizing.
    #[arg(long)]
    pub stats: bool,
    #[command(flatten)]
    pub draw: DrawArgs,
    #[command(flatten)]
    pub target: DeviceArgs,
}

/// Parse a deck, with the file named in the error.
pub fn load_deck(path: &Path) -> Result<deck::Deck> {
    let t0 = std::time::Instant::now();
    let d = deck::parse_file(path)?;
    log::debug!(
        "read {}: {} ellipsoid(s), {} joint(s), {} action card(s), {} frame(s), in {:.1} ms",
        path.display(),
        d.ellipsoids.len(),
        d.joints.len(),
        d.actions.len(),
        ovoid::script::frame_count(&d),
        t0.elapsed().as_secs_f64() * 1e3
    );
    Ok(d)
}

/// Print each kind of engine warning once, at the first frame that has it,
/// with a count of the other frames that have it too.
pub(crate) fn report_warnings(frames: &[RenderedFrame]) {
    let mut warnings = Warnings::default();
    for f in frames {
        warnings.add(&f.warnings);
    }
    warnings.finish();
}

/// The engine's warnings, frame by frame: each kind printed at its first
/// frame, and at the end a count of the other frames that had it.
#[derive(Debug, Default)]
pub(crate) struct Warnings {
    kinds: Vec<(std::mem::Discriminant<ovoid::hidden::Warning>, usize)>,
}

impl Warnings {
    /// One frame's warnings.
    pub(crate) fn add(&mut self, warnings: &[ovoid::hidden::Warning]) {
        for w in warnings {
            let kind = std::mem::discriminant(w);
            match self.kinds.iter_mut().find(|(k, _)| *k == kind) {
                Some((_, n)) => *n += 1,
                None => {
                    log::warn!("{w}");
                    self.kinds.push((kind, 1));
                }
            }
        }
    }

    /// The counts of the repeated kinds.
    pub(crate) fn finish(self) {
        for (_, n) in self.kinds.into_iter().filter(|(_, n)| *n > 1) {
            log::warn!("… and the same warning for {} more frame(s)", n - 1);
        }
    }
}

/// One line per frame on standard error, and a total.
fn print_engine_stats(frames: &[RenderedFrame]) {
    let mut total = EngineTotal::default();
    for f in frames {
        total.add(f);
    }
    total.finish();
}

/// The engine's figures, printed a frame at a time, and their total.
#[derive(Debug, Default)]
struct EngineTotal {
    frames: usize,
    time: std::time::Duration,
}

impl EngineTotal {
    /// Print the frame's line.
    fn add(&mut self, f: &RenderedFrame) {
        let s = &f.stats;
        self.frames += 1;
        self.time += f.elapsed;
        eprintln!(
            "frame {}: {} ellipsoids, {} outline points, {} runs, {} crease runs ({} points), {} tests, {} transitions, {:.3} ms",
            f.frame.index,
            f.frame.ellipsoids.len(),
            s.points,
            s.runs,
            s.creases,
            s.crease_points,
            s.tests,
            s.transitions,
            f.elapsed.as_secs_f64() * 1e3
        );
    }

    /// Print the total.
    fn finish(self) {
        eprintln!(
            "{} frame(s): {:.3} ms in the hidden-line engine (summed over frames)",
            self.frames,
            self.time.as_secs_f64() * 1e3
        );
    }
}

/// `OUT` with `.ext` (unless it already has it).
pub(crate) fn with_ext(out: &Path, ext: &str) -> PathBuf {
    if out.extension().is_some_and(|e| e.eq_ignore_ascii_case(ext)) {
        out.to_path_buf()
    } else {
        let mut s = out.as_os_str().to_owned();
        s.push(format!(".{ext}"));
        PathBuf::from(s)
    }
}

/// `OUT-0001.ext`, `OUT-0002.ext`, … (an `.ext` already on OUT is dropped first).
pub(crate) fn numbered(out: &Path, n: usize, ext: &str) -> PathBuf {
    let stem = if out.extension().is_some_and(|e| e.eq_ignore_ascii_case(ext)) {
        out.with_extension("")
    } else {
        out.to_path_buf()
    };
    let mut s = stem.into_os_string();
    s.push(format!("-{n:04}.{ext}"));
    PathBuf::from(s)
}

/// Run `ovoid render`; `quiet` (`-q`) shows no progress.
pub fn run(args: &RenderArgs, quiet: bool) -> Result<()> {
    let opts = args.draw.options()?;
    if !(args.stroke_width.is_finite() && args.stroke_width > 0.0) {
        return Err(UsageError(format!(
            "--stroke-width must be a positive number of mm, not {}",
            args.stroke_width
        ))
        .into());
    }
    let out = args
        .output
        .clone()
        .unwrap_or_else(|| PathBuf::from(args.deck.file_stem().unwrap_or_default()));
    let stdout = out.as_os_str() == "-";
    if let Some(files) = device_files(args, &out)? {
        return finish(&files, stdout, None);
    }
    let deck = load_deck(&args.deck)?;
    if args.format == Format::Svg && opts.layout == Layout::PerFrame {
        let plan = render::FrameStream::plan(&deck, &opts)?;
        let passes = !plan.fits_in_memory() && opts.scaling == Scaling::Fit;
        if passes {
            log::info!(
                "{} frames: the page is fitted to all of them before the first file is written, \
                 which takes a while (--scale MM_PER_UNIT or --frames A-B avoid it)",
                plan.len()
            );
        }
        let mut progress = Progress::new("measuring", plan.len(), quiet || !passes);
        let stream = plan.settle_with(&opts, &mut || progress.tick())?;
        drop(progress);
        return frame_files(args, &opts, &stream, &out, stdout, quiet);
    }
    // Every other output holds all its frames at once: refused up front
    // when they are too many.
    let frames = render::render_frames(&deck, &opts)?;
    report_warnings(&frames);
    if args.stats {
        print_engine_stats(&frames);
    }
    let files = match args.format {
        Format::Hpgl | Format::Gcode => unreachable!("handled by device_files"),
        Format::Json => {
            let text = json::frames_to_string(frames.iter().map(|f| (&f.frame, &f.drawing)));
            let path = if stdout { out } else { with_ext(&out, "json") };
            vec![OutputFile {
                path,
                bytes: text.into_bytes(),
            }]
        }
        Format::Svg => {
            let (sheets, stats) = render::optimize_sheets(render::layout(&frames, &opts)?, &opts);
            if args.stats {
                print_stats(&stats);
            }
            if stdout && sheets.len() > 1 {
                return Err(UsageError(format!(
                    "{} pages cannot all go to standard output: use --layers, a larger --tile, or -o OUT",
                    sheets.len()
                ))
                .into());
            }
            let mut off = OffPaper::default();
            sheets.iter().for_each(|s| off.add(s));
            off.finish();
            let single = sheets.len() == 1;
            let numbers = file_numbers(&frames, opts.layout, sheets.len());
            sheets
                .iter()
                .zip(numbers)
                .map(|(sheet, n)| OutputFile {
                    path: output_path(&out, n, single, stdout, "svg"),
                    bytes: svg::sheet_to_string(sheet, &svg_style(args)).into_bytes(),
                })
                .collect()
        }
    };
    finish(&files, stdout, Some(frames.len()))
}

/// The drawing's reach past the paper's edges over every sheet written
/// (left, right, bottom, top, mm), said once as a warning at the end: with
/// a fixed `--scale` a drawing can be larger than its paper.
#[derive(Debug, Default)]
struct OffPaper {
    most: [f64; 4],
    paper: String,
}

impl OffPaper {
    fn add(&mut self, sheet: &ovoid::page::Sheet) {
        let o = sheet.off_paper();
        for (m, v) in self.most.iter_mut().zip(o) {
            *m = m.max(v);
        }
        self.paper = sheet.paper.name.clone();
    }

    /// Say it (once), if the drawing left the paper by more than 0.01 mm.
    fn finish(&self) {
        let sides = ["left", "right", "bottom", "top"];
        let past: Vec<String> = self
            .most
            .iter()
            .zip(sides)
            .filter(|(m, _)| **m > 0.01)
            .map(|(m, side)| format!("{m:.1} mm past the {side} edge"))
            .collect();
        if !past.is_empty() {
            log::warn!(
                "the drawing goes off the {} paper: {} (use a smaller --scale, or none to fit \
                 the drawing to the paper)",
                self.paper,
                past.join(", ")
            );
        }
    }
}

/// The SVG style `render`'s flags ask for.
fn svg_style(args: &RenderArgs) -> svg::SvgOptions {
    svg::SvgOptions {
        stroke_width: args.stroke_width,
        ..svg::SvgOptions::default()
    }
}

/// An SVG file per frame, each written as its frame is drawn (all of them
/// appear only once the last is written: [`StagedFiles`]). Frames that fit
/// in memory are drawn once and kept for the page's fit; more are drawn
/// once more to find the extent first, so that memory holds one batch of
/// frames and one sheet whatever the count.
fn frame_files(
    args: &RenderArgs,
    opts: &RenderOptions,
    stream: &render::FrameStream<'_>,
    out: &Path,
    stdout: bool,
    quiet: bool,
) -> Result<()> {
    if stdout && stream.len() > 1 {
        return Err(UsageError(format!(
            "{} pages cannot all go to standard output: use --layers, a larger --tile, or -o OUT",
            stream.len()
        ))
        .into());
    }
    let held = match stream.fits_in_memory().then(|| stream.hold()) {
        Some(Ok(frames)) => {
            report_warnings(&frames);
            if args.stats {
                print_engine_stats(&frames);
            }
            Some(frames)
        }
        // More points than memory holds: streamed after all.
        Some(Err(render::RenderError::TooManyPoints { .. })) | None => None,
        Some(Err(e)) => return Err(e.into()),
    };
    let map = match &held {
        Some(frames) => render::held_page_map(frames, opts)?,
        None => {
            let mut progress = Progress::new("fitting", stream.len(), quiet);
            stream.page_map_with(opts, &mut || progress.tick())?
        }
    };
    let mut progress = Progress::new("drawing", stream.len(), quiet || held.is_some());
    let streamed = held.is_none();
    let frames: Box<dyn Iterator<Item = Result<RenderedFrame, render::RenderError>>> = match held {
        Some(frames) => Box::new(frames.into_iter().map(Ok)),
        None => Box::new(stream.iter()),
    };
    let style = svg_style(args);
    let dir = numbered(out, 1, "svg");
    let mut staged = if stdout {
        None
    } else {
        Some(StagedFiles::new(dir.parent().unwrap_or(Path::new("")))?)
    };
    // The first file written, for the summary.
    let mut first: Option<PathBuf> = None;
    let mut warnings = Warnings::default();
    let mut off = OffPaper::default();
    let mut engine = EngineTotal::default();
    let mut layer_stats = Vec::new();
    let mut written = 0usize;
    let mut palette = ovoid::colour::Palette::new();
    for frame in frames {
        let frame = frame?;
        if streamed {
            warnings.add(&frame.warnings);
            if args.stats {
                engine.add(&frame);
            }
        }
        let sheet = render::frame_sheet(&frame, &map, opts, &mut palette);
        off.add(&sheet);
        let t_opt = std::time::Instant::now();
        let (mut sheets, stats) = render::optimize_sheets(vec![sheet], opts);
        log::debug!(
            "frame {}: {} run(s) drawn in {:.1} ms, optimized in {:.1} ms",
            frame.frame.index,
            frame.drawing.runs.len(),
            frame.elapsed.as_secs_f64() * 1e3,
            t_opt.elapsed().as_secs_f64() * 1e3
        );
        if args.stats {
            layer_stats.extend(stats);
        }
        let bytes = svg::sheet_to_string(&sheets.remove(0), &style).into_bytes();
        match &mut staged {
            Some(staged) => {
                let path = numbered(out, frame.frame.index, "svg");
                first.get_or_insert_with(|| path.clone());
                staged.add(&path, &bytes)?
            }
            None => files::write_all(&[OutputFile {
                path: out.to_path_buf(),
                bytes,
            }])?,
        }
        written += 1;
        progress.tick();
    }
    drop(progress);
    warnings.finish();
    off.finish();
    if args.stats {
        if streamed {
            engine.finish();
        }
        print_stats(&layer_stats);
    }
    if let Some(staged) = staged {
        let t_commit = std::time::Instant::now();
        staged.commit()?;
        log::debug!(
            "moved {written} file(s) into place in {:.1} ms",
            t_commit.elapsed().as_secs_f64() * 1e3
        );
        let more = match written {
            1 => String::new(),
            n => format!(" … and {} more", n - 1),
        };
        let first = first.unwrap_or(dir);
        log::info!("{written} frame(s) → {}{more}", first.display());
    }
    Ok(())
}

/// Where the output file numbered `n` goes: `out` itself for standard
/// output, `out` with extension `ext` when it is the only one, else
/// `OUT-000n.ext`.
fn output_path(out: &Path, n: usize, single: bool, stdout: bool, ext: &str) -> PathBuf {
    match () {
        _ if stdout => out.to_path_buf(),
        _ if single => with_ext(out, ext),
        _ => numbered(out, n, ext),
    }
}

/// The numbers of `files` output files: a page per frame is numbered by
/// its frame (frames count through the whole deck, so `--frames 7-9`
/// writes `-0007` to `-0009` and never overwrites the pages of other
/// frames); sheets of several frames (`--layers`, `--tile`) count from 1.
fn file_numbers(frames: &[RenderedFrame], layout: Layout, files: usize) -> Vec<usize> {
    if layout == Layout::PerFrame && frames.len() == files {
        frames.iter().map(|f| f.frame.index).collect()
    } else {
        (1..=files).collect()
    }
}

/// Write the files and say where they went.
fn finish(files: &[OutputFile], stdout: bool, frames: Option<usize>) -> Result<()> {
    let t0 = std::time::Instant::now();
    files::write_all(files)?;
    log::debug!(
        "wrote {} file(s), {} bytes, in {:.1} ms",
        files.len(),
        files.iter().map(|f| f.bytes.len()).sum::<usize>(),
        t0.elapsed().as_secs_f64() * 1e3
    );
    if !stdout {
        let first = files
            .first()
            .map(|f| f.path.display().to_string())
            .unwrap_or_default();
        let more = match files.len() {
            1 => String::new(),
            n => format!(" … and {} more", n - 1),
        };
        match frames {
            Some(n) => log::info!("{n} frame(s) → {first}{more}"),
            None => log::info!("→ {first}{more}"),
        }
    }
    Ok(())
}

/// For `--format hpgl|gcode`: the device's files, or `None` for other formats.
fn device_files(args: &RenderArgs, out: &Path) -> Result<Option<Vec<OutputFile>>> {
    let (ext, protocol) = match args.format {
        Format::Hpgl => ("hpgl", Protocol::Hpgl),
        Format::Gcode => ("gcode", Protocol::Gcode),
        Format::Svg | Format::Json => return Ok(None),
    };
    let Some(name) = &args.target.device else {
        return Err(UsageError(format!(
            "--format {ext} needs --device NAME (`ovoid devices` lists them)"
        ))
        .into());
    };
    let registry = registry(args.target.devices.as_deref())?;
    let profile = registry.get(name)?;
    if profile.protocol() != protocol {
        let speaks = profile.protocol().name();
        return Err(UsageError(format!(
            "device '{}' speaks {speaks}, not {ext}: use --format {speaks}",
            profile.name
        ))
        .into());
    }
    let DeviceJob {
        frames, stats, job, ..
    } = deck_job(&args.deck, &args.draw, profile, &args.target.job_options())?;
    if args.stats {
        print_engine_stats(&frames);
        print_stats(&stats);
    }
    let bytes = job.files();
    let stdout = out.as_os_str() == "-";
    if stdout && bytes.len() > 1 {
        return Err(UsageError(format!(
            "{} sheets cannot all go to standard output: use --layers, --tile, or -o OUT",
            bytes.len()
        ))
        .into());
    }
    log::info!(
        "{} frame(s) on {} sheet(s) for {} ({} strokes)",
        frames.len(),
        job.sheets.len(),
        profile.model,
        job.strokes,
    );
    let single = bytes.len() == 1;
    let numbers = file_numbers(&frames, args.draw.options()?.layout, bytes.len());
    Ok(Some(
        bytes
            .into_iter()
            .zip(numbers)
            .map(|(b, n)| OutputFile {
                path: output_path(out, n, single, stdout, ext),
                bytes: b,
            })
            .collect(),
    ))
}

/// A length in mm that may be zero but not negative (nor NaN or infinite).
fn non_negative_mm(text: &str) -> Result<f64, String> {
    let v: f64 = text
        .trim()
        .parse()
        .map_err(|_| format!("`{text}` is not a number of millimetres"))?;
    if v.is_finite() && v >= 0.0 {
        Ok(v)
    } else {
        Err(format!("a margin is 0 mm or more, not {text}"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn output_names() {
        assert_eq!(
            numbered(Path::new("out/walk"), 3, "svg"),
            PathBuf::from("out/walk-0003.svg")
        );
        assert_eq!(
            numbered(Path::new("walk.svg"), 12, "svg"),
            PathBuf::from("walk-0012.svg")
        );
        assert_eq!(
            with_ext(Path::new("a/b"), "json"),
            PathBuf::from("a/b.json")
        );
        assert_eq!(
            with_ext(Path::new("a/b.JSON"), "json"),
            PathBuf::from("a/b.JSON")
        );
    }
}
