//! Every 1974 deck keeps its meaning to the last bit: random 1974 decks
//! (a fixed pseudo-random set, every action card, nested `repeat`s, names
//! and numbers as references) posed by the engine, compared bit for bit
//! with the poses the engine gave them before deck language 2 existed.
//!
//! The reference poses in `tests/fixtures/lang1974/` were written by this
//! test (`OVOID_BLESS_1974=1`) on the code of commit b49a6d7, before any
//! card of language 2 was added; they must never be blessed again.

use std::fmt::Write as _;
use std::fs;
use std::path::PathBuf;

use ovoid::deck::{MemoryLoader, parse_str};
use ovoid::script::{frame_count, frames};

use crate::util::{lcg, repo};

/// How many random decks.
const DECKS: u64 = 48;

/// The human figure's joints, each with an ellipsoid on it (name, then the
/// other side's ellipsoid), and every ellipsoid.
const JOINTS: [(&str, &str); 9] = [
    ("l_knee", "l_thigh"),
    ("r_knee", "r_thigh"),
    ("l_hip", "pelvis"),
    ("r_hip", "pelvis"),
    ("l_elbow", "l_upper_arm"),
    ("r_shoulder", "chest"),
    ("spine", "belly"),
    ("skull", "neck"),
    ("l_ankle", "l_shin"),
];
const ELLIPSOIDS: [&str; 6] = ["head", "pelvis", "l_hand", "r_foot", "chest", "l_shin"];

/// A random number as a deck would write it: a few decimals, sometimes an
/// exponent or a sign.
fn number(next: &mut impl FnMut() -> f64, scale: f64) -> String {
    let v = (next() * 2.0 - 1.0) * scale;
    match (next() * 4.0) as u32 {
        0 => format!("{v:.0}"),
        1 => format!("{v:.3}"),
        2 => format!("{:.2}e1", v / 10.0),
        _ => format!("{v:.1}"),
    }
}

fn axis(next: &mut impl FnMut() -> f64) -> &'static str {
    ["x", "y", "z", "1", "2", "3", "X"][(next() * 7.0) as usize]
}

/// One random action card (or a `repeat` block, to `depth`).
fn card(next: &mut impl FnMut() -> f64, depth: u32, out: &mut String) {
    let pick = (next() * 10.0) as u32;
    match pick {
        0 => {
            let _ = writeln!(
                out,
                "shift {} {} {}",
                number(next, 20.0),
                number(next, 20.0),
                number(next, 20.0)
            );
        }
        1 => {
            let e = ELLIPSOIDS[(next() * 6.0) as usize];
            let _ = writeln!(out, "rotate {} {} {e}", number(next, 90.0), axis(next));
        }
        2 => {
            let _ = writeln!(
                out,
                "rotate {} {} {} {} {}",
                number(next, 90.0),
                axis(next),
                number(next, 30.0),
                number(next, 30.0),
                number(next, 30.0)
            );
        }
        3 | 4 => {
            let (j, e) = JOINTS[(next() * 9.0) as usize];
            // Sometimes the joint by number (its place in human.deck).
            let _ = writeln!(out, "bend {j} {e} {} {}", number(next, 40.0), axis(next));
        }
        5 => {
            let f = 0.8 + next() * 0.4;
            let _ = writeln!(out, "grow {f:.4}");
        }
        6 => {
            let _ = writeln!(out, "ground");
        }
        7 => {
            let _ = writeln!(
                out,
                "view {} {} {}",
                number(next, 50.0),
                number(next, 50.0),
                format_args!("{:.1}", 800.0 + next() * 900.0)
            );
        }
        8 if depth < 3 => {
            let n = (next() * 4.0) as u32;
            let _ = writeln!(out, "repeat {n}");
            for _ in 0..1 + (next() * 4.0) as u32 {
                card(next, depth + 1, out);
            }
            let _ = writeln!(out, "draw\nend");
        }
        _ => {
            let e = 1 + (next() * 18.0) as u32;
            let _ = writeln!(
                out,
                "colour {e} {} {} {}",
                (next() * 256.0) as u32,
                (next() * 256.0) as u32,
                (next() * 256.0) as u32
            );
        }
    }
}

/// The random 1974 deck number `seed`.
fn deck_text(seed: u64) -> String {
    let mut next = lcg(0x1974_0000 + seed);
    let mut out = String::from("include \"figures/human.deck\"\nground\nshift 0 0 1200\n");
    let _ = writeln!(out, "view 0 100 1200");
    for _ in 0..4 + (next() * 10.0) as u32 {
        card(&mut next, 0, &mut out);
        if next() < 0.4 {
            out.push_str("draw\n");
        }
    }
    out.push_str("draw\n");
    out
}

/// The poses of every frame, each number in Rust's shortest exact form.
fn poses(text: &str) -> String {
    let human = fs::read_to_string(repo().join("decks/figures/human.deck")).expect("human.deck");
    let loader = MemoryLoader::new().with("figures/human.deck", human);
    let deck = parse_str(text, "random.deck", &loader).expect("a random 1974 deck parses");
    let mut out = format!("frames {}\n", frame_count(&deck));
    let script = match frames(&deck) {
        Ok(s) => s,
        Err(e) => return format!("{out}error {e}\n"),
    };
    for frame in script {
        let frame = match frame {
            Ok(f) => f,
            Err(e) => {
                let _ = writeln!(out, "error {e}");
                break;
            }
        };
        let _ = writeln!(
            out,
            "frame {} {} view {:?}",
            frame.index,
            frame.card.file_line(),
            frame.view.to_array()
        );
        for (i, e) in frame.ellipsoids.iter().enumerate() {
            let _ = writeln!(
                out,
                "  {} {:?} {:?} {:?} {}",
                e.name,
                e.centre.to_array(),
                e.axes.to_array(),
                e.rotation.to_cols_array(),
                frame.colour(i)
            );
        }
    }
    out
}

fn fixture(seed: u64) -> PathBuf {
    repo().join(format!("tests/fixtures/lang1974/{seed:02}.poses"))
}

#[test]
fn random_1974_decks_pose_as_before_language_2() {
    let bless = std::env::var_os("OVOID_BLESS_1974").is_some();
    if bless {
        fs::create_dir_all(repo().join("tests/fixtures/lang1974")).expect("fixture dir");
    }
    let mut frames_seen = 0;
    for seed in 0..DECKS {
        let text = deck_text(seed);
        let got = poses(&text);
        let path = fixture(seed);
        if bless {
            fs::write(&path, format!("{text}----\n{got}")).expect("write fixture");
            continue;
        }
        let saved = fs::read_to_string(&path).expect("the fixture exists");
        let (saved_text, saved_poses) = saved.split_once("----\n").expect("fixture layout");
        assert_eq!(saved_text, text, "deck {seed} is generated as before");
        assert_eq!(got, saved_poses, "deck {seed} poses as before:\n{text}");
        frames_seen += got.matches("\nframe ").count();
    }
    if !bless {
        assert!(frames_seen > 200, "the decks make frames: {frames_seen}");
    }
}
