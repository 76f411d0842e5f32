//! Decks of language 2 (`set`, `sequence`, `animate`, paced cards) that do
//! not parse: one test per kind of error, each asserting the kind, the
//! exact message, its help and `file:line:col`.

use std::fs;

use ovoid::deck::{Diagnostic, ErrorKind, MAX_PACED_CARDS, MemoryLoader, parse_str};

use crate::util::{ovoid, text};

/// The figure most tests start from (lines 1 to 5), and a view (line 6).
const FIG: &str = "\
ellipsoid thigh 1 4 1
ellipsoid shin 1 3 1
ellipsoid foot 1 1 2
joint knee thigh 0 -4 0 shin 0 3 0
joint ankle shin 0 -3 0 foot 0 1 0
view 0 0 30
";

fn errors(text: &str) -> Vec<Diagnostic> {
    match parse_str(text, "t.deck", &MemoryLoader::new()) {
        Ok(d) => panic!("expected errors, the deck parsed: {d:?}"),
        Err(e) => e.diagnostics,
    }
}

/// The single error of `FIG` + `cards` (so line 7 is the first card),
/// checked for kind, `line:col`, message and help.
fn only(cards: &str, kind: ErrorKind, at: (u32, u32), message: &str, help: Option<&str>) {
    let d = errors(&format!("{FIG}{cards}"));
    assert_eq!(d.len(), 1, "expected exactly one error, got {d:#?}");
    let d = &d[0];
    assert_eq!(d.kind, kind, "kind of {d}");
    assert_eq!(
        (&*d.span.file, d.span.line, d.span.col),
        ("t.deck", at.0, at.1),
        "place of {d}"
    );
    assert_eq!(d.message, message, "message of {d}");
    assert_eq!(d.help.as_deref(), help, "help of {d}");
}

#[test]
fn variable_used_before_its_set() {
    only(
        "shift $dx 0 0\n",
        ErrorKind::UnknownVariable,
        (7, 7),
        "variable '$dx' for X in 'shift' is used before its `set` card",
        Some("write `set dx NUMBER` on a card before this one"),
    );
    // Set later: still before its set. The nearest variable set so far is offered.
    only(
        "set dy 2\nbend knee thigh -$dz x\nset dz 3\n",
        ErrorKind::UnknownVariable,
        (8, 17),
        "variable '$dz' for A in 'bend' is used before its `set` card",
        Some("did you mean `$dy`?"),
    );
    // Inside a paced card too, and in a frame number.
    only(
        "animate 4\n  linear 1 $last shift 0 0 1\nend\n",
        ErrorKind::UnknownVariable,
        (8, 12),
        "variable '$last' for B in 'linear' is used before its `set` card",
        Some("write `set last NUMBER` on a card before this one"),
    );
}

#[test]
fn a_variable_word_must_be_a_name() {
    only(
        "set 2fast 3\n",
        ErrorKind::ExpectedName,
        (7, 5),
        "expected a name after 'set', found '2fast' (names start with a letter and hold letters, digits, '_', '-' and '.')",
        None,
    );
    only(
        "shift $2x 0 0\n",
        ErrorKind::InvalidName,
        (7, 7),
        "'$2x' for X in 'shift' is not a variable: expected `$NAME` (names start with a letter and hold letters, digits, '_', '-' and '.')",
        None,
    );
}

#[test]
fn frame_range_outside_the_block() {
    only(
        "animate 12\n  linear 5 14 bend knee thigh 30 x\nend\n",
        ErrorKind::BadFrameRange,
        (8, 12),
        "frame 14 for B in 'linear' is outside the 'animate' block: its frames are 1 to 12",
        None,
    );
    only(
        "sequence step 4\n  at 0 ground\nend\n",
        ErrorKind::BadFrameRange,
        (8, 6),
        "frame 0 for A in 'at' is outside sequence 'step': its frames are 1 to 4",
        None,
    );
    only(
        "animate 4\n  smooth 1.5 3 ground\nend\n",
        ErrorKind::BadFrameRange,
        (8, 10),
        "frame 1.5 for A in 'smooth' is not a whole number",
        None,
    );
}

#[test]
fn frame_ranges_in_a_block_whose_count_failed_are_checked_from_below_only() {
    let d = errors(&format!(
        "{FIG}animate x\n  at 0 ground\n  at 99 ground\nend\n"
    ));
    let got: Vec<(ErrorKind, u32, &str)> = d
        .iter()
        .map(|d| (d.kind, d.span.line, d.message.as_str()))
        .collect();
    assert_eq!(
        got,
        [
            (
                ErrorKind::ExpectedNumber,
                7,
                "expected a number for N in 'animate', found 'x'"
            ),
            (
                ErrorKind::BadFrameRange,
                8,
                "frame 0 for A in 'at' must be 1 or more"
            ),
        ]
    );
}

#[test]
fn frame_range_backwards() {
    only(
        "animate 12\n  decelerate 9 4 shift 0 1 0\nend\n",
        ErrorKind::BadFrameRange,
        (8, 14),
        "frame range 9-4 in 'decelerate' runs backwards: expected A <= B",
        Some("write: decelerate 4 9 …"),
    );
}

#[test]
fn call_running_past_the_blocks_end() {
    only(
        "sequence step 4\n  linear 1 4 shift 0 0 1\nend\nanimate 12\n  call 10 step\nend\n",
        ErrorKind::CallPastEnd,
        (11, 3),
        "call of sequence 'step' (4 frames) at frame 10 runs to frame 13, past the end of the 'animate' block (frames 1 to 12)",
        Some("start it by frame 9, or make the block longer"),
    );
    // A sequence calling a longer one.
    only(
        "sequence step 4\n  linear 1 4 shift 0 0 1\nend\nsequence hop 2\n  call 1 step\nend\n",
        ErrorKind::CallPastEnd,
        (11, 3),
        "call of sequence 'step' (4 frames) at frame 1 runs to frame 4, past the end of sequence 'hop' (frames 1 to 2)",
        Some("the sequence is longer than the block: make the block at least 4 frames"),
    );
}

#[test]
fn action_not_allowed_in_a_range() {
    only(
        "animate 4\n  linear 1 4 repeat 3\nend\n",
        ErrorKind::NotAllowedInRange,
        (8, 14),
        "'repeat' cannot be spread over frames: expected shift, rotate, bend, grow, ground, view or colour",
        None,
    );
    only(
        "animate 4\n  at 2 set x 1\nend\n",
        ErrorKind::NotAllowedInRange,
        (8, 8),
        "'set' cannot be spread over frames: expected shift, rotate, bend, grow, ground, view or colour",
        None,
    );
}

#[test]
fn unknown_action_in_a_paced_card_suggests_the_nearest() {
    only(
        "animate 4\n  linear 1 4 bnd knee thigh 30 x\nend\n",
        ErrorKind::UnknownKeyword,
        (8, 14),
        "unknown action 'bnd' in 'linear'",
        Some("did you mean `bend`?"),
    );
}

#[test]
fn a_paced_actions_arguments_are_checked_at_the_action() {
    only(
        "animate 4\n  every 1 4 shift 0 1\nend\n",
        ErrorKind::WrongArgumentCount,
        (8, 13),
        "expected 3 numbers after 'shift' (X Y Z), found 2",
        Some("write: shift X Y Z"),
    );
    // An unknown ellipsoid in a sequence is reported once, however often
    // the sequence is called.
    only(
        "sequence s 2\n  linear 1 2 rotate 10 y shn\nend\nanimate 4\n  call 1 s\n  call 3 s\nend\n",
        ErrorKind::UnknownName,
        (8, 26),
        "unknown ellipsoid 'shn'",
        Some("did you mean `shin`?"),
    );
}

#[test]
fn draw_inside_animate() {
    only(
        "animate 4\n  draw\nend\n",
        ErrorKind::DrawInAnimate,
        (8, 3),
        "'draw' inside the 'animate' block",
        Some("an 'animate' block draws each of its frames itself: remove the `draw`"),
    );
    only(
        "animate 4\n  at 2 draw\nend\n",
        ErrorKind::DrawInAnimate,
        (8, 8),
        "'draw' cannot be paced in the 'animate' block",
        Some("an 'animate' block draws each of its frames itself: remove the `draw`"),
    );
    only(
        "sequence s 3\n  draw\nend\n",
        ErrorKind::DrawInAnimate,
        (8, 3),
        "'draw' inside sequence 's'",
        Some("an 'animate' block draws each of its frames itself: remove the `draw`"),
    );
}

#[test]
fn sequence_or_animate_not_closed() {
    only(
        "sequence step 4\n  linear 1 4 shift 0 0 1\n",
        ErrorKind::UnclosedBlock,
        (7, 1),
        "'sequence' is never closed: expected a matching 'end'",
        None,
    );
    only(
        "draw\nanimate 4\n  linear 1 4 shift 0 0 1\n",
        ErrorKind::UnclosedBlock,
        (8, 1),
        "'animate' is never closed: expected a matching 'end'",
        None,
    );
}

#[test]
fn call_of_a_sequence_defined_later() {
    only(
        "animate 4\n  call 1 step\nend\nsequence step 4\n  linear 1 4 shift 0 0 1\nend\n",
        ErrorKind::UnknownSequence,
        (8, 10),
        "sequence 'step' is defined later, at line 10",
        Some(
            "a call may use only a sequence defined before it: move `sequence step` … `end` above this card",
        ),
    );
    only(
        "sequence step 4\n  call 1 step\nend\n",
        ErrorKind::UnknownSequence,
        (8, 10),
        "sequence 'step' calls itself",
        Some("a sequence may call only the sequences defined before it"),
    );
}

#[test]
fn a_call_of_a_sequence_with_errors_reports_only_the_sequences() {
    only(
        "sequence step 0\n  at 1 ground\nend\nanimate 4\n  call 1 step\nend\n",
        ErrorKind::BadFrameCount,
        (7, 15),
        "'sequence' frame count M must be a whole number >= 1, found 0",
        None,
    );
}

#[test]
fn call_of_an_unknown_sequence_suggests_the_nearest() {
    only(
        "sequence step 4\n  linear 1 4 shift 0 0 1\nend\nanimate 8\n  call 1 stpe\nend\n",
        ErrorKind::UnknownSequence,
        (11, 10),
        "unknown sequence 'stpe'",
        Some("did you mean `step`?"),
    );
    only(
        "animate 8\n  call 1 step\nend\n",
        ErrorKind::UnknownSequence,
        (8, 10),
        "unknown sequence 'step': no sequences are defined before this card",
        Some("define it first: `sequence step M`, its paced cards, `end`"),
    );
}

#[test]
fn pace_with_no_action() {
    only(
        "animate 12\n  linear 1 12\nend\n",
        ErrorKind::MissingAction,
        (8, 3),
        "expected an action after 'linear 1 12': shift, rotate, bend, grow, ground, view or colour",
        Some("write: linear A B ACTION, e.g. `linear 1 12 bend knee thigh 30 x`"),
    );
    only(
        "animate 12\n  at 3\nend\n",
        ErrorKind::MissingAction,
        (8, 3),
        "expected an action after 'at 3': shift, rotate, bend, grow, ground, view or colour",
        Some("write: at A ACTION, e.g. `at 3 bend knee thigh 30 x`"),
    );
    only(
        "animate 12\n  smooth 4\nend\n",
        ErrorKind::WrongArgumentCount,
        (8, 3),
        "expected 2 frame numbers and an action after 'smooth' (A B ACTION), found 1 word",
        Some("write: smooth A B ACTION"),
    );
}

#[test]
fn set_and_sequence_stand_outside_animate() {
    only(
        "animate 4\n  set knee 30\nend\n",
        ErrorKind::MisplacedCard,
        (8, 3),
        "'set' inside the 'animate' block",
        Some("`set` and `sequence` stand outside 'animate' blocks, and blocks do not nest in them"),
    );
    // The misplaced block still takes its `end`, so no other error follows.
    only(
        "animate 4\n  sequence s 2\n    at 1 ground\n  end\nend\n",
        ErrorKind::MisplacedCard,
        (8, 3),
        "'sequence' inside the 'animate' block",
        Some("`set` and `sequence` stand outside 'animate' blocks, and blocks do not nest in them"),
    );
    only(
        "sequence s 2\n  repeat 2\n    at 1 ground\n  end\nend\n",
        ErrorKind::MisplacedCard,
        (8, 3),
        "'repeat' inside sequence 's'",
        Some(
            "spread an action over frames with a pace instead: `linear 1 12 bend knee thigh 30 x`",
        ),
    );
}

#[test]
fn paced_cards_stand_inside_blocks() {
    only(
        "linear 1 12 bend knee thigh 30 x\n",
        ErrorKind::MisplacedCard,
        (7, 1),
        "'linear' outside an 'animate' or 'sequence' block",
        Some(
            "a paced card stands between `animate N` (or `sequence NAME M`) and its `end`: write: linear A B ACTION",
        ),
    );
    // Inside a `repeat` too.
    only(
        "repeat 2\n  call 1 s\nend\n",
        ErrorKind::MisplacedCard,
        (8, 3),
        "'call' outside an 'animate' or 'sequence' block",
        Some(
            "a paced card stands between `animate N` (or `sequence NAME M`) and its `end`: write: call A NAME",
        ),
    );
}

#[test]
fn an_action_inside_animate_needs_a_pace() {
    only(
        "animate 4\n  bend knee thigh 30 x\nend\n",
        ErrorKind::ExpectedPace,
        (8, 3),
        "expected a pace before 'bend' in the 'animate' block: linear, accelerate, decelerate, smooth, every or at",
        Some("write: linear A B bend JOINT ELLIPSOID A AXIS"),
    );
}

#[test]
fn frame_counts_are_whole_and_at_least_one() {
    only(
        "animate 0\nend\n",
        ErrorKind::BadFrameCount,
        (7, 9),
        "'animate' frame count N must be a whole number >= 1, found 0",
        None,
    );
    only(
        "sequence s 2.5\nend\n",
        ErrorKind::BadFrameCount,
        (7, 12),
        "'sequence' frame count M must be a whole number >= 1, found 2.5",
        None,
    );
}

#[test]
fn duplicate_sequence_name() {
    only(
        "sequence s 2\n  at 1 ground\nend\nsequence s 3\n  at 1 ground\nend\n",
        ErrorKind::DuplicateName,
        (10, 10),
        "duplicate sequence name 's': already defined at line 7",
        Some("give each sequence its own name"),
    );
}

#[test]
fn calls_that_expand_too_far_are_refused() {
    // Each sequence calls the one before twice: 2^18 cards at the end.
    let mut deck = String::from("sequence s0 1\n  at 1 ground\nend\n");
    for i in 1..=18 {
        deck.push_str(&format!(
            "sequence s{i} 1\n  call 1 s{}\n  call 1 s{}\nend\n",
            i - 1,
            i - 1
        ));
    }
    let d = errors(&format!("{FIG}{deck}"));
    assert_eq!(d.len(), 1, "{:#?}", &d[..2]);
    assert_eq!(d[0].kind, ErrorKind::TooManyPacedCards);
    assert_eq!(
        d[0].message,
        format!("the calls of this block expand to more than {MAX_PACED_CARDS} paced cards")
    );
    // s17 has 2^17 = 131072 cards: its second call passes the limit.
    assert_eq!(d[0].span.line, 6 + 3 + 4 * 16 + 3);
}

#[test]
fn several_errors_in_one_block_are_all_reported_in_order() {
    let d = errors(&format!(
        "{FIG}animate 4\n  draw\n  linear 3 2 ground\n  at 9 ground\n  call 1 nothing\n"
    ));
    let kinds: Vec<(ErrorKind, u32)> = d.iter().map(|d| (d.kind, d.span.line)).collect();
    assert_eq!(
        kinds,
        [
            (ErrorKind::UnclosedBlock, 7),
            (ErrorKind::DrawInAnimate, 8),
            (ErrorKind::BadFrameRange, 9),
            (ErrorKind::BadFrameRange, 10),
            (ErrorKind::UnknownSequence, 11),
        ]
    );
}

#[test]
fn a_deck_with_errors_writes_nothing() {
    let dir = std::env::temp_dir().join(format!("ovoid-anim-errors-{}", std::process::id()));
    let _ = fs::remove_dir_all(&dir);
    fs::create_dir_all(&dir).expect("temp dir");
    let deck = dir.join("bad.deck");
    // Valid up to a paced card whose range runs past the block.
    fs::write(
        &deck,
        format!("{FIG}ground\nshift 0 0 30\nanimate 4\n  linear 1 5 shift 0 1 0\nend\n"),
    )
    .expect("write deck");
    let out = dir.join("out");
    let o = ovoid(&[
        "render",
        deck.to_str().expect("utf-8 path"),
        "-o",
        out.to_str().expect("utf-8 path"),
    ]);
    assert!(!o.status.success());
    let err = text(&o.stderr);
    assert!(
        err.contains("bad.deck:10:12: error: frame 5 for B in 'linear' is outside the 'animate' block: its frames are 1 to 4"),
        "{err}"
    );
    let written: Vec<_> = fs::read_dir(&dir)
        .expect("dir")
        .flatten()
        .map(|e| e.file_name())
        .collect();
    assert_eq!(written, [std::ffi::OsString::from("bad.deck")]);
    let _ = fs::remove_dir_all(&dir);
}
