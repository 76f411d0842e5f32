//! One error style for every error in a deck, found while reading it or
//! while drawing it: `file:line:col: error: message`, then a help line that
//! says what to do about this error (not a generic one).

use crate::util::{ovoid_in, text};

const BALL: &str = "ellipsoid ball 20 20 20\nview 0 0 300\n";

/// The generic advice no error should fall back on.
const GENERIC: &str = "fix the card named above";

fn errors_of(deck: &str) -> Vec<(String, String)> {
    let dir = tempfile::tempdir().expect("tempdir");
    std::fs::write(dir.path().join("d.deck"), deck).unwrap();
    let mut out = Vec::new();
    for cmd in ["check", "render"] {
        let args: &[&str] = match cmd {
            "check" => &["check", "d.deck"],
            _ => &["render", "d.deck", "-o", "x"],
        };
        let o = ovoid_in(args, dir.path());
        assert_eq!(o.status.code(), Some(1), "{cmd}: {deck}");
        out.push((cmd.to_string(), text(&o.stderr)));
    }
    out
}

#[test]
fn reading_and_drawing_errors_share_one_format_with_specific_help() {
    let cases = [
        // Found while drawing.
        (
            format!("{BALL}shift 0 0 10\ndraw\n"),
            "d.deck:4:1: error: frame 1: the eye (0, 0, 0) is inside or on ellipsoid `ball`",
            "move the view or the figure",
        ),
        (
            format!("{BALL}shift 0 0 -300\ndraw\n"),
            "d.deck:4:1: error: frame 1: ellipsoid `ball` spans depths",
            "shift the figure further away",
        ),
        // What overflowed is said, not a bad semi-axis that is not there.
        (
            format!("{BALL}shift 0 0 1e308\ndraw\n"),
            "d.deck:4:1: error: frame 1: ellipsoid `ball` has no elliptical outline: its centre (0, 0, 1e308) is too far out",
            "keep positions and sizes within",
        ),
        // Found while running the cards.
        (
            format!("{BALL}shift 0 0 300\ngrow 1e308\ndraw\n"),
            "d.deck:4:1: error: `grow` gives non-finite coordinates",
            "use smaller numbers",
        ),
        (
            "ellipsoid ball 20 20 20\nshift 0 0 300\ndraw\n".to_string(),
            "d.deck:3:1: error: `draw` before any `view` card",
            "add a `view X Y Z` card",
        ),
        // Found while reading.
        (
            format!("{BALL}shift 0 0 1x\ndraw\n"),
            "d.deck:3:11: error: malformed number '1x'",
            "write a plain decimal number",
        ),
        (
            format!("{BALL}end\ndraw\n"),
            "d.deck:3:1: error: 'end' without",
            "remove this `end`",
        ),
    ];
    for (deck, first, help) in cases {
        for (cmd, err) in errors_of(&deck) {
            let lines: Vec<&str> = err.lines().collect();
            assert!(
                lines.first().is_some_and(|l| l.starts_with(first)),
                "{cmd}: {deck}\nwanted a first line starting {first:?}, got:\n{err}"
            );
            assert!(
                lines.iter().filter(|l| l.contains(": error: ")).count() == 1,
                "{cmd}: one error, said once:\n{err}"
            );
            let last = lines.last().unwrap_or(&"");
            assert!(
                last.starts_with("  help: ") && last.contains(help),
                "{cmd}: {deck}\nwanted help with {help:?}, got:\n{err}"
            );
            assert!(!err.contains(GENERIC), "{cmd}: generic help:\n{err}");
            assert!(
                !err.starts_with("error: "),
                "{cmd}: not located first:\n{err}"
            );
        }
    }
}
