//! What can go wrong building a figure from a deck, or performing an action.

use thiserror::Error;

use crate::deck::Span;

/// A card and the name on it, for messages that name several cards.
#[derive(Debug, Clone, PartialEq)]
pub struct CardRef {
    /// The ellipsoid's or joint's name.
    pub name: String,
    /// Where its card stands.
    pub span: Span,
}

impl std::fmt::Display for CardRef {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "`{}` ({})", self.name, self.span)
    }
}

fn list(cards: &[CardRef]) -> String {
    cards
        .iter()
        .map(CardRef::to_string)
        .collect::<Vec<_>>()
        .join(", ")
}

/// Building a [`Figure`](super::Figure) from a deck's ellipsoid and joint cards failed.
///
/// Every message starts with the `FILE:LINE:COL` of the offending card.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum FigureError {
    /// An ellipsoid that no chain of joints connects to the first ellipsoid.
    #[error(
        "{}: error: ellipsoid `{}` is reached by no joint: every ellipsoid must be connected to \
         the first ellipsoid {} through joints{}",
        .ellipsoid.span, .ellipsoid.name, .first,
        if .others.is_empty() { String::new() } else { format!(" (also unreached: {})", list(.others)) }
    )]
    Unreached {
        /// The first (in definition order) unreached ellipsoid.
        ellipsoid: CardRef,
        /// The first ellipsoid of the deck, the root of the tree.
        first: CardRef,
        /// The other unreached ellipsoids, in definition order.
        others: Vec<CardRef>,
    },
    /// A joint that connects two ellipsoids already connected by earlier joints.
    #[error(
        "{}: error: joint `{}` makes a loop of joints: ellipsoids {} and {} are already connected \
         through joint(s) {}; the joints must form a tree",
        .joint.span, .joint.name, .ends[0], .ends[1], list(.path)
    )]
    Loop {
        /// The joint that closes the loop.
        joint: CardRef,
        /// Its two ellipsoids.
        ends: Box<[CardRef; 2]>,
        /// The earlier joints that already connect them, in path order.
        path: Vec<CardRef>,
    },
    /// A joint whose two ellipsoids are the same one.
    #[error(
        "{}: error: joint `{}` connects ellipsoid {} to itself; a joint must connect two \
         different ellipsoids",
        .joint.span, .joint.name, .ellipsoid
    )]
    SelfJoint {
        /// The joint.
        joint: CardRef,
        /// The ellipsoid on both ends.
        ellipsoid: CardRef,
    },
    /// A joint card refers to an ellipsoid index the deck does not have.
    #[error(
        "{}: error: joint `{}` refers to ellipsoid number {} but the deck defines {} ellipsoid(s)",
        .joint.span, .joint.name, .index + 1, .count
    )]
    NoSuchEllipsoid {
        /// The joint.
        joint: CardRef,
        /// The 0-based index it named.
        index: usize,
        /// How many ellipsoids there are.
        count: usize,
    },
    /// An ellipsoid whose semi-axes are not all positive finite numbers.
    #[error(
        "{}: error: ellipsoid `{}` has semi-axes {} {} {}: expected three finite lengths > 0",
        .ellipsoid.span, .ellipsoid.name, .axes[0], .axes[1], .axes[2]
    )]
    BadAxes {
        /// The ellipsoid.
        ellipsoid: CardRef,
        /// Its semi-axes as given.
        axes: [f64; 3],
    },
    /// Placing the figure through the joints gave a non-finite coordinate
    /// (an offset too large, or not a number).
    #[error(
        "{}: error: joint `{}` places the figure at a non-finite position: expected finite offsets \
         of moderate size",
        .joint.span, .joint.name
    )]
    NonFinite {
        /// The joint whose offsets overflowed.
        joint: CardRef,
    },
}

/// An action could not be performed. The messages carry no location: the
/// script runner adds the action card's `FILE:LINE:COL`.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ActionError {
    /// An input or a result of the action is not a finite number.
    #[error("`{action}` gives non-finite coordinates: {detail}")]
    NonFinite {
        /// The action's card name (`shift`, `rotate`, …).
        action: &'static str,
        /// What was not finite.
        detail: String,
    },
    /// A joint index the figure does not have.
    #[error("`{action}` refers to joint number {} but the figure has {count} joint(s)", .index + 1)]
    NoSuchJoint {
        /// The action's card name.
        action: &'static str,
        /// The 0-based index.
        index: usize,
        /// How many joints there are.
        count: usize,
    },
    /// An ellipsoid index the figure does not have.
    #[error(
        "`{action}` refers to ellipsoid number {} but the figure has {count} ellipsoid(s)",
        .index + 1
    )]
    NoSuchEllipsoid {
        /// The action's card name.
        action: &'static str,
        /// The 0-based index.
        index: usize,
        /// How many ellipsoids there are.
        count: usize,
    },
    /// `bend JOINT ELLIPSOID …` with an ellipsoid that is not one of the joint's two.
    #[error(
        "`bend` names ellipsoid `{ellipsoid}`, which is not on joint `{joint}`: expected `{}` or `{}`",
        .on_joint[0], .on_joint[1]
    )]
    NotOnJoint {
        /// The joint's name.
        joint: String,
        /// The ellipsoid named.
        ellipsoid: String,
        /// The joint's two ellipsoids.
        on_joint: [String; 2],
    },
    /// `grow F` with F not a finite number > 0.
    #[error("`grow` factor {factor} is not allowed: expected a finite number > 0")]
    BadFactor {
        /// The factor given.
        factor: f64,
    },
}
