//! What a file's bytes look like: the language a device must speak to take
//! them. Used before anything is sent (or simulated), so that a G-code file
//! never fills an HP-GL plotter's buffer with bytes it cannot parse.

use crate::device::Protocol;

/// How much of a file is looked at.
const SNIFF_BYTES: usize = 8192;

/// HP-GL/1 mnemonics common enough to tell HP-GL by.
const HPGL_MNEMONICS: [&[u8; 2]; 24] = [
    b"IN", b"DF", b"SP", b"PU", b"PD", b"PA", b"PR", b"PG", b"VS", b"IP", b"SC", b"LB", b"OA",
    b"OE", b"OS", b"CI", b"AA", b"AR", b"EA", b"ER", b"FT", b"LT", b"RO", b"DT",
];

/// What the bytes look like.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Looks {
    /// HP-GL instructions (or `ESC .` device control).
    Like(Protocol),
    /// Neither: no line of G-code and no HP-GL instruction.
    Unknown,
}

/// The evidence: the language and the first place that shows it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Sniffed {
    /// What the bytes look like.
    pub looks: Looks,
    /// A short quote of the first line or instruction that shows it.
    pub example: String,
    /// Its 1-based line.
    pub line: usize,
}

impl std::fmt::Display for Looks {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Looks::Like(Protocol::Hpgl) => "HP-GL",
            Looks::Like(Protocol::Gcode) => "G-code",
            Looks::Unknown => "neither HP-GL nor G-code",
        })
    }
}

/// Bytes in another language than the device's.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error(
    "this looks like {}, but the device speaks {} (line {}: `{}`)",
    .found.looks,
    Looks::Like(*.wanted),
    .found.line,
    .found.example
)]
pub struct WrongLanguage {
    /// What the bytes look like, and where.
    pub found: Sniffed,
    /// The device's language.
    pub wanted: Protocol,
}

/// Refuse `bytes` unless they look like `wanted`, the device's language.
pub fn check(bytes: &[u8], wanted: Protocol) -> Result<(), WrongLanguage> {
    let found = sniff(bytes);
    if found.looks == Looks::Like(wanted) {
        Ok(())
    } else {
        Err(WrongLanguage { found, wanted })
    }
}

/// Whether a line (comments and blanks aside) is a G-code block: words of a
/// letter and a number, the first a G, M, N, T, F, S, X, Y or Z, or a Grbl
/// `$` command.
fn gcode_line(line: &str) -> Option<bool> {
    let line = line.trim();
    let line = match line.find(';') {
        Some(i) => &line[..i],
        None => line,
    }
    .trim();
    if line.is_empty() || (line.starts_with('(') && line.ends_with(')')) || line == "%" {
        return None;
    }
    if line.starts_with('$') {
        return Some(true);
    }
    let first = line.chars().next()?.to_ascii_uppercase();
    if !"GMNTFSXYZ".contains(first) {
        return Some(false);
    }
    // The first word's number: `G0X10Y10` is G-code written without spaces.
    let number: String = line[first.len_utf8()..]
        .chars()
        .take_while(|c| c.is_ascii_digit() || matches!(c, '.' | '-' | '+'))
        .collect();
    Some(number.chars().any(|c| c.is_ascii_digit()) && number.parse::<f64>().is_ok())
}

/// Where the first HP-GL instruction of `head` starts: an `ESC .`
/// sequence, or a known mnemonic followed by a parameter, a terminator or
/// the next instruction.
fn first_hpgl(head: &[u8]) -> Option<usize> {
    for (i, w) in head.windows(2).enumerate() {
        if w == b"\x1b." {
            return Some(i);
        }
        let upper = [w[0].to_ascii_uppercase(), w[1].to_ascii_uppercase()];
        let starts = i == 0 || !head[i - 1].is_ascii_alphabetic();
        let after = head.get(i + 2).copied();
        let ends = matches!(
            after,
            None | Some(b';' | b'-' | b'+' | b'.' | b',' | b' ' | b'\n' | b'\r')
        ) || after.is_some_and(|c| c.is_ascii_digit() || c.is_ascii_uppercase());
        if starts && ends && HPGL_MNEMONICS.iter().any(|m| **m == upper) {
            // G-code has no two-letter words: "PA" inside a comment is no
            // evidence, so HP-GL needs a `;` or a digit soon after.
            let tail = &head[i + 2..head.len().min(i + 24)];
            if tail.iter().any(|&c| c == b';' || c.is_ascii_digit()) || tail.is_empty() {
                return Some(i);
            }
        }
    }
    None
}

/// Look at the start of `bytes`.
pub fn sniff(bytes: &[u8]) -> Sniffed {
    let head = &bytes[..bytes.len().min(SNIFF_BYTES)];
    let text = String::from_utf8_lossy(head);
    let (mut yes, mut no) = (0usize, 0usize);
    let mut first_gcode: Option<(usize, String)> = None;
    for (n, line) in text.lines().enumerate() {
        match gcode_line(line) {
            Some(true) => {
                yes += 1;
                first_gcode.get_or_insert((n + 1, line.trim().to_string()));
            }
            Some(false) => no += 1,
            None => {}
        }
    }
    let line_of = |at: usize| head[..at].iter().filter(|&&b| b == b'\n').count() + 1;
    let quote = |s: &str| s.chars().take(40).collect::<String>();
    if let Some((line, example)) = first_gcode
        && yes >= 3 * no
    {
        return Sniffed {
            looks: Looks::Like(Protocol::Gcode),
            example: quote(&example),
            line,
        };
    }
    // Only when it is not G-code: HP-GL mnemonics can stand in G-code
    // comments.
    match first_hpgl(head) {
        Some(at) => {
            let end = head[at..]
                .iter()
                .position(|&b| b == b';' || b == b'\n')
                .map_or(head.len(), |e| at + e + 1);
            Sniffed {
                looks: Looks::Like(Protocol::Hpgl),
                example: quote(&String::from_utf8_lossy(&head[at..end]).replace('\x1b', "ESC")),
                line: line_of(at),
            }
        }
        None => Sniffed {
            looks: Looks::Unknown,
            example: quote(text.lines().find(|l| !l.trim().is_empty()).unwrap_or("")),
            line: 1,
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn looks(s: &str) -> Looks {
        sniff(s.as_bytes()).looks
    }

    /// Every text looks like `protocol`, and the first piece of evidence
    /// in `first` is `example` on line `line`.
    fn all_look_like(protocol: Protocol, texts: &[&str], first: &[u8], line: usize, example: &str) {
        for text in texts {
            assert_eq!(looks(text), Looks::Like(protocol), "{text:?}");
        }
        let s = sniff(first);
        assert_eq!((s.line, s.example.as_str()), (line, example));
    }

    #[test]
    fn gcode_files_of_every_dialect() {
        all_look_like(
            Protocol::Gcode,
            &[
                "G21\nG90\nM5\nG0 X1 Y2\nG1 X3 Y4 F600\n",
                "(made by hand)\n; setup\nG21 ; mm\nG28\n",
                "N1 G28*18\nN2 M400*33\n",
                "$X\n$H\nG0X10Y10\n",
                // A comment naming HP-GL instructions is no evidence.
                "; converted from IN;SP1;PU0,0;\nG21\nG0 X1\n",
            ],
            b"\n\n(x)\nG21\nG90\n",
            4,
            "G21",
        );
    }

    #[test]
    fn hpgl_files_with_and_without_line_breaks() {
        all_look_like(
            Protocol::Hpgl,
            &[
                "IN;SP1;PU0,0;PD100,100;PU;SP0;",
                "IN;\nSP1;\nPU 0 0;\nPD 100 100;\n",
                "\x1b.@;0:\x1b.B",
                "in;sp1;pa10,10;",
                "SC0,100,0,100;PA50,50;",
            ],
            b"\x1b.R\x1b.@;0:IN;",
            1,
            "ESC.RESC.@;",
        );
    }

    #[test]
    fn check_names_what_it_found_and_where() {
        assert!(check(b"IN;PA0,0;", Protocol::Hpgl).is_ok());
        assert!(check(b"G21\nG0 X1\n", Protocol::Gcode).is_ok());
        let e = check(b"G21\nG90\n", Protocol::Hpgl).unwrap_err();
        assert_eq!(
            e.to_string(),
            "this looks like G-code, but the device speaks HP-GL (line 1: `G21`)"
        );
        let e = check(b"\n\nIN;SP1;", Protocol::Gcode).unwrap_err();
        assert_eq!(
            e.to_string(),
            "this looks like HP-GL, but the device speaks G-code (line 3: `IN;`)"
        );
        let e = check(b"hello\n", Protocol::Gcode).unwrap_err();
        assert!(e.to_string().contains("neither HP-GL nor G-code"), "{e}");
    }

    #[test]
    fn anything_else_is_unknown() {
        assert_eq!(looks(""), Looks::Unknown);
        assert_eq!(looks("hello world\nthis is a deck\n"), Looks::Unknown);
        assert_eq!(looks("ellipsoid body 20 30 15\ndraw\n"), Looks::Unknown);
        assert_eq!(
            looks("<svg xmlns='http://www.w3.org/2000/svg'></svg>"),
            Looks::Unknown
        );
    }
}
