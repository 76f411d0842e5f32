//! Snapshots of the HP-GL and G-code written for small hand-made sheets.
//! Each snapshot was checked by hand against the profile's numbers (see
//! the comments); `cargo insta review` shows any change.

use ovoid::device::{JobOptions, write_job};
use ovoid::geom::Polyline;
use ovoid::page::Sheet;

use crate::util::{a4_sheet, profile, v};

/// A4 landscape: a triangle and a short tick in layer 1, a line in layer 2.
fn small_sheet() -> Sheet {
    a4_sheet(vec![
        (
            "outline",
            vec![
                Polyline::closed(vec![v(20.0, 20.0), v(60.0, 20.0), v(60.0, 50.0)]),
                Polyline::open(vec![v(70.0, 70.0), v(71.0, 72.0)]),
            ],
        ),
        (
            "detail",
            vec![Polyline::open(vec![v(100.0, 100.0), v(150.0, 120.0)])],
        ),
    ])
}

fn text(device: &str, sheet: &Sheet) -> String {
    let job = write_job(
        std::slice::from_ref(sheet),
        &profile(device),
        &JobOptions::default(),
    )
    .unwrap();
    String::from_utf8(job.files().remove(0)).unwrap()
}

#[test]
fn hpgl_hp7550a_small_sheet() {
    // 0.025 mm units, origin (12, 4) mm: (20,20) -> (320, 640); the tick is
    // 40,80 units relative; pen 2 for layer 2; park at (10870, 7600).
    insta::assert_snapshot!(text("hp7550a", &small_sheet()));
}

#[test]
fn hpgl_hp7475a_small_sheet() {
    // 0.02488 mm units, origin (10, 4) mm: (20,20) -> (401.9, 643.1) -> (402, 643).
    insta::assert_snapshot!(text("hp7475a", &small_sheet()));
}

#[test]
fn hpgl_hp7440a_splits_long_strokes_for_its_60_byte_buffer() {
    let zigzag = Polyline::open(
        (0..12)
            .map(|i| {
                v(
                    100.0 + 10.0 * i as f64,
                    if i % 2 == 0 { 100.0 } else { 150.0 },
                )
            })
            .collect(),
    );
    let sheet = a4_sheet(vec![("zigzag", vec![zigzag])]);
    let out = text("hp7440a", &sheet);
    // No instruction longer than a quarter of the buffer, and never less
    // than 32 bytes' worth: within the 60 bytes, at most 32.
    for instr in out.split_inclusive(';') {
        assert!(instr.len() <= 32, "{instr}");
    }
    insta::assert_snapshot!(out);
}

#[test]
fn gcode_grbl_servo_small_sheet() {
    // Spindle servo: M3 S1000 down, M5 up, G4 P in seconds (0.15 s);
    // feed 40 mm/s = F2400; park at (5, 5).
    insta::assert_snapshot!(text("grbl-servo", &small_sheet()));
}

#[test]
fn gcode_grbl_z_small_sheet() {
    // Z pen: G0 Z3 up, G1 Z0 F1000 down; the draw feed F3000 (50 mm/s) is
    // restated after every Z plunge because the plunge changed the modal F.
    insta::assert_snapshot!(text("grbl-z", &small_sheet()));
}

#[test]
fn gcode_marlin_servo_small_sheet() {
    // M400 before each M280 (M280 does not wait for the planner); G4 P in
    // milliseconds (200 ms).
    insta::assert_snapshot!(text("marlin-servo", &small_sheet()));
}
