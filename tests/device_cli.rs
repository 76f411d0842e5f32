//! `ovoid devices` and `ovoid sim` through the binary.

use std::process::Output;

use ovoid::device::DeviceProfile;

use crate::util::{assert_mentions, ovoid, profile};

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

#[test]
fn devices_lists_and_shows_profiles() {
    let o = ovoid(&["devices"]);
    assert!(o.status.success());
    let text = stdout(&o);
    assert_eq!(text.lines().count(), 1 + 8, "{text}");
    assert!(
        text.lines()
            .any(|l| l.starts_with("hp7475a") && l.contains("a4, a3, letter, tabloid")),
        "{text}"
    );
    let o = ovoid(&["devices", "show", "marlin-servo"]);
    assert!(o.status.success());
    // What `show` prints is a profile that loads back to the same values.
    let back = DeviceProfile::from_toml(&stdout(&o), "shown.toml").unwrap();
    assert_eq!(back, profile("marlin-servo"));
    let o = ovoid(&["devices", "show", "hp7457a"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("did you mean 'hp7475a'"));
}

#[test]
fn sim_reports_figures_and_errors_and_draws_svg() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("square.hpgl");
    // A 40 mm square on the 7550A (0.025 mm units): 160 mm pen down.
    std::fs::write(
        &file,
        b"IN;SP1;PU400,400;PD2000,400,2000,2000,400,2000,400,400;PU;SP0;",
    )
    .unwrap();
    let svg = dir.path().join("drawn.svg");
    let (f, s) = (file.to_str().unwrap(), svg.to_str().unwrap());
    let o = ovoid(&["sim", f, "--device", "hp7550a", "-o", s, "--travel"]);
    let text = stdout(&o);
    assert!(o.status.success(), "{text}");
    assert!(
        text.contains("pen down:     160.0 mm in 1 strokes"),
        "{text}"
    );
    assert_mentions(&text, &["pen lifts:    1", "device errors: 0"]);
    let drawn = std::fs::read_to_string(&svg).unwrap();
    // Page mm with y down: (400,400) units -> (22, 14) mm page -> y 196 in SVG.
    assert!(
        drawn.contains("<polyline points=\"22.000,196.000 62.000,196.000 62.000,156.000 22.000,156.000 22.000,196.000\"/>"),
        "{drawn}"
    );
    std::fs::write(&file, b"IN;QQ;PU0,0;").unwrap();
    let o = ovoid(&["sim", f, "--device", "hp7550a"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stdout(&o).contains("HP-GL error 1"), "{}", stdout(&o));
}

#[test]
fn a_file_in_another_language_is_refused_by_sim_and_send_before_anything_is_sent() {
    let dir = tempfile::tempdir().unwrap();
    let gcode = dir.path().join("drawing.gcode");
    std::fs::write(
        &gcode,
        "G21\nG90\nM5\nG0 X10 Y10\nM3 S1000\nG1 X20 Y10 F600\nM5\n",
    )
    .unwrap();
    let hpgl = dir.path().join("drawing.hpgl");
    std::fs::write(&hpgl, "IN;SP1;PU400,400;PD2000,400;PU;SP0;").unwrap();
    let (g, h) = (gcode.to_str().unwrap(), hpgl.to_str().unwrap());
    let said = |o: &Output| String::from_utf8_lossy(&o.stderr).into_owned();
    // sim: one message, not an error a character.
    let o = ovoid(&["sim", g, "--device", "hp7475a"]);
    assert_eq!(o.status.code(), Some(1));
    let err = said(&o);
    assert!(
        err.contains("looks like G-code, but the device speaks HP-GL (line 1: `G21`)"),
        "{err}"
    );
    assert_mentions(&err, &["grbl-servo", "marlin-servo"]);
    assert!(
        !err.contains("hp7470a"),
        "only devices that take G-code: {err}"
    );
    assert!(stdout(&o).is_empty(), "{}", stdout(&o));
    let o = ovoid(&["sim", h, "--device", "grbl-servo"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        said(&o).contains("looks like HP-GL, but the device speaks G-code"),
        "{}",
        said(&o)
    );
    // send: refused before the port is even opened (this one does not exist).
    let o = ovoid(&[
        "send",
        g,
        "--device",
        "hp7475a",
        "--port",
        "/dev/ovoid-no-such-port",
    ]);
    assert_eq!(o.status.code(), Some(1));
    let err = said(&o);
    assert!(err.contains("looks like G-code"), "{err}");
    assert!(
        !err.contains("no-such-port"),
        "refused before opening the port: {err}"
    );
    // The right language goes on to the port (and fails there, as it must).
    let o = ovoid(&[
        "send",
        h,
        "--device",
        "hp7475a",
        "--port",
        "/dev/ovoid-no-such-port",
    ]);
    assert!(said(&o).contains("no-such-port"), "{}", said(&o));
}

#[test]
fn sim_counts_the_operators_paper_changes_and_draws_each_sheet_apart() {
    // Three frames, a sheet each. An HP 7475A has no sheet feeder: the job
    // pauses for the paper between sheets (no bytes reach the plotter), and
    // the summary and the drawing must show three sheets, two pauses. The
    // HP 7550A feeds its own sheets: three sheets, no pause.
    let dir = tempfile::tempdir().unwrap();
    for (device, pauses) in [("hp7475a", 2), ("grbl-servo", 2), ("hp7550a", 0)] {
        let out = dir.path().join(format!("{device}.svg"));
        let o = ovoid(&[
            "sim",
            "decks/bow.deck",
            "--device",
            device,
            "--frames",
            "1-3",
            "-o",
            out.to_str().unwrap(),
        ]);
        let text = stdout(&o);
        assert!(o.status.success(), "{device}: {text}");
        assert_mentions(&text, &["frames:       3 on 3 sheet(s)", "sheets:       3"]);
        assert_mentions(&text, &[&format!("pauses:       {pauses}")]);
        // One drawing per sheet, each with its frame's strokes.
        for name in [
            format!("{device}.svg"),
            format!("{device}-2.svg"),
            format!("{device}-3.svg"),
        ] {
            let svg = std::fs::read_to_string(dir.path().join(&name))
                .unwrap_or_else(|_| panic!("{device}: {name} written"));
            assert!(svg.matches("<polyline").count() > 5, "{name}");
        }
    }
}

#[test]
fn sim_shows_each_kind_of_device_error_a_few_times_and_counts_the_rest() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("bad.hpgl");
    std::fs::write(&file, format!("IN;SP1;{}PU0,0;", "ZZ;".repeat(40))).unwrap();
    let o = ovoid(&["sim", file.to_str().unwrap(), "--device", "hp7475a"]);
    assert_eq!(o.status.code(), Some(1));
    let text = stdout(&o);
    assert_mentions(&text, &["device errors: 40", "… and 35 more like these"]);
    assert_eq!(
        text.matches("instruction 'ZZ' not recognised").count(),
        5,
        "{text}"
    );
}

#[test]
fn pen_per_layer_gives_each_frame_of_a_contact_sheet_the_next_pen() {
    // README and guide: with --pen-per-layer each frame (of --layers or
    // --tile) is drawn with the next pen.
    let dir = tempfile::tempdir().unwrap();
    for layout in [["--tile", "2x2"], ["--layers", "--clip"]] {
        let out = dir.path().join("t");
        let mut args = vec!["render", "decks/bow.deck", "--frames", "1-4"];
        args.extend(layout);
        args.extend([
            "--format",
            "hpgl",
            "--device",
            "hp7475a",
            "--pen-per-layer",
            "-o",
        ]);
        args.push(out.to_str().unwrap());
        let o = ovoid(&args);
        assert!(
            o.status.success(),
            "{layout:?}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let hpgl = std::fs::read(dir.path().join("t.hpgl")).unwrap();
        let record = ovoid::sim::simulate(&hpgl, &profile("hp7475a")).record;
        let mut pens: Vec<u32> = record.strokes.iter().map(|s| s.pen).collect();
        pens.dedup();
        assert_eq!(pens, [1, 2, 3, 4], "{layout:?}: the pens in drawing order");
    }
}
