//! The paced cards of `animate` and `sequence` blocks: `PACE A B ACTION`,
//! `at A ACTION` and `call A NAME`, their frames checked against the
//! block's.

use std::collections::HashMap;

use super::Span;
use super::cards::action;
use super::error::ErrorKind;
use super::keyword::{Keyword, PACED_ACTIONS, PACED_ACTIONS_TEXT};
use super::lexer::{Token, TokenKind};
use super::resolve::{PendingPaced, PendingSequence};
use super::words::{CardReader, clip};
use crate::deck::Pace;
use crate::suggest::{is_close, nearest};

/// The block a paced card stands in.
#[derive(Debug, Clone)]
pub(crate) struct PacedBlock {
    /// Its frame count (`u64::MAX` when it could not be read: ranges are
    /// then not checked against it).
    pub(crate) frames: u64,
    /// How a message names it: "the 'animate' block", "sequence 'step'".
    pub(crate) name: String,
}

/// The sequences closed so far: by name, and in order.
pub(crate) type Sequences<'a> = (&'a HashMap<String, usize>, &'a [PendingSequence]);

/// Reads a paced card whose keyword is `kw`. `None`: the card failed (its
/// errors are reported); `Some(Err)`: a `call` of a name no sequence closed
/// so far defines (the name and its span, reported once the deck is read).
pub(crate) fn paced(
    r: &mut CardReader<'_>,
    block: &PacedBlock,
    kw: Keyword,
    args: &[Token<'_>],
    span: Span,
    sequences: Sequences<'_>,
) -> Option<Result<PendingPaced, (String, Span)>> {
    if kw == Keyword::Call {
        return call(r, block, args, span, sequences);
    }
    let word = kw.as_str();
    let usage = kw.arity().1;
    let frame_words = if kw == Keyword::At { 1 } else { 2 };
    if args.len() < frame_words {
        let found = args.len();
        fail_at(
            r,
            span,
            ErrorKind::WrongArgumentCount,
            format!(
                "expected {frame_words} frame number{} and an action after '{word}' ({usage}), found {found} word{}",
                if frame_words == 1 { "" } else { "s" },
                if found == 1 { "" } else { "s" }
            ),
            Some(format!("write: {word} {usage}")),
        );
        return None;
    }
    let first = frame(r, &args[0], "A", block);
    let last = if frame_words == 2 {
        frame(r, &args[1], "B", block)
    } else {
        first
    };
    if args.len() == frame_words {
        let written: Vec<&str> = std::iter::once(word)
            .chain(args.iter().map(|t| t.text))
            .collect();
        fail_at(
            r,
            span,
            ErrorKind::MissingAction,
            format!(
                "expected an action after '{}': {PACED_ACTIONS_TEXT}",
                clip(&written.join(" "))
            ),
            Some(format!(
                "write: {word} {usage}, e.g. `{} bend knee thigh 30 x`",
                clip(&written.join(" "))
            )),
        );
        return None;
    }
    if let (Some(a), Some(b)) = (first, last)
        && a > b
    {
        r.error_help(
            &args[0],
            ErrorKind::BadFrameRange,
            format!("frame range {a}-{b} in '{word}' runs backwards: expected A <= B"),
            Some(format!("write: {word} {b} {a} …")),
        );
        return None;
    }
    let act = &args[frame_words];
    let rest = &args[frame_words + 1..];
    let akw = match act.kind {
        TokenKind::Word => Keyword::parse(act.text),
        TokenKind::Quoted => None,
    };
    let akw = match akw {
        None => {
            let near = nearest(act.text, PACED_ACTIONS)
                .filter(|&(_, d)| is_close(d, act.text.chars().count()))
                .map(|(k, _)| k);
            let help = match near {
                Some(k) => format!("did you mean `{k}`?"),
                None => format!("the actions are: {PACED_ACTIONS_TEXT}"),
            };
            r.error_help(
                act,
                ErrorKind::UnknownKeyword,
                format!("unknown action '{}' in '{word}'", clip(act.text)),
                Some(help),
            );
            return None;
        }
        Some(Keyword::Draw) => {
            r.error_help(
                act,
                ErrorKind::DrawInAnimate,
                format!("'draw' cannot be paced in {}", block.name),
                Some(
                    "an 'animate' block draws each of its frames itself: remove the `draw`".into(),
                ),
            );
            return None;
        }
        Some(k) if !k.can_be_paced() => {
            r.error_help(
                act,
                ErrorKind::NotAllowedInRange,
                format!(
                    "'{}' cannot be spread over frames: expected {PACED_ACTIONS_TEXT}",
                    k.as_str()
                ),
                None,
            );
            return None;
        }
        Some(k) => k,
    };
    if let Some(message) = akw.count_error(rest.len()) {
        let help = akw.usage_help();
        r.error_help(act, ErrorKind::WrongArgumentCount, message, help);
        return None;
    }
    r.keyword = akw;
    let action = action(r, akw, rest);
    r.keyword = kw;
    if r.failed {
        return None;
    }
    Some(Ok(PendingPaced::Card {
        pace: kw.pace().unwrap_or(Pace::Linear),
        first: first?,
        last: last?,
        action: action?,
        span,
    }))
}

/// A `call A NAME` card.
fn call(
    r: &mut CardReader<'_>,
    block: &PacedBlock,
    args: &[Token<'_>],
    span: Span,
    (names, sequences): Sequences<'_>,
) -> Option<Result<PendingPaced, (String, Span)>> {
    if let Some(message) = Keyword::Call.count_error(args.len()) {
        fail_at(
            r,
            span,
            ErrorKind::WrongArgumentCount,
            message,
            Keyword::Call.usage_help(),
        );
        return None;
    }
    let at = frame(r, &args[0], "A", block);
    let name = r.name(&args[1])?;
    let name_span = r.span(args[1].col);
    let Some(seq) = names.get(&name).copied() else {
        return Some(Err((name, name_span)));
    };
    let at = at?;
    let m = sequences.get(seq)?.frames;
    let n = block.frames;
    let end = at.checked_add(m - 1);
    if end.is_none_or(|e| e > n) {
        let runs_to = end.map_or_else(|| "beyond".to_string(), |e| format!("to frame {e}"));
        let help = if m <= n {
            format!("start it by frame {}, or make the block longer", n - m + 1)
        } else {
            format!("the sequence is longer than the block: make the block at least {m} frames")
        };
        fail_at(
            r,
            span,
            ErrorKind::CallPastEnd,
            format!(
                "call of sequence '{}' ({m} frames) at frame {at} runs {runs_to}, past the end of {} (frames 1 to {n})",
                clip(&name),
                block.name
            ),
            Some(help),
        );
        return None;
    }
    Some(Ok(PendingPaced::Call {
        at,
        seq,
        span,
        order: r.order,
    }))
}

/// Reports an error at the card's own span and marks it failed.
fn fail_at(
    r: &mut CardReader<'_>,
    span: Span,
    kind: ErrorKind,
    message: String,
    help: Option<String>,
) {
    r.failed = true;
    r.diags.push(r.order, span, kind, message, help);
}

/// A frame number of a paced card (`what`: A or B): whole, in 1..=N.
fn frame(r: &mut CardReader<'_>, tok: &Token<'_>, what: &str, block: &PacedBlock) -> Option<u64> {
    let v = r.number(tok, what)?;
    let kw = r.keyword.as_str();
    let n = block.frames;
    let message = if v.fract() != 0.0 {
        format!("frame {v} for {what} in '{kw}' is not a whole number")
    } else if v < 1.0 && n == u64::MAX {
        // The block's frame count could not be read (already reported).
        format!("frame {v} for {what} in '{kw}' must be 1 or more")
    } else if v < 1.0 || (n != u64::MAX && v > n as f64) {
        format!(
            "frame {v} for {what} in '{kw}' is outside {}: its frames are 1 to {n}",
            block.name
        )
    } else if v >= u64::MAX as f64 {
        format!("frame {v} for {what} in '{kw}' is too large")
    } else {
        // Whole, >= 1 and below 2^64: exact.
        return Some(v as u64);
    };
    r.error(tok, ErrorKind::BadFrameRange, message);
    None
}
