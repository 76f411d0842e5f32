//! The report's hidden-line method: each outline point tested along a
//! z-parallel line against the ellipsoids tagged as able to obscure it.
//!
//! For a profile point (x_i, y_i, z_i) of ellipsoid i and an ellipsoid j with
//! centre u_j, put d = (x_i, y_i, z_i) − u_j. The line through (d_x, d_y)
//! parallel to z meets j where `A·z² + 2B·z + C = 0` with `A = m33`,
//! `B = m13·d_x + m23·d_y`, `C = m11·d_x² + 2m12·d_x·d_y + m22·d_y² − 1`.
//!
//! * `B² − AC ≤ 0`: the line misses j, or only grazes it (a tangent line
//!   meets j in one point of no thickness): **not** obscured by j. The report
//!   says "negative"; the tangent case is put with it so that an outline that
//!   just touches another's silhouette stays drawn.
//! * otherwise the nearer root `z_j = (−B − √(B² − AC))/A` is j's front face;
//!   the point is obscured when `z_j < d_z` **strictly**. A point lying
//!   exactly on j's front face (z_j = d_z) stays visible; one inside j or on
//!   its back face is obscured. This is what makes interpenetrating
//!   ellipsoids come out right.
//!
//! The point's own ellipsoid is never tested (its contour line is tangent
//! to it). The report's √ form is used as printed; the √-free equivalent of
//! the reference notes agrees in exact arithmetic but can round differently
//! at the boundary, so it is not substituted.

use glam::{DVec2, DVec3};

use crate::figure::Ellipsoid;
use crate::geom::Polyline;
use crate::script::Frame;

use super::error::{HiddenError, degenerate_why};
use super::options::EngineOptions;
use super::profile::{profile_polygon, profile_semi_major};
use super::runs::{indices, stretches};
use super::{Drawing, Rendered, Run, RunKind, Stats, bound, pretest};

/// One ellipsoid's quadric, ready for the per-point test.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Occluder {
    centre: DVec3,
    m11: f64,
    m12: f64,
    m22: f64,
    m13: f64,
    m23: f64,
    m33: f64,
}

impl Occluder {
    /// The quadric of `e` (M = RᵀVR).
    pub fn new(e: &Ellipsoid) -> Self {
        let m = e.matrix();
        Self {
            centre: e.centre,
            m11: m.col(0).x,
            m12: m.col(1).x,
            m22: m.col(1).y,
            m13: m.col(2).x,
            m23: m.col(2).y,
            m33: m.col(2).z,
        }
    }

    /// Whether this ellipsoid obscures the point `x` (world coordinates),
    /// by the report's quadratic in z (see the module notes for the
    /// boundary cases).
    #[inline(always)]
    pub fn obscures(&self, x: DVec3) -> bool {
        let d = x - self.centre;
        let a = self.m33;
        let b = self.m13 * d.x + self.m23 * d.y;
        let c = self.m11 * d.x * d.x + 2.0 * self.m12 * d.x * d.y + self.m22 * d.y * d.y - 1.0;
        let disc = b * b - a * c;
        if disc <= 0.0 || disc.is_nan() {
            return false;
        }
        let near = (-b - disc.sqrt()) / a;
        near < d.z
    }
}

/// Draw one frame by the report's method.
pub fn render(frame: &Frame, opts: &EngineOptions) -> Result<Rendered, HiddenError> {
    let view = frame.view;
    if !view.is_finite() {
        return Err(HiddenError::BadView {
            card: frame.card.clone(),
            frame: frame.index,
            view: format!("{}, {}, {}", view.x, view.y, view.z),
        });
    }
    let degenerate = |e: &Ellipsoid| HiddenError::Degenerate {
        card: frame.card.clone(),
        frame: frame.index,
        ellipsoid: e.name.clone(),
        why: degenerate_why(e.centre, e.axes, e.rotation),
    };

    // Outlines: Cohen's polygon, lifted to 3-D, each point checked in front
    // of the observer.
    let mut outlines = Vec::with_capacity(frame.ellipsoids.len());
    let mut max_p = 0;
    for e in &frame.ellipsoids {
        let semi_major = profile_semi_major(e).ok_or_else(|| degenerate(e))?;
        let beta = semi_major * view.z.abs() / e.centre.z;
        let p = opts.sampling.points_in(frame, beta)?;
        max_p = max_p.max(p);
        let points = profile_polygon(e, p).ok_or_else(|| degenerate(e))?;
        if let Some(q) = points.iter().find(|q| q.z <= 0.0 || q.z.is_nan()) {
            return Err(HiddenError::BehindObserver {
                card: frame.card.clone(),
                frame: frame.index,
                ellipsoid: e.name.clone(),
                z: q.z,
            });
        }
        outlines.push(points);
    }

    let occluders: Vec<Occluder> = frame.ellipsoids.iter().map(Occluder::new).collect();
    let tags = pretest::tags(&frame.ellipsoids, opts.pretest);
    let project =
        |q: DVec3| DVec2::new((q.x - view.x) * view.z / q.z, (q.y - view.y) * view.z / q.z);

    let mut stats = Stats {
        outlines: outlines.len(),
        ..Stats::default()
    };
    let mut runs = Vec::new();
    let mut visible = Vec::new();
    for (i, points) in outlines.iter().enumerate() {
        stats.points += points.len();
        visible.clear();
        test_points(points, &tags[i], &occluders, &mut visible, &mut stats);
        for s in stretches(&visible) {
            let pts: Vec<DVec2> = indices(s, points.len())
                .map(|k| project(points[k]))
                .collect();
            let line = match s {
                super::runs::Stretch::Whole => Polyline::closed(pts),
                super::runs::Stretch::Open { len: 1, .. } => {
                    // A lone visible sample between hidden ones draws no
                    // segment; it is dropped.
                    stats.dropped_points += 1;
                    continue;
                }
                super::runs::Stretch::Open { .. } => Polyline::open(pts),
            };
            runs.push(Run {
                ellipsoid: i,
                line,
                kind: RunKind::Outline,
            });
        }
    }
    stats.runs = runs.len();
    let warnings = bound::check(frame, max_p).into_iter().collect();
    Ok(Rendered {
        drawing: Drawing { runs },
        warnings,
        stats,
    })
}

/// Each of `points` tested against the occluders `tags` (stopping at the
/// first that obscures it), its visibility pushed onto `visible`.
///
/// Compiled, like the exact engine's closed form, for baseline x86-64 and
/// for AVX2, the version chosen at run time, so that the two engines are
/// compared built alike. (Same operations, same results; `obscures` is
/// `#[inline(always)]` so that it is compiled into each version.)
#[multiversion::multiversion(targets("x86_64+avx2+fma"))]
fn test_points(
    points: &[DVec3],
    tags: &[usize],
    occluders: &[Occluder],
    visible: &mut Vec<bool>,
    stats: &mut Stats,
) {
    for &q in points {
        let mut hidden = false;
        for &j in tags {
            stats.tests += 1;
            if occluders[j].obscures(q) {
                hidden = true;
                break;
            }
        }
        if hidden {
            stats.hidden_points += 1;
        }
        visible.push(!hidden);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DMat3;

    fn unit_sphere_at_10() -> Occluder {
        Occluder::new(&Ellipsoid {
            name: "j".into(),
            centre: DVec3::new(0.0, 0.0, 10.0),
            axes: DVec3::ONE,
            rotation: DMat3::IDENTITY,
        })
    }

    #[test]
    fn boundary_cases_of_the_quadratic_in_z() {
        let j = unit_sphere_at_10();
        // On j's front face (nearer root = z): visible.
        assert!(!j.obscures(DVec3::new(0.0, 0.0, 9.0)));
        // In front of j: visible.
        assert!(!j.obscures(DVec3::new(0.0, 0.0, 5.0)));
        // Inside j, and on its back face: obscured.
        assert!(j.obscures(DVec3::new(0.0, 0.0, 10.0)));
        assert!(j.obscures(DVec3::new(0.0, 0.0, 11.0)));
        assert!(j.obscures(DVec3::new(0.5, 0.0, 20.0)));
        // The line x = 1 only grazes j (B² − AC = 0): not obscured, in
        // front of or behind the touching point.
        assert!(!j.obscures(DVec3::new(1.0, 0.0, 5.0)));
        assert!(!j.obscures(DVec3::new(1.0, 0.0, 15.0)));
        // To the side (B² − AC < 0): not obscured.
        assert!(!j.obscures(DVec3::new(2.0, 0.0, 20.0)));
    }
}
