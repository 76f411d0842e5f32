//! HP-GL writer details: PA/PR choice per stroke, no drift in relative
//! mode, stroke indices on commands.

use glam::DVec2;
use ovoid::device::{CommandKind, JobOptions, write_job};
use ovoid::geom::Polyline;
use ovoid::page::Sheet;
use ovoid::sim::simulate_on;

use crate::util::{a4_sheet, profile};

fn sheet(lines: Vec<Polyline>) -> Sheet {
    a4_sheet(vec![("l", lines)])
}

/// HP 7550A on A4: device = (page - (12, 4)) / 0.025, so page = 12 + d/40, 4 + d/40.
fn page(dx: f64, dy: f64) -> DVec2 {
    DVec2::new(12.0 + dx * 0.025, 4.0 + dy * 0.025)
}

#[test]
fn each_stroke_takes_the_shorter_of_absolute_and_relative() {
    let hp = &profile("hp7550a");
    let s = sheet(vec![
        // First stroke: position unknown after IN, so absolute.
        Polyline::open(vec![page(10000.0, 7000.0), page(10010.0, 7000.0)]),
        // Near, many short steps: relative is shorter.
        Polyline::open(
            (0..20)
                .map(|i| page(9000.0 + 7.0 * i as f64, 6000.0 + 3.0 * i as f64))
                .collect(),
        ),
        // Far jump from (9133, 6057) to a two-point stroke near the origin:
        // "PA;PU100,100;PD100,200;" is 23 bytes with the mode switch,
        // "PU-9033,-5957;PD0,100;" 22 bytes, so relative stays.
        Polyline::open(vec![page(100.0, 100.0), page(100.0, 200.0)]),
    ]);
    let job = write_job(&[s], hp, &JobOptions::default()).unwrap();
    let text = String::from_utf8(job.files().remove(0)).unwrap();
    assert!(
        text.starts_with("IN;SP1;PU10000,7000;PD10010,7000;PR;PU-1010,-1000;PD7,3,7,3,"),
        "{text}"
    );
    assert!(text.contains(";PU-9033,-5957;PD0,100;PU;PA;"), "{text}");
    // Stroke indices: every Travel/PenDown/Draw command names its stroke, in order.
    let strokes: Vec<u32> = job
        .commands
        .iter()
        .filter(|c| {
            matches!(
                c.kind,
                CommandKind::Travel | CommandKind::PenDown | CommandKind::Draw
            )
        })
        .map(|c| c.stroke.unwrap())
        .collect();
    assert_eq!(strokes.first(), Some(&0));
    assert!(strokes.windows(2).all(|w| w[0] <= w[1] && w[1] - w[0] <= 1));
    assert_eq!(job.strokes, 3);
}

#[test]
fn relative_coordinates_do_not_drift() {
    // 3000 steps of 0.3 plotter units: relative deltas are 0 or 1, but
    // every point must land on its own rounded absolute position.
    let hp = &profile("hp7550a");
    let pts: Vec<DVec2> = (0..3000)
        .map(|i| page(500.0 + 0.3 * i as f64, 500.0 + 0.17 * i as f64))
        .collect();
    let s = sheet(vec![
        Polyline::open(vec![page(400.0, 400.0)]),
        Polyline::open(pts.clone()),
    ]);
    let job = write_job(&[s], hp, &JobOptions::default()).unwrap();
    let bytes = job.files().remove(0);
    assert!(String::from_utf8_lossy(&bytes).contains("PR;"));
    let r = simulate_on(&bytes, hp, "a4").unwrap();
    let last = *r.record.strokes[1].points.last().unwrap();
    let end = (page(500.0 + 0.3 * 2999.0, 500.0 + 0.17 * 2999.0) - DVec2::new(12.0, 4.0)) / 0.025;
    assert_eq!(last, end.round());
    for p in &r.record.strokes[1].points {
        // Each recorded point is a rounded point of the walk.
        let k = ((p.x - 500.0) / 0.3).round().clamp(0.0, 2999.0) as usize;
        let near = (k.saturating_sub(3)..(k + 4).min(3000)).any(|i| {
            // The same page point carried back by hand: (page - origin) / unit.
            let e = (page(500.0 + 0.3 * i as f64, 500.0 + 0.17 * i as f64) - DVec2::new(12.0, 4.0))
                / 0.025;
            (e.round() - *p).length() == 0.0
        });
        assert!(near, "{p} is not a rounded walk point");
    }
}
