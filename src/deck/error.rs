//! Deck errors: every diagnostic names the file, line and column of the
//! offending word, says what was expected and, where it can, offers help.

use std::fmt;

use super::Span;

/// The kind of a deck error: one variant per kind.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum ErrorKind {
    /// A file could not be read (other than "not found" for an include).
    Io,
    /// A file is not valid UTF-8 (the span points at the first bad byte).
    InvalidUtf8,
    /// A card starts with a word that is no card keyword.
    UnknownKeyword,
    /// A card has the wrong number of arguments.
    WrongArgumentCount,
    /// A word that starts like a number (digit, sign or `.`) is not one.
    MalformedNumber,
    /// A number is infinite or NaN (`inf`, `-nan`, `1e999`).
    NonFiniteNumber,
    /// Something other than a number where a number goes.
    ExpectedNumber,
    /// Something other than a name where a new name goes.
    ExpectedName,
    /// A word that is neither a name nor a number (a bad character).
    InvalidName,
    /// A `"` with no closing `"` on the line.
    UnterminatedString,
    /// `include` without a quoted path.
    ExpectedPath,
    /// An axis other than `x`, `y`, `z`, `1`, `2`, `3`.
    BadAxis,
    /// An `ellipsoid` semi-axis length that is not > 0.
    NonPositiveSemiAxis,
    /// A `grow` factor that is not > 0.
    NonPositiveGrowth,
    /// A `view` distance d_z that is not > 0.
    NonPositiveViewDistance,
    /// A `colour` component that is not a whole number from 0 to 255.
    BadColourComponent,
    /// A `repeat` count that is negative, not whole, or too large.
    BadRepeatCount,
    /// An `end` with no open `repeat` (in the same file).
    EndWithoutRepeat,
    /// A `repeat` never closed by `end` (in the same file).
    UnclosedRepeat,
    /// `repeat` blocks nested deeper than [`super::MAX_REPEAT_DEPTH`].
    RepeatTooDeep,
    /// A name that no `ellipsoid` (or `joint`) card defines.
    UnknownName,
    /// An ellipsoid or joint number that is not a whole number in 1..=count.
    NumberOutOfRange,
    /// A second `ellipsoid` (or `joint`) with a name already defined.
    DuplicateName,
    /// A joint that connects an ellipsoid to itself.
    SelfJoint,
    /// A `bend` whose ellipsoid is not one of the joint's two.
    BendEllipsoidNotOnJoint,
    /// An `ellipsoid` or `joint` card after the first action card.
    DefinitionAfterAction,
    /// A file that includes itself, directly or through others.
    IncludeLoop,
    /// An included file that does not exist.
    MissingInclude,
    /// Includes nested deeper than [`super::MAX_INCLUDE_DEPTH`].
    IncludeTooDeep,
    /// A `$NAME` with no `set NAME` card before it.
    UnknownVariable,
    /// An `animate` or `sequence` frame count that is not a whole number >= 1.
    BadFrameCount,
    /// A paced card's frame range outside the block's frames 1..N, with
    /// A > B, or a frame that is not a whole number.
    BadFrameRange,
    /// A `call` whose sequence runs past the end of its block.
    CallPastEnd,
    /// A `call` of a sequence no `sequence` card defines before it.
    UnknownSequence,
    /// A paced card whose action cannot be spread over frames (`repeat`,
    /// `set`, an `animate`…).
    NotAllowedInRange,
    /// A `draw` inside an `animate` or `sequence` block, bare or paced.
    DrawInAnimate,
    /// A paced card (`linear A B`, `at A`) with no action after its frames.
    MissingAction,
    /// An action card inside an `animate` or `sequence` block without a pace.
    ExpectedPace,
    /// A card in a place it cannot stand: a pace, `at` or `call` outside an
    /// `animate` or `sequence` block; `set`, `sequence`, `animate` or
    /// `repeat` inside one.
    MisplacedCard,
    /// A `sequence` or `animate` never closed by `end` (in the same file).
    UnclosedBlock,
    /// Calls of sequences that expand to more paced cards than
    /// [`super::MAX_PACED_CARDS`].
    TooManyPacedCards,
    /// So many errors that the parser stopped looking for more.
    TooManyErrors,
    /// A bug in the parser: it could not build the deck yet found no error.
    Internal,
}

/// One error, located at the offending word.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Diagnostic {
    /// Where: the file as the user named it, 1-based line and column. Line 0
    /// means the whole file (it could not be read at all).
    pub span: Span,
    /// What kind of error.
    pub kind: ErrorKind,
    /// What is wrong and what was expected.
    pub message: String,
    /// A suggestion, e.g. ``did you mean `thigh`?``.
    pub help: Option<String>,
}

impl fmt::Display for Diagnostic {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.span.line == 0 {
            write!(f, "{}: error: {}", self.span.file, self.message)?;
        } else {
            write!(f, "{}: error: {}", self.span, self.message)?;
        }
        if let Some(help) = &self.help {
            write!(f, "\n  help: {help}")?;
        }
        Ok(())
    }
}

/// All the errors found in a deck (at least one), in file order.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct DeckError {
    /// The diagnostics, in the order the cards were read.
    pub diagnostics: Vec<Diagnostic>,
}

impl fmt::Display for DeckError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, d) in self.diagnostics.iter().enumerate() {
            if i > 0 {
                writeln!(f)?;
            }
            write!(f, "{d}")?;
        }
        Ok(())
    }
}

impl std::error::Error for DeckError {}

impl DeckError {
    /// The error for a parser bug (a deck that failed without a diagnostic).
    pub(crate) fn internal(file: &std::sync::Arc<str>) -> DeckError {
        DeckError {
            diagnostics: vec![Diagnostic {
                span: Span {
                    file: std::sync::Arc::clone(file),
                    line: 0,
                    col: 0,
                },
                kind: ErrorKind::Internal,
                message: "internal error: the deck could not be built".into(),
                help: None,
            }],
        }
    }
}

/// At most this many diagnostics are collected; then parsing stops.
pub(crate) const MAX_DIAGNOSTICS: usize = 100;

/// Collects diagnostics with the reading order of their card, so that those
/// found late (name resolution, unclosed blocks) still print in file order.
#[derive(Debug, Default)]
pub(crate) struct Diagnostics {
    items: Vec<(u64, Diagnostic)>,
}

impl Diagnostics {
    /// Records an error of card number `order` (reading order across files).
    pub(crate) fn push(
        &mut self,
        order: u64,
        span: Span,
        kind: ErrorKind,
        message: String,
        help: Option<String>,
    ) {
        self.items.push((
            order,
            Diagnostic {
                span,
                kind,
                message,
                help,
            },
        ));
    }

    /// Whether enough errors have been found to stop.
    pub(crate) fn is_full(&self) -> bool {
        self.items.len() >= MAX_DIAGNOSTICS
    }

    /// Whether no error has been found.
    pub(crate) fn is_empty(&self) -> bool {
        self.items.is_empty()
    }

    /// The diagnostics in reading order (then column), capped, as an error;
    /// `None` when there are none.
    pub(crate) fn into_error(mut self) -> Option<DeckError> {
        if self.items.is_empty() {
            return None;
        }
        self.items.sort_by_key(|(order, d)| (*order, d.span.col));
        let full = self.items.len() >= MAX_DIAGNOSTICS;
        let mut diagnostics: Vec<Diagnostic> = self
            .items
            .into_iter()
            .take(MAX_DIAGNOSTICS)
            .map(|(_, d)| d)
            .collect();
        if full && let Some(last) = diagnostics.last() {
            let span = last.span.clone();
            diagnostics.push(Diagnostic {
                span,
                kind: ErrorKind::TooManyErrors,
                message: format!("too many errors; stopped after {MAX_DIAGNOSTICS}"),
                help: None,
            });
        }
        Some(DeckError { diagnostics })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::Arc;

    fn span(line: u32, col: u32) -> Span {
        Span {
            file: Arc::from("a.deck"),
            line,
            col,
        }
    }

    #[test]
    fn display_with_and_without_help() {
        let err = DeckError {
            diagnostics: vec![
                Diagnostic {
                    span: span(3, 7),
                    kind: ErrorKind::UnknownName,
                    message: "unknown ellipsoid 'thihg'".into(),
                    help: Some("did you mean `thigh`?".into()),
                },
                Diagnostic {
                    span: span(0, 0),
                    kind: ErrorKind::Io,
                    message: "cannot read".into(),
                    help: None,
                },
            ],
        };
        assert_eq!(
            err.to_string(),
            "a.deck:3:7: error: unknown ellipsoid 'thihg'\n  help: did you mean `thigh`?\n\
             a.deck: error: cannot read"
        );
    }

    #[test]
    fn sorted_by_card_order_then_column() {
        let mut d = Diagnostics::default();
        d.push(5, span(5, 9), ErrorKind::UnknownName, "b".into(), None);
        d.push(2, span(2, 1), ErrorKind::MalformedNumber, "a".into(), None);
        d.push(5, span(5, 3), ErrorKind::UnknownName, "c".into(), None);
        let e = d.into_error().expect("errors were pushed");
        let msgs: Vec<&str> = e.diagnostics.iter().map(|d| d.message.as_str()).collect();
        assert_eq!(msgs, ["a", "c", "b"]);
    }
}
