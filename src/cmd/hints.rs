//! What to do next: a `help:` line after an error that does not already end
//! with one, saying what to do about this error in particular.

use ovoid::deck::{DeckError, ErrorKind};
use ovoid::device::DeviceError;
use ovoid::figure::{ActionError, FigureError};
use ovoid::input::svg::SvgError;
use ovoid::output::files::WriteError;
use ovoid::output::preview::PreviewError;
use ovoid::page::PageError;
use ovoid::render::RenderError;
use ovoid::script::ScriptError;

/// The next step for `err`, when the message itself does not say it.
pub fn next_step(err: &anyhow::Error) -> Option<&'static str> {
    if let Some(deck) = err.downcast_ref::<DeckError>() {
        let last = deck.diagnostics.last()?;
        return match &last.help {
            Some(_) => None,
            None => Some(deck_help(last.kind)),
        };
    }
    if let Some(e) = script_error(err) {
        return Some(script_help(e));
    }
    if let Some(RenderError::Page(PageError::NoRoom { .. })) = err.downcast_ref::<RenderError>() {
        return Some("use a smaller --margin or a larger --paper");
    }
    let device = super::cause(err, |r| match r {
        RenderError::Device(d) => Some(d),
        _ => None,
    });
    match device {
        Some(DeviceError::NoPenLeft { .. }) => {
            return Some(
                "--swap-pens pauses to swap pens in the last stall; or give colours a shared pen with --pens \"#c82828=1,…\"",
            );
        }
        Some(DeviceError::NoSuchPen { .. }) => {
            return Some("`ovoid devices show NAME` shows the device's pens");
        }
        Some(DeviceError::PenPerLayerWithColours) => {
            return Some("run it again without --pen-per-layer");
        }
        _ => {}
    }
    let clipped_away = matches!(device, Some(DeviceError::ClippedAway { .. }));
    if clipped_away {
        return Some("use a smaller --scale, or none: the drawing is then fitted to the paper");
    }
    if let Some(SvgError::Io { .. }) = err.downcast_ref::<SvgError>() {
        return Some("check the path; `ls` shows what is there");
    }
    if err.downcast_ref::<WriteError>().is_some() {
        return Some("check that the folder may be written to, or choose another place with -o");
    }
    if let Some(PreviewError::TooLarge { .. }) = err.downcast_ref::<PreviewError>() {
        return Some("use a lower --dpi (the default is 96)");
    }
    None
}

/// The script error in `err`'s chain, directly or inside a render error.
fn script_error(err: &anyhow::Error) -> Option<&ScriptError> {
    super::cause(err, |r| match r {
        RenderError::Script(s) => Some(&**s),
        _ => None,
    })
}

/// What to do about a deck error that came without a suggestion of its own.
fn deck_help(kind: ErrorKind) -> &'static str {
    use ErrorKind as K;
    match kind {
        K::Io => "check the path; `ls` shows what is there",
        K::InvalidUtf8 => "save the deck as UTF-8 text",
        K::UnknownKeyword => "the cards are listed in docs/decks.md",
        K::WrongArgumentCount => "each card's form is in docs/decks.md",
        K::MalformedNumber => "write a plain decimal number, such as 12, -3.5 or 1e3",
        K::NonFiniteNumber => "use a finite number (at most about ±1.7e308)",
        K::ExpectedNumber => "this argument is a number: each card's form is in docs/decks.md",
        K::ExpectedName => "a name starts with a letter and goes on with letters, digits or _",
        K::InvalidName => "names are letters, digits and _ (a comment starts with #)",
        K::UnterminatedString => "close the path with a \" on the same line",
        K::ExpectedPath => "write the file in quotes: include \"figures/human.deck\"",
        K::BadAxis => "an axis is x, y or z (or 1, 2, 3)",
        K::NonPositiveSemiAxis => "give every semi-axis a length above 0",
        K::NonPositiveGrowth => "a factor above 0: 2 doubles, 0.5 halves",
        K::NonPositiveViewDistance => {
            "the eye is at z = 0 looking along +z: give the view a distance above 0"
        }
        K::BadRepeatCount => "give `repeat` a whole number of times, 0 or more",
        K::EndWithoutRepeat => "remove this `end`, or add the `repeat N` it closes",
        K::UnclosedRepeat => "add an `end` after the cards to repeat",
        K::RepeatTooDeep => "nest fewer `repeat` blocks inside one another",
        K::UnknownName => "define the name with an `ellipsoid` or `joint` card first",
        K::NumberOutOfRange => "ellipsoids and joints are numbered from 1 in the order defined",
        K::DuplicateName => "give each ellipsoid and joint a name of its own",
        K::SelfJoint => "a joint connects two different ellipsoids",
        K::BendEllipsoidNotOnJoint => "name one of the two ellipsoids the joint connects",
        K::DefinitionAfterAction => {
            "move the `ellipsoid` and `joint` cards above the first action card"
        }
        K::IncludeLoop => "remove the `include` that leads back to this file",
        K::MissingInclude => "check the path: it is relative to the file that includes it",
        K::IncludeTooDeep => "include fewer files within one another",
        K::UnknownVariable => "give the variable a value with `set NAME NUMBER` above this card",
        K::BadFrameCount => "give the block a whole number of frames, 1 or more",
        K::BadFrameRange => "a range A B runs within the block's frames: 1 <= A <= B <= N",
        K::CallPastEnd => "start the call earlier, or make the block longer",
        K::UnknownSequence => "define the sequence above the card that calls it",
        K::NotAllowedInRange => {
            "a paced card's action is shift, rotate, bend, grow, ground, view or colour"
        }
        K::DrawInAnimate => "remove the `draw`: an `animate` block draws each of its frames",
        K::MissingAction => "write the action after the frames: `linear 1 12 bend …`",
        K::ExpectedPace => "start the card with a pace: `linear A B …` or `at A …`",
        K::MisplacedCard => {
            "the cards of deck language 2 and where they stand are in docs/decks.md"
        }
        K::UnclosedBlock => "add an `end` after the block's cards",
        K::TooManyPacedCards => "call fewer sequences, or sequences that call fewer",
        K::TooManyErrors => "fix these first, then run `ovoid check` again",
        // Not the deck's fault: say so.
        K::Internal => "this is a bug in ovoid: please report it with the deck",
        _ => "fix the card named above, then run `ovoid check` (the cards are in docs/decks.md)",
    }
}

/// What to do about an error found while running the deck's cards.
fn script_help(e: &ScriptError) -> &'static str {
    match e {
        ScriptError::DrawBeforeView { .. } => "add a `view X Y Z` card before the first `draw`",
        ScriptError::AnimateBeforeView { .. } => {
            "add a `view X Y Z` card before the block, or `at 1 view X Y Z` in it"
        }
        ScriptError::BadView { .. } => "give the view finite numbers and a distance above 0",
        ScriptError::Figure(f) => match f {
            FigureError::Unreached { .. } => {
                "add a `joint` that connects it to an ellipsoid of the figure"
            }
            FigureError::Loop { .. } => "remove one of the joints of the loop",
            FigureError::SelfJoint { .. } => "a joint connects two different ellipsoids",
            FigureError::NoSuchEllipsoid { .. } => {
                "ellipsoids are numbered from 1 in the order defined"
            }
            FigureError::BadAxes { .. } => "give every semi-axis a finite length above 0",
            FigureError::NonFinite { .. } => "give the joint's offsets moderate sizes",
        },
        ScriptError::Action { error, .. } => match error {
            ActionError::NonFinite { .. } => {
                "use smaller numbers on this card (or on the `grow` and `shift` cards before it)"
            }
            ActionError::NoSuchJoint { .. } => "joints are numbered from 1 in the order defined",
            ActionError::NoSuchEllipsoid { .. } => {
                "ellipsoids are numbered from 1 in the order defined"
            }
            ActionError::NotOnJoint { .. } => "name one of the two ellipsoids the joint connects",
            ActionError::BadFactor { .. } => "a factor above 0: 2 doubles, 0.5 halves",
        },
    }
}
