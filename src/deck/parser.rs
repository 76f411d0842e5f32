//! Reading cards top to bottom: definitions, action cards, `repeat`,
//! `sequence` and `animate` blocks, `set` and `include`, every error
//! reported where it stands.

use std::collections::HashMap;
use std::io;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use super::cards::{action, ellipsoid, frame_count, joint, repeat_count};
use super::error::{DeckError, Diagnostics, ErrorKind};
use super::keyword::{KEYWORDS, Keyword};
use super::lexer::{Token, TokenKind, lex};
use super::loader::{NotUtf8, SourceLoader};
use super::paced::{PacedBlock, paced};
use super::resolve::{
    Pending, PendingAction, PendingCard, PendingEllipsoid, PendingJoint, PendingPaced,
    PendingSequence, resolve,
};
use super::vars::Vars;
use super::words::{CardReader, clip, is_name};
use super::{Deck, Span};
use crate::suggest::{is_close, nearest};

/// `repeat` blocks may nest this deep.
pub const MAX_REPEAT_DEPTH: usize = 64;
/// `include`s may nest this deep.
pub const MAX_INCLUDE_DEPTH: usize = 64;

/// What kind of block is open.
#[derive(Debug, Clone)]
enum BlockKind {
    /// The file level.
    Top,
    /// `repeat N`.
    Repeat(u64),
    /// `sequence NAME M` (`None`: the name could not be read).
    Sequence(Option<String>, u64),
    /// `animate N`.
    Animate(u64),
}

/// An open block: the file level, a `repeat`, a `sequence` or an `animate`.
struct Block {
    /// The opening card and its reading order (`None`: the top level).
    opener: Option<(Span, u64)>,
    kind: BlockKind,
    /// The action cards (file level and `repeat`).
    body: Vec<PendingCard>,
    /// The paced cards (`sequence` and `animate`).
    paced: Vec<PendingPaced>,
    /// False for a block nested too deep, or opened where it cannot stand:
    /// on `end` its action cards join the enclosing block (still checked)
    /// and its paced cards are dropped, so the tree never gets deeper.
    keep: bool,
}

impl Block {
    /// The keyword that opened it.
    fn keyword(&self) -> &'static str {
        match self.kind {
            BlockKind::Top => "",
            BlockKind::Repeat(_) => "repeat",
            BlockKind::Sequence(..) => "sequence",
            BlockKind::Animate(_) => "animate",
        }
    }
}

/// A `call` of a name that no sequence closed before it defines; reported
/// once the whole deck is read (it may be defined later).
struct UnresolvedCall {
    name: String,
    span: Span,
    order: u64,
    /// How many sequences were defined when the call was read.
    known: usize,
    /// The sequence the call stands in, if any.
    inside: Option<String>,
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
    /// The variables set so far.
    vars: Vars,
    /// The sequences closed so far: index into `pending.sequences`.
    sequences: HashMap<String, usize>,
    /// Every `sequence` card read so far, by name: where it stands and
    /// its reading order.
    sequence_cards: HashMap<String, (Span, u64)>,
    /// Calls of sequences not (yet) defined.
    unresolved: Vec<UnresolvedCall>,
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
                kind: BlockKind::Top,
                body: Vec::new(),
                paced: Vec::new(),
                keep: true,
            }],
            first_action: None,
            misplaced_reported: false,
            too_deep_reported: false,
            chain: Vec::new(),
            order: 0,
            vars: Vars::default(),
            sequences: HashMap::new(),
            sequence_cards: HashMap::new(),
            unresolved: Vec::new(),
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
        self.report_unresolved_calls();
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
            let opener = self
                .blocks
                .last()
                .and_then(|b| Some((b.opener.clone()?, b.keyword())));
            if let Some(((span, order), kw)) = opener.filter(|_| !self.diags.is_full()) {
                let kind = if kw == "repeat" {
                    ErrorKind::UnclosedRepeat
                } else {
                    ErrorKind::UnclosedBlock
                };
                self.diags.push(
                    order,
                    span,
                    kind,
                    format!("'{kw}' is never closed: expected a matching 'end'"),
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
        } else if !matches!(kw, Keyword::End | Keyword::Include | Keyword::Set)
            && self.first_action.is_none()
        {
            self.first_action = Some(span.clone());
        }
        if self.misplaced(kw, &span, order) {
            return;
        }
        if kw.is_paced() {
            let block = self.paced_block();
            let mut r = CardReader::new(&mut self.diags, &self.vars, (file, line_no), order, kw);
            let card = match &block {
                Some(b) => paced(
                    &mut r,
                    b,
                    kw,
                    args,
                    span,
                    (&self.sequences, &self.pending.sequences),
                ),
                None => None,
            };
            let failed = r.failed;
            let mut refs = std::mem::take(&mut r.refs);
            match card {
                Some(Ok(card)) if !failed => {
                    if let Some(b) = self.blocks.last_mut() {
                        b.paced.push(card);
                    }
                }
                Some(Err((name, name_span))) => {
                    let inside = self.open_sequence_name();
                    self.unresolved.push(UnresolvedCall {
                        name,
                        span: name_span,
                        order,
                        known: self.pending.sequences.len(),
                        inside,
                    });
                    self.pending.loose.append(&mut refs);
                }
                _ => self.pending.loose.append(&mut refs),
            }
            return;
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
        let mut r = CardReader::new(&mut self.diags, &self.vars, (file, line_no), order, kw);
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
                self.open(span, order, BlockKind::Repeat(count.unwrap_or(0)), true);
                return;
            }
            Keyword::Animate => {
                let frames = frame_count(&mut r, &args[0]);
                let ok = frames.is_some();
                let kind = BlockKind::Animate(frames.unwrap_or(u64::MAX));
                self.open(span, order, kind, ok);
                return;
            }
            Keyword::Sequence => {
                let name = r.name(&args[0]);
                let frames = frame_count(&mut r, &args[1]);
                let name_span = r.span(args[0].col);
                let ok = name.is_some() && frames.is_some();
                let fresh = name
                    .as_ref()
                    .is_some_and(|n| self.new_sequence_name(n, name_span, order));
                let kind = BlockKind::Sequence(name, frames.unwrap_or(u64::MAX));
                self.open(span, order, kind, ok && fresh);
                return;
            }
            Keyword::Set => {
                let name = r.name(&args[0]);
                let value = r.number(&args[1], "NUMBER");
                if let (Some(name), Some(value)) = (name, value) {
                    self.vars.set(&name, value);
                }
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
            Keyword::Repeat => self.open(span, order, BlockKind::Repeat(0), true),
            Keyword::Animate => self.open(span, order, BlockKind::Animate(u64::MAX), false),
            Keyword::Sequence => {
                self.open(span, order, BlockKind::Sequence(None, u64::MAX), false);
            }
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
            Some("repeat") => self.open(span, order, BlockKind::Repeat(0), true),
            Some("animate") => self.open(span, order, BlockKind::Animate(u64::MAX), false),
            Some("sequence") => {
                self.open(span, order, BlockKind::Sequence(None, u64::MAX), false);
            }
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

    /// Opens a block (`keep`: false for one whose cards are to be dropped).
    fn open(&mut self, span: Span, order: u64, kind: BlockKind, keep: bool) {
        let depth = self.blocks.len() - 1;
        let shallow = depth < MAX_REPEAT_DEPTH;
        if !shallow && !self.too_deep_reported {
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
            kind,
            body: Vec::new(),
            paced: Vec::new(),
            keep: keep && shallow,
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

    /// Closes the innermost block into the one around it (as a `repeat` or
    /// `animate` card, or a defined sequence, when `ended` and the block is
    /// kept).
    fn close(&mut self, ended: bool) {
        if self.blocks.len() < 2 {
            return;
        }
        let Some(block) = self.blocks.pop() else {
            return;
        };
        let kept = ended && block.keep;
        if let (true, BlockKind::Sequence(Some(name), frames)) = (kept, &block.kind) {
            self.sequences
                .insert(name.clone(), self.pending.sequences.len());
            self.pending.sequences.push(PendingSequence {
                name: name.clone(),
                frames: *frames,
                cards: block.paced,
            });
            return;
        }
        let Some(parent) = self.blocks.last_mut() else {
            return;
        };
        let action = match block.kind {
            BlockKind::Repeat(count) => PendingAction::Repeat {
                count,
                body: block.body,
            },
            BlockKind::Animate(frames) => PendingAction::Animate {
                frames,
                body: block.paced,
            },
            BlockKind::Top | BlockKind::Sequence(..) => {
                parent.body.extend(block.body);
                return;
            }
        };
        match block.opener {
            Some((span, _)) if kept => parent.body.push(PendingCard { action, span }),
            _ => {
                if let PendingAction::Repeat { body, .. } = action {
                    parent.body.extend(body);
                }
            }
        }
    }

    /// The innermost open block if it holds paced cards: its frames and
    /// how to name it in a message.
    fn paced_block(&self) -> Option<PacedBlock> {
        match &self.blocks.last()?.kind {
            BlockKind::Animate(n) => Some(PacedBlock {
                frames: *n,
                name: "the 'animate' block".into(),
            }),
            BlockKind::Sequence(name, m) => Some(PacedBlock {
                frames: *m,
                name: match name {
                    Some(n) => format!("sequence '{n}'"),
                    None => "the sequence".into(),
                },
            }),
            BlockKind::Top | BlockKind::Repeat(_) => None,
        }
    }

    /// The name of the innermost open `sequence` block, if it is one.
    fn open_sequence_name(&self) -> Option<String> {
        match &self.blocks.last()?.kind {
            BlockKind::Sequence(name, _) => name.clone(),
            _ => None,
        }
    }

    /// Records a `sequence` card's name; false (and an error) if a
    /// sequence of that name is already defined.
    fn new_sequence_name(&mut self, name: &str, span: Span, order: u64) -> bool {
        if let Some((first, _)) = self.sequence_cards.get(name) {
            let where_ = if first.file == span.file {
                format!("line {}", first.line)
            } else {
                first.file_line()
            };
            self.diags.push(
                order,
                span,
                ErrorKind::DuplicateName,
                format!("duplicate sequence name '{name}': already defined at {where_}"),
                Some("give each sequence its own name".into()),
            );
            return false;
        }
        self.sequence_cards.insert(name.to_string(), (span, order));
        true
    }

    /// Reports a card that cannot stand where it is (true if it did): a
    /// paced card outside a paced block; `draw`, an unpaced action, `set`,
    /// `sequence`, `animate` or `repeat` inside one. A misplaced block
    /// opener still opens a block (dropped at its `end`), so that its `end`
    /// is not reported too.
    fn misplaced(&mut self, kw: Keyword, span: &Span, order: u64) -> bool {
        let inside = self.paced_block();
        let word = kw.as_str();
        let (kind, message, help) = match (&inside, kw) {
            (None, _) if kw.is_paced() => (
                ErrorKind::MisplacedCard,
                format!("'{word}' outside an 'animate' or 'sequence' block"),
                Some(format!(
                    "a paced card stands between `animate N` (or `sequence NAME M`) and its `end`: write: {word} {}",
                    kw.arity().1
                )),
            ),
            (None, _) => return false,
            (Some(b), Keyword::Draw) => (
                ErrorKind::DrawInAnimate,
                format!("'draw' inside {}", b.name),
                Some("an 'animate' block draws each of its frames itself: remove the `draw`".into()),
            ),
            (Some(b), Keyword::Set | Keyword::Sequence | Keyword::Animate | Keyword::Repeat) => (
                ErrorKind::MisplacedCard,
                format!("'{word}' inside {}", b.name),
                Some(match kw {
                    Keyword::Repeat => {
                        "spread an action over frames with a pace instead: `linear 1 12 bend knee thigh 30 x`".to_string()
                    }
                    _ => "`set` and `sequence` stand outside 'animate' blocks, and blocks do not nest in them".to_string(),
                }),
            ),
            (Some(b), _) if kw.can_be_paced() => (
                ErrorKind::ExpectedPace,
                format!(
                    "expected a pace before '{word}' in {}: linear, accelerate, decelerate, smooth, every or at",
                    b.name
                ),
                Some(format!("write: linear A B {word} {}", kw.arity().1)),
            ),
            (Some(_), _) => return false,
        };
        self.diags.push(order, span.clone(), kind, message, help);
        match kw {
            Keyword::Repeat | Keyword::Animate | Keyword::Sequence => {
                let kind = match kw {
                    // Its cards are still read as the enclosing block's.
                    Keyword::Repeat => self
                        .blocks
                        .last()
                        .map_or(BlockKind::Repeat(0), |b| b.kind.clone()),
                    Keyword::Animate => BlockKind::Animate(u64::MAX),
                    _ => BlockKind::Sequence(None, u64::MAX),
                };
                self.open(span.clone(), order, kind, false);
            }
            _ => {}
        }
        true
    }

    /// Reports every call of a sequence that no sequence before it defines.
    fn report_unresolved_calls(&mut self) {
        for call in std::mem::take(&mut self.unresolved) {
            let name = clip(&call.name);
            let (message, help) = if call.inside.as_deref() == Some(call.name.as_str()) {
                (
                    format!("sequence '{name}' calls itself"),
                    "a sequence may call only the sequences defined before it".to_string(),
                )
            } else if let Some((at, defined)) = self.sequence_cards.get(&call.name) {
                if *defined < call.order {
                    // Defined before, but its block had errors of its own,
                    // already reported.
                    continue;
                }
                let where_ = if at.file == call.span.file {
                    format!("line {}", at.line)
                } else {
                    at.file_line()
                };
                (
                    format!("sequence '{name}' is defined later, at {where_}"),
                    format!(
                        "a call may use only a sequence defined before it: move `sequence {name}` … `end` above this card"
                    ),
                )
            } else {
                let known: Vec<&str> = self.pending.sequences
                    [..call.known.min(self.pending.sequences.len())]
                    .iter()
                    .map(|s| s.name.as_str())
                    .collect();
                match nearest(&call.name, known.iter().copied()) {
                    Some((near, _)) => (
                        format!("unknown sequence '{name}'"),
                        format!("did you mean `{near}`?"),
                    ),
                    None => (
                        format!(
                            "unknown sequence '{name}': no sequences are defined before this card"
                        ),
                        format!("define it first: `sequence {name} M`, its paced cards, `end`"),
                    ),
                }
            };
            self.diags.push(
                call.order,
                call.span,
                ErrorKind::UnknownSequence,
                message,
                Some(help),
            );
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
