//! The exact engine on every bundled deck, checked frame by frame against
//! the independent ray-casting oracle (tests/oracle), and the CLI's
//! handling of frames the exact engine cannot draw.

use std::fs;

use ovoid::hidden::{EngineOptions, Method, Sampling, render};
use ovoid::script;

use crate::util::{decks, oracle, ovoid};

#[test]
fn every_deck_matches_the_ray_casting_oracle() {
    let decks = decks();
    assert!(decks.len() >= 5, "{decks:?}");
    for path in decks {
        let deck = ovoid::deck::parse_file(&path).expect("bundled deck parses");
        let total = script::frame_count(&deck) as usize;
        // Up to 12 frames spread over the deck, the first and last included.
        let step = total.div_ceil(12).max(1);
        let mut checked = 0;
        for frame in script::frames(&deck).expect("deck runs") {
            let frame = frame.expect("frame poses");
            if (frame.index - 1) % step != 0 && frame.index != total {
                continue;
            }
            let truth = oracle::truth(&frame, 2e-4);
            let tol = 1e-3 * truth.extent;
            let opts = EngineOptions {
                method: Method::Exact,
                sampling: Sampling::Tolerance(0.1 * tol),
                pretest: true,
                // The outlines alone (tests/creases.rs checks the creases).
                creases: false,
            };
            let r = render(&frame, &opts).expect("frame draws");
            if let Err(e) = oracle::compare(&r.drawing, &truth, tol) {
                panic!("{} frame {}: {e}", path.display(), frame.index);
            }
            checked += 1;
        }
        assert!(checked > 0, "{}", path.display());
    }
}

#[test]
fn the_cli_refuses_a_frame_with_the_eye_inside_an_ellipsoid() {
    let dir = tempfile::tempdir().unwrap();
    let cases = [
        // The eye (0, 0, 0) inside the ball.
        (
            "inside",
            "ellipsoid ball 2 2 2\nview 0 0 10\ndraw\n",
            "inside or on",
        ),
        // The ball crosses the eye's plane z = 0.
        (
            "crossing",
            "ellipsoid ball 2 2 2\nshift 5 0 1\nview 0 0 10\ndraw\n",
            "not wholly in front",
        ),
        // Wholly behind the eye.
        (
            "behind",
            "ellipsoid ball 2 2 2\nshift 0 0 -20\nview 0 0 10\ndraw\n",
            "not wholly in front",
        ),
    ];
    for (name, text, says) in cases {
        let deck = dir.path().join(format!("{name}.deck"));
        fs::write(&deck, text).unwrap();
        for method in ["exact", "1974"] {
            let outdir = dir.path().join(format!("{name}-{method}"));
            fs::create_dir(&outdir).unwrap();
            let out = outdir.join(name);
            let o = ovoid(&[
                "render",
                deck.to_str().unwrap(),
                "-o",
                out.to_str().unwrap(),
                "--method",
                method,
            ]);
            let err = String::from_utf8_lossy(&o.stderr);
            if method == "1974" && name == "crossing" {
                // The report's outline (the great circle at z = 1) is in
                // front: the 1974 method draws it.
                continue;
            }
            assert_eq!(o.status.code(), Some(1), "{name} {method}: {err}");
            assert!(err.contains("ball"), "{name} {method}: {err}");
            if method == "exact" {
                assert!(err.contains(says), "{name}: {err}");
                // Named at the `draw` card, the deck's last line.
                let line = text.lines().count();
                assert!(
                    err.contains(&format!("{name}.deck:{line}:")),
                    "{name}: {err}"
                );
            }
            assert!(!err.contains("NaN") && !err.contains("inf"), "{err}");
            let written: Vec<_> = fs::read_dir(&outdir).unwrap().flatten().collect();
            assert!(written.is_empty(), "{name} {method}: wrote {written:?}");
        }
    }
}

#[test]
fn the_cli_prints_stats_per_frame() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("wave");
    let o = ovoid(&[
        "render",
        "decks/wave.deck",
        "-o",
        out.to_str().unwrap(),
        "--stats",
        "--frames",
        "1-3",
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    for k in 1..=3 {
        let line = err
            .lines()
            .find(|l| l.starts_with(&format!("frame {k}: ")))
            .unwrap_or_else(|| panic!("no stats line for frame {k}: {err}"));
        for word in ["ellipsoids", "outline points", "runs", "tests", "ms"] {
            assert!(line.contains(word), "{line}");
        }
    }
}
