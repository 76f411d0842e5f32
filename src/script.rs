//! Running a deck's action cards: one [`Frame`] per `draw`, and one per
//! frame of an `animate` block.
//!
//! [`frames`] builds the figure and checks the deck statically (a `draw`
//! reached before any `view`, a bad `view`), then returns a lazy [`Script`]:
//! an iterator that performs the action cards in order, `repeat` blocks
//! nesting, and stops at each `draw` and after each frame of an `animate`
//! block (its paced cards acting with their shares, see [`crate::pace`]). Callers can stop early, or step over
//! frames without copying their ellipsoids ([`Script::skip_frame`],
//! [`Script::next_frame_where`], [`Script::within`]).

use glam::DVec3;
use thiserror::Error;

use crate::colour::Rgb;
use crate::deck::{Action, ActionCard, Animate, Deck, Pace, PacedCard, RotateCentre, Span};
use crate::figure::{ActionError, Ellipsoid, Figure, FigureError};
use crate::pace::{fraction, share_of, view_step};

/// What one `draw` card sees: the posed ellipsoids and the camera.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    /// 1-based frame number, in the order the frames were made (by `draw`
    /// cards and `animate` blocks alike).
    pub index: usize,
    /// The `draw` card that made it, or the `animate` card of its block.
    pub card: Span,
    /// The window centre (d_x, d_y, d_z) from the last `view`: the eye is at
    /// (d_x, d_y, 0) and the picture plane at distance d_z.
    pub view: DVec3,
    /// The posed ellipsoids, in definition order.
    pub ellipsoids: Vec<Ellipsoid>,
    /// Each ellipsoid's line colour, in definition order; empty when the
    /// deck has no `colour` card (every line in the writer's default
    /// colour, black). [`Frame::colour`] reads it.
    pub colours: Vec<Rgb>,
}

impl Frame {
    /// The colour of ellipsoid `i` (0-based): black unless a `colour` card
    /// gave it another.
    pub fn colour(&self, i: usize) -> Rgb {
        self.colours.get(i).copied().unwrap_or(Rgb::BLACK)
    }

    /// Whether the deck colours its lines (it has a `colour` card).
    pub fn coloured(&self) -> bool {
        !self.colours.is_empty()
    }
}

/// Running a deck failed.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ScriptError {
    /// The figure's ellipsoid and joint cards do not make a figure.
    #[error(transparent)]
    Figure(#[from] FigureError),
    /// A `draw` card reached before any `view` card.
    #[error(
        "{span}: error: `draw` before any `view` card: expected a `view X Y Z` card \
         before the first `draw`"
    )]
    DrawBeforeView {
        /// The `draw` card.
        span: Span,
    },
    /// An `animate` block whose first frame is drawn before any `view`
    /// card has acted (none before the block, none at its frame 1).
    #[error(
        "{span}: error: the first frame of this `animate` block is drawn before any `view` \
         card: expected a `view X Y Z` card before the block, or a paced `view` acting at its frame 1"
    )]
    AnimateBeforeView {
        /// The `animate` card.
        span: Span,
    },
    /// A `view` card whose window centre is not finite or has d_z ≤ 0.
    #[error(
        "{span}: error: `view {} {} {}` is not a usable window centre: expected finite \
         numbers with d_z > 0",
        .view.x, .view.y, .view.z
    )]
    BadView {
        /// The `view` card.
        span: Span,
        /// The window centre it gave.
        view: DVec3,
    },
    /// An action card failed. (Its message holds the action's: the error
    /// is not also given as a source, which a chain printer such as
    /// `anyhow`'s `{:#}` would print a second time.)
    #[error("{span}: error: {error}")]
    Action {
        /// The action card.
        span: Span,
        /// What went wrong.
        error: ActionError,
    },
}

/// How many frames the deck's action cards make: the number of `draw` cards
/// and the frames of the `animate` blocks, each multiplied by the counts of
/// the `repeat` blocks around it, saturating at `u64::MAX`.
pub fn frame_count(deck: &Deck) -> u64 {
    count_draws(&deck.actions)
}

fn count_draws(cards: &[ActionCard]) -> u64 {
    cards.iter().fold(0u64, |n, card| {
        n.saturating_add(match &card.action {
            Action::Draw => 1,
            Action::Animate(block) => block.frames,
            Action::Repeat { count, body } => count.saturating_mul(count_draws(body)),
            _ => 0,
        })
    })
}

/// Where an `animate` block's frames fall in the deck (for `check`).
#[derive(Debug, Clone, PartialEq)]
pub struct AnimateBlock<'a> {
    /// The `animate` card.
    pub span: &'a Span,
    /// The block.
    pub block: &'a Animate,
    /// The deck frame number of its first frame, the first time it runs.
    pub first: u64,
    /// How many times it runs (the product of the `repeat` counts around it).
    pub runs: u64,
}

/// The deck's `animate` blocks in order, each with where its frames first
/// fall; blocks inside a `repeat 0` never run and are left out. Frame
/// numbers saturate at `u64::MAX`.
pub fn animate_blocks(deck: &Deck) -> Vec<AnimateBlock<'_>> {
    fn walk<'a>(cards: &'a [ActionCard], start: u64, runs: u64, out: &mut Vec<AnimateBlock<'a>>) {
        let mut made = start;
        for card in cards {
            match &card.action {
                Action::Draw => made = made.saturating_add(1),
                Action::Animate(block) => {
                    out.push(AnimateBlock {
                        span: &card.span,
                        block,
                        first: made.saturating_add(1),
                        runs,
                    });
                    made = made.saturating_add(block.frames);
                }
                Action::Repeat { count, body } if *count > 0 => {
                    walk(body, made, runs.saturating_mul(*count), out);
                    made = made.saturating_add(count.saturating_mul(count_draws(body)));
                }
                _ => {}
            }
        }
    }
    let mut out = Vec::new();
    walk(&deck.actions, 0, 1, &mut out);
    out
}

/// Whether any of `cards` (inside `repeat` blocks too) is a `colour` card.
pub fn has_colour(cards: &[ActionCard]) -> bool {
    cards.iter().any(|c| match &c.action {
        Action::Colour { .. } => true,
        Action::Repeat { body, .. } => has_colour(body),
        Action::Animate(block) => block
            .cards
            .iter()
            .any(|c| matches!(c.action, Action::Colour { .. })),
        _ => false,
    })
}

/// Builds the deck's figure and returns the lazy frame iterator.
///
/// Errors found without running the actions come first: the figure's tree
/// errors, a `draw` that would run before any `view` (cards inside a
/// `repeat 0` never run and are not checked), a bad `view`.
pub fn frames(deck: &Deck) -> Result<Script<'_>, ScriptError> {
    let figure = Figure::new(deck)?;
    let mut seen_view = false;
    check_views(&deck.actions, &mut seen_view)?;
    Ok(Script {
        figure,
        view: None,
        stack: vec![Level::Cards {
            cards: &deck.actions,
            pos: 0,
            remaining: 0,
        }],
        drawn: 0,
        last_draw: None,
        done: false,
        coloured: has_colour(&deck.actions),
    })
}

/// Walks the cards in the order they first run. One pass through a repeated
/// body suffices: whether a `view` has been seen only ever turns true.
fn check_views(cards: &[ActionCard], seen_view: &mut bool) -> Result<(), ScriptError> {
    for card in cards {
        match &card.action {
            Action::View(v) => {
                check_view(&card.span, *v)?;
                *seen_view = true;
            }
            Action::Animate(block) => {
                for c in &block.cards {
                    if let Action::View(v) = c.action {
                        check_view(&c.span, v)?;
                    }
                }
                // Its frame 1 is drawn after the cards acting at frame 1.
                let view_at_1 = block
                    .cards
                    .iter()
                    .any(|c| c.first == 1 && matches!(c.action, Action::View(_)));
                if !*seen_view && !view_at_1 {
                    return Err(ScriptError::AnimateBeforeView {
                        span: card.span.clone(),
                    });
                }
                *seen_view = true;
            }
            Action::Draw if !*seen_view => {
                return Err(ScriptError::DrawBeforeView {
                    span: card.span.clone(),
                });
            }
            Action::Repeat { count, body } if *count > 0 => check_views(body, seen_view)?,
            _ => {}
        }
    }
    Ok(())
}

fn check_view(span: &Span, view: DVec3) -> Result<(), ScriptError> {
    if view.is_finite() && view.z > 0.0 {
        Ok(())
    } else {
        Err(ScriptError::BadView {
            span: span.clone(),
            view,
        })
    }
}

/// One block being run.
#[derive(Debug, Clone)]
enum Level<'a> {
    /// Action cards: the file level or a `repeat` block.
    Cards {
        cards: &'a [ActionCard],
        /// The next card to run.
        pos: usize,
        /// Passes still to run after the current one.
        remaining: u64,
    },
    /// An `animate` block.
    Animate(BlockRun<'a>),
}

/// The run of an `animate` block: the next frame, and which of its cards
/// act in it, found without scanning every card at every frame.
#[derive(Debug, Clone)]
struct BlockRun<'a> {
    block: &'a Animate,
    /// Its `animate` card.
    span: &'a Span,
    /// The next frame to make (1-based within the block).
    next: u64,
    /// The cards' indices by first frame (ties in written order).
    by_first: Vec<usize>,
    /// How many of `by_first` have started.
    started: usize,
    /// The cards whose range holds the current frame, in written order.
    active: Vec<usize>,
}

impl<'a> BlockRun<'a> {
    fn new(block: &'a Animate, span: &'a Span) -> Self {
        let mut by_first: Vec<usize> = (0..block.cards.len()).collect();
        // Stable: cards starting together stay in written order.
        by_first.sort_by_key(|&i| block.cards[i].first);
        BlockRun {
            block,
            span,
            next: 1,
            by_first,
            started: 0,
            active: Vec::new(),
        }
    }

    /// Moves to frame `f` (the frames come in order): the cards starting
    /// by `f` join the active ones, those that ended before it leave.
    fn enter(&mut self, f: u64) {
        let cards = &self.block.cards;
        while let Some(&i) = self.by_first.get(self.started) {
            if cards[i].first > f {
                break;
            }
            self.started += 1;
            if let Err(at) = self.active.binary_search(&i) {
                self.active.insert(at, i);
            }
        }
        self.active.retain(|&i| cards[i].last >= f);
    }
}

/// The lazy run of a deck's action cards; yields one [`Frame`] per `draw`.
///
/// After an error the iterator yields nothing more.
#[derive(Debug, Clone)]
pub struct Script<'a> {
    figure: Figure,
    view: Option<DVec3>,
    stack: Vec<Level<'a>>,
    drawn: usize,
    last_draw: Option<&'a Span>,
    done: bool,
    /// The deck has a `colour` card: frames carry their colours.
    coloured: bool,
}

impl<'a> Script<'a> {
    /// The figure as posed now (after the last `draw` reached, exactly as
    /// that draw saw it).
    pub fn figure(&self) -> &Figure {
        &self.figure
    }

    /// The current window centre, if a `view` has run.
    pub fn view(&self) -> Option<DVec3> {
        self.view
    }

    /// How many frames have been made so far (by `draw` cards and
    /// `animate` blocks).
    pub fn frames_drawn(&self) -> usize {
        self.drawn
    }

    /// Runs the cards up to and including the next frame (a `draw`, or the
    /// next frame of an `animate` block) and returns that frame's 1-based
    /// index, without copying the ellipsoids; `None` when the cards are
    /// done.
    pub fn skip_frame(&mut self) -> Option<Result<usize, ScriptError>> {
        match self.advance()? {
            Ok(()) => Some(Ok(self.drawn)),
            Err(e) => {
                self.done = true;
                Some(Err(e))
            }
        }
    }

    /// The last frame made (`None` before the first).
    pub fn current_frame(&self) -> Option<Frame> {
        let span = self.last_draw?;
        Some(Frame {
            index: self.drawn,
            card: span.clone(),
            view: self.view?,
            ellipsoids: self.figure.ellipsoids().to_vec(),
            colours: if self.coloured {
                self.figure.colours().to_vec()
            } else {
                Vec::new()
            },
        })
    }

    /// The next frame whose index `keep` accepts; frames it rejects are run
    /// but not copied.
    pub fn next_frame_where(
        &mut self,
        mut keep: impl FnMut(usize) -> bool,
    ) -> Option<Result<Frame, ScriptError>> {
        loop {
            match self.skip_frame()? {
                Ok(index) if keep(index) => return self.current_frame().map(Ok),
                Ok(_) => {}
                Err(e) => return Some(Err(e)),
            }
        }
    }

    /// Only frames `first..=last` (1-based): earlier ones are run without
    /// being copied, and the run stops after `last`.
    pub fn within(self, first: usize, last: usize) -> Within<'a> {
        Within {
            script: self,
            first,
            last,
        }
    }

    /// Runs cards until a `draw` has run (`Some(Ok)`), the cards are done
    /// (`None`) or an action fails.
    fn advance(&mut self) -> Option<Result<(), ScriptError>> {
        if self.done {
            return None;
        }
        loop {
            let Some(top) = self.stack.last_mut() else {
                self.done = true;
                return None;
            };
            let (cards, pos, remaining) = match top {
                Level::Cards {
                    cards,
                    pos,
                    remaining,
                } => (*cards, pos, remaining),
                Level::Animate(run) => {
                    let f = run.next;
                    if f > run.block.frames {
                        self.stack.pop();
                        continue;
                    }
                    run.next += 1;
                    run.enter(f);
                    let (block, span) = (run.block, run.span);
                    let active = std::mem::take(&mut run.active);
                    let result = self.animate_frame(block, span, f, &active);
                    if let Some(Level::Animate(run)) = self.stack.last_mut() {
                        run.active = active;
                    }
                    return Some(result);
                }
            };
            let Some(card) = cards.get(*pos) else {
                if *remaining > 0 {
                    *remaining -= 1;
                    *pos = 0;
                } else {
                    self.stack.pop();
                }
                continue;
            };
            *pos += 1;
            if let Err(e) = self.run(card) {
                return Some(Err(e));
            }
            if matches!(card.action, Action::Draw) {
                return Some(Ok(()));
            }
        }
    }

    /// Makes frame `f` of an `animate` block: every paced card whose range
    /// holds `f` (the `active` ones, in written order) acts with its share;
    /// then the frame is drawn.
    fn animate_frame(
        &mut self,
        block: &'a Animate,
        span: &'a Span,
        f: u64,
        active: &[usize],
    ) -> Result<(), ScriptError> {
        for &i in active {
            let card = &block.cards[i];
            self.paced(card, f - card.first + 1, card.last - card.first + 1)?;
        }
        if self.view.is_none() {
            return Err(ScriptError::AnimateBeforeView { span: span.clone() });
        }
        self.drawn = self.drawn.saturating_add(1);
        self.last_draw = Some(span);
        Ok(())
    }

    /// Performs frame `k` of the `n` frames of a paced card's range.
    fn paced(&mut self, card: &PacedCard, k: u64, n: u64) -> Result<(), ScriptError> {
        let pace = card.pace;
        let fig = &mut self.figure;
        let result = match &card.action {
            Action::Shift(d) => fig.shift(DVec3::new(
                share_of(pace, d.x, k, n),
                share_of(pace, d.y, k, n),
                share_of(pace, d.z, k, n),
            )),
            Action::Rotate {
                angle,
                axis,
                centre,
            } => {
                let a = share_of(pace, *angle, k, n);
                match *centre {
                    RotateCentre::Point(p) => fig.rotate(a, *axis, p),
                    RotateCentre::Ellipsoid(e) => fig.rotate_about_ellipsoid(a, *axis, e),
                }
            }
            Action::Bend {
                joint,
                ellipsoid,
                angle,
                axis,
            } => fig.bend(*joint, *ellipsoid, share_of(pace, *angle, k, n), *axis),
            Action::Grow(f) => fig.grow(if pace == Pace::Every {
                *f
            } else {
                f.powf(fraction(pace, k, n))
            }),
            Action::Ground => fig.ground(),
            Action::Colour { ellipsoid, colour } => fig.colour(*ellipsoid, *colour),
            Action::View(target) => {
                check_view(&card.span, *target)?;
                let d = match self.view {
                    Some(d) if k < n => d + view_step(pace, k, n) * (*target - d),
                    // No window yet to move from, or the range's last
                    // frame: exactly the target.
                    _ => *target,
                };
                check_view(&card.span, d)?;
                self.view = Some(d);
                Ok(())
            }
            // The parser lets no other action into a paced card.
            Action::Draw | Action::Repeat { .. } | Action::Animate(_) => Ok(()),
        };
        result.map_err(|error| ScriptError::Action {
            span: card.span.clone(),
            error,
        })
    }

    /// Performs one card (a `repeat` or `animate` only enters its block).
    fn run(&mut self, card: &'a ActionCard) -> Result<(), ScriptError> {
        let fig = &mut self.figure;
        let result = match &card.action {
            Action::Draw => {
                if self.view.is_none() {
                    return Err(ScriptError::DrawBeforeView {
                        span: card.span.clone(),
                    });
                }
                self.drawn = self.drawn.saturating_add(1);
                self.last_draw = Some(&card.span);
                Ok(())
            }
            Action::View(v) => {
                check_view(&card.span, *v)?;
                self.view = Some(*v);
                Ok(())
            }
            Action::Animate(block) => {
                self.stack
                    .push(Level::Animate(BlockRun::new(block, &card.span)));
                Ok(())
            }
            Action::Repeat { count, body } => {
                if *count > 0 && !body.is_empty() {
                    self.stack.push(Level::Cards {
                        cards: body,
                        pos: 0,
                        remaining: count - 1,
                    });
                }
                Ok(())
            }
            Action::Shift(d) => fig.shift(*d),
            Action::Rotate {
                angle,
                axis,
                centre,
            } => match *centre {
                RotateCentre::Point(p) => fig.rotate(*angle, *axis, p),
                RotateCentre::Ellipsoid(e) => fig.rotate_about_ellipsoid(*angle, *axis, e),
            },
            Action::Ground => fig.ground(),
            Action::Colour { ellipsoid, colour } => fig.colour(*ellipsoid, *colour),
            Action::Grow(f) => fig.grow(*f),
            Action::Bend {
                joint,
                ellipsoid,
                angle,
                axis,
            } => fig.bend(*joint, *ellipsoid, *angle, *axis),
        };
        result.map_err(|error| ScriptError::Action {
            span: card.span.clone(),
            error,
        })
    }
}

impl Iterator for Script<'_> {
    type Item = Result<Frame, ScriptError>;

    fn next(&mut self) -> Option<Self::Item> {
        self.next_frame_where(|_| true)
    }
}

/// The frames `first..=last` of a [`Script`] (see [`Script::within`]).
#[derive(Debug, Clone)]
pub struct Within<'a> {
    script: Script<'a>,
    first: usize,
    last: usize,
}

impl Iterator for Within<'_> {
    type Item = Result<Frame, ScriptError>;

    fn next(&mut self) -> Option<Self::Item> {
        if self.first > self.last || self.script.frames_drawn() >= self.last {
            return None;
        }
        let first = self.first;
        self.script.next_frame_where(|i| i >= first)
    }
}
