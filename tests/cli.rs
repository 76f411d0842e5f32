//! The real `ovoid` binary on every bundled deck, and on bad input.

use std::fs;
use std::path::Path;
use std::process::Output;

use crate::util::{all_decks, decks, ovoid, text};

fn frame_count(check_stdout: &str) -> usize {
    check_stdout
        .lines()
        .find_map(|l| l.strip_prefix("frames: "))
        .and_then(|n| n.trim().parse().ok())
        .expect("check prints `frames: N`")
}

#[test]
fn the_bundled_decks_are_there() {
    let decks = decks();
    let names: Vec<String> = decks
        .iter()
        .map(|p| p.file_stem().unwrap().to_string_lossy().into_owned())
        .collect();
    for wanted in ["walk", "wave", "all_actions"] {
        assert!(
            names.iter().any(|n| n == wanted),
            "decks/{wanted}.deck is missing: {names:?}"
        );
    }
    assert!(
        decks.len() >= 5,
        "expected at least 5 animation decks, found {names:?}"
    );
    assert!(
        all_decks()
            .iter()
            .any(|p| p.ends_with("figures/human.deck"))
    );
}

#[test]
fn every_deck_checks() {
    for deck in all_decks() {
        let out = ovoid(&["check", deck.to_str().unwrap()]);
        if deck.parent().is_some_and(|d| d.ends_with("figures")) {
            // A figure to include draws nothing: `check` refuses it as
            // `render` does (the decks that include it check below).
            assert_eq!(out.status.code(), Some(1), "{}", deck.display());
            assert!(
                text(&out.stderr).contains("no `draw` card"),
                "{}",
                text(&out.stderr)
            );
            continue;
        }
        assert!(
            out.status.success(),
            "{}: {}",
            deck.display(),
            text(&out.stderr)
        );
        let stdout = text(&out.stdout);
        assert!(stdout.contains("ellipsoids: "), "{stdout}");
    }
}

#[test]
fn every_animation_deck_renders_to_json_with_every_frame() {
    for deck in decks() {
        let d = deck.to_str().unwrap();
        let frames = frame_count(&text(&ovoid(&["check", d]).stdout));
        assert!(frames >= 1, "{d} draws nothing");
        let out = ovoid(&["render", d, "--format", "json", "-o", "-"]);
        assert!(out.status.success(), "{d}: {}", text(&out.stderr));
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("valid JSON");
        let list = v["frames"].as_array().expect("frames array");
        assert_eq!(list.len(), frames, "{d}");
        for (i, f) in list.iter().enumerate() {
            assert_eq!(f["index"].as_u64(), Some(i as u64 + 1));
            assert!(
                f["card"].as_str().unwrap().contains(".deck:"),
                "{}",
                f["card"]
            );
            let lines = f["polylines"].as_array().unwrap();
            assert!(!lines.is_empty(), "{d} frame {} draws nothing", i + 1);
            for line in lines {
                for p in line.as_array().unwrap() {
                    assert!(
                        p[0].is_f64() && p[1].is_f64(),
                        "non-finite point in {d}: {p}"
                    );
                }
            }
            assert_eq!(f["eye"][2].as_f64(), Some(0.0));
            assert!(f["focal"].as_f64().unwrap() > 0.0);
        }
    }
}

#[test]
fn every_animation_deck_renders_to_svg_files() {
    let dir = tempfile::tempdir().unwrap();
    for deck in decks() {
        let d = deck.to_str().unwrap();
        let stem = deck.file_stem().unwrap().to_str().unwrap();
        let frames = frame_count(&text(&ovoid(&["check", d]).stdout));
        let out_stem = dir.path().join(stem);
        let out = ovoid(&["render", d, "-o", out_stem.to_str().unwrap()]);
        assert!(out.status.success(), "{d}: {}", text(&out.stderr));
        for n in 1..=frames {
            let f = dir.path().join(format!("{stem}-{n:04}.svg"));
            let svg = fs::read_to_string(&f).unwrap_or_else(|e| panic!("{}: {e}", f.display()));
            assert!(svg.contains("viewBox=\"0 0 210 297\""), "{}", f.display());
            assert!(svg.contains("<path"), "{} draws nothing", f.display());
        }
        assert!(
            !dir.path()
                .join(format!("{stem}-{:04}.svg", frames + 1))
                .exists()
        );
    }
}

#[test]
fn a_page_per_frame_is_numbered_by_its_frame_and_another_range_overwrites_nothing() {
    // Frames count through the deck: the pages of 1-3 and of 7-9 are
    // different files, each the page `render` writes for that frame alone.
    let dir = tempfile::tempdir().unwrap();
    let walk = crate::util::repo().join("decks/walk.deck");
    let walk = walk.to_str().unwrap();
    let out = dir.path().join("w");
    let o = out.to_str().unwrap();
    for (range, format) in [("1-3", "svg"), ("7-9", "svg"), ("7-9", "hpgl")] {
        let mut args = vec![
            "render", walk, "--frames", range, "--format", format, "-o", o,
        ];
        if format == "hpgl" {
            args.extend(["--device", "hp7475a"]);
        }
        let r = ovoid(&args);
        assert!(r.status.success(), "{range}: {}", text(&r.stderr));
    }
    let mut names: Vec<String> = fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    let mut want: Vec<String> = [1, 2, 3, 7, 8, 9]
        .iter()
        .map(|n| format!("w-{n:04}.svg"))
        .chain([7, 8, 9].iter().map(|n| format!("w-{n:04}.hpgl")))
        .collect();
    want.sort();
    assert_eq!(names, want);
    // Each page holds its own frame.
    for n in [1, 2, 3, 7, 8, 9] {
        let svg = fs::read_to_string(dir.path().join(format!("w-{n:04}.svg"))).unwrap();
        assert!(svg.contains(&format!("frame {n:04}")), "w-{n:04}.svg");
    }
}

#[test]
fn layers_and_tiles_make_one_page() {
    let dir = tempfile::tempdir().unwrap();
    let layered = dir.path().join("walk-layers.svg");
    let out = ovoid(&[
        "render",
        "decks/walk.deck",
        "--layers",
        "--frames",
        "1-4",
        "-o",
        layered.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let svg = fs::read_to_string(&layered).unwrap();
    assert_eq!(svg.matches("inkscape:groupmode=\"layer\"").count(), 4);
    let tiled = dir.path().join("walk-tiles.svg");
    let out = ovoid(&[
        "render",
        "decks/walk.deck",
        "--tile",
        "2x2",
        "--frames",
        "1-4",
        "--paper",
        "a3",
        "-o",
        tiled.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let svg = fs::read_to_string(&tiled).unwrap();
    assert!(svg.contains("viewBox=\"0 0 297 420\""));
    // A contact sheet is one layer, so the pen's order is planned across it.
    assert_eq!(svg.matches("inkscape:groupmode=\"layer\"").count(), 1);
    assert!(svg.contains("inkscape:label=\"frames 0001-0004\""), "{svg}");
}

/// `deck_text` written to `NAME.deck` in `dir` and rendered to `dir/NAME`.
fn render_written(dir: &Path, name: &str, deck_text: &str) -> Output {
    let deck = dir.join(format!("{name}.deck"));
    fs::write(&deck, deck_text).unwrap();
    let out_stem = dir.join(name);
    ovoid(&[
        "render",
        deck.to_str().unwrap(),
        "-o",
        out_stem.to_str().unwrap(),
    ])
}

#[test]
fn a_bad_deck_exits_1_with_its_location_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let out = render_written(
        dir.path(),
        "bad",
        "ellipsoid body 1 2 3\nview 0 0 100\ndraw\nshfit 1 2 3\n",
    );
    assert_eq!(out.status.code(), Some(1));
    let err = text(&out.stderr);
    assert!(err.contains("bad.deck:4:1"), "{err}");
    assert!(err.contains("shift"), "suggests the nearest keyword: {err}");
    let written: Vec<_> = fs::read_dir(dir.path())
        .unwrap()
        .flatten()
        .map(|e| e.file_name())
        .collect();
    assert_eq!(written.len(), 1, "only the deck itself: {written:?}");
}

#[test]
fn a_frame_behind_the_eye_exits_1_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    // The second frame moves the sphere behind the observer.
    let out = render_written(
        dir.path(),
        "behind",
        "ellipsoid ball 10 10 10\nview 0 0 100\nshift 0 0 200\ndraw\nshift 0 0 -400\ndraw\n",
    );
    assert_eq!(out.status.code(), Some(1), "{}", text(&out.stderr));
    assert!(
        text(&out.stderr).contains("behind.deck:6"),
        "{}",
        text(&out.stderr)
    );
    assert!(!dir.path().join("behind-0001.svg").exists());
}

#[test]
fn usage_errors_exit_2() {
    let cases: [&[&str]; 4] = [
        &[
            "render",
            "decks/walk.deck",
            "--points",
            "10",
            "--tolerance",
            "0.1",
        ],
        &["render", "decks/walk.deck", "--frames", "9-3"],
        &["render", "decks/walk.deck", "-o", "-"],
        &["render", "decks/walk.deck", "--paper", "b7"],
    ];
    for args in cases {
        let out = ovoid(args);
        assert_eq!(
            out.status.code(),
            Some(2),
            "{args:?}: {}",
            text(&out.stderr)
        );
    }
}

#[test]
fn a_missing_deck_exits_1() {
    let out = ovoid(&["check", "decks/no-such.deck"]);
    assert_eq!(out.status.code(), Some(1));
    assert!(
        text(&out.stderr).contains("no-such.deck"),
        "{}",
        text(&out.stderr)
    );
}

#[test]
fn device_formats_write_files_the_simulated_plotter_accepts() {
    let dir = tempfile::tempdir().unwrap();
    for (device, format) in [
        ("hp7475a", "hpgl"),
        ("grbl-servo", "gcode"),
        ("marlin-servo", "gcode"),
    ] {
        let stem = dir.path().join(device);
        let out = ovoid(&[
            "render",
            "decks/wave.deck",
            "--format",
            format,
            "--device",
            device,
            "--tile",
            "8x6",
            "-o",
            stem.to_str().unwrap(),
        ]);
        assert!(out.status.success(), "{device}: {}", text(&out.stderr));
        let file = dir.path().join(format!("{device}.{format}"));
        let sim = ovoid(&["sim", file.to_str().unwrap(), "--device", device]);
        let report = text(&sim.stdout);
        assert!(
            sim.status.success(),
            "{device}: {report}{}",
            text(&sim.stderr)
        );
        assert!(report.contains("device errors: 0"), "{report}");
    }
}

#[test]
fn a_drawing_off_the_plotters_paper_is_refused_unless_clipped() {
    let dir = tempfile::tempdir().unwrap();
    let stem = dir.path().join("big");
    // 10 mm per model unit: the figure is metres tall on the page.
    let args = |clip: bool| {
        let mut a = vec![
            "render",
            "decks/wave.deck",
            "--format",
            "hpgl",
            "--device",
            "hp7475a",
            "--frames",
            "1",
            "--scale",
            "10",
            "-o",
            stem.to_str().unwrap(),
        ];
        if clip {
            a.push("--clip");
        }
        a.into_iter().map(String::from).collect::<Vec<_>>()
    };
    let refused = ovoid(&args(false).iter().map(String::as_str).collect::<Vec<_>>());
    assert_eq!(refused.status.code(), Some(1), "{}", text(&refused.stderr));
    assert!(
        text(&refused.stderr).contains("--clip"),
        "the message says how to go on: {}",
        text(&refused.stderr)
    );
    assert_eq!(
        fs::read_dir(dir.path()).unwrap().count(),
        0,
        "nothing written"
    );
    let clipped = ovoid(&args(true).iter().map(String::as_str).collect::<Vec<_>>());
    assert!(clipped.status.success(), "{}", text(&clipped.stderr));
    assert!(dir.path().join("big.hpgl").exists());
}

#[test]
fn device_formats_need_a_matching_device() {
    let out = ovoid(&["render", "decks/wave.deck", "--format", "hpgl"]);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out.stderr));
    let out = ovoid(&[
        "render",
        "decks/wave.deck",
        "--format",
        "gcode",
        "--device",
        "hp7475a",
    ]);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out.stderr));
    assert!(
        text(&out.stderr).contains("--format hpgl"),
        "{}",
        text(&out.stderr)
    );
}

#[test]
fn sim_runs_a_deck_through_the_simulated_plotter() {
    let dir = tempfile::tempdir().unwrap();
    let svg = dir.path().join("drawn.svg");
    let out = ovoid(&[
        "sim",
        "decks/wave.deck",
        "--device",
        "hp7475a",
        "--tile",
        "8x6",
        "-o",
        svg.to_str().unwrap(),
    ]);
    let report = text(&out.stdout);
    assert!(out.status.success(), "{report}{}", text(&out.stderr));
    assert!(
        report.contains("frames:       46 on 1 sheet(s)"),
        "{report}"
    );
    assert!(report.contains("device errors: 0"), "{report}");
    let strokes: usize = report
        .lines()
        .find_map(|l| l.strip_prefix("pen down:"))
        .and_then(|l| l.split(" in ").nth(1))
        .and_then(|l| l.split_whitespace().next())
        .and_then(|n| n.parse().ok())
        .expect("pen down: … in N strokes");
    assert!(strokes > 46, "{report}");
    assert!(fs::read_to_string(&svg).unwrap().contains("<polyline"));
    let out = ovoid(&["sim", "decks/wave.deck"]);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out.stderr));
}

/// The figures `--stats` prints for the total: (pen-up mm, lifts).
fn total_after(stderr: &str) -> (f64, usize) {
    let line = stderr
        .lines()
        .skip_while(|l| *l != "total")
        .find_map(|l| l.trim().strip_prefix("after:"))
        .expect("a total after line");
    let num = |key: &str| -> f64 {
        let at = line.find(key).unwrap_or_else(|| panic!("{key} in {line}")) + key.len();
        line[at..]
            .trim_start()
            .split([' ', ','])
            .next()
            .unwrap()
            .parse()
            .unwrap()
    };
    let lifts = line
        .split(", ")
        .find_map(|p| p.strip_suffix(" lifts"))
        .unwrap()
        .parse()
        .unwrap();
    (num("pen-up"), lifts)
}

#[test]
fn render_optimizes_pen_travel_by_default() {
    let dir = tempfile::tempdir().unwrap();
    let stem = dir.path().join("w");
    let run = |extra: &[&str]| {
        let mut args = vec![
            "render",
            "decks/walk.deck",
            "--tile",
            "4x3",
            "--stats",
            "-o",
            stem.to_str().unwrap(),
        ];
        args.extend_from_slice(extra);
        let out = ovoid(&args);
        assert!(out.status.success(), "{}", text(&out.stderr));
        total_after(&text(&out.stderr))
    };
    let (raw_up, raw_lifts) = run(&["--no-optimize"]);
    let (up, lifts) = run(&[]);
    assert!(
        up < 0.6 * raw_up,
        "optimized pen-up {up} mm vs engine order {raw_up} mm"
    );
    assert!(lifts <= raw_lifts, "{lifts} lifts vs {raw_lifts}");
}

#[test]
fn every_documented_frames_form_can_be_typed_as_two_words() {
    // `-B` as its own word used to be taken for a flag.
    for (range, want) in [("-2", 2), ("2", 1), ("2-3", 2), ("46-", 3)] {
        let out = ovoid(&[
            "render",
            "decks/walk.deck",
            "--frames",
            range,
            "--format",
            "json",
            "-o",
            "-",
        ]);
        assert!(out.status.success(), "{range}: {}", text(&out.stderr));
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
        assert_eq!(
            v["frames"].as_array().map(Vec::len),
            Some(want),
            "--frames {range}"
        );
    }
}

#[test]
fn points_out_of_the_engines_range_are_refused_at_the_flag() {
    let out = ovoid(&["render", "decks/bow.deck", "--points", "1000000", "-o", "-"]);
    assert_eq!(out.status.code(), Some(2), "a usage error");
    let err = text(&out.stderr);
    assert!(
        err.contains("--points") && err.contains("3..=100000"),
        "{err}"
    );
    assert!(!err.contains("bow.deck:"), "not blamed on a card: {err}");
    let out = ovoid(&[
        "render",
        "decks/bow.deck",
        "--points",
        "100000",
        "--frames",
        "1",
        "--format",
        "json",
        "-o",
        "-",
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
}

#[test]
fn a_negative_margin_is_refused_at_the_flag() {
    let out = ovoid(&["render", "decks/bow.deck", "--margin=-5", "-o", "-"]);
    assert_eq!(out.status.code(), Some(2), "a usage error");
    let err = text(&out.stderr);
    assert!(err.contains("a margin is 0 mm or more, not -5"), "{err}");
    assert!(!err.contains("use a smaller --margin"), "{err}");
}

#[test]
fn check_refuses_what_render_refuses() {
    let dir = tempfile::tempdir().unwrap();
    for (name, text_of) in [
        ("empty.deck", ""),
        ("nodraw.deck", "ellipsoid a 10 10 10\n"),
    ] {
        let path = dir.path().join(name);
        fs::write(&path, text_of).unwrap();
        let p = path.to_str().unwrap();
        let check = ovoid(&["check", p]);
        let render = ovoid(&["render", p, "-o", "-"]);
        assert_eq!(check.status.code(), Some(1), "{name}");
        assert_eq!(render.status.code(), Some(1), "{name}");
        let (c, r) = (text(&check.stderr), text(&render.stderr));
        assert!(c.contains("no `draw` card"), "{name}: {c}");
        assert_eq!(c, r, "{name}: the same message");
    }
}

#[test]
fn an_action_error_is_said_once() {
    let dir = tempfile::tempdir().unwrap();
    let deck = dir.path().join("grow.deck");
    fs::write(
        &deck,
        "ellipsoid a 10 10 10\nview 0 0 300\nshift 0 0 300\ngrow 1e308\ndraw\n",
    )
    .unwrap();
    let out = ovoid(&["render", deck.to_str().unwrap(), "-o", "-"]);
    assert_eq!(out.status.code(), Some(1));
    let err = text(&out.stderr);
    assert_eq!(
        err.matches("gives non-finite coordinates").count(),
        1,
        "{err}"
    );
    assert!(err.contains("grow.deck:4:1: error: `grow`"), "{err}");
}

#[test]
fn quiet_says_nothing_and_ovoid_log_debug_says_what_was_done_with_timings() {
    let dir = tempfile::tempdir().expect("tempdir");
    let deck = crate::util::repo().join("decks/bow.deck");
    let deck = deck.to_str().unwrap();
    // By default the summary; with -q nothing at all.
    let o = crate::util::ovoid_in(&["render", deck, "--frames", "1-2", "-o", "b"], dir.path());
    assert!(o.status.success());
    assert!(crate::util::text(&o.stderr).contains("2 frame(s) → "));
    let o = crate::util::ovoid_in(
        &["-q", "render", deck, "--frames", "1-2", "-o", "q"],
        dir.path(),
    );
    assert!(o.status.success());
    assert_eq!(crate::util::text(&o.stderr), "", "-q prints nothing");
    // OVOID_LOG=debug: what was read, drawn, optimized and written, timed.
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_ovoid"))
        .current_dir(dir.path())
        .env("OVOID_LOG", "debug")
        .args(["render", deck, "--frames", "1-2", "-o", "d"])
        .output()
        .expect("ovoid runs");
    let err = crate::util::text(&o.stderr);
    assert!(o.status.success(), "{err}");
    crate::util::assert_mentions(
        &err,
        &[
            "debug: read ",
            "18 ellipsoid(s)",
            "debug: frame 1: ",
            "optimized in ",
            "moved 2 file(s) into place in ",
            " ms",
        ],
    );
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_ovoid"))
        .current_dir(dir.path())
        .env("OVOID_LOG", "debug")
        .args(["check", deck])
        .output()
        .expect("ovoid runs");
    crate::util::assert_mentions(
        &crate::util::text(&o.stderr),
        &["debug: read ", "debug: posed and drew 20 frame(s)"],
    );
}

#[test]
fn a_drawing_scaled_off_its_paper_is_a_warning_with_the_overflow_in_mm() {
    let dir = tempfile::tempdir().expect("tempdir");
    let deck = crate::util::repo().join("decks/walk.deck");
    let deck = deck.to_str().unwrap();
    for layout in [&[][..], &["--layers"][..]] {
        let mut args = vec![
            "render", deck, "--frames", "1-2", "--scale", "100", "-o", "w",
        ];
        args.extend(layout);
        let o = crate::util::ovoid_in(&args, dir.path());
        let err = crate::util::text(&o.stderr);
        assert!(o.status.success(), "{err}");
        crate::util::assert_mentions(
            &err,
            &[
                "warning: the drawing goes off the a4 paper: ",
                " mm past the ",
                "smaller --scale",
            ],
        );
    }
    // Fitted to the paper (no --scale), or a scale that fits: no word.
    for extra in [&[][..], &["--scale", "0.5"][..]] {
        let mut args = vec!["render", deck, "--frames", "1-2", "-o", "f"];
        args.extend(extra);
        let o = crate::util::ovoid_in(&args, dir.path());
        assert!(
            !crate::util::text(&o.stderr).contains("off the"),
            "{extra:?}"
        );
    }
}
