//! Plotter backends: device profiles, page-to-device mapping, the HP-GL and
//! G-code writers and the [`Job`] they produce.
//!
//! ```text
//! Sheet (page mm) ──map──► DeviceSheet (device units, pens) ──hpgl/gcode──► Job (commands, sync points)
//! ```
//!
//! [`write_job`] is the one-call entry point: it maps every sheet first (so a
//! drawing that does not fit is refused before any output exists) and then
//! runs the writer the profile's protocol asks for.

pub(crate) mod clip;
pub mod gcode;
pub mod hpgl;
pub(crate) mod job;
pub(crate) mod mapping;
pub mod pens;
pub mod profile;
pub mod registry;

mod fmt;

pub use job::{Command, CommandKind, Job, JobOptions, write_job};
pub use mapping::{DeviceLayer, DeviceSheet, Placement, drawable_area, map_sheet, required_margin};
pub use pens::{PenMap, assign_pens};
pub use profile::{
    DeviceProfile, Dialect, FlowControl, GcodePen, GcodeSpec, GrblMachine, GrblPen, Handshake,
    HpglMachine, Machine, MarlinMachine, Motion, PaperSpec, Parity, PenLift, Protocol, Rotation,
    Serial, ServoPen, SolenoidPen, SpindlePen, ZPen,
};
pub use registry::DeviceRegistry;

/// Everything that can go wrong loading profiles or writing a job.
#[derive(Debug, thiserror::Error)]
pub enum DeviceError {
    /// A profile file is not valid TOML or does not match the schema.
    #[error("{file}:{line}:{col}: {message}")]
    Parse {
        /// The profile's file name (or `<builtin>/NAME.toml`).
        file: String,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        col: usize,
        /// What was expected.
        message: String,
    },
    /// A profile parsed but its values contradict each other.
    #[error("{file}: device '{device}': {message}")]
    Invalid {
        /// Where the profile came from.
        file: String,
        /// The profile's name.
        device: String,
        /// What is inconsistent.
        message: String,
    },
    /// A profile directory or file could not be read.
    #[error("{path}: {source}")]
    Io {
        /// The path that failed.
        path: String,
        /// The underlying error.
        source: std::io::Error,
    },
    /// No profile has that name.
    #[error("unknown device '{name}'{}; known devices: {}", suggestion_text(.suggestion), .known.join(", "))]
    UnknownDevice {
        /// The name asked for.
        name: String,
        /// The nearest known name, if any is close.
        suggestion: Option<String>,
        /// Every known name.
        known: Vec<String>,
    },
    /// The device has no paper of that name, or none that holds the sheet.
    #[error("device '{device}': {message}; papers: {}", .known.join(", "))]
    Paper {
        /// The device.
        device: String,
        /// What did not match.
        message: String,
        /// The device's paper names.
        known: Vec<String>,
    },
    /// A drawing does not fit the hard-clip area and clipping is off.
    #[error("{0}")]
    OutsideClip(Box<ClipViolation>),
    /// A point is not a finite number.
    #[error("sheet {sheet}, layer '{layer}', polyline {line}: a point is not finite")]
    NotFinite {
        /// 1-based sheet number.
        sheet: usize,
        /// The layer's name.
        layer: String,
        /// 1-based polyline number within the layer.
        line: usize,
    },
    /// A `--pens` entry names a pen the device does not have.
    #[error("--pens \"{entry}\": the {device} has {pens} pens (1 to {pens}); nothing was written")]
    NoSuchPen {
        /// The entry, `#rrggbb=PEN`.
        entry: String,
        /// The device's model.
        device: String,
        /// Its stalls.
        pens: u32,
    },
    /// More colours than the device has stalls: this one has no pen left.
    #[error(
        "colour {colour} has no pen left: the deck draws in {colours} colours and the {device} \
         has {pens} pens; nothing was written"
    )]
    NoPenLeft {
        /// The colour, `#rrggbb`.
        colour: String,
        /// The device's model.
        device: String,
        /// Its stalls.
        pens: u32,
        /// How many colours the job draws in.
        colours: usize,
    },
    /// `--pen-per-layer` with a deck whose colours choose the pens.
    #[error(
        "--pen-per-layer gives each frame a pen, but this deck's colour cards choose the pens: \
         leave out --pen-per-layer (use --pens to choose which pen draws which colour)"
    )]
    PenPerLayerWithColours,
    /// The job has no sheets.
    #[error("nothing to write: the job has no sheets")]
    Empty,
    /// Clipping to the hard-clip area left nothing of a drawing that had
    /// lines.
    #[error(
        "--clip leaves nothing to draw: every line lies outside the {device}'s reach on {paper} \
         (x {xmin:.1} to {xmax:.1} mm, y {ymin:.1} to {ymax:.1} mm on the page)"
    )]
    ClippedAway {
        /// The device's model.
        device: String,
        /// The paper.
        paper: String,
        /// The reach on the page, mm.
        xmin: f64,
        /// The reach on the page, mm.
        xmax: f64,
        /// The reach on the page, mm.
        ymin: f64,
        /// The reach on the page, mm.
        ymax: f64,
    },
}

fn suggestion_text(s: &Option<String>) -> String {
    match s {
        Some(s) => format!(" (did you mean '{s}'?)"),
        None => String::new(),
    }
}

/// Where a drawing leaves the hard-clip area (see [`DeviceError::OutsideClip`]).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error(
    "sheet {sheet}, layer '{layer}', polyline {line}: point ({x:.3}, {y:.3}) mm lies outside the hard-clip area of {device} on {paper} (x {xmin:.2}..{xmax:.2} mm, y {ymin:.2}..{ymax:.2} mm on the page); nothing was written: clip the drawing (--clip) or choose a larger paper"
)]
pub struct ClipViolation {
    /// 1-based sheet number.
    pub sheet: usize,
    /// The layer's name.
    pub layer: String,
    /// 1-based polyline number within the layer.
    pub line: usize,
    /// The offending point, page mm.
    pub x: f64,
    /// The offending point, page mm.
    pub y: f64,
    /// The device model.
    pub device: String,
    /// The paper name.
    pub paper: String,
    /// The hard-clip area on the page, mm.
    pub xmin: f64,
    /// The hard-clip area on the page, mm.
    pub xmax: f64,
    /// The hard-clip area on the page, mm.
    pub ymin: f64,
    /// The hard-clip area on the page, mm.
    pub ymax: f64,
}
