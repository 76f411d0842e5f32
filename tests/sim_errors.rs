//! The simulated plotter on malformed input: the device's own error, never
//! a panic.

use glam::DVec2;
use ovoid::sim::{DeviceCode, SimReport, simulate};
use proptest::prelude::*;

use crate::util::profile;

fn run(device: &str, bytes: &[u8]) -> SimReport {
    simulate(bytes, &profile(device))
}

fn codes(r: &SimReport) -> Vec<DeviceCode> {
    r.messages.iter().map(|m| m.code.clone()).collect()
}

#[test]
fn hpgl_errors_follow_the_manual() {
    // 1: unknown instruction; reported at its byte offset.
    let r = run("hp7475a", b"IN;XY;PU0,0;");
    assert_eq!(codes(&r), [DeviceCode::Hpgl(1)]);
    assert_eq!(r.messages[0].offset, 3);
    // 1: an unpaired letter.
    assert_eq!(codes(&run("hp7475a", b"IN;P;")), [DeviceCode::Hpgl(1)]);
    // 2: odd number of coordinates; the pairs before it are still drawn.
    let r = run("hp7475a", b"IN;PU100,100;PD200,100,300;");
    assert_eq!(codes(&r), [DeviceCode::Hpgl(2)]);
    assert_eq!(
        r.record.strokes[0].points,
        [DVec2::new(100.0, 100.0), DVec2::new(200.0, 100.0)]
    );
    // 3: out of range (the instruction is ignored), illegal character, no such pen.
    let r = run("hp7475a", b"IN;PU100,100;PD40000,0;");
    assert_eq!(codes(&r), [DeviceCode::Hpgl(3)]);
    assert!(
        r.record.strokes.is_empty(),
        "the whole PD is ignored, pen stays up"
    );
    assert_eq!(codes(&run("hp7475a", b"IN;PD#;")), [DeviceCode::Hpgl(3)]);
    assert_eq!(codes(&run("hp7475a", b"IN;SP7;")), [DeviceCode::Hpgl(3)]);
    // PG advances paper on the 7550A's sheet feeder; the 7475A has none.
    assert_eq!(codes(&run("hp7475a", b"IN;PG;")), [DeviceCode::Hpgl(1)]);
    let r = run("hp7550a", b"IN;PG;PU0,0;PD10,0;");
    assert!(r.messages.is_empty() && r.record.sheets == 2 && r.record.strokes[0].sheet == 1);
    // A bad byte after ESC is an I/O error.
    assert_eq!(
        codes(&run("hp7475a", b"\x1bXIN;")),
        [DeviceCode::HpglIo(11)]
    );
}

#[test]
fn hpgl_reader_skips_what_the_firmware_skips() {
    // Device-control sequences, whitespace, lower case, spaces as separators.
    let r = run(
        "hp7475a",
        b"\x1b.(;\x1b.I81;;17:\x1b.N;19:\r\nin;sp1;pu 100 100;pd 200 100 200 200;\nPU;",
    );
    assert!(r.messages.is_empty(), "{:?}", r.messages);
    assert_eq!(r.record.strokes.len(), 1);
    assert_eq!(r.record.strokes[0].points.len(), 3);
    assert_eq!(r.record.strokes[0].pen, 1);
    // A label's text (with ';' inside) runs to ETX and is not read as HP-GL.
    let r = run("hp7475a", b"IN;LBnot;PD;here\x03PU10,10;");
    assert_eq!(codes(&r), [DeviceCode::Note]);
    assert!(r.record.strokes.is_empty());
    // Relative mode and scaling: SC maps user units onto P1..P2.
    let r = run(
        "hp7475a",
        b"IN;IP0,0,1000,1000;SC0,10,0,10;PU1,1;PD2,1;PR;PD0,1;",
    );
    assert!(r.messages.is_empty(), "{:?}", r.messages);
    assert_eq!(
        r.record.strokes[0].points,
        [
            DVec2::new(100.0, 100.0),
            DVec2::new(200.0, 100.0),
            DVec2::new(200.0, 200.0)
        ]
    );
}

#[test]
fn hpgl_pen_down_outside_the_hard_clip_is_clipped_and_noted() {
    // 7475A A4: x 0..11040.
    let r = run("hp7475a", b"IN;PU10000,100;PD12000,100;PU;");
    assert_eq!(codes(&r), [DeviceCode::Note]);
    assert_eq!(
        r.record.strokes[0].points,
        [DVec2::new(10000.0, 100.0), DVec2::new(11040.0, 100.0)]
    );
}

#[test]
fn grbl_errors_and_alarms() {
    let e = |text: &[u8]| codes(&run("grbl-servo", text));
    assert_eq!(
        e(b"G1 X10 Y10\n"),
        [DeviceCode::Grbl(22)],
        "feed rate undefined"
    );
    assert_eq!(e(b"G5 X1\n"), [DeviceCode::Grbl(20)], "unsupported G");
    assert_eq!(e(b"M99\n"), [DeviceCode::Grbl(20)], "unsupported M");
    assert_eq!(e(b"G0 Q5\n"), [DeviceCode::Grbl(20)], "unsupported word");
    assert_eq!(e(b"G0 X\n"), [DeviceCode::Grbl(2)], "bad number");
    assert_eq!(e(b"G0 X1.2.3\n"), [DeviceCode::Grbl(2)], "bad number");
    assert_eq!(e(b"%\n"), [DeviceCode::Grbl(1)], "expected command letter");
    assert_eq!(e(b"G0 X1 X2\n"), [DeviceCode::Grbl(25)], "repeated word");
    assert_eq!(
        e(b"G0 G1 X1 F10\n"),
        [DeviceCode::Grbl(21)],
        "modal group violation"
    );
    let long = format!("G0 X1 ({})\nG0 X1{}\n", "c".repeat(100), "0".repeat(80));
    assert_eq!(
        e(long.as_bytes()),
        [DeviceCode::Grbl(11)],
        "80 kept characters overflow, comments and spaces do not count"
    );
    assert!(e(b"g0 x1 y1 ; comment\n(another)\n\n").is_empty());
    // Soft limit: travel 0..300 × 0..220.
    let r = run(
        "grbl-servo",
        b"G0 X10 Y10\nG0 X500 Y10\nG0 X20 Y20\n$X\nG0 X20 Y20\n",
    );
    assert_eq!(
        codes(&r)[..2],
        [DeviceCode::GrblAlarm(2), DeviceCode::Grbl(9)]
    );
    assert_eq!(r.messages[0].line, 2);
    assert_eq!(
        r.record.travels.last().unwrap().to,
        DVec2::new(20.0, 20.0),
        "unlocked and moved after $X"
    );
}

#[test]
fn marlin_reports() {
    let r = run(
        "marlin-servo",
        b"G99\nG0 X10 Y10\nM280 P0 S30\nG1 X20 Y10 F600\nM280 P0 S90\n",
    );
    assert_eq!(codes(&r), [DeviceCode::MarlinUnknown]);
    assert!(
        r.errors().next().is_none(),
        "Marlin goes on after an unknown command"
    );
    assert_eq!(
        r.record.strokes[0].points,
        [DVec2::new(10.0, 10.0), DVec2::new(20.0, 10.0)]
    );
    // Line numbers and checksums: XOR of "N1 G0 X1" is 0x4f... computed here.
    let cs = |s: &str| s.bytes().fold(0u8, |a, b| a ^ b);
    let good = format!("N1 G0 X1*{}\nN2 G0 X2*{}\n", cs("N1 G0 X1"), cs("N2 G0 X2"));
    assert!(run("marlin-servo", good.as_bytes()).messages.is_empty());
    let bad = format!("N1 G0 X1*{}\n", cs("N1 G0 X1") ^ 1);
    assert_eq!(
        codes(&run("marlin-servo", bad.as_bytes())),
        [DeviceCode::Marlin]
    );
    let skip = format!("N1 G0 X1*{}\nN3 G0 X2*{}\n", cs("N1 G0 X1"), cs("N3 G0 X2"));
    let r = run("marlin-servo", skip.as_bytes());
    assert!(
        r.messages[0]
            .text
            .contains("Line Number is not Last Line Number+1"),
        "{:?}",
        r.messages
    );
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn hpgl_never_panics(bytes in proptest::collection::vec(prop_oneof![
        Just(b'P'), Just(b'U'), Just(b'D'), Just(b'A'), Just(b'R'), Just(b'S'), Just(b'C'), Just(b'I'), Just(b'N'),
        Just(b'L'), Just(b'B'), Just(b'T'), Just(b'G'), Just(b';'), Just(b','), Just(b'-'), Just(b'.'), Just(0x1b),
        Just(0x03), Just(b':'), b'0'..=b'9', any::<u8>(),
    ], 0..200)) {
        for name in ["hp7475a", "hp7440a"] {
            let r = simulate(&bytes, &profile(name));
            prop_assert!(r.time_s.is_finite() && r.time_s >= 0.0);
            for s in &r.record.strokes {
                prop_assert!(s.points.iter().all(|p| p.is_finite()));
            }
        }
    }

    #[test]
    fn gcode_never_panics(bytes in proptest::collection::vec(prop_oneof![
        Just(b'G'), Just(b'M'), Just(b'X'), Just(b'Y'), Just(b'Z'), Just(b'F'), Just(b'S'), Just(b'P'), Just(b'I'),
        Just(b'J'), Just(b'N'), Just(b'*'), Just(b'$'), Just(b'('), Just(b')'), Just(b';'), Just(b'\n'), Just(b' '),
        Just(b'-'), Just(b'.'), b'0'..=b'9', any::<u8>(),
    ], 0..200)) {
        for name in ["grbl-servo", "grbl-z", "marlin-servo"] {
            let r = simulate(&bytes, &profile(name));
            prop_assert!(r.time_s.is_finite() && r.time_s >= 0.0);
        }
    }
}
