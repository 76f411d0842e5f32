//! Name resolution: the cards as read (names and numbers as written) become
//! the [`Deck`] with 0-based indices, once every definition is known.

use std::collections::HashMap;

use glam::DVec3;

use super::error::{Diagnostics, ErrorKind};
use super::words::{Ref, RefWord, clip};
use super::{
    Action, ActionCard, Animate, Axis, Call, Deck, EllipsoidCard, JointCard, Pace, PacedCard,
    RotateCentre, Span,
};
use crate::colour::Rgb;
use crate::suggest::nearest;

/// An `ellipsoid` card as read; `None` parts could not be read (already reported).
#[derive(Debug, Clone)]
pub(crate) struct PendingEllipsoid {
    pub(crate) name: Option<(String, Span)>,
    pub(crate) axes: Option<DVec3>,
    pub(crate) span: Span,
    /// Reading order of the card.
    pub(crate) order: u64,
}

/// A `joint` card as read.
#[derive(Debug, Clone)]
pub(crate) struct PendingJoint {
    pub(crate) name: Option<(String, Span)>,
    pub(crate) ends: [Option<Ref>; 2],
    pub(crate) offsets: [Option<DVec3>; 2],
    pub(crate) span: Span,
    /// Reading order of the card.
    pub(crate) order: u64,
}

/// An action as read, references unresolved.
#[derive(Debug, Clone)]
pub(crate) enum PendingAction {
    Ready(Action),
    RotateAbout {
        angle: f64,
        axis: Axis,
        ellipsoid: Ref,
    },
    Bend {
        joint: Ref,
        ellipsoid: Ref,
        angle: f64,
        axis: Axis,
    },
    Colour {
        ellipsoid: Ref,
        colour: Rgb,
    },
    Repeat {
        count: u64,
        body: Vec<PendingCard>,
    },
    Animate {
        frames: u64,
        body: Vec<PendingPaced>,
    },
}

/// A card of an `animate` or `sequence` block as read, its frame range
/// already checked against the block's.
#[derive(Debug, Clone)]
pub(crate) enum PendingPaced {
    /// `PACE A B ACTION` or `at A ACTION`.
    Card {
        pace: Pace,
        first: u64,
        last: u64,
        action: PendingAction,
        span: Span,
    },
    /// `call A NAME` of the sequence at `seq` in [`Pending::sequences`].
    Call {
        at: u64,
        seq: usize,
        span: Span,
        order: u64,
    },
}

/// A `sequence NAME M` … `end` block as read.
#[derive(Debug, Clone)]
pub(crate) struct PendingSequence {
    pub(crate) name: String,
    pub(crate) frames: u64,
    pub(crate) cards: Vec<PendingPaced>,
}

/// The calls of one block may expand to at most this many paced cards.
pub const MAX_PACED_CARDS: usize = 100_000;

/// An action card as read.
#[derive(Debug, Clone)]
pub(crate) struct PendingCard {
    pub(crate) action: PendingAction,
    pub(crate) span: Span,
}

/// Everything read from the deck and its includes.
#[derive(Debug, Default)]
pub(crate) struct Pending {
    pub(crate) ellipsoids: Vec<PendingEllipsoid>,
    pub(crate) joints: Vec<PendingJoint>,
    pub(crate) actions: Vec<PendingCard>,
    /// The sequences, in the order their blocks closed.
    pub(crate) sequences: Vec<PendingSequence>,
    /// References on cards that failed otherwise: resolved only to report
    /// unknown names.
    pub(crate) loose: Vec<(What, Ref)>,
}

/// Which kind of thing a reference names.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum What {
    Ellipsoid,
    Joint,
}

impl What {
    /// `ellipsoid` or `joint`.
    pub(crate) fn word(self) -> &'static str {
        match self {
            What::Ellipsoid => "ellipsoid",
            What::Joint => "joint",
        }
    }

    /// `an` or `a`.
    pub(crate) fn article(self) -> &'static str {
        match self {
            What::Ellipsoid => "an",
            What::Joint => "a",
        }
    }
}

/// The defined names of one kind.
struct Names {
    what: What,
    map: HashMap<String, usize>,
    /// Unique names in definition order (for suggestions).
    list: Vec<String>,
    /// Names by index (`None`: unreadable).
    by_index: Vec<Option<String>>,
    /// Some definition has no readable name: unknown names are then not
    /// reported, as the user may have meant that one.
    incomplete: bool,
}

impl Names {
    fn new<'a>(
        what: What,
        names: impl Iterator<Item = (&'a Option<(String, Span)>, u64)>,
        diags: &mut Diagnostics,
    ) -> Names {
        let mut n = Names {
            what,
            map: HashMap::new(),
            list: Vec::new(),
            by_index: Vec::new(),
            incomplete: false,
        };
        let mut first_at: HashMap<String, Span> = HashMap::new();
        for (i, (name, order)) in names.enumerate() {
            n.by_index.push(name.as_ref().map(|(s, _)| s.clone()));
            let Some((name, span)) = name else {
                n.incomplete = true;
                continue;
            };
            if let Some(first) = first_at.get(name) {
                let where_ = if first.file == span.file {
                    format!("line {}", first.line)
                } else {
                    first.file_line()
                };
                diags.push(
                    order,
                    span.clone(),
                    ErrorKind::DuplicateName,
                    format!(
                        "duplicate {} name '{name}': already defined at {where_}",
                        what.word()
                    ),
                    Some(format!("give each {} its own name", what.word())),
                );
                continue;
            }
            first_at.insert(name.clone(), span.clone());
            n.map.insert(name.clone(), i);
            n.list.push(name.clone());
        }
        n
    }

    fn count(&self) -> usize {
        self.by_index.len()
    }

    /// How to name entry `i` in a message.
    fn describe(&self, i: usize) -> String {
        match self.by_index.get(i) {
            Some(Some(name)) => format!("'{name}'"),
            _ => format!("number {}", i + 1),
        }
    }

    fn there_are(&self) -> String {
        let w = self.what.word();
        match self.count() {
            0 => format!("no {w}s are defined"),
            1 => format!("there is only 1 {w}"),
            n => format!("there are {n} {w}s (numbered 1 to {n})"),
        }
    }

    fn resolve(&self, r: &Ref, diags: &mut Diagnostics) -> Option<usize> {
        let w = self.what.word();
        match &r.word {
            RefWord::Name(name) => {
                if let Some(&i) = self.map.get(name) {
                    return Some(i);
                }
                // Unknown names are not reported when the user may have meant
                // an unreadable definition, nor once enough errors are found.
                if self.incomplete || diags.is_full() {
                    return None;
                }
                let shown = clip(name);
                let message = if self.list.is_empty() {
                    format!("unknown {w} '{shown}': no {w}s are defined")
                } else {
                    format!("unknown {w} '{shown}'")
                };
                let help = nearest(name, self.list.iter().map(String::as_str))
                    .map(|(near, _)| format!("did you mean `{near}`?"));
                diags.push(
                    r.order,
                    r.span.clone(),
                    ErrorKind::UnknownName,
                    message,
                    help,
                );
                None
            }
            RefWord::Number(v, text) => {
                let text = clip(text);
                let count = self.count();
                if v.fract() == 0.0 && *v >= 1.0 && *v <= count as f64 {
                    // In 1..=count, whole: the conversion is exact.
                    return Some(*v as usize - 1);
                }
                let message = if v.fract() != 0.0 {
                    format!(
                        "{w} number {text} is not a whole number: {}",
                        self.there_are()
                    )
                } else {
                    format!("{w} number {text} is out of range: {}", self.there_are())
                };
                diags.push(
                    r.order,
                    r.span.clone(),
                    ErrorKind::NumberOutOfRange,
                    message,
                    None,
                );
                None
            }
        }
    }
}

/// Resolves every reference; the deck when nothing at all went wrong.
pub(crate) fn resolve(pending: Pending, diags: &mut Diagnostics) -> Option<Deck> {
    let e_names = Names::new(
        What::Ellipsoid,
        pending.ellipsoids.iter().map(|e| (&e.name, e.order)),
        diags,
    );
    let j_names = Names::new(
        What::Joint,
        pending.joints.iter().map(|j| (&j.name, j.order)),
        diags,
    );

    let mut joint_ends: Vec<Option<[usize; 2]>> = Vec::new();
    let mut joints = Vec::new();
    for j in &pending.joints {
        let a = j.ends[0].as_ref().and_then(|r| e_names.resolve(r, diags));
        let b = j.ends[1].as_ref().and_then(|r| e_names.resolve(r, diags));
        let ends = a.zip(b).map(|(a, b)| [a, b]);
        if let (Some([a, b]), Some(second)) = (ends, &j.ends[1])
            && a == b
        {
            let jn = j
                .name
                .as_ref()
                .map_or_else(String::new, |(n, _)| format!(" '{n}'"));
            diags.push(
                second.order,
                second.span.clone(),
                ErrorKind::SelfJoint,
                format!(
                    "joint{jn} connects ellipsoid {} to itself",
                    e_names.describe(a)
                ),
                Some("a joint connects two different ellipsoids".into()),
            );
        }
        joint_ends.push(ends);
        if let (Some((name, _)), Some(ends), [Some(o1), Some(o2)]) = (&j.name, ends, j.offsets) {
            joints.push(JointCard {
                name: name.clone(),
                ellipsoids: ends,
                offsets: [o1, o2],
                span: j.span.clone(),
            });
        }
    }

    for (what, r) in &pending.loose {
        match what {
            What::Ellipsoid => e_names.resolve(r, diags),
            What::Joint => j_names.resolve(r, diags),
        };
    }

    let mut ctx = Ctx {
        e_names: &e_names,
        j_names: &j_names,
        joint_ends: &joint_ends,
        sequences: Vec::new(),
    };
    for seq in pending.sequences {
        let cards = ctx.paced(seq.cards, diags).map(|(cards, _)| cards);
        ctx.sequences.push((seq.name, seq.frames, cards));
    }
    let actions = ctx.cards(pending.actions, diags);

    let ellipsoids: Vec<EllipsoidCard> = pending
        .ellipsoids
        .into_iter()
        .filter_map(|e| {
            Some(EllipsoidCard {
                name: e.name?.0,
                axes: e.axes?,
                span: e.span,
            })
        })
        .collect();
    if !diags.is_empty() || ellipsoids.len() != e_names.count() || joints.len() != j_names.count() {
        return None;
    }
    Some(Deck {
        ellipsoids,
        joints,
        actions: actions?,
    })
}

struct Ctx<'a> {
    e_names: &'a Names,
    j_names: &'a Names,
    joint_ends: &'a [Option<[usize; 2]>],
    /// The sequences resolved so far: name, frames, and the paced cards
    /// with their own calls expanded (`None`: a card failed).
    sequences: Vec<(String, u64, Option<Vec<PacedCard>>)>,
}

impl Ctx<'_> {
    /// Resolves a list of cards; `None` if any failed (all are still checked).
    fn cards(&self, cards: Vec<PendingCard>, diags: &mut Diagnostics) -> Option<Vec<ActionCard>> {
        let mut out = Some(Vec::with_capacity(cards.len()));
        for card in cards {
            let resolved = self.card(card, diags);
            out = out.zip(resolved).map(|(mut v, c)| {
                v.push(c);
                v
            });
        }
        out
    }

    fn card(&self, card: PendingCard, diags: &mut Diagnostics) -> Option<ActionCard> {
        let action = self.action(card.action, diags)?;
        Some(ActionCard {
            action,
            span: card.span,
        })
    }

    /// The paced cards of a block, each call replaced by the called
    /// sequence's cards (ranges moved to the call's frame), and the block's
    /// own calls; `None` if any card failed (all are still checked).
    fn paced(
        &self,
        cards: Vec<PendingPaced>,
        diags: &mut Diagnostics,
    ) -> Option<(Vec<PacedCard>, Vec<Call>)> {
        let mut out = Some(Vec::with_capacity(cards.len()));
        let mut calls = Vec::new();
        let mut too_many = false;
        for card in cards {
            match card {
                PendingPaced::Card {
                    pace,
                    first,
                    last,
                    action,
                    span,
                } => {
                    let action = self.action(action, diags);
                    out = out.zip(action).map(|(mut v, action)| {
                        v.push(PacedCard {
                            pace,
                            first,
                            last,
                            action,
                            span,
                        });
                        v
                    });
                }
                PendingPaced::Call {
                    at,
                    seq,
                    span,
                    order,
                } => {
                    let Some((name, frames, body)) = self.sequences.get(seq) else {
                        out = None;
                        continue;
                    };
                    calls.push(Call {
                        name: name.clone(),
                        at,
                        frames: *frames,
                        span: span.clone(),
                    });
                    let (Some(v), Some(body)) = (out.as_mut(), body.as_ref()) else {
                        out = None;
                        continue;
                    };
                    if v.len().saturating_add(body.len()) > MAX_PACED_CARDS {
                        if !too_many {
                            too_many = true;
                            diags.push(
                                order,
                                span,
                                ErrorKind::TooManyPacedCards,
                                format!(
                                    "the calls of this block expand to more than {MAX_PACED_CARDS} paced cards"
                                ),
                                Some("call fewer sequences, or sequences that call fewer".into()),
                            );
                        }
                        out = None;
                        continue;
                    }
                    let shift = at - 1;
                    v.extend(body.iter().map(|c| PacedCard {
                        first: c.first + shift,
                        last: c.last + shift,
                        ..c.clone()
                    }));
                }
            }
        }
        out.map(|cards| (cards, calls))
    }

    fn action(&self, action: PendingAction, diags: &mut Diagnostics) -> Option<Action> {
        match action {
            PendingAction::Ready(a) => Some(a),
            PendingAction::RotateAbout {
                angle,
                axis,
                ellipsoid,
            } => self
                .e_names
                .resolve(&ellipsoid, diags)
                .map(|e| Action::Rotate {
                    angle,
                    axis,
                    centre: RotateCentre::Ellipsoid(e),
                }),
            PendingAction::Bend {
                joint,
                ellipsoid,
                angle,
                axis,
            } => self
                .bend(&joint, &ellipsoid, diags)
                .map(|(joint, ellipsoid)| Action::Bend {
                    joint,
                    ellipsoid,
                    angle,
                    axis,
                }),
            PendingAction::Colour { ellipsoid, colour } => self
                .e_names
                .resolve(&ellipsoid, diags)
                .map(|ellipsoid| Action::Colour { ellipsoid, colour }),
            PendingAction::Repeat { count, body } => self
                .cards(body, diags)
                .map(|body| Action::Repeat { count, body }),
            PendingAction::Animate { frames, body } => {
                self.paced(body, diags).map(|(cards, calls)| {
                    Action::Animate(Animate {
                        frames,
                        cards,
                        calls,
                    })
                })
            }
        }
    }

    fn bend(
        &self,
        joint: &Ref,
        ellipsoid: &Ref,
        diags: &mut Diagnostics,
    ) -> Option<(usize, usize)> {
        let j = self.j_names.resolve(joint, diags);
        let e = self.e_names.resolve(ellipsoid, diags);
        let (j, e) = (j?, e?);
        let [a, b] = (*self.joint_ends.get(j)?)?;
        if e == a || e == b {
            return Some((j, e));
        }
        diags.push(
            ellipsoid.order,
            ellipsoid.span.clone(),
            ErrorKind::BendEllipsoidNotOnJoint,
            format!(
                "ellipsoid {} is not on joint {}, which connects {} and {}",
                self.e_names.describe(e),
                self.j_names.describe(j),
                self.e_names.describe(a),
                self.e_names.describe(b)
            ),
            Some(format!(
                "'bend JOINT ELLIPSOID A AXIS' keeps the ELLIPSOID side still: use {} or {}",
                self.e_names.describe(a),
                self.e_names.describe(b)
            )),
        );
        None
    }
}
