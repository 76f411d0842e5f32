//! The figure model and the report's actions, against hand-computed poses.

use glam::{DMat3, DVec3};
use ovoid::deck::{Axis, Deck, EllipsoidCard, JointCard, Span};
use ovoid::figure::{ActionError, Figure, FigureError};
use proptest::prelude::*;

use crate::util::{assert_mentions, span_in, v3 as v};

const EPS: f64 = 1e-12;

fn span(line: u32) -> Span {
    span_in("fig.deck", line)
}

type JointSpec<'a> = (&'a str, usize, DVec3, usize, DVec3);

/// A deck from (name, axes) and (name, e1, offset1, e2, offset2); cards on
/// consecutive lines starting at line 1.
fn deck(ells: &[(&str, DVec3)], joints: &[JointSpec<'_>]) -> Deck {
    let mut line = 0;
    let ellipsoids = ells
        .iter()
        .map(|&(name, axes)| {
            line += 1;
            EllipsoidCard {
                name: name.into(),
                axes,
                span: span(line),
            }
        })
        .collect();
    let joints = joints
        .iter()
        .map(|&(name, a, oa, b, ob)| {
            line += 1;
            JointCard {
                name: name.into(),
                ellipsoids: [a, b],
                offsets: [oa, ob],
                span: span(line),
            }
        })
        .collect();
    Deck {
        ellipsoids,
        joints,
        actions: Vec::new(),
    }
}

/// body(0) – hip – thigh(1) – knee – shin(2) – ankle – foot(4), and
/// arm(3) on body at the shoulder (the shoulder card names the arm first).
///
/// Placed: body (0,0,0), hip (0,-2,0), thigh (0,-3,0), knee (0,-4,0),
/// shin (0,-5,0), ankle (0,-6,0), foot (0,-6,0.8), shoulder (1,1,0), arm (1,0,0).
fn leg_deck() -> Deck {
    deck(
        &[
            ("body", v(1.0, 2.0, 0.5)),
            ("thigh", v(0.5, 1.0, 0.5)),
            ("shin", v(0.4, 1.0, 0.4)),
            ("arm", v(0.3, 1.0, 0.3)),
            ("foot", v(0.3, 0.2, 1.0)),
        ],
        &[
            ("hip", 0, v(0.0, -2.0, 0.0), 1, v(0.0, 1.0, 0.0)),
            ("knee", 1, v(0.0, -1.0, 0.0), 2, v(0.0, 1.0, 0.0)),
            ("shoulder", 3, v(0.0, 1.0, 0.0), 0, v(1.0, 1.0, 0.0)),
            ("ankle", 2, v(0.0, -1.0, 0.0), 4, v(0.0, 0.0, -0.8)),
        ],
    )
}

const BODY: usize = 0;
const THIGH: usize = 1;
const SHIN: usize = 2;
const ARM: usize = 3;
const FOOT: usize = 4;
const HIP: usize = 0;
const KNEE: usize = 1;
const SHOULDER: usize = 2;
const ANKLE: usize = 3;

fn rows(r: [[f64; 3]; 3]) -> DMat3 {
    DMat3::from_cols_array_2d(&r).transpose()
}

#[track_caller]
fn close(a: DVec3, b: DVec3) {
    assert!((a - b).length() < EPS, "{a} != {b}");
}

#[track_caller]
fn close_m(a: DMat3, b: DMat3) {
    assert!(a.abs_diff_eq(b, EPS), "{a} != {b}");
}

/// Each of `got` [`close`] to the `want` in its place.
fn all_close(got: Vec<DVec3>, want: impl IntoIterator<Item = DVec3>) {
    for (got, want) in got.into_iter().zip(want) {
        close(got, want);
    }
}

fn centres(f: &Figure) -> Vec<DVec3> {
    f.ellipsoids().iter().map(|e| e.centre).collect()
}

fn positions(f: &Figure) -> Vec<DVec3> {
    f.joints().iter().map(|j| j.position).collect()
}

#[test]
fn placing_through_the_joints() {
    let f = Figure::new(&leg_deck()).unwrap();
    let want_c = [
        v(0.0, 0.0, 0.0),
        v(0.0, -3.0, 0.0),
        v(0.0, -5.0, 0.0),
        v(1.0, 0.0, 0.0),
        v(0.0, -6.0, 0.8),
    ];
    all_close(centres(&f), want_c);
    let want_j = [
        v(0.0, -2.0, 0.0),
        v(0.0, -4.0, 0.0),
        v(1.0, 1.0, 0.0),
        v(0.0, -6.0, 0.0),
    ];
    all_close(positions(&f), want_j);
    assert!(f.ellipsoids().iter().all(|e| e.rotation == DMat3::IDENTITY));
    assert_eq!(f.ellipsoids()[FOOT].axes, v(0.3, 0.2, 1.0));
    assert_eq!(f.joints()[SHOULDER].ellipsoids, [ARM, BODY]);
}

#[test]
fn shift_moves_centres_and_joints_only() {
    let mut f = Figure::new(&leg_deck()).unwrap();
    f.shift(v(1.0, 2.0, 3.0)).unwrap();
    close(f.ellipsoids()[BODY].centre, v(1.0, 2.0, 3.0));
    close(f.ellipsoids()[FOOT].centre, v(1.0, -4.0, 3.8));
    close(f.joints()[SHOULDER].position, v(2.0, 3.0, 3.0));
    close(f.joints()[ANKLE].position, v(1.0, -4.0, 3.0));
    assert!(f.ellipsoids().iter().all(|e| e.rotation == DMat3::IDENTITY));
}

// Hand-derived quarter turns about a point p, r = x − p:
//   x: (rx, ry, rz) → (rx, −rz, ry); body axes: x → x, y → +z, z → −y.
//   y: (rx, ry, rz) → (rz, ry, −rx); body axes: x → −z, y → y, z → +x.
//   z: (rx, ry, rz) → (−ry, rx, rz); body axes: x → +y, y → −x, z → z.
// R's rows are the body axes in world coordinates.

#[test]
fn rotate_90_about_x_through_a_point() {
    let mut f = Figure::new(&leg_deck()).unwrap();
    f.rotate(90.0, Axis::X, v(0.0, -4.0, 0.0)).unwrap();
    // shin (0,-5,0): r = (0,-1,0) → (0,0,-1).
    close(f.ellipsoids()[SHIN].centre, v(0.0, -4.0, -1.0));
    // foot (0,-6,0.8): r = (0,-2,0.8) → (0,-0.8,-2).
    close(f.ellipsoids()[FOOT].centre, v(0.0, -4.8, -2.0));
    // body (0,0,0): r = (0,4,0) → (0,0,4).
    close(f.ellipsoids()[BODY].centre, v(0.0, -4.0, 4.0));
    close(f.joints()[KNEE].position, v(0.0, -4.0, 0.0));
    close(f.joints()[SHOULDER].position, v(1.0, -4.0, 5.0));
    let r = rows([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]]);
    for e in f.ellipsoids() {
        close_m(e.rotation, r);
    }
}

#[test]
fn rotate_90_about_y_through_a_point() {
    let mut f = Figure::new(&leg_deck()).unwrap();
    f.rotate(90.0, Axis::Y, v(1.0, 0.0, 0.0)).unwrap();
    // body (0,0,0): r = (-1,0,0) → (0,0,1).
    close(f.ellipsoids()[BODY].centre, v(1.0, 0.0, 1.0));
    // arm (1,0,0) is on the line.
    close(f.ellipsoids()[ARM].centre, v(1.0, 0.0, 0.0));
    // foot (0,-6,0.8): r = (-1,-6,0.8) → (0.8,-6,1).
    close(f.ellipsoids()[FOOT].centre, v(1.8, -6.0, 1.0));
    // shoulder (1,1,0): r = (0,1,0) stays.
    close(f.joints()[SHOULDER].position, v(1.0, 1.0, 0.0));
    let r = rows([[0.0, 0.0, -1.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]]);
    for e in f.ellipsoids() {
        close_m(e.rotation, r);
    }
}

#[test]
fn rotate_90_about_z_through_a_point() {
    let mut f = Figure::new(&leg_deck()).unwrap();
    f.rotate(90.0, Axis::Z, v(0.0, -2.0, 0.0)).unwrap();
    // body (0,0,0): r = (0,2,0) → (-2,0,0).
    close(f.ellipsoids()[BODY].centre, v(-2.0, -2.0, 0.0));
    // arm (1,0,0): r = (1,2,0) → (-2,1,0).
    close(f.ellipsoids()[ARM].centre, v(-2.0, -1.0, 0.0));
    // foot (0,-6,0.8): r = (0,-4,0.8) → (4,0,0.8).
    close(f.ellipsoids()[FOOT].centre, v(4.0, -2.0, 0.8));
    close(f.joints()[HIP].position, v(0.0, -2.0, 0.0));
    let r = rows([[0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]);
    for e in f.ellipsoids() {
        close_m(e.rotation, r);
    }
}

#[test]
fn rotate_about_an_ellipsoid_centre() {
    // About the thigh's centre (0,-3,0), 90° about z.
    let mut f = Figure::new(&leg_deck()).unwrap();
    f.rotate_about_ellipsoid(90.0, Axis::Z, THIGH).unwrap();
    close(f.ellipsoids()[THIGH].centre, v(0.0, -3.0, 0.0));
    // body: r = (0,3,0) → (-3,0,0); shin: r = (0,-2,0) → (2,0,0).
    close(f.ellipsoids()[BODY].centre, v(-3.0, -3.0, 0.0));
    close(f.ellipsoids()[SHIN].centre, v(2.0, -3.0, 0.0));
    // knee: r = (0,-1,0) → (1,0,0).
    close(f.joints()[KNEE].position, v(1.0, -3.0, 0.0));
    close_m(
        f.ellipsoids()[THIGH].rotation,
        rows([[0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]),
    );
    // 90° about x about the shin's centre (0,-5,0): foot r = (0,-1,0.8) → (0,-0.8,-1).
    let mut g = Figure::new(&leg_deck()).unwrap();
    g.rotate_about_ellipsoid(90.0, Axis::X, SHIN).unwrap();
    close(g.ellipsoids()[FOOT].centre, v(0.0, -5.8, -1.0));
    close(g.ellipsoids()[SHIN].centre, v(0.0, -5.0, 0.0));
    close_m(
        g.ellipsoids()[SHIN].rotation,
        rows([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]]),
    );
    // 90° about y about the arm's centre (1,0,0): body r = (-1,0,0) → (0,0,1).
    let mut h = Figure::new(&leg_deck()).unwrap();
    h.rotate_about_ellipsoid(90.0, Axis::Y, ARM).unwrap();
    close(h.ellipsoids()[BODY].centre, v(1.0, 0.0, 1.0));
    close_m(
        h.ellipsoids()[ARM].rotation,
        rows([[0.0, 0.0, -1.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0]]),
    );
    assert!(matches!(
        h.rotate_about_ellipsoid(10.0, Axis::Y, 9),
        Err(ActionError::NoSuchEllipsoid { index: 9, .. })
    ));
}

#[test]
fn rotations_compose_and_undo() {
    // 30° then −30°, and four quarter turns, bring everything back.
    let mut f = Figure::new(&leg_deck()).unwrap();
    f.rotate(30.0, Axis::X, v(0.3, 0.2, 0.1)).unwrap();
    f.rotate(-30.0, Axis::X, v(0.3, 0.2, 0.1)).unwrap();
    for _ in 0..4 {
        f.rotate(90.0, Axis::Y, v(5.0, 0.0, 0.0)).unwrap();
    }
    let start = centres(&Figure::new(&leg_deck()).unwrap());
    for (e, c) in f.ellipsoids().iter().zip(start) {
        close_m(e.rotation, DMat3::IDENTITY);
        close(e.centre, c);
    }
}

fn single(axes: DVec3) -> Figure {
    Figure::new(&deck(&[("e", axes)], &[])).unwrap()
}

#[test]
fn ground_unrotated_and_rotated() {
    let axes = v(1.0, 2.0, 3.0);
    let mut f = single(axes);
    f.ground().unwrap();
    close(f.ellipsoids()[0].centre, v(0.0, 2.0, 0.0));

    // 90° about z: the body x axis is vertical; lowest point u_y − v1.
    let mut f = single(axes);
    f.rotate(90.0, Axis::Z, DVec3::ZERO).unwrap();
    assert!((f.ellipsoids()[0].lowest_y() - (-1.0)).abs() < EPS);
    f.ground().unwrap();
    close(f.ellipsoids()[0].centre, v(0.0, 1.0, 0.0));

    // 90° about x: the body z axis is vertical; u_y − v3.
    let mut f = single(axes);
    f.rotate(90.0, Axis::X, DVec3::ZERO).unwrap();
    f.ground().unwrap();
    close(f.ellipsoids()[0].centre, v(0.0, 3.0, 0.0));

    // 45° about z: √((v1² + v2²)/2) = √2.5.
    let mut f = single(axes);
    f.rotate(45.0, Axis::Z, DVec3::ZERO).unwrap();
    f.ground().unwrap();
    close(f.ellipsoids()[0].centre, v(0.0, 2.5f64.sqrt(), 0.0));

    // 45° about x: √((v2² + v3²)/2) = √6.5.
    let mut f = single(axes);
    f.rotate(45.0, Axis::X, DVec3::ZERO).unwrap();
    f.ground().unwrap();
    close(f.ellipsoids()[0].centre, v(0.0, 6.5f64.sqrt(), 0.0));

    // 90° about y leaves y alone.
    let mut f = single(axes);
    f.rotate(90.0, Axis::Y, DVec3::ZERO).unwrap();
    f.ground().unwrap();
    close(f.ellipsoids()[0].centre, v(0.0, 2.0, 0.0));

    // The whole figure: the foot is lowest, bottom at -6 - 0.2.
    let mut f = Figure::new(&leg_deck()).unwrap();
    f.ground().unwrap();
    close(f.ellipsoids()[FOOT].centre, v(0.0, 0.2, 0.8));
    close(f.ellipsoids()[BODY].centre, v(0.0, 6.2, 0.0));
    close(f.joints()[HIP].position, v(0.0, 4.2, 0.0));
}

#[test]
fn grow_scales_about_the_origin_then_grounds() {
    let d = deck(
        &[("body", v(1.0, 2.0, 0.5)), ("thigh", v(0.5, 1.0, 0.5))],
        &[("hip", 0, v(0.0, -2.0, 0.0), 1, v(0.0, 1.0, 0.0))],
    );
    let mut f = Figure::new(&d).unwrap();
    f.shift(v(1.0, 0.0, 0.0)).unwrap();
    f.grow(2.0).unwrap();
    // ×2: body (2,0,0) axes (2,4,1); thigh (2,-6,0) axes (1,2,1); hip (2,-4,0).
    // Lowest: thigh at -6 - 2 = -8, so everything goes up by 8.
    assert_eq!(f.ellipsoids()[0].axes, v(2.0, 4.0, 1.0));
    assert_eq!(f.ellipsoids()[1].axes, v(1.0, 2.0, 1.0));
    close(f.ellipsoids()[0].centre, v(2.0, 8.0, 0.0));
    close(f.ellipsoids()[1].centre, v(2.0, 2.0, 0.0));
    close(f.joints()[0].position, v(2.0, 4.0, 0.0));
    assert!(matches!(f.grow(0.0), Err(ActionError::BadFactor { .. })));
    assert!(matches!(f.grow(-1.0), Err(ActionError::BadFactor { .. })));
    assert!(matches!(
        f.grow(f64::NAN),
        Err(ActionError::BadFactor { .. })
    ));
}

#[test]
fn bend_swings_the_far_side() {
    // bend knee thigh 90 x: shin and foot swing about the knee (0,-4,0).
    let mut f = Figure::new(&leg_deck()).unwrap();
    assert_eq!(f.moving_ellipsoids(KNEE, THIGH).unwrap(), vec![SHIN, FOOT]);
    f.bend(KNEE, THIGH, 90.0, Axis::X).unwrap();
    // Before grounding: shin (0,-4,-1), ankle (0,-4,-2), foot (0,-4.8,-2).
    // Bottoms: body -2, thigh -4, arm -1, shin -4 - 0.4 (its z axis is now
    // vertical), foot -4.8 - 1 = -5.8 (likewise). Ground lifts by 5.8.
    let up = v(0.0, 5.8, 0.0);
    close(f.ellipsoids()[SHIN].centre, v(0.0, -4.0, -1.0) + up);
    close(f.ellipsoids()[FOOT].centre, v(0.0, -4.8, -2.0) + up);
    close(f.joints()[ANKLE].position, v(0.0, -4.0, -2.0) + up);
    // The knee and the thigh side stay (up to the grounding shift).
    close(f.joints()[KNEE].position, v(0.0, -4.0, 0.0) + up);
    close(f.ellipsoids()[BODY].centre, up);
    close(f.ellipsoids()[THIGH].centre, v(0.0, -3.0, 0.0) + up);
    close(f.ellipsoids()[ARM].centre, v(1.0, 0.0, 0.0) + up);
    close(f.joints()[HIP].position, v(0.0, -2.0, 0.0) + up);
    close(f.joints()[SHOULDER].position, v(1.0, 1.0, 0.0) + up);
    let turned = rows([[1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, -1.0, 0.0]]);
    for (i, e) in f.ellipsoids().iter().enumerate() {
        let want = if i == SHIN || i == FOOT {
            turned
        } else {
            DMat3::IDENTITY
        };
        close_m(e.rotation, want);
    }
}

#[test]
fn bend_keeping_the_other_side_still() {
    // bend knee shin 90 x: body, thigh, arm (and hip, shoulder) swing.
    let mut f = Figure::new(&leg_deck()).unwrap();
    assert_eq!(
        f.moving_ellipsoids(KNEE, SHIN).unwrap(),
        vec![BODY, THIGH, ARM]
    );
    f.bend(KNEE, SHIN, 90.0, Axis::X).unwrap();
    // Before grounding: body (0,-4,4), thigh (0,-4,1), arm (1,-4,4),
    // hip (0,-4,2), shoulder (1,-4,5). Bottoms: body -4.5, thigh -4.5,
    // arm -4.3, shin -6, foot -6.2. Ground lifts by 6.2.
    let up = v(0.0, 6.2, 0.0);
    close(f.ellipsoids()[BODY].centre, v(0.0, -4.0, 4.0) + up);
    close(f.ellipsoids()[THIGH].centre, v(0.0, -4.0, 1.0) + up);
    close(f.ellipsoids()[ARM].centre, v(1.0, -4.0, 4.0) + up);
    close(f.joints()[HIP].position, v(0.0, -4.0, 2.0) + up);
    close(f.joints()[SHOULDER].position, v(1.0, -4.0, 5.0) + up);
    close(f.joints()[KNEE].position, v(0.0, -4.0, 0.0) + up);
    close(f.ellipsoids()[SHIN].centre, v(0.0, -5.0, 0.0) + up);
    close(f.ellipsoids()[FOOT].centre, v(0.0, -6.0, 0.8) + up);
    close(f.joints()[ANKLE].position, v(0.0, -6.0, 0.0) + up);
    assert_eq!(f.ellipsoids()[SHIN].rotation, DMat3::IDENTITY);
    assert_eq!(f.ellipsoids()[FOOT].rotation, DMat3::IDENTITY);
}

#[test]
fn bend_partitions_a_branching_tree() {
    let f = Figure::new(&leg_deck()).unwrap();
    assert_eq!(f.moving_ellipsoids(SHOULDER, BODY).unwrap(), vec![ARM]);
    assert_eq!(
        f.moving_ellipsoids(SHOULDER, ARM).unwrap(),
        vec![BODY, THIGH, SHIN, FOOT]
    );
    assert_eq!(
        f.moving_ellipsoids(HIP, BODY).unwrap(),
        vec![THIGH, SHIN, FOOT]
    );
    assert_eq!(f.moving_ellipsoids(HIP, THIGH).unwrap(), vec![BODY, ARM]);
    assert_eq!(
        f.moving_ellipsoids(ANKLE, FOOT).unwrap(),
        vec![BODY, THIGH, SHIN, ARM]
    );
    assert_eq!(f.moving_ellipsoids(ANKLE, SHIN).unwrap(), vec![FOOT]);

    // bend shoulder body 90 z: only the arm turns, about (1,1,0):
    // arm r = (0,-1,0) → (1,0,0), so (2,1,0); the foot stays lowest (-6.2).
    let mut g = f.clone();
    g.bend(SHOULDER, BODY, 90.0, Axis::Z).unwrap();
    let up = v(0.0, 6.2, 0.0);
    close(g.ellipsoids()[ARM].centre, v(2.0, 1.0, 0.0) + up);
    close(g.ellipsoids()[BODY].centre, up);
    close(g.joints()[SHOULDER].position, v(1.0, 1.0, 0.0) + up);
    close(g.joints()[HIP].position, v(0.0, -2.0, 0.0) + up);

    let err = f.clone().bend(KNEE, BODY, 10.0, Axis::X).unwrap_err();
    assert!(matches!(err, ActionError::NotOnJoint { .. }));
    let msg = err.to_string();
    assert_mentions(&msg, &["`body`", "`thigh`", "`shin`"]);
    assert!(matches!(
        f.clone().bend(7, BODY, 10.0, Axis::X),
        Err(ActionError::NoSuchJoint { index: 7, .. })
    ));
}

#[test]
fn unreached_ellipsoid_names_its_card() {
    let one = v(1.0, 1.0, 1.0);
    let d = deck(
        &[("a", one), ("b", one), ("c", one)],
        &[("j", 0, v(0.0, 1.0, 0.0), 1, v(0.0, -1.0, 0.0))],
    );
    let err = Figure::new(&d).unwrap_err();
    match &err {
        FigureError::Unreached {
            ellipsoid,
            first,
            others,
        } => {
            assert_eq!(ellipsoid.name, "c");
            assert_eq!(ellipsoid.span, span(3));
            assert_eq!(first.name, "a");
            assert!(others.is_empty());
        }
        other => panic!("wrong error {other:?}"),
    }
    let msg = err.to_string();
    assert!(
        msg.starts_with("fig.deck:3:1: error: ellipsoid `c`"),
        "{msg}"
    );
    assert!(msg.contains("fig.deck:1:1"), "{msg}");

    // No joints at all: every ellipsoid but the first is unreached.
    let d = deck(&[("a", one), ("b", one), ("c", one)], &[]);
    let msg = Figure::new(&d).unwrap_err().to_string();
    assert!(
        msg.starts_with("fig.deck:2:1: error: ellipsoid `b`"),
        "{msg}"
    );
    assert!(msg.contains("`c` (fig.deck:3:1)"), "{msg}");
}

#[test]
fn loop_of_joints_names_the_cards() {
    let one = v(1.0, 1.0, 1.0);
    let d = deck(
        &[("a", one), ("b", one), ("c", one), ("d", one)],
        &[
            ("ab", 0, v(0.0, 1.0, 0.0), 1, v(0.0, -1.0, 0.0)),
            ("bc", 1, v(0.0, 1.0, 0.0), 2, v(0.0, -1.0, 0.0)),
            ("cd", 2, v(0.0, 1.0, 0.0), 3, v(0.0, -1.0, 0.0)),
            ("da", 3, v(0.0, 1.0, 0.0), 0, v(0.0, -1.0, 0.0)),
        ],
    );
    let err = Figure::new(&d).unwrap_err();
    match &err {
        FigureError::Loop { joint, ends, path } => {
            assert_eq!(joint.name, "da");
            assert_eq!(joint.span, span(8));
            assert_eq!([ends[0].name.as_str(), ends[1].name.as_str()], ["d", "a"]);
            let names: Vec<_> = path.iter().map(|c| c.name.as_str()).collect();
            assert_eq!(names, ["cd", "bc", "ab"]);
        }
        other => panic!("wrong error {other:?}"),
    }
    let msg = err.to_string();
    assert!(msg.starts_with("fig.deck:8:1: error: joint `da`"), "{msg}");
    assert!(msg.contains("`ab` (fig.deck:5:1)"), "{msg}");

    // Two joints between the same pair.
    let d = deck(
        &[("a", one), ("b", one)],
        &[
            ("j1", 0, v(0.0, 1.0, 0.0), 1, v(0.0, -1.0, 0.0)),
            ("j2", 1, v(1.0, 0.0, 0.0), 0, v(-1.0, 0.0, 0.0)),
        ],
    );
    let msg = Figure::new(&d).unwrap_err().to_string();
    assert!(msg.starts_with("fig.deck:4:1: error: joint `j2`"), "{msg}");

    // A joint from an ellipsoid to itself.
    let d = deck(
        &[("a", one)],
        &[("j", 0, v(0.0, 1.0, 0.0), 0, v(0.0, -1.0, 0.0))],
    );
    let err = Figure::new(&d).unwrap_err();
    assert!(matches!(err, FigureError::SelfJoint { .. }), "{err:?}");
    assert!(err.to_string().starts_with("fig.deck:2:1: error:"));
}

#[test]
fn bad_numbers_are_errors_not_nans() {
    let d = deck(&[("a", v(1.0, 0.0, 1.0))], &[]);
    let err = Figure::new(&d).unwrap_err();
    assert!(
        err.to_string()
            .starts_with("fig.deck:1:1: error: ellipsoid `a`")
    );

    let one = v(1.0, 1.0, 1.0);
    let d = deck(
        &[("a", one), ("b", one)],
        &[("j", 0, v(f64::MAX, 0.0, 0.0), 1, v(-f64::MAX, 0.0, 0.0))],
    );
    assert!(matches!(
        Figure::new(&d),
        Err(FigureError::NonFinite { .. })
    ));

    let mut f = Figure::new(&leg_deck()).unwrap();
    f.shift(v(1e308, 0.0, 0.0)).unwrap();
    assert!(matches!(
        f.shift(v(1e308, 0.0, 0.0)),
        Err(ActionError::NonFinite { .. })
    ));
    let mut f = Figure::new(&leg_deck()).unwrap();
    assert!(f.rotate(f64::NAN, Axis::X, DVec3::ZERO).is_err());
    assert!(f.rotate(f64::INFINITY, Axis::X, DVec3::ZERO).is_err());
    assert!(f.rotate(10.0, Axis::X, v(f64::NAN, 0.0, 0.0)).is_err());
    assert!(f.bend(KNEE, THIGH, f64::NAN, Axis::X).is_err());
    assert!(f.shift(v(0.0, f64::INFINITY, 0.0)).is_err());
    let mut f = Figure::new(&leg_deck()).unwrap();
    assert!(f.grow(1e308).is_err());
}

/// Unit vectors on a latitude/longitude grid.
fn sphere(n: usize) -> Vec<DVec3> {
    let mut out = Vec::with_capacity((n + 1) * 2 * n);
    for i in 0..=n {
        let theta = std::f64::consts::PI * i as f64 / n as f64;
        for k in 0..2 * n {
            let phi = std::f64::consts::PI * k as f64 / n as f64;
            out.push(v(
                theta.sin() * phi.cos(),
                theta.cos(),
                theta.sin() * phi.sin(),
            ));
        }
    }
    out
}

fn axis_of(i: u8) -> Axis {
    match i % 3 {
        0 => Axis::X,
        1 => Axis::Y,
        _ => Axis::Z,
    }
}

fn turns() -> impl Strategy<Value = Vec<(f64, u8)>> {
    prop::collection::vec((-360.0..360.0f64, 0u8..3), 1..5)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    /// After `ground`, the lowest sampled surface point of all ellipsoids is
    /// at y = 0 within sampling error, and none is below it. Surface points
    /// are computed here from the parametrisation x = u + Rᵀ diag(v) s of the
    /// surface equation, independently of the code's lowest-point formula.
    #[test]
    fn ground_touches_y0(
        bends in turns(),
        spins in turns(),
        axes in prop::collection::vec((0.1..3.0f64, 0.1..3.0f64, 0.1..3.0f64), 5),
    ) {
        let mut d = leg_deck();
        for (card, (a, b, c)) in d.ellipsoids.iter_mut().zip(axes) {
            card.axes = v(a, b, c);
        }
        let mut f = Figure::new(&d).unwrap();
        for (i, &(angle, axis)) in bends.iter().enumerate() {
            f.bend(i % 4, d.joints[i % 4].ellipsoids[i % 2], angle, axis_of(axis)).unwrap();
        }
        for &(angle, axis) in &spins {
            f.rotate(angle, axis_of(axis), v(0.5, -1.0, 2.0)).unwrap();
        }
        f.shift(v(0.0, 7.5, 0.0)).unwrap();
        f.ground().unwrap();
        let grid = sphere(120);
        let mut lowest = f64::INFINITY;
        let mut h: f64 = 0.0;
        for e in f.ellipsoids() {
            h = h.max(e.axes.max_element());
            for s in &grid {
                let x = e.centre + e.rotation.transpose() * (e.axes * *s);
                lowest = lowest.min(x.y);
            }
        }
        prop_assert!(lowest >= -1e-9, "a surface point below ground: {lowest}");
        // Grid spacing π/120: the true minimum is within h·(1 − cos(π/120)) ≈ 3.4e-4·h.
        prop_assert!(lowest < 1e-3 * h, "lowest sampled point {lowest} above ground");
    }

    /// Moving surface points by the world rotation W (built here from the
    /// right-hand rule) keeps them on the rotated ellipsoid's surface.
    #[test]
    fn rotated_surface_points_stay_on_the_surface(
        spins in turns(),
        point in (-3.0..3.0f64, -3.0..3.0f64, -3.0..3.0f64),
    ) {
        let p = v(point.0, point.1, point.2);
        let mut f = Figure::new(&leg_deck()).unwrap();
        let before = f.clone();
        let mut w = DMat3::IDENTITY;
        for &(angle, axis) in &spins {
            let (s, c) = angle.to_radians().sin_cos();
            // columns: the images of +x, +y, +z
            let m = match axis_of(axis) {
                Axis::X => DMat3::from_cols(v(1.0, 0.0, 0.0), v(0.0, c, s), v(0.0, -s, c)),
                Axis::Y => DMat3::from_cols(v(c, 0.0, -s), v(0.0, 1.0, 0.0), v(s, 0.0, c)),
                Axis::Z => DMat3::from_cols(v(c, s, 0.0), v(-s, c, 0.0), v(0.0, 0.0, 1.0)),
            };
            w = m * w;
            f.rotate(angle, axis_of(axis), p).unwrap();
        }
        for (old, new) in before.ellipsoids().iter().zip(f.ellipsoids()) {
            for s in sphere(6) {
                let x = old.centre + old.rotation.transpose() * (old.axes * s);
                let moved = p + w * (x - p);
                let d = moved - new.centre;
                let body = new.rotation * d / new.axes;
                prop_assert!((body.length_squared() - 1.0).abs() < 1e-9);
                // and a point half-way to the centre stays at 1/4
                let inside = p + w * (old.centre + 0.5 * (x - old.centre) - p);
                prop_assert!((new.surface_value(inside) - 0.25).abs() < 1e-9);
            }
        }
        for (old, new) in before.joints().iter().zip(f.joints()) {
            let moved = p + w * (old.position - p);
            prop_assert!((moved - new.position).length() < 1e-9);
        }
    }
}

#[test]
fn a_long_chain_places_and_bends() {
    // e0 – j0 – e1 – j1 – … unit spheres, each joint 1 below its upper
    // ellipsoid's centre and 1 above the lower one's: centre i at (0, −2i, 0),
    // joint k at (0, −2k − 1, 0).
    let n = 2000;
    let one = v(1.0, 1.0, 1.0);
    let names: Vec<String> = (0..n).map(|i| format!("e{i}")).collect();
    let ells: Vec<(&str, DVec3)> = names.iter().map(|s| (s.as_str(), one)).collect();
    let joints: Vec<JointSpec<'_>> = (1..n)
        .map(|i| {
            (
                names[i].as_str(),
                i - 1,
                v(0.0, -1.0, 0.0),
                i,
                v(0.0, 1.0, 0.0),
            )
        })
        .collect();
    let mut f = Figure::new(&deck(&ells, &joints)).unwrap();
    close(f.ellipsoids()[1234].centre, v(0.0, -2468.0, 0.0));
    close(f.joints()[99].position, v(0.0, -199.0, 0.0));
    // bend j0 e0 90 z: e1.. swing about (0,-1,0): r = (0, 1 − 2i, 0) → (2i − 1, 0, 0).
    // Every bottom is then at -2 (unit spheres centred at y = 0 or -1), so up by 2.
    f.bend(0, 0, 90.0, Axis::Z).unwrap();
    close(f.ellipsoids()[0].centre, v(0.0, 2.0, 0.0));
    close(f.ellipsoids()[1234].centre, v(2467.0, 1.0, 0.0));
    // joint k (k ≥ 1) at r = (0, −2k, 0) → (2k, 0, 0).
    close(f.joints()[99].position, v(198.0, 1.0, 0.0));
    close(f.joints()[0].position, v(0.0, 1.0, 0.0));
}
