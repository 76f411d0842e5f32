//! The argument lists of the cards: what each card takes, read and checked
//! word by word.

use super::error::ErrorKind;
use super::keyword::Keyword;
use super::lexer::Token;
use super::resolve::{PendingAction, PendingEllipsoid, PendingJoint, What};
use super::words::{CardReader, clip};
use super::{Action, RotateCentre, Span};
use crate::colour::Rgb;

/// An `ellipsoid NAME V1 V2 V3` card (4 arguments).
pub(crate) fn ellipsoid(
    r: &mut CardReader<'_>,
    args: &[Token<'_>],
    span: Span,
    order: u64,
) -> PendingEllipsoid {
    let name = r.name(&args[0]).map(|n| (n, r.span(args[0].col)));
    let mut axes = r.vec3(&args[1..4], ["V1", "V2", "V3"]);
    if let Some(v) = axes {
        for (i, tok) in args[1..4].iter().enumerate() {
            if v[i] <= 0.0 {
                let of = name
                    .as_ref()
                    .map_or_else(String::new, |(n, _)| format!(" of ellipsoid '{n}'"));
                r.error(
                    tok,
                    ErrorKind::NonPositiveSemiAxis,
                    format!("semi-axis V{}{of} must be > 0, found {}", i + 1, tok.text),
                );
                axes = None;
            }
        }
    }
    PendingEllipsoid {
        name,
        axes,
        span,
        order,
    }
}

/// A `joint NAME E1 X1 Y1 Z1 E2 X2 Y2 Z2` card (9 arguments).
pub(crate) fn joint(
    r: &mut CardReader<'_>,
    args: &[Token<'_>],
    span: Span,
    order: u64,
) -> PendingJoint {
    let name = r.name(&args[0]).map(|n| (n, r.span(args[0].col)));
    let e1 = r.reference(&args[1], "E1", What::Ellipsoid);
    let o1 = r.vec3(&args[2..5], ["X1", "Y1", "Z1"]);
    let e2 = r.reference(&args[5], "E2", What::Ellipsoid);
    let o2 = r.vec3(&args[6..9], ["X2", "Y2", "Z2"]);
    PendingJoint {
        name,
        ends: [e1, e2],
        offsets: [o1, o2],
        span,
        order,
    }
}

/// The count of a `repeat N` card: a whole number >= 0 that fits in a u64.
pub(crate) fn repeat_count(r: &mut CardReader<'_>, tok: &Token<'_>) -> Option<u64> {
    let v = r.number(tok, "N")?;
    let text = tok.text;
    if v < 0.0 || v.fract() != 0.0 {
        r.error(
            tok,
            ErrorKind::BadRepeatCount,
            format!(
                "'repeat' count must be a whole number >= 0, found {}",
                clip(text)
            ),
        );
        return None;
    }
    let digits = text.strip_prefix('+').unwrap_or(text);
    let count = if digits.bytes().all(|b| b.is_ascii_digit()) {
        digits.parse::<u64>().ok()
    } else if v < u64::MAX as f64 {
        // Whole, >= 0 and below 2^64: exact.
        Some(v as u64)
    } else {
        None
    };
    if count.is_none() {
        r.error(
            tok,
            ErrorKind::BadRepeatCount,
            format!(
                "'repeat' count {} is too large (at most {})",
                clip(text),
                u64::MAX
            ),
        );
    }
    count
}

/// The frame count of an `animate N` or `sequence NAME M` card: a whole
/// number >= 1 that fits in a u64.
pub(crate) fn frame_count(r: &mut CardReader<'_>, tok: &Token<'_>) -> Option<u64> {
    let kw = r.keyword.as_str();
    let what = if r.keyword == Keyword::Sequence {
        "M"
    } else {
        "N"
    };
    let v = r.number(tok, what)?;
    if v < 1.0 || v.fract() != 0.0 || v >= u64::MAX as f64 {
        r.error_help(
            tok,
            ErrorKind::BadFrameCount,
            format!(
                "'{kw}' frame count {what} must be a whole number >= 1, found {}",
                clip(tok.text)
            ),
            (v >= u64::MAX as f64).then(|| format!("at most {}", u64::MAX)),
        );
        return None;
    }
    // Whole, >= 1 and below 2^64: exact.
    Some(v as u64)
}

/// One component (`what`: R, G or B) of a `colour` card: a whole number
/// from 0 to 255.
fn colour_component(r: &mut CardReader<'_>, tok: &Token<'_>, what: &str) -> Option<u8> {
    let v = r.number(tok, what)?;
    if (0.0..=255.0).contains(&v) && v.fract() == 0.0 {
        // Whole and in 0..=255: exact.
        return Some(v as u8);
    }
    r.error_help(
        tok,
        ErrorKind::BadColourComponent,
        format!(
            "'colour' component {what} must be a whole number from 0 to 255, found {}",
            clip(tok.text)
        ),
        Some("red, green and blue are each a whole number from 0 to 255: `colour head 200 40 40` is a red".into()),
    );
    None
}

/// An action card other than `repeat`, `end` and `include`, with the right
/// number of arguments. `r.failed` tells whether any word was bad.
pub(crate) fn action(
    r: &mut CardReader<'_>,
    kw: Keyword,
    args: &[Token<'_>],
) -> Option<PendingAction> {
    let ready = |a| Some(PendingAction::Ready(a));
    match kw {
        Keyword::Draw => ready(Action::Draw),
        Keyword::Ground => ready(Action::Ground),
        Keyword::Shift => ready(Action::Shift(r.vec3(args, ["X", "Y", "Z"])?)),
        Keyword::View => {
            let v = r.vec3(args, ["X", "Y", "Z"])?;
            if v.z <= 0.0 {
                r.error(
                    &args[2],
                    ErrorKind::NonPositiveViewDistance,
                    format!(
                        "'view' distance Z (d_z) must be > 0, found {}",
                        args[2].text
                    ),
                );
            }
            ready(Action::View(v))
        }
        Keyword::Grow => {
            let f = r.number(&args[0], "F")?;
            if f <= 0.0 {
                r.error(
                    &args[0],
                    ErrorKind::NonPositiveGrowth,
                    format!("'grow' factor F must be > 0, found {}", args[0].text),
                );
            }
            ready(Action::Grow(f))
        }
        Keyword::Rotate => {
            let angle = r.number(&args[0], "A");
            let axis = r.axis(&args[1]);
            if args.len() == 3 {
                let ellipsoid = r.reference(&args[2], "ELLIPSOID", What::Ellipsoid);
                Some(PendingAction::RotateAbout {
                    angle: angle?,
                    axis: axis?,
                    ellipsoid: ellipsoid?,
                })
            } else {
                let point = r.vec3(&args[2..5], ["X", "Y", "Z"]);
                ready(Action::Rotate {
                    angle: angle?,
                    axis: axis?,
                    centre: RotateCentre::Point(point?),
                })
            }
        }
        Keyword::Bend => {
            let joint = r.reference(&args[0], "JOINT", What::Joint);
            let ellipsoid = r.reference(&args[1], "ELLIPSOID", What::Ellipsoid);
            let angle = r.number(&args[2], "A");
            let axis = r.axis(&args[3]);
            Some(PendingAction::Bend {
                joint: joint?,
                ellipsoid: ellipsoid?,
                angle: angle?,
                axis: axis?,
            })
        }
        Keyword::Colour => {
            let ellipsoid = r.reference(&args[0], "ELLIPSOID", What::Ellipsoid);
            let red = colour_component(r, &args[1], "R");
            let green = colour_component(r, &args[2], "G");
            let blue = colour_component(r, &args[3], "B");
            Some(PendingAction::Colour {
                ellipsoid: ellipsoid?,
                colour: Rgb::new(red?, green?, blue?),
            })
        }
        _ => None,
    }
}
