//! The card keywords: spelling (any case) and the arguments each takes.

use super::Pace;

/// A card keyword.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Keyword {
    Ellipsoid,
    Joint,
    Draw,
    Shift,
    Rotate,
    Ground,
    View,
    Grow,
    Bend,
    Colour,
    Repeat,
    End,
    Include,
    Set,
    Sequence,
    Animate,
    Linear,
    Accelerate,
    Decelerate,
    Smooth,
    Every,
    At,
    Call,
}

/// Every keyword with its spelling and what it takes, in the order the
/// deck language page lists them.
pub(crate) const KEYWORDS: [(Keyword, &str); 24] = [
    (Keyword::Ellipsoid, "ellipsoid"),
    (Keyword::Joint, "joint"),
    (Keyword::Include, "include"),
    (Keyword::Draw, "draw"),
    (Keyword::Shift, "shift"),
    (Keyword::Rotate, "rotate"),
    (Keyword::Ground, "ground"),
    (Keyword::View, "view"),
    (Keyword::Grow, "grow"),
    (Keyword::Bend, "bend"),
    (Keyword::Repeat, "repeat"),
    (Keyword::End, "end"),
    (Keyword::Colour, "colour"),
    (Keyword::Colour, "color"),
    (Keyword::Set, "set"),
    (Keyword::Sequence, "sequence"),
    (Keyword::Animate, "animate"),
    (Keyword::Linear, "linear"),
    (Keyword::Accelerate, "accelerate"),
    (Keyword::Decelerate, "decelerate"),
    (Keyword::Smooth, "smooth"),
    (Keyword::Every, "every"),
    (Keyword::At, "at"),
    (Keyword::Call, "call"),
];

/// The actions a paced card may spread over frames, as written.
pub(crate) const PACED_ACTIONS: [&str; 8] = [
    "shift", "rotate", "bend", "grow", "ground", "view", "colour", "color",
];

/// The list of actions for a message.
pub(crate) const PACED_ACTIONS_TEXT: &str = "shift, rotate, bend, grow, ground, view or colour";

impl Keyword {
    /// The keyword spelled `word` in any case.
    pub(crate) fn parse(word: &str) -> Option<Keyword> {
        KEYWORDS
            .iter()
            .find(|(_, s)| s.eq_ignore_ascii_case(word))
            .map(|&(k, _)| k)
    }

    /// The pace a pace keyword (not `at`, `call`) names.
    pub(crate) fn pace(self) -> Option<Pace> {
        Some(match self {
            Keyword::Linear => Pace::Linear,
            Keyword::Accelerate => Pace::Accelerate,
            Keyword::Decelerate => Pace::Decelerate,
            Keyword::Smooth => Pace::Smooth,
            Keyword::Every => Pace::Every,
            _ => return None,
        })
    }

    /// Whether the card only stands inside `animate` and `sequence` blocks
    /// (a pace, `at`, `call`).
    pub(crate) fn is_paced(self) -> bool {
        self.pace().is_some() || matches!(self, Keyword::At | Keyword::Call)
    }

    /// Whether a paced card may spread this action over frames.
    pub(crate) fn can_be_paced(self) -> bool {
        matches!(
            self,
            Keyword::Shift
                | Keyword::Rotate
                | Keyword::Bend
                | Keyword::Grow
                | Keyword::Ground
                | Keyword::View
                | Keyword::Colour
        )
    }

    /// The lower-case spelling.
    pub(crate) fn as_str(self) -> &'static str {
        KEYWORDS
            .iter()
            .find(|(k, _)| *k == self)
            .map_or("", |&(_, s)| s)
    }

    /// How to write the card, for help.
    pub(crate) fn usage_help(self) -> Option<String> {
        let kw = self.as_str();
        match self.arity().1 {
            "" => None,
            _ if self == Keyword::Rotate => {
                Some("write: rotate A AXIS ELLIPSOID, or rotate A AXIS X Y Z".into())
            }
            usage => Some(format!("write: {kw} {usage}")),
        }
    }

    /// The argument counts it accepts and its usage line.
    pub(crate) fn arity(self) -> (&'static [usize], &'static str) {
        match self {
            Keyword::Ellipsoid => (&[4], "NAME V1 V2 V3"),
            Keyword::Joint => (&[9], "NAME E1 X1 Y1 Z1 E2 X2 Y2 Z2"),
            Keyword::Draw | Keyword::Ground | Keyword::End => (&[0], ""),
            Keyword::Shift | Keyword::View => (&[3], "X Y Z"),
            Keyword::Rotate => (&[3, 5], "A AXIS ELLIPSOID or A AXIS X Y Z"),
            Keyword::Grow => (&[1], "F"),
            Keyword::Bend => (&[4], "JOINT ELLIPSOID A AXIS"),
            Keyword::Colour => (&[4], "ELLIPSOID R G B"),
            Keyword::Repeat => (&[1], "N"),
            Keyword::Include => (&[1], "\"PATH\""),
            Keyword::Set => (&[2], "NAME NUMBER"),
            Keyword::Sequence => (&[2], "NAME M"),
            Keyword::Animate => (&[1], "N"),
            Keyword::Call => (&[2], "A NAME"),
            // Read by the paced-card reader, which counts the words itself.
            Keyword::At => (&[], "A ACTION"),
            Keyword::Linear
            | Keyword::Accelerate
            | Keyword::Decelerate
            | Keyword::Smooth
            | Keyword::Every => (&[], "A B ACTION"),
        }
    }

    /// Whether all its arguments are numbers (for the wording of a count error).
    fn takes_only_numbers(self) -> bool {
        matches!(
            self,
            Keyword::Shift | Keyword::View | Keyword::Grow | Keyword::Repeat | Keyword::Animate
        )
    }

    /// The message for a card with `found` arguments, if that is wrong.
    pub(crate) fn count_error(self, found: usize) -> Option<String> {
        let (counts, usage) = self.arity();
        if counts.contains(&found) {
            return None;
        }
        let kw = self.as_str();
        let counts_text = counts
            .iter()
            .map(ToString::to_string)
            .collect::<Vec<_>>()
            .join(" or ");
        Some(match counts {
            [0] => format!("expected no arguments after '{kw}', found {found}"),
            [1] if self.takes_only_numbers() => {
                format!("expected 1 number after '{kw}' ({usage}), found {found}")
            }
            _ if self.takes_only_numbers() => {
                format!("expected {counts_text} numbers after '{kw}' ({usage}), found {found}")
            }
            [1] => format!("expected 1 argument after '{kw}' ({usage}), found {found}"),
            _ => format!("expected {counts_text} arguments after '{kw}' ({usage}), found {found}"),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn count_messages() {
        assert_eq!(
            Keyword::Shift.count_error(2).as_deref(),
            Some("expected 3 numbers after 'shift' (X Y Z), found 2")
        );
        assert_eq!(Keyword::Shift.count_error(3), None);
        assert_eq!(
            Keyword::Draw.count_error(1).as_deref(),
            Some("expected no arguments after 'draw', found 1")
        );
        assert_eq!(
            Keyword::Rotate.count_error(4).as_deref(),
            Some(
                "expected 3 or 5 arguments after 'rotate' (A AXIS ELLIPSOID or A AXIS X Y Z), found 4"
            )
        );
        assert_eq!(
            Keyword::Grow.count_error(0).as_deref(),
            Some("expected 1 number after 'grow' (F), found 0")
        );
    }

    #[test]
    fn keywords_any_case() {
        assert_eq!(Keyword::parse("DRAW"), Some(Keyword::Draw));
        assert_eq!(Keyword::parse("Ellipsoid"), Some(Keyword::Ellipsoid));
        assert_eq!(Keyword::parse("drawx"), None);
        assert_eq!(Keyword::Repeat.as_str(), "repeat");
        assert_eq!(Keyword::parse("COLOR"), Some(Keyword::Colour));
        assert_eq!(Keyword::parse("colour"), Some(Keyword::Colour));
        assert_eq!(Keyword::Colour.as_str(), "colour");
        assert_eq!(Keyword::parse("ANIMATE"), Some(Keyword::Animate));
        assert_eq!(
            Keyword::parse("Smooth").and_then(Keyword::pace),
            Some(Pace::Smooth)
        );
        assert!(Keyword::At.is_paced() && Keyword::Call.is_paced());
        assert!(!Keyword::Set.is_paced() && !Keyword::Draw.can_be_paced());
        assert!(Keyword::View.can_be_paced() && Keyword::Colour.can_be_paced());
    }
}
