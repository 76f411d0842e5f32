//! Paper sizes and the mapping from the picture plane to the page.
//!
//! Page coordinates are millimetres with the origin at the paper's lower-left
//! corner and y up, like the picture plane and like HP-GL plotters. Writers
//! that want y down (SVG) flip when they write.

use glam::DVec2;

use crate::colour::Rgb;
use crate::geom::{Polyline, Rect};

/// A sheet of paper, in millimetres, as it lies (width along x).
#[derive(Debug, Clone, PartialEq)]
pub struct Paper {
    /// A name for messages (`a4`, `letter`, `210x297mm`).
    pub name: String,
    /// Width in mm.
    pub width: f64,
    /// Height in mm.
    pub height: f64,
}

/// The drawing of one named layer on a sheet, in page millimetres.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Layer {
    /// The layer's name (for SVG: an Inkscape layer label).
    pub name: String,
    /// The colour its lines are drawn in, and so its pen: `None` for a
    /// deck without `colour` cards (the writer's default stroke, pens as
    /// `--pen-per-layer` says).
    pub colour: Option<Rgb>,
    /// A colour layer's number: its colour's place in order of first use
    /// (1-based; the pen it is drawn with unless `--pens` maps it).
    pub number: Option<usize>,
    /// The layer it sits inside, if any (SVG: a sub-layer of the Inkscape
    /// layer of that name; `--layers` with colours puts each frame's colour
    /// layers inside the frame's layer).
    pub group: Option<String>,
    /// The polylines, in drawing order.
    pub lines: Vec<Polyline>,
}

impl Layer {
    /// An uncoloured layer.
    pub fn new(name: impl Into<String>, lines: Vec<Polyline>) -> Layer {
        Layer {
            name: name.into(),
            colour: None,
            number: None,
            group: None,
            lines,
        }
    }

    /// The same layer (name, colour, group) with other lines.
    pub fn with_lines(&self, lines: Vec<Polyline>) -> Layer {
        Layer {
            name: self.name.clone(),
            colour: self.colour,
            number: self.number,
            group: self.group.clone(),
            lines,
        }
    }
}

/// One sheet of paper and what goes on it.
#[derive(Debug, Clone, PartialEq)]
pub struct Sheet {
    /// The paper.
    pub paper: Paper,
    /// The layers, bottom first.
    pub layers: Vec<Layer>,
}

impl Sheet {
    /// Every polyline on the sheet, layer by layer.
    pub fn lines(&self) -> impl Iterator<Item = &Polyline> {
        self.layers.iter().flat_map(|l| l.lines.iter())
    }

    /// How far the drawing reaches past each edge of the paper, in mm
    /// (zero where it stays on it): left, right, bottom, top.
    pub fn off_paper(&self) -> [f64; 4] {
        let mut out = [0.0f64; 4];
        for p in self.lines().flat_map(|l| l.points.iter()) {
            out[0] = out[0].max(-p.x);
            out[1] = out[1].max(p.x - self.paper.width);
            out[2] = out[2].max(-p.y);
            out[3] = out[3].max(p.y - self.paper.height);
        }
        out
    }

    /// The bounding rectangle of everything drawn, or `None` when blank.
    pub fn bounds(&self) -> Option<Rect> {
        self.lines()
            .filter_map(Polyline::bounds)
            .reduce(Rect::union)
    }
}

/// A problem with a paper, layout or placement request.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PageError {
    /// The paper name is neither a known size nor `WxHmm`.
    #[error(
        "unknown paper `{0}`: expected a4, a3, a5, letter, legal, tabloid (optionally with -landscape) or WIDTHxHEIGHTmm"
    )]
    UnknownPaper(String),
    /// A tile layout that is not `COLSxROWS` with both at least 1.
    #[error("bad tile layout `{0}`: expected COLSxROWS, e.g. 4x3")]
    BadTile(String),
    /// The margins leave no room to draw in.
    #[error("a margin of {margin} mm leaves no room on {paper} ({width} x {height} mm)")]
    NoRoom {
        /// The paper's name.
        paper: String,
        /// Its width.
        width: f64,
        /// Its height.
        height: f64,
        /// The margin asked for.
        margin: f64,
    },
    /// A scale that is not a positive finite number.
    #[error("scale must be a positive number of mm per model unit, not {0}")]
    BadScale(f64),
}

impl Paper {
    /// A paper of the given size in mm.
    pub fn new(name: impl Into<String>, width: f64, height: f64) -> Self {
        Self {
            name: name.into(),
            width,
            height,
        }
    }

    /// The whole sheet as a rectangle in page mm.
    pub fn rect(&self) -> Rect {
        Rect::new(DVec2::ZERO, DVec2::new(self.width, self.height))
    }

    /// The sheet less a margin all round.
    pub fn inset(&self, margin: f64) -> Result<Rect, PageError> {
        let r = self.rect();
        let (lo, hi) = (r.min + DVec2::splat(margin), r.max - DVec2::splat(margin));
        if margin.is_nan() || margin < 0.0 || lo.x >= hi.x || lo.y >= hi.y {
            return Err(PageError::NoRoom {
                paper: self.name.clone(),
                width: self.width,
                height: self.height,
                margin,
            });
        }
        Ok(Rect::new(lo, hi))
    }
}

impl std::str::FromStr for Paper {
    type Err = PageError;

    /// `a4`, `a3`, `a5`, `letter`, `legal`, `tabloid` (portrait), any of them
    /// with `-landscape`, or `WIDTHxHEIGHTmm` (e.g. `300x200mm`).
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let lower = s.trim().to_ascii_lowercase();
        let unknown = || PageError::UnknownPaper(s.to_string());
        let (base, landscape) = match lower.strip_suffix("-landscape") {
            Some(b) => (b, true),
            None => (lower.as_str(), false),
        };
        let (w, h) = match base {
            "a5" => (148.0, 210.0),
            "a4" => (210.0, 297.0),
            "a3" => (297.0, 420.0),
            "letter" => (215.9, 279.4),
            "legal" => (215.9, 355.6),
            "tabloid" => (279.4, 431.8),
            custom => {
                let dims = custom.strip_suffix("mm").ok_or_else(unknown)?;
                let (w, h) = dims.split_once('x').ok_or_else(unknown)?;
                let w: f64 = w.trim().parse().map_err(|_| unknown())?;
                let h: f64 = h.trim().parse().map_err(|_| unknown())?;
                if !(w.is_finite() && h.is_finite() && w > 0.0 && h > 0.0) {
                    return Err(unknown());
                }
                (w, h)
            }
        };
        let (w, h) = if landscape { (h, w) } else { (w, h) };
        Ok(Paper::new(lower, w, h))
    }
}

/// How the picture plane is scaled onto the drawing area (not to be
/// confused with [`crate::device::Placement`], where a sheet lies on a
/// device's paper).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Scaling {
    /// Scale uniformly so the union of all frames fills the area, centred.
    Fit,
    /// A fixed scale in mm per model unit, with the picture-plane origin
    /// (the line of sight) at the centre of the area.
    Scale(f64),
}

/// A uniform scale and offset from the picture plane (model units) to page mm.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PageMap {
    /// mm per model unit on the picture plane.
    pub scale: f64,
    /// Where the picture-plane origin lands, in page mm.
    pub offset: DVec2,
}

impl PageMap {
    /// The mapping that places `bounds` (picture plane) in `area` (page mm)
    /// as `scaling` says. An empty or degenerate `bounds` is centred.
    pub fn new(bounds: Option<Rect>, area: Rect, scaling: Scaling) -> Result<Self, PageError> {
        match scaling {
            Scaling::Scale(s) => {
                if !(s.is_finite() && s > 0.0) {
                    return Err(PageError::BadScale(s));
                }
                Ok(Self {
                    scale: s,
                    offset: area.centre(),
                })
            }
            Scaling::Fit => {
                let Some(b) = bounds else {
                    return Ok(Self {
                        scale: 1.0,
                        offset: area.centre(),
                    });
                };
                let size = b.size();
                let avail = area.size();
                let sx = if size.x > 0.0 {
                    avail.x / size.x
                } else {
                    f64::INFINITY
                };
                let sy = if size.y > 0.0 {
                    avail.y / size.y
                } else {
                    f64::INFINITY
                };
                let scale = match sx.min(sy) {
                    s if s.is_finite() => s,
                    _ => 1.0,
                };
                Ok(Self {
                    scale,
                    offset: area.centre() - b.centre() * scale,
                })
            }
        }
    }

    /// A picture-plane point in page mm.
    pub fn apply(&self, p: DVec2) -> DVec2 {
        p * self.scale + self.offset
    }

    /// A picture-plane polyline in page mm.
    pub fn polyline(&self, line: &Polyline) -> Polyline {
        line.map(|p| self.apply(p))
    }
}

/// `COLSxROWS` cells on a sheet, for a contact sheet of frames.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Tile {
    /// Columns, ≥ 1.
    pub cols: usize,
    /// Rows, ≥ 1.
    pub rows: usize,
}

impl std::str::FromStr for Tile {
    type Err = PageError;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let bad = || PageError::BadTile(s.to_string());
        let (c, r) = s
            .trim()
            .to_ascii_lowercase()
            .split_once('x')
            .map(|(c, r)| (c.to_string(), r.to_string()))
            .ok_or_else(bad)?;
        let cols: usize = c.trim().parse().map_err(|_| bad())?;
        let rows: usize = r.trim().parse().map_err(|_| bad())?;
        if cols == 0 || rows == 0 {
            return Err(bad());
        }
        Ok(Tile { cols, rows })
    }
}

impl Tile {
    /// The cells of `area`, left to right then top to bottom (page y is up,
    /// so the first row is the highest), separated by `gap` mm.
    pub fn cells(&self, area: Rect, gap: f64) -> Vec<Rect> {
        let size = area.size();
        let w = (size.x - gap * (self.cols as f64 - 1.0)) / self.cols as f64;
        let h = (size.y - gap * (self.rows as f64 - 1.0)) / self.rows as f64;
        let mut out = Vec::with_capacity(self.cols * self.rows);
        for row in 0..self.rows {
            for col in 0..self.cols {
                let x0 = area.min.x + col as f64 * (w + gap);
                let y1 = area.max.y - row as f64 * (h + gap);
                out.push(Rect::new(DVec2::new(x0, y1 - h), DVec2::new(x0 + w, y1)));
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_names_and_custom_sizes() {
        let a4: Paper = "A4".parse().unwrap();
        assert_eq!((a4.width, a4.height), (210.0, 297.0));
        let l: Paper = "a4-landscape".parse().unwrap();
        assert_eq!((l.width, l.height), (297.0, 210.0));
        let c: Paper = "300x200mm".parse().unwrap();
        assert_eq!((c.width, c.height), (300.0, 200.0));
        for bad in ["b5", "300x200", "0x10mm", "axbmm", "-3x4mm", "infx3mm"] {
            assert!(bad.parse::<Paper>().is_err(), "{bad} should be refused");
        }
    }

    #[test]
    fn margin_that_leaves_no_room_is_refused() {
        let p = Paper::new("tiny", 20.0, 10.0);
        assert!(p.inset(4.0).is_ok());
        assert!(matches!(p.inset(5.0), Err(PageError::NoRoom { .. })));
        assert!(p.inset(f64::NAN).is_err());
    }

    #[test]
    fn fit_scales_uniformly_and_centres() {
        // A 2 x 1 picture into a 100 x 100 area at (10,10): scale 50, centred vertically.
        let bounds = Rect::new(DVec2::new(-1.0, 0.0), DVec2::new(1.0, 1.0));
        let area = Rect::new(DVec2::new(10.0, 10.0), DVec2::new(110.0, 110.0));
        let m = PageMap::new(Some(bounds), area, Scaling::Fit).unwrap();
        assert_eq!(m.scale, 50.0);
        assert_eq!(m.apply(DVec2::new(-1.0, 0.0)), DVec2::new(10.0, 35.0));
        assert_eq!(m.apply(DVec2::new(1.0, 1.0)), DVec2::new(110.0, 85.0));
    }

    #[test]
    fn explicit_scale_puts_the_line_of_sight_at_the_centre() {
        let area = Rect::new(DVec2::ZERO, DVec2::new(200.0, 100.0));
        let m = PageMap::new(None, area, Scaling::Scale(2.0)).unwrap();
        assert_eq!(m.apply(DVec2::new(1.0, -1.0)), DVec2::new(102.0, 48.0));
        assert!(PageMap::new(None, area, Scaling::Scale(0.0)).is_err());
    }

    #[test]
    fn tiles_run_left_to_right_from_the_top() {
        let t: Tile = "2x2".parse().unwrap();
        let cells = t.cells(Rect::new(DVec2::ZERO, DVec2::new(110.0, 110.0)), 10.0);
        assert_eq!(cells.len(), 4);
        assert_eq!(
            cells[0],
            Rect::new(DVec2::new(0.0, 60.0), DVec2::new(50.0, 110.0))
        );
        assert_eq!(
            cells[1],
            Rect::new(DVec2::new(60.0, 60.0), DVec2::new(110.0, 110.0))
        );
        assert_eq!(
            cells[3],
            Rect::new(DVec2::new(60.0, 0.0), DVec2::new(110.0, 50.0))
        );
        for bad in ["0x3", "3", "ax2", "2x-1"] {
            assert!(bad.parse::<Tile>().is_err(), "{bad} should be refused");
        }
    }
}
