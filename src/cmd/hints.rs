//! What to do next: a `help:` line after an error that does not already end
//! with one.

use ovoid::deck::{DeckError, ErrorKind};
use ovoid::input::svg::SvgError;
use ovoid::output::files::WriteError;
use ovoid::output::preview::PreviewError;
use ovoid::page::PageError;
use ovoid::render::RenderError;

/// The next step for `err`, when the message itself does not say it.
pub fn next_step(err: &anyhow::Error) -> Option<&'static str> {
    if let Some(deck) = err.downcast_ref::<DeckError>() {
        let last = deck.diagnostics.last()?;
        return match (&last.help, last.kind) {
            (Some(_), _) => None,
            (None, ErrorKind::Io) => Some("check the path; `ls` shows what is there"),
            (None, _) => Some(
                "fix the card named above, then run `ovoid check` on the deck (the language is in docs/decks.md)",
            ),
        };
    }
    if let Some(RenderError::Page(PageError::NoRoom { .. })) = err.downcast_ref::<RenderError>() {
        return Some("use a smaller --margin or a larger --paper");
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
