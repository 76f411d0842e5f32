//! Cohen's polygon for the report's profile ellipse, checked against the
//! ellipse's own equation, the invariants any correct step matrix has,
//! and the closed form — and the report's printed matrix shown to spiral.

use std::f64::consts::{PI, TAU};

use glam::{DMat2, DVec2};
use ovoid::geom::Conic;
use ovoid::geom::conic::{closed_form_t, cohen_polygon, cohen_t, corrected_t, printed_t};
use proptest::prelude::*;

/// a·x² + 2b·xy + c·y², written out here rather than taken from the library.
fn q(a: f64, b: f64, c: f64, s: DVec2) -> f64 {
    a * s.x * s.x + 2.0 * b * s.x * s.y + c * s.y * s.y
}

/// A profile with `a > c` (`wide` true: c = base, a = base·(1+k)) or
/// `a < c`, and `b = ρ·√(ac)` of either sign.
fn conic() -> impl Strategy<Value = Conic> {
    (0.01f64..100.0, 0.0f64..20.0, -0.95f64..0.95, any::<bool>()).prop_map(
        |(base, k, rho, a_bigger)| {
            let (a, c) = if a_bigger {
                (base * (1.0 + k), base)
            } else {
                (base, base * (1.0 + k))
            };
            Conic {
                a,
                b: rho * (a * c).sqrt(),
                c,
            }
        },
    )
}

fn close(m: DMat2, n: DMat2, tol: f64) -> bool {
    (m - n).to_cols_array().iter().all(|d| d.abs() <= tol)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    #[test]
    fn every_point_is_on_the_profile(c in conic(), p in 3usize..2000) {
        let pts = cohen_polygon(&c, p);
        prop_assert_eq!(pts.len(), p);
        prop_assert_eq!(pts[0], DVec2::new(1.0 / c.a.sqrt(), 0.0));
        for s in &pts {
            let r = q(c.a, c.b, c.c, *s) - 1.0;
            prop_assert!(r.abs() <= 1e-9, "off the ellipse by {r} at {s:?} for {c:?}");
        }
    }

    #[test]
    fn the_polygon_closes_after_p_steps(c in conic(), p in 3usize..2000) {
        let t = cohen_t(&c, p);
        let s0 = c.start_point();
        let mut s = s0;
        for _ in 0..p {
            s = t * s;
        }
        let size = 1.0 / c.a.sqrt();
        prop_assert!((s - s0).length() <= 1e-9 * size.max(1.0), "gap {:?}", s - s0);
        // And not before: the step turns by exactly 2π/p of the parameter,
        // so after p/2 steps (p even) it is at the opposite point.
        if p % 2 == 0 {
            let mut h = s0;
            for _ in 0..p / 2 {
                h = t * h;
            }
            prop_assert!((h + s0).length() <= 1e-9 * size.max(1.0));
        }
    }

    #[test]
    fn step_matrix_invariants_and_closed_form(c in conic(), p in 3usize..2000) {
        let t = cohen_t(&c, p);
        let a = DMat2::from_cols_array(&[c.a, c.b, c.b, c.c]);
        let scale = c.a.abs().max(c.c.abs());
        // TᵀAT = A: T maps the ellipse onto itself.
        prop_assert!(close(t.transpose() * a * t, a, 1e-9 * scale));
        prop_assert!((t.determinant() - 1.0).abs() < 1e-9);
        prop_assert!((t.col(0).x + t.col(1).y - 2.0 * (TAU / p as f64).cos()).abs() < 1e-9);
        // The report's structure (f, θ, Q, E, P), corrected, equals the
        // closed form cos α·I − sin α·G built without any eigenvalues.
        prop_assert!(close(t, closed_form_t(&c, p), 1e-9));
        // And the element formulas with (f²−1)/f give the same matrix.
        let t2 = corrected_t(c.axial_ratio(), c.major_angle(), TAU / p as f64);
        prop_assert!(close(t, t2, 1e-9));
    }

    #[test]
    fn points_are_denser_where_the_curvature_is(c in conic(), p in 32usize..400) {
        // Semi-axes from the eigenvalues, written out here.
        let mean = 0.5 * (c.a + c.c);
        let r = (0.25 * (c.a - c.c).powi(2) + c.b * c.b).sqrt();
        let (major, minor) = ((mean - r).sqrt().recip(), (mean + r).sqrt().recip());
        prop_assume!(major > 1.2 * minor);
        let pts = cohen_polygon(&c, p);
        let gap = |k: usize| pts[k].distance(pts[(k + 1) % p]);
        // The sample farthest from the centre is next to a major-axis end
        // (where the curvature is greatest), the nearest next to a minor-axis end.
        let by_len = |k: &usize| pts[*k].length();
        let far = (0..p).max_by(|i, j| by_len(i).total_cmp(&by_len(j))).unwrap();
        let near = (0..p).min_by(|i, j| by_len(i).total_cmp(&by_len(j))).unwrap();
        prop_assert!(gap(far) < gap(near), "{} !< {}", gap(far), gap(near));
        // Quantitatively: the chord next to a minor-axis end is close to
        // major·α, the largest there is (chords are at most major·α).
        let alpha = TAU / p as f64;
        prop_assert!(gap(near) <= major * alpha * (1.0 + 1e-9));
        prop_assert!(gap(near) >= major * alpha * (alpha).cos() * (alpha / 2.0).cos());
    }

    #[test]
    fn printed_t_spirals(c in conic(), p in 16usize..400) {
        let f = c.axial_ratio();
        let theta = c.major_angle();
        let sc = theta.sin() * theta.cos();
        prop_assume!(f > 1.5 && sc.abs() > 0.1);
        let alpha = TAU / p as f64;
        let t = printed_t(f, theta, alpha);
        // det T ≠ 1: each step scales areas, so the polygon spirals.
        let det = t.determinant();
        prop_assert!((det - 1.0).abs() > 1e-7, "det {det}");
        let mut s = c.start_point();
        for _ in 0..p {
            s = t * s;
        }
        let r = q(c.a, c.b, c.c, s) - 1.0;
        prop_assert!(r.abs() > 1e-5, "printed T stayed on the ellipse ({r})");
    }

    #[test]
    fn printed_theta_is_the_minor_axis_when_a_exceeds_c(c in conic(), p in 16usize..400) {
        // With f = major/minor the printed θ = ½·arctan(2b/(a−c)) is right
        // when a < c and off by 90° when a > c.
        let f = c.axial_ratio();
        prop_assume!(f > 1.2 && (c.a - c.c).abs() > 1e-6);
        let alpha = TAU / p as f64;
        let t = corrected_t(f, c.report_theta(), alpha);
        let a = DMat2::from_cols_array(&[c.a, c.b, c.b, c.c]);
        let fits = close(t.transpose() * a * t, a, 1e-9 * c.a.max(c.c));
        prop_assert_eq!(fits, c.a < c.c);
    }
}

#[test]
fn printed_lambdas_are_root_two_times_root_eigenvalues() {
    // a = 2, b = 0, c = 1: eigenvalues 2 and 1, semi-axes 1/√2 (along x)
    // and 1 (along y).
    let c = Conic {
        a: 2.0,
        b: 0.0,
        c: 1.0,
    };
    let (lp, lm) = c.report_lambdas();
    assert!((lp - 2.0).abs() < 1e-15 && (lm - 2f64.sqrt()).abs() < 1e-15);
    assert_eq!(c.eigenvalues(), (2.0, 1.0));
    // f = λ+/λ− = √2 = major ÷ minor = 1 ÷ (1/√2).
    assert!((c.axial_ratio() - 2f64.sqrt()).abs() < 1e-15);
    let (major, minor) = c.semi_axes();
    assert!((major - 1.0).abs() < 1e-15 && (minor - 0.5f64.sqrt()).abs() < 1e-15);
    // The major axis is along y; the printed θ (a > c) says x.
    assert!((c.major_angle() - PI / 2.0).abs() < 1e-15);
    assert_eq!(c.report_theta(), 0.0);
}

#[test]
fn a_tilted_ellipse_by_hand() {
    // Semi-axes 2 (at 30°) and 1: A = Rᵀ·diag(1/4, 1)·R.
    let (s, co) = (PI / 6.0).sin_cos();
    let (l1, l2) = (0.25, 1.0);
    let a = l1 * co * co + l2 * s * s;
    let b = (l1 - l2) * s * co;
    let c = l1 * s * s + l2 * co * co;
    let conic = Conic { a, b, c };
    assert!((conic.axial_ratio() - 2.0).abs() < 1e-12);
    let th = conic.major_angle().rem_euclid(PI);
    assert!((th - PI / 6.0).abs() < 1e-12, "{th}");
    // Vertices of the polygon at p = 4000 reach the semi-axes.
    let pts = cohen_polygon(&conic, 4000);
    let far = pts.iter().map(|p| p.length()).fold(0.0, f64::max);
    let near = pts.iter().map(|p| p.length()).fold(f64::INFINITY, f64::min);
    assert!((far - 2.0).abs() < 1e-5 && (near - 1.0).abs() < 1e-5);
}

/// The report's `[[cos, sin], [−sin, cos]]`, built here.
fn turn(angle: f64) -> DMat2 {
    let (s, c) = angle.sin_cos();
    DMat2::from_cols_array(&[c, -s, s, c])
}

proptest! {
    #[test]
    fn printed_composition_needs_f_the_other_way_up(c in conic(), p in 16usize..400) {
        // Q⁻¹·E⁻¹·P·E·Q with E = diag(f, 1) and θ on the major axis maps the
        // ellipse onto itself only when f = minor/major, not the report's
        // f = λ+/λ− = major/minor.
        let f = c.axial_ratio();
        prop_assume!(f > 1.2);
        let q = turn(c.major_angle());
        let alpha = TAU / p as f64;
        let a = DMat2::from_cols_array(&[c.a, c.b, c.b, c.c]);
        let tol = 1e-9 * c.a.max(c.c);
        let compose = |f: f64| {
            let e = DMat2::from_diagonal(DVec2::new(f, 1.0));
            q.transpose() * e.inverse() * turn(alpha) * e * q
        };
        let as_printed = compose(f);
        prop_assert!(!close(as_printed.transpose() * a * as_printed, a, tol));
        let flipped = compose(1.0 / f);
        prop_assert!(close(flipped.transpose() * a * flipped, a, tol));
        prop_assert!(close(flipped, cohen_t(&c, p), 1e-9));
    }
}
