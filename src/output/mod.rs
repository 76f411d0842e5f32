//! Writers: SVG pages and the JSON frame dump, and writing files so that
//! nothing a user had is overwritten half-way.

pub mod files;
pub mod json;
pub mod preview;
pub mod svg;
