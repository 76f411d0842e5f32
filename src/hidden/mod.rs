//! The hidden-line engine: each ellipsoid's outline as a polygon, every
//! point tested against the ellipsoids that can obscure it, giving the
//! visible runs of one frame.
//!
//! [`render`] draws one [`Frame`] with the chosen [`Method`]: the exact
//! engine ([`exact`], the default: true perspective outlines and exact
//! visibility ends) or the report's own ([`method_1974`]).

pub(crate) mod atan;
pub(crate) mod bound;
pub(crate) mod broadphase;
pub(crate) mod cover;
pub(crate) mod crease;
pub(crate) mod error;
pub mod exact;
pub(crate) mod ferrari;
pub mod method_1974;
pub(crate) mod options;
pub(crate) mod pretest;
pub(crate) mod profile;
pub(crate) mod projective;
pub(crate) mod quartic;
pub(crate) mod reject;
pub(crate) mod runs;
pub(crate) mod transition;

use crate::geom::Polyline;
use crate::script::Frame;

pub use error::{HiddenError, Warning};
pub use options::{
    EngineOptions, MAX_POINTS, MIN_POINTS, Method, Parallelism, Sampling, UnknownMethod,
};
pub use profile::profile_polygon;

/// A maximal visible stretch of one ellipsoid's outline, or of a crease
/// where two ellipsoids meet, on the picture plane (model units, y up). A
/// wholly visible outline or crease loop is one closed run.
#[derive(Debug, Clone, PartialEq)]
pub struct Run {
    /// The ellipsoid whose outline this is (0-based, definition order); for
    /// a crease, the first of its two ellipsoids in definition order.
    pub ellipsoid: usize,
    /// The points, in picture-plane coordinates p = ((x − d_x)·d_z/z, (y − d_y)·d_z/z).
    pub line: Polyline,
    /// An outline or a crease.
    pub kind: RunKind,
}

/// What a [`Run`] is a stretch of.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum RunKind {
    /// The outline of [`Run::ellipsoid`].
    #[default]
    Outline,
    /// The crease where [`Run::ellipsoid`] meets a later ellipsoid.
    Crease {
        /// The other ellipsoid (0-based, definition order; after
        /// [`Run::ellipsoid`]).
        with: usize,
    },
}

impl Run {
    /// Whether this run is part of a crease.
    pub fn is_crease(&self) -> bool {
        matches!(self.kind, RunKind::Crease { .. })
    }
}

/// The visible runs of one frame.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Drawing {
    /// The runs in the order the engine found them.
    pub runs: Vec<Run>,
}

/// Counts from drawing one frame.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Stats {
    /// Outlines computed (one per ellipsoid).
    pub outlines: usize,
    /// Outline points generated, over all outlines.
    pub points: usize,
    /// Point-against-ellipsoid tests made (a point stops at its first
    /// obscuring ellipsoid).
    pub tests: usize,
    /// Points found obscured.
    pub hidden_points: usize,
    /// Lone visible points between hidden ones, dropped (they draw no segment).
    pub dropped_points: usize,
    /// Runs drawn.
    pub runs: usize,
    /// Outline–occluder pairs examined for visibility changes (exact
    /// method; 0 for 1974).
    pub pairs: usize,
    /// Visibility changes found on the outlines (exact method).
    pub transitions: usize,
    /// Evaluations of the transition polynomials (exact method).
    pub evaluations: usize,
    /// Crease runs drawn (included in `runs`; exact method with creases).
    pub creases: usize,
    /// Points of the crease runs.
    pub crease_points: usize,
    /// Pairs of ellipsoids examined for a crease.
    pub crease_pairs: usize,
    /// Crease loops traced (visible or not).
    pub crease_loops: usize,
}

/// One frame drawn: the visible runs, any warnings, and counts.
#[derive(Debug, Clone, PartialEq)]
pub struct Rendered {
    /// The visible runs.
    pub drawing: Drawing,
    /// Things worth telling the user (the frame was still drawn).
    pub warnings: Vec<Warning>,
    /// Counts.
    pub stats: Stats,
}

/// Draw one frame's visible outlines.
pub fn render(frame: &Frame, opts: &EngineOptions) -> Result<Rendered, HiddenError> {
    match opts.method {
        Method::Report1974 => method_1974::render(frame, opts),
        Method::Exact => exact::render(frame, opts),
    }
}
