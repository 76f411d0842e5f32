//! The real `ovoid` binary on every bundled deck, and on bad input.

use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn ovoid(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ovoid"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("the ovoid binary runs")
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

/// Every `.deck` file under `decks/`, figures included.
fn all_decks() -> Vec<PathBuf> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        for entry in fs::read_dir(dir).expect("decks/ is readable").flatten() {
            let p = entry.path();
            if p.is_dir() {
                walk(&p, out);
            } else if p.extension().is_some_and(|e| e == "deck") {
                out.push(p);
            }
        }
    }
    let mut out = Vec::new();
    walk(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("decks"),
        &mut out,
    );
    out.sort();
    out
}

/// The decks that draw (the files in `decks/figures/` only define figures).
fn animation_decks() -> Vec<PathBuf> {
    all_decks()
        .into_iter()
        .filter(|p| {
            p.parent()
                .is_some_and(|d| d.file_name().is_some_and(|n| n == "decks"))
        })
        .collect()
}

fn frame_count(check_stdout: &str) -> usize {
    check_stdout
        .lines()
        .find_map(|l| l.strip_prefix("frames: "))
        .and_then(|n| n.trim().parse().ok())
        .expect("check prints `frames: N`")
}

#[test]
fn the_bundled_decks_are_there() {
    let decks = animation_decks();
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
    for deck in animation_decks() {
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
    for deck in animation_decks() {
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
    assert_eq!(svg.matches("inkscape:label=\"frame 000").count(), 4);
}

#[test]
fn a_bad_deck_exits_1_with_its_location_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let deck = dir.path().join("bad.deck");
    fs::write(
        &deck,
        "ellipsoid body 1 2 3\nview 0 0 100\ndraw\nshfit 1 2 3\n",
    )
    .unwrap();
    let out_stem = dir.path().join("bad");
    let out = ovoid(&[
        "render",
        deck.to_str().unwrap(),
        "-o",
        out_stem.to_str().unwrap(),
    ]);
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
    let deck = dir.path().join("behind.deck");
    // The second frame moves the sphere behind the observer.
    fs::write(
        &deck,
        "ellipsoid ball 10 10 10\nview 0 0 100\nshift 0 0 200\ndraw\nshift 0 0 -400\ndraw\n",
    )
    .unwrap();
    let out_stem = dir.path().join("behind");
    let out = ovoid(&[
        "render",
        deck.to_str().unwrap(),
        "-o",
        out_stem.to_str().unwrap(),
    ]);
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
