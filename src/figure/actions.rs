//! The report's elementary rotation matrices, and how a rotation of the
//! world moves a posed ellipsoid.
//!
//! # The convention, derived
//!
//! The report stores for each ellipsoid a centre **u** and a matrix **R**
//! with the surface `(x − u)ᵀ Rᵀ V R (x − u) = 1`: **R** takes a world vector
//! to the ellipsoid's body frame, `b = R (x − u)`, and the surface is
//! `bᵀ V b = 1`. Its rows are the body axes written in world coordinates.
//!
//! Let **W** be the rotation of the world by angle θ about a fixed axis
//! through a point **p**, right-hand rule ([`world_rotation`]): a point moves
//! to `x' = p + W (x − p)`. Then
//!
//! * centres and joints: `u' = p + W (u − p)`;
//! * rotation matrices: a rotated surface point `x'` must have the same body
//!   coordinates as the point `x` it came from, `R' (x' − u') = R (x − u)`.
//!   Since `x' − u' = W (x − u)`, this is `R' W = R`, so **`R' = R Wᵀ`**.
//!
//! That is the report's "fixed axes: multiply onto the right of R": the
//! elementary matrix multiplied onto the right is `Wᵀ = W(−θ)`, the
//! transpose of the matrix that moves the points. (Multiplying by `W` itself
//! would turn the ellipsoid the wrong way round, which is invisible for 90°
//! about a symmetric axis but not in general.) The tests check that surface
//! points, moved by `W`, satisfy the new surface equation.
//!
//! With this R, a surface point is `x = u + Rᵀ diag(v) s` for a unit vector
//! `s`, so its height is `u_y + Σ_k R_{k,y} v_k s_k`, lowest at
//! `u_y − √(Σ_k (R_{k,y} v_k)²)`: the report's `r12, r22, r32` are the
//! *second column* of R (1-based `r_{k2}`), with the square root the report's
//! print lost.

use glam::{DMat3, DVec3};

use crate::deck::Axis;

/// `(sin, cos)` of an angle in degrees, exact at multiples of 90°.
///
/// The angle is first reduced modulo 360° (exactly, in floating point), so
/// large angles lose no more accuracy than small ones. A non-finite angle
/// gives NaNs; callers check.
pub fn sin_cos_deg(angle: f64) -> (f64, f64) {
    let mut r = angle % 360.0;
    if r < 0.0 {
        r += 360.0;
    }
    if r == 0.0 || r == 360.0 {
        (0.0, 1.0)
    } else if r == 90.0 {
        (1.0, 0.0)
    } else if r == 180.0 {
        (0.0, -1.0)
    } else if r == 270.0 {
        (-1.0, 0.0)
    } else {
        r.to_radians().sin_cos()
    }
}

/// The rotation **W** of world points by `angle` degrees about a fixed axis,
/// right-hand rule: positive about x turns +y toward +z, about y turns +z
/// toward +x, about z turns +x toward +y.
///
/// ```text
///        ⎡1  0   0⎤         ⎡ c  0  s⎤         ⎡c  −s  0⎤
/// W_x =  ⎢0  c  −s⎥   W_y = ⎢ 0  1  0⎥   W_z = ⎢s   c  0⎥
///        ⎣0  s   c⎦         ⎣−s  0  c⎦         ⎣0   0  1⎦
/// ```
pub fn world_rotation(angle: f64, axis: Axis) -> DMat3 {
    let (s, c) = sin_cos_deg(angle);
    // glam builds matrices from columns.
    match axis {
        Axis::X => DMat3::from_cols(
            DVec3::new(1.0, 0.0, 0.0),
            DVec3::new(0.0, c, s),
            DVec3::new(0.0, -s, c),
        ),
        Axis::Y => DMat3::from_cols(
            DVec3::new(c, 0.0, -s),
            DVec3::new(0.0, 1.0, 0.0),
            DVec3::new(s, 0.0, c),
        ),
        Axis::Z => DMat3::from_cols(
            DVec3::new(c, s, 0.0),
            DVec3::new(-s, c, 0.0),
            DVec3::new(0.0, 0.0, 1.0),
        ),
    }
}

/// Moves a point by the world rotation `w` about `point`: `p + W (x − p)`.
pub fn turn_point(x: DVec3, w: DMat3, point: DVec3) -> DVec3 {
    point + w * (x - point)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_quarter_turns() {
        assert_eq!(sin_cos_deg(90.0), (1.0, 0.0));
        assert_eq!(sin_cos_deg(-90.0), (-1.0, 0.0));
        assert_eq!(sin_cos_deg(450.0), (1.0, 0.0));
        assert_eq!(sin_cos_deg(-180.0), (0.0, -1.0));
        assert_eq!(sin_cos_deg(720.0), (0.0, 1.0));
        let (s, c) = sin_cos_deg(30.0);
        assert!((s - 0.5).abs() < 1e-15 && (c - 0.75f64.sqrt()).abs() < 1e-15);
    }

    #[test]
    fn right_hand_rule() {
        let close = |a: DVec3, b: DVec3| (a - b).length() < 1e-15;
        assert!(close(world_rotation(90.0, Axis::X) * DVec3::Y, DVec3::Z));
        assert!(close(world_rotation(90.0, Axis::Y) * DVec3::Z, DVec3::X));
        assert!(close(world_rotation(90.0, Axis::Z) * DVec3::X, DVec3::Y));
        // Agrees with glam's right-handed rotations at a general angle.
        for (axis, m) in [
            (Axis::X, DMat3::from_rotation_x(0.7f64.to_radians())),
            (Axis::Y, DMat3::from_rotation_y(0.7f64.to_radians())),
            (Axis::Z, DMat3::from_rotation_z(0.7f64.to_radians())),
        ] {
            assert!(world_rotation(0.7, axis).abs_diff_eq(m, 1e-15));
        }
    }
}
