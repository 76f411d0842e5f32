//! Every built-in profile loads and is internally consistent, checked here
//! with the test's own arithmetic (not the loader's validation); bad
//! profiles are refused with file:line:col.

use ovoid::device::{
    DeviceError, DeviceProfile, DeviceRegistry, FlowControl, PenLift, Protocol, ServoPen,
    SpindlePen, ZPen,
};

use crate::util::{assert_mentions, registry};

#[test]
fn builtin_profiles_are_consistent() {
    let reg = registry();
    let names = reg.names();
    for want in [
        "hp7470a",
        "hp7475a",
        "hp7440a",
        "hp7550a",
        "roland-dxy1300",
        "grbl-servo",
        "grbl-z",
        "marlin-servo",
    ] {
        assert!(names.iter().any(|n| n == want), "missing {want}");
    }
    for p in reg.iter() {
        let ctx = &p.name;
        assert!(p.unit_mm > 0.0 && p.pens >= 1, "{ctx}");
        let m = &p.motion;
        for v in [
            m.draw_speed_mm_s,
            m.travel_speed_mm_s,
            m.draw_accel_mm_s2,
            m.travel_accel_mm_s2,
        ] {
            assert!(v > 0.0, "{ctx}: speeds and accelerations must be positive");
        }
        match &p.pen() {
            PenLift::Hpgl(_) => assert_eq!(p.protocol(), Protocol::Hpgl, "{ctx}"),
            PenLift::Spindle(SpindlePen { down_s, up_s, .. }) => {
                assert_ne!(Some(*down_s), *up_s, "{ctx}: pen up = down")
            }
            PenLift::Z(ZPen { down_z, up_z, .. }) => {
                assert!(up_z > down_z, "{ctx}: pen up must be above down")
            }
            PenLift::M280(ServoPen {
                down_angle,
                up_angle,
                ..
            }) => assert_ne!(down_angle, up_angle, "{ctx}: pen up = down"),
        }
        let s = &p.serial;
        match p.protocol() {
            Protocol::Hpgl => {
                assert!(p.dialect().is_none(), "{ctx}");
                // Smallest known HP buffer is the 7440A's 60 bytes; 1 KB the largest used here.
                assert!(
                    (60..=1024).contains(&s.buffer_bytes),
                    "{ctx}: buffer {}",
                    s.buffer_bytes
                );
                assert!(
                    s.baud <= 9600,
                    "{ctx}: HP plotters here run at most 9600 baud"
                );
            }
            Protocol::Gcode => {
                let max = s.max_line_bytes.unwrap();
                assert!(
                    max <= s.buffer_bytes,
                    "{ctx}: a line must fit the RX buffer"
                );
                match p.dialect() {
                    Some(ovoid::device::Dialect::Grbl) => {
                        assert_eq!((max, s.buffer_bytes), (80, 128), "{ctx}")
                    }
                    Some(ovoid::device::Dialect::Marlin) => assert_eq!(max, 96, "{ctx}"),
                    None => panic!("{ctx}: G-code without dialect"),
                }
            }
        }
        for paper in &p.papers {
            let pc = format!("{ctx} {}", paper.name);
            assert_eq!(paper.rotation.degrees(), 0, "{pc}");
            // The hard-clip rectangle, in page mm, lies on the sheet.
            let x0 = paper.origin_mm[0] + paper.x_range[0] * p.unit_mm;
            let x1 = paper.origin_mm[0] + paper.x_range[1] * p.unit_mm;
            let y0 = paper.origin_mm[1] + paper.y_range[0] * p.unit_mm;
            let y1 = paper.origin_mm[1] + paper.y_range[1] * p.unit_mm;
            assert!(
                x0 >= -0.01 && y0 >= -0.01,
                "{pc}: clip starts off the sheet ({x0}, {y0})"
            );
            assert!(
                x1 <= paper.width_mm + 0.01 && y1 <= paper.height_mm + 0.01,
                "{pc}: clip ends off the sheet ({x1}, {y1})"
            );
            // And covers most of it (no unit mix-up shrinking the drawing area).
            assert!(
                (x1 - x0) > 0.85 * paper.width_mm && (y1 - y0) > 0.85 * paper.height_mm,
                "{pc}: clip area too small"
            );
            if p.protocol() == Protocol::Hpgl {
                assert!(
                    paper.x_range[1] <= 32767.0 && paper.y_range[1] <= 32767.0,
                    "{pc}"
                );
            } else {
                let (tx, ty) = (m.travel_x.unwrap(), m.travel_y.unwrap());
                assert!(
                    paper.x_range[0] >= tx[0] && paper.x_range[1] <= tx[1],
                    "{pc}: clip beyond travel"
                );
                assert!(
                    paper.y_range[0] >= ty[0] && paper.y_range[1] <= ty[1],
                    "{pc}: clip beyond travel"
                );
            }
        }
    }
}

#[test]
fn hp_units_follow_the_references() {
    let reg = registry();
    // The 7475A manual's 0.02488 mm; the HP-GL standard 0.025 mm elsewhere
    // (vpype#848: the 7550A is 0.025 mm).
    assert_eq!(reg.get("hp7475a").unwrap().unit_mm, 0.02488);
    for n in ["hp7470a", "hp7550a", "roland-dxy1300", "hp7440a"] {
        assert_eq!(reg.get(n).unwrap().unit_mm, 0.025, "{n}");
    }
    assert!(reg.get("hp7550a").unwrap().sheet_feeder);
    assert_eq!(reg.get("hp7440a").unwrap().serial.buffer_bytes, 60);
    let hp7475 = reg.get("hp7475a").unwrap();
    for paper in ["a4", "a3", "letter", "tabloid"] {
        assert!(hp7475.paper(paper).is_ok(), "hp7475a {paper}");
    }
}

const GOOD: &str = include_str!("../devices/grbl-servo.toml");

#[test]
fn parse_errors_say_file_line_col() {
    let bad = GOOD.replace("pens = 1", "pens = \"one\"");
    let line = bad.lines().position(|l| l.starts_with("pens")).unwrap() + 1;
    match DeviceProfile::from_toml(&bad, "mine.toml") {
        Err(DeviceError::Parse {
            file,
            line: l,
            col,
            message,
        }) => {
            assert_eq!(file, "mine.toml");
            assert_eq!(l, line);
            assert_eq!(col, 8, "column of the bad value");
            assert!(message.contains("expected u32"), "{message}");
        }
        other => panic!("expected a parse error, got {other:?}"),
    }
    let unknown = GOOD.replace("pens = 1", "pens = 1\ncolour = \"red\"");
    let err = DeviceProfile::from_toml(&unknown, "mine.toml")
        .unwrap_err()
        .to_string();
    assert!(
        err.starts_with("mine.toml:") && err.contains("unknown field `colour`"),
        "{err}"
    );
}

#[test]
fn inconsistent_profiles_are_refused() {
    let cases = [
        ("x_range = [5.0, 292.0]", "x_range = [5.0, 400.0]", "travel"),
        (
            "draw_speed_mm_s = 40.0",
            "draw_speed_mm_s = 0.0",
            "draw_speed_mm_s",
        ),
        ("buffer_bytes = 128", "buffer_bytes = 4", "buffer_bytes"),
        (
            "down_s = 1000.0",
            "down_s = 1000.0\nup_s = 1000.0",
            "differ",
        ),
        ("dialect = \"grbl\"", "", "dialect"),
    ];
    for (from, to, what) in cases {
        let text = GOOD.replacen(from, to, 1);
        assert_ne!(text, GOOD, "{from}");
        let err = DeviceProfile::from_toml(&text, "x.toml")
            .unwrap_err()
            .to_string();
        assert!(err.contains(what), "{from} -> {to}: {err}");
    }
    // Paper larger than its clip range allows on an HP profile.
    let hp = include_str!("../devices/hp7475a.toml").replacen(
        "x_range = [0, 11040]",
        "x_range = [0, 12000]",
        1,
    );
    let err = DeviceProfile::from_toml(&hp, "hp.toml")
        .unwrap_err()
        .to_string();
    assert_mentions(&err, &["off the", "a4"]);
}

#[test]
fn a_profiles_handshake_is_its_languages_and_fits_its_flow_control() {
    // The handshake is the link's default: one the device speaks, with the
    // port flow control it needs; G-code handshakes on an HP plotter, or a
    // hardwire without the hardware flow control, are refused.
    let hp = include_str!("../devices/hp7475a.toml");
    let cases = [
        (
            hp,
            "handshake = \"query\"",
            "handshake = \"char-count\"",
            "query, xon-xoff",
        ),
        (
            hp,
            "handshake = \"query\"",
            "handshake = \"hardwire\"",
            "'hardware'",
        ),
        (
            hp,
            "flow_control = \"none\"",
            "flow_control = \"software\"",
            "'none'",
        ),
        (
            GOOD,
            "handshake = \"char-count\"",
            "handshake = \"query\"",
            "char-count",
        ),
    ];
    for (base, from, to, what) in cases {
        let text = base.replacen(from, to, 1);
        assert_ne!(text, base, "{from}");
        let err = DeviceProfile::from_toml(&text, "x.toml")
            .unwrap_err()
            .to_string();
        assert_mentions(&err, &["serial.handshake", what]);
    }
    // Said the other way round, a hardwire with its cable is a profile.
    let hardwire = hp
        .replacen("handshake = \"query\"", "handshake = \"hardwire\"", 1)
        .replacen("flow_control = \"none\"", "flow_control = \"hardware\"", 1);
    assert!(DeviceProfile::from_toml(&hardwire, "x.toml").is_ok());
    // Every built-in profile's default works on a plain three-wire cable.
    for p in DeviceRegistry::builtin().unwrap().iter() {
        assert_ne!(p.serial.flow_control, FlowControl::Hardware, "{}", p.name);
    }
}

#[test]
fn a_devices_directory_adds_and_overrides_profiles() {
    let dir = tempfile::tempdir().unwrap();
    let mine = GOOD.replace("name = \"grbl-servo\"", "name = \"my-plotter\"");
    std::fs::write(dir.path().join("mine.toml"), mine).unwrap();
    let faster = GOOD.replace("draw_speed_mm_s = 40.0", "draw_speed_mm_s = 80.0");
    std::fs::write(dir.path().join("grbl.toml"), faster).unwrap();
    std::fs::write(dir.path().join("notes.txt"), "not a profile").unwrap();
    let reg = DeviceRegistry::with_dir(dir.path()).unwrap();
    assert!(reg.get("my-plotter").is_ok());
    assert_eq!(reg.get("grbl-servo").unwrap().motion.draw_speed_mm_s, 80.0);
    assert_eq!(reg.names().len(), 9);
    std::fs::write(dir.path().join("broken.toml"), "name = ").unwrap();
    let err = DeviceRegistry::with_dir(dir.path())
        .unwrap_err()
        .to_string();
    assert!(err.contains("broken.toml:1:"), "{err}");
}

#[test]
fn unknown_device_suggests_the_nearest_name() {
    let reg = registry();
    let err = reg.get("grbl-sevro").unwrap_err().to_string();
    assert!(err.contains("did you mean 'grbl-servo'"), "{err}");
    let err = reg.get("laser").unwrap_err().to_string();
    assert!(
        !err.contains("did you mean") && err.contains("known devices: hp7470a"),
        "{err}"
    );
}
