//! Page millimetres to device units: which paper the sheet goes on, how it
//! is turned, and the hard-clip check (refuse, or clip exactly).

use glam::DVec2;

use super::DeviceError;
use super::clip::ClipRect;
use super::profile::{DeviceProfile, PaperSpec, Rotation};
use crate::geom::Rect;
use crate::page::{Paper, Sheet};

/// Tolerance (mm) when matching a sheet's size to a device paper.
const SIZE_TOL_MM: f64 = 1.0;

/// How a sheet lies on one of the device's papers.
#[derive(Debug, Clone, PartialEq)]
pub struct Placement {
    /// The device paper.
    pub paper: PaperSpec,
    /// Millimetres per device unit.
    pub unit_mm: f64,
    /// Whether the sheet is turned a quarter clockwise onto the paper
    /// (a portrait sheet on paper loaded landscape, or the reverse).
    pub quarter_turn: bool,
    /// The sheet's width as given (before any turn), mm.
    pub sheet_width: f64,
    /// The hard-clip rectangle, device units.
    pub clip: ClipRect,
}

impl Placement {
    /// Place `sheet` on the device: on the paper named `paper` if given,
    /// else on the paper whose name or size matches the sheet's.
    pub fn new(
        profile: &DeviceProfile,
        sheet: &Paper,
        paper: Option<&str>,
    ) -> Result<Self, DeviceError> {
        let fits = |p: &PaperSpec, w: f64, h: f64| {
            w <= p.width_mm + SIZE_TOL_MM && h <= p.height_mm + SIZE_TOL_MM
        };
        let same = |p: &PaperSpec, w: f64, h: f64| {
            (w - p.width_mm).abs() <= SIZE_TOL_MM && (h - p.height_mm).abs() <= SIZE_TOL_MM
        };
        let (w, h) = (sheet.width, sheet.height);
        let choose = |p: &PaperSpec| -> Option<bool> {
            if same(p, w, h) {
                Some(false)
            } else if same(p, h, w) {
                Some(true)
            } else if fits(p, w, h) {
                Some(false)
            } else if fits(p, h, w) {
                Some(true)
            } else {
                None
            }
        };
        let paper_err = |message: String| DeviceError::Paper {
            device: profile.name.clone(),
            message,
            known: profile.paper_names(),
        };
        let (spec, quarter_turn) = match paper {
            Some(name) => {
                let p = profile.paper(name)?;
                let turn = choose(p).ok_or_else(|| {
                    paper_err(format!(
                        "sheet '{}' ({w}x{h} mm) does not fit paper '{}' ({}x{} mm)",
                        sheet.name, p.name, p.width_mm, p.height_mm
                    ))
                })?;
                (p, turn)
            }
            None => {
                let by_name = profile
                    .papers
                    .iter()
                    .find(|p| p.is_named(&sheet.name) && choose(p).is_some())
                    .or_else(|| {
                        profile
                            .papers
                            .iter()
                            .find(|p| same(p, w, h) || same(p, h, w))
                    });
                match by_name {
                    Some(p) => (p, choose(p).unwrap_or(false)),
                    None => {
                        return Err(paper_err(format!(
                            "no paper matches sheet '{}' ({w}x{h} mm); name one with --paper",
                            sheet.name
                        )));
                    }
                }
            }
        };
        Ok(Self::on_paper(profile, spec, w, quarter_turn))
    }

    /// The placement of a sheet of width `sheet_width` on `paper`.
    pub fn on_paper(
        profile: &DeviceProfile,
        paper: &PaperSpec,
        sheet_width: f64,
        quarter_turn: bool,
    ) -> Self {
        Placement {
            paper: paper.clone(),
            unit_mm: profile.unit_mm,
            quarter_turn,
            sheet_width,
            clip: ClipRect {
                min: DVec2::new(paper.x_range[0], paper.y_range[0]),
                max: DVec2::new(paper.x_range[1], paper.y_range[1]),
            },
        }
    }

    /// The placement used to read device output back: the sheet is the
    /// paper itself, unturned.
    pub fn identity(profile: &DeviceProfile, paper: &PaperSpec) -> Self {
        Self::on_paper(profile, paper, paper.width_mm, false)
    }

    /// A page point (mm on the sheet) in device units.
    pub fn to_device(&self, p: DVec2) -> DVec2 {
        let q = if self.quarter_turn {
            DVec2::new(p.y, self.sheet_width - p.x)
        } else {
            p
        };
        let r = q - DVec2::from(self.paper.origin_mm);
        let d = match self.paper.rotation {
            Rotation::Deg90 => DVec2::new(r.y, -r.x),
            Rotation::Deg180 => -r,
            Rotation::Deg270 => DVec2::new(-r.y, r.x),
            Rotation::Deg0 => r,
        };
        d / self.unit_mm
    }

    /// A device point in page mm (the inverse of [`Placement::to_device`]).
    pub fn to_page(&self, d: DVec2) -> DVec2 {
        let q = DVec2::from(super::profile::device_to_sheet(
            &self.paper,
            self.unit_mm,
            d.to_array(),
        ));
        if self.quarter_turn {
            DVec2::new(self.sheet_width - q.y, q.x)
        } else {
            q
        }
    }

    /// The hard-clip area on the page, mm (`min`, `max`).
    pub fn clip_on_page(&self) -> (DVec2, DVec2) {
        let a = self.to_page(self.clip.min);
        let b = self.to_page(self.clip.max);
        (a.min(b), a.max(b))
    }
}

/// The device's hard-clip area on `sheet`, in the sheet's page mm (after
/// any quarter turn): lay a drawing out inside it and it is never refused.
pub fn drawable_area(
    profile: &DeviceProfile,
    sheet: &Paper,
    paper: Option<&str>,
) -> Result<Rect, DeviceError> {
    let (lo, hi) = Placement::new(profile, sheet, paper)?.clip_on_page();
    Ok(Rect::new(lo, hi))
}

/// The smallest uniform margin (mm) round `sheet` that keeps a drawing
/// inside the device's hard-clip area (the widest of the four insets).
pub fn required_margin(
    profile: &DeviceProfile,
    sheet: &Paper,
    paper: Option<&str>,
) -> Result<f64, DeviceError> {
    let r = drawable_area(profile, sheet, paper)?;
    Ok([
        r.min.x,
        r.min.y,
        sheet.width - r.max.x,
        sheet.height - r.max.y,
    ]
    .into_iter()
    .fold(0.0, f64::max))
}

/// One layer in device units, with its pen.
#[derive(Debug, Clone, PartialEq)]
pub struct DeviceLayer {
    /// The layer's name.
    pub name: String,
    /// The pen (1-based) that draws it.
    pub pen: u32,
    /// Its colour, for a deck with `colour` cards ([`Layer::colour`](crate::page::Layer)).
    pub colour: Option<crate::colour::Rgb>,
    /// Point chains in device units, closing points included, in drawing
    /// order; every point lies inside the hard-clip rectangle.
    pub lines: Vec<Vec<DVec2>>,
}

/// A sheet carried into device units.
#[derive(Debug, Clone, PartialEq)]
pub struct DeviceSheet {
    /// Where the sheet lies.
    pub placement: Placement,
    /// The layers, in drawing order.
    pub layers: Vec<DeviceLayer>,
}

impl DeviceSheet {
    /// Number of point chains on the sheet.
    pub fn line_count(&self) -> usize {
        self.layers.iter().map(|l| l.lines.len()).sum()
    }
}

/// Carry `sheet` (number `index`, 0-based) onto the device. Points outside
/// the hard-clip range refuse the whole sheet unless `clip`, when the
/// polylines are cut exactly at the border. Empty polylines are dropped.
pub fn map_sheet(
    sheet: &Sheet,
    index: usize,
    profile: &DeviceProfile,
    paper: Option<&str>,
    clip: bool,
) -> Result<DeviceSheet, DeviceError> {
    let placement = Placement::new(profile, &sheet.paper, paper)?;
    // Rounding slack: points this close outside are pulled onto the border.
    let eps = 1e-6;
    let grown = ClipRect {
        min: placement.clip.min - eps,
        max: placement.clip.max + eps,
    };
    let mut layers = Vec::with_capacity(sheet.layers.len());
    for (li, layer) in sheet.layers.iter().enumerate() {
        let mut lines = Vec::with_capacity(layer.lines.len());
        for (pi, poly) in layer.lines.iter().enumerate() {
            let mut pts: Vec<DVec2> = Vec::with_capacity(poly.points.len() + 1);
            for p in poly.stroke_points() {
                if !p.is_finite() {
                    return Err(DeviceError::NotFinite {
                        sheet: index + 1,
                        layer: layer.name.clone(),
                        line: pi + 1,
                    });
                }
                pts.push(placement.to_device(p));
            }
            if pts.is_empty() {
                continue;
            }
            if let Some(bad) = pts.iter().position(|d| !grown.contains(*d)) {
                if !clip {
                    let (lo, hi) = placement.clip_on_page();
                    let p = poly.stroke_points().nth(bad).unwrap_or_default();
                    return Err(DeviceError::OutsideClip(Box::new(super::ClipViolation {
                        sheet: index + 1,
                        layer: layer.name.clone(),
                        line: pi + 1,
                        x: p.x,
                        y: p.y,
                        device: profile.model.clone(),
                        paper: placement.paper.name.clone(),
                        xmin: lo.x,
                        xmax: hi.x,
                        ymin: lo.y,
                        ymax: hi.y,
                    })));
                }
                lines.extend(placement.clip.clip_chain(&pts));
            } else {
                for d in &mut pts {
                    *d = d.clamp(placement.clip.min, placement.clip.max);
                }
                lines.push(pts);
            }
        }
        let pen = 1 + (li as u32 % profile.pens);
        layers.push(DeviceLayer {
            name: layer.name.clone(),
            pen,
            colour: layer.colour,
            lines,
        });
    }
    Ok(DeviceSheet { placement, layers })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::device::DeviceRegistry;

    #[test]
    fn to_page_inverts_to_device_for_every_paper_and_turn() {
        let reg = DeviceRegistry::builtin().unwrap();
        for prof in reg.iter() {
            for paper in &prof.papers {
                for (turn, w) in [(false, paper.width_mm), (true, paper.height_mm)] {
                    for rot in Rotation::ALL {
                        let mut p = paper.clone();
                        p.rotation = rot;
                        let pl = Placement::on_paper(prof, &p, w, turn);
                        let x = DVec2::new(12.5, 33.25);
                        let back = pl.to_page(pl.to_device(x));
                        assert!(
                            back.distance(x) < 1e-9,
                            "{} {} {rot:?} {turn}",
                            prof.name,
                            p.name
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn portrait_sheet_turns_onto_landscape_paper() {
        let reg = DeviceRegistry::builtin().unwrap();
        let hp = reg.get("hp7475a").unwrap();
        let portrait = Paper {
            name: "a4".into(),
            width: 210.0,
            height: 297.0,
        };
        let pl = Placement::new(hp, &portrait, None).unwrap();
        assert!(pl.quarter_turn);
        // The portrait sheet's lower-left corner goes to the paper's upper-left:
        // page (0,0) -> paper (0, 210) -> device ((0-10)/u, (210-4)/u).
        let d = pl.to_device(DVec2::ZERO);
        assert!(
            (d.x - (-10.0 / 0.02488)).abs() < 1e-9 && (d.y - (206.0 / 0.02488)).abs() < 1e-9,
            "{d}"
        );
    }
}
