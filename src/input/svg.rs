//! Reading any SVG into a [`Sheet`] through resvg's `usvg`.
//!
//! Lines, polylines, polygons, rectangles, circles, ellipses and paths are
//! read as polylines (curves flattened to a tolerance in page mm); transforms
//! and nested groups are applied. Layers are read the way vpype reads them:
//! every top-level group (`<g>` directly in the `<svg>`, an Inkscape layer
//! or not) becomes a [`Layer`] named by its `inkscape:label` (else its
//! `id`), in document order, with what is nested inside it (sub-layers
//! too); its number is the one in an `id` such as `layer3`, and its colour
//! the stroke its paths are drawn with when the group sets one. Drawing
//! outside any group goes to a first layer named [`UNLAYERED`]. A layer
//! whose name starts with `%` is a documentation layer (AxiDraw's
//! convention): it is not drawn, and said so. With
//! [`ReadOptions::by_stroke`] the lines are regrouped instead into one
//! layer per distinct stroke colour, in order of first appearance (as
//! `vpype read --attr stroke` does). Units: the SVG's width and height (in mm, cm, in, pt, pc or
//! px) give the paper; user units map through the `viewBox`, and absent
//! that are CSS px at 96 dpi. Page coordinates have their origin at the
//! lower-left, y up.

use std::collections::HashMap;
use std::path::Path;

use glam::DVec2;
use resvg::usvg;
use usvg::roxmltree;
use usvg::tiny_skia_path::PathSegment;

use crate::colour::Rgb;
use crate::geom::Polyline;
use crate::page::{Layer, Paper, Sheet};

/// The name of the layer holding drawing outside any Inkscape layer.
pub const UNLAYERED: &str = "unlayered";

/// Millimetres per CSS px.
const MM_PER_PX: f64 = 25.4 / 96.0;

const INKSCAPE_NS: &str = "http://www.inkscape.org/namespaces/inkscape";

/// Why an SVG could not be read.
#[derive(Debug, thiserror::Error)]
pub enum SvgError {
    /// The file could not be read.
    #[error("{file}: cannot read")]
    Io {
        /// The file.
        file: String,
        /// What went wrong.
        source: std::io::Error,
    },
    /// The text is not well-formed XML.
    #[error("{file}:{line}:{col}: malformed SVG: {message}")]
    Xml {
        /// The file.
        file: String,
        /// 1-based line.
        line: u32,
        /// 1-based column.
        col: u32,
        /// What the XML parser expected.
        message: String,
    },
    /// Well-formed XML that is not a usable SVG (no `<svg>` root, no size…).
    #[error("{file}: not a usable SVG: {message}")]
    Svg {
        /// The file.
        file: String,
        /// What is wrong.
        message: String,
    },
}

/// What reading an SVG left out, and why (the first place, and how many
/// more like it).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Skipped {
    /// The first one: 1-based line and column in the file.
    pub line: u32,
    /// Its column.
    pub col: u32,
    /// How many were left out this way.
    pub count: usize,
    /// What and why, in words.
    pub why: String,
}

/// An SVG read: the sheet, and what was left out of it.
#[derive(Debug, Clone)]
pub struct SvgRead {
    /// The drawing.
    pub sheet: Sheet,
    /// What could not be drawn, by kind.
    pub skipped: Vec<Skipped>,
}

/// How to read an SVG.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReadOptions {
    /// Curves are flattened to within this many mm.
    pub tolerance: f64,
    /// One layer per distinct stroke colour instead of per top-level group.
    pub by_stroke: bool,
}

/// Reads the SVG file at `path`, flattening curves to within `tolerance` mm,
/// and says what it left out.
pub fn read_svg_file(path: &Path, tolerance: f64) -> Result<SvgRead, SvgError> {
    read_svg_file_with(
        path,
        &ReadOptions {
            tolerance,
            by_stroke: false,
        },
    )
}

/// [`read_svg_file`] with `opts`.
pub fn read_svg_file_with(path: &Path, opts: &ReadOptions) -> Result<SvgRead, SvgError> {
    let file = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|source| SvgError::Io {
        file: file.clone(),
        source,
    })?;
    let text = String::from_utf8(bytes).map_err(|e| SvgError::Svg {
        file: file.clone(),
        message: format!("not UTF-8 text (byte {})", e.utf8_error().valid_up_to()),
    })?;
    read_svg_with(&text, opts, &file)
}

/// Reads SVG `text` (named `file` in messages), flattening curves to within
/// `tolerance` mm.
pub fn read_svg_str(text: &str, tolerance: f64, file: &str) -> Result<Sheet, SvgError> {
    read_svg(text, tolerance, file).map(|r| r.sheet)
}

/// Reads SVG `text` (named `file` in messages), flattening curves to within
/// `tolerance` mm, and says what it left out: text, images, path data
/// that is not valid past some point, points that are not finite.
pub fn read_svg(text: &str, tolerance: f64, file: &str) -> Result<SvgRead, SvgError> {
    read_svg_with(
        text,
        &ReadOptions {
            tolerance,
            by_stroke: false,
        },
        file,
    )
}

/// [`read_svg`] with `opts`.
pub fn read_svg_with(text: &str, opts: &ReadOptions, file: &str) -> Result<SvgRead, SvgError> {
    let tolerance = opts.tolerance;
    let xml_err = |e: roxmltree::Error| {
        let pos = e.pos();
        SvgError::Xml {
            file: file.to_string(),
            line: pos.row,
            col: pos.col,
            message: e.to_string(),
        }
    };
    let popts = || roxmltree::ParsingOptions {
        allow_dtd: true,
        ..Default::default()
    };
    let doc = roxmltree::Document::parse_with_options(text, popts()).map_err(xml_err)?;
    let mut skipped = undrawable(&doc);
    // Give every layer group an id so it can be found again in usvg's tree.
    let mut named = text.to_string();
    let mut inserts: Vec<(usize, String)> = Vec::new();
    let mut layers: Vec<(String, String)> = Vec::new(); // (id, label)
    let mut numbers: Vec<Option<usize>> = Vec::new();
    let mut stroked: Vec<bool> = Vec::new();
    let mut seen: HashMap<String, usize> = HashMap::new();
    for node in doc.root_element().children().filter(|n| is_layer(n)) {
        let label = node
            .attribute((INKSCAPE_NS, "label"))
            .or_else(|| node.attribute("id"))
            .map_or_else(|| format!("layer {}", layers.len() + 1), str::to_string);
        numbers.push(node.attribute("id").and_then(layer_number));
        stroked.push(
            node.attribute("stroke").is_some()
                || node
                    .attribute("style")
                    .is_some_and(|s| s.split(';').any(|d| d.trim().starts_with("stroke:"))),
        );
        let id = match node.attribute("id") {
            Some(id) if !seen.contains_key(id) => id.to_string(),
            _ => {
                let id = format!("ovoid-layer-{}", layers.len() + 1);
                if node.attribute("id").is_none() {
                    inserts.push((node.range().start + 2, format!(" id=\"{id}\"")));
                }
                id
            }
        };
        seen.insert(id.clone(), layers.len());
        layers.push((id, label));
    }
    for (at, attr) in inserts.iter().rev() {
        named.insert_str(*at, attr);
    }
    let doc = if inserts.is_empty() {
        doc
    } else {
        roxmltree::Document::parse_with_options(&named, popts()).map_err(xml_err)?
    };
    let tree =
        usvg::Tree::from_xmltree(&doc, &usvg::Options::default()).map_err(|e| SvgError::Svg {
            file: file.to_string(),
            message: e.to_string(),
        })?;
    let size = tree.size();
    let paper = Paper {
        name: format!("{file} page"),
        width: f64::from(size.width()) * MM_PER_PX,
        height: f64::from(size.height()) * MM_PER_PX,
    };
    let mut reader = Reader {
        layer_of: seen,
        lines: vec![Vec::new(); layers.len() + 1],
        height: paper.height,
        tolerance: tolerance.max(1e-6),
        non_finite: 0,
    };
    reader.group(tree.root(), 0);
    if reader.non_finite > 0 {
        skipped.push(Skipped {
            line: 1,
            col: 1,
            count: reader.non_finite,
            why: "point(s) too far out to draw (coordinates beyond f32 range)".into(),
        });
    }
    let mut out = Vec::new();
    if opts.by_stroke {
        out = by_stroke(reader.lines);
    } else {
        let mut groups = reader.lines.into_iter();
        let unlayered = groups.next().unwrap_or_default();
        if layers.is_empty() || !unlayered.is_empty() {
            let lines = unlayered.into_iter().map(|(l, _)| l).collect();
            out.push(Layer::new(UNLAYERED.to_string(), lines));
        }
        for (((_, label), lines), (number, stroked)) in layers
            .into_iter()
            .zip(groups)
            .zip(numbers.into_iter().zip(stroked))
        {
            let colour = lines.iter().find_map(|(_, c)| *c).filter(|_| stroked);
            let mut layer = Layer::new(label, lines.into_iter().map(|(l, _)| l).collect());
            layer.colour = colour;
            layer.number = number;
            out.push(layer);
        }
    }
    // Documentation layers are not drawn.
    let mut docs = out
        .iter()
        .filter(|l| l.name.starts_with('%'))
        .map(|l| format!("'{}'", l.name))
        .peekable();
    if docs.peek().is_some() {
        let names: Vec<String> = docs.collect();
        skipped.push(Skipped {
            line: 1,
            col: 1,
            count: names.len(),
            why: format!(
                "layer(s) {} not drawn: a layer whose name starts with % is a documentation \
                 layer",
                names.join(", ")
            ),
        });
        out.retain(|l| !l.name.starts_with('%'));
    }
    Ok(SvgRead {
        sheet: Sheet { paper, layers: out },
        skipped,
    })
}

/// The elements a pen cannot draw, and path data that is not valid (drawn
/// only up to its first error, as SVG renderers do), by kind.
fn undrawable(doc: &roxmltree::Document) -> Vec<Skipped> {
    let mut out: Vec<Skipped> = Vec::new();
    let mut note = |node: roxmltree::Node, why: String| {
        if let Some(s) = out.iter_mut().find(|s| s.why == why) {
            s.count += 1;
            return;
        }
        let pos = doc.text_pos_at(node.range().start);
        out.push(Skipped {
            line: pos.row,
            col: pos.col,
            count: 1,
            why,
        });
    };
    for node in doc.descendants().filter(roxmltree::Node::is_element) {
        let in_text = node
            .ancestors()
            .skip(1)
            .any(|a| a.tag_name().name() == "text");
        match node.tag_name().name() {
            "text" if !in_text => note(
                node,
                "<text> not drawn: text is not read (convert it to paths first, e.g. \
                 Inkscape's Path > Object to Path)"
                    .into(),
            ),
            "image" => note(
                node,
                "<image> not drawn: a pen cannot draw a raster image".into(),
            ),
            "path" => {
                if let Some((at, word)) = node.attribute("d").and_then(bad_path_data) {
                    note(
                        node,
                        format!(
                            "<path> drawn only up to its first error: its data is not valid \
                             at character {} (`{word}`)",
                            at + 1
                        ),
                    );
                }
            }
            _ => {}
        }
    }
    out
}

/// Where path data stops being valid (byte offset and the word there):
/// anything but command letters, numbers, spaces and commas.
fn bad_path_data(d: &str) -> Option<(usize, &str)> {
    let b = d.as_bytes();
    let mut i = 0;
    while i < b.len() {
        let c = b[i];
        if c.is_ascii_whitespace() || c == b',' || b"MmLlHhVvCcSsQqTtAaZz".contains(&c) {
            i += 1;
            continue;
        }
        // A number: sign, digits, point, digits, exponent.
        let start = i;
        if c == b'+' || c == b'-' {
            i += 1;
        }
        let digits = |i: &mut usize| {
            let s = *i;
            while *i < b.len() && b[*i].is_ascii_digit() {
                *i += 1;
            }
            *i > s
        };
        let mut any = digits(&mut i);
        if i < b.len() && b[i] == b'.' {
            i += 1;
            any |= digits(&mut i);
        }
        if any && i < b.len() && (b[i] == b'e' || b[i] == b'E') {
            let e = i;
            i += 1;
            if i < b.len() && (b[i] == b'+' || b[i] == b'-') {
                i += 1;
            }
            if !digits(&mut i) {
                i = e;
            }
        }
        if !any {
            let end = d[start..]
                .find(|c: char| c.is_ascii_whitespace() || c == ',')
                .map_or(d.len(), |n| start + n);
            return Some((start, &d[start..end]));
        }
    }
    None
}

/// Whether `n` is a group: a layer when it stands directly in the `<svg>`.
fn is_layer(n: &roxmltree::Node) -> bool {
    n.is_element() && n.tag_name().name() == "g"
}

/// The number of a layer id such as `layer3` (vpype's and Inkscape's
/// spelling).
fn layer_number(id: &str) -> Option<usize> {
    id.strip_prefix("layer")
        .filter(|d| !d.is_empty() && d.bytes().all(|b| b.is_ascii_digit()))
        .and_then(|d| d.parse().ok())
        .filter(|&n| n >= 1)
}

/// The lines regrouped by stroke colour, one layer per colour in order of
/// first appearance, named `N #rrggbb`; lines drawn without a colour
/// stroke last, in a layer of their own.
fn by_stroke(groups: Vec<Vec<(Polyline, Option<Rgb>)>>) -> Vec<Layer> {
    let mut layers: Vec<Layer> = Vec::new();
    let mut plain: Vec<Polyline> = Vec::new();
    for (line, colour) in groups.into_iter().flatten() {
        let Some(c) = colour else {
            plain.push(line);
            continue;
        };
        match layers.iter_mut().find(|l| l.colour == Some(c)) {
            Some(l) => l.lines.push(line),
            None => {
                let n = layers.len() + 1;
                let mut l = Layer::new(format!("{n} {c}"), vec![line]);
                l.colour = Some(c);
                l.number = Some(n);
                layers.push(l);
            }
        }
    }
    if !plain.is_empty() {
        layers.push(Layer::new("no stroke", plain));
    }
    layers
}

struct Reader {
    /// Layer id → index in `layers` (its lines are at index + 1).
    layer_of: HashMap<String, usize>,
    /// Each layer's lines, with their stroke colour.
    lines: Vec<Vec<(Polyline, Option<Rgb>)>>,
    height: f64,
    tolerance: f64,
    /// Points left out for not being finite.
    non_finite: usize,
}

impl Reader {
    fn group(&mut self, g: &usvg::Group, layer: usize) {
        for child in g.children() {
            match child {
                usvg::Node::Group(sub) => {
                    let inner = self.layer_of.get(sub.id()).map_or(layer, |&i| i + 1);
                    self.group(sub, inner);
                }
                usvg::Node::Path(p) if p.is_visible() => self.path(p, layer),
                _ => {}
            }
        }
    }

    fn path(&mut self, p: &usvg::Path, layer: usize) {
        let t = p.abs_transform();
        let (sx, kx, ky, sy, tx, ty) = (
            f64::from(t.sx),
            f64::from(t.kx),
            f64::from(t.ky),
            f64::from(t.sy),
            f64::from(t.tx),
            f64::from(t.ty),
        );
        let h = self.height;
        let map = |pt: usvg::tiny_skia_path::Point| {
            let (x, y) = (f64::from(pt.x), f64::from(pt.y));
            DVec2::new(
                (sx * x + kx * y + tx) * MM_PER_PX,
                h - (ky * x + sy * y + ty) * MM_PER_PX,
            )
        };
        let colour = p.stroke().and_then(|s| match s.paint() {
            usvg::Paint::Color(c) => Some(Rgb::new(c.red, c.green, c.blue)),
            _ => None,
        });
        let mut cur: Vec<DVec2> = Vec::new();
        let mut out: Vec<Polyline> = Vec::new();
        let out = &mut out;
        let lost = &mut self.non_finite;
        let tol = self.tolerance;
        for seg in p.data().segments() {
            match seg {
                PathSegment::MoveTo(a) => {
                    finish(out, std::mem::take(&mut cur), false, lost);
                    cur.push(map(a));
                }
                PathSegment::LineTo(a) => cur.push(map(a)),
                PathSegment::QuadTo(c, a) => {
                    let p0 = cur.last().copied().unwrap_or(map(c));
                    let (p1, p2) = (map(c), map(a));
                    let dd = (p0 - 2.0 * p1 + p2).length();
                    let n = segments_for(dd / (4.0 * tol));
                    for i in 1..=n {
                        let t = i as f64 / n as f64;
                        let u = 1.0 - t;
                        cur.push(p0 * (u * u) + p1 * (2.0 * u * t) + p2 * (t * t));
                    }
                }
                PathSegment::CubicTo(c1, c2, a) => {
                    let p0 = cur.last().copied().unwrap_or(map(c1));
                    let (p1, p2, p3) = (map(c1), map(c2), map(a));
                    let dd = (p0 - 2.0 * p1 + p2)
                        .length()
                        .max((p1 - 2.0 * p2 + p3).length());
                    let n = segments_for(0.75 * dd / tol);
                    for i in 1..=n {
                        let t = i as f64 / n as f64;
                        let u = 1.0 - t;
                        cur.push(
                            p0 * (u * u * u)
                                + p1 * (3.0 * u * u * t)
                                + p2 * (3.0 * u * t * t)
                                + p3 * (t * t * t),
                        );
                    }
                }
                PathSegment::Close => {
                    let start = cur.first().copied();
                    finish(out, std::mem::take(&mut cur), true, lost);
                    // Drawing may continue from the closed subpath's start.
                    if let Some(s) = start {
                        cur.push(s);
                    }
                }
            }
        }
        finish(out, cur, false, lost);
        let lines = std::mem::take(out);
        self.lines[layer].extend(lines.into_iter().map(|l| (l, colour)));
    }
}

/// Chords for a curve whose error bound with n chords is `k / n²`.
fn segments_for(k: f64) -> usize {
    if k.is_finite() && k > 0.0 {
        (k.sqrt().ceil() as usize).clamp(1, 10_000)
    } else {
        1
    }
}

/// Pushes the subpath `pts` as a polyline (a lone point — a bare move — is
/// not drawn, nor are points that are not finite, which `lost` counts).
fn finish(out: &mut Vec<Polyline>, mut pts: Vec<DVec2>, closed: bool, lost: &mut usize) {
    // Coordinates beyond f32 (usvg's precision) come out infinite: not drawn.
    let n = pts.len();
    pts.retain(|p| p.is_finite());
    *lost += n - pts.len();
    if pts.len() < 2 {
        return;
    }
    if closed {
        if pts.len() > 2 && pts[0].distance(pts[pts.len() - 1]) < 1e-9 {
            pts.pop();
        }
        out.push(Polyline::closed(pts));
    } else {
        out.push(Polyline::open(pts));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn read(s: &str) -> Sheet {
        read_svg_str(s, 0.01, "t.svg").unwrap()
    }

    fn close(a: DVec2, b: DVec2) -> bool {
        a.distance(b) < 1e-4
    }

    /// The first line of the first layer starts at `a` and goes next to `b`.
    fn first_line_runs(s: &Sheet, a: DVec2, b: DVec2) {
        let l = &s.layers[0].lines[0];
        assert!(close(l.points[0], a), "{l:?}");
        assert!(close(l.points[1], b), "{l:?}");
    }

    const HEAD: &str = r#"<svg xmlns="http://www.w3.org/2000/svg" xmlns:inkscape="http://www.inkscape.org/namespaces/inkscape" width="100mm" height="50mm" viewBox="0 0 100 50">"#;

    #[test]
    fn top_level_groups_are_layers_with_their_numbers_and_colours() {
        let s = read(&format!(
            r##"{HEAD}<g id="layer3" stroke="#c82828" inkscape:label="red">
                 <line x1="1" y1="1" x2="2" y2="1"/>
                 <g inkscape:groupmode="layer" inkscape:label="sub"><line x1="3" y1="1" x2="4" y2="1"/></g>
               </g>
               <g id="plain"><line x1="1" y1="2" x2="2" y2="2" stroke="black"/></g>
               <g inkscape:groupmode="layer" inkscape:label="%notes"><line x1="1" y1="3" x2="2" y2="3" stroke="black"/></g>
               </svg>"##
        ));
        let got: Vec<(&str, Option<Rgb>, Option<usize>, usize)> = s
            .layers
            .iter()
            .map(|l| (l.name.as_str(), l.colour, l.number, l.lines.len()))
            .collect();
        // The sub-layer belongs to its top-level group; the `%` layer is
        // not drawn; a group without a stroke of its own has no colour.
        assert_eq!(
            got,
            [
                ("red", Some(Rgb::new(200, 40, 40)), Some(3), 2),
                ("plain", None, None, 1)
            ]
        );
        let r = read_svg(
            &format!(r#"{HEAD}<g inkscape:label="%doc"><line x1="1" y1="3" x2="2" y2="3" stroke="black"/></g><line x1="1" y1="3" x2="2" y2="3" stroke="black"/></svg>"#),
            0.01,
            "t.svg",
        )
        .unwrap();
        assert!(
            r.skipped.iter().any(|s| s.why.contains("'%doc' not drawn")),
            "{:?}",
            r.skipped
        );
    }

    #[test]
    fn by_stroke_makes_a_layer_per_colour_in_order_of_first_appearance() {
        let text = format!(
            r##"{HEAD}<g><line x1="1" y1="1" x2="2" y2="1" stroke="#1414c8"/><line x1="1" y1="2" x2="2" y2="2" stroke="red"/></g>
               <g><line x1="1" y1="3" x2="2" y2="3" stroke="#1414c8"/><rect x="5" y="5" width="2" height="2" fill="black"/></g></svg>"##
        );
        let opts = ReadOptions {
            tolerance: 0.01,
            by_stroke: true,
        };
        let s = read_svg_with(&text, &opts, "t.svg").unwrap().sheet;
        let got: Vec<(&str, Option<Rgb>, usize)> = s
            .layers
            .iter()
            .map(|l| (l.name.as_str(), l.colour, l.lines.len()))
            .collect();
        assert_eq!(
            got,
            [
                ("1 #1414c8", Some(Rgb::new(20, 20, 200)), 2),
                ("2 #ff0000", Some(Rgb::new(255, 0, 0)), 1),
                ("no stroke", None, 1)
            ]
        );
    }

    #[test]
    fn mm_viewbox_line_flips_y() {
        let s = read(
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="100mm" height="50mm" viewBox="0 0 100 50"><line x1="10" y1="5" x2="20" y2="5" stroke="black"/></svg>"#,
        );
        assert!((s.paper.width - 100.0).abs() < 1e-3 && (s.paper.height - 50.0).abs() < 1e-3);
        assert_eq!(s.layers.len(), 1);
        first_line_runs(&s, DVec2::new(10.0, 45.0), DVec2::new(20.0, 45.0));
    }

    #[test]
    fn px_units_are_96_dpi() {
        let s = read(
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="96" height="96"><polyline points="0,96 96,96" stroke="black" fill="none"/></svg>"#,
        );
        assert!((s.paper.width - 25.4).abs() < 1e-3);
        first_line_runs(&s, DVec2::new(0.0, 0.0), DVec2::new(25.4, 0.0));
    }

    #[test]
    fn transforms_and_layers() {
        let s = read(
            r#"<svg xmlns="http://www.w3.org/2000/svg" xmlns:inkscape="http://www.inkscape.org/namespaces/inkscape" width="100mm" height="100mm" viewBox="0 0 100 100">
              <g inkscape:groupmode="layer" inkscape:label="Ink">
                <g transform="translate(10,0)"><g transform="scale(2)"><polygon points="0,0 5,0 5,5"/></g></g>
              </g>
              <g inkscape:groupmode="layer" id="L2" inkscape:label="Second"><line x1="0" y1="0" x2="1" y2="0" stroke="black"/></g>
            </svg>"#,
        );
        let names: Vec<&str> = s.layers.iter().map(|l| l.name.as_str()).collect();
        assert_eq!(names, vec!["Ink", "Second"]);
        let tri = &s.layers[0].lines[0];
        assert!(tri.closed);
        assert_eq!(tri.points.len(), 3);
        assert!(close(tri.points[0], DVec2::new(10.0, 100.0)));
        assert!(close(tri.points[1], DVec2::new(20.0, 100.0)));
        assert!(close(tri.points[2], DVec2::new(20.0, 90.0)));
    }

    #[test]
    fn circle_is_flattened_within_tolerance() {
        let s = read(
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="100mm" height="100mm" viewBox="0 0 100 100"><circle cx="50" cy="50" r="20" fill="none" stroke="black"/></svg>"#,
        );
        let c = &s.layers[0].lines[0];
        assert!(c.closed);
        assert!(c.points.len() > 20, "{}", c.points.len());
        for w in c.stroke_points().collect::<Vec<_>>().windows(2) {
            let mid = (w[0] + w[1]) * 0.5;
            for p in [w[0], w[1]] {
                assert!((p.distance(DVec2::new(50.0, 50.0)) - 20.0).abs() < 0.02);
            }
            // A chord's midpoint sags inside the circle by less than 0.01 mm
            // plus the cubic's own deviation from a true circle (≈ 0.005 mm).
            assert!(20.0 - mid.distance(DVec2::new(50.0, 50.0)) < 0.016);
        }
    }

    #[test]
    fn malformed_xml_says_where() {
        let e = read_svg_str("<svg>\n  <g>\n</svg>", 0.01, "bad.svg").unwrap_err();
        let msg = e.to_string();
        assert!(msg.starts_with("bad.svg:3:"), "{msg}");
        assert!(matches!(e, SvgError::Xml { line: 3, .. }));
    }

    #[test]
    fn path_data_is_valid_up_to_its_first_bad_word() {
        for d in [
            "M 0 0 L 10 10",
            "m1,2l-3.5e2.5,.5z",
            "M0 0C1 2 3 4 5 6",
            "M1e-3-2E+2",
        ] {
            assert_eq!(bad_path_data(d), None, "{d}");
        }
        assert_eq!(bad_path_data("M 0 0 L 20 NaN L 3 3"), Some((11, "NaN")));
        assert_eq!(bad_path_data("M 0 0 L inf 2"), Some((8, "inf")));
        assert_eq!(bad_path_data("M 1 . 2"), Some((4, ".")));
    }

    #[test]
    fn what_cannot_be_drawn_is_counted_by_kind_with_its_first_place() {
        let r = read_svg(
            "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"10mm\" height=\"10mm\">\n\
             <text>a<tspan>b</tspan></text>\n<text>c</text>\n<line x1=\"0\" y1=\"0\" x2=\"1\" y2=\"1\" stroke=\"black\"/></svg>",
            0.01,
            "t.svg",
        )
        .unwrap();
        assert_eq!(r.skipped.len(), 1, "{:?}", r.skipped);
        assert_eq!(
            (r.skipped[0].line, r.skipped[0].col, r.skipped[0].count),
            (2, 1, 2)
        );
        assert_eq!(r.sheet.layers[0].lines.len(), 1);
    }

    #[test]
    fn non_svg_root_is_rejected() {
        let e = read_svg_str("<html/>", 0.01, "x.svg").unwrap_err();
        assert!(matches!(e, SvgError::Svg { .. }), "{e}");
    }
}
