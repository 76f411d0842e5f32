//! The subcommands, one file each, and how their errors reach the user.

use std::process::ExitCode;

use ovoid::deck::DeckError;
use ovoid::figure::FigureError;
use ovoid::hidden::HiddenError;
use ovoid::render::RenderError;
use ovoid::script::ScriptError;

pub mod check;
pub mod completions;
pub mod devices;
mod hints;
pub mod optimize;
pub mod plot;
pub mod preview;
pub mod progress;
pub mod render;
pub mod send;
pub mod signals;
pub mod sim;
pub mod simdev;
pub mod watch;

/// A mistake in how the command was called (exit code 2), as opposed to bad
/// input (exit code 1).
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct UsageError(pub String);

/// Whether the error (or one of its causes) is a deck, figure or script
/// error: their messages already start with `FILE:LINE:COL: error:`.
fn located(err: &anyhow::Error) -> bool {
    err.chain().any(|e| {
        e.is::<DeckError>()
            || e.is::<FigureError>()
            || e.is::<ScriptError>()
            // Transparent: the chain shows its source's causes, not the script error.
            || matches!(e.downcast_ref::<RenderError>(), Some(RenderError::Script(_)))
    })
}

/// Where the `file:line:col` that `text` starts with ends (the `: ` after
/// it), if it starts with one.
pub fn located_prefix(text: &str) -> Option<usize> {
    let end = text.find(": ")?;
    let mut parts = text[..end].rsplitn(3, ':');
    let (col, line, file) = (parts.next()?, parts.next()?, parts.next()?);
    let digits = |s: &str| !s.is_empty() && s.bytes().all(|b| b.is_ascii_digit());
    (digits(col) && digits(line) && !file.is_empty() && !file.contains(' ')).then_some(end)
}

/// The first cause of type `T` in `err`'s chain, standing alone or inside
/// a transparent [`RenderError`] variant (which `inside` picks out; the
/// chain skips past those to their sources' causes).
pub(crate) fn cause<'a, T: std::error::Error + 'static>(
    err: &'a anyhow::Error,
    inside: impl Fn(&'a RenderError) -> Option<&'a T>,
) -> Option<&'a T> {
    err.chain().find_map(|e| {
        e.downcast_ref::<T>()
            .or_else(|| e.downcast_ref::<RenderError>().and_then(&inside))
    })
}

/// The engine's error, if that is what stopped the command.
fn hidden_error(err: &anyhow::Error) -> Option<&HiddenError> {
    cause(err, |r| match r {
        RenderError::Hidden(h) => Some(h),
        _ => None,
    })
}

/// Print an error with its causes and choose the exit code.
pub fn report(err: &anyhow::Error) -> ExitCode {
    if let Some(e) = err.downcast_ref::<plot::Exit>() {
        eprintln!("error: {}", e.message);
        return ExitCode::from(e.code);
    }
    // The reader went away (`ovoid … | head`): not a failure of ours.
    let broken_pipe = err.chain().any(|e| {
        e.downcast_ref::<std::io::Error>()
            .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe)
    });
    if broken_pipe {
        return ExitCode::SUCCESS;
    }
    // A frame that could not be drawn: located like the deck's errors.
    if let Some(e) = hidden_error(err) {
        eprintln!("{}: error: frame {}: {}", e.card(), e.frame(), e.message());
        eprintln!("  help: {}", e.help());
        return ExitCode::from(1);
    }
    let usage = err.downcast_ref::<UsageError>().is_some();
    // Deck diagnostics already carry `file:line:col: error:`; others get a prefix.
    let text = format!("{err:#}");
    if located(err) {
        eprintln!("{text}");
    } else {
        eprintln!("error: {text}");
    }
    if let Some(hint) = hints::next_step(err) {
        eprintln!("  help: {hint}");
    }
    if usage {
        eprintln!("For more information, try '--help'.");
        ExitCode::from(2)
    } else {
        ExitCode::from(1)
    }
}

#[cfg(test)]
mod tests {
    use super::located_prefix;

    #[test]
    fn a_message_about_a_card_is_told_by_its_place() {
        assert_eq!(located_prefix("walk.deck:4:1: frame 1: near"), Some(13));
        assert_eq!(located_prefix("decks/a b/x.deck:4:1: near"), None);
        assert_eq!(located_prefix("the simulated HP 7475A reported: x"), None);
        assert_eq!(located_prefix("x.deck:4: near"), None);
        assert_eq!(located_prefix("C:12:3: odd but located"), Some(6));
    }
}
