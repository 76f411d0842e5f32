//! G-code lines and words, as Grbl's `protocol.c` and `gcode.c` read them.
//!
//! A line ends at `\n` (a `\r` before it is dropped). Grbl's line buffer
//! keeps only what matters ([`compact`]): `(…)` comments and everything
//! after `;` are dropped, whitespace and control bytes too, letters are
//! upper-cased. The compact line is then a run of words ([`parse_words`]):
//! a letter and a number (an optional sign, digits and a decimal point; no
//! exponent). A non-letter where a word should start is Grbl's `error:1`, a
//! letter without a number (or a magnitude above [`MAX_VALUE`]) `error:2`.

use std::fmt;

/// The largest value magnitude accepted (no plotter coordinate or feed is
/// that large; keeps the models finite).
pub const MAX_VALUE: f64 = 1e9;

/// A word: letter and value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Word {
    /// The letter, upper-case.
    pub letter: u8,
    /// The value.
    pub value: f64,
}

impl Word {
    /// Whether this is `letter` with exactly `value` (`G4`, `M3`: `M30` and
    /// `G40` are not).
    pub fn is(&self, letter: u8, value: f64) -> bool {
        self.letter == letter && self.value == value
    }
}

/// Why a compact line is not a run of words.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WordError {
    /// A byte that is not a letter where a word should start (Grbl 1).
    ExpectedLetter(u8),
    /// The letter's number is missing, malformed or too large (Grbl 2).
    BadNumber(u8),
}

impl WordError {
    /// Grbl's error number for it.
    pub fn grbl_code(&self) -> u8 {
        match self {
            WordError::ExpectedLetter(_) => super::grbl::error::EXPECTED_COMMAND_LETTER,
            WordError::BadNumber(_) => super::grbl::error::BAD_NUMBER_FORMAT,
        }
    }
}

impl fmt::Display for WordError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            WordError::ExpectedLetter(c) => {
                write!(f, "expected a command letter, found '{}'", *c as char)
            }
            WordError::BadNumber(c) => write!(f, "bad number format after '{}'", *c as char),
        }
    }
}

/// The lines of `bytes`: (byte offset, line without `\r\n`), a last line
/// without a newline included, the empty remainder after a final newline
/// not.
pub fn lines(bytes: &[u8]) -> impl Iterator<Item = (usize, &[u8])> {
    let mut at = 0;
    bytes.split(|&b| b == b'\n').filter_map(move |raw| {
        let start = at;
        at += raw.len() + 1;
        if raw.is_empty() && start >= bytes.len() {
            return None;
        }
        Some((start, raw.strip_suffix(b"\r").unwrap_or(raw)))
    })
}

/// What Grbl's line buffer keeps of `raw` (see the module docs), appended
/// to `out`.
pub fn compact(raw: &[u8], out: &mut Vec<u8>) {
    let mut paren = false;
    for &c in raw {
        if paren {
            paren = c != b')';
        } else if c == b'(' {
            paren = true;
        } else if c == b';' {
            break;
        } else if c > b' ' {
            out.push(c.to_ascii_uppercase());
        }
    }
}

/// The text of the first comment on `raw` (`(…)`, or `;` to the end of
/// the line), trimmed; `None` when there is none or it is blank.
pub fn comment(raw: &[u8]) -> Option<String> {
    let start = raw.iter().position(|&c| c == b'(' || c == b';')?;
    let rest = &raw[start + 1..];
    let text = if raw[start] == b'(' {
        &rest[..rest.iter().position(|&c| c == b')').unwrap_or(rest.len())]
    } else {
        rest
    };
    let text = String::from_utf8_lossy(text).trim().to_string();
    (!text.is_empty()).then_some(text)
}

/// The words of a compact line, each with its number as written (sign
/// included).
pub fn scan(line: &[u8]) -> impl Iterator<Item = Result<(u8, &[u8]), WordError>> {
    let mut i = 0;
    let mut failed = false;
    std::iter::from_fn(move || {
        if failed || i >= line.len() {
            return None;
        }
        let letter = line[i];
        if !letter.is_ascii_uppercase() {
            failed = true;
            return Some(Err(WordError::ExpectedLetter(letter)));
        }
        i += 1;
        let s = i;
        if i < line.len() && (line[i] == b'-' || line[i] == b'+') {
            i += 1;
        }
        let digits = i;
        while i < line.len() && (line[i].is_ascii_digit() || line[i] == b'.') {
            i += 1;
        }
        if i == digits {
            failed = true;
            return Some(Err(WordError::BadNumber(letter)));
        }
        Some(Ok((letter, &line[s..i])))
    })
}

/// Split a compact line into `words` (cleared first). On an error `words`
/// holds the words before it.
pub fn parse_words(line: &[u8], words: &mut Vec<Word>) -> Result<(), WordError> {
    words.clear();
    for w in scan(line) {
        let (letter, text) = w?;
        let value = std::str::from_utf8(text)
            .ok()
            .and_then(|t| t.parse::<f64>().ok());
        match value {
            Some(v) if v.abs() <= MAX_VALUE => words.push(Word { letter, value: v }),
            _ => return Err(WordError::BadNumber(letter)),
        }
    }
    Ok(())
}

/// The words of a raw line, as far as they parse (comments dropped, case
/// ignored).
pub fn words(raw: &[u8]) -> Vec<Word> {
    let mut line = Vec::with_capacity(raw.len());
    compact(raw, &mut line);
    let mut words = Vec::new();
    let _ = parse_words(&line, &mut words);
    words
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parsed(raw: &[u8]) -> (Vec<(char, f64)>, Option<String>) {
        let mut line = Vec::new();
        compact(raw, &mut line);
        let mut w = Vec::new();
        let r = parse_words(&line, &mut w);
        (
            w.iter().map(|w| (w.letter as char, w.value)).collect(),
            r.err().map(|e| format!("{}: {e}", e.grbl_code())),
        )
    }

    #[test]
    fn a_comment_is_read_in_either_form() {
        assert_eq!(
            comment(b"M0 ; put in the #c82828 pen\n").as_deref(),
            Some("put in the #c82828 pen")
        );
        assert_eq!(
            comment(b"M0 (change the paper) G4 P1").as_deref(),
            Some("change the paper")
        );
        assert_eq!(comment(b"M0 (unclosed").as_deref(), Some("unclosed"));
        assert_eq!(comment(b"M0"), None);
        assert_eq!(comment(b"M0 ;   \r\n"), None);
    }

    #[test]
    fn words_signs_decimals_comments() {
        assert_eq!(
            parsed(b"g1 x-1.5 Y+2 (comment X9) f1500 ; rest Z3"),
            (
                vec![('G', 1.0), ('X', -1.5), ('Y', 2.0), ('F', 1500.0)],
                None
            )
        );
        // Spaces inside a number vanish as in Grbl's buffer.
        assert_eq!(parsed(b"G0 X1 0"), (vec![('G', 0.0), ('X', 10.0)], None));
        // No exponent: E is a letter of its own.
        assert_eq!(parsed(b"X1E5"), (vec![('X', 1.0), ('E', 5.0)], None));
    }

    #[test]
    fn errors_keep_the_words_before() {
        assert_eq!(
            parsed(b"G1 X1 *5"),
            (
                vec![('G', 1.0), ('X', 1.0)],
                Some("1: expected a command letter, found '*'".into())
            )
        );
        assert_eq!(
            parsed(b"G1 X"),
            (
                vec![('G', 1.0)],
                Some("2: bad number format after 'X'".into())
            )
        );
        assert_eq!(
            parsed(b"X-."),
            (vec![], Some("2: bad number format after 'X'".into()))
        );
        assert_eq!(
            parsed(b"X2000000000"),
            (vec![], Some("2: bad number format after 'X'".into()))
        );
    }

    #[test]
    fn whole_words_only() {
        let w = words(b"M30");
        assert!(!w[0].is(b'M', 3.0) && w[0].is(b'M', 30.0));
        assert!(!words(b"G40")[0].is(b'G', 4.0));
        assert!(words(b"g4 p0")[0].is(b'G', 4.0));
    }

    #[test]
    fn lines_with_offsets() {
        let v: Vec<(usize, &[u8])> = lines(b"G0\r\n\nG1").collect();
        assert_eq!(v, [(0, &b"G0"[..]), (4, &b""[..]), (5, &b"G1"[..])]);
        assert_eq!(lines(b"G0\n").count(), 1);
        assert_eq!(lines(b"").count(), 0);
    }
}
