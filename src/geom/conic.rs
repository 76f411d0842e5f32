//! The elliptical profile `a·x² + 2b·xy + c·y² = 1` of an ellipsoid and
//! Cohen's (1970) linear-difference polygon for it, as the report uses them.
//!
//! # The report's formulas, checked
//!
//! The report generates the profile as `s_{i+1} = T·s_i` with
//! `T = Q⁻¹·E⁻¹·P·E·Q`, where `P` turns by `α = 2π/p`, `E = diag(f, 1)`
//! stretches one axis and `Q` turns the axes by θ. It prints
//!
//! ```text
//! t11 = cos α − (f−1)/f · sin α · sin θ cos θ
//! t12 = (f cos²θ + sin²θ / f) · sin α
//! t21 = −(f sin²θ + cos²θ / f) · sin α
//! t22 = cos α + (f−1)/f · sin α · sin θ cos θ
//! λ±  = sqrt((a+c) ± sqrt(4b² + (a−c)²)),   f = λ+/λ−,   θ = ½·arctan(2b/(a−c))
//! ```
//!
//! Derivation (`C = cos θ`, `S = sin θ`, `Q = [[C, S], [−S, C]]` takes world
//! coordinates to the ellipse's axis frame, whose first axis points along
//! `(C, S)` and has semi-axis `a₁`; `f = a₁/a₂`):
//!
//! * To turn the ellipse into a circle the axis frame must be *shrunk* by
//!   `E⁻¹ = diag(1/f, 1)`, turned by `P`, and stretched back by `E`, so the
//!   composition that fits `f = a₁/a₂` is `T = Q⁻¹·E·P·E⁻¹·Q`. The printed
//!   `Q⁻¹·E⁻¹·P·E·Q` fits only the other reading `f = a₂/a₁`.
//! * Multiplying out `Q⁻¹·E·P·E⁻¹·Q` gives exactly the printed `t12` and
//!   `t21`, but `t11 = cos α − (f²−1)/f · sin α·CS` and
//!   `t22 = cos α + (f²−1)/f · sin α·CS`: the printed `(f−1)/f` is a slip
//!   for `(f²−1)/f`. With `(f−1)/f` the determinant is not 1 and the
//!   polygon spirals (see [`printed_t`] and the tests).
//! * The eigenvalues of `[[a, b], [b, c]]` are
//!   `μ± = ((a+c) ± sqrt(4b² + (a−c)²)) / 2`, so the printed λ± are
//!   `sqrt(2μ±)`: not the eigenvalues (a factor of 2 is missing inside), but
//!   their ratio `f = λ+/λ− = sqrt(μ+/μ−)` is right, and it is
//!   **major ÷ minor** semi-axis (semi-axes are `μ^{−½}`).
//! * So the first axis `(C, S)` must be the **major** axis, i.e. the
//!   eigenvector of the *smaller* eigenvalue μ−. The printed
//!   `θ = ½·arctan(2b/(a−c))` lies in (−π/4, π/4): when `a < c` it is the
//!   major axis, but when `a > c` it is the minor axis and the polygon comes
//!   out turned by 90° (off the profile). We use
//!   `θ = ½·atan2(2b, a−c) + π/2`, the major axis in every case.
//!
//! With those corrections `T` satisfies `TᵀAT = A`, `det T = 1` and
//! `tr T = 2cos α`, and equals the closed form `cos α·I − sin α·G`,
//! `G = (ac − b²)^{−½}·[[−b, −c], [a, b]]` (the report's `P` turns
//! clockwise, hence the minus).

use glam::{DMat2, DMat3, DVec2};

/// The orthographic profile `a·x² + 2b·xy + c·y² = 1` of an ellipsoid, in
/// coordinates relative to its centre.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Conic {
    /// Coefficient of x².
    pub a: f64,
    /// Half the coefficient of xy.
    pub b: f64,
    /// Coefficient of y².
    pub c: f64,
}

impl Conic {
    /// The report's profile of the ellipsoid `xᵀMx = 1`:
    /// `a = m11 − m13²/m33`, `b = m12 − m13·m23/m33`, `c = m22 − m23²/m33`.
    ///
    /// `None` when the result is not a real ellipse (M not positive
    /// definite, or not finite).
    pub fn profile(m: &DMat3) -> Option<Self> {
        // glam is column-major: m.col(j)[i] is m_{i+1, j+1}.
        let m11 = m.col(0).x;
        let m12 = m.col(1).x;
        let m13 = m.col(2).x;
        let m22 = m.col(1).y;
        let m23 = m.col(2).y;
        let m33 = m.col(2).z;
        if !(m33 > 0.0 && m33.is_finite()) {
            return None;
        }
        let conic = Self {
            a: m11 - m13 * m13 / m33,
            b: m12 - m13 * m23 / m33,
            c: m22 - m23 * m23 / m33,
        };
        conic.is_ellipse().then_some(conic)
    }

    /// Whether the conic is a real, finite ellipse (`a > 0`, `ac − b² > 0`).
    pub fn is_ellipse(&self) -> bool {
        let det = self.a * self.c - self.b * self.b;
        self.a > 0.0 && det > 0.0 && det.is_finite() && self.a.is_finite() && self.c.is_finite()
    }

    /// `a·x² + 2b·xy + c·y²` (1 on the ellipse).
    pub fn eval(&self, p: DVec2) -> f64 {
        self.a * p.x * p.x + 2.0 * self.b * p.x * p.y + self.c * p.y * p.y
    }

    /// The symmetric matrix `A = [[a, b], [b, c]]`.
    pub fn matrix(&self) -> DMat2 {
        DMat2::from_cols_array(&[self.a, self.b, self.b, self.c])
    }

    /// The eigenvalues `(μ+, μ−)` of `A`, larger first (the report's λ±
    /// are `sqrt(2μ±)`).
    pub fn eigenvalues(&self) -> (f64, f64) {
        let mean = 0.5 * (self.a + self.c);
        let r = (0.25 * (self.a - self.c).powi(2) + self.b * self.b).sqrt();
        (mean + r, mean - r)
    }

    /// The report's printed λ± = sqrt((a+c) ± sqrt(4b² + (a−c)²)).
    pub fn report_lambdas(&self) -> (f64, f64) {
        let r = (4.0 * self.b * self.b + (self.a - self.c).powi(2)).sqrt();
        ((self.a + self.c + r).sqrt(), (self.a + self.c - r).sqrt())
    }

    /// The semi-axes `(major, minor)` = `(μ−^{−½}, μ+^{−½})`.
    #[inline]
    pub fn semi_axes(&self) -> (f64, f64) {
        let (hi, lo) = self.eigenvalues();
        (lo.sqrt().recip(), hi.sqrt().recip())
    }

    /// The axial ratio f = major ÷ minor, from the report's λ+/λ−.
    pub fn axial_ratio(&self) -> f64 {
        let (lp, lm) = self.report_lambdas();
        lp / lm
    }

    /// The corrected θ: the angle of the **major** axis from the x axis,
    /// `½·atan2(2b, a−c) + π/2` (the printed `½·arctan(2b/(a−c))` is the
    /// major axis only when `a < c`).
    pub fn major_angle(&self) -> f64 {
        0.5 * (2.0 * self.b).atan2(self.a - self.c) + std::f64::consts::FRAC_PI_2
    }

    /// The report's printed θ = ½·arctan(2b/(a−c)).
    pub fn report_theta(&self) -> f64 {
        0.5 * (2.0 * self.b / (self.a - self.c)).atan()
    }

    /// The report's start point s₁ = (1/√a, 0), the x-axis intercept.
    pub fn start_point(&self) -> DVec2 {
        DVec2::new(self.a.sqrt().recip(), 0.0)
    }
}

/// The report's matrices `Q` (turn by θ) and `P` (turn by α), both
/// `[[cos, sin], [−sin, cos]]` in the report's row layout.
fn report_turn(angle: f64) -> DMat2 {
    let (s, c) = angle.sin_cos();
    // Columns: (c, −s) and (s, c), i.e. rows [c, s] and [−s, c].
    DMat2::from_cols_array(&[c, -s, s, c])
}

/// Cohen's step matrix built the report's way, with the corrections:
/// `T = Q⁻¹·E·P·E⁻¹·Q`, `E = diag(f, 1)`, f = λ+/λ− (major ÷ minor),
/// θ = the major axis ([`Conic::major_angle`]), α = 2π/p.
pub fn cohen_t(conic: &Conic, p: usize) -> DMat2 {
    let alpha = std::f64::consts::TAU / p as f64;
    let f = conic.axial_ratio();
    let q = report_turn(conic.major_angle());
    let e = DMat2::from_diagonal(DVec2::new(f, 1.0));
    let e_inv = DMat2::from_diagonal(DVec2::new(1.0 / f, 1.0));
    q.transpose() * e * report_turn(alpha) * e_inv * q
}

/// The report's t-matrix elements with `(f²−1)/f` in t11 and t22 (the
/// corrected form of the printed formula), for given f, θ and α.
pub fn corrected_t(f: f64, theta: f64, alpha: f64) -> DMat2 {
    t_elements(f, theta, alpha, (f * f - 1.0) / f)
}

/// The report's t-matrix exactly **as printed**, with `(f−1)/f` in t11
/// and t22. Kept to show that it spirals (`det ≠ 1`); never used to draw.
pub fn printed_t(f: f64, theta: f64, alpha: f64) -> DMat2 {
    t_elements(f, theta, alpha, (f - 1.0) / f)
}

fn t_elements(f: f64, theta: f64, alpha: f64, k: f64) -> DMat2 {
    let (s, c) = theta.sin_cos();
    let (sa, ca) = alpha.sin_cos();
    let t11 = ca - k * sa * s * c;
    let t12 = (f * c * c + s * s / f) * sa;
    let t21 = -(f * s * s + c * c / f) * sa;
    let t22 = ca + k * sa * s * c;
    DMat2::from_cols_array(&[t11, t21, t12, t22])
}

/// The closed form `cos α·I − sin α·G`, `G = (ac − b²)^{−½}·[[−b, −c], [a, b]]`
/// (same direction of travel as [`cohen_t`]); an independent check.
pub fn closed_form_t(conic: &Conic, p: usize) -> DMat2 {
    let alpha = std::f64::consts::TAU / p as f64;
    let k = (conic.a * conic.c - conic.b * conic.b).sqrt().recip();
    let g = DMat2::from_cols_array(&[-conic.b * k, conic.a * k, -conic.c * k, conic.b * k]);
    DMat2::IDENTITY * alpha.cos() - g * alpha.sin()
}

/// Cohen's polygon: `p` points `s₀ = (1/√a, 0)`, `s_{i+1} = T·s_i`, on the
/// profile and relative to its centre. The polygon is closed: it ends on
/// `s₀` (implied, not repeated) rather than on the drifted `s_p`. The loop
/// uses no square roots or trigonometry.
pub fn cohen_polygon(conic: &Conic, p: usize) -> Vec<DVec2> {
    let t = cohen_t(conic, p);
    let mut s = conic.start_point();
    let mut out = Vec::with_capacity(p);
    for _ in 0..p {
        out.push(s);
        s = t * s;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn circle_profile_of_a_sphere() {
        let m = DMat3::from_diagonal(glam::DVec3::splat(0.25));
        let c = Conic::profile(&m).unwrap();
        assert_eq!((c.a, c.b, c.c), (0.25, 0.0, 0.25));
        let pts = cohen_polygon(&c, 4);
        // Clockwise from (2, 0): (0, −2), (−2, 0), (0, 2).
        let want = [(2.0, 0.0), (0.0, -2.0), (-2.0, 0.0), (0.0, 2.0)];
        for (p, w) in pts.iter().zip(want) {
            assert!(
                (p.x - w.0).abs() < 1e-12 && (p.y - w.1).abs() < 1e-12,
                "{p:?}"
            );
        }
    }

    #[test]
    fn degenerate_matrix_has_no_profile() {
        assert!(Conic::profile(&DMat3::ZERO).is_none());
        let m = DMat3::from_diagonal(glam::DVec3::new(1.0, -1.0, 1.0));
        assert!(Conic::profile(&m).is_none());
    }
}
