//! The whole picture pipeline as one call: deck → frames → hidden-line
//! drawings → sheets of paper in millimetres.
//!
//! The binary's `render` command is a thin shell over [`render_frames`] and
//! [`compose`], and its device commands (`render --device`, `sim`, `plot`)
//! over [`device_job`] (or its steps, [`DeviceRender`]); library users get
//! the same behaviour.

use std::fmt;
use std::str::FromStr;

use rayon::prelude::*;

use crate::deck::Deck;
use crate::device::{self, DeviceError, DeviceProfile, Job, JobOptions};
use crate::geom::Rect;
use glam::DVec2;

use crate::hidden::{self, Drawing, EngineOptions, HiddenError, Method, Sampling, Warning};
use crate::optimize::{LayerStats, OptimizeOptions, PlotStats, optimize_sheet};
use crate::page::{Layer, PageError, PageMap, Paper, Scaling, Sheet, Tile};
use crate::script::{self, Frame, ScriptError};

/// Points per outline: a fixed count, or a chord tolerance on the page.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Detail {
    /// The same number of points on every outline (`--points N`).
    Points(usize),
    /// Enough points for a chord error of at most this many mm on the page
    /// (`--tolerance MM`, default 0.05).
    ToleranceMm(f64),
}

impl Default for Detail {
    fn default() -> Self {
        Detail::ToleranceMm(0.05)
    }
}

/// An inclusive range of 1-based frame numbers: `A-B`, `A-`, `-B` or `A`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FrameRange {
    /// The first frame wanted (1-based).
    pub first: usize,
    /// The last frame wanted, or `None` for all the rest.
    pub last: Option<usize>,
}

impl FrameRange {
    /// Whether frame `n` is in the range.
    pub fn contains(&self, n: usize) -> bool {
        n >= self.first && self.last.is_none_or(|l| n <= l)
    }
}

impl fmt::Display for FrameRange {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.last {
            Some(l) if l == self.first => write!(f, "{l}"),
            Some(l) => write!(f, "{}-{l}", self.first),
            None => write!(f, "{}-", self.first),
        }
    }
}

/// A frame range that is not `A-B`, `A-`, `-B` or `A` with 1 ≤ A ≤ B.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("bad frame range `{0}`: expected A-B, A-, -B or A with 1 <= A <= B")]
pub struct FrameRangeError(pub String);

impl FromStr for FrameRange {
    type Err = FrameRangeError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let bad = || FrameRangeError(s.to_string());
        let num = |t: &str| t.trim().parse::<usize>().map_err(|_| bad());
        let range = match s.split_once('-') {
            None => {
                let n = num(s)?;
                FrameRange {
                    first: n,
                    last: Some(n),
                }
            }
            Some((a, b)) if a.trim().is_empty() && b.trim().is_empty() => return Err(bad()),
            Some((a, b)) => FrameRange {
                first: if a.trim().is_empty() { 1 } else { num(a)? },
                last: if b.trim().is_empty() {
                    None
                } else {
                    Some(num(b)?)
                },
            },
        };
        if range.first == 0 || range.last.is_some_and(|l| l < range.first) {
            return Err(bad());
        }
        Ok(range)
    }
}

/// How frames are laid out on paper.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Layout {
    /// One sheet per frame.
    #[default]
    PerFrame,
    /// One sheet, each frame a layer on top of the others.
    Layers,
    /// Frames tiled in cells, as many sheets as needed.
    Tile(Tile),
}

/// Everything [`render_frames`] and [`compose`] need to know.
#[derive(Debug, Clone, PartialEq)]
pub struct RenderOptions {
    /// The hidden-line method.
    pub method: Method,
    /// Points per outline.
    pub detail: Detail,
    /// Which frames to draw (all when `None`).
    pub frames: Option<FrameRange>,
    /// The paper.
    pub paper: Paper,
    /// Margin all round the paper (and around each tile), mm.
    pub margin: f64,
    /// Gap between tiles, mm.
    pub gap: f64,
    /// Fit the frames to the page, or a fixed scale.
    pub scaling: Scaling,
    /// Sheets per frame, layers, or tiles.
    pub layout: Layout,
    /// Join, reorder and simplify each sheet's lines for the pen (`None`:
    /// keep the engine's order).
    pub optimize: Option<OptimizeOptions>,
}

impl Default for RenderOptions {
    fn default() -> Self {
        Self {
            method: Method::default(),
            detail: Detail::default(),
            frames: None,
            paper: Paper::new("a4", 210.0, 297.0),
            margin: 10.0,
            gap: 5.0,
            scaling: Scaling::Fit,
            layout: Layout::PerFrame,
            optimize: Some(OptimizeOptions::default()),
        }
    }
}

/// A frame with its visible runs.
#[derive(Debug, Clone, PartialEq)]
pub struct RenderedFrame {
    /// The posed frame.
    pub frame: Frame,
    /// Its visible runs on the picture plane.
    pub drawing: Drawing,
    /// What the engine warned about.
    pub warnings: Vec<Warning>,
    /// What the engine counted.
    pub stats: hidden::Stats,
    /// How long the engine took to draw the frame.
    pub elapsed: std::time::Duration,
}

/// Why a render failed.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// Running the deck's cards failed.
    #[error(transparent)]
    Script(Box<ScriptError>),
    /// A frame could not be drawn.
    #[error(transparent)]
    Hidden(#[from] HiddenError),
    /// The paper or layout is unusable.
    #[error(transparent)]
    Page(#[from] PageError),
    /// The drawing cannot be made ready for the device (its paper, its
    /// hard-clip area, its pens).
    #[error(transparent)]
    Device(#[from] DeviceError),
    /// The deck draws nothing (in the range asked for).
    #[error("{what}")]
    NoFrames {
        /// What is missing, in words.
        what: String,
    },
}

impl From<ScriptError> for RenderError {
    fn from(e: ScriptError) -> Self {
        RenderError::Script(Box::new(e))
    }
}

/// The rectangle a frame is fitted into: the paper less the margin, or
/// one tile cell.
fn drawing_area(opts: &RenderOptions) -> Result<Rect, PageError> {
    let area = opts.paper.inset(opts.margin)?;
    Ok(match opts.layout {
        Layout::Tile(t) => t.cells(area, opts.gap)[0],
        Layout::PerFrame | Layout::Layers => area,
    })
}

/// The union of every frame's visible runs on the picture plane.
fn union_bounds<'a>(drawings: impl IntoIterator<Item = &'a Drawing>) -> Option<Rect> {
    drawings
        .into_iter()
        .flat_map(|d| d.runs.iter())
        .filter_map(|r| r.line.bounds())
        .reduce(Rect::union)
}

/// Pose the deck's frames (those in range) and draw each with hidden lines
/// removed. With a tolerance in mm and a fitted scaling the scale depends
/// on the drawing, so a first pass at 64 points finds the extent and the
/// second pass uses the tolerance that extent gives.
///
/// ```
/// use ovoid::deck::{self, MemoryLoader};
/// use ovoid::render::{self, RenderOptions};
///
/// // Two balls, the front one hiding part of the other; two frames.
/// let deck = deck::parse_str(
///     "ellipsoid back 20 20 20\n\
///      ellipsoid front 12 12 12\n\
///      joint j back 0 0 -20 front 0 0 0\n\
///      view 0 0 300\n\
///      shift 0 0 300\n\
///      draw\n\
///      shift 5 0 0\n\
///      draw\n",
///     "balls.deck",
///     &MemoryLoader::new(),
/// )?;
/// let opts = RenderOptions::default();
/// let frames = render::render_frames(&deck, &opts)?;
/// assert_eq!(frames.len(), 2);
/// assert_eq!(frames[0].frame.index, 1);
/// assert!(!frames[0].drawing.runs.is_empty());
/// // On paper: one A4 sheet per frame, optimized for the pen.
/// let sheets = render::compose(&frames, &opts)?;
/// assert_eq!(sheets.len(), 2);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn render_frames(deck: &Deck, opts: &RenderOptions) -> Result<Vec<RenderedFrame>, RenderError> {
    let total = script::frame_count(deck);
    let mut frames = Vec::new();
    for frame in script::frames(deck)? {
        let frame = frame?;
        if opts.frames.is_none_or(|r| r.contains(frame.index)) {
            frames.push(frame);
        }
        if opts
            .frames
            .and_then(|r| r.last)
            .is_some_and(|l| frames.last().is_some_and(|f| f.index >= l))
        {
            break;
        }
    }
    if frames.is_empty() {
        let what = match opts.frames {
            _ if total == 0 => {
                "the deck has no `draw` card, so there is nothing to draw; add `draw` after the cards that pose the figure".to_string()
            }
            Some(r) => format!(
                "the deck has {total} frames; --frames {r} selects none of them: choose frames from 1 to {total}"
            ),
            None => "the deck draws no frames".to_string(),
        };
        return Err(RenderError::NoFrames { what });
    }
    let engine = |sampling| EngineOptions {
        method: opts.method,
        sampling,
        ..EngineOptions::default()
    };
    let sampling = match opts.detail {
        Detail::Points(n) => Sampling::Points(n),
        Detail::ToleranceMm(mm) => {
            let scale = match opts.scaling {
                Scaling::Scale(s) => s,
                Scaling::Fit => {
                    let coarse = frames
                        .par_iter()
                        .map(|f| {
                            hidden::render(f, &engine(Sampling::Points(64))).map(|r| r.drawing)
                        })
                        .collect::<Result<Vec<_>, _>>()?;
                    let map =
                        PageMap::new(union_bounds(&coarse), drawing_area(opts)?, Scaling::Fit)?;
                    map.scale
                }
            };
            // A 64-point polygon under-reaches the outline by at most 0.12 %,
            // so the fitted scale can only shrink: 1 % headroom keeps the
            // chord error within the tolerance asked for.
            Sampling::Tolerance(0.99 * mm / scale)
        }
    };
    // Frames are independent: drawn in parallel, collected in frame order
    // (the first error in frame order is the one returned).
    frames
        .into_par_iter()
        .map(|frame| {
            let start = std::time::Instant::now();
            let r = hidden::render(&frame, &engine(sampling))?;
            Ok(RenderedFrame {
                frame,
                drawing: r.drawing,
                warnings: r.warnings,
                stats: r.stats,
                elapsed: start.elapsed(),
            })
        })
        .collect()
}

/// Place rendered frames on sheets and, unless `opts.optimize` is `None`,
/// optimize each sheet for the pen: [`layout`] then [`optimize_sheets`].
pub fn compose(frames: &[RenderedFrame], opts: &RenderOptions) -> Result<Vec<Sheet>, RenderError> {
    Ok(optimize_sheets(layout(frames, opts)?, opts).0)
}

/// Optimize every layer of every sheet as `opts.optimize` says (the sheets
/// unchanged when it is `None`), with the statistics of each layer.
pub fn optimize_sheets(sheets: Vec<Sheet>, opts: &RenderOptions) -> (Vec<Sheet>, Vec<LayerStats>) {
    let Some(o) = &opts.optimize else {
        let stats = sheets
            .iter()
            .flat_map(|s| &s.layers)
            .map(|l| {
                let st = PlotStats::of(&l.lines, DVec2::ZERO);
                LayerStats {
                    name: l.name.clone(),
                    before: st,
                    after: st,
                }
            })
            .collect();
        return (sheets, stats);
    };
    let mut stats = Vec::new();
    let sheets = sheets
        .iter()
        .map(|sheet| {
            let (s, st) = optimize_sheet(sheet, o);
            stats.extend(st);
            s
        })
        .collect();
    (sheets, stats)
}

/// Place rendered frames on sheets: every frame shares one mapping (fitted
/// to the union of all frames, or the fixed scale), so an animation does not
/// jump from frame to frame. Per frame and with layers, each frame is a
/// layer of its own; a contact sheet is one layer, so that the pen's order
/// is planned across the whole sheet.
pub fn layout(frames: &[RenderedFrame], opts: &RenderOptions) -> Result<Vec<Sheet>, RenderError> {
    let area = drawing_area(opts)?;
    let bounds = union_bounds(frames.iter().map(|f| &f.drawing));
    let map = PageMap::new(bounds, area, opts.scaling)?;
    let layer = |f: &RenderedFrame, map: &PageMap| Layer {
        name: format!("frame {:04}", f.frame.index),
        lines: f
            .drawing
            .runs
            .iter()
            .map(|r| map.polyline(&r.line))
            .collect(),
    };
    let sheet = |layers| Sheet {
        paper: opts.paper.clone(),
        layers,
    };
    Ok(match opts.layout {
        Layout::PerFrame => frames.iter().map(|f| sheet(vec![layer(f, &map)])).collect(),
        Layout::Layers => vec![sheet(frames.iter().map(|f| layer(f, &map)).collect())],
        Layout::Tile(t) => {
            let cells = t.cells(opts.paper.inset(opts.margin)?, opts.gap);
            frames
                .chunks(cells.len())
                .map(|chunk| {
                    let lines = chunk
                        .iter()
                        .zip(&cells)
                        .flat_map(|(f, cell)| {
                            // Same scale in every cell; the first cell's offset moved to this one.
                            let moved = PageMap {
                                scale: map.scale,
                                offset: map.offset + (cell.min - area.min),
                            };
                            layer(f, &moved).lines
                        })
                        .collect();
                    let (first, last) = (chunk[0].frame.index, chunk[chunk.len() - 1].frame.index);
                    sheet(vec![Layer {
                        name: format!("frames {first:04}-{last:04}"),
                        lines,
                    }])
                })
                .collect()
        }
    })
}

/// These options with the margin widened, where needed, to keep the fitted
/// drawing inside the device's hard-clip area on this paper (plus 0.5 mm so
/// rounding to plotter units stays inside too), and simplification at no
/// finer than the device's resolution.
pub fn fit_to_device(
    opts: &RenderOptions,
    profile: &DeviceProfile,
) -> Result<RenderOptions, DeviceError> {
    let needed = device::required_margin(profile, &opts.paper, None)? + 0.5;
    // Simplifying below the device's resolution saves nothing.
    let optimize = opts.optimize.clone().map(|o| OptimizeOptions {
        simplify_tolerance: o
            .simplify_tolerance
            .map(|t| t.max(profile.unit_mm * profile.quantum())),
        ..o
    });
    Ok(RenderOptions {
        margin: opts.margin.max(needed),
        optimize,
        ..opts.clone()
    })
}

/// A deck made ready for a device: what [`device_job`] gives.
#[derive(Debug, Clone)]
pub struct DeviceJob {
    /// The rendered frames.
    pub frames: Vec<RenderedFrame>,
    /// The sheets, optimized, in page mm.
    pub sheets: Vec<Sheet>,
    /// The optimizer's figures per layer (before = after when
    /// `RenderOptions::optimize` is `None`).
    pub stats: Vec<LayerStats>,
    /// The device's commands.
    pub job: Job,
}

/// The steps of [`device_job`], for a caller that wants to act between
/// them (the binary reports the engine's warnings once the frames are
/// drawn, before the job is written).
#[derive(Debug, Clone)]
pub struct DeviceRender<'a> {
    /// The render options fitted to the device ([`fit_to_device`]).
    pub options: RenderOptions,
    /// The device.
    pub profile: &'a DeviceProfile,
    /// How the job is written.
    pub job_options: &'a JobOptions,
}

impl<'a> DeviceRender<'a> {
    /// Fit `opts` to `profile` ([`fit_to_device`]).
    pub fn new(
        opts: &RenderOptions,
        profile: &'a DeviceProfile,
        job_options: &'a JobOptions,
    ) -> Result<Self, RenderError> {
        Ok(DeviceRender {
            options: fit_to_device(opts, profile)?,
            profile,
            job_options,
        })
    }

    /// Draw the deck's frames with the fitted options ([`render_frames`]).
    pub fn frames(&self, deck: &Deck) -> Result<Vec<RenderedFrame>, RenderError> {
        render_frames(deck, &self.options)
    }

    /// Lay the frames out, optimize the sheets and write them in the
    /// device's language ([`layout`], [`optimize_sheets`],
    /// [`device::write_job`]).
    pub fn job(&self, frames: Vec<RenderedFrame>) -> Result<DeviceJob, RenderError> {
        let (sheets, stats) = optimize_sheets(layout(&frames, &self.options)?, &self.options);
        let job = device::write_job(&sheets, self.profile, self.job_options)?;
        Ok(DeviceJob {
            frames,
            sheets,
            stats,
            job,
        })
    }
}

/// A device job for a deck: the frames fitted inside the device's
/// hard-clip area ([`fit_to_device`]), drawn, laid out on sheets, optimized
/// and written in the device's language.
///
/// ```
/// use ovoid::device::{DeviceRegistry, JobOptions};
/// use ovoid::render::{self, RenderOptions};
///
/// let deck = ovoid::deck::parse_str(
///     "ellipsoid ball 20 20 20\nview 0 0 300\nshift 0 0 300\ndraw\n",
///     "ball.deck",
///     &ovoid::deck::MemoryLoader::new(),
/// )?;
/// let registry = DeviceRegistry::builtin()?;
/// let plotter = registry.get("hp7475a")?;
/// let out = render::device_job(&deck, &RenderOptions::default(), plotter, &JobOptions::default())?;
/// assert_eq!(out.frames.len(), 1);
/// assert_eq!(out.job.sheets.len(), 1);
/// assert!(out.job.strokes >= 1);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn device_job(
    deck: &Deck,
    opts: &RenderOptions,
    profile: &DeviceProfile,
    job_options: &JobOptions,
) -> Result<DeviceJob, RenderError> {
    let steps = DeviceRender::new(opts, profile, job_options)?;
    let frames = steps.frames(deck)?;
    steps.job(frames)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frame_ranges_parse() {
        assert_eq!(
            "3-7".parse::<FrameRange>().unwrap(),
            FrameRange {
                first: 3,
                last: Some(7)
            }
        );
        assert_eq!(
            "4".parse::<FrameRange>().unwrap(),
            FrameRange {
                first: 4,
                last: Some(4)
            }
        );
        assert_eq!(
            "5-".parse::<FrameRange>().unwrap(),
            FrameRange {
                first: 5,
                last: None
            }
        );
        assert_eq!(
            "-2".parse::<FrameRange>().unwrap(),
            FrameRange {
                first: 1,
                last: Some(2)
            }
        );
        for bad in ["0", "7-3", "a-b", "", "1-2-3", "-"] {
            assert!(
                bad.parse::<FrameRange>().is_err(),
                "{bad:?} should be refused"
            );
        }
        let r = FrameRange {
            first: 2,
            last: Some(3),
        };
        assert!(!r.contains(1) && r.contains(2) && r.contains(3) && !r.contains(4));
    }
}
