//! Colours end to end (issue 18): the `colour` card (also `color`), its
//! errors located at the card, each ellipsoid's colour per frame in the
//! script and the frame dump, `check`'s list, colour layers in SVG, pens on
//! HP-GL plotters and pen changes on one-pen devices.

use std::path::{Path, PathBuf};

use ovoid::colour::Rgb;
use ovoid::deck::{Action, ErrorKind, MemoryLoader, parse_str};
use ovoid::script;

use crate::util::bin::{assert_mentions, ovoid, ovoid_in, text};

const RED: Rgb = Rgb::new(200, 40, 40);
const BLUE: Rgb = Rgb::new(20, 20, 200);
const GREEN: Rgb = Rgb::new(20, 160, 20);

/// The four-colour deck: body black (red from frame 3), head red, left
/// arm blue, right arm green.
fn four() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/four_colours.deck")
}

const FIG: &str = "\
ellipsoid body 20 30 15
ellipsoid head 10 12 10
joint neck body 0 30 0 head 0 -12 0
";

fn errors(text: &str) -> Vec<ovoid::deck::Diagnostic> {
    parse_str(text, "t.deck", &MemoryLoader::new())
        .expect_err("the deck has errors")
        .diagnostics
}

#[test]
fn colour_and_color_cards_name_an_ellipsoid_by_name_or_number() {
    let deck = parse_str(
        &format!("{FIG}colour head 200 40 40\nCOLOR 1 20 20 200\nview 0 0 400\ndraw\n"),
        "t.deck",
        &MemoryLoader::new(),
    )
    .unwrap();
    assert_eq!(
        deck.actions[0].action,
        Action::Colour {
            ellipsoid: 1,
            colour: RED
        }
    );
    assert_eq!(
        deck.actions[1].action,
        Action::Colour {
            ellipsoid: 0,
            colour: BLUE
        }
    );
    assert_eq!(
        (deck.actions[1].span.line, deck.actions[1].span.col),
        (5, 1)
    );
}

#[test]
fn a_component_outside_0_to_255_is_located_at_its_word() {
    for (card, col, word) in [
        ("colour head 256 0 0", 13, "256"),
        ("colour head 0 -1 0", 15, "-1"),
        ("colour head 0 0 12.5", 17, "12.5"),
    ] {
        let d = errors(&format!("{FIG}{card}\nview 0 0 400\ndraw\n"));
        assert_eq!(d.len(), 1, "{card}: {d:#?}");
        assert_eq!(d[0].kind, ErrorKind::BadColourComponent, "{card}");
        assert_eq!((d[0].span.line, d[0].span.col), (4, col), "{card}");
        assert!(
            d[0].message.contains("from 0 to 255") && d[0].message.contains(word),
            "{card}: {}",
            d[0].message
        );
        assert!(d[0].help.as_deref().is_some_and(|h| h.contains("0 to 255")));
    }
    // A word that is no number is the number reader's error, at its word.
    let d = errors(&format!("{FIG}colour head red 0 0\nview 0 0 400\ndraw\n"));
    assert_eq!((d[0].kind, d[0].span.col), (ErrorKind::ExpectedNumber, 13));
}

#[test]
fn an_unknown_ellipsoid_offers_the_nearest_name() {
    let d = errors(&format!("{FIG}color haed 1 2 3\nview 0 0 400\ndraw\n"));
    assert_eq!(d.len(), 1, "{d:#?}");
    assert_eq!(d[0].kind, ErrorKind::UnknownName);
    assert_eq!((d[0].span.line, d[0].span.col), (4, 7));
    assert_eq!(d[0].message, "unknown ellipsoid 'haed'");
    assert_eq!(d[0].help.as_deref(), Some("did you mean `head`?"));
    let d = errors(&format!("{FIG}colour 3 1 2 3\nview 0 0 400\ndraw\n"));
    assert_eq!(d[0].kind, ErrorKind::NumberOutOfRange);
    let d = errors(&format!("{FIG}colour head 1 2\nview 0 0 400\ndraw\n"));
    assert_eq!(d[0].kind, ErrorKind::WrongArgumentCount);
    assert_eq!(d[0].help.as_deref(), Some("write: colour ELLIPSOID R G B"));
}

#[test]
fn a_bad_colour_card_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("bad.deck"),
        format!("{FIG}colour head 300 0 0\nview 0 0 400\nshift 0 0 400\ndraw\n"),
    )
    .unwrap();
    for args in [
        vec!["render", "bad.deck", "-o", "out"],
        vec!["render", "bad.deck", "--format", "json", "-o", "out"],
        vec![
            "render", "bad.deck", "--format", "hpgl", "--device", "hp7475a", "-o", "out",
        ],
    ] {
        let out = ovoid_in(&args, dir.path());
        assert_eq!(out.status.code(), Some(1), "{args:?}");
        assert_mentions(
            &text(&out.stderr),
            &["bad.deck:4:13: error: 'colour' component R", "help:"],
        );
        let files: Vec<_> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(files, ["bad.deck"], "{args:?} wrote something");
    }
}

#[test]
fn each_frame_carries_the_colours_from_the_card_on() {
    let deck = ovoid::deck::parse_file(&four()).unwrap();
    let frames: Vec<_> = script::frames(&deck)
        .unwrap()
        .collect::<Result<_, _>>()
        .unwrap();
    assert_eq!(frames.len(), 3);
    let black = Rgb::BLACK;
    assert_eq!(frames[0].colours, [black, RED, BLUE, GREEN]);
    assert_eq!(frames[1].colours, [black, RED, BLUE, GREEN]);
    assert_eq!(frames[2].colours, [RED, RED, BLUE, GREEN]);
    // A deck without a colour card carries none: every line the default.
    let plain = parse_str(
        &format!("{FIG}view 0 0 400\nshift 0 0 400\ndraw\n"),
        "t.deck",
        &MemoryLoader::new(),
    )
    .unwrap();
    let f = script::frames(&plain).unwrap().next().unwrap().unwrap();
    assert!(!f.coloured());
    assert_eq!(f.colour(1), Rgb::BLACK);
}

#[test]
fn the_frame_dump_gives_every_ellipsoid_its_colour_in_every_frame() {
    let out = ovoid(&[
        "render",
        four().to_str().unwrap(),
        "--format",
        "json",
        "-o",
        "-",
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let colours: Vec<Vec<String>> = v["frames"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| {
            f["ellipsoids"]
                .as_array()
                .unwrap()
                .iter()
                .map(|e| e["colour"].as_str().unwrap().to_string())
                .collect()
        })
        .collect();
    let row = |body: &'static str| vec![body, "#c82828", "#1414c8", "#14a014"];
    assert_eq!(colours, [row("#000000"), row("#000000"), row("#c82828")]);
    // A deck without colour cards dumps black.
    let walk = Path::new(env!("CARGO_MANIFEST_DIR")).join("decks/walk.deck");
    let out = ovoid(&[
        "render",
        walk.to_str().unwrap(),
        "--format",
        "json",
        "--frames",
        "1",
        "-o",
        "-",
    ]);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for e in v["frames"][0]["ellipsoids"].as_array().unwrap() {
        assert_eq!(e["colour"], "#000000");
    }
}

#[test]
fn check_lists_the_colours_in_order_of_first_use() {
    let out = ovoid(&["check", four().to_str().unwrap()]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let t = text(&out.stdout);
    assert_mentions(
        &t,
        &[
            "colours: 4 (pens in order of first use)",
            "    1 #000000  body\n",
            "    2 #c82828  head, body\n",
            "    3 #1414c8  larm\n",
            "    4 #14a014  rarm\n",
        ],
    );
    // A deck without colour cards lists none.
    let walk = Path::new(env!("CARGO_MANIFEST_DIR")).join("decks/walk.deck");
    let out = ovoid(&["check", walk.to_str().unwrap()]);
    assert!(!text(&out.stdout).contains("colours:"));
}
