//! The 1974 hidden-line engine on scenes whose answer is known by hand,
//! and on random scenes checked by an independent ray test.

use crate::util::scene;

use std::f64::consts::{PI, TAU};

use glam::{DMat3, DVec2, DVec3};
use ovoid::figure::Ellipsoid;
use ovoid::hidden::{
    EngineOptions, HiddenError, Method, Rendered, Sampling, Warning, profile_polygon, render,
};
use ovoid::script::Frame;
use proptest::prelude::*;
use scene::{ell, sphere};

fn frame(view: DVec3, ellipsoids: Vec<Ellipsoid>) -> Frame {
    scene::frame_at(1, 7, 3, view, ellipsoids)
}

fn points(p: usize) -> EngineOptions {
    EngineOptions {
        method: Method::Report1974,
        sampling: Sampling::Points(p),
        ..EngineOptions::default()
    }
}

fn draw(f: &Frame, p: usize) -> Rendered {
    render(f, &points(p)).expect("frame draws")
}

/// The world point of a drawn point on a sphere's outline: the outline of a
/// sphere (identity rotation) lies in the plane z = u_z.
fn unproject(view: DVec3, z: f64, p: DVec2) -> DVec2 {
    DVec2::new(view.x + p.x * z / view.z, view.y + p.y * z / view.z)
}

#[test]
fn defaults_are_the_report_sampling_with_the_exact_method() {
    let o = EngineOptions::default();
    assert_eq!(o.method, Method::Exact);
    assert_eq!(o.sampling, Sampling::Points(64));
    assert!(o.pretest);
}

#[test]
fn a_sphere_wholly_behind_a_larger_one_draws_nothing() {
    let view = DVec3::new(0.0, 0.0, 10.0);
    let f = frame(
        view,
        vec![
            sphere("front", 0.0, 0.0, 20.0, 3.0),
            sphere("back", 0.5, 0.0, 40.0, 1.0),
        ],
    );
    let r = draw(&f, 48);
    assert_eq!(r.drawing.runs.len(), 1);
    let run = &r.drawing.runs[0];
    assert_eq!(run.ellipsoid, 0);
    assert!(run.line.closed);
    assert_eq!(run.line.points.len(), 48);
    // Radius 3 at depth 20 on a picture plane at 10: 1.5.
    for p in &run.line.points {
        assert!((p.length() - 1.5).abs() < 1e-12);
    }
    assert_eq!(r.stats.hidden_points, 48);
    assert_eq!(r.stats.outlines, 2);
    assert_eq!(r.stats.points, 96);
}

#[test]
fn a_sphere_partly_behind_another_draws_only_the_uncovered_arc() {
    // Back sphere A: centre (1.5, 0, 30), r = 1; its outline point at angle t
    // is (1.5 + cos t, sin t), inside the front circle x² + y² < 1 exactly
    // when cos t < −0.75.
    let view = DVec3::new(0.0, 0.0, 10.0);
    let f = frame(
        view,
        vec![
            sphere("front", 0.0, 0.0, 20.0, 1.0),
            sphere("back", 1.5, 0.0, 30.0, 1.0),
        ],
    );
    let p = 72;
    let r = draw(&f, p);
    let front: Vec<_> = r.drawing.runs.iter().filter(|r| r.ellipsoid == 0).collect();
    let back: Vec<_> = r.drawing.runs.iter().filter(|r| r.ellipsoid == 1).collect();
    assert_eq!(front.len(), 1);
    assert!(front[0].line.closed);
    assert_eq!(back.len(), 1);
    assert!(!back[0].line.closed);
    // Hand count: samples at t_k = −2πk/p with cos t_k ≥ −0.75.
    let want = (0..p)
        .filter(|k| (TAU * *k as f64 / p as f64).cos() >= -0.75)
        .count();
    assert_eq!(back[0].line.points.len(), want);
    let step = TAU / p as f64;
    let cut = (-0.75f64).acos();
    for q in &back[0].line.points {
        let w = unproject(view, 30.0, *q) - DVec2::new(1.5, 0.0);
        assert!((w.length() - 1.0).abs() < 1e-9);
        assert!(
            w.x >= -0.75 - 1e-9,
            "drawn point {w:?} is behind the front sphere"
        );
    }
    // The run ends at the last samples before the cut, within one step.
    let line = &back[0].line.points;
    for end in [line[0], line[line.len() - 1]] {
        let w = unproject(view, 30.0, end) - DVec2::new(1.5, 0.0);
        let t = w.y.atan2(w.x).abs();
        assert!(t <= cut && cut - t < step, "end at {t}, cut at {cut}");
    }
}

#[test]
fn interpenetrating_spheres_hide_each_other_by_hand_geometry() {
    // A at (0, 0, 20), B at (1, 0, 20.5), both r = 1, overlapping in depth.
    // A's outline (cos t, sin t, 20) is behind B's front face where
    // 20.5 − √(1 − (x−1)² − y²) < 20, i.e. cos t > 0.625.
    // B's outline (1 + cos t, sin t, 20.5) is inside A where cos t < −0.5.
    let view = DVec3::new(0.0, 0.0, 10.0);
    let f = frame(
        view,
        vec![
            sphere("a", 0.0, 0.0, 20.0, 1.0),
            sphere("b", 1.0, 0.0, 20.5, 1.0),
        ],
    );
    // p = 88 puts no sample exactly on a crossing (cos t = −0.5 is t = 120°).
    let p = 88;
    let r = draw(&f, p);
    let count = |pred: &dyn Fn(f64) -> bool| {
        (0..p)
            .filter(|k| pred((TAU * *k as f64 / p as f64).cos()))
            .count()
    };
    for (i, z, cx, visible) in [
        (0, 20.0, 0.0, &(|c: f64| c <= 0.625) as &dyn Fn(f64) -> bool),
        (1, 20.5, 1.0, &(|c: f64| c >= -0.5) as &dyn Fn(f64) -> bool),
    ] {
        let runs: Vec<_> = r.drawing.runs.iter().filter(|r| r.ellipsoid == i).collect();
        assert_eq!(runs.len(), 1, "ellipsoid {i}");
        assert!(!runs[0].line.closed);
        assert_eq!(runs[0].line.points.len(), count(visible));
        for q in &runs[0].line.points {
            let w = unproject(view, z, *q) - DVec2::new(cx, 0.0);
            assert!(visible(w.x), "ellipsoid {i}: {w:?}");
        }
    }
}

#[test]
fn a_rod_through_a_sphere_cuts_both_outlines_at_the_crossings() {
    // Sphere r = 1 and rod (3, ½, ½), both centred at (0, 0, 20): the
    // outlines lie in the same plane z = 20 and each is hidden inside the
    // other's silhouette; they cross at |x| = √(27/35).
    let view = DVec3::new(0.0, 0.0, 10.0);
    let f = frame(
        view,
        vec![
            sphere("ball", 0.0, 0.0, 20.0, 1.0),
            ell(
                "rod",
                DVec3::new(0.0, 0.0, 20.0),
                DVec3::new(3.0, 0.5, 0.5),
                DMat3::IDENTITY,
            ),
        ],
    );
    let cross = (27.0f64 / 35.0).sqrt();
    let r = draw(&f, 120);
    let ball: Vec<_> = r.drawing.runs.iter().filter(|r| r.ellipsoid == 0).collect();
    let rod: Vec<_> = r.drawing.runs.iter().filter(|r| r.ellipsoid == 1).collect();
    assert_eq!(ball.len(), 2, "top and bottom arcs of the ball");
    assert_eq!(
        rod.len(),
        2,
        "the two ends of the rod (one wraps past the start)"
    );
    for run in &ball {
        for q in &run.line.points {
            assert!(unproject(view, 20.0, *q).x.abs() <= cross + 1e-9);
        }
    }
    for run in &rod {
        for q in &run.line.points {
            assert!(unproject(view, 20.0, *q).x.abs() >= cross - 1e-9);
        }
        // Each end holds both its samples with y > 0 and with y < 0: the
        // run through the start point (3, 0) is joined, not split.
        assert!(run.line.points.iter().any(|q| q.y > 0.0));
        assert!(run.line.points.iter().any(|q| q.y < 0.0));
    }
}

/// The report's elementary rotations about x, y and z.
fn rot(axis: usize, phi: f64) -> DMat3 {
    let (s, c) = phi.sin_cos();
    // Row layouts as printed; glam takes columns, so transpose.
    let rows = match axis {
        0 => [[1.0, 0.0, 0.0], [0.0, c, s], [0.0, -s, c]],
        1 => [[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]],
        _ => [[c, s, 0.0], [-s, c, 0.0], [0.0, 0.0, 1.0]],
    };
    DMat3::from_cols_array_2d(&rows).transpose()
}

#[test]
fn a_figure_with_parts_far_apart_draws_every_outline_whole() {
    let view = DVec3::new(1.0, -2.0, 8.0);
    let parts = vec![
        ell(
            "a",
            DVec3::new(-20.0, 0.0, 30.0),
            DVec3::new(3.0, 1.0, 2.0),
            rot(0, 0.4),
        ),
        ell(
            "b",
            DVec3::new(0.0, 15.0, 40.0),
            DVec3::new(1.0, 4.0, 1.5),
            rot(1, 1.1) * rot(2, 0.3),
        ),
        ell(
            "c",
            DVec3::new(20.0, 0.0, 35.0),
            DVec3::new(2.0, 2.0, 5.0),
            rot(2, -0.7),
        ),
        ell(
            "d",
            DVec3::new(0.0, -15.0, 25.0),
            DVec3::splat(2.5),
            DMat3::IDENTITY,
        ),
    ];
    let f = frame(view, parts);
    let r = draw(&f, 40);
    assert_eq!(r.drawing.runs.len(), 4);
    for (i, run) in r.drawing.runs.iter().enumerate() {
        assert_eq!(run.ellipsoid, i);
        assert!(run.line.closed);
        assert_eq!(run.line.points.len(), 40);
    }
    // The pretest left nothing to test.
    assert_eq!(r.stats.tests, 0);
    // The brute force makes p·n·(n−1) tests and draws the same.
    let brute = render(
        &f,
        &EngineOptions {
            pretest: false,
            ..points(40)
        },
    )
    .unwrap();
    assert_eq!(brute.stats.tests, 40 * 4 * 3);
    assert_eq!(brute.drawing, r.drawing);
}

#[test]
fn an_outline_behind_the_observer_is_an_error_not_nan() {
    let view = DVec3::new(0.0, 0.0, 10.0);
    // A sphere centred at z ≤ 0, and a tilted rod whose centre is in front
    // (z = 2) but whose outline runs back to z ≈ 2 − 5·sin 45° < 0.
    let rod = ell(
        "near",
        DVec3::new(3.0, 0.0, 2.0),
        DVec3::new(5.0, 0.1, 0.1),
        rot(1, PI / 4.0),
    );
    for near in [
        sphere("near", 3.0, 0.0, 0.0, 1.0),
        sphere("near", 3.0, 0.0, -10.0, 1.0),
        rod,
    ] {
        let f = frame(view, vec![sphere("ok", 0.0, 0.0, 20.0, 1.0), near]);
        let err = render(&f, &points(32)).unwrap_err();
        match &err {
            HiddenError::BehindObserver { ellipsoid, z, .. } => {
                assert_eq!(ellipsoid, "near");
                assert!(*z <= 0.0);
            }
            other => panic!("unexpected {other:?}"),
        }
        let msg = err.to_string();
        assert!(msg.starts_with("scene.deck:7:3"), "{msg}");
        assert!(msg.contains("`near`"), "{msg}");
    }
    // A sphere centred at z = 0.5 crosses z = 0, but its outline (the
    // great circle at z = 0.5) does not: drawn, and every number finite.
    let f = frame(view, vec![sphere("close", 0.0, 0.0, 0.5, 1.0)]);
    let r = render(&f, &points(32)).unwrap();
    assert!(r.drawing.runs[0].line.points.iter().all(|p| p.is_finite()));
}

#[test]
fn degenerate_ellipsoids_and_bad_sampling_are_errors() {
    let view = DVec3::new(0.0, 0.0, 10.0);
    let f = frame(view, vec![sphere("flat", 0.0, 0.0, 20.0, 0.0)]);
    assert!(matches!(
        render(&f, &points(32)),
        Err(HiddenError::Degenerate { .. })
    ));
    let f = frame(view, vec![sphere("ok", 0.0, 0.0, 20.0, 1.0)]);
    let err = render(&f, &points(2)).unwrap_err();
    assert!(matches!(err, HiddenError::BadSampling { .. }));
    assert!(err.to_string().contains("2 points per outline"), "{err}");
    let opts = EngineOptions {
        sampling: Sampling::Tolerance(-1.0),
        ..points(32)
    };
    assert!(matches!(
        render(&f, &opts),
        Err(HiddenError::BadSampling { .. })
    ));
    let f = frame(
        DVec3::new(0.0, f64::NAN, 1.0),
        vec![sphere("ok", 0.0, 0.0, 20.0, 1.0)],
    );
    assert!(matches!(
        render(&f, &points(32)),
        Err(HiddenError::BadView { .. })
    ));
}

#[test]
fn a_tolerance_sets_the_points_from_the_projected_semi_major_axis() {
    // r = 2 at depth 40, picture plane at 10: β = 0.5. ε = 0.001 gives
    // p = ⌈π / arccos(1 − 0.002)⌉ = 50, and every chord is within ε.
    let view = DVec3::new(0.0, 0.0, 10.0);
    let f = frame(view, vec![sphere("s", 0.0, 0.0, 40.0, 2.0)]);
    let opts = EngineOptions {
        sampling: Sampling::Tolerance(0.001),
        ..points(32)
    };
    let r = render(&f, &opts).unwrap();
    let line = &r.drawing.runs[0].line;
    assert_eq!(line.points.len(), 50);
    let pts: Vec<DVec2> = line.stroke_points().collect();
    for w in pts.windows(2) {
        let mid = (w[0] + w[1]) * 0.5;
        assert!(0.5 - mid.length() <= 0.001);
    }
}

#[test]
fn the_error_bound_warns_near_the_observer_only() {
    let view = DVec3::new(0.0, 0.0, 1.0);
    // x_a = 6, u_a = 1, p = 64: bound 64·6/π ≈ 122, z_m = 3 ≪ that.
    let near = frame(view, vec![sphere("s", 5.0, 0.0, 3.0, 1.0)]);
    let r = draw(&near, 64);
    assert_eq!(r.warnings.len(), 1);
    let Warning::ProjectionBound {
        z_m, bound, factor, ..
    } = &r.warnings[0];
    assert!((z_m - 3.0).abs() < 1e-12);
    assert!((bound - 64.0 * 6.0 / PI).abs() < 1e-9);
    assert_eq!(*factor, 10.0);
    assert!(r.warnings[0].to_string().starts_with("scene.deck:7:3"));
    // On the line of sight x_a = u_a: bound p/π ≈ 20.4, 10× is 204 < 300.
    let far = frame(view, vec![sphere("s", 0.0, 0.0, 300.0, 1.0)]);
    assert!(draw(&far, 64).warnings.is_empty());
}

// ---------------------------------------------------------------------------
// Random scenes against an independent ray test.

/// M = Rᵀ·diag(1/v²)·R, written out here.
fn quadric(e: &Ellipsoid) -> DMat3 {
    let v = DMat3::from_diagonal(DVec3::new(
        1.0 / (e.axes.x * e.axes.x),
        1.0 / (e.axes.y * e.axes.y),
        1.0 / (e.axes.z * e.axes.z),
    ));
    e.rotation.transpose() * v * e.rotation
}

/// Where the z-parallel line through `x` meets `e`: the discriminant of
/// the quadratic in t for x + t·ẑ on the surface, and its roots t₁ ≤ t₂
/// when they are real.
fn z_line_hits(e: &Ellipsoid, x: DVec3) -> (f64, Option<(f64, f64)>) {
    let m = quadric(e);
    let d = x - e.centre;
    let md = m * d;
    let qa = m.z_axis.z;
    let qb = md.z;
    let qc = d.dot(md) - 1.0;
    let disc = qb * qb - qa * qc;
    if disc < 0.0 {
        return (disc, None);
    }
    let r = disc.sqrt();
    (disc, Some(((-qb - r) / qa, (-qb + r) / qa)))
}

/// Robustly obscured by `e`: the line crosses `e` over a chord longer than
/// `tol` that starts more than `tol` nearer the observer.
fn robustly_hidden_by(e: &Ellipsoid, x: DVec3, tol: f64) -> bool {
    matches!(z_line_hits(e, x), (_, Some((t1, t2))) if t1 < -tol && t2 - t1 > tol)
}

/// Robustly clear of `e`: the line misses it by a margin, or meets it only
/// more than `tol` behind the point.
fn robustly_clear_of(e: &Ellipsoid, x: DVec3, tol: f64) -> bool {
    match z_line_hits(e, x) {
        (disc, None) => disc < -tol,
        (_, Some((t1, _))) => t1 > tol,
    }
}

/// The world point of drawn picture point `p` on the outline of `e`: on the
/// projection line from the picture point, and on e's contour plane
/// (M(X − u))_z = 0.
fn lift(view: DVec3, e: &Ellipsoid, p: DVec2) -> DVec3 {
    let m = quadric(e);
    let row = DVec3::new(m.x_axis.z, m.y_axis.z, m.z_axis.z); // third row (M symmetric)
    let k = DVec3::new(p.x / view.z, p.y / view.z, 1.0);
    let base = DVec3::new(view.x, view.y, 0.0) - e.centre;
    // X − u = base + k·Z; row·(X − u) = 0.
    let z = -row.dot(base) / row.dot(k);
    DVec3::new(view.x + k.x * z, view.y + k.y * z, z)
}

fn scene() -> impl Strategy<Value = (DVec3, Vec<Ellipsoid>, usize)> {
    let one = (
        (-3.0f64..3.0, -3.0f64..3.0, 15.0f64..30.0),
        (0.3f64..2.5, 0.3f64..2.5, 0.3f64..2.5),
        (0.0f64..TAU, 0.0f64..TAU, 0.0f64..TAU),
    )
        .prop_map(|((x, y, z), (a, b, c), (p, q, r))| {
            ell(
                "e",
                DVec3::new(x, y, z),
                DVec3::new(a, b, c),
                rot(0, p) * rot(1, q) * rot(2, r),
            )
        });
    (
        (-1.0f64..1.0, -1.0f64..1.0, 5.0f64..20.0),
        prop::collection::vec(one, 2..7),
        8usize..100,
    )
        .prop_map(|((x, y, z), es, p)| (DVec3::new(x, y, z), es, p))
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    #[test]
    fn no_drawn_point_is_obscured((view, es, p) in scene()) {
        let f = frame(view, es.clone());
        let r = draw(&f, p);
        let tol = 1e-7;
        let mut drawn = Vec::new();
        for run in &r.drawing.runs {
            let e = &es[run.ellipsoid];
            for q in &run.line.points {
                let x = lift(view, e, *q);
                let d = x - e.centre;
                let on = d.dot(quadric(e) * d) - 1.0;
                prop_assert!(on.abs() < 1e-7, "drawn point not on its ellipsoid ({on})");
                for (j, other) in es.iter().enumerate() {
                    if j != run.ellipsoid {
                        prop_assert!(
                            !robustly_hidden_by(other, x, tol),
                            "point {x:?} of {} drawn but hidden by {j}", run.ellipsoid
                        );
                    }
                }
                drawn.push((run.ellipsoid, *q));
            }
        }
        // Completeness: every sample the ray test finds clearly visible, next
        // to another clearly visible sample, is drawn.
        for (i, e) in es.iter().enumerate() {
            let pts = profile_polygon(e, p).unwrap();
            let clear: Vec<bool> = pts
                .iter()
                .map(|&x| es.iter().enumerate().all(|(j, o)| j == i || robustly_clear_of(o, x, tol)))
                .collect();
            for k in 0..p {
                let neighbour = clear[(k + 1) % p] || clear[(k + p - 1) % p];
                if clear[k] && neighbour {
                    let x = pts[k];
                    let pic = DVec2::new((x.x - view.x) * view.z / x.z, (x.y - view.y) * view.z / x.z);
                    prop_assert!(
                        drawn.iter().any(|(o, q)| *o == i && q.distance(pic) < 1e-9),
                        "visible sample {k} of {i} not drawn"
                    );
                }
            }
        }
        // The pretest only skips pairs that cannot matter.
        let brute = render(&f, &EngineOptions { pretest: false, ..points(p) }).unwrap();
        prop_assert_eq!(&brute.drawing, &r.drawing);
        prop_assert!(r.stats.tests <= brute.stats.tests);
    }
}
