//! Previews: sheets (or any SVG) rendered to PNG with resvg, animations as
//! APNG, and an overlay of the pen-up travel and drawing order.
//!
//! A preview is the sheet's SVG (as [`crate::output::svg`] writes it, with the
//! paper's outline) plus optional overlays, rasterised on a white background
//! at a chosen resolution. resvg is built without text support, so numbers
//! on a preview (the drawing order, a plot time) are drawn as stroked
//! seven-segment digits ([`glyphs`]).

pub mod apng;
pub mod contact;
pub mod device;
pub mod glyphs;
pub mod travel;

use glam::DVec2;
use resvg::{tiny_skia, usvg};
use svg::node::element::{Group, Path};

use crate::geom::Polyline;
use crate::output::svg::{SvgOptions, path_data, sheet_document};
use crate::page::Sheet;

pub use apng::{ApngEncoder, encode_apng};
pub use contact::{best_tile, contact_tile};
pub use travel::TravelOverlay;

/// The most pixels a preview may have (about 16k × 16k at 24 bits).
pub const MAX_PIXELS: u64 = 1 << 28;

/// Millimetres per inch.
const MM_PER_INCH: f64 = 25.4;

/// How a preview looks.
#[derive(Debug, Clone, PartialEq)]
pub struct PreviewOptions {
    /// Resolution in dots per inch (96 is one CSS pixel per pixel).
    pub dpi: f64,
    /// Stroke width of the drawing in mm; `None` for the thicker of 0.3 mm
    /// and one pixel, so that lines stay visible at low resolution.
    pub stroke_width: Option<f64>,
    /// Overlay the pen-up travel (red, dashed) and number the polylines in
    /// drawing order.
    pub travel: bool,
    /// A note in seven-segment digits in the paper's top-left corner (digits,
    /// `:`, `.`, `-` and spaces; for example an estimated plot time).
    pub note: Option<String>,
    /// The stroke colour of each layer, bottom first (any SVG colour); layers
    /// past the end of the list, or all when it is empty, are black.
    pub layer_colours: Vec<String>,
}

impl Default for PreviewOptions {
    fn default() -> Self {
        Self {
            dpi: 96.0,
            stroke_width: None,
            travel: false,
            note: None,
            layer_colours: Vec::new(),
        }
    }
}

impl PreviewOptions {
    /// One pixel at this resolution, in mm.
    pub fn pixel_mm(&self) -> f64 {
        MM_PER_INCH / self.dpi
    }

    /// The stroke width used for the drawing, mm.
    pub fn stroke_mm(&self) -> f64 {
        self.stroke_width
            .unwrap_or_else(|| self.pixel_mm().max(0.3))
    }

    /// The height of overlay digits, mm: 2.5 mm, or 7 pixels when that is more.
    pub fn digit_mm(&self) -> f64 {
        (7.0 * self.pixel_mm()).max(2.5)
    }
}

/// Why a preview could not be made.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PreviewError {
    /// The resolution is not a positive finite number.
    #[error("resolution must be a positive number of dots per inch, not {0}")]
    BadDpi(f64),
    /// The input is not an SVG document resvg can read.
    #[error("not an SVG document that can be drawn ({0}); check that it opens in a browser")]
    Svg(String),
    /// The image would be too large to hold in memory.
    #[error(
        "a {width} x {height} pixel image is too large (at most {MAX_PIXELS} pixels); lower the resolution"
    )]
    TooLarge {
        /// Width in pixels.
        width: u64,
        /// Height in pixels.
        height: u64,
    },
    /// An animation was asked for with no frames.
    #[error("an animation needs at least one frame")]
    NoFrames,
    /// The frames of an animation differ in size.
    #[error(
        "frame {index} is {got:?} pixels but the first frame is {want:?}; every frame must be the same size"
    )]
    FrameSize {
        /// The 1-based frame number.
        index: usize,
        /// Its (width, height).
        got: (u32, u32),
        /// The first frame's (width, height).
        want: (u32, u32),
    },
    /// The PNG encoder failed.
    #[error("cannot encode PNG: {0}")]
    Png(String),
}

/// An opaque RGBA image, 8 bits a channel, rows top to bottom.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Image {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// `width × height × 4` bytes: R, G, B, A.
    pub rgba: Vec<u8>,
}

impl Image {
    /// The RGBA value of pixel (`x`, `y`), `y` counted from the top.
    pub fn pixel(&self, x: u32, y: u32) -> Option<[u8; 4]> {
        if x >= self.width || y >= self.height {
            return None;
        }
        let i = (y as usize * self.width as usize + x as usize) * 4;
        self.rgba.get(i..i + 4).and_then(|p| p.try_into().ok())
    }

    /// Whether every pixel is a shade of grey (R = G = B).
    pub fn is_grey(&self) -> bool {
        self.rgba
            .chunks_exact(4)
            .all(|p| p[0] == p[1] && p[1] == p[2])
    }
}

/// One group of stroked polylines for the overlay.
fn stroked_group(id: &str, lines: &[Polyline], height: f64, colour: &str, width: f64) -> Group {
    let mut g = Group::new()
        .set("id", id)
        .set("fill", "none")
        .set("stroke", colour)
        .set("stroke-width", width)
        .set("stroke-linecap", "round")
        .set("stroke-linejoin", "round");
    for line in lines.iter().filter(|l| l.points.len() > 1) {
        g = g.add(Path::new().set("d", path_data(line, height)));
    }
    g
}

/// The preview's SVG: the sheet (each colour layer in its colour, the others in black or
/// `opts.layer_colours`) on its paper outline, the travel
/// overlay when asked for (from the pen's home at the lower-left corner),
/// and the note.
pub fn sheet_svg(sheet: &Sheet, opts: &PreviewOptions) -> String {
    let overlay = opts
        .travel
        .then(|| TravelOverlay::new(sheet.lines(), DVec2::ZERO, opts.digit_mm()));
    overlay_svg(sheet, overlay.as_ref(), opts)
}

/// The sheet's SVG with a given travel overlay (drawn when `opts.travel`)
/// and the note.
pub fn overlay_svg(
    sheet: &Sheet,
    overlay: Option<&TravelOverlay>,
    opts: &PreviewOptions,
) -> String {
    let stroke = opts.stroke_mm();
    let style = SvgOptions {
        stroke_width: stroke,
        stroke: "black".to_string(),
        paper_outline: true,
    };
    let h = sheet.paper.height;
    let outline = Sheet {
        paper: sheet.paper.clone(),
        layers: Vec::new(),
    };
    let mut doc = sheet_document(&outline, &style);
    for (i, layer) in sheet.layers.iter().enumerate() {
        // A colour layer in its colour; else as the options say, or black.
        let colour = match (layer.colour, opts.layer_colours.get(i)) {
            (Some(c), _) => c.to_string(),
            (None, Some(c)) => c.clone(),
            (None, None) => "black".to_string(),
        };
        doc = doc.add(stroked_group(
            &format!("layer{}", i + 1),
            &layer.lines,
            h,
            &colour,
            stroke,
        ));
    }
    let digits = opts.digit_mm();
    if let Some(overlay) = overlay.filter(|_| opts.travel) {
        let dash = format!("{:.3} {:.3}", 4.0 * stroke, 2.5 * stroke);
        doc = doc.add(
            stroked_group("travel", &overlay.moves, h, "#d62020", 0.6 * stroke)
                .set("stroke-dasharray", dash),
        );
        doc = doc.add(stroked_group(
            "order",
            &overlay.numbers,
            h,
            "#1f5fd0",
            (digits / 8.0).max(0.5 * opts.pixel_mm()),
        ));
    }
    if let Some(note) = &opts.note {
        // Twice the height of the order numbers, one digit in from the corner.
        let size = 2.0 * digits;
        let at = DVec2::new(digits, h - digits - size);
        let lines = glyphs::text(note, at, size);
        doc = doc.add(stroked_group(
            "note",
            &lines,
            h,
            "#1f5fd0",
            (size / 8.0).max(0.5 * opts.pixel_mm()),
        ));
    }
    let mut s = doc.to_string();
    s.push('\n');
    s
}

/// Rasterise SVG text or bytes at `dpi` on a white background. The image
/// covers the document's width and height (as a browser would show it at
/// 96 dpi, scaled by `dpi / 96`).
pub fn rasterize_svg(data: &[u8], dpi: f64) -> Result<Image, PreviewError> {
    if !(dpi.is_finite() && dpi > 0.0) {
        return Err(PreviewError::BadDpi(dpi));
    }
    let tree = usvg::Tree::from_data(data, &usvg::Options::default())
        .map_err(|e| PreviewError::Svg(e.to_string()))?;
    let size = tree.size();
    let scale = dpi / 96.0;
    let (w, h) = (
        (f64::from(size.width()) * scale).round().max(1.0),
        (f64::from(size.height()) * scale).round().max(1.0),
    );
    let too_large = || PreviewError::TooLarge {
        width: w as u64,
        height: h as u64,
    };
    if w * h > MAX_PIXELS as f64 || w > f64::from(u32::MAX) || h > f64::from(u32::MAX) {
        return Err(too_large());
    }
    let (width, height) = (w as u32, h as u32);
    let mut pixmap = tiny_skia::Pixmap::new(width, height).ok_or_else(too_large)?;
    pixmap.fill(tiny_skia::Color::WHITE);
    let transform = tiny_skia::Transform::from_scale(
        (w / f64::from(size.width())) as f32,
        (h / f64::from(size.height())) as f32,
    );
    resvg::render(&tree, transform, &mut pixmap.as_mut());
    // On an opaque white background premultiplied and straight alpha agree.
    Ok(Image {
        width,
        height,
        rgba: pixmap.take(),
    })
}

/// The preview of one sheet.
pub fn sheet_image(sheet: &Sheet, opts: &PreviewOptions) -> Result<Image, PreviewError> {
    rasterize_svg(sheet_svg(sheet, opts).as_bytes(), opts.dpi)
}

/// The image's samples as PNG stores them: one grey byte a pixel when
/// `grey`, else R, G, B (alpha dropped: previews are opaque).
pub(crate) fn samples(image: &Image, grey: bool) -> Vec<u8> {
    let px = image.rgba.chunks_exact(4);
    if grey {
        px.map(|p| p[0]).collect()
    } else {
        px.flat_map(|p| [p[0], p[1], p[2]]).collect()
    }
}

/// The PNG colour type for samples made with `grey`.
pub(crate) fn colour_type(grey: bool) -> png::ColorType {
    if grey {
        png::ColorType::Grayscale
    } else {
        png::ColorType::Rgb
    }
}

/// The PNG bytes of `image`: 8-bit greyscale when every pixel is grey, else
/// 8-bit RGB, compressed hard. (Animations: [`ApngEncoder`].)
fn png_bytes(image: &Image) -> Result<Vec<u8>, PreviewError> {
    let png_err = |e: png::EncodingError| PreviewError::Png(e.to_string());
    let grey = image.is_grey();
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, image.width, image.height);
        enc.set_color(colour_type(grey));
        enc.set_depth(png::BitDepth::Eight);
        enc.set_compression(png::Compression::High);
        let mut writer = enc.write_header().map_err(png_err)?;
        writer
            .write_image_data(&samples(image, grey))
            .map_err(png_err)?;
        writer.finish().map_err(png_err)?;
    }
    Ok(out)
}

/// A PNG file of the image: 8-bit greyscale when every pixel is grey (a
/// third of the data), else 8-bit RGB.
pub fn encode_png(image: &Image) -> Result<Vec<u8>, PreviewError> {
    png_bytes(image)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::page::{Layer, Paper};

    /// A 100 × 50 mm SVG at 25.4 dpi is 100 × 50 pixels, one pixel a mm: a
    /// filled square from (20, 10) to (30, 20) mm lands on exactly those pixels.
    #[test]
    fn svg_is_rasterised_at_the_asked_resolution() {
        let svg = r#"<svg xmlns="http://www.w3.org/2000/svg" width="100mm" height="50mm" viewBox="0 0 100 50">
            <rect x="20" y="10" width="10" height="10" fill="black"/></svg>"#;
        let img = rasterize_svg(svg.as_bytes(), 25.4).unwrap();
        assert_eq!((img.width, img.height), (100, 50));
        assert_eq!(img.pixel(25, 15), Some([0, 0, 0, 255]));
        assert_eq!(img.pixel(19, 15), Some([255, 255, 255, 255]));
        assert_eq!(img.pixel(30, 15), Some([255, 255, 255, 255]));
        assert_eq!(img.pixel(25, 9), Some([255, 255, 255, 255]));
        assert_eq!(img.pixel(25, 20), Some([255, 255, 255, 255]));
        assert_eq!(img.pixel(100, 0), None);
        let at96 = rasterize_svg(svg.as_bytes(), 96.0).unwrap();
        // 100 mm at 96 dpi: 100 / 25.4 × 96 = 377.95… → 378.
        assert_eq!((at96.width, at96.height), (378, 189));
    }

    #[test]
    fn bad_input_is_an_error_not_a_panic() {
        assert!(matches!(
            rasterize_svg(b"not svg at all", 96.0),
            Err(PreviewError::Svg(_))
        ));
        assert!(matches!(
            rasterize_svg(
                b"<svg xmlns='http://www.w3.org/2000/svg' width='1' height='1'/>",
                0.0
            ),
            Err(PreviewError::BadDpi(_))
        ));
        let huge =
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="100000mm" height="100000mm"/>"#;
        assert!(matches!(
            rasterize_svg(huge.as_bytes(), 600.0),
            Err(PreviewError::TooLarge { .. })
        ));
    }

    /// A sheet's line lands where page mm (y up) says: a horizontal line at
    /// y = 40 mm on a 100 mm tall paper is 60 mm from the top.
    #[test]
    fn sheet_preview_has_paper_outline_line_and_overlay() {
        let sheet = Sheet {
            paper: Paper::new("test", 100.0, 100.0),
            layers: vec![Layer::new(
                "frame 0001",
                vec![Polyline::open(vec![
                    DVec2::new(20.0, 40.0),
                    DVec2::new(80.0, 40.0),
                ])],
            )],
        };
        let opts = PreviewOptions {
            dpi: 25.4,
            stroke_width: Some(1.0),
            ..PreviewOptions::default()
        };
        let img = sheet_image(&sheet, &opts).unwrap();
        assert_eq!((img.width, img.height), (100, 100));
        let dark = |x, y| img.pixel(x, y).is_some_and(|p| p[0] < 128);
        assert!(
            dark(50, 60) || dark(50, 59),
            "the line is 60 mm from the top"
        );
        assert!(!dark(50, 50) && !dark(50, 70));
        // The paper outline is grey on the edge.
        let edge = img.pixel(50, 0).unwrap();
        assert!(edge[0] < 255 && edge[0] > 100, "{edge:?}");
        // No red without travel.
        let reddish = |p: &[u8]| p[0] > p[1].saturating_add(40) && p[0] > p[2].saturating_add(40);
        let red = |img: &Image| img.rgba.chunks_exact(4).any(reddish);
        assert!(!red(&img));
        let svg = sheet_svg(
            &sheet,
            &PreviewOptions {
                travel: true,
                ..opts.clone()
            },
        );
        assert!(svg.contains(r#"id="travel""#) && svg.contains("stroke-dasharray"));
        let with_travel = sheet_image(
            &sheet,
            &PreviewOptions {
                travel: true,
                ..opts
            },
        )
        .unwrap();
        // The move from home (0, 0) to (20, 40) runs through (10, 20) mm:
        // 80 mm from the top.
        assert!(red(&with_travel));
        let near = (78..=82)
            .any(|y| (8..=12).any(|x| with_travel.pixel(x, y).is_some_and(|p| reddish(&p))));
        assert!(near, "a red dash near (10, 20) mm");
    }

    /// `img` encoded as PNG and decoded again: the frame's info and pixels.
    fn round_trip(img: &Image) -> (png::OutputInfo, Vec<u8>) {
        let bytes = encode_png(img).unwrap();
        let mut reader = png::Decoder::new(std::io::Cursor::new(bytes))
            .read_info()
            .unwrap();
        let mut buf = vec![0; reader.output_buffer_size().unwrap()];
        let info = reader.next_frame(&mut buf).unwrap();
        (info, buf)
    }

    #[test]
    fn png_round_trips_through_the_decoder() {
        let img = Image {
            width: 2,
            height: 1,
            rgba: vec![255, 0, 0, 255, 0, 0, 255, 255],
        };
        let (info, buf) = round_trip(&img);
        assert_eq!((info.width, info.height), (2, 1));
        assert_eq!(info.color_type, png::ColorType::Rgb);
        assert_eq!(&buf[..6], &[255, 0, 0, 0, 0, 255]);
        // All grey: stored as one byte a pixel, the same values back.
        let grey = Image {
            width: 2,
            height: 1,
            rgba: vec![10, 10, 10, 255, 200, 200, 200, 255],
        };
        let (info, buf) = round_trip(&grey);
        assert_eq!(info.color_type, png::ColorType::Grayscale);
        assert_eq!(&buf[..2], &[10, 200]);
    }
}
