//! Hand-made sheets for the device tests.

use glam::DVec2;
use ovoid::device::{JobOptions, PaperSpec};
use ovoid::geom::Polyline;
use ovoid::page::{Layer, Paper, Sheet};

/// A point.
pub fn v(x: f64, y: f64) -> DVec2 {
    DVec2::new(x, y)
}

/// The paper a device profile's `spec` describes, as loaded.
pub fn paper_of(spec: &PaperSpec) -> Paper {
    Paper::new(spec.name.clone(), spec.width_mm, spec.height_mm)
}

/// A4 landscape, 297 × 210 mm.
pub fn a4() -> Paper {
    Paper::new("a4", 297.0, 210.0)
}

/// A sheet on `paper` with the `layers` (name, lines) in order.
pub fn sheet_on<S: Into<String>>(
    paper: Paper,
    layers: impl IntoIterator<Item = (S, Vec<Polyline>)>,
) -> Sheet {
    Sheet {
        paper,
        layers: layers
            .into_iter()
            .map(|(name, lines)| Layer::new(name, lines))
            .collect(),
    }
}

/// An A4 landscape sheet with the `layers` (name, lines) in order.
pub fn a4_sheet<S: Into<String>>(layers: impl IntoIterator<Item = (S, Vec<Polyline>)>) -> Sheet {
    sheet_on(a4(), layers)
}

/// Job options with clipping to the hard-clip area on (`--clip`).
pub fn clipped() -> JobOptions {
    JobOptions {
        clip: true,
        ..JobOptions::default()
    }
}
