//! Reading drawings made elsewhere: SVG files as [`Sheet`](crate::page::Sheet)s.

pub mod svg;

pub use svg::{
    ReadOptions, Skipped, SvgError, SvgRead, read_svg, read_svg_file, read_svg_file_with,
    read_svg_str, read_svg_with,
};
