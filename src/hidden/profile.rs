//! An ellipsoid's outline as the report computes it: the orthographic
//! profile, Cohen's polygon round it, each point lifted to its 3-D place on
//! the contour generator.

use glam::{DVec2, DVec3};

use crate::figure::Ellipsoid;
use crate::geom::Conic;
use crate::geom::conic::cohen_polygon;

/// The 3-D points of an ellipsoid's orthographic outline (world
/// coordinates), `p` of them by Cohen's recurrence, the first at the profile's
/// x-axis intercept `u + (1/√a, 0, z)`.
///
/// Each profile point (x, y) (relative to the centre) is lifted to the
/// contour generator, where `B² − AC = 0`, i.e. the double root
/// `z = −B/A = −(m13·x + m23·y)/m33`, and then shifted by the centre **u**.
/// `None` when the ellipsoid has no real elliptical profile or `p < 3`.
pub fn profile_polygon(e: &Ellipsoid, p: usize) -> Option<Vec<DVec3>> {
    if p < 3 {
        return None;
    }
    let m = e.matrix();
    let conic = Conic::profile(&m)?;
    let (m13, m23, m33) = (m.col(2).x, m.col(2).y, m.col(2).z);
    let lift = |s: DVec2| e.centre + DVec3::new(s.x, s.y, -(m13 * s.x + m23 * s.y) / m33);
    let points: Vec<DVec3> = cohen_polygon(&conic, p).into_iter().map(lift).collect();
    points.iter().all(|q| q.is_finite()).then_some(points)
}

/// The semi-major axis of an ellipsoid's orthographic profile, or `None`
/// when it has no real profile.
pub fn profile_semi_major(e: &Ellipsoid) -> Option<f64> {
    Conic::profile(&e.matrix()).map(|c| c.semi_axes().0)
}
