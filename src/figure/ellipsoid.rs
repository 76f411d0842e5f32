//! One posed ellipsoid, in the report's notation.

use glam::{DMat3, DVec3};

/// A posed ellipsoid: centre **u**, semi-axes **v** and rotation **R**, with
/// the surface `(x − u)ᵀ Rᵀ V R (x − u) = 1`, `V = diag(1/v₁², 1/v₂², 1/v₃²)`.
///
/// `rotation` is the report's **R**: it takes world vectors to the
/// ellipsoid's body axes, so its *rows* are the body axes in world
/// coordinates.
#[derive(Debug, Clone, PartialEq)]
pub struct Ellipsoid {
    /// The name from the deck.
    pub name: String,
    /// The centre **u**.
    pub centre: DVec3,
    /// The semi-axis lengths (v₁, v₂, v₃).
    pub axes: DVec3,
    /// The report's **R** (world → body).
    pub rotation: DMat3,
}

impl Ellipsoid {
    /// The report's **M** = Rᵀ·V·R: a point x is on the surface when
    /// `(x − u)ᵀ M (x − u) = 1`.
    pub fn matrix(&self) -> DMat3 {
        congruent(&self.rotation, self.axes.map(|a| 1.0 / (a * a)))
    }

    /// **M**⁻¹ = Rᵀ·V⁻¹·R, `V⁻¹ = diag(v₁², v₂², v₃²)`.
    pub fn inverse_matrix(&self) -> DMat3 {
        congruent(&self.rotation, self.axes * self.axes)
    }

    /// The longest semi-axis (the report's h).
    pub fn max_axis(&self) -> f64 {
        self.axes.max_element()
    }

    /// The height of the ellipsoid's lowest point:
    /// `u_y − √((r₁₂v₁)² + (r₂₂v₂)² + (r₃₂v₃)²)` (1-based `r_{k2}`, the second
    /// column of **R**), the report's formula with its square root restored.
    pub fn lowest_y(&self) -> f64 {
        self.centre.y - (self.rotation.col(1) * self.axes).length()
    }

    /// The surface point with body-frame direction `s` (a unit vector):
    /// `u + Rᵀ diag(v) s`.
    pub fn surface_point(&self, s: DVec3) -> DVec3 {
        self.centre + self.rotation.transpose() * (self.axes * s)
    }

    /// `(x − u)ᵀ M (x − u)`: 1 on the surface, < 1 inside.
    pub fn surface_value(&self, x: DVec3) -> f64 {
        let d = x - self.centre;
        d.dot(self.matrix() * d)
    }

    /// Turns the ellipsoid with the world rotation `w` (points move to
    /// `p + W (x − p)`) about `point`: `u' = p + W (u − p)` and `R' = R Wᵀ`
    /// (see the `figure::actions` module for the derivation).
    pub fn turn(&mut self, w: DMat3, point: DVec3) {
        self.centre = point + w * (self.centre - point);
        self.rotation *= w.transpose();
    }

    /// Whether centre, semi-axes and rotation are all finite.
    pub fn is_finite(&self) -> bool {
        self.centre.is_finite() && self.axes.is_finite() && self.rotation.is_finite()
    }
}

/// `Rᵀ·diag(d)·R`, symmetric, written out: entry (i, j) is `r_i·(d ∘ r_j)`
/// over the columns r of R.
fn congruent(r: &DMat3, d: DVec3) -> DMat3 {
    let (r0, r1, r2) = (r.x_axis, r.y_axis, r.z_axis);
    let (d0, d1, d2) = (r0 * d, r1 * d, r2 * d);
    let (a00, a01, a02) = (r0.dot(d0), r0.dot(d1), r0.dot(d2));
    let (a11, a12, a22) = (r1.dot(d1), r1.dot(d2), r2.dot(d2));
    DMat3::from_cols(
        DVec3::new(a00, a01, a02),
        DVec3::new(a01, a11, a12),
        DVec3::new(a02, a12, a22),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_matrix_holds_the_surface_and_its_inverse_is_exact() {
        let mut rnd = crate::test_rng::units(31);
        for _ in 0..200 {
            let e = Ellipsoid {
                name: "e".into(),
                centre: DVec3::new(rnd(), rnd(), rnd()) * 10.0,
                axes: DVec3::new(0.1 + rnd(), 0.1 + 3.0 * rnd(), 0.1 + 9.0 * rnd()),
                rotation: DMat3::from_rotation_x(6.0 * rnd())
                    * DMat3::from_rotation_y(6.0 * rnd())
                    * DMat3::from_rotation_z(6.0 * rnd()),
            };
            let (m, inv) = (e.matrix(), e.inverse_matrix());
            // Body point (v₁ cos a cos b, v₂ sin a cos b, v₃ sin b) taken to
            // the world by Rᵀ lies on the surface.
            let (a, b) = (6.3 * rnd(), 3.0 * rnd() - 1.5);
            let body = e.axes * DVec3::new(a.cos() * b.cos(), a.sin() * b.cos(), b.sin());
            let d = e.rotation.transpose() * body;
            assert!((d.dot(m * d) - 1.0).abs() < 1e-12);
            let id = m * inv;
            for k in 0..3 {
                assert!((id.col(k) - DMat3::IDENTITY.col(k)).abs().max_element() < 1e-9);
            }
            assert_eq!(m, m.transpose());
            assert_eq!(inv, inv.transpose());
        }
    }
}
