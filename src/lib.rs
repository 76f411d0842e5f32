//! # ovoid
//!
//! Animated cartoons of articulated figures made of ellipsoids, after
//! D. Herbison-Evans, *Animated Cartoons by Computer Using Ellipsoids*
//! (Basser Dept. of Computer Science, Univ. of Sydney, Tech. Report 94, 1974),
//! drawn as SVG or on pen plotters.
//!
//! The pipeline, one module per stage:
//!
//! ```text
//! deck text ─► deck::Deck ─► figure::Figure + script ─► script::Frame* ─► hidden::Drawing ─► page::Sheet ─► output
//! ```
//!
//! * [`deck`] parses and validates a deck of cards (errors carry `file:line:col`).
//! * [`figure`] holds the posed ellipsoids and joints and performs the report's actions.
//! * [`script`] runs the action cards and yields one [`script::Frame`] per `draw`.
//! * [`hidden`] computes each ellipsoid's outline and keeps its visible runs.
//! * [`page`] maps the picture plane onto paper in millimetres.
//! * [`optimize`] joins, simplifies and orders a sheet's polylines for the pen.
//! * [`input`] reads SVG drawings made elsewhere into sheets.
//! * [`output`] writes SVG and the JSON frame dump.
//! * [`geom`] holds the small geometry shared by the stages.
//! * [`protocol`] owns each device language's lexing, framing, error tables
//!   and sync commands, for the writers, the simulator and the link.

pub mod deck;
pub mod device;
pub mod figure;
pub mod geom;
pub mod hidden;
pub mod input;
pub mod link;
pub mod optimize;
pub mod output;
pub mod page;
pub mod protocol;
pub mod render;
pub mod script;
pub mod sim;
pub mod simdev;

#[cfg(test)]
mod test_rng;
