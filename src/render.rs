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

use crate::colour::{Palette, Rgb};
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
    /// Draw the creases where ellipsoids interpenetrate (exact method only).
    pub creases: bool,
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
            creases: true,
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

impl RenderedFrame {
    /// The ellipsoids (0-based, definition order) that draw at least one
    /// visible run in this frame.
    pub fn drawn_ellipsoids(&self) -> Vec<usize> {
        let mut drawn = vec![false; self.frame.ellipsoids.len()];
        for r in &self.drawing.runs {
            if let Some(d) = drawn.get_mut(r.ellipsoid) {
                *d = true;
            }
        }
        (0..drawn.len()).filter(|&i| drawn[i]).collect()
    }

    /// Number the colours this frame draws in `palette` (order of first
    /// use: the drawn ellipsoids in definition order). Nothing when the
    /// deck has no `colour` card.
    pub fn see_colours(&self, palette: &mut Palette) {
        if self.frame.coloured() {
            for e in self.drawn_ellipsoids() {
                palette.see(self.frame.colour(e));
            }
        }
    }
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
    /// More outline points than an output that holds every frame at once
    /// is given ([`MAX_HELD_POINTS`]).
    #[error(
        "{frames} frames with at least {points} outline points are too many to hold at once: \
         a layered SVG, a contact sheet, the JSON dump, a preview or a device job takes at most \
         {MAX_HELD_POINTS} outline points; choose fewer frames with --frames A-B, fewer --points \
         or a larger --tolerance, or render one SVG file per frame"
    )]
    TooManyPoints {
        /// The frames selected.
        frames: u64,
        /// Their outline points: counted so far, or (with `--points`)
        /// foreseen.
        points: u64,
    },
    /// More frames than an output that holds them all at once is given
    /// ([`MAX_HELD_OUTLINES`]).
    #[error(
        "{frames} frames of {ellipsoids} ellipsoids are too many to hold at once: a layered SVG, \
         a contact sheet, the JSON dump, a preview or a device job takes at most {most} frames \
         of this figure ({MAX_HELD_OUTLINES} outlines); choose fewer with --frames A-B, or render \
         one SVG file per frame"
    )]
    TooManyFrames {
        /// The frames selected.
        frames: u64,
        /// The ellipsoids in each.
        ellipsoids: usize,
        /// The most frames of this figure that may be held.
        most: u64,
    },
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

/// The most outlines (each frame's ellipsoids, summed over the frames) that
/// an output holding every frame at once is given: a layered SVG, a contact
/// sheet, the JSON dump, a device job, a preview and [`render_frames`]
/// itself. At the default detail this is about 160 MB of drawing, well
/// inside the 300 MB that ovoid keeps to; files written one per frame
/// ([`FrameStream`]) have no such limit.
pub const MAX_HELD_OUTLINES: u64 = 50_000;

/// The most outline points (every outline's points, visible or not, summed
/// over the frames) that an output holding every frame at once is given,
/// the other half of [`MAX_HELD_OUTLINES`]: at the default detail an
/// outline has about 45 points and the outlines run out first, but with
/// many `--points` (or a fine `--tolerance`) the points do. About 65 bytes
/// a point are held (the drawing, its sheet and the file's text).
pub const MAX_HELD_POINTS: u64 = 3_000_000;

/// How many frames go into one batch drawn in parallel: a few per thread,
/// so that memory stays bounded however many frames there are.
fn batch_size() -> usize {
    2 * rayon::current_num_threads().max(1)
}

/// A deck's frames (those in range), drawn lazily, one batch at a time, in
/// frame order: what [`render_frames`] collects and what a consumer that
/// needs one frame at a time (files per frame, `check`) iterates, so that
/// memory does not grow with the number of frames. `repeat` blocks are run,
/// never unrolled.
///
/// ```
/// use ovoid::deck::{self, MemoryLoader};
/// use ovoid::render::{FrameStream, RenderOptions};
///
/// let deck = deck::parse_str(
///     "ellipsoid ball 20 30 15\nview 0 0 400\nshift 0 0 400\n\
///      repeat 1000000000\n  rotate 1 y ball\n  draw\nend\n",
///     "spin.deck",
///     &MemoryLoader::new(),
/// )?;
/// let opts = RenderOptions {
///     frames: Some("5-".parse()?),
///     scaling: ovoid::page::Scaling::Scale(0.5),
///     ..RenderOptions::default()
/// };
/// let stream = FrameStream::new(&deck, &opts)?;
/// assert_eq!(stream.len(), 999_999_996);
/// // Too many to hold at once, but each is drawn when it is asked for.
/// assert!(stream.check_held().is_err());
/// let first: Vec<_> = stream.iter().take(3).collect::<Result<_, _>>()?;
/// assert_eq!(first[2].frame.index, 7);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone)]
pub struct FrameStream<'a> {
    deck: &'a Deck,
    engine: EngineOptions,
    /// The detail asked for (a fixed count of points is known up front).
    detail: Detail,
    /// The selected frames, 1-based, inclusive (`first <= last`).
    first: usize,
    last: usize,
    /// Every frame the deck makes.
    total: u64,
    ellipsoids: usize,
}

impl<'a> FrameStream<'a> {
    /// Check the deck and the range as [`render_frames`] would (the figure,
    /// a `draw` before any `view`, a deck or range with no frames; all
    /// without running the cards) and settle the number of points per
    /// outline. With a tolerance in mm and a fitted scaling the scale
    /// depends on the drawing, so this makes a first pass over the frames
    /// at 64 points to find the extent (one batch in memory at a time).
    pub fn new(deck: &'a Deck, opts: &RenderOptions) -> Result<Self, RenderError> {
        Self::plan(deck, opts)?.settle(opts)
    }

    /// [`FrameStream::new`] for an output that holds every frame at once:
    /// refused ([`FrameStream::check_held`]) before any frame is drawn.
    pub fn held(deck: &'a Deck, opts: &RenderOptions) -> Result<Self, RenderError> {
        let stream = Self::plan(deck, opts)?;
        stream.check_held()?;
        stream.settle(opts)
    }

    /// The checks of [`FrameStream::new`] that run no card: the frames
    /// are counted but the points per outline are not settled yet (64 until
    /// [`FrameStream::settle`]).
    pub fn plan(deck: &'a Deck, opts: &RenderOptions) -> Result<Self, RenderError> {
        let ellipsoids = script::frames(deck)?.figure().ellipsoids().len();
        let total = script::frame_count(deck);
        let last_made = usize::try_from(total).unwrap_or(usize::MAX);
        let (first, last) = match opts.frames {
            None => (1, last_made),
            Some(r) => (r.first, r.last.map_or(last_made, |l| l.min(last_made))),
        };
        if total == 0 || first > last {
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
        Ok(FrameStream {
            deck,
            engine: EngineOptions {
                method: opts.method,
                sampling: Sampling::Points(64),
                creases: opts.creases,
                ..EngineOptions::default()
            },
            detail: opts.detail,
            first,
            last,
            total,
            ellipsoids,
        })
    }

    /// Settle the points per outline that `opts` asks for, found (for a
    /// tolerance on a fitted page) by a pass over the frames at 64 points.
    pub fn settle(self, opts: &RenderOptions) -> Result<Self, RenderError> {
        self.settle_with(opts, &mut || {})
    }

    /// [`FrameStream::settle`], calling `tick` after each frame of the
    /// pass (to show progress).
    pub fn settle_with(
        mut self,
        opts: &RenderOptions,
        tick: &mut dyn FnMut(),
    ) -> Result<Self, RenderError> {
        let sampling = match opts.detail {
            Detail::Points(n) => Sampling::Points(n),
            Detail::ToleranceMm(mm) => {
                let scale = match opts.scaling {
                    Scaling::Scale(s) => s,
                    Scaling::Fit => {
                        // The coarse pass, at 64 points.
                        let bounds = self.bounds_with(tick)?;
                        PageMap::new(bounds, drawing_area(opts)?, Scaling::Fit)?.scale
                    }
                };
                // A 64-point polygon under-reaches the outline by at most 0.12 %,
                // so the fitted scale can only shrink: 1 % headroom keeps the
                // chord error within the tolerance asked for.
                Sampling::Tolerance(0.99 * mm / scale)
            }
        };
        self.engine.sampling = sampling;
        Ok(self)
    }

    /// How many frames are selected.
    pub fn len(&self) -> u64 {
        (self.last - self.first) as u64 + 1
    }

    /// Always `false`: a deck or range with no frames is refused by
    /// [`FrameStream::new`].
    pub fn is_empty(&self) -> bool {
        false
    }

    /// The first and last frame selected (1-based, inclusive).
    pub fn range(&self) -> (usize, usize) {
        (self.first, self.last)
    }

    /// Every frame the deck makes (selected or not).
    pub fn total(&self) -> u64 {
        self.total
    }

    /// The ellipsoids in every frame.
    pub fn ellipsoids(&self) -> usize {
        self.ellipsoids
    }

    /// The points per outline the frames are drawn with.
    pub fn sampling(&self) -> Sampling {
        self.engine.sampling
    }

    /// The outlines of every selected frame together.
    pub fn outlines(&self) -> u64 {
        self.len().saturating_mul(self.ellipsoids as u64)
    }

    /// The outline points of every selected frame together, when they are
    /// known before drawing (a fixed `--points`).
    fn foreseen_points(&self) -> Option<u64> {
        match self.detail {
            Detail::Points(n) => Some(self.outlines().saturating_mul(n as u64)),
            Detail::ToleranceMm(_) => None,
        }
    }

    /// Whether every selected frame may be held in memory at once, as far
    /// as can be told before drawing: no more than [`MAX_HELD_OUTLINES`]
    /// outlines, nor (with a fixed count of points) [`MAX_HELD_POINTS`]
    /// points. Holding them ([`render_frames`]) also counts the points
    /// drawn.
    pub fn fits_in_memory(&self) -> bool {
        self.check_held().is_ok()
    }

    /// [`FrameStream::fits_in_memory`], or the error that says how many
    /// frames there are and how many would fit.
    pub fn check_held(&self) -> Result<(), RenderError> {
        if self.outlines() > MAX_HELD_OUTLINES {
            return Err(RenderError::TooManyFrames {
                frames: self.len(),
                ellipsoids: self.ellipsoids,
                most: MAX_HELD_OUTLINES / self.ellipsoids.max(1) as u64,
            });
        }
        match self.foreseen_points() {
            Some(points) if points > MAX_HELD_POINTS => Err(RenderError::TooManyPoints {
                frames: self.len(),
                points,
            }),
            _ => Ok(()),
        }
    }

    /// Every selected frame drawn and held, refused ([`RenderError::TooManyPoints`])
    /// as soon as their outline points pass [`MAX_HELD_POINTS`].
    pub fn hold(&self) -> Result<Vec<RenderedFrame>, RenderError> {
        Ok(self.hold_unless(&|| false)?.unwrap_or_default())
    }

    /// [`FrameStream::hold`], stopped (`None`) before any frame for which
    /// `cancelled()` says so.
    pub fn hold_unless(
        &self,
        cancelled: &dyn Fn() -> bool,
    ) -> Result<Option<Vec<RenderedFrame>>, RenderError> {
        let mut points = 0u64;
        let mut held = Vec::new();
        for frame in self.iter() {
            if cancelled() {
                return Ok(None);
            }
            let frame = frame?;
            points = points.saturating_add(frame.stats.points as u64);
            if points > MAX_HELD_POINTS {
                return Err(RenderError::TooManyPoints {
                    frames: self.len(),
                    points,
                });
            }
            held.push(frame);
        }
        Ok(Some(held))
    }

    /// The selected frames drawn, in frame order; the first error (in frame
    /// order) ends them.
    pub fn iter(&self) -> RenderedFrames<'a> {
        RenderedFrames {
            script: script::frames(self.deck).map(|s| s.within(self.first, self.last)),
            engine: self.engine,
            batch: std::collections::VecDeque::new(),
            done: false,
        }
    }

    /// The union of every selected frame's visible runs on the picture
    /// plane: one pass over the frames, keeping only the rectangle.
    pub fn bounds(&self) -> Result<Option<Rect>, RenderError> {
        self.bounds_with(&mut || {})
    }

    /// [`FrameStream::bounds`], calling `tick` after each frame.
    pub fn bounds_with(&self, tick: &mut dyn FnMut()) -> Result<Option<Rect>, RenderError> {
        let mut union: Option<Rect> = None;
        for frame in self.iter() {
            let frame = frame?;
            tick();
            if let Some(b) = union_bounds([&frame.drawing]) {
                union = Some(union.map_or(b, |u| u.union(b)));
            }
        }
        Ok(union)
    }

    /// The mapping every frame shares on the page ([`layout`]'s): for a
    /// fitted scaling, one more pass over the frames ([`FrameStream::bounds`]).
    pub fn page_map(&self, opts: &RenderOptions) -> Result<PageMap, RenderError> {
        self.page_map_with(opts, &mut || {})
    }

    /// [`FrameStream::page_map`], calling `tick` after each frame of the
    /// pass.
    pub fn page_map_with(
        &self,
        opts: &RenderOptions,
        tick: &mut dyn FnMut(),
    ) -> Result<PageMap, RenderError> {
        let bounds = match opts.scaling {
            Scaling::Fit => self.bounds_with(tick)?,
            Scaling::Scale(_) => None,
        };
        Ok(PageMap::new(bounds, drawing_area(opts)?, opts.scaling)?)
    }
}

/// The iterator of [`FrameStream::iter`]: the cards run on this thread, a
/// batch of frames at a time drawn in parallel.
#[derive(Debug)]
pub struct RenderedFrames<'a> {
    script: Result<script::Within<'a>, ScriptError>,
    engine: EngineOptions,
    batch: std::collections::VecDeque<Result<RenderedFrame, RenderError>>,
    done: bool,
}

impl Iterator for RenderedFrames<'_> {
    type Item = Result<RenderedFrame, RenderError>;

    fn next(&mut self) -> Option<Self::Item> {
        if let Some(next) = self.batch.pop_front() {
            if next.is_err() {
                self.done = true;
                self.batch.clear();
            }
            return Some(next);
        }
        if self.done {
            return None;
        }
        let script = match &mut self.script {
            Ok(s) => s,
            Err(e) => {
                self.done = true;
                return Some(Err(e.clone().into()));
            }
        };
        let mut posed = Vec::with_capacity(batch_size());
        let mut failed = None;
        while posed.len() < batch_size() {
            match script.next() {
                Some(Ok(frame)) => posed.push(frame),
                Some(Err(e)) => {
                    failed = Some(RenderError::from(e));
                    break;
                }
                None => break,
            }
        }
        if posed.is_empty() && failed.is_none() {
            self.done = true;
            return None;
        }
        if failed.is_some() {
            self.done = true;
        }
        let engine = self.engine;
        // Frames are independent: drawn in parallel, kept in frame order.
        let drawn: Vec<_> = posed
            .into_par_iter()
            .map(|frame| {
                let start = std::time::Instant::now();
                let r = hidden::render(&frame, &engine)?;
                Ok(RenderedFrame {
                    frame,
                    drawing: r.drawing,
                    warnings: r.warnings,
                    stats: r.stats,
                    elapsed: start.elapsed(),
                })
            })
            .collect();
        self.batch.extend(drawn);
        self.batch.extend(failed.map(Err));
        self.next()
    }
}

/// Pose the deck's frames (those in range) and draw each with hidden lines
/// removed, all of them held in memory: [`FrameStream`] collected, refused
/// up front ([`RenderError::TooManyFrames`]) when the frames have more
/// than [`MAX_HELD_OUTLINES`] outlines together, and as soon as they pass
/// [`MAX_HELD_POINTS`] outline points ([`RenderError::TooManyPoints`]).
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
    FrameStream::held(deck, opts)?.hold()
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
///
/// A deck with `colour` cards has a layer per colour instead (a pen's
/// layer), numbered and ordered by first use over all the frames
/// ([`Palette`]) and named `N #rrggbb`: per frame, the frame's colours; on
/// a contact sheet, the sheet's; with [`Layout::Layers`], each frame's
/// colours as layers inside the frame's layer (see [`Layer::group`]).
pub fn layout(frames: &[RenderedFrame], opts: &RenderOptions) -> Result<Vec<Sheet>, RenderError> {
    layout_as(frames, opts, false, false)
}

/// [`layout`], with each frame of a contact sheet a layer of its own when
/// `frame_layers` (for a pen per frame: a layer is what a pen draws), and
/// for a `device`: a coloured deck's frames with [`Layout::Layers`] drawn
/// overlaid a colour at a time (one layer per colour, not per frame and
/// colour, so that each pen is taken up once).
fn layout_as(
    frames: &[RenderedFrame],
    opts: &RenderOptions,
    frame_layers: bool,
    device: bool,
) -> Result<Vec<Sheet>, RenderError> {
    let area = drawing_area(opts)?;
    let map = held_page_map(frames, opts)?;
    let mut palette = Palette::new();
    for f in frames {
        f.see_colours(&mut palette);
    }
    let coloured = frames.iter().any(|f| f.frame.coloured());
    let sheet = |layers| Sheet {
        paper: opts.paper.clone(),
        layers,
    };
    Ok(match opts.layout {
        Layout::PerFrame => frames
            .iter()
            .map(|f| frame_sheet(f, &map, opts, &mut palette))
            .collect(),
        Layout::Layers if !coloured => {
            vec![sheet(frames.iter().map(|f| frame_layer(f, &map)).collect())]
        }
        Layout::Layers if device => {
            let parts: Vec<_> = frames.iter().map(|f| (f, map)).collect();
            vec![sheet(colour_layers(&parts, &palette, None))]
        }
        Layout::Layers => vec![sheet(
            frames
                .iter()
                .flat_map(|f| {
                    let group = format!("frame {:04}", f.frame.index);
                    colour_layers(&[(f, map)], &palette, Some(group))
                })
                .collect(),
        )],
        Layout::Tile(t) => {
            let cells = t.cells(opts.paper.inset(opts.margin)?, opts.gap);
            frames
                .chunks(cells.len())
                .map(|chunk| {
                    let moved = |cell: &Rect| PageMap {
                        scale: map.scale,
                        offset: map.offset + (cell.min - area.min),
                    };
                    if coloured {
                        let parts: Vec<_> = chunk
                            .iter()
                            .zip(&cells)
                            .map(|(f, c)| (f, moved(c)))
                            .collect();
                        return sheet(colour_layers(&parts, &palette, None));
                    }
                    if frame_layers {
                        return sheet(
                            chunk
                                .iter()
                                .zip(&cells)
                                .map(|(f, cell)| frame_layer(f, &moved(cell)))
                                .collect(),
                        );
                    }
                    let lines = chunk
                        .iter()
                        .zip(&cells)
                        // Same scale in every cell; the first cell's offset
                        // moved to this one.
                        .flat_map(|(f, cell)| frame_layer(f, &moved(cell)).lines)
                        .collect();
                    let (first, last) = (chunk[0].frame.index, chunk[chunk.len() - 1].frame.index);
                    sheet(vec![Layer::new(
                        format!("frames {first:04}-{last:04}"),
                        lines,
                    )])
                })
                .collect()
        }
    })
}

/// A frame's visible runs on the page, as the layer `frame NNNN`.
fn frame_layer(f: &RenderedFrame, map: &PageMap) -> Layer {
    Layer::new(
        format!("frame {:04}", f.frame.index),
        f.drawing
            .runs
            .iter()
            .map(|r| map.polyline(&r.line))
            .collect(),
    )
}

/// The name of the layer of colour number `n` (1-based, [`Palette`]
/// order): `N #rrggbb`, its pen number first as AxiDraw's software reads a
/// layer's number.
pub fn colour_layer_name(n: usize, colour: Rgb) -> String {
    format!("{n} {colour}")
}

/// The layers of the frames' runs (each frame with its own mapping), one
/// per colour they draw, in `palette` order (every colour drawn must be in
/// it), each frame's lines in frame order; `group` as given.
fn colour_layers(
    parts: &[(&RenderedFrame, PageMap)],
    palette: &Palette,
    group: Option<String>,
) -> Vec<Layer> {
    let mut lines: Vec<Vec<_>> = vec![Vec::new(); palette.len()];
    for (f, map) in parts {
        for r in &f.drawing.runs {
            let n = palette.number(f.frame.colour(r.ellipsoid)).unwrap_or(1);
            if let Some(bucket) = lines.get_mut(n - 1) {
                bucket.push(map.polyline(&r.line));
            }
        }
    }
    palette
        .colours()
        .iter()
        .zip(lines)
        .enumerate()
        .filter(|(_, (_, l))| !l.is_empty())
        .map(|(i, (&colour, lines))| Layer {
            name: colour_layer_name(i + 1, colour),
            colour: Some(colour),
            number: Some(i + 1),
            group: group.clone(),
            lines,
        })
        .collect()
}

/// The sheet of one frame, as [`layout`] makes it per frame: `map` is the
/// mapping every frame shares ([`FrameStream::page_map`]); `palette`
/// numbers the colours of a coloured deck in order of first use, seeing
/// this frame's (give the same palette to every frame of a stream).
pub fn frame_sheet(
    frame: &RenderedFrame,
    map: &PageMap,
    opts: &RenderOptions,
    palette: &mut Palette,
) -> Sheet {
    let layers = if frame.frame.coloured() {
        frame.see_colours(palette);
        colour_layers(&[(frame, *map)], palette, None)
    } else {
        vec![frame_layer(frame, map)]
    };
    Sheet {
        paper: opts.paper.clone(),
        layers,
    }
}

/// The mapping [`layout`] gives frames held in memory.
pub fn held_page_map(
    frames: &[RenderedFrame],
    opts: &RenderOptions,
) -> Result<PageMap, RenderError> {
    let bounds = union_bounds(frames.iter().map(|f| &f.drawing));
    Ok(PageMap::new(bounds, drawing_area(opts)?, opts.scaling)?)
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
        // A pen per layer: each frame of a contact sheet is a layer, so that
        // each gets the next pen as it does with --layers.
        let frame_layers = self.job_options.pen_per_layer;
        let (sheets, stats) = optimize_sheets(
            layout_as(&frames, &self.options, frame_layers, true)?,
            &self.options,
        );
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
    use crate::deck::{self, MemoryLoader};

    /// Two balls, the front one moving right: `frames` frames.
    fn moving(frames: u64) -> Deck {
        deck::parse_str(
            &format!(
                "ellipsoid back 20 20 20\n\
                 ellipsoid front 12 12 12\n\
                 joint j back 0 0 -20 front 0 0 0\n\
                 view 0 0 300\n\
                 shift 0 0 300\n\
                 repeat {frames}\n  shift 3 0 0\n  draw\nend\n"
            ),
            "moving.deck",
            &MemoryLoader::new(),
        )
        .unwrap()
    }

    #[test]
    fn the_stream_draws_what_render_frames_holds() {
        let deck = moving(11);
        for frames in [None, Some("3-8".parse().unwrap())] {
            let opts = RenderOptions {
                frames,
                ..RenderOptions::default()
            };
            let held = render_frames(&deck, &opts).unwrap();
            let stream = FrameStream::new(&deck, &opts).unwrap();
            let streamed: Vec<_> = stream.iter().collect::<Result<_, _>>().unwrap();
            assert_eq!(stream.len(), held.len() as u64);
            let key = |f: &RenderedFrame| (f.frame.clone(), f.drawing.clone(), f.warnings.clone());
            assert_eq!(
                streamed.iter().map(key).collect::<Vec<_>>(),
                held.iter().map(key).collect::<Vec<_>>()
            );
            // The page map found by a pass is the one laid out from the held
            // frames, and so is each frame's sheet.
            let map = stream.page_map(&opts).unwrap();
            assert_eq!(map, held_page_map(&held, &opts).unwrap());
            let sheets = layout(&held, &opts).unwrap();
            let mut palette = Palette::new();
            for (f, sheet) in streamed.iter().zip(&sheets) {
                assert_eq!(&frame_sheet(f, &map, &opts, &mut palette), sheet);
            }
        }
    }

    #[test]
    fn frames_past_the_limit_are_refused_before_any_is_drawn() {
        // 2 ellipsoids a frame: one frame past the limit.
        let deck = moving(MAX_HELD_OUTLINES / 2 + 1);
        let opts = RenderOptions::default();
        let err = FrameStream::held(&deck, &opts).unwrap_err();
        assert!(
            matches!(
                err,
                RenderError::TooManyFrames {
                    frames,
                    ellipsoids: 2,
                    most,
                } if frames == MAX_HELD_OUTLINES / 2 + 1 && most == MAX_HELD_OUTLINES / 2
            ),
            "{err}"
        );
        assert!(err.to_string().contains("25001 frames"), "{err}");
        // A range of them is held.
        let opts = RenderOptions {
            frames: Some("2-4".parse().unwrap()),
            ..opts
        };
        assert_eq!(render_frames(&deck, &opts).unwrap().len(), 3);
    }

    #[test]
    fn held_points_past_the_limit_are_refused() {
        // Up front with a fixed count: 100 frames × 2 outlines × 20 000.
        let deck = moving(100);
        let opts = RenderOptions {
            detail: Detail::Points(20_000),
            ..RenderOptions::default()
        };
        let err = FrameStream::held(&deck, &opts).unwrap_err();
        assert!(
            matches!(
                err,
                RenderError::TooManyPoints {
                    frames: 100,
                    points: 4_000_000
                }
            ),
            "{err}"
        );
        // As they are drawn with a tolerance: every outline gets the most
        // points, 2 × 100 000 a frame, so the 16th frame passes the limit.
        let deck = moving(16);
        let opts = RenderOptions {
            detail: Detail::ToleranceMm(1e-12),
            ..RenderOptions::default()
        };
        let err = render_frames(&deck, &opts).unwrap_err();
        assert!(
            matches!(err, RenderError::TooManyPoints { frames: 16, points } if points > MAX_HELD_POINTS),
            "{err}"
        );
        // Streamed, the same frames are drawn.
        let stream = FrameStream::new(&deck, &opts).unwrap();
        assert_eq!(stream.iter().count(), 16);
    }

    #[test]
    fn a_range_past_the_end_is_refused_without_running_a_card() {
        let deck = moving(1_000_000_000);
        let opts = RenderOptions {
            frames: Some("1000000001-".parse().unwrap()),
            ..RenderOptions::default()
        };
        let err = FrameStream::new(&deck, &opts).unwrap_err();
        assert!(
            err.to_string().contains("the deck has 1000000000 frames"),
            "{err}"
        );
    }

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
