//! The validated deck: the figure's definition cards and the action cards,
//! every name already resolved to a 0-based index, every card with its span.

use std::fmt;
use std::sync::Arc;

use glam::DVec3;

use crate::colour::Rgb;

/// Where a card (or a word on it) stands: file, 1-based line and column.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct Span {
    /// The file as the user named it (an included file: relative to the includer).
    pub file: Arc<str>,
    /// 1-based line.
    pub line: u32,
    /// 1-based column (in characters).
    pub col: u32,
}

impl fmt::Display for Span {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}:{}", self.file, self.line, self.col)
    }
}

impl Span {
    /// `FILE:LINE`, the form the JSON frame dump uses for a frame's card.
    pub fn file_line(&self) -> String {
        format!("{}:{}", self.file, self.line)
    }
}

/// One of the fixed (world) coordinate axes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Axis {
    /// The x axis (`x` or `1`).
    X,
    /// The y axis (`y` or `2`), up.
    Y,
    /// The z axis (`z` or `3`), the direction the observer looks.
    Z,
}

impl Axis {
    /// 0, 1 or 2.
    pub fn index(self) -> usize {
        match self {
            Axis::X => 0,
            Axis::Y => 1,
            Axis::Z => 2,
        }
    }
}

/// An `ellipsoid NAME V1 V2 V3` card.
#[derive(Debug, Clone, PartialEq)]
pub struct EllipsoidCard {
    /// The ellipsoid's name.
    pub name: String,
    /// The three semi-axis lengths (v1, v2, v3), all > 0.
    pub axes: DVec3,
    /// Where the card stands.
    pub span: Span,
}

/// A `joint NAME E1 X1 Y1 Z1 E2 X2 Y2 Z2` card.
#[derive(Debug, Clone, PartialEq)]
pub struct JointCard {
    /// The joint's name.
    pub name: String,
    /// The two ellipsoids it connects (0-based indices into [`Deck::ellipsoids`]).
    pub ellipsoids: [usize; 2],
    /// For each of the two, the vector from that ellipsoid's centre to the joint.
    pub offsets: [DVec3; 2],
    /// Where the card stands.
    pub span: Span,
}

/// The centre of a `rotate` card.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RotateCentre {
    /// `rotate A AXIS X Y Z`: a fixed point.
    Point(DVec3),
    /// `rotate A AXIS ELLIPSOID`: the centre of that ellipsoid (0-based index).
    Ellipsoid(usize),
}

/// What an action card does.
#[derive(Debug, Clone, PartialEq)]
pub enum Action {
    /// `draw`: one frame.
    Draw,
    /// `shift X Y Z`.
    Shift(DVec3),
    /// `rotate A AXIS …`: `angle` in degrees.
    Rotate {
        /// Degrees, right-hand rule about `axis`.
        angle: f64,
        /// The fixed axis the rotation line is parallel to.
        axis: Axis,
        /// The point the rotation line passes through.
        centre: RotateCentre,
    },
    /// `ground`.
    Ground,
    /// `view X Y Z`: the window centre (d_x, d_y, d_z), d_z > 0.
    View(DVec3),
    /// `grow F`, F > 0 (then ground).
    Grow(f64),
    /// `bend JOINT ELLIPSOID A AXIS` (then ground).
    Bend {
        /// The joint (0-based index into [`Deck::joints`]).
        joint: usize,
        /// The ellipsoid whose side stays still: one of the joint's two.
        ellipsoid: usize,
        /// Degrees, right-hand rule about `axis`.
        angle: f64,
        /// The fixed axis the rotation line is parallel to.
        axis: Axis,
    },
    /// `colour ELLIPSOID R G B` (also `color`): the ellipsoid's lines are
    /// drawn in this colour from here on.
    Colour {
        /// The ellipsoid (0-based index into [`Deck::ellipsoids`]).
        ellipsoid: usize,
        /// Its colour.
        colour: Rgb,
    },
    /// `repeat N` … `end`.
    Repeat {
        /// How many times, ≥ 0.
        count: u64,
        /// The enclosed cards.
        body: Vec<ActionCard>,
    },
    /// `animate N` … `end`: N frames, each drawn after the paced cards
    /// whose range holds it have acted (deck language 2).
    Animate(Animate),
}

/// How an action is spread over the frames of its range (deck language 2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Pace {
    /// `linear`: the share 1/n at each of the n frames (also `at A`, n = 1).
    Linear,
    /// `accelerate`: k/T at the k-th frame, T = n(n+1)/2.
    Accelerate,
    /// `decelerate`: (n+1-k)/T at the k-th frame.
    Decelerate,
    /// `smooth`: min(k, n+1-k)/S, speeding up, then slowing to rest.
    Smooth,
    /// `every`: the whole action at every frame of the range.
    Every,
}

impl Pace {
    /// The pace's keyword.
    pub fn as_str(self) -> &'static str {
        match self {
            Pace::Linear => "linear",
            Pace::Accelerate => "accelerate",
            Pace::Decelerate => "decelerate",
            Pace::Smooth => "smooth",
            Pace::Every => "every",
        }
    }
}

/// One action spread over frames `first..=last` of its block with a pace:
/// a `PACE A B ACTION` or `at A ACTION` card, or one of a called
/// sequence's cards, its range moved to where the call puts it.
#[derive(Debug, Clone, PartialEq)]
pub struct PacedCard {
    /// How the action is spread.
    pub pace: Pace,
    /// The first frame of the range (1-based within the block).
    pub first: u64,
    /// The last frame of the range, `first <= last <= N`.
    pub last: u64,
    /// The action: `shift`, `rotate`, `bend`, `grow`, `ground`, `view` or `colour`.
    pub action: Action,
    /// Where the paced card stands (in the sequence, for a called card).
    pub span: Span,
}

/// A `call A NAME` card of an `animate` block, as written.
#[derive(Debug, Clone, PartialEq)]
pub struct Call {
    /// The sequence's name.
    pub name: String,
    /// The block frame that is the sequence's frame 1.
    pub at: u64,
    /// The sequence's length in frames.
    pub frames: u64,
    /// Where the `call` card stands.
    pub span: Span,
}

/// An `animate N` block: its frames and its paced cards, every `call`
/// already replaced by the called sequence's cards (in the order they act
/// within a frame).
#[derive(Debug, Clone, PartialEq)]
pub struct Animate {
    /// N, the block's frame count (>= 1).
    pub frames: u64,
    /// The paced cards in written order, calls expanded where they stand.
    pub cards: Vec<PacedCard>,
    /// The block's own `call` cards, in written order (for `check`).
    pub calls: Vec<Call>,
}

/// An action card and where it stands.
#[derive(Debug, Clone, PartialEq)]
pub struct ActionCard {
    /// What it does.
    pub action: Action,
    /// Where the card stands.
    pub span: Span,
}

/// A parsed and validated deck: includes resolved, names resolved to
/// indices, every number in range. The joint tree (every ellipsoid reached,
/// no loop) is checked when the figure is built from it.
#[derive(Debug, Clone, PartialEq)]
pub struct Deck {
    /// Ellipsoids in definition order (the first one's centre is the origin).
    pub ellipsoids: Vec<EllipsoidCard>,
    /// Joints in definition order.
    pub joints: Vec<JointCard>,
    /// The action cards in order.
    pub actions: Vec<ActionCard>,
}
