//! The creases (the visible curves where ellipsoids interpenetrate) against
//! closed forms and the independent oracle of tests/util/crease_oracle.rs.

use crate::util::crease_oracle as co;
use crate::util::oracle::{self, Posed};
use crate::util::scene::{self, ell, sphere};

use glam::{DMat3, DVec2, DVec3};
use ovoid::figure::Ellipsoid;
use ovoid::hidden::{EngineOptions, Method, Rendered, Run, RunKind, Sampling, render};
use ovoid::script::{self, Frame};
use proptest::prelude::*;

fn frame(view: DVec3, ellipsoids: Vec<Ellipsoid>) -> Frame {
    scene::frame_at(1, 7, 1, view, ellipsoids)
}

fn opts(tol: f64) -> EngineOptions {
    EngineOptions {
        method: Method::Exact,
        sampling: Sampling::Tolerance(tol),
        pretest: true,
        creases: true,
    }
}

fn draw(f: &Frame, tol: f64) -> Rendered {
    render(f, &opts(tol)).expect("frame draws")
}

fn creases(r: &Rendered) -> Vec<&Run> {
    r.drawing.runs.iter().filter(|r| r.is_crease()).collect()
}

fn turn(a: f64, b: f64, c: f64) -> DMat3 {
    DMat3::from_rotation_x(a) * DMat3::from_rotation_y(b) * DMat3::from_rotation_z(c)
}

/// The eye-coordinate point seen at picture point q on the plane through
/// `p0` with normal `n`.
fn on_plane(q: DVec2, dz: f64, p0: DVec3, n: DVec3) -> DVec3 {
    let r = DVec3::new(q.x / dz, q.y / dz, 1.0);
    r * (n.dot(p0) / n.dot(r))
}

#[test]
fn two_spheres_meet_in_their_circle() {
    // Spheres of radius 1 and 0.8, centres 1.3 apart along a slanted axis,
    // seen off-axis in perspective: every crease point, carried back to the
    // circle's plane, is on the circle (closed form); the visible arc ends
    // where the eye ray grazes one of the spheres; the pair's first sphere
    // carries the run.
    let (r1, r2, d) = (1.0, 0.8, 1.3);
    let axis = DVec3::new(0.8, 0.3, -0.5).normalize();
    let c1 = DVec3::new(0.5, -0.4, 9.0);
    let c2 = c1 + axis * d;
    let (es, view) = two_spheres();
    let f = frame(view, es);
    let r = draw(&f, 1e-4);
    let runs = creases(&r);
    assert_eq!(runs.len(), 1, "{runs:?}");
    assert_eq!(runs[0].ellipsoid, 0);
    assert_eq!(runs[0].kind, RunKind::Crease { with: 1 });
    let a = (d * d + r1 * r1 - r2 * r2) / (2.0 * d);
    let (p0, rho) = (c1 + axis * a, (r1 * r1 - a * a).sqrt());
    let line = &runs[0].line;
    assert!(!line.closed);
    for &q in &line.points {
        let x = on_plane(q, 4.0, p0, axis);
        assert!(((x - p0).length() - rho).abs() < 1e-12, "{q}");
    }
    // The ends: the ray to the end grazes sphere 1 or 2 ((x − c)·x = 0).
    for &q in [line.points[0], *line.points.last().unwrap()].iter() {
        let x = on_plane(q, 4.0, p0, axis);
        let graze = |c: DVec3, r: f64| ((x - c).dot(x) / (x.length() * r)).abs();
        let g = graze(c1, r1).min(graze(c2, r2));
        assert!(g < 1e-9, "end {q} grazes neither sphere ({g})");
    }
    // And the oracle agrees on what is drawn.
    let (posed, truth) = co::truth(&f, 3000, 256);
    co::compare(&r.drawing, &f, &truth, &posed, 2e-3).unwrap();
}

#[test]
fn a_crease_seen_whole_is_one_closed_run() {
    // A small sphere stuck into the front of a large one, seen from the
    // front: the crease circle faces the eye on both, drawn whole.
    let f = frame(
        DVec3::new(0.0, 0.0, 5.0),
        vec![
            sphere("big", 0.0, 0.0, 20.0, 3.0),
            sphere("nub", 0.0, 0.0, 17.2, 0.6),
        ],
    );
    let r = draw(&f, 1e-3);
    let runs = creases(&r);
    assert_eq!(runs.len(), 1);
    assert!(runs[0].line.closed);
    // The circle: the big sphere's points at distance 0.6 from the nub's centre.
    let (d, r1, r2) = (2.8, 3.0, 0.6);
    let a = (d * d + r1 * r1 - r2 * r2) / (2.0 * d);
    let p0 = DVec3::new(0.0, 0.0, 20.0 - a);
    let rho = (r1 * r1 - a * a).sqrt();
    for &q in &runs[0].line.points {
        let x = on_plane(q, 5.0, p0, DVec3::Z);
        assert!(((x - p0).length() - rho).abs() < 1e-12);
    }
    // Points by the chord tolerance: a chord's sagitta on the page
    // (circle of radius R there) is within 1e-3, and twice as many points
    // are not needed.
    let rr = rho * 5.0 / p0.z;
    let need = (std::f64::consts::PI / (1.0 - 1e-3 / rr).acos()).ceil() as usize;
    let n = runs[0].line.points.len();
    assert!(n >= need && n <= 2 * need + 4, "{n} points, {need} needed");
    assert_eq!(r.stats.creases, 1);
    assert_eq!(r.stats.crease_points, n);
}

fn two_spheres() -> (Vec<Ellipsoid>, DVec3) {
    let axis = DVec3::new(0.8, 0.3, -0.5).normalize();
    let c1 = DVec3::new(0.5, -0.4, 9.0);
    let c2 = c1 + axis * 1.3;
    (
        vec![
            sphere("a", c1.x, c1.y, c1.z, 1.0),
            sphere("b", c2.x, c2.y, c2.z, 0.8),
        ],
        DVec3::new(0.0, 0.0, 4.0),
    )
}

#[test]
fn crease_runs_end_on_the_cutting_outline() {
    // The two spheres' visible arc, with a thin rod in front across its
    // middle: the arc is cut in two, and every end of a crease run lies on
    // an outline — the rod's or one of the pair's own — to 1e-6 of the
    // figure's size, two of them on the rod's.
    let (mut es, view) = two_spheres();
    let arc = draw(&frame(view, es.clone()), 1e-4);
    let pts = &creases(&arc)[0].line.points;
    let mid = pts[pts.len() / 2];
    let ray = DVec3::new(mid.x / view.z, mid.y / view.z, 1.0);
    es.push(ell(
        "rod",
        ray * 6.0,
        DVec3::new(0.03, 0.3, 0.03),
        turn(0.3, 0.2, 0.4),
    ));
    let f = frame(view, es);
    let r = draw(&f, 1e-4);
    let runs = creases(&r);
    assert_eq!(runs.len(), 2, "{runs:?}");
    let posed: Vec<Posed> = f.ellipsoids.iter().map(|e| Posed::new(e, f.view)).collect();
    let size = oracle::extent(&f);
    let mut on_rod = 0;
    for run in &runs {
        let pts = &run.line.points;
        assert!(!run.line.closed);
        for q in [pts[0], pts[pts.len() - 1]] {
            let dist: Vec<f64> = posed
                .iter()
                .map(|p| co::outline_distance(p, q, f.view.z))
                .collect();
            let best = dist.iter().copied().fold(f64::INFINITY, f64::min);
            assert!(
                best < 1e-6 * size,
                "end {q} is {} from every outline",
                best / size
            );
            on_rod += usize::from(dist[2] < 1e-6 * size);
        }
    }
    assert_eq!(on_rod, 2, "the rod cuts the arc at two ends");
    let (posed, truth) = co::truth(&f, 3000, 256);
    co::compare(&r.drawing, &f, &truth, &posed, 2e-3 * size).unwrap();
}

#[test]
fn no_crease_where_the_surfaces_do_not_cross() {
    let view = DVec3::new(0.0, 0.0, 3.0);
    let cases: Vec<(&str, Vec<Ellipsoid>)> = vec![
        (
            "apart",
            vec![
                sphere("a", 0.0, 0.0, 10.0, 1.0),
                sphere("b", 2.5, 0.0, 10.0, 1.0),
            ],
        ),
        (
            "touching at a point",
            vec![
                sphere("a", 0.0, 0.0, 10.0, 1.0),
                sphere("b", 2.0, 0.0, 10.0, 1.0),
            ],
        ),
        (
            "one inside the other",
            vec![
                sphere("a", 0.0, 0.0, 10.0, 2.0),
                sphere("b", 0.3, 0.2, 10.1, 0.7),
            ],
        ),
        (
            "touching inside",
            vec![
                sphere("a", 0.0, 0.0, 10.0, 2.0),
                sphere("b", 1.0, 0.0, 10.0, 1.0),
            ],
        ),
        (
            "the same ellipsoid twice",
            vec![
                ell(
                    "a",
                    DVec3::new(0.1, 0.0, 10.0),
                    DVec3::new(1.0, 2.0, 0.5),
                    turn(0.3, 0.2, 0.1),
                ),
                ell(
                    "b",
                    DVec3::new(0.1, 0.0, 10.0),
                    DVec3::new(1.0, 2.0, 0.5),
                    turn(0.3, 0.2, 0.1),
                ),
            ],
        ),
        (
            "touching along a circle",
            vec![
                ell(
                    "a",
                    DVec3::new(0.0, 0.0, 10.0),
                    DVec3::new(2.0, 1.0, 1.0),
                    DMat3::IDENTITY,
                ),
                sphere("b", 0.0, 0.0, 10.0, 1.0),
            ],
        ),
    ];
    for (what, es) in cases {
        let r = draw(&frame(view, es), 1e-3);
        assert!(creases(&r).is_empty(), "{what}: {:?}", creases(&r));
        assert!(!r.drawing.runs.is_empty(), "{what}: the outlines are drawn");
    }
}

#[test]
fn a_thin_sliver_gives_its_small_circle() {
    // Spheres just overlapping (centres 2 − 1e-6 apart): the crease circle
    // has radius ≈ 1e-3; seen from level with it (else one sphere's back
    // hides it all), its near half is drawn, on the closed form's circle.
    let d = 2.0 - 1e-6;
    let f = frame(
        DVec3::new(-0.3, 1.0, 3.0),
        vec![
            sphere("a", -0.3, 0.0, 10.0, 1.0),
            sphere("b", -0.3, d, 10.0, 1.0),
        ],
    );
    let r = draw(&f, 1e-6);
    let runs = creases(&r);
    assert!(!runs.is_empty(), "no crease for the sliver");
    // On both spheres (the ray through each point meets the first where
    // it is on the second, to 1e-9), at the circle's radius √(1 − (d/2)²).
    let posed: Vec<Posed> = f.ellipsoids.iter().map(|e| Posed::new(e, f.view)).collect();
    let rho = (1.0 - d * d / 4.0).sqrt();
    let centre = (posed[0].c + posed[1].c) / 2.0;
    for run in &runs {
        for &q in &run.line.points {
            let x = co::unproject(&posed, 0, 1, q, f.view.z).expect("on the first");
            assert!(posed[1].value(x).abs() < 1e-9, "{q}");
            assert!(((x - centre).length() - rho).abs() < 1e-6 * rho, "{q}");
        }
    }
}

#[test]
fn crossing_equal_tubes_do_not_hang() {
    // Two prolate ellipsoids of equal thickness crossing at right angles:
    // the curve is two ellipses through two common points (a singular
    // curve). Nothing panics or hangs; what is drawn lies on both surfaces.
    let f = frame(
        DVec3::new(0.2, 0.1, 3.0),
        vec![
            ell(
                "a",
                DVec3::new(0.0, 0.0, 10.0),
                DVec3::new(2.0, 0.5, 0.5),
                turn(0.4, 0.0, 0.0),
            ),
            ell(
                "b",
                DVec3::new(0.0, 0.0, 10.0),
                DVec3::new(0.5, 2.0, 0.5),
                turn(0.4, 0.0, 0.0),
            ),
        ],
    );
    let r = draw(&f, 1e-3);
    let posed: Vec<Posed> = f.ellipsoids.iter().map(|e| Posed::new(e, f.view)).collect();
    for run in creases(&r) {
        for &q in &run.line.points {
            let x = co::unproject(&posed, 0, 1, q, f.view.z).expect("on the first");
            assert!(posed[1].value(x).abs() < 1e-6, "{q}");
        }
    }
    assert!(!creases(&r).is_empty());
}

#[test]
fn no_creases_when_asked_or_by_the_1974_method() {
    let es = vec![
        sphere("a", 0.0, 0.0, 10.0, 1.0),
        sphere("b", 1.2, 0.0, 10.0, 1.0),
    ];
    let f = frame(DVec3::new(0.0, 0.0, 3.0), es);
    assert!(!creases(&draw(&f, 1e-3)).is_empty());
    let off = render(
        &f,
        &EngineOptions {
            creases: false,
            ..opts(1e-3)
        },
    )
    .unwrap();
    assert!(creases(&off).is_empty());
    let old = render(
        &f,
        &EngineOptions {
            method: Method::Report1974,
            sampling: Sampling::Points(64),
            ..EngineOptions::default()
        },
    )
    .unwrap();
    assert!(creases(&old).is_empty());
    assert_eq!(off.stats.creases, 0);
}

#[test]
fn every_bundled_deck_draws_its_creases() {
    // Every frame of a sample of each deck draws (no panic, finite points);
    // decks whose figures interpenetrate at the joints have creases, each
    // run carrying the first of its pair.
    for path in crate::util::decks() {
        let deck = ovoid::deck::parse_file(&path).expect("deck parses");
        let total = script::frames(&deck).expect("deck runs").count();
        let step = total.div_ceil(6).max(1);
        let mut with_creases = 0;
        for frame in script::frames(&deck).expect("deck runs") {
            let frame = frame.expect("frame poses");
            if (frame.index - 1) % step != 0 {
                continue;
            }
            let r = render(&frame, &opts(1e-3 * oracle::extent(&frame))).expect("draws");
            for run in creases(&r) {
                assert!(run.line.points.iter().all(|p| p.is_finite()));
                let RunKind::Crease { with } = run.kind else {
                    unreachable!()
                };
                assert!(run.ellipsoid < with && with < frame.ellipsoids.len());
            }
            with_creases += usize::from(r.stats.creases > 0);
        }
        assert!(
            with_creases > 0,
            "{}: no frame has a crease",
            path.display()
        );
    }
}

#[test]
fn a_deck_frame_matches_the_oracle() {
    // The first frame of the walk: every crease against the oracle.
    let path = crate::util::repo().join("decks/walk.deck");
    let deck = ovoid::deck::parse_file(&path).expect("deck parses");
    let frame = script::frames(&deck).unwrap().next().unwrap().unwrap();
    let size = oracle::extent(&frame);
    let r = draw(&frame, 1e-4 * size);
    assert!(r.stats.creases >= 5, "{} creases", r.stats.creases);
    let (posed, truth) = co::truth(&frame, 1500, 128);
    co::compare(&r.drawing, &frame, &truth, &posed, 3e-3 * size).unwrap();
}

fn ellipsoid() -> impl Strategy<Value = Ellipsoid> {
    (
        (-1.2f64..1.2, -1.2f64..1.2, 8.0f64..11.0),
        (0.4f64..1.6, 0.4f64..1.6, 0.4f64..1.6),
        (0.0f64..6.3, 0.0f64..6.3, 0.0f64..6.3),
    )
        .prop_map(|((x, y, z), (a, b, c), (r, s, t))| {
            ell("e", DVec3::new(x, y, z), DVec3::new(a, b, c), turn(r, s, t))
        })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, .. ProptestConfig::default() })]

    #[test]
    fn random_interpenetrating_scenes_match_the_oracle(
        es in prop::collection::vec(ellipsoid(), 2..5),
        dx in -1.0f64..1.0,
        dy in -1.0f64..1.0,
        dz in 1.0f64..6.0,
    ) {
        let f = frame(DVec3::new(dx, dy, dz), es);
        let size = oracle::extent(&f);
        let r = draw(&f, 1e-4 * size);
        let (posed, truth) = co::truth(&f, 2000, 160);
        if let Err(e) = co::compare(&r.drawing, &f, &truth, &posed, 3e-3 * size) {
            return Err(TestCaseError::fail(e));
        }
    }
}
