//! `ovoid preview`: see a deck before plotting it — a contact sheet or an
//! animation as PNG, optionally with the pen-up travel drawn over it.

use std::fs;
use std::path::{Path, PathBuf};

use anyhow::{Context as _, Result};
use clap::Args;
use glam::DVec2;

use ovoid::device::{DeviceProfile, JobOptions};
use ovoid::geom::Rect;
use ovoid::output::files::{self, OutputFile};
use ovoid::output::preview::{self, ApngEncoder, Image, PreviewOptions, travel};
use ovoid::page::{Sheet, Tile};
use ovoid::render::{self, Detail, Layout};
use ovoid::script;

use super::render::{DeviceArgs, DrawArgs, load_deck, numbered, report_warnings};
use super::{UsageError, devices};

/// `ovoid preview INPUT [-o OUT] …`
#[derive(Debug, Args)]
#[command(after_help = "Examples:\n  \
    ovoid preview decks/walk.deck -o walk.png                every frame on one picture\n  \
    ovoid preview decks/walk.deck -o walk.apng               the animation, 12 frames a second\n  \
    ovoid preview decks/walk.deck --frames 5 --travel -o t.png   pen-up moves and drawing order\n  \
    ovoid preview out/walk-0001.svg -o walk-1.png            any SVG, as it is\n  \
    ovoid preview optimized.svg --travel -o t.png            an SVG's pen-up travel\n\n\
    Digits on the picture are drawn as seven-segment strokes (the renderer has no fonts).")]
pub struct PreviewArgs {
    /// The deck to draw, or an SVG file (ending in .svg): rendered as it is,
    /// or with --travel or --device read as polylines (an `ovoid optimize`
    /// result, say).
    pub input: PathBuf,
    /// Where to write: OUT.png for a picture, OUT.apng for the animation
    /// (implies --animate), or - for standard output. Default: the input's
    /// name in the current directory, with .png (.apng with --animate).
    #[arg(short, long, value_name = "OUT")]
    pub output: Option<PathBuf>,
    /// Resolution in dots per inch (96: one pixel per CSS pixel; 24 for a thumbnail).
    #[arg(long, value_name = "DPI", default_value_t = 96.0)]
    pub dpi: f64,
    /// Write an animated PNG (APNG), one image per frame, instead of a contact sheet.
    #[arg(long)]
    pub animate: bool,
    /// Frames a second of the animation.
    #[arg(long, value_name = "N", default_value_t = 12, value_parser = clap::value_parser!(u16).range(1..=100))]
    pub fps: u16,
    /// Draw the pen-up moves dashed in red, from the pen's home at the
    /// paper's lower-left corner (with --device, the plotter's own moves), and
    /// number the lines in drawing order (blue digits).
    #[arg(long)]
    pub travel: bool,
    /// Stroke width of the drawing, mm (default: 0.3 mm or one pixel, whichever is thicker).
    #[arg(long, value_name = "MM")]
    pub stroke_width: Option<f64>,
    #[command(flatten)]
    pub draw: DrawArgs,
    /// Show what a plotter would draw: the job is run through the simulated
    /// plotter and the picture drawn from its recorded motion, with the
    /// estimated plot time in the corner.
    #[command(flatten, next_help_heading = "Plotter (what --device would draw)")]
    pub target: DeviceArgs,
}

/// Whether `path` ends in `.ext` (any case).
fn has_ext(path: &Path, ext: &str) -> bool {
    path.extension()
        .is_some_and(|e| e.eq_ignore_ascii_case(ext))
}

/// How many of a deck's `total` frames `range` selects.
fn selected(total: u64, range: Option<render::FrameRange>) -> usize {
    let total = usize::try_from(total).unwrap_or(usize::MAX);
    match range {
        None => total,
        Some(r) => {
            let last = r.last.map_or(total, |l| l.min(total));
            last.saturating_add(1).saturating_sub(r.first)
        }
    }
}

impl PreviewArgs {
    fn preview_options(&self) -> Result<PreviewOptions> {
        if !(self.dpi.is_finite() && (1.0..=2400.0).contains(&self.dpi)) {
            return Err(UsageError(format!(
                "--dpi must be a number from 1 to 2400, not {}",
                self.dpi
            ))
            .into());
        }
        if let Some(w) = self.stroke_width.filter(|w| !(w.is_finite() && *w > 0.0)) {
            return Err(UsageError(format!(
                "--stroke-width must be a positive number of mm, not {w}"
            ))
            .into());
        }
        Ok(PreviewOptions {
            dpi: self.dpi,
            stroke_width: self.stroke_width,
            travel: self.travel,
            note: None,
            layer_colours: Vec::new(),
        })
    }

    fn animate(&self) -> bool {
        self.animate || self.output.as_deref().is_some_and(|o| has_ext(o, "apng"))
    }

    /// The output path: as given (with .png or .apng added when it has no
    /// extension and names nothing yet: `/dev/null` stays itself), or the
    /// input's name.
    fn output(&self, animate: bool) -> PathBuf {
        let ext = if animate { "apng" } else { "png" };
        match &self.output {
            Some(o)
                if o.as_os_str() == "-"
                    || o.extension().is_some()
                    || (o.exists() && !o.is_dir()) =>
            {
                o.clone()
            }
            Some(o) => {
                let mut s = o.as_os_str().to_owned();
                s.push(format!(".{ext}"));
                PathBuf::from(s)
            }
            None => PathBuf::from(self.input.file_stem().unwrap_or_default()).with_extension(ext),
        }
    }
}

/// The contact sheet's grid: a quick pass at 16 points an outline finds the
/// frames' extent, and the grid that draws them largest on the paper wins.
fn contact_layout(deck: &ovoid::deck::Deck, opts: &render::RenderOptions) -> Result<Tile> {
    let n = selected(script::frame_count(deck), opts.frames);
    let quick = render::RenderOptions {
        detail: Detail::Points(16),
        ..opts.clone()
    };
    let frames = render::render_frames(deck, &quick)?;
    let bounds = frames
        .iter()
        .flat_map(|f| &f.drawing.runs)
        .filter_map(|r| r.line.bounds())
        .reduce(Rect::union);
    let area = opts
        .paper
        .inset(opts.margin)
        .map_err(render::RenderError::from)?;
    Ok(preview::best_tile(n, bounds, area, opts.gap))
}

/// Run `ovoid preview`.
pub fn run(args: &PreviewArgs) -> Result<()> {
    let style = args.preview_options()?;
    let animate = args.animate();
    let out = args.output(animate);
    if has_ext(&args.input, "svg") {
        return preview_svg(args, &style, &out, animate);
    }
    let deck = load_deck(&args.input)?;
    let mut opts = args.draw.options()?;
    let profile = load_profile(args)?;
    if let Some(profile) = &profile {
        // Exactly as `render --device` lays it out: inside the pen's reach.
        opts = render::fit_to_device(&opts, profile)?;
    }
    match opts.layout {
        Layout::PerFrame if !animate => opts.layout = Layout::Tile(contact_layout(&deck, &opts)?),
        Layout::PerFrame => {}
        _ if animate => {
            return Err(UsageError(
                "an animation shows one frame at a time: drop --layers and --tile, or drop --animate"
                    .to_string(),
            )
            .into());
        }
        _ => {}
    }
    let frames = render::render_frames(&deck, &opts)?;
    report_warnings(&frames);
    let sheets = render::compose(&frames, &opts)?;
    // The pictures are drawn and encoded one at a time: only the one being
    // encoded is held as pixels.
    let mut size = None;
    let files = if animate {
        let mut apng: Option<ApngEncoder> = None;
        draw_sheets(&sheets, profile.as_ref(), args, &style, |img| {
            let mut enc = match apng.take() {
                Some(enc) => enc,
                None => ApngEncoder::new(img.width, img.height, sheets.len(), args.fps)?,
            };
            size.get_or_insert((img.width, img.height));
            enc.add(&img)?;
            apng = Some(enc);
            Ok(())
        })?;
        let apng = apng.ok_or(preview::PreviewError::NoFrames)?;
        vec![OutputFile {
            path: out.clone(),
            bytes: apng.finish()?,
        }]
    } else {
        if out.as_os_str() == "-" && sheets.len() > 1 {
            return Err(UsageError(format!(
                "{} pictures cannot all go to standard output: use a larger --tile, or -o OUT.png",
                sheets.len()
            ))
            .into());
        }
        let single = sheets.len() == 1;
        let mut files = Vec::with_capacity(sheets.len());
        draw_sheets(&sheets, profile.as_ref(), args, &style, |img| {
            size.get_or_insert((img.width, img.height));
            files.push(OutputFile {
                path: if single {
                    out.clone()
                } else {
                    numbered(&out, files.len() + 1, "png")
                },
                bytes: preview::encode_png(&img)?,
            });
            Ok(())
        })?;
        files
    };
    files::write_all(&files)?;
    announce(&files, size, &format!("{} frame(s)", frames.len()));
    Ok(())
}

/// The sheets as the simulated `profile` draws them, each with its plot
/// time, given to `each` one at a time; the total time and distances are
/// printed too.
fn plotted_images(
    sheets: &[Sheet],
    profile: &DeviceProfile,
    job: &JobOptions,
    style: &PreviewOptions,
    mut each: impl FnMut(Image) -> Result<()>,
) -> Result<()> {
    let (mut time, mut down, mut up) = (0.0, 0.0, 0.0);
    let (mut changes, mut change_s, mut by_operator) = (0, 0.0, false);
    for sheet in sheets {
        let plot = preview::device::simulate_sheet(sheet, profile, job)?;
        for e in &plot.device_errors {
            log::warn!("the simulated {} reported {e}", profile.model);
        }
        time += plot.time_s;
        down += plot.pen_down_mm;
        up += plot.pen_up_mm;
        changes += plot.pen_changes;
        change_s += plot.pen_change_s;
        by_operator |= plot.by_operator;
        each(preview::device::plot_image(&plot, style)?)?;
    }
    let each = if sheets.len() > 1 { " in all" } else { "" };
    // A coloured job's pen changes, and what they take.
    let pens = if by_operator {
        format!(
            ", {changes} pen change(s) by the operator: {change_s:.0} s parking, and their own time"
        )
    } else if changes > 1 {
        format!(", {changes} pen changes: {change_s:.0} s")
    } else {
        String::new()
    };
    log::info!(
        "{}: estimated plot time {}{each} (pen down {down:.0} mm, pen up {up:.0} mm{pens})",
        profile.model,
        preview::device::clock(time)
    );
    Ok(())
}

/// The device profile `--device` names (with `--devices DIR` loaded).
fn load_profile(args: &PreviewArgs) -> Result<Option<DeviceProfile>> {
    let Some(name) = &args.target.device else {
        return Ok(None);
    };
    let registry = devices::registry(args.target.devices.as_deref())?;
    Ok(Some(registry.get(name)?.clone()))
}

/// The pictures of `sheets`, given to `each` one at a time: as drawn, or
/// as the simulated plotter draws them; with --travel, the pen-up distance
/// is printed too (before the first picture).
fn draw_sheets(
    sheets: &[Sheet],
    profile: Option<&DeviceProfile>,
    args: &PreviewArgs,
    style: &PreviewOptions,
    mut each: impl FnMut(Image) -> Result<()>,
) -> Result<()> {
    if let Some(profile) = profile {
        let job = JobOptions {
            clip: args.target.clip,
            pen_per_layer: args.target.pen_per_layer,
            pens: args.target.pens.clone().unwrap_or_default(),
            swap_pens: args.target.swap_pens,
            ..JobOptions::default()
        };
        return plotted_images(sheets, profile, &job, style, each);
    }
    if style.travel {
        let (mut length, mut moves) = (0.0, 0);
        for sheet in sheets {
            let m = travel::pen_up_moves(sheet.lines(), DVec2::ZERO);
            length += travel::total_length(&m);
            moves += m.len();
        }
        log::info!("pen-up travel: {length:.0} mm in {moves} moves, from the lower-left corner");
    }
    for sheet in sheets {
        each(preview::sheet_image(sheet, style)?)?;
    }
    Ok(())
}

/// Render an SVG file: as it is, or, with --travel or --device, read as
/// polylines (curves flattened to --tolerance) and drawn like a deck's sheet.
fn preview_svg(
    args: &PreviewArgs,
    style: &PreviewOptions,
    out: &Path,
    animate: bool,
) -> Result<()> {
    if animate {
        return Err(
            UsageError("an SVG file is one picture: --animate needs a deck".to_string()).into(),
        );
    }
    let shown = args.input.display();
    let img = if args.travel || args.target.device.is_some() {
        let sheet = super::optimize::read_svg_input(&args.input, args.draw.tolerance)?;
        let profile = load_profile(args)?;
        let mut drawn = None;
        draw_sheets(
            std::slice::from_ref(&sheet),
            profile.as_ref(),
            args,
            style,
            |img| {
                drawn = Some(img);
                Ok(())
            },
        )?;
        drawn.context("no picture was drawn")?
    } else {
        let data = fs::read(&args.input)
            .map_err(|e| anyhow::anyhow!("cannot read {shown}: {e}; check the path"))?;
        preview::rasterize_svg(&data, style.dpi).with_context(|| format!("{shown}"))?
    };
    let files = [OutputFile {
        path: out.to_path_buf(),
        bytes: preview::encode_png(&img)?,
    }];
    files::write_all(&files)?;
    announce(&files, Some((img.width, img.height)), &shown.to_string());
    Ok(())
}

/// Say what was written (on standard error, unless it went to standard output).
fn announce(files: &[OutputFile], size: Option<(u32, u32)>, what: &str) {
    let Some(first) = files.first() else { return };
    if first.path.as_os_str() == "-" {
        return;
    }
    let size = size
        .map(|(w, h)| format!(" ({w} x {h} px)"))
        .unwrap_or_default();
    let more = match files.len() {
        1 => String::new(),
        n => format!(" … and {} more", n - 1),
    };
    log::info!("{what} → {}{size}{more}", first.path.display());
}

#[cfg(test)]
mod tests {
    use super::*;
    use ovoid::render::FrameRange;

    #[test]
    fn frames_selected_by_a_range() {
        let r = |s: &str| Some(s.parse::<FrameRange>().unwrap());
        assert_eq!(selected(8, None), 8);
        assert_eq!(selected(8, r("3-5")), 3);
        assert_eq!(selected(8, r("6-")), 3);
        assert_eq!(selected(8, r("9-")), 0);
        assert_eq!(selected(0, None), 0);
    }
}
