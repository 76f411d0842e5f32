//! Reading cards top to bottom: definitions, action cards, `repeat` blocks
//! and `include`s, every error reported where it stands.

use std::io;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use super::cards::{action, ellipsoid, joint, repeat_count};
use super::error::{DeckError, Diagnostics, ErrorKind};
use super::keyword::{KEYWORDS, Keyword};
use super::lexer::{Token, TokenKind, lex};
use super::loader::{NotUtf8, SourceLoader};
use super::resolve::{
    Pending, PendingAction, PendingCard, PendingEllipsoid, PendingJoint, resolve,
};
use super::words::{CardReader, clip, is_name};
use super::{Deck, Span};
use crate::suggest::{is_close, nearest};

/// `repeat` blocks may nest this deep.
pub const MAX_REPEAT_DEPTH: usize = 64;
/// `include`s may nest this deep.
pub const MAX_INCLUDE_DEPTH: usize = 64;

/// An open block: the file level or a `repeat`.
struct Block {
    /// The `repeat` card and its reading order (`None`: the top level).
    opener: Option<(Span, u64)>,
    count: u64,
    body: Vec<PendingCard>,
    /// False for a block nested too deep: on `end` its cards join the
    /// enclosing block (still checked), so the tree never gets deeper.
    keep: bool,
}

/// The state of one parse.
pub(crate) struct Parser<'l> {
    loader: &'l dyn SourceLoader,
    diags: Diagnostics,
    pending: Pending,
    blocks: Vec<Block>,
    /// The first action card, once seen.
    first_action: Option<Span>,
    misplaced_reported: bool,
    too_deep_reported: bool,
    /// The files being read, outermost first: identity and name as shown.
    chain: Vec<(PathBuf, Arc<str>)>,
    /// Reading order of the current card, across files.
    order: u64,
}

impl<'l> Parser<'l> {
    /// A parser that reads includes through `loader`.
    pub(crate) fn new(loader: &'l dyn SourceLoader) -> Self {
        Parser {
            loader,
            diags: Diagnostics::default(),
            pending: Pending::default(),
            blocks: vec![Block {
                opener: None,
                count: 1,
                body: Vec::new(),
                keep: true,
            }],
            first_action: None,
            misplaced_reported: false,
            too_deep_reported: false,
            chain: Vec::new(),
            order: 0,
        }
    }

    /// Parses `text`, the file the user named `file`, found at `path`.
    pub(crate) fn run(
        mut self,
        text: &str,
        file: Arc<str>,
        path: &Path,
    ) -> Result<Deck, DeckError> {
        self.chain
            .push((self.loader.identity(path), Arc::clone(&file)));
        self.source(text, Arc::clone(&file), path);
        let top = self.blocks.pop().map(|b| b.body).unwrap_or_default();
        self.pending.actions = top;
        let deck = resolve(self.pending, &mut self.diags);
        match (deck, self.diags.into_error()) {
            (_, Some(err)) => Err(err),
            (Some(deck), None) => Ok(deck),
            (None, None) => Err(DeckError::internal(&file)),
        }
    }

    /// Reports a file that could not be read, at `span` (an include card's
    /// path, or line 0 of a top-level file).
    pub(crate) fn load_error(
        diags: &mut Diagnostics,
        order: u64,
        err: &io::Error,
        shown: &Arc<str>,
        span: Span,
        dir_help: Option<String>,
    ) {
        if let Some(at) = err.get_ref().and_then(|e| e.downcast_ref::<NotUtf8>()) {
            let span = Span {
                file: Arc::clone(shown),
                line: at.line,
                col: at.col,
            };
            diags.push(
                order,
                span,
                ErrorKind::InvalidUtf8,
                "the file is not valid UTF-8 text".into(),
                None,
            );
        } else if err.kind() == io::ErrorKind::NotFound && dir_help.is_some() {
            diags.push(
                order,
                span,
                ErrorKind::MissingInclude,
                format!("included file '{shown}' not found"),
                dir_help,
            );
        } else {
            diags.push(
                order,
                span,
                ErrorKind::Io,
                format!("cannot read '{shown}': {err}"),
                None,
            );
        }
    }

    /// Reads the cards of one file.
    fn source(&mut self, text: &str, file: Arc<str>, path: &Path) {
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        let dir = path.parent().unwrap_or(Path::new("")).to_path_buf();
        let base = self.blocks.len();
        for (i, line) in text.lines().enumerate() {
            if self.diags.is_full() {
                break;
            }
            self.order += 1;
            let line_no = u32::try_from(i + 1).unwrap_or(u32::MAX);
            self.card(line, &file, line_no, &dir, base);
        }
        while self.blocks.len() > base {
            let opener = self.blocks.last().and_then(|b| b.opener.clone());
            if let Some((span, order)) = opener.filter(|_| !self.diags.is_full()) {
                self.diags.push(
                    order,
                    span,
                    ErrorKind::UnclosedRepeat,
                    "'repeat' is never closed: expected a matching 'end'".into(),
                    None,
                );
            }
            self.close(false);
        }
    }

    /// Reads one line.
    fn card(&mut self, line: &str, file: &Arc<str>, line_no: u32, dir: &Path, base: usize) {
        let order = self.order;
        let lexed = lex(line);
        let span_at = |col| Span {
            file: Arc::clone(file),
            line: line_no,
            col,
        };
        if let Some(col) = lexed.unterminated {
            self.diags.push(
                order,
                span_at(col),
                ErrorKind::UnterminatedString,
                "unterminated string: expected a closing '\"'".into(),
                None,
            );
            return;
        }
        let Some((first, args)) = lexed.tokens.split_first() else {
            return;
        };
        let span = span_at(first.col);
        let keyword = match first.kind {
            TokenKind::Word => Keyword::parse(first.text),
            TokenKind::Quoted => None,
        };
        let Some(kw) = keyword else {
            self.unknown_keyword(first, span, base);
            return;
        };
        if matches!(kw, Keyword::Ellipsoid | Keyword::Joint) {
            self.check_definition_place(kw, &span, order);
        } else if !matches!(kw, Keyword::End | Keyword::Include) && self.first_action.is_none() {
            self.first_action = Some(span.clone());
        }
        if let Some(message) = kw.count_error(args.len()) {
            let help = kw.usage_help();
            self.diags.push(
                order,
                span.clone(),
                ErrorKind::WrongArgumentCount,
                message,
                help,
            );
            self.after_count_error(kw, args, span, order, base);
            return;
        }
        let mut r = CardReader {
            diags: &mut self.diags,
            file,
            line: line_no,
            order,
            keyword: kw,
            failed: false,
            refs: Vec::new(),
        };
        let action = match kw {
            Keyword::Ellipsoid => {
                let e = ellipsoid(&mut r, args, span, order);
                self.pending.ellipsoids.push(e);
                return;
            }
            Keyword::Joint => {
                let j = joint(&mut r, args, span, order);
                self.pending.joints.push(j);
                return;
            }
            Keyword::Repeat => {
                let count = repeat_count(&mut r, &args[0]);
                self.open(span, order, count.unwrap_or(0));
                return;
            }
            Keyword::End => {
                self.end(span, order, base);
                return;
            }
            Keyword::Include => {
                self.include(&args[0], span_at(args[0].col), order, dir);
                return;
            }
            _ => action(&mut r, kw, args),
        };
        match action {
            Some(action) if !r.failed => {
                if let Some(block) = self.blocks.last_mut() {
                    block.body.push(PendingCard { action, span });
                }
            }
            _ => self.pending.loose.append(&mut r.refs),
        }
    }

    /// What a card with the wrong number of arguments still does, so that
    /// later cards are not reported for its sake.
    fn after_count_error(
        &mut self,
        kw: Keyword,
        args: &[Token<'_>],
        span: Span,
        order: u64,
        base: usize,
    ) {
        let name = args.first().and_then(|t| {
            let valid = t.kind == TokenKind::Word && is_name(t.text);
            valid.then(|| {
                let s = Span {
                    col: t.col,
                    ..span.clone()
                };
                (t.text.to_string(), s)
            })
        });
        match kw {
            Keyword::Ellipsoid => self.pending.ellipsoids.push(PendingEllipsoid {
                name,
                axes: None,
                span,
                order,
            }),
            Keyword::Joint => self.pending.joints.push(PendingJoint {
                name,
                ends: [None, None],
                offsets: [None, None],
                span,
                order,
            }),
            Keyword::Repeat => self.open(span, order, 0),
            Keyword::End if self.blocks.len() > base => self.close(true),
            _ => {}
        }
    }

    fn unknown_keyword(&mut self, first: &Token<'_>, span: Span, base: usize) {
        let order = self.order;
        let spellings = KEYWORDS.iter().map(|&(_, s)| s);
        let (message, near) = match first.kind {
            TokenKind::Quoted => (
                "expected a card keyword, found a quoted string".to_string(),
                None,
            ),
            TokenKind::Word => (
                format!("unknown card keyword '{}'", clip(first.text)),
                nearest(first.text, spellings.clone())
                    .filter(|&(_, d)| is_close(d, first.text.chars().count()))
                    .map(|(k, _)| k),
            ),
        };
        let help = match near {
            Some(k) => format!("did you mean `{k}`?"),
            None => {
                let all: Vec<&str> = spellings.collect();
                format!("the cards are: {}", all.join(", "))
            }
        };
        self.diags.push(
            order,
            span.clone(),
            ErrorKind::UnknownKeyword,
            message,
            Some(help),
        );
        // A misspelt `repeat` or `end` still opens or closes its block, so
        // that its partner is not reported too.
        match near {
            Some("repeat") => self.open(span, order, 0),
            Some("end") if self.blocks.len() > base => self.close(true),
            _ => {}
        }
    }

    fn check_definition_place(&mut self, kw: Keyword, span: &Span, order: u64) {
        let Some(first) = &self.first_action else {
            return;
        };
        if self.misplaced_reported {
            return;
        }
        self.misplaced_reported = true;
        let where_ = if first.file == span.file {
            format!("line {}", first.line)
        } else {
            first.file_line()
        };
        self.diags.push(
            order,
            span.clone(),
            ErrorKind::DefinitionAfterAction,
            format!(
                "'{}' card after the first action card (at {where_})",
                kw.as_str()
            ),
            Some("all 'ellipsoid' and 'joint' cards must come before the first action card".into()),
        );
    }

    /// Opens a `repeat` block.
    fn open(&mut self, span: Span, order: u64, count: u64) {
        let depth = self.blocks.len() - 1;
        let keep = depth < MAX_REPEAT_DEPTH;
        if !keep && !self.too_deep_reported {
            self.too_deep_reported = true;
            self.diags.push(
                order,
                span.clone(),
                ErrorKind::RepeatTooDeep,
                format!("'repeat' blocks nested more than {MAX_REPEAT_DEPTH} deep"),
                None,
            );
        }
        self.blocks.push(Block {
            opener: Some((span, order)),
            count,
            body: Vec::new(),
            keep,
        });
    }

    /// An `end` card.
    fn end(&mut self, span: Span, order: u64, base: usize) {
        if self.blocks.len() > base {
            self.close(true);
            return;
        }
        let outer = self.blocks[1..]
            .last()
            .and_then(|b| b.opener.as_ref())
            .map(|(s, _)| format!("the open 'repeat' at {s} is in another file; close it there"));
        self.diags.push(
            order,
            span,
            ErrorKind::EndWithoutRepeat,
            "'end' without a matching 'repeat'".into(),
            outer,
        );
    }

    /// Closes the innermost block into the one around it (as a `repeat`
    /// card when `ended` and the block is kept).
    fn close(&mut self, ended: bool) {
        if self.blocks.len() < 2 {
            return;
        }
        let Some(block) = self.blocks.pop() else {
            return;
        };
        let Some(parent) = self.blocks.last_mut() else {
            return;
        };
        match block.opener {
            Some((span, _)) if ended && block.keep => parent.body.push(PendingCard {
                action: PendingAction::Repeat {
                    count: block.count,
                    body: block.body,
                },
                span,
            }),
            _ => parent.body.extend(block.body),
        }
    }

    /// An `include "PATH"` card whose path word is `tok` at `at`.
    fn include(&mut self, tok: &Token<'_>, at: Span, order: u64, dir: &Path) {
        if tok.kind != TokenKind::Quoted || tok.text.is_empty() {
            let found = if tok.kind == TokenKind::Quoted {
                "an empty string".to_string()
            } else {
                format!("'{}'", clip(tok.text))
            };
            self.diags.push(
                order,
                at,
                ErrorKind::ExpectedPath,
                format!("expected a quoted path after 'include', found {found}"),
                (tok.kind == TokenKind::Word)
                    .then(|| format!("write: include \"{}\"", clip(tok.text))),
            );
            return;
        }
        let path = dir.join(tok.text);
        let shown: Arc<str> = Arc::from(path.display().to_string());
        let id = self.loader.identity(&path);
        if let Some(pos) = self.chain.iter().position(|(k, _)| *k == id) {
            let mut names: Vec<String> = self.chain[pos..]
                .iter()
                .map(|(_, f)| f.to_string())
                .collect();
            names.push(shown.to_string());
            self.diags.push(
                order,
                at,
                ErrorKind::IncludeLoop,
                format!("include loop: {}", names.join(" -> ")),
                None,
            );
            return;
        }
        if self.chain.len() >= MAX_INCLUDE_DEPTH {
            self.diags.push(
                order,
                at,
                ErrorKind::IncludeTooDeep,
                format!("includes nested more than {MAX_INCLUDE_DEPTH} deep"),
                None,
            );
            return;
        }
        match self.loader.load(&path) {
            Ok(text) => {
                self.chain.push((id, Arc::clone(&shown)));
                self.source(&text, shown, &path);
                self.chain.pop();
            }
            Err(e) => {
                let dir_shown = if dir.as_os_str().is_empty() {
                    ".".to_string()
                } else {
                    dir.display().to_string()
                };
                let help = format!(
                    "an include path is relative to the including file's directory ('{dir_shown}')"
                );
                Self::load_error(&mut self.diags, order, &e, &shown, at, Some(help));
            }
        }
    }
}
