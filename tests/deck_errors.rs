//! Decks that do not parse: one test per kind of error, each asserting the
//! kind, the message and `file:line:col`, plus error recovery and robustness.

use ovoid::deck::{Diagnostic, ErrorKind, MemoryLoader, parse_file, parse_str};
use proptest::prelude::*;

/// The figure most tests start from (lines 1 to 4).
const FIG: &str = "\
ellipsoid thigh 1 4 1
ellipsoid shin 1 3 1
ellipsoid foot 1 1 2
joint knee thigh 0 -4 0 shin 0 3 0
";

fn errors_with(text: &str, loader: &MemoryLoader) -> Vec<Diagnostic> {
    match parse_str(text, "t.deck", loader) {
        Ok(d) => panic!("expected errors, the deck parsed: {d:?}"),
        Err(e) => {
            assert!(
                !e.diagnostics.is_empty(),
                "an error has at least one diagnostic"
            );
            e.diagnostics
        }
    }
}

fn errors(text: &str) -> Vec<Diagnostic> {
    errors_with(text, &MemoryLoader::new())
}

/// The single error of `text`, checked for kind, `line:col` and message.
fn only(text: &str, kind: ErrorKind, at: (u32, u32), message: &str) -> Diagnostic {
    let d = errors(text);
    assert_eq!(d.len(), 1, "expected exactly one error, got {d:#?}");
    check(&d[0], kind, "t.deck", at, message);
    d[0].clone()
}

fn check(d: &Diagnostic, kind: ErrorKind, file: &str, at: (u32, u32), message: &str) {
    assert_eq!(d.kind, kind, "kind of {d}");
    assert_eq!(
        (&*d.span.file, d.span.line, d.span.col),
        (file, at.0, at.1),
        "place of {d}"
    );
    assert_eq!(d.message, message, "message of {d}");
}

#[test]
fn unknown_keyword_suggests_the_nearest() {
    let d = only(
        "view 0 0 1\n  drwa\n",
        ErrorKind::UnknownKeyword,
        (2, 3),
        "unknown card keyword 'drwa'",
    );
    assert_eq!(d.help.as_deref(), Some("did you mean `draw`?"));
    assert_eq!(
        d.to_string(),
        "t.deck:2:3: error: unknown card keyword 'drwa'\n  help: did you mean `draw`?"
    );
    // nothing close: the help lists the cards
    let d = only(
        "xyzzyq\n",
        ErrorKind::UnknownKeyword,
        (1, 1),
        "unknown card keyword 'xyzzyq'",
    );
    let help = d.help.unwrap_or_default();
    assert!(
        help.starts_with("the cards are: ellipsoid, joint, include, draw"),
        "{help}"
    );
}

#[test]
fn wrong_number_of_arguments_says_what_the_card_takes() {
    let d = only(
        "shift 1 2\n",
        ErrorKind::WrongArgumentCount,
        (1, 1),
        "expected 3 numbers after 'shift' (X Y Z), found 2",
    );
    assert_eq!(d.help.as_deref(), Some("write: shift X Y Z"));
    only(
        "draw now\n",
        ErrorKind::WrongArgumentCount,
        (1, 1),
        "expected no arguments after 'draw', found 1",
    );
    only(
        &format!("{FIG}bend knee thigh 30\n"),
        ErrorKind::WrongArgumentCount,
        (5, 1),
        "expected 4 arguments after 'bend' (JOINT ELLIPSOID A AXIS), found 3",
    );
    let d = only(
        &format!("{FIG}rotate 30 y 1 2\n"),
        ErrorKind::WrongArgumentCount,
        (5, 1),
        "expected 3 or 5 arguments after 'rotate' (A AXIS ELLIPSOID or A AXIS X Y Z), found 4",
    );
    assert_eq!(
        d.help.as_deref(),
        Some("write: rotate A AXIS ELLIPSOID, or rotate A AXIS X Y Z")
    );
    only(
        "ellipsoid e 1 1\n",
        ErrorKind::WrongArgumentCount,
        (1, 1),
        "expected 4 arguments after 'ellipsoid' (NAME V1 V2 V3), found 3",
    );
}

#[test]
fn malformed_number() {
    only(
        "shift 1 2.3.4 5\n",
        ErrorKind::MalformedNumber,
        (1, 9),
        "malformed number '2.3.4' for Y in 'shift'",
    );
}

#[test]
fn non_finite_numbers_are_rejected() {
    only(
        "shift 1 inf 0\n",
        ErrorKind::NonFiniteNumber,
        (1, 9),
        "number 'inf' for Y in 'shift' is not finite",
    );
    only(
        "view 0 0 -NaN\n",
        ErrorKind::NonFiniteNumber,
        (1, 10),
        "number '-NaN' for Z in 'view' is not finite",
    );
    only(
        "grow 1e999\n",
        ErrorKind::NonFiniteNumber,
        (1, 6),
        "number '1e999' for F in 'grow' is not finite",
    );
}

#[test]
fn expected_a_number() {
    only(
        "shift 1 up 0\n",
        ErrorKind::ExpectedNumber,
        (1, 9),
        "expected a number for Y in 'shift', found 'up'",
    );
}

#[test]
fn non_positive_semi_axis() {
    only(
        "ellipsoid e 1 0 1\n",
        ErrorKind::NonPositiveSemiAxis,
        (1, 15),
        "semi-axis V2 of ellipsoid 'e' must be > 0, found 0",
    );
    only(
        "ellipsoid e 1 1 -2\n",
        ErrorKind::NonPositiveSemiAxis,
        (1, 17),
        "semi-axis V3 of ellipsoid 'e' must be > 0, found -2",
    );
}

#[test]
fn grow_factor_must_be_positive() {
    only(
        "grow 0\n",
        ErrorKind::NonPositiveGrowth,
        (1, 6),
        "'grow' factor F must be > 0, found 0",
    );
    only(
        "grow -0.5\n",
        ErrorKind::NonPositiveGrowth,
        (1, 6),
        "'grow' factor F must be > 0, found -0.5",
    );
}

#[test]
fn view_distance_must_be_positive() {
    only(
        "view 1 2 0\n",
        ErrorKind::NonPositiveViewDistance,
        (1, 10),
        "'view' distance Z (d_z) must be > 0, found 0",
    );
}

#[test]
fn repeat_count_must_be_whole_and_not_negative() {
    only(
        "repeat -1\nend\n",
        ErrorKind::BadRepeatCount,
        (1, 8),
        "'repeat' count must be a whole number >= 0, found -1",
    );
    only(
        "repeat 2.5\nend\n",
        ErrorKind::BadRepeatCount,
        (1, 8),
        "'repeat' count must be a whole number >= 0, found 2.5",
    );
    only(
        "repeat 18446744073709551616\nend\n",
        ErrorKind::BadRepeatCount,
        (1, 8),
        "'repeat' count 18446744073709551616 is too large (at most 18446744073709551615)",
    );
}

#[test]
fn end_without_repeat() {
    only(
        "draw\n end\n",
        ErrorKind::EndWithoutRepeat,
        (2, 2),
        "'end' without a matching 'repeat'",
    );
}

#[test]
fn repeat_never_closed_points_at_the_repeat() {
    only(
        "repeat 2\n  repeat 3\n  end\ndraw\n",
        ErrorKind::UnclosedRepeat,
        (1, 1),
        "'repeat' is never closed: expected a matching 'end'",
    );
}

#[test]
fn repeat_and_end_balance_within_each_file() {
    let loader = MemoryLoader::new().with("open.deck", "repeat 2\n");
    let d = errors_with("include \"open.deck\"\nend\n", &loader);
    assert_eq!(d.len(), 2, "{d:#?}");
    check(
        &d[0],
        ErrorKind::UnclosedRepeat,
        "open.deck",
        (1, 1),
        "'repeat' is never closed: expected a matching 'end'",
    );
    check(
        &d[1],
        ErrorKind::EndWithoutRepeat,
        "t.deck",
        (2, 1),
        "'end' without a matching 'repeat'",
    );
}

#[test]
fn repeat_nested_too_deep() {
    let depth = ovoid::deck::MAX_REPEAT_DEPTH;
    let text = format!(
        "{}{}",
        "repeat 1\n".repeat(depth + 1),
        "end\n".repeat(depth + 1)
    );
    only(
        &text,
        ErrorKind::RepeatTooDeep,
        (depth as u32 + 1, 1),
        "'repeat' blocks nested more than 64 deep",
    );
}

#[test]
fn unknown_name_suggests_the_nearest_defined_name() {
    let d = only(
        &format!("{FIG}rotate 10 x thihg\n"),
        ErrorKind::UnknownName,
        (5, 13),
        "unknown ellipsoid 'thihg'",
    );
    assert_eq!(d.help.as_deref(), Some("did you mean `thigh`?"));
    let d = only(
        &format!("{FIG}bend kne shin 10 x\n"),
        ErrorKind::UnknownName,
        (5, 6),
        "unknown joint 'kne'",
    );
    assert_eq!(d.help.as_deref(), Some("did you mean `knee`?"));
}

#[test]
fn unknown_name_prefers_a_case_insensitive_match() {
    let text = "ellipsoid Shin 1 1 1\nellipsoid shix 1 1 1\njoint j Shin 0 0 0 shix 0 0 0\nrotate 1 x shin\n";
    let d = only(
        text,
        ErrorKind::UnknownName,
        (4, 12),
        "unknown ellipsoid 'shin'",
    );
    assert_eq!(d.help.as_deref(), Some("did you mean `Shin`?"));
}

#[test]
fn number_out_of_range() {
    only(
        &format!("{FIG}rotate 10 x 0\n"),
        ErrorKind::NumberOutOfRange,
        (5, 13),
        "ellipsoid number 0 is out of range: there are 3 ellipsoids (numbered 1 to 3)",
    );
    only(
        &format!("{FIG}bend 7 1 10 x\n"),
        ErrorKind::NumberOutOfRange,
        (5, 6),
        "joint number 7 is out of range: there is only 1 joint",
    );
    only(
        &format!("{FIG}rotate 10 x 1.5\n"),
        ErrorKind::NumberOutOfRange,
        (5, 13),
        "ellipsoid number 1.5 is not a whole number: there are 3 ellipsoids (numbered 1 to 3)",
    );
}

#[test]
fn duplicate_name_points_at_the_second_and_names_the_first() {
    only(
        "ellipsoid a 1 1 1\nellipsoid b 1 1 1\nellipsoid  a 2 2 2\n",
        ErrorKind::DuplicateName,
        (3, 12),
        "duplicate ellipsoid name 'a': already defined at line 1",
    );
}

#[test]
fn joint_connecting_an_ellipsoid_to_itself() {
    only(
        "ellipsoid a 1 1 1\njoint j a 0 0 0 1 0 0 0\n",
        ErrorKind::SelfJoint,
        (2, 17),
        "joint 'j' connects ellipsoid 'a' to itself",
    );
}

#[test]
fn bend_ellipsoid_must_be_on_the_joint() {
    let d = only(
        &format!("{FIG}bend knee foot 10 x\n"),
        ErrorKind::BendEllipsoidNotOnJoint,
        (5, 11),
        "ellipsoid 'foot' is not on joint 'knee', which connects 'thigh' and 'shin'",
    );
    assert!(d.help.is_some_and(|h| h.contains("'thigh' or 'shin'")));
}

#[test]
fn definition_after_the_first_action_card() {
    let d = only(
        "ellipsoid a 1 1 1\nview 0 0 9\nellipsoid b 1 1 1\n",
        ErrorKind::DefinitionAfterAction,
        (3, 1),
        "'ellipsoid' card after the first action card (at line 2)",
    );
    assert!(d.help.is_some());
}

#[test]
fn bad_axis() {
    only(
        "rotate 30 w 0 0 0\n",
        ErrorKind::BadAxis,
        (1, 11),
        "expected an axis (x, y, z or 1, 2, 3) for AXIS in 'rotate', found 'w'",
    );
    only(
        &format!("{FIG}bend knee thigh 30 4\n"),
        ErrorKind::BadAxis,
        (5, 20),
        "expected an axis (x, y, z or 1, 2, 3) for AXIS in 'bend', found '4'",
    );
}

#[test]
fn expected_a_name_for_a_definition() {
    only(
        "ellipsoid 3 1 1 1\n",
        ErrorKind::ExpectedName,
        (1, 11),
        "expected a name after 'ellipsoid', found the number '3' \
         (names start with a letter and hold letters, digits, '_', '-' and '.')",
    );
    only(
        "ellipsoid 1a 1 1 1\n",
        ErrorKind::ExpectedName,
        (1, 11),
        "expected a name after 'ellipsoid', found '1a' \
         (names start with a letter and hold letters, digits, '_', '-' and '.')",
    );
    only(
        "ellipsoid a$b 1 1 1\n",
        ErrorKind::InvalidName,
        (1, 11),
        "'a$b' is not a valid name for 'ellipsoid': \
         names start with a letter and hold letters, digits, '_', '-' and '.'",
    );
}

#[test]
fn include_loop_names_the_chain() {
    let loader = MemoryLoader::new()
        .with("a.deck", "include \"b.deck\"\n")
        .with("b.deck", "draw\n include \"a.deck\"\n");
    let d = errors_with("include \"a.deck\"\n", &loader);
    assert_eq!(d.len(), 1, "{d:#?}");
    check(
        &d[0],
        ErrorKind::IncludeLoop,
        "b.deck",
        (2, 10),
        "include loop: a.deck -> b.deck -> a.deck",
    );
    // a file including itself, also through `./`
    let loader = MemoryLoader::new().with("t.deck", "");
    let d = errors_with("include \"./t.deck\"\n", &loader);
    check(
        &d[0],
        ErrorKind::IncludeLoop,
        "t.deck",
        (1, 9),
        "include loop: t.deck -> ./t.deck",
    );
}

#[test]
fn missing_include_is_an_error_at_the_include_card() {
    let loader = MemoryLoader::new().with("decks/fig.deck", "include \"parts/arm.deck\"\n");
    let d = match parse_str("draw\ninclude \"fig.deck\"\n", "decks/main.deck", &loader) {
        Ok(_) => panic!("expected an error"),
        Err(e) => e.diagnostics,
    };
    assert_eq!(d.len(), 1, "{d:#?}");
    check(
        &d[0],
        ErrorKind::MissingInclude,
        "decks/fig.deck",
        (1, 9),
        "included file 'decks/parts/arm.deck' not found",
    );
    assert_eq!(
        d[0].help.as_deref(),
        Some("an include path is relative to the including file's directory ('decks')")
    );
}

#[test]
fn include_needs_a_quoted_path() {
    only(
        "include fig.deck\n",
        ErrorKind::ExpectedPath,
        (1, 9),
        "expected a quoted path after 'include', found 'fig.deck'",
    );
    only(
        "include \"fig.deck\n",
        ErrorKind::UnterminatedString,
        (1, 9),
        "unterminated string: expected a closing '\"'",
    );
}

#[test]
fn includes_nested_too_deep() {
    let mut loader = MemoryLoader::new();
    for i in 0..100 {
        loader.insert(
            format!("f{i}.deck"),
            format!("include \"f{}.deck\"\n", i + 1),
        );
    }
    let d = errors_with("include \"f0.deck\"\n", &loader);
    assert_eq!(d.len(), 1, "{d:#?}");
    // t.deck is depth 1, f0 depth 2, ...: f62.deck holds the 64th include
    check(
        &d[0],
        ErrorKind::IncludeTooDeep,
        "f62.deck",
        (1, 9),
        "includes nested more than 64 deep",
    );
}

#[test]
fn errors_in_an_included_file_are_located_there() {
    let loader =
        MemoryLoader::new().with("sub/fig.deck", "ellipsoid a 1 1 1\n\nellipsoid b 1 x 1\n");
    let d = match parse_str("include \"fig.deck\"\n", "sub/main.deck", &loader) {
        Ok(_) => panic!("expected an error"),
        Err(e) => e,
    };
    assert_eq!(
        d.to_string(),
        "sub/fig.deck:3:15: error: expected a number for V2 in 'ellipsoid', found 'x'"
    );
}

#[test]
fn file_that_is_not_utf8_is_located_at_the_bad_byte() {
    let dir = tempfile::tempdir().expect("a temporary directory");
    let path = dir.path().join("bad.deck");
    std::fs::write(&path, b"draw\nshift 1 \xff 3\n").expect("write bad.deck");
    let e = parse_file(&path).expect_err("not UTF-8");
    assert_eq!(e.diagnostics.len(), 1);
    check(
        &e.diagnostics[0],
        ErrorKind::InvalidUtf8,
        &path.display().to_string(),
        (2, 9),
        "the file is not valid UTF-8 text",
    );
    // the same through an include
    let main = dir.path().join("main.deck");
    std::fs::write(&main, "include \"bad.deck\"\n").expect("write main.deck");
    let e = parse_file(&main).expect_err("include not UTF-8");
    assert_eq!(e.diagnostics[0].kind, ErrorKind::InvalidUtf8);
    assert_eq!(
        (e.diagnostics[0].span.line, e.diagnostics[0].span.col),
        (2, 9)
    );
}

#[test]
fn missing_top_level_file() {
    let dir = tempfile::tempdir().expect("a temporary directory");
    let path = dir.path().join("none.deck");
    let e = parse_file(&path).expect_err("no such file");
    assert_eq!(e.diagnostics.len(), 1);
    let d = &e.diagnostics[0];
    assert_eq!(d.kind, ErrorKind::Io);
    assert_eq!(d.span.line, 0);
    let shown = path.display().to_string();
    assert!(
        d.to_string()
            .starts_with(&format!("{shown}: error: cannot read '{shown}'")),
        "{d}"
    );
}

#[test]
fn several_errors_are_reported_in_file_order() {
    let text = format!("{FIG}shift 1 2\nrotate 10 q thihg\ngrow 0\nend\n");
    let d = errors(&text);
    let got: Vec<(ErrorKind, u32, u32)> = d
        .iter()
        .map(|d| (d.kind, d.span.line, d.span.col))
        .collect();
    assert_eq!(
        got,
        [
            (ErrorKind::WrongArgumentCount, 5, 1),
            (ErrorKind::BadAxis, 6, 11),
            (ErrorKind::UnknownName, 6, 13),
            (ErrorKind::NonPositiveGrowth, 7, 6),
            (ErrorKind::EndWithoutRepeat, 8, 1),
        ]
    );
    let e = parse_str(&text, "t.deck", &MemoryLoader::new()).expect_err("errors");
    assert_eq!(
        e.to_string().lines().count(),
        7,
        "one line each, plus two help lines:\n{e}"
    );
}

#[test]
fn no_cascade_from_a_broken_definition() {
    // the ellipsoid card is broken but its name is known: no unknown-name errors
    let text =
        "ellipsoid a 1 1\nellipsoid b 1 1 1\njoint j a 0 0 0 b 0 0 0\nrotate 5 x a\nbend j a 5 x\n";
    only(
        text,
        ErrorKind::WrongArgumentCount,
        (1, 1),
        "expected 4 arguments after 'ellipsoid' (NAME V1 V2 V3), found 3",
    );
    // a broken joint: its bend is not checked against it
    let text = "ellipsoid a 1 1 1\nellipsoid b 1 1 1\njoint j a 0 0 x b 0 0 0\nbend j a 5 x\n";
    assert_eq!(errors(text).len(), 1);
}

#[test]
fn no_cascade_from_a_misspelt_repeat_or_end() {
    only(
        "repeta 3\ndraw\nend\n",
        ErrorKind::UnknownKeyword,
        (1, 1),
        "unknown card keyword 'repeta'",
    );
    only(
        "repeat 3\ndraw\nedn\n",
        ErrorKind::UnknownKeyword,
        (3, 1),
        "unknown card keyword 'edn'",
    );
    // a repeat with a bad count still opens its block
    assert_eq!(errors("repeat x\ndraw\nend\n").len(), 1);
}

#[test]
fn only_the_first_misplaced_definition_is_reported() {
    let text = "ellipsoid a 1 1 1\ndraw\nellipsoid b 1 1 1\nellipsoid c 1 1 1\nrotate 1 x c\n";
    assert_eq!(errors(text).len(), 1);
}

#[test]
fn error_count_is_capped() {
    let text = "bogus\n".repeat(1000);
    let d = errors(&text);
    assert_eq!(d.len(), 101);
    assert_eq!(d[100].kind, ErrorKind::TooManyErrors);
    assert_eq!(d[99].span.line, 100);
}

#[test]
fn very_long_lines_and_words_do_not_blow_up() {
    let long_name = "a".repeat(200_000);
    let text = format!(
        "ellipsoid b 1 1 1\nrotate 1 x {long_name}\n{}\n",
        "1 ".repeat(100_000)
    );
    let d = errors(&text);
    assert_eq!(d.len(), 2);
    assert_eq!(d[0].kind, ErrorKind::UnknownName);
    assert!(
        d[0].message.len() < 100,
        "long words are clipped: {}",
        d[0].message
    );
    assert_eq!(d[1].kind, ErrorKind::UnknownKeyword);
}

#[test]
fn deep_nesting_does_not_overflow_the_stack() {
    let n = 200_000;
    let text = format!("{}{}", "repeat 1\n".repeat(n), "end\n".repeat(n));
    let d = errors(&text);
    assert_eq!(d.len(), 1);
    assert_eq!(d[0].kind, ErrorKind::RepeatTooDeep);
    let unclosed = "repeat 1\n".repeat(n);
    let d = errors(&unclosed);
    // one depth error, then the unclosed repeats up to the cap
    assert_eq!(d[0].kind, ErrorKind::RepeatTooDeep);
    assert_eq!(d[1].kind, ErrorKind::UnclosedRepeat);
    assert!(d.iter().any(|d| d.kind == ErrorKind::TooManyErrors));
}

/// Words that make up plausible and implausible cards.
fn word() -> impl Strategy<Value = String> {
    prop_oneof![
        prop::sample::select(vec![
            "ellipsoid",
            "joint",
            "draw",
            "shift",
            "rotate",
            "ground",
            "view",
            "grow",
            "bend",
            "repeat",
            "end",
            "include",
            "REPEAT",
            "End",
            "\"t.deck\"",
            "\"x.deck\"",
            "\"",
            "a",
            "b",
            "j",
            "x",
            "y",
            "z",
            "1",
            "2",
            "3",
            "0",
            "-1",
            "2.5",
            "1e400",
            "nan",
            "#",
            ",",
            "\t",
            "\r",
        ])
        .prop_map(str::to_string),
        "[ -~]{0,6}",
        "\\PC{0,3}",
    ]
}

fn deck_text() -> impl Strategy<Value = String> {
    prop::collection::vec(prop::collection::vec(word(), 0..8), 0..30).prop_map(|lines| {
        lines
            .into_iter()
            .map(|w| w.join(" "))
            .collect::<Vec<_>>()
            .join("\n")
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]

    /// Any text gives a deck or located errors; never a panic.
    #[test]
    fn parsing_never_panics(text in deck_text()) {
        let loader = MemoryLoader::new()
            .with("t.deck", text.clone())
            .with("x.deck", "ellipsoid a 1 1 1\nrepeat 2\ndraw\n");
        match parse_str(&text, "t.deck", &loader) {
            // deterministic: the same text gives the same deck
            Ok(deck) => prop_assert_eq!(parse_str(&text, "t.deck", &loader).ok(), Some(deck)),
            Err(e) => {
                prop_assert!(!e.diagnostics.is_empty());
                for d in &e.diagnostics {
                    prop_assert!(d.span.line >= 1 && d.span.col >= 1, "{}", d);
                }
            }
        }
    }
}

#[test]
fn a_number_with_a_unit_a_typographic_minus_or_a_comma_gets_a_hint() {
    let base = "ellipsoid a 10 10 10\nview 0 0 300\n";
    for (card, kind, hint) in [
        (
            "shift 0 0 \u{2212}100",
            ErrorKind::ExpectedNumber,
            "type `-100`",
        ),
        ("shift 0 0 \u{2013}5", ErrorKind::ExpectedNumber, "U+2013"),
        (
            "rotate 10° y a",
            ErrorKind::MalformedNumber,
            "write `10`, without a unit",
        ),
        (
            "rotate 10deg y a",
            ErrorKind::MalformedNumber,
            "plain numbers of degrees",
        ),
        (
            "shift 5mm 0 0",
            ErrorKind::MalformedNumber,
            "in the figure's units",
        ),
    ] {
        let d = errors(&format!("{base}{card}\ndraw\n"));
        let d = d.first().unwrap_or_else(|| panic!("{card}: no error"));
        assert_eq!(d.kind, kind, "{card}");
        let help = d
            .help
            .as_deref()
            .unwrap_or_else(|| panic!("{card}: no help"));
        assert!(help.contains(hint), "{card}: {help}");
    }
    // A plain typo gets no made-up hint.
    let d = errors(&format!("{base}shift 0 0 1x\ndraw\n"));
    assert_eq!(d[0].help, None);
}
