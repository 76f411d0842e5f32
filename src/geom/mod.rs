//! Small geometry shared by the pipeline stages.

pub mod conic;
pub(crate) mod polyline;

pub use conic::Conic;
pub use polyline::{Polyline, Rect};
