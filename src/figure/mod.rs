//! The figure: ellipsoids, joints, the joint tree, and the report's actions.

pub(crate) mod actions;
mod ellipsoid;
mod error;
mod model;
mod tree;

pub use ellipsoid::Ellipsoid;
pub use error::{ActionError, CardRef, FigureError};
pub use model::{Figure, Joint};
pub use tree::JointTree;

/// Builds the figure from a deck's `ellipsoid` and `joint` cards; the same as
/// [`Figure::new`].
pub fn build(deck: &crate::deck::Deck) -> Result<Figure, FigureError> {
    Figure::new(deck)
}
