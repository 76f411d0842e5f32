//! The report's error bound for using an orthographic visibility test
//! under perspective: `z_m ≫ p·x_a/(π·u_a)`.
//!
//! * `z_m`: the mean depth of the ellipsoid centres (the observer is at z = 0);
//! * `x_a`: the largest `(x² + y²)^½` of any part of the figure measured from
//!   the line of sight — here the line x = d_x, y = d_y that the projection
//!   maps to the picture centre — bounded by each centre's offset plus its
//!   longest semi-axis;
//! * `u_a`: the longest semi-axis of any ellipsoid (the report's "longest
//!   axis"; it calls the semi-axes the axis lengths);
//! * `p`: points round an outline (the largest, when a tolerance varies it).
//!
//! "≫" is taken as a factor of [`FACTOR`] = 10. As printed the right-hand
//! side is a pure number while `z_m` is a length, so the warning depends on
//! the deck's unit of length; it is kept as printed.

use crate::script::Frame;

use super::error::Warning;

/// The factor taken for the report's "≫".
pub const FACTOR: f64 = 10.0;

/// The report's right-hand side `p·x_a/(π·u_a)` and `z_m` for a frame, or
/// `None` for an empty frame.
pub fn terms(frame: &Frame, p: usize) -> Option<(f64, f64)> {
    let n = frame.ellipsoids.len();
    if n == 0 {
        return None;
    }
    let z_m = frame.ellipsoids.iter().map(|e| e.centre.z).sum::<f64>() / n as f64;
    let x_a = frame
        .ellipsoids
        .iter()
        .map(|e| (e.centre.x - frame.view.x).hypot(e.centre.y - frame.view.y) + e.max_axis())
        .fold(0.0, f64::max);
    let u_a = frame
        .ellipsoids
        .iter()
        .map(|e| e.max_axis())
        .fold(0.0, f64::max);
    let bound = p as f64 * x_a / (std::f64::consts::PI * u_a);
    Some((z_m, bound))
}

/// A warning when the frame breaks the bound `z_m ≥ FACTOR·p·x_a/(π·u_a)`.
pub fn check(frame: &Frame, p: usize) -> Option<Warning> {
    let (z_m, bound) = terms(frame, p)?;
    (z_m < FACTOR * bound).then(|| Warning::ProjectionBound {
        card: frame.card.clone(),
        frame: frame.index,
        z_m,
        bound,
        factor: FACTOR,
    })
}
