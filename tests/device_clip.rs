//! Drawings that leave the hard-clip area: refused before any output, or
//! with clipping on, cut exactly at the border.

use glam::DVec2;
use ovoid::device::{DeviceError, JobOptions, write_job};
use ovoid::geom::Polyline;
use ovoid::page::{Paper, Sheet};
use ovoid::sim::simulate_on;

use crate::util::{a4_sheet, assert_mentions, clipped, profile, sheet_on, v};

fn a4(lines: Vec<Polyline>) -> Sheet {
    a4_sheet(vec![("body", lines)])
}

#[test]
fn a_drawing_that_does_not_fit_is_refused_with_where_and_why() {
    let hp = &profile("hp7550a");
    let fits = a4(vec![Polyline::open(vec![v(50.0, 50.0), v(60.0, 60.0)])]);
    // HP 7550A on A4: clip x 12..283.75 mm, y 4..194 mm on the page.
    let off = a4(vec![
        Polyline::open(vec![v(50.0, 50.0), v(60.0, 60.0)]),
        Polyline::open(vec![v(100.0, 100.0), v(290.0, 100.0)]),
    ]);
    let err = write_job(&[fits, off], hp, &JobOptions::default()).unwrap_err();
    match &err {
        DeviceError::OutsideClip(c) => {
            assert_eq!((c.sheet, c.layer.as_str(), c.line), (2, "body", 2));
            assert_eq!((c.x, c.y), (290.0, 100.0));
            assert!((c.xmin - 12.0).abs() < 1e-9 && (c.xmax - 283.75).abs() < 1e-9);
            assert!((c.ymin - 4.0).abs() < 1e-9 && (c.ymax - 194.0).abs() < 1e-9);
        }
        other => panic!("expected OutsideClip, got {other:?}"),
    }
    let msg = err.to_string();
    assert_mentions(&msg, &["sheet 2, layer 'body', polyline 2", "--clip"]);
}

#[test]
fn clipping_cuts_exactly_at_the_hard_clip_border() {
    let hp = &profile("hp7550a");
    // Device = (page - (12, 4)) / 0.025. Border x = 283.75 mm -> 10870 units.
    let sheet = a4(vec![
        // Crosses the whole width at y = 100 mm: kept from x 12 to 283.75.
        Polyline::open(vec![v(0.0, 100.0), v(300.0, 100.0)]),
        // Leaves through the right edge and comes back: two pieces.
        Polyline::open(vec![
            v(270.0, 20.0),
            v(290.0, 20.0),
            v(290.0, 40.0),
            v(270.0, 40.0),
        ]),
        // Diagonal through the lower-left corner region: enters at x = 12.
        Polyline::open(vec![v(2.0, 10.0), v(22.0, 30.0)]),
        // Wholly off the clip area: vanishes.
        Polyline::open(vec![v(1.0, 1.0), v(5.0, 2.0)]),
    ]);
    let job = write_job(&[sheet], hp, &clipped()).unwrap();
    let r = simulate_on(&job.files()[0], hp, "a4").unwrap();
    assert!(r.messages.is_empty(), "{:?}", r.messages);
    let strokes: Vec<Vec<DVec2>> = r.record.strokes.iter().map(|s| s.points.clone()).collect();
    let expected = vec![
        vec![v(0.0, 3840.0), v(10870.0, 3840.0)],
        vec![v(10320.0, 640.0), v(10870.0, 640.0)],
        vec![v(10870.0, 1440.0), v(10320.0, 1440.0)],
        // (2,10)->(22,30) meets x = 12 at y = 20: device (0, 640) to (400, 1040).
        vec![v(0.0, 640.0), v(400.0, 1040.0)],
    ];
    assert_eq!(strokes, expected);
}

#[test]
fn non_finite_points_and_empty_jobs_are_refused() {
    let g = &profile("grbl-z");
    let bad = a4(vec![Polyline::open(vec![v(50.0, 50.0), v(f64::NAN, 60.0)])]);
    let err = write_job(&[bad], g, &clipped()).unwrap_err();
    assert!(
        matches!(
            err,
            DeviceError::NotFinite {
                sheet: 1,
                line: 1,
                ..
            }
        ),
        "{err:?}"
    );
    assert!(matches!(
        write_job(&[], g, &JobOptions::default()),
        Err(DeviceError::Empty)
    ));
    // A sheet no paper of the device matches names the papers it has.
    let a0 = Paper::new("a0", 1189.0, 841.0);
    let big = Sheet {
        paper: a0,
        layers: vec![],
    };
    let err = write_job(&[big], g, &JobOptions::default())
        .unwrap_err()
        .to_string();
    assert_mentions(&err, &["no paper matches sheet 'a0'", "papers: a4, a3"]);
}

#[test]
fn drawable_area_and_required_margin_on_a_portrait_sheet() {
    use ovoid::device::{drawable_area, required_margin};
    let hp = &profile("hp7475a");
    let portrait: Paper = "a4".parse().unwrap();
    // Landscape paper: clip x 10..10+11040u, y 4..4+7721u (u = 0.02488 mm).
    // The portrait sheet is that turned a quarter: its x runs down the
    // paper's y from the top (210 mm), its y along the paper's x.
    let (cx, cy) = (11040.0 * 0.02488, 7721.0 * 0.02488);
    let r = drawable_area(hp, &portrait, None).unwrap();
    assert!(
        (r.min.x - (210.0 - 4.0 - cy)).abs() < 1e-9 && (r.max.x - 206.0).abs() < 1e-9,
        "{r:?}"
    );
    assert!(
        (r.min.y - 10.0).abs() < 1e-9 && (r.max.y - (10.0 + cx)).abs() < 1e-9,
        "{r:?}"
    );
    let m = required_margin(hp, &portrait, None).unwrap();
    assert!((m - (210.0 - 4.0 - cy)).abs() < 1e-9, "{m}");
    // A drawing inside that margin is written without complaint.
    let lines = vec![Polyline::closed(vec![
        v(m, m),
        v(210.0 - m, m),
        v(210.0 - m, 297.0 - m),
        v(m, 297.0 - m),
    ])];
    let sheet = sheet_on(portrait, vec![("frame", lines)]);
    assert!(write_job(&[sheet], hp, &JobOptions::default()).is_ok());
}

#[test]
fn clipping_a_drawing_wholly_away_is_an_error_not_an_empty_job() {
    let hp = &profile("hp7550a");
    // HP 7550A on A4: clip x 12..283.75 mm, y 4..194 mm on the page; these
    // lines lie wholly in the margin below it.
    let off = a4(vec![
        Polyline::open(vec![v(50.0, 1.0), v(60.0, 2.0)]),
        Polyline::open(vec![v(100.0, 3.0), v(200.0, 1.0)]),
    ]);
    let opts = JobOptions {
        clip: true,
        ..JobOptions::default()
    };
    let err = write_job(&[off], hp, &opts).unwrap_err();
    match &err {
        DeviceError::ClippedAway { xmin, ymax, .. } => {
            assert!((xmin - 12.0).abs() < 1e-9 && (ymax - 194.0).abs() < 1e-9);
        }
        other => panic!("expected ClippedAway, got {other:?}"),
    }
    assert_mentions(
        &err.to_string(),
        &["--clip leaves nothing", "HP 7550A", "a4"],
    );
    // One line inside is a job.
    let some = a4(vec![
        Polyline::open(vec![v(50.0, 1.0), v(60.0, 2.0)]),
        Polyline::open(vec![v(50.0, 50.0), v(60.0, 60.0)]),
    ]);
    assert_eq!(write_job(&[some], hp, &opts).expect("a job").strokes, 1);
}
