//! SVG pages: a [`Sheet`] as a document in millimetres, each layer an
//! Inkscape layer, each polyline one stroked `<path>`.

use std::fmt::Write as _;

use svg::Document;
use svg::node::element::{Group, Path, Rectangle};

use crate::geom::Polyline;
use crate::page::{Layer, Sheet};

/// How the SVG looks.
#[derive(Debug, Clone, PartialEq)]
pub struct SvgOptions {
    /// Stroke width in mm.
    pub stroke_width: f64,
    /// Stroke colour (any SVG colour).
    pub stroke: String,
    /// Draw the paper's edge as a thin grey rectangle.
    pub paper_outline: bool,
}

impl Default for SvgOptions {
    fn default() -> Self {
        Self {
            stroke_width: 0.3,
            stroke: "black".to_string(),
            paper_outline: false,
        }
    }
}

/// The SVG path data of a polyline in page mm (y up), flipped for SVG (y down)
/// on a sheet `height` mm tall, with three decimals (1 µm).
pub fn path_data(line: &Polyline, height: f64) -> String {
    let mut d = String::with_capacity(line.points.len() * 18);
    for (i, p) in line.points.iter().enumerate() {
        let cmd = if i == 0 { 'M' } else { 'L' };
        // Writing to a String cannot fail.
        let _ = write!(d, "{}{} {}", cmd, fmt_mm(p.x), fmt_mm(height - p.y));
        if i + 1 < line.points.len() {
            d.push(' ');
        }
    }
    if line.closed && line.points.len() > 1 {
        d.push_str(" Z");
    }
    d
}

/// A length in mm with at most three decimals and no trailing zeros.
fn fmt_mm(v: f64) -> String {
    let s = format!("{v:.3}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    match s {
        "-0" | "" => "0".to_string(),
        s => s.to_string(),
    }
}

/// The whole sheet as an SVG document.
pub fn sheet_document(sheet: &Sheet, opts: &SvgOptions) -> Document {
    let (w, h) = (sheet.paper.width, sheet.paper.height);
    let mut doc = Document::new()
        .set("width", format!("{}mm", fmt_mm(w)))
        .set("height", format!("{}mm", fmt_mm(h)))
        .set("viewBox", format!("0 0 {} {}", fmt_mm(w), fmt_mm(h)))
        .set(
            "xmlns:inkscape",
            "http://www.inkscape.org/namespaces/inkscape",
        );
    if opts.paper_outline {
        doc = doc.add(
            Rectangle::new()
                .set("x", 0)
                .set("y", 0)
                .set("width", fmt_mm(w))
                .set("height", fmt_mm(h))
                .set("fill", "none")
                .set("stroke", "#bbbbbb")
                .set("stroke-width", fmt_mm(opts.stroke_width / 2.0)),
        );
    }
    // Layers inside a group (a frame's colour layers with `--layers`) go
    // into one Inkscape layer of the group's name, in the order they come.
    let mut outer: Option<(String, Group)> = None;
    let mut groups = 0;
    for (i, layer) in sheet.layers.iter().enumerate() {
        let g = layer_group(layer, i, h, opts);
        if outer.as_ref().map(|(name, _)| Some(name)) != Some(layer.group.as_ref()) {
            if let Some((_, done)) = outer.take() {
                doc = doc.add(done);
            }
            if let Some(name) = &layer.group {
                groups += 1;
                let parent = Group::new()
                    .set("id", format!("group{groups}"))
                    .set("inkscape:groupmode", "layer")
                    .set("inkscape:label", name.clone());
                outer = Some((name.clone(), parent));
            }
        }
        match outer.take() {
            Some((name, parent)) => outer = Some((name, parent.add(g))),
            None => doc = doc.add(g),
        }
    }
    if let Some((_, done)) = outer {
        doc = doc.add(done);
    }
    doc
}

/// Layer `i` (0-based on its sheet) as an Inkscape layer: `id` `layerN`,
/// its name as the label, the stroke on the group (its colour, or the
/// default stroke for an uncoloured layer). A top-level colour layer's N
/// is its colour's number, so that vpype (which takes a layer's number from
/// the group's id) reads the layer of pen N as its layer N.
fn layer_group(layer: &Layer, i: usize, h: f64, opts: &SvgOptions) -> Group {
    // Inside a group the numbers repeat from frame to frame: the place on
    // the sheet keeps the ids unique.
    let id = match (layer.number, &layer.group) {
        (Some(n), None) => n,
        _ => i + 1,
    };
    let stroke = layer
        .colour
        .map_or_else(|| opts.stroke.clone(), |c| c.to_string());
    let mut g = Group::new()
        .set("id", format!("layer{}", id))
        .set("inkscape:groupmode", "layer")
        .set("inkscape:label", layer.name.clone())
        .set("fill", "none")
        .set("stroke", stroke)
        .set("stroke-width", fmt_mm(opts.stroke_width))
        .set("stroke-linecap", "round")
        .set("stroke-linejoin", "round");
    if layer.colour.is_some() {
        // As vpype writes a layer (Inkscape shows it).
        g = g.set("style", "display:inline");
    }
    for line in layer.lines.iter().filter(|l| l.points.len() > 1) {
        g = g.add(Path::new().set("d", path_data(line, h)));
    }
    g
}

/// The whole sheet as SVG text.
pub fn sheet_to_string(sheet: &Sheet, opts: &SvgOptions) -> String {
    let mut s = sheet_document(sheet, opts).to_string();
    s.push('\n');
    s
}

#[cfg(test)]
mod tests {
    use glam::DVec2;

    use super::*;
    use crate::page::Paper;

    #[test]
    fn path_data_flips_y_and_closes() {
        let tri = Polyline::closed(vec![
            DVec2::new(0.0, 0.0),
            DVec2::new(10.0, 0.0),
            DVec2::new(10.0, 5.25),
        ]);
        assert_eq!(path_data(&tri, 100.0), "M0 100 L10 100 L10 94.75 Z");
        let open = Polyline::open(vec![DVec2::new(1.23456, 2.0), DVec2::new(-0.0001, 3.0)]);
        assert_eq!(path_data(&open, 10.0), "M1.235 8 L0 7");
    }

    #[test]
    fn document_has_mm_size_viewbox_and_one_path_per_line() {
        let sheet = Sheet {
            paper: Paper::new("a4", 210.0, 297.0),
            layers: vec![
                Layer::new(
                    "frame 0001",
                    vec![
                        Polyline::open(vec![DVec2::ZERO, DVec2::ONE]),
                        Polyline::open(vec![DVec2::ONE, DVec2::splat(2.0)]),
                        Polyline::open(vec![DVec2::ONE]), // a lone point draws nothing
                    ],
                ),
                Layer::new(
                    "frame 0002",
                    vec![Polyline::open(vec![DVec2::ZERO, DVec2::X])],
                ),
            ],
        };
        let text = sheet_to_string(&sheet, &SvgOptions::default());
        assert!(text.contains(r#"width="210mm""#), "{text}");
        assert!(text.contains(r#"height="297mm""#), "{text}");
        assert!(text.contains(r#"viewBox="0 0 210 297""#), "{text}");
        assert_eq!(text.matches("<path").count(), 3, "{text}");
        assert_eq!(text.matches(r#"inkscape:groupmode="layer""#).count(), 2);
        assert!(text.contains(r#"inkscape:label="frame 0002""#));
        assert!(text.contains(r#"fill="none""#));
    }
}
