//! Reading drawings made elsewhere: SVG files as [`Sheet`](crate::page::Sheet)s.

pub mod svg;

pub use svg::{SvgError, read_svg_file, read_svg_str};
