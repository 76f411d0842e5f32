//! The exact engine against hand geometry and the independent ray-casting
//! oracle (tests/oracle).

use crate::util::oracle;
use crate::util::scene;

use glam::{DMat3, DVec2, DVec3};
use ovoid::figure::Ellipsoid;
use ovoid::hidden::{EngineOptions, HiddenError, Method, Rendered, Sampling, render};
use ovoid::script::Frame;
use proptest::prelude::*;
use scene::{ell, sphere};

fn frame(view: DVec3, ellipsoids: Vec<Ellipsoid>) -> Frame {
    scene::frame_at(3, 12, 1, view, ellipsoids)
}

fn exact(sampling: Sampling) -> EngineOptions {
    EngineOptions {
        method: Method::Exact,
        sampling,
        pretest: true,
        // The outlines alone: the oracle here draws no creases.
        creases: false,
    }
}

fn draw(f: &Frame, p: usize) -> Rendered {
    render(f, &exact(Sampling::Points(p))).expect("frame draws")
}

fn turn(a: f64, b: f64, c: f64) -> DMat3 {
    DMat3::from_rotation_x(a) * DMat3::from_rotation_y(b) * DMat3::from_rotation_z(c)
}

#[test]
fn a_sphere_on_the_axis_is_the_tangent_cone_circle() {
    // Radius d_z·r/√(D² − r²): r = 2, D = 20, d_z = 10.
    for (view, r, d) in [
        (DVec3::new(0.0, 0.0, 10.0), 2.0, 20.0),
        (DVec3::new(3.0, -1.0, 7.0), 5.0, 6.0),
        (DVec3::new(0.0, 0.0, 1.0), 0.01, 1000.0),
    ] {
        let f = frame(view, vec![sphere("s", view.x, view.y, d, r)]);
        let want = view.z * r / (d * d - r * r).sqrt();
        for p in [3, 8, 64, 999] {
            let got = draw(&f, p);
            assert_eq!(got.drawing.runs.len(), 1);
            let line = &got.drawing.runs[0].line;
            assert!(line.closed);
            assert_eq!(line.points.len(), p);
            for q in &line.points {
                assert!(
                    (q.length() - want).abs() < 1e-9 * want,
                    "{} vs {want}",
                    q.length()
                );
            }
        }
    }
}

/// Distance from `q` to the closed polyline `pts`.
fn to_polygon(q: DVec2, pts: &[DVec2]) -> f64 {
    (0..pts.len())
        .map(|k| {
            let (a, b) = (pts[k], pts[(k + 1) % pts.len()]);
            let t = ((q - a).dot(b - a) / (b - a).length_squared()).clamp(0.0, 1.0);
            q.distance(a + (b - a) * t)
        })
        .fold(f64::INFINITY, f64::min)
}

#[test]
fn a_far_ellipsoid_converges_to_the_1974_outline() {
    let view = DVec3::new(0.0, 0.0, 1.0);
    let mut errs = Vec::new();
    for d in [100.0, 1000.0, 10_000.0] {
        let e = ell(
            "e",
            DVec3::new(1.0, 0.5, d),
            DVec3::new(3.0, 1.0, 2.0),
            turn(0.4, -0.9, 0.3),
        );
        let f = frame(view, vec![e]);
        let ours = draw(&f, 64);
        let report = render(
            &f,
            &EngineOptions {
                method: Method::Report1974,
                sampling: Sampling::Points(40_000),
                pretest: true,
                creases: false,
            },
        )
        .unwrap();
        let poly = &report.drawing.runs[0].line.points;
        let size = 3.0 / d;
        let err = ours.drawing.runs[0]
            .line
            .points
            .iter()
            .map(|q| to_polygon(*q, poly))
            .fold(0.0, f64::max)
            / size;
        errs.push(err);
    }
    // Relative error falls as (size/D)²: ~100× per decade.
    assert!(errs[0] > 1e-6 && errs[0] < 1e-2, "{errs:?}");
    assert!(errs[1] < errs[0] / 50.0, "{errs:?}");
    assert!(errs[2] < 1e-7, "{errs:?}");
}

/// The tangent-cone function of a sphere seen from the origin, at the
/// picture point `q`: zero on its outline; with the distance estimate
/// |K| / |∇K|.
fn distance_to_outline(q: DVec2, c: DVec3, r: f64, dz: f64) -> f64 {
    let k = |q: DVec2| {
        let ray = DVec3::new(q.x / dz, q.y / dz, 1.0);
        let rc = ray.dot(c);
        rc * rc - ray.length_squared() * (c.length_squared() - r * r)
    };
    let h = 1e-6;
    let g = DVec2::new(
        (k(q + DVec2::X * h) - k(q - DVec2::X * h)) / (2.0 * h),
        (k(q + DVec2::Y * h) - k(q - DVec2::Y * h)) / (2.0 * h),
    );
    k(q).abs() / g.length()
}

#[test]
fn run_ends_lie_on_the_occluders_outline_whatever_the_points() {
    let view = DVec3::new(0.0, 0.0, 10.0);
    // Back sphere at depth 20; the front one, nearer, covers its right half
    // and sits off-axis so its outline is an ellipse, not a circle.
    let front_c = DVec3::new(1.0, 0.3, 15.0);
    let f = frame(
        view,
        vec![
            sphere("back", 0.0, 0.0, 20.0, 1.0),
            sphere("front", front_c.x, front_c.y, front_c.z, 1.0),
        ],
    );
    let mut ends: Option<(DVec2, DVec2)> = None;
    for p in [8, 13, 64, 1000] {
        let r = draw(&f, p);
        let back: Vec<_> = r.drawing.runs.iter().filter(|r| r.ellipsoid == 0).collect();
        assert_eq!(back.len(), 1, "p = {p}");
        let pts = &back[0].line.points;
        let (a, b) = (pts[0], *pts.last().unwrap());
        let size = 10.0 / 20.0;
        for q in [a, b] {
            let d = distance_to_outline(q, front_c, 1.0, view.z);
            assert!(d < 1e-6 * size, "p = {p}: end {q:?} is {d} off the outline");
        }
        // The same ends whatever p.
        if let Some((a0, b0)) = ends {
            assert!(a.distance(a0) < 1e-9 && b.distance(b0) < 1e-9, "p = {p}");
        }
        ends = Some((a, b));
        // The front sphere is whole.
        assert!(
            r.drawing
                .runs
                .iter()
                .any(|r| r.ellipsoid == 1 && r.line.closed)
        );
    }
}

#[test]
fn interpenetration_ends_lie_on_the_other_surface_or_outline() {
    // Two intersecting ellipsoids: the sphere's outline ends where it
    // enters the other's surface, or where it passes behind its outline.
    let view = DVec3::new(0.0, 0.0, 5.0);
    let a_c = DVec3::new(0.0, 0.0, 20.0);
    let b = ell(
        "b",
        DVec3::new(1.5, 0.5, 20.5),
        DVec3::new(1.5, 1.0, 3.0),
        turn(0.2, 0.7, 0.0),
    );
    let f = frame(view, vec![sphere("a", a_c.x, a_c.y, a_c.z, 2.0), b.clone()]);
    let bp = oracle::Posed::new(&b, view);
    let mut surface_ends = 0;
    let truth = oracle::truth(&f, 1e-4);
    let fine = render(&f, &exact(Sampling::Tolerance(1e-4 * truth.extent))).unwrap();
    oracle::compare(&fine.drawing, &truth, 1e-3 * truth.extent).unwrap();
    for p in [8, 64, 1000] {
        let r = draw(&f, p);
        assert_eq!(r.drawing.runs.len(), fine.drawing.runs.len());
        for run in r.drawing.runs.iter().filter(|r| r.ellipsoid == 0) {
            assert!(!run.line.closed);
            for q in [run.line.points[0], *run.line.points.last().unwrap()] {
                // The sphere's contour point on this eye ray.
                let ray = DVec3::new(q.x / view.z, q.y / view.z, 1.0);
                let x = ray * (ray.dot(a_c) / ray.length_squared());
                let on_surface = bp.value(x).abs() < 1e-9;
                // Or the ray grazes b: the quadratic along it has a double root.
                let q_ = -bp.c;
                let (qa, qb, qc) = (
                    ray.dot(bp.m * ray),
                    q_.dot(bp.m * ray),
                    q_.dot(bp.m * q_) - 1.0,
                );
                let grazing = (qb * qb - qa * qc).abs() < 1e-9 * qb * qb;
                assert!(on_surface || grazing, "p = {p}: end {q:?}");
                surface_ends += usize::from(on_surface);
            }
        }
    }
    assert!(surface_ends > 0, "the scene should pierce b's surface");
}

#[test]
fn a_small_occluder_between_two_samples_is_not_missed() {
    // A tiny sphere in front of a large one's outline, far smaller than the
    // gap between 8 samples: the outline still breaks there.
    let view = DVec3::new(0.0, 0.0, 10.0);
    let big = sphere("big", 0.0, 0.0, 40.0, 10.0);
    // A point of big's outline at angle 0.3 rad (between samples 0 and 1 of 8).
    let rho = 10.0 / (40.0f64.powi(2) - 100.0).sqrt(); // picture radius / d_z
    let dir = DVec3::new(0.3f64.cos() * rho, 0.3f64.sin() * rho, 1.0);
    let small_c = dir * 20.0;
    let f = frame(
        view,
        vec![big, sphere("small", small_c.x, small_c.y, small_c.z, 0.05)],
    );
    let r = draw(&f, 8);
    let big_runs: Vec<_> = r.drawing.runs.iter().filter(|r| r.ellipsoid == 0).collect();
    assert_eq!(big_runs.len(), 1);
    assert!(!big_runs[0].line.closed);
    // The same break as a fine polygon gives, and the fine one matches
    // the oracle.
    let fine = draw(&f, 4000);
    let fine_runs: Vec<_> = fine
        .drawing
        .runs
        .iter()
        .filter(|r| r.ellipsoid == 0)
        .collect();
    assert_eq!(fine_runs.len(), 1);
    let (a, b) = (&big_runs[0].line.points, &fine_runs[0].line.points);
    assert!(a[0].distance(b[0]) < 1e-12);
    assert!(a.last().unwrap().distance(*b.last().unwrap()) < 1e-12);
    let truth = oracle::truth(&f, 1e-4);
    oracle::compare(&fine.drawing, &truth, 1e-3 * truth.extent).unwrap();
}

#[test]
fn degenerate_frames_are_errors_not_nan() {
    let view = DVec3::new(0.0, 0.0, 10.0);
    let ok = sphere("ok", 0.0, 0.0, 20.0, 1.0);
    let cases: Vec<(Ellipsoid, &str)> = vec![
        (sphere("bad", 0.0, 0.0, 0.5, 1.0), "eye"),
        (sphere("bad", 0.0, 0.0, 1.0, 1.0), "eye"),
        (sphere("bad", 3.0, 0.0, 0.5, 1.0), "front"),
        (sphere("bad", 3.0, 0.0, 1.0, 1.0), "front"),
        (sphere("bad", 0.0, 0.0, -10.0, 1.0), "front"),
        (
            ell(
                "bad",
                DVec3::new(3.0, 0.0, 2.0),
                DVec3::new(5.0, 0.1, 0.1),
                turn(0.0, 0.8, 0.0),
            ),
            "front",
        ),
        (sphere("bad", 0.0, 0.0, 20.0, 0.0), "axis"),
        (
            ell(
                "bad",
                DVec3::new(0.0, 0.0, 20.0),
                DVec3::new(1.0, 0.0, 1.0),
                DMat3::IDENTITY,
            ),
            "axis",
        ),
        (
            ell(
                "bad",
                DVec3::new(0.0, f64::NAN, 20.0),
                DVec3::ONE,
                DMat3::IDENTITY,
            ),
            "axis",
        ),
    ];
    for (bad, kind) in cases {
        let f = frame(view, vec![ok.clone(), bad.clone()]);
        let err = render(&f, &exact(Sampling::Points(32))).unwrap_err();
        match (&err, kind) {
            (HiddenError::EyeInside { ellipsoid, .. }, "eye")
            | (HiddenError::NotInFront { ellipsoid, .. }, "front")
            | (HiddenError::Degenerate { ellipsoid, .. }, "axis") => assert_eq!(ellipsoid, "bad"),
            other => panic!("{bad:?}: unexpected {other:?}"),
        }
        let msg = err.to_string();
        assert!(msg.starts_with("scene.deck:12:1: frame 3"), "{msg}");
        assert!(msg.contains("`bad`"), "{msg}");
    }
    let f = frame(DVec3::new(0.0, f64::INFINITY, 1.0), vec![ok]);
    assert!(matches!(
        render(&f, &exact(Sampling::Points(32))),
        Err(HiddenError::BadView { .. })
    ));
}

#[test]
fn coincident_and_touching_ellipsoids_draw_finite_lines() {
    let view = DVec3::new(0.0, 0.0, 10.0);
    let e = ell(
        "e",
        DVec3::new(0.5, 0.2, 20.0),
        DVec3::new(2.0, 1.0, 1.5),
        turn(0.3, 0.2, 0.1),
    );
    let f = frame(view, vec![e.clone(), e]);
    let r = draw(&f, 64);
    assert_eq!(r.drawing.runs.len(), 2);
    // Two spheres touching at one point, side by side.
    let f = frame(
        view,
        vec![
            sphere("a", -1.0, 0.0, 20.0, 1.0),
            sphere("b", 1.0, 0.0, 20.0, 1.0),
        ],
    );
    let truth = oracle::truth(&f, 1e-4);
    let r = render(&f, &exact(Sampling::Tolerance(1e-4 * truth.extent))).unwrap();
    oracle::compare(&r.drawing, &truth, 1e-3 * truth.extent).unwrap();
}

fn rotation() -> impl Strategy<Value = DMat3> {
    (-3.2f64..3.2, -3.2f64..3.2, -3.2f64..3.2).prop_map(|(a, b, c)| turn(a, b, c))
}

fn ellipsoid() -> impl Strategy<Value = Ellipsoid> {
    (
        -4.0f64..4.0,
        -4.0f64..4.0,
        6.0f64..30.0,
        (0.2f64..3.0, 0.2f64..3.0, 0.2f64..3.0),
        rotation(),
    )
        .prop_map(|(x, y, z, (a, b, c), r)| ell("e", DVec3::new(x, y, z), DVec3::new(a, b, c), r))
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, .. ProptestConfig::default() })]

    #[test]
    fn random_scenes_match_the_ray_casting_oracle(
        es in prop::collection::vec(ellipsoid(), 1..7),
        dx in -2.0f64..2.0,
        dy in -2.0f64..2.0,
        dz in 1.0f64..20.0,
        p in 6usize..80,
    ) {
        let view = DVec3::new(dx, dy, dz);
        let f = frame(view, es);
        for e in &f.ellipsoids {
            let reach = (e.rotation.col(2) * e.axes).length();
            prop_assume!(e.centre.z - reach > 0.05);
        }
        let truth = oracle::truth(&f, 1e-4);
        let tol = 1e-3 * truth.extent;
        // Points fine enough that the chords stay within the tolerance.
        let r = render(&f, &exact(Sampling::Tolerance(0.1 * tol))).unwrap();
        prop_assert!(oracle::compare(&r.drawing, &truth, tol).is_ok(),
            "{:?}", oracle::compare(&r.drawing, &truth, tol));
        // Visibility does not depend on p: a coarse polygon breaks at the
        // same places (same run count and ends).
        let coarse = render(&f, &exact(Sampling::Points(p))).unwrap();
        prop_assert_eq!(coarse.drawing.runs.len(), r.drawing.runs.len());
        for (a, b) in coarse.drawing.runs.iter().zip(&r.drawing.runs) {
            prop_assert_eq!(a.ellipsoid, b.ellipsoid);
            prop_assert_eq!(a.line.closed, b.line.closed);
            if !a.line.closed {
                prop_assert!(a.line.points[0].distance(b.line.points[0]) < 1e-9 * truth.extent);
                let (ea, eb) = (a.line.points.last().unwrap(), b.line.points.last().unwrap());
                prop_assert!(ea.distance(*eb) < 1e-9 * truth.extent);
            }
        }
    }
}

/// The reference notes' fogleman/ln scene (as in benches/engine.rs), with
/// `n` spheres: picture units are mm on a 297 mm wide plot.
fn ln_scene(n: usize) -> Frame {
    let mut seed = 1u64;
    let mut range = |lo: f64, hi: f64| {
        seed = seed
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        lo + (hi - lo) * ((seed >> 11) as f64 / (1u64 << 53) as f64)
    };
    let eye = DVec3::splat(8.0);
    let forward = (-eye).normalize();
    let right = forward.cross(DVec3::Z).normalize();
    let up = right.cross(forward);
    let dz = 600.0 / 25.0f64.to_radians().tan() * 297.0 / 1920.0;
    let es = (0..n)
        .map(|_| {
            let w = DVec3::new(range(-3.0, 3.0), range(-3.0, 3.0), range(-3.0, 3.0)) - eye;
            let r = range(0.15, 0.45);
            sphere("s", w.dot(right), w.dot(up), w.dot(forward), r)
        })
        .collect();
    frame(DVec3::new(0.0, 0.0, dz), es)
}

#[test]
fn the_ln_scene_is_drawn_to_a_hundredth_of_a_millimetre() {
    let f = ln_scene(100);
    let truth = oracle::truth(&f, 0.002 / oracle::extent(&f));
    // A chord tolerance of 0.01 mm; transitions are exact.
    let r = render(&f, &exact(Sampling::Tolerance(0.01))).unwrap();
    assert!(r.stats.transitions > 50, "{:?}", r.stats);
    oracle::compare(&r.drawing, &truth, 0.0101).unwrap();
}

#[test]
fn a_crowded_scene_matches_the_oracle_through_the_broadphase() {
    // 150 ellipsoids: the grid, depth order and early exits all at work.
    let mut seed = 42u64;
    let mut range = |lo: f64, hi: f64| {
        seed = seed
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        lo + (hi - lo) * ((seed >> 11) as f64 / (1u64 << 53) as f64)
    };
    let es: Vec<Ellipsoid> = (0..150)
        .map(|_| {
            let c = DVec3::new(range(-30.0, 30.0), range(-20.0, 20.0), range(60.0, 120.0));
            let a = DVec3::new(range(0.5, 6.0), range(0.5, 6.0), range(0.5, 6.0));
            ell(
                "e",
                c,
                a,
                turn(range(0.0, 6.3), range(0.0, 6.3), range(0.0, 6.3)),
            )
        })
        .collect();
    let f = frame(DVec3::new(2.0, -1.0, 50.0), es);
    let truth = oracle::truth(&f, 2e-4);
    let tol = 1e-3 * truth.extent;
    let r = render(&f, &exact(Sampling::Tolerance(0.1 * tol))).unwrap();
    assert!(r.stats.transitions > 100, "{:?}", r.stats);
    assert!(r.stats.pairs < 150 * 149 / 4, "{:?}", r.stats);
    // Shared over threads: the same drawing and counts.
    let par = ovoid::hidden::exact::render_with(
        &f,
        &exact(Sampling::Tolerance(0.1 * tol)),
        ovoid::hidden::Parallelism::Rayon,
    );
    assert_eq!(par.unwrap(), r);
    oracle::compare(&r.drawing, &truth, tol).unwrap();
}
