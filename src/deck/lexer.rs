//! Splitting one card (line) into words.
//!
//! Words are separated by white space (spaces, tabs, a stray carriage return)
//! or commas; `#` starts a comment to the end of the line; `"…"` is a quoted
//! string (for `include`), which may hold spaces, commas and `#`.

/// What a token is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum TokenKind {
    /// A bare word: a keyword, a name, a number or an axis.
    Word,
    /// A `"…"` string; the text is what stands between the quotes.
    Quoted,
}

/// One word of a card.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Token<'a> {
    /// Bare word or quoted string.
    pub(crate) kind: TokenKind,
    /// The word (without quotes).
    pub(crate) text: &'a str,
    /// 1-based column of its first character (the opening quote for a string).
    pub(crate) col: u32,
}

/// The words of one line, and the column of an unterminated string if any
/// (the words before it are kept).
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct Line<'a> {
    /// The words, in order.
    pub(crate) tokens: Vec<Token<'a>>,
    /// Column of a `"` with no closing `"`.
    pub(crate) unterminated: Option<u32>,
}

fn is_separator(c: char) -> bool {
    c.is_whitespace() || c == ','
}

/// Splits `line` into tokens. Linear in the line's length; never fails.
pub(crate) fn lex(line: &str) -> Line<'_> {
    let mut tokens = Vec::new();
    let mut chars = line.char_indices().peekable();
    let mut col: u32 = 0;
    while let Some((start, c)) = chars.next() {
        col = col.saturating_add(1);
        if is_separator(c) {
            continue;
        }
        if c == '#' {
            break;
        }
        let token_col = col;
        if c == '"' {
            let body = start + 1;
            let mut end = None;
            for (i, d) in chars.by_ref() {
                col = col.saturating_add(1);
                if d == '"' {
                    end = Some(i);
                    break;
                }
            }
            match end {
                Some(end) => tokens.push(Token {
                    kind: TokenKind::Quoted,
                    text: &line[body..end],
                    col: token_col,
                }),
                None => {
                    return Line {
                        tokens,
                        unterminated: Some(token_col),
                    };
                }
            }
            continue;
        }
        let mut end = line.len();
        while let Some(&(i, d)) = chars.peek() {
            if is_separator(d) || d == '#' || d == '"' {
                end = i;
                break;
            }
            chars.next();
            col = col.saturating_add(1);
        }
        tokens.push(Token {
            kind: TokenKind::Word,
            text: &line[start..end],
            col: token_col,
        });
    }
    Line {
        tokens,
        unterminated: None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn words(line: &str) -> Vec<(&str, u32)> {
        lex(line).tokens.iter().map(|t| (t.text, t.col)).collect()
    }

    #[test]
    fn spaces_tabs_commas_and_comments() {
        assert_eq!(
            words("  shift\t1,2 , 3 # up"),
            [("shift", 3), ("1", 9), ("2", 11), ("3", 15)]
        );
        assert_eq!(words("draw#no space"), [("draw", 1)]);
        assert_eq!(words("# only a comment"), []);
        assert_eq!(words(""), []);
        assert_eq!(words("draw\r"), [("draw", 1)]);
    }

    #[test]
    fn columns_count_characters_not_bytes() {
        assert_eq!(
            words("ellipsoid épaule 1"),
            [("ellipsoid", 1), ("épaule", 11), ("1", 18)]
        );
    }

    #[test]
    fn quoted_strings_keep_spaces_commas_and_hashes() {
        let line = lex(r#"include "my figs/a,b#c.deck" # comment"#);
        assert_eq!(line.unterminated, None);
        assert_eq!(line.tokens.len(), 2);
        assert_eq!(line.tokens[1].kind, TokenKind::Quoted);
        assert_eq!(line.tokens[1].text, "my figs/a,b#c.deck");
        assert_eq!(line.tokens[1].col, 9);
    }

    #[test]
    fn unterminated_string() {
        let line = lex(r#"include "fig.deck"#);
        assert_eq!(line.unterminated, Some(9));
        assert_eq!(line.tokens.len(), 1);
    }
}
