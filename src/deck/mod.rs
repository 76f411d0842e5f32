//! The deck language (see `docs/decks.md`): lexing, parsing, `include`,
//! name resolution and validation, with every error located at `file:line:col`.
//!
//! ```
//! use ovoid::deck::{parse_str, Action, MemoryLoader};
//!
//! let deck = parse_str(
//!     "ellipsoid body 1 2 1\nview 0 0 10\ndraw\n",
//!     "one.deck",
//!     &MemoryLoader::new(),
//! )
//! .expect("a valid deck");
//! assert_eq!(deck.ellipsoids[0].name, "body");
//! assert_eq!(deck.actions[1].action, Action::Draw);
//! ```

mod ast;
mod cards;
mod error;
mod keyword;
mod lexer;
mod loader;
mod paced;
mod parser;
mod resolve;
mod vars;
mod words;

use std::path::Path;
use std::sync::Arc;

pub use ast::{
    Action, ActionCard, Animate, Axis, Call, Deck, EllipsoidCard, JointCard, Pace, PacedCard,
    RotateCentre, Span,
};
pub use error::{DeckError, Diagnostic, ErrorKind};
pub use loader::{FsLoader, MemoryLoader, NotUtf8, SourceLoader, decode_utf8};
pub use parser::{MAX_INCLUDE_DEPTH, MAX_REPEAT_DEPTH};
pub use resolve::MAX_PACED_CARDS;

/// Parses the deck file at `path`, reading its includes from disk. The
/// file's name in errors is `path` as given.
pub fn parse_file(path: &Path) -> Result<Deck, DeckError> {
    let shown: Arc<str> = Arc::from(path.display().to_string());
    match FsLoader.load(path) {
        Ok(text) => parser::Parser::new(&FsLoader).run(&text, shown, path),
        Err(e) => {
            let mut diags = error::Diagnostics::default();
            let span = Span {
                file: Arc::clone(&shown),
                line: 0,
                col: 0,
            };
            parser::Parser::load_error(&mut diags, 0, &e, &shown, span, None);
            Err(diags
                .into_error()
                .unwrap_or_else(|| DeckError::internal(&shown)))
        }
    }
}

/// Parses `source`, a deck the user calls `file_name`; includes are read
/// through `loader`, relative to `file_name`'s directory.
pub fn parse_str(
    source: &str,
    file_name: &str,
    loader: &dyn SourceLoader,
) -> Result<Deck, DeckError> {
    parser::Parser::new(loader).run(source, Arc::from(file_name), Path::new(file_name))
}
