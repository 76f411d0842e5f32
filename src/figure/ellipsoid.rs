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
        let v = DMat3::from_diagonal(self.axes.map(|a| 1.0 / (a * a)));
        self.rotation.transpose() * v * self.rotation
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
    /// (see [`actions`](super::actions) for the derivation).
    pub fn turn(&mut self, w: DMat3, point: DVec3) {
        self.centre = point + w * (self.centre - point);
        self.rotation *= w.transpose();
    }

    /// Whether centre, semi-axes and rotation are all finite.
    pub fn is_finite(&self) -> bool {
        self.centre.is_finite() && self.axes.is_finite() && self.rotation.is_finite()
    }
}
