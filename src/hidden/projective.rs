//! The projective map about the eye that makes the report's orthographic
//! machinery exact for perspective.
//!
//! With the eye E = (d_x, d_y, 0) moved to the origin, the map
//!
//! ```text
//! (x, y, z) ↦ (x/z, y/z, 1 − s/z)        (s > 0, one constant per frame)
//! ```
//!
//! sends every ray from the eye to a line parallel to z′, keeps the order
//! of points along each ray (1 − s/z increases with z), and sends a quadric
//! to a quadric. An ellipsoid lying wholly in z > 0 becomes another
//! ellipsoid (M′, c′). Its *orthographic* profile is then the exact
//! perspective silhouette (the tangent cone from the eye, scaled by 1/d_z),
//! and the report's z-parallel test is exactly the test along the eye ray.
//! The picture-plane point is `d_z·(x′, y′)`. (The reference notes write
//! the map as (x/z, y/z, −1/z); the scale s, near the figure's depth, and
//! the shift by 1 only rescale and move z′ so that M′ stays well
//! conditioned and z′ stays near 0.)
//!
//! # Derivation, free of cancellation
//!
//! A point of the image is X = (s/(1 − z′))·(x′, y′, 1). Write
//! `ζ = (z′ − 1)/s`, so `X − c = −(1/ζ)·v` with `v = (x′, y′, 1) + ζ·c`, and
//! `(X − c)ᵀM(X − c) = 1` becomes `vᵀMv = ζ²`. With `y = J·(x′, y′, ζ·s)`
//! (`J` the shear `y = (x′ + ζc_x, y′ + ζc_y, ζc_z)`), `v = y + e₃` and
//! `ζ = y_z/c_z`:
//!
//! ```text
//! (y + e₃)ᵀM(y + e₃) − y_z²/c_z² = 0,   i.e.   yᵀWy + 2(Me₃)ᵀy + m₃₃ = 0,
//! W = M − e₃e₃ᵀ/c_z².
//! ```
//!
//! With Σ = M⁻¹ = Rᵀdiag(v²)R and σ = Σ₃₃ (the ellipsoid's reach in z),
//! Sherman–Morrison gives `W⁻¹ = Σ + Σe₃e₃ᵀΣ/(c_z² − σ)`, the centre
//! `y₀ = −e₃ − Σe₃/(c_z² − σ)` and the right-hand side
//! `(Me₃)ᵀW⁻¹(Me₃) − m₃₃ = 1/(c_z² − σ)` exactly, so
//! `(y − y₀)ᵀ W (c_z² − σ) (y − y₀) = 1`. `c_z² − σ > 0` is exactly the
//! condition that the ellipsoid lies in z > 0, and nothing is a small
//! difference of large numbers (the direct 4×4 form loses about
//! (D/r)² of the precision for an ellipsoid of size r at distance D).

use glam::{DMat3, DVec2, DVec3};

use crate::figure::Ellipsoid;
use crate::geom::Conic;

/// Why an ellipsoid has no elliptical image under the map.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum MapFailure {
    /// A semi-axis is zero, negative or not finite, or the rotation or
    /// centre is not finite.
    Degenerate,
    /// The eye is inside the ellipsoid or on its surface.
    EyeInside,
    /// The ellipsoid does not lie wholly in front of the eye (z > 0): it
    /// crosses or touches z = 0, or lies behind. Its depth range is given.
    NotInFront {
        /// The nearest depth of the ellipsoid.
        z_min: f64,
        /// The farthest depth.
        z_max: f64,
    },
}

/// One ellipsoid after the projective map: `(x′ − c′)ᵀM′(x′ − c′) = 1`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mapped {
    /// The image's centre c′.
    pub centre: DVec3,
    /// The image's matrix M′ (symmetric positive definite).
    pub matrix: DMat3,
    /// The image's orthographic profile (the exact perspective outline,
    /// in map units, relative to `centre`).
    pub conic: Conic,
    /// Half-widths of the image's bounding box in x′, y′, z′
    /// (`√((M′⁻¹)_kk)`, the support function along each axis).
    pub half: DVec3,
    /// M′⁻¹, in closed form (Sherman–Morrison, as the map itself).
    pub inverse: DMat3,
}

impl Mapped {
    /// The bounding box of the outline in map x′, y′: (min, max).
    pub fn outline_box(&self) -> (DVec2, DVec2) {
        let c = self.centre.truncate();
        let h = self.half.truncate();
        (c - h, c + h)
    }

    /// The nearest z′ of the image (its front).
    pub fn z_front(&self) -> f64 {
        self.centre.z - self.half.z
    }

    /// The farthest z′ of the image (its back).
    pub fn z_back(&self) -> f64 {
        self.centre.z + self.half.z
    }
}

/// The map of a single point in eye coordinates (eye at the origin):
/// `(x/z, y/z, 1 − s/z)`.
#[cfg(test)] // a reference for the tests
pub fn map_point(p: DVec3, s: f64) -> DVec3 {
    DVec3::new(p.x / p.z, p.y / p.z, (p.z - s) / p.z)
}

/// The inverse map: the eye-coordinate point of a map point.
#[cfg(test)] // a reference for the tests
pub fn unmap_point(q: DVec3, s: f64) -> DVec3 {
    let z = s / (1.0 - q.z);
    DVec3::new(q.x * z, q.y * z, z)
}

/// Map the ellipsoid `e` seen from `eye` (world coordinates), with the
/// frame's depth scale `s > 0`.
pub fn map_ellipsoid(e: &Ellipsoid, eye: DVec3, s: f64) -> Result<Mapped, MapFailure> {
    if !(e.is_finite() && e.axes.min_element() > 0.0 && s > 0.0 && eye.is_finite()) {
        return Err(MapFailure::Degenerate);
    }
    let m = e.matrix();
    let c = e.centre - eye;
    // Eye (the origin) inside or on: cᵀMc ≤ 1.
    let g = c.dot(m * c) - 1.0;
    if !g.is_finite() || !m.is_finite() {
        return Err(MapFailure::Degenerate);
    }
    if g <= 0.0 {
        return Err(MapFailure::EyeInside);
    }
    // Σ = M⁻¹; depth range c_z ± √σ.
    let sigma_m = e.inverse_matrix();
    let sigma = sigma_m.col(2).z;
    let reach = sigma.sqrt();
    let (z_min, z_max) = (c.z - reach, c.z + reach);
    if z_min.is_nan() || z_min <= 0.0 {
        return Err(MapFailure::NotInFront { z_min, z_max });
    }
    let gap = (c.z - reach) * (c.z + reach); // c_z² − σ > 0
    let cz = c.z;
    let mut w = m;
    w.z_axis.z -= 1.0 / (cz * cz);
    let se3 = sigma_m.col(2);
    let w_inv = sigma_m + outer(se3, se3) * (1.0 / gap);
    // x′ = (x′, y′, z′): y = J·(x′, y′, z′ − 1) with
    // J = [[1, 0, c_x/s], [0, 1, c_y/s], [0, 0, c_z/s]]; J and J⁻¹ differ
    // from I only in their last column, so the congruences are written out.
    let jc = DVec3::new(c.x / s, c.y / s, cz / s);
    let ji = DVec3::new(-c.x / cz, -c.y / cz, s / cz);
    let matrix = sheared(&w, jc) * gap;
    let inv = sheared_t(&w_inv, ji) * (1.0 / gap);
    // Centre: x′ = J⁻¹y₀ + e₃ with y₀ = −e₃ − Σe₃/(c_z² − σ), and
    // J⁻¹(−e₃) + e₃ = (c_x/c_z, c_y/c_z, 1 − s/c_z) taken in closed form.
    let y = -se3 / gap;
    let off = DVec3::new(y.x + ji.x * y.z, y.y + ji.y * y.z, ji.z * y.z);
    let centre = DVec3::new(c.x / cz, c.y / cz, (cz - s) / cz) + off;
    if !(matrix.is_finite() && centre.is_finite() && inv.is_finite()) {
        return Err(MapFailure::Degenerate);
    }
    let half = DVec3::new(inv.col(0).x, inv.col(1).y, inv.col(2).z);
    if !(half.min_element() > 0.0 && half.is_finite()) {
        return Err(MapFailure::Degenerate);
    }
    let conic = Conic::profile(&matrix).ok_or(MapFailure::Degenerate)?;
    Ok(Mapped {
        centre,
        matrix,
        conic,
        half: half.map(f64::sqrt),
        inverse: inv,
    })
}

/// `JᵀXJ` for X symmetric and J the identity with last column `j`.
fn sheared(x: &DMat3, j: DVec3) -> DMat3 {
    let xj = *x * j;
    let (a02, a12, a22) = (xj.x, xj.y, j.dot(xj));
    DMat3::from_cols(
        DVec3::new(x.x_axis.x, x.x_axis.y, a02),
        DVec3::new(x.y_axis.x, x.y_axis.y, a12),
        DVec3::new(a02, a12, a22),
    )
}

/// `AXAᵀ` for X symmetric and A the identity with last column `j`: rows
/// `e₀ + j₀e₂`, `e₁ + j₁e₂` and `j₂e₂`.
fn sheared_t(x: &DMat3, j: DVec3) -> DMat3 {
    let x2 = x.z_axis;
    let (p0, p1) = (x2.x + j.x * x2.z, x2.y + j.y * x2.z);
    let a00 = x.x_axis.x + j.x * (x2.x + p0);
    let a01 = x.y_axis.x + j.y * x2.x + j.x * p1;
    let a11 = x.y_axis.y + j.y * (x2.y + p1);
    let (a02, a12, a22) = (j.z * p0, j.z * p1, j.z * j.z * x2.z);
    DMat3::from_cols(
        DVec3::new(a00, a01, a02),
        DVec3::new(a01, a11, a12),
        DVec3::new(a02, a12, a22),
    )
}

fn outer(a: DVec3, b: DVec3) -> DMat3 {
    DMat3::from_cols(a * b.x, a * b.y, a * b.z)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ellipsoid(centre: DVec3, axes: DVec3, rotation: DMat3) -> Ellipsoid {
        Ellipsoid {
            name: "e".into(),
            centre,
            axes,
            rotation,
        }
    }

    fn turn(ax: f64, ay: f64, az: f64) -> DMat3 {
        DMat3::from_rotation_x(ax) * DMat3::from_rotation_y(ay) * DMat3::from_rotation_z(az)
    }

    #[test]
    fn the_written_out_congruences_equal_the_matrix_products() {
        let mut rng = crate::test_rng::Lcg::new(29);
        let mut rnd = || 4.0 * rng.unit() - 2.0;
        for _ in 0..500 {
            let a = DMat3::from_cols(
                DVec3::new(rnd(), rnd(), rnd()),
                DVec3::new(rnd(), rnd(), rnd()),
                DVec3::new(rnd(), rnd(), rnd()),
            );
            let x = a + a.transpose();
            let j = DVec3::new(rnd(), rnd(), rnd());
            let jm = DMat3::from_cols(DVec3::X, DVec3::Y, j);
            let close = |p: DMat3, q: DMat3| {
                (0..3).all(|k| (p.col(k) - q.col(k)).abs().max_element() < 1e-12)
            };
            assert!(close(sheared(&x, j), jm.transpose() * x * jm));
            assert!(close(sheared_t(&x, j), jm * x * jm.transpose()));
        }
    }

    #[test]
    fn surface_points_map_onto_the_image() {
        let e = ellipsoid(
            DVec3::new(3.0, -2.0, 40.0),
            DVec3::new(5.0, 2.0, 1.0),
            turn(0.3, -0.7, 1.1),
        );
        let eye = DVec3::new(1.0, 0.5, 0.0);
        let s = 37.0;
        let img = map_ellipsoid(&e, eye, s).unwrap();
        for i in 0..50 {
            let th = i as f64 * 0.37;
            let ph = (i as f64 * 0.11).sin() * 1.5;
            let dir = DVec3::new(ph.cos() * th.cos(), ph.cos() * th.sin(), ph.sin());
            let x = e.surface_point(dir) - eye;
            let q = map_point(x, s);
            let d = q - img.centre;
            let v = d.dot(img.matrix * d);
            assert!((v - 1.0).abs() < 1e-12, "{v}");
            assert!((unmap_point(q, s) - x).length() < 1e-10);
        }
    }

    #[test]
    fn failures_are_named() {
        let eye = DVec3::ZERO;
        let f = |c: DVec3, a: DVec3| map_ellipsoid(&ellipsoid(c, a, DMat3::IDENTITY), eye, 10.0);
        assert_eq!(
            f(DVec3::new(0.0, 0.0, 0.5), DVec3::ONE),
            Err(MapFailure::EyeInside)
        );
        assert_eq!(
            f(DVec3::new(0.0, 0.0, 1.0), DVec3::ONE),
            Err(MapFailure::EyeInside)
        );
        assert!(matches!(
            f(DVec3::new(3.0, 0.0, 0.5), DVec3::ONE),
            Err(MapFailure::NotInFront { .. })
        ));
        assert!(matches!(
            f(DVec3::new(3.0, 0.0, 1.0), DVec3::ONE),
            Err(MapFailure::NotInFront { .. })
        ));
        assert!(matches!(
            f(DVec3::new(0.0, 0.0, -10.0), DVec3::ONE),
            Err(MapFailure::NotInFront { .. })
        ));
        assert_eq!(
            f(DVec3::new(0.0, 0.0, 10.0), DVec3::new(1.0, 0.0, 1.0)),
            Err(MapFailure::Degenerate)
        );
        assert_eq!(
            f(DVec3::new(0.0, 0.0, 10.0), DVec3::new(1.0, f64::NAN, 1.0)),
            Err(MapFailure::Degenerate)
        );
    }
}
