//! Reading one argument word of a card: numbers, names, ellipsoid/joint
//! references and axes, each error located at its word.

use std::sync::Arc;

use glam::DVec3;

use super::error::{Diagnostics, ErrorKind};
use super::keyword::Keyword;
use super::lexer::{Token, TokenKind};
use super::resolve::What;
use super::vars::Vars;
use super::{Axis, Span};

/// How a card refers to an ellipsoid or a joint.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum RefWord {
    /// By name.
    Name(String),
    /// By 1-based number, as written (checked when all cards are known).
    Number(f64, String),
}

/// A reference with where it stands.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Ref {
    /// Name or number.
    pub(crate) word: RefWord,
    /// The word's span.
    pub(crate) span: Span,
    /// Reading order of its card.
    pub(crate) order: u64,
}

/// A number could not be read.
enum NumberError {
    Malformed,
    NonFinite,
}

/// Whether `c` starts a number (a word starting with a digit, sign or `.`).
pub(crate) fn starts_number(c: char) -> bool {
    c.is_ascii_digit() || matches!(c, '+' | '-' | '.')
}

/// The name of a variable word, `$NAME` or `-$NAME`, and whether it is negated.
pub(crate) fn variable_word(text: &str) -> Option<(&str, bool)> {
    match text.strip_prefix('$') {
        Some(name) => Some((name, false)),
        None => text.strip_prefix("-$").map(|name| (name, true)),
    }
}

/// Whether `text` is spelled as infinity or NaN (with or without a sign).
fn spells_non_finite(text: &str) -> bool {
    let unsigned = text.strip_prefix(['+', '-']).unwrap_or(text);
    ["inf", "infinity", "nan"]
        .iter()
        .any(|s| s.eq_ignore_ascii_case(unsigned))
}

/// Reads a decimal number: optional sign, digits with optional fraction (or
/// a fraction alone), optional exponent. Finite only.
fn parse_number(text: &str) -> Result<f64, NumberError> {
    if spells_non_finite(text) {
        return Err(NumberError::NonFinite);
    }
    let b = text.as_bytes();
    let mut i = usize::from(matches!(b.first(), Some(b'+' | b'-')));
    let digits = |i: &mut usize| {
        let start = *i;
        while b.get(*i).is_some_and(u8::is_ascii_digit) {
            *i += 1;
        }
        *i - start
    };
    let mut mantissa = digits(&mut i);
    if b.get(i) == Some(&b'.') {
        i += 1;
        mantissa += digits(&mut i);
    }
    if mantissa == 0 {
        return Err(NumberError::Malformed);
    }
    if matches!(b.get(i), Some(b'e' | b'E')) {
        i += 1;
        if matches!(b.get(i), Some(b'+' | b'-')) {
            i += 1;
        }
        if digits(&mut i) == 0 {
            return Err(NumberError::Malformed);
        }
    }
    if i != b.len() {
        return Err(NumberError::Malformed);
    }
    match text.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        Ok(_) => Err(NumberError::NonFinite),
        Err(_) => Err(NumberError::Malformed),
    }
}

/// At most this many characters of a word are quoted in a message.
const CLIP_CHARS: usize = 40;

/// `text`, shortened for a message if it is very long.
pub(crate) fn clip(text: &str) -> String {
    match text.char_indices().nth(CLIP_CHARS) {
        Some((i, _)) => format!("{}...", &text[..i]),
        None => text.to_string(),
    }
}

/// Whether `text` is a valid name: a letter, then letters, digits, `_-.`.
pub(crate) fn is_name(text: &str) -> bool {
    let mut chars = text.chars();
    chars.next().is_some_and(char::is_alphabetic)
        && chars.all(|c| c.is_alphanumeric() || matches!(c, '_' | '-' | '.'))
}

const NAME_RULE: &str = "names start with a letter and hold letters, digits, '_', '-' and '.'";

/// Reads the arguments of one card (`file:line`, reading order `order`),
/// reporting each bad word.
pub(crate) struct CardReader<'a> {
    pub(crate) diags: &'a mut Diagnostics,
    pub(crate) file: &'a Arc<str>,
    pub(crate) line: u32,
    pub(crate) order: u64,
    pub(crate) keyword: Keyword,
    /// Set when any argument could not be read.
    pub(crate) failed: bool,
    /// Every reference read so far (checked even if the card failed).
    pub(crate) refs: Vec<(What, Ref)>,
    /// The variables set before this card.
    pub(crate) vars: &'a Vars,
}

impl<'a> CardReader<'a> {
    /// A reader for the card of `keyword` at `file:line` (reading order
    /// `order`), nothing read yet.
    pub(crate) fn new(
        diags: &'a mut Diagnostics,
        vars: &'a Vars,
        (file, line): (&'a Arc<str>, u32),
        order: u64,
        keyword: Keyword,
    ) -> Self {
        CardReader {
            diags,
            file,
            line,
            order,
            keyword,
            failed: false,
            refs: Vec::new(),
            vars,
        }
    }

    /// The span of the word at `col`.
    pub(crate) fn span(&self, col: u32) -> Span {
        Span {
            file: Arc::clone(self.file),
            line: self.line,
            col,
        }
    }

    /// Records an error at `tok` and marks the card as failed.
    pub(crate) fn error(&mut self, tok: &Token<'_>, kind: ErrorKind, message: String) {
        self.error_help(tok, kind, message, None);
    }

    /// Records an error with help at `tok` and marks the card as failed.
    pub(crate) fn error_help(
        &mut self,
        tok: &Token<'_>,
        kind: ErrorKind,
        message: String,
        help: Option<String>,
    ) {
        self.failed = true;
        let span = self.span(tok.col);
        self.diags.push(self.order, span, kind, message, help);
    }

    /// A number for the argument called `what`: written out, or a
    /// variable (`$NAME`, `-$NAME`).
    pub(crate) fn number(&mut self, tok: &Token<'_>, what: &str) -> Option<f64> {
        let kw = self.keyword.as_str();
        let text = &clip(tok.text);
        if tok.kind == TokenKind::Word
            && let Some((name, negated)) = variable_word(tok.text)
        {
            return self.variable(tok, what, name, negated);
        }
        if tok.kind == TokenKind::Quoted {
            self.error(
                tok,
                ErrorKind::ExpectedNumber,
                format!("expected a number for {what} in '{kw}', found a quoted string"),
            );
            return None;
        }
        let looks_numeric = tok.text.starts_with(starts_number) || spells_non_finite(tok.text);
        if !looks_numeric {
            self.error_help(
                tok,
                ErrorKind::ExpectedNumber,
                format!("expected a number for {what} in '{kw}', found '{text}'"),
                number_hint(tok.text),
            );
            return None;
        }
        match parse_number(tok.text) {
            Ok(v) => Some(v),
            Err(NumberError::Malformed) => {
                self.error_help(
                    tok,
                    ErrorKind::MalformedNumber,
                    format!("malformed number '{text}' for {what} in '{kw}'"),
                    number_hint(tok.text),
                );
                None
            }
            Err(NumberError::NonFinite) => {
                self.error(
                    tok,
                    ErrorKind::NonFiniteNumber,
                    format!("number '{text}' for {what} in '{kw}' is not finite"),
                );
                None
            }
        }
    }

    /// The value of the variable `name` (negated for `-$NAME`) for the
    /// argument `what`.
    fn variable(&mut self, tok: &Token<'_>, what: &str, name: &str, negated: bool) -> Option<f64> {
        let kw = self.keyword.as_str();
        if !is_name(name) {
            self.error(
                tok,
                ErrorKind::InvalidName,
                format!(
                    "'{}' for {what} in '{kw}' is not a variable: expected `$NAME` ({NAME_RULE})",
                    clip(tok.text)
                ),
            );
            return None;
        }
        if let Some(v) = self.vars.get(name) {
            return Some(if negated { -v } else { v });
        }
        let help = match self.vars.nearest(name) {
            Some(near) => format!("did you mean `${near}`?"),
            None => format!(
                "write `set {} NUMBER` on a card before this one",
                clip(name)
            ),
        };
        self.error_help(
            tok,
            ErrorKind::UnknownVariable,
            format!(
                "variable '${}' for {what} in '{kw}' is used before its `set` card",
                clip(name)
            ),
            Some(help),
        );
        None
    }

    /// Three numbers called `names`.
    pub(crate) fn vec3(&mut self, toks: &[Token<'_>], names: [&str; 3]) -> Option<DVec3> {
        let mut v = [0.0; 3];
        let mut ok = toks.len() == 3;
        for ((tok, name), slot) in toks.iter().zip(names).zip(&mut v) {
            match self.number(tok, name) {
                Some(x) => *slot = x,
                None => ok = false,
            }
        }
        ok.then(|| DVec3::from_array(v))
    }

    /// A new name (the NAME of an `ellipsoid` or `joint` card).
    pub(crate) fn name(&mut self, tok: &Token<'_>) -> Option<String> {
        let kw = self.keyword.as_str();
        if tok.kind == TokenKind::Word && is_name(tok.text) {
            return Some(tok.text.to_string());
        }
        let text = &clip(tok.text);
        let found = match tok.kind {
            TokenKind::Quoted => "a quoted string".to_string(),
            TokenKind::Word if parse_number(tok.text).is_ok() => format!("the number '{text}'"),
            TokenKind::Word if tok.text.starts_with(starts_number) => format!("'{text}'"),
            TokenKind::Word => {
                self.error(
                    tok,
                    ErrorKind::InvalidName,
                    format!("'{text}' is not a valid name for '{kw}': {NAME_RULE}"),
                );
                return None;
            }
        };
        self.error(
            tok,
            ErrorKind::ExpectedName,
            format!("expected a name after '{kw}', found {found} ({NAME_RULE})"),
        );
        None
    }

    /// A reference to an ellipsoid or joint (`what`) for the argument
    /// called `label`, by name or number.
    pub(crate) fn reference(&mut self, tok: &Token<'_>, label: &str, what: What) -> Option<Ref> {
        let kw = self.keyword.as_str();
        let what_word = what.word();
        let text = tok.text;
        let word = if tok.kind == TokenKind::Quoted {
            self.error(
                tok,
                ErrorKind::InvalidName,
                format!(
                    "expected {} {what_word} name or number for {label} in '{kw}', found a quoted string",
                    what.article()
                ),
            );
            return None;
        } else if text.starts_with(starts_number) || text.starts_with('$') {
            RefWord::Number(self.number(tok, label)?, text.to_string())
        } else if is_name(text) {
            RefWord::Name(text.to_string())
        } else {
            self.error(
                tok,
                ErrorKind::InvalidName,
                format!(
                    "expected {} {what_word} name or number for {label} in '{kw}', found '{}' ({NAME_RULE})",
                    what.article(),
                    clip(text)
                ),
            );
            return None;
        };
        let r = Ref {
            word,
            span: self.span(tok.col),
            order: self.order,
        };
        self.refs.push((what, r.clone()));
        Some(r)
    }

    /// An axis: `x`, `y`, `z` (any case) or `1`, `2`, `3`.
    pub(crate) fn axis(&mut self, tok: &Token<'_>) -> Option<Axis> {
        let axis = match tok.text {
            _ if tok.kind == TokenKind::Quoted => None,
            "x" | "X" | "1" => Some(Axis::X),
            "y" | "Y" | "2" => Some(Axis::Y),
            "z" | "Z" | "3" => Some(Axis::Z),
            _ => None,
        };
        if axis.is_none() {
            let kw = self.keyword.as_str();
            let found = if tok.kind == TokenKind::Quoted {
                "a quoted string".to_string()
            } else {
                format!("'{}'", clip(tok.text))
            };
            self.error(
                tok,
                ErrorKind::BadAxis,
                format!("expected an axis (x, y, z or 1, 2, 3) for AXIS in '{kw}', found {found}"),
            );
        }
        axis
    }
}

/// What to type instead, for the slips a number most often has: a unit
/// (`10°`, `10deg`, `5mm`) or a typographic minus (`−100`, as word
/// processors write it).
fn number_hint(text: &str) -> Option<String> {
    let digits: String = text
        .chars()
        .filter(|c| c.is_ascii_digit() || *c == '.')
        .collect();
    let plain = if digits.is_empty() {
        "10".to_string()
    } else {
        digits
    };
    if let Some(c) = text.chars().next().filter(|c| {
        matches!(
            c,
            '\u{2212}' | '\u{2010}' | '\u{2011}' | '\u{2012}' | '\u{2013}' | '\u{2014}'
        )
    }) {
        return Some(format!(
            "that is not the ASCII minus: type `-{plain}` (the first character is U+{:04X}, as word processors write a minus)",
            u32::from(c)
        ));
    }
    if text.contains('°') || text.to_ascii_lowercase().ends_with("deg") {
        return Some(format!(
            "angles are plain numbers of degrees: write `{plain}`, without a unit"
        ));
    }
    if text.ends_with("mm") || text.ends_with("cm") || text.ends_with("in") {
        return Some(format!(
            "lengths are plain numbers in the figure's units: write `{plain}`"
        ));
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    fn num(text: &str) -> Option<f64> {
        parse_number(text).ok()
    }

    #[test]
    fn numbers_of_the_deck_page() {
        assert_eq!(num("-12"), Some(-12.0));
        assert_eq!(num("3.5"), Some(3.5));
        assert_eq!(num("1e-3"), Some(0.001));
        assert_eq!(num("+2."), Some(2.0));
        assert_eq!(num(".25"), Some(0.25));
        assert_eq!(num("-.5E+1"), Some(-5.0));
        for bad in ["1.2.3", "--1", "1e", "+", ".", "0x10", "1_000", "3o", "1e+"] {
            assert!(
                matches!(parse_number(bad), Err(NumberError::Malformed)),
                "{bad} should be malformed"
            );
        }
        for inf in ["inf", "-inf", "+Infinity", "NaN", "-nan", "1e999", "-1e400"] {
            assert!(
                matches!(parse_number(inf), Err(NumberError::NonFinite)),
                "{inf} should be non-finite"
            );
        }
    }

    #[test]
    fn names() {
        assert!(is_name("thigh"));
        assert!(is_name("l.thigh-2_b"));
        assert!(is_name("épaule"));
        assert!(!is_name("2nd"));
        assert!(!is_name("_x"));
        assert!(!is_name("a$b"));
        assert!(!is_name(""));
    }
}
