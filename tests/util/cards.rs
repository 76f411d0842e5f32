//! Pieces of hand-written decks: where a card stands, and vectors.

use std::sync::Arc;

use glam::DVec3;
use ovoid::deck::Span;

/// Column 1 of `line` in the deck file `file`.
pub fn span_in(file: &str, line: u32) -> Span {
    Span {
        file: Arc::from(file),
        line,
        col: 1,
    }
}

/// A vector.
pub fn v3(x: f64, y: f64, z: f64) -> DVec3 {
    DVec3::new(x, y, z)
}
