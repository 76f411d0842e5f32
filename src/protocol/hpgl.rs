//! HP-GL/1 as the plotter's firmware reads it: the one tokenizer, the error
//! tables and the sync points.
//!
//! Syntax: a two-letter mnemonic (either case), numeric parameters
//! separated by commas or spaces, terminated by `;` or by the next mnemonic
//! (or an `ESC`). A number is an optional sign, digits and a decimal point —
//! HP-GL has no exponents, so `1E5` is the number 1 followed by the letter
//! `E`. `LB` text runs to the label terminator (ETX unless `DT` changed it;
//! `IN` and `DF` restore ETX). `ESC . X` is a device-control instruction,
//! not HP-GL: `ESC . @ H I M N P S T` take parameters up to a mandatory `:`,
//! the others take none (a `:` right after them is swallowed).
//!
//! Lexing errors (the 7470A list): an unpaired letter is HP-GL error 1, a
//! character that cannot start anything error 3 (an illegal character or
//! out-of-range number inside the parameters makes the instruction's
//! parameters bad: error 3, the instruction ignored); a byte other than `.`
//! after `ESC` is I/O error 11, an `ESC` inside device-control parameters
//! I/O error 12.
//!
//! [`Lexer`] is fed one byte at a time ([`Lexer::feed`], as a plotter parses
//! its buffer) or a whole buffer ([`Lexer::feed_all`], [`lex`]); both give
//! the same tokens. [`EscLexer`] alone picks device-control sequences out of
//! a byte stream, as a plotter's I/O processor does on arrival.

use std::fmt;

/// The sync point the link sends: one output instruction, which the
/// plotter executes in order after the moves before it, and whose answer
/// is the last HP-GL error — "drawn" and "drawn without error" from one
/// answer. (Two output instructions in a row, `OA;OE;`, overlap: the
/// plotter refuses the second while the first's answer is on the line.)
pub const LINK_SYNC: &[u8] = b"OE;";

/// The sync point written into a job (between sheets and at its end): an
/// output instruction the plotter answers once it has finished the moves
/// before it. The link does not send it — it sends [`LINK_SYNC`] in its
/// place, which also reads the error; files leave it out. It stays in the
/// job's stream so that a simulation (or another sender that waits for
/// replies) stops where the link would.
pub const JOB_SYNC: &[u8] = b"OA;";

/// Pen up and absolute coordinates: what a sheet's park move needs after a
/// run stopped half-way (the pen may be down, the mode relative).
pub const LIFT_ABSOLUTE: &[u8] = b"PU;PA;";

/// Xon/Xoff handshake: the plotter may take more.
pub const XON: u8 = 0x11;
/// Xon/Xoff handshake: the plotter's buffer is nearly full.
pub const XOFF: u8 = 0x13;
/// ENQ/ACK handshake: the host asks for room for a block.
pub const ENQ: u8 = 0x05;
/// ENQ/ACK handshake: the plotter has room for a block.
pub const ACK: u8 = 0x06;

/// `ESC.B`: how many bytes the buffer has free (answered on receipt).
pub const QUERY_FREE: &[u8] = b"\x1b.B";
/// `ESC.E`: the last I/O error, cleared by the query.
pub const QUERY_IO_ERROR: &[u8] = b"\x1b.E";
/// `ESC.O`: extended status (answered on receipt): [`STATUS_EMPTY`],
/// [`STATUS_VIEW`], [`STATUS_LEVER`] added up.
pub const QUERY_STATUS: &[u8] = b"\x1b.O";
/// `ESC.O` bit 3: the buffer is empty (7470A interfacing manual, `ESC.O`).
pub const STATUS_EMPTY: u32 = 8;
/// `ESC.O` bit 4: VIEW pressed, graphics suspended.
pub const STATUS_VIEW: u32 = 16;
/// `ESC.O` bit 5: the paper lever and pinch wheels raised, graphics
/// suspended.
pub const STATUS_LEVER: u32 = 32;
/// `ESC.E` 10: an output request came while another was being processed.
pub const IO_ERROR_OVERLAP: u32 = 10;
/// `ESC.K`: abort graphics (discard the buffer).
pub const ABORT_GRAPHICS: &[u8] = b"\x1b.K";
/// `ESC.R`: reset the handshake configuration.
pub const RESET_HANDSHAKE: &[u8] = b"\x1b.R";

/// `ESC.@;h:`: the hardwire handshake on (`true`) or off.
pub fn set_hardwire(on: bool) -> &'static [u8] {
    if on { b"\x1b.@;1:" } else { b"\x1b.@;0:" }
}

/// `ESC.I` and `ESC.N`: Xon/Xoff, XOFF sent when fewer than `threshold`
/// bytes are free.
pub fn set_xon_xoff(threshold: usize) -> Vec<u8> {
    format!("\x1b.I{threshold};;{XON}:\x1b.N;{XOFF}:").into_bytes()
}

/// `ESC.H`: ENQ/ACK with blocks of `block` bytes.
pub fn set_enq_ack(block: usize) -> Vec<u8> {
    format!("\x1b.H{block};{ENQ};{ACK}:").into_bytes()
}

/// The default label terminator (ETX).
pub const ETX: u8 = 0x03;

/// The plotter's coordinate range: ±32767 plotter units.
pub const MAX_COORDINATE: f64 = 32767.0;

/// The largest parameter magnitude the plotter accepts (the coordinate
/// range; fractions below the next integer pass).
pub const MAX_PARAMETER: f64 = MAX_COORDINATE + 0.9999;

/// The device-control letters that take parameters terminated by `:`.
pub const DEVICE_CONTROL_WITH_PARAMETERS: &[u8] = b"@HIMNPST";

/// What an HP-GL `OE` error number means (7470A list).
pub fn error_meaning(n: u32) -> &'static str {
    match n {
        1 => "instruction not recognized",
        2 => "wrong number of parameters",
        3 => "out-of-range parameter or illegal character",
        5 => "unknown character set",
        6 => "position overflow",
        7 => "buffer overflow (polygon buffer)",
        8 => "vector received while the pinch wheels were raised",
        _ => "unknown HP-GL error",
    }
}

/// What an HP-GL I/O error (`ESC.E`) means.
pub fn io_error_meaning(n: u32) -> &'static str {
    match n {
        10 => "output request received while a previous one was still being processed",
        11 => "invalid byte after ESC.",
        12 => "invalid byte in a device-control instruction",
        13 => "device-control parameter out of range",
        14 => "too many device-control parameters",
        15 => "framing, parity or overrun error on the serial line",
        16 => "input buffer overflow: bytes were lost (flow control failed)",
        _ => "unknown I/O error",
    }
}

/// A lexing error, with the number the plotter reports for it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LexError {
    /// A letter not followed by a second letter (HP-GL error 1).
    UnpairedLetter(u8),
    /// A byte that cannot start anything (HP-GL error 3).
    IllegalCharacter(u8),
    /// A byte other than `.` after `ESC` (I/O error 11).
    InvalidAfterEsc,
    /// An `ESC` inside a device-control instruction's parameters, before its
    /// `:` (I/O error 12).
    Unterminated,
}

impl LexError {
    /// The error number: `(false, n)` for an HP-GL (`OE`) error, `(true, n)`
    /// for an I/O (`ESC.E`) error.
    pub fn number(&self) -> (bool, u8) {
        match self {
            LexError::UnpairedLetter(_) => (false, 1),
            LexError::IllegalCharacter(_) => (false, 3),
            LexError::InvalidAfterEsc => (true, 11),
            LexError::Unterminated => (true, 12),
        }
    }
}

impl fmt::Display for LexError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            LexError::UnpairedLetter(b) => write!(f, "unpaired letter '{}'", *b as char),
            LexError::IllegalCharacter(b) => write!(f, "illegal character 0x{b:02x}"),
            LexError::InvalidAfterEsc => write!(f, "invalid byte after ESC"),
            LexError::Unterminated => {
                write!(f, "device-control instruction not terminated by ':'")
            }
        }
    }
}

/// Where a token starts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct At {
    /// Byte offset in the stream fed.
    pub offset: usize,
    /// 1-based line (newlines fed before `offset`, plus one).
    pub line: usize,
}

/// One instruction with its numeric parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Instruction<'a> {
    /// The mnemonic, upper-cased.
    pub mnemonic: [u8; 2],
    /// Where its mnemonic starts.
    pub at: At,
    /// Offset just past its last byte (its `;` when terminated by one).
    pub end: usize,
    /// The numbers that parsed, in order (out-of-range ones included).
    pub params: &'a [f64],
    /// An illegal character, a malformed number or a number beyond
    /// [`MAX_PARAMETER`] among the parameters: HP-GL error 3, and the
    /// plotter ignores the instruction.
    pub bad_params: bool,
    /// Whether a `;` ended it (else the next mnemonic, an `ESC` or the end
    /// of the input).
    pub terminated: bool,
}

impl Instruction<'_> {
    /// The mnemonic as text.
    pub fn name(&self) -> String {
        String::from_utf8_lossy(&self.mnemonic).into_owned()
    }
}

/// A token of HP-GL input.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Token<'a> {
    /// An instruction other than `LB` (`DT` included: its terminator byte is
    /// taken by the lexer, which uses it for the labels after it).
    Instruction(Instruction<'a>),
    /// `LB` and its text.
    Label {
        /// Where `LB` starts.
        at: At,
        /// Offset of the text (just after `LB`).
        text_offset: usize,
        /// The text, without its terminator.
        text: &'a [u8],
        /// Offset just past the terminator (or the end of the input).
        end: usize,
    },
    /// `ESC . letter [params :]`.
    DeviceControl {
        /// Where the `ESC` is.
        at: At,
        /// The letter, upper-cased.
        letter: u8,
        /// The bytes between the letter and the `:` (none for letters
        /// without parameters).
        params: &'a [u8],
    },
    /// A `;` outside any instruction (it ends nothing; a file splits there).
    Separator {
        /// Its offset.
        offset: usize,
    },
    /// A lexing error.
    Error {
        /// Where the offending sequence starts.
        at: At,
        /// What is wrong.
        error: LexError,
    },
}

impl Token<'_> {
    /// The offset just past the token's last byte, when it ends one (for a
    /// device-control token or an error: `None`).
    pub fn end(&self) -> Option<usize> {
        match self {
            Token::Instruction(i) => Some(i.end),
            Token::Label { end, .. } => Some(*end),
            Token::Separator { offset } => Some(offset + 1),
            _ => None,
        }
    }

    /// Whether the token ends with a `;` (an instruction terminated by one,
    /// or a lone `;`): where a file's commands split.
    pub fn ends_command(&self) -> bool {
        match self {
            Token::Instruction(i) => i.terminated,
            Token::Separator { .. } => true,
            _ => false,
        }
    }
}

/// The `ESC .` state.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Esc {
    Idle,
    /// `ESC` seen.
    Escape,
    /// `ESC .` seen.
    Dot,
    /// `ESC . letter` seen, parameters up to `:`.
    Params(u8),
    /// `ESC . letter` (no parameters) done; a `:` right after is swallowed.
    Colon,
}

/// What [`EscLexer::feed`] made of a byte.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EscStep<'a> {
    /// The byte is not part of a device-control sequence.
    NotMine,
    /// Taken; the sequence goes on.
    Pending,
    /// A complete device-control instruction.
    Control {
        /// Where its `ESC` is.
        at: At,
        /// The letter, upper-cased.
        letter: u8,
        /// Its parameter bytes (without the `:`).
        params: &'a [u8],
    },
    /// A bad sequence (taken).
    Error {
        /// Where its `ESC` is.
        at: At,
        /// What is wrong.
        error: LexError,
    },
}

/// Picks `ESC .` device-control sequences out of a byte stream.
#[derive(Debug, Clone)]
pub struct EscLexer {
    state: Esc,
    at: At,
    params: Vec<u8>,
}

impl Default for EscLexer {
    fn default() -> Self {
        EscLexer {
            state: Esc::Idle,
            at: At { offset: 0, line: 1 },
            params: Vec::new(),
        }
    }
}

impl EscLexer {
    /// A lexer outside any sequence.
    pub fn new() -> Self {
        Self::default()
    }

    /// Whether no sequence is under way (a `:` that may still be swallowed
    /// counts as under way).
    pub fn is_idle(&self) -> bool {
        self.state == Esc::Idle
    }

    /// Take byte `b`, found at `at`.
    pub fn feed(&mut self, b: u8, at: At) -> EscStep<'_> {
        match self.state {
            Esc::Idle | Esc::Colon => {
                if b == 0x1b {
                    self.state = Esc::Escape;
                    self.at = at;
                    return EscStep::Pending;
                }
                let swallowed = self.state == Esc::Colon && b == b':';
                self.state = Esc::Idle;
                if swallowed {
                    EscStep::Pending
                } else {
                    EscStep::NotMine
                }
            }
            Esc::Escape => {
                if b == b'.' {
                    self.state = Esc::Dot;
                    EscStep::Pending
                } else {
                    // The invalid byte goes with the ESC.
                    self.state = Esc::Idle;
                    EscStep::Error {
                        at: self.at,
                        error: LexError::InvalidAfterEsc,
                    }
                }
            }
            Esc::Dot => {
                let letter = b.to_ascii_uppercase();
                self.params.clear();
                if DEVICE_CONTROL_WITH_PARAMETERS.contains(&letter) {
                    self.state = Esc::Params(letter);
                    EscStep::Pending
                } else {
                    self.state = Esc::Colon;
                    EscStep::Control {
                        at: self.at,
                        letter,
                        params: &[],
                    }
                }
            }
            Esc::Params(letter) => match b {
                b':' => {
                    self.state = Esc::Idle;
                    EscStep::Control {
                        at: self.at,
                        letter,
                        params: &self.params,
                    }
                }
                0x1b => {
                    // Not terminated; the ESC starts the next sequence.
                    let old = self.at;
                    self.state = Esc::Escape;
                    self.at = at;
                    EscStep::Error {
                        at: old,
                        error: LexError::Unterminated,
                    }
                }
                _ => {
                    self.params.push(b);
                    EscStep::Pending
                }
            },
        }
    }

    /// The end of the input: a lone `ESC` is I/O error 11; an unfinished
    /// sequence is dropped.
    pub fn finish(&mut self) -> Option<(At, LexError)> {
        let lone = self.state == Esc::Escape;
        self.state = Esc::Idle;
        lone.then_some((self.at, LexError::InvalidAfterEsc))
    }
}

/// Inside an instruction's parameters.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Param {
    /// Between numbers.
    Between,
    /// In a number.
    Number,
    /// After an illegal character, skipping to `;` or a letter.
    Skip,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum State {
    Top,
    /// A first letter seen.
    Letter(u8, At),
    /// An instruction's parameters.
    Params([u8; 2], At, Param),
    /// `LB` text.
    Label(At),
    /// `DT`: the next byte is the label terminator.
    Dt(At),
}

/// The HP-GL tokenizer (see the module docs). It keeps the label
/// terminator, the byte offset and the line count of what it was fed.
#[derive(Debug, Clone)]
pub struct Lexer {
    state: State,
    esc: EscLexer,
    label_term: u8,
    pos: usize,
    newlines: usize,
    params: Vec<f64>,
    bad: bool,
    number: Vec<u8>,
    text: Vec<u8>,
}

impl Default for Lexer {
    fn default() -> Self {
        Lexer {
            state: State::Top,
            esc: EscLexer::new(),
            label_term: ETX,
            pos: 0,
            newlines: 0,
            params: Vec::new(),
            bad: false,
            number: Vec::new(),
            text: Vec::new(),
        }
    }
}

fn is_separator(b: u8) -> bool {
    matches!(b, b' ' | b',' | b'\t' | b'\r' | b'\n')
}

impl Lexer {
    /// A lexer at the start of the input.
    pub fn new() -> Self {
        Self::default()
    }

    /// Bytes fed so far.
    pub fn position(&self) -> usize {
        self.pos
    }

    /// The 1-based line of the next byte.
    pub fn line(&self) -> usize {
        self.newlines + 1
    }

    /// Where the next byte will be.
    pub fn here(&self) -> At {
        At {
            offset: self.pos,
            line: self.line(),
        }
    }

    /// Drop the instruction being read, as `ESC.K` (abort graphics) does:
    /// the next byte starts a new instruction. Positions keep counting.
    pub fn discard_partial(&mut self) {
        self.state = State::Top;
        self.esc = EscLexer::new();
        self.params.clear();
        self.bad = false;
        self.number.clear();
        self.text.clear();
    }

    /// The current label terminator.
    pub fn label_terminator(&self) -> u8 {
        self.label_term
    }

    /// Feed every byte of `bytes`.
    pub fn feed_all(&mut self, bytes: &[u8], out: &mut impl FnMut(Token<'_>)) {
        for &b in bytes {
            self.feed(b, out);
        }
    }

    /// Feed one byte; `out` receives the tokens it completes (none, one, or
    /// two when it both ends one and is itself an error).
    pub fn feed(&mut self, b: u8, out: &mut impl FnMut(Token<'_>)) {
        let at = self.here();
        self.pos += 1;
        self.step(b, at, out);
        if b == b'\n' {
            self.newlines += 1;
        }
    }

    fn step(&mut self, b: u8, at: At, out: &mut impl FnMut(Token<'_>)) {
        loop {
            match self.state {
                State::Top => return self.top(b, at, out),
                State::Letter(first, start) => {
                    if b.is_ascii_alphabetic() {
                        let m = [first.to_ascii_uppercase(), b.to_ascii_uppercase()];
                        self.state = match &m {
                            b"LB" => {
                                self.text.clear();
                                State::Label(start)
                            }
                            b"DT" => State::Dt(start),
                            _ => {
                                self.params.clear();
                                self.bad = false;
                                State::Params(m, start, Param::Between)
                            }
                        };
                        return;
                    }
                    self.state = State::Top;
                    out(Token::Error {
                        at: start,
                        error: LexError::UnpairedLetter(first),
                    });
                }
                State::Params(m, start, p) => match p {
                    Param::Between => {
                        if is_separator(b) {
                            return;
                        }
                        if b == b';' {
                            return self.end_instruction(m, start, at.offset + 1, true, out);
                        }
                        if b.is_ascii_alphabetic() || b == 0x1b {
                            self.end_instruction(m, start, at.offset, false, out);
                            continue;
                        }
                        if b.is_ascii_digit() || matches!(b, b'-' | b'+' | b'.') {
                            self.number.clear();
                            self.number.push(b);
                            self.state = State::Params(m, start, Param::Number);
                        } else {
                            self.bad = true;
                            self.state = State::Params(m, start, Param::Skip);
                        }
                        return;
                    }
                    Param::Number => {
                        if b.is_ascii_digit() || b == b'.' {
                            self.number.push(b);
                            return;
                        }
                        self.end_number();
                        self.state = State::Params(m, start, Param::Between);
                    }
                    Param::Skip => {
                        if b == b';' || b.is_ascii_alphabetic() {
                            self.state = State::Params(m, start, Param::Between);
                            continue;
                        }
                        return;
                    }
                },
                State::Label(start) => {
                    if b == self.label_term {
                        self.state = State::Top;
                        out(Token::Label {
                            at: start,
                            text_offset: start.offset + 2,
                            text: &self.text,
                            end: at.offset + 1,
                        });
                    } else {
                        self.text.push(b);
                    }
                    return;
                }
                State::Dt(start) => {
                    self.label_term = if b == b';' { ETX } else { b };
                    self.state = State::Top;
                    return out(Token::Instruction(Instruction {
                        mnemonic: *b"DT",
                        at: start,
                        end: at.offset + 1,
                        params: &[],
                        bad_params: false,
                        terminated: b == b';',
                    }));
                }
            }
        }
    }

    fn top(&mut self, b: u8, at: At, out: &mut impl FnMut(Token<'_>)) {
        match self.esc.feed(b, at) {
            EscStep::NotMine => {}
            EscStep::Pending => return,
            EscStep::Control { at, letter, params } => {
                return out(Token::DeviceControl { at, letter, params });
            }
            EscStep::Error { at, error } => return out(Token::Error { at, error }),
        }
        if b.is_ascii_alphabetic() {
            self.state = State::Letter(b, at);
        } else if b == b';' {
            out(Token::Separator { offset: at.offset });
        } else if !(b == b',' || b.is_ascii_whitespace() || b.is_ascii_control()) {
            out(Token::Error {
                at,
                error: LexError::IllegalCharacter(b),
            });
        }
    }

    fn end_number(&mut self) {
        let v = std::str::from_utf8(&self.number)
            .ok()
            .and_then(|t| t.parse::<f64>().ok());
        match v {
            Some(v) => {
                self.bad |= v.abs() > MAX_PARAMETER;
                self.params.push(v);
            }
            None => self.bad = true,
        }
    }

    fn end_instruction(
        &mut self,
        m: [u8; 2],
        at: At,
        end: usize,
        terminated: bool,
        out: &mut impl FnMut(Token<'_>),
    ) {
        self.state = State::Top;
        out(Token::Instruction(Instruction {
            mnemonic: m,
            at,
            end,
            params: &self.params,
            bad_params: self.bad,
            terminated,
        }));
        // IN and DF restore the default label terminator (not when the
        // plotter ignores them for a bad parameter).
        if matches!(&m, b"IN" | b"DF") && !self.bad {
            self.label_term = ETX;
        }
    }

    /// The end of the input: whatever was under way ends here.
    pub fn finish(&mut self, out: &mut impl FnMut(Token<'_>)) {
        if let Some((at, error)) = self.esc.finish() {
            out(Token::Error { at, error });
        }
        let end = self.pos;
        match self.state {
            State::Top => {}
            State::Letter(first, at) => out(Token::Error {
                at,
                error: LexError::UnpairedLetter(first),
            }),
            State::Params(m, at, p) => {
                if p == Param::Number {
                    self.end_number();
                }
                self.end_instruction(m, at, end, false, out);
            }
            State::Label(at) => out(Token::Label {
                at,
                text_offset: at.offset + 2,
                text: &self.text,
                end,
            }),
            State::Dt(at) => out(Token::Instruction(Instruction {
                mnemonic: *b"DT",
                at,
                end,
                params: &[],
                bad_params: false,
                terminated: false,
            })),
        }
        self.state = State::Top;
    }
}

/// Lex the whole of `bytes` (end of input included).
pub fn lex(bytes: &[u8], mut out: impl FnMut(Token<'_>)) {
    let mut lx = Lexer::new();
    lx.feed_all(bytes, &mut out);
    lx.finish(&mut out);
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Tokens in a compact, hand-checkable form.
    fn show(bytes: &[u8]) -> Vec<String> {
        let mut v = Vec::new();
        lex(bytes, |t| v.push(describe(&t)));
        v
    }

    fn describe(t: &Token<'_>) -> String {
        match t {
            Token::Instruction(i) => format!(
                "{}@{}{:?}{}{}",
                i.name(),
                i.at.offset,
                i.params,
                if i.bad_params { " bad" } else { "" },
                if i.terminated { ";" } else { "" }
            ),
            Token::Label { at, text, .. } => {
                format!("LB@{}'{}'", at.offset, String::from_utf8_lossy(text))
            }
            Token::DeviceControl { at, letter, params } => format!(
                "ESC.{}@{}'{}'",
                *letter as char,
                at.offset,
                String::from_utf8_lossy(params)
            ),
            Token::Separator { offset } => format!(";@{offset}"),
            Token::Error { at, error } => {
                format!("E{:?}@{}:{}", error.number(), at.offset, at.line)
            }
        }
    }

    /// The tokens of `before`, a discarded partial instruction, then
    /// `after`; and the lexer that read them.
    fn discarded_between(before: &[u8], after: &[u8]) -> (Vec<String>, Lexer) {
        let mut lexer = Lexer::new();
        let mut v = Vec::new();
        lexer.feed_all(before, &mut |t| v.push(describe(&t)));
        lexer.discard_partial();
        lexer.feed_all(after, &mut |t| v.push(describe(&t)));
        (v, lexer)
    }

    #[test]
    fn a_discarded_partial_instruction_is_never_completed() {
        // ESC.K arrives while `PD100,20` is half read: what follows starts
        // afresh, so the plotter never draws to (100, 20).
        let (v, lexer) = discarded_between(b"PU0,0;PD100,20", b"PU;SP0;");
        assert!(v.iter().all(|t| !t.starts_with("PD")), "{v:?}");
        assert!(v.iter().any(|t| t.starts_with("SP")), "{v:?}");
        // Positions go on counting through the discarded bytes.
        assert_eq!(lexer.position(), 21);
        // And a label being read is dropped the same way.
        let (v, _) = discarded_between(b"LBhalf a lab", b"PU;");
        assert!(v.iter().all(|t| !t.starts_with("LB")), "{v:?}");
    }

    /// Byte by byte and all at once give the same tokens.
    fn same_fed_bytewise(bytes: &[u8]) -> Vec<String> {
        let mut v = Vec::new();
        let mut lx = Lexer::new();
        for &b in bytes {
            lx.feed(b, &mut |t| v.push(describe(&t)));
        }
        lx.finish(&mut |t| v.push(describe(&t)));
        assert_eq!(v, show(bytes));
        v
    }

    #[test]
    fn instructions_and_numbers() {
        assert_eq!(
            same_fed_bytewise(b"in;PA10,-20.5 +3 .5;pd1,2PU"),
            [
                "IN@0[];",
                "PA@3[10.0, -20.5, 3.0, 0.5];",
                "PD@20[1.0, 2.0]",
                "PU@25[]"
            ]
        );
        // No exponents: 1E5 is the number 1, then an unpaired E.
        assert_eq!(
            same_fed_bytewise(b"PA1E5;"),
            ["PA@0[1.0]", "E(false, 1)@3:1", "E(false, 3)@4:1", ";@5"]
        );
        // Commas and spaces alike; "1-2" is two numbers.
        assert_eq!(show(b"PR 1 , 2,,1-2;"), ["PR@0[1.0, 2.0, 1.0, -2.0];"]);
    }

    #[test]
    fn bad_parameters() {
        // An illegal character: bad, skipped up to the terminator.
        assert_eq!(show(b"PA1,#2;SP1;"), ["PA@0[1.0] bad;", "SP@7[1.0];"]);
        // Malformed and out of range.
        assert_eq!(show(b"PA-,5;"), ["PA@0[5.0] bad;"]);
        assert_eq!(show(b"PA1.2.3;"), ["PA@0[] bad;"]);
        assert_eq!(show(b"PA40000,0;"), ["PA@0[40000.0, 0.0] bad;"]);
        assert_eq!(show(b"PA32767.5,0;"), ["PA@0[32767.5, 0.0];"]);
        // An illegal character at the top, on line 2.
        assert_eq!(show(b"IN;\n#"), ["IN@0[];", "E(false, 3)@4:2"]);
    }

    #[test]
    fn labels_and_terminators() {
        assert_eq!(
            same_fed_bytewise(b"LBHELLO; PA\x03PA1,1;"),
            ["LB@0'HELLO; PA'", "PA@12[1.0, 1.0];"]
        );
        // DT sets the terminator; IN restores ETX.
        assert_eq!(
            same_fed_bytewise(b"DT*;LBab*IN;LBc*d\x03"),
            ["DT@0[]", ";@3", "LB@4'ab'", "IN@9[];", "LB@12'c*d'"]
        );
        // DT; means ETX again; an unfinished label ends with the input.
        assert_eq!(show(b"DT;LBx"), ["DT@0[];", "LB@3'x'"]);
    }

    #[test]
    fn device_control_sequences() {
        // Parameters to ':' for @HIMNPST; none for B, E, ... (':' swallowed).
        assert_eq!(
            same_fed_bytewise(b"\x1b.I81;;17:\x1b.N;19:\x1b.B\x1b.E:IN;"),
            [
                "ESC.I@0'81;;17'",
                "ESC.N@10';19'",
                "ESC.B@17''",
                "ESC.E@20''",
                "IN@24[];"
            ]
        );
        // ESC ends an instruction's parameters.
        assert_eq!(
            show(b"PA1,2\x1b.BPD;"),
            ["PA@0[1.0, 2.0]", "ESC.B@5''", "PD@8[];"]
        );
        // Bad sequences: a byte other than '.', an ESC before ':', a lone ESC.
        assert_eq!(show(b"\x1bXIN;"), ["E(true, 11)@0:1", "IN@2[];"]);
        assert_eq!(
            same_fed_bytewise(b"\x1b.I81\x1b.B"),
            ["E(true, 12)@0:1", "ESC.B@5''"]
        );
        assert_eq!(show(b"IN;\x1b"), ["IN@0[];", "E(true, 11)@3:1"]);
        // A label's text is not scanned for ESC.
        assert_eq!(show(b"LB\x1b.B\x03"), ["LB@0'\x1b.B'"]);
    }

    #[test]
    fn handshake_setups_lex_as_the_plotter_reads_them() {
        let mut v = RESET_HANDSHAKE.to_vec();
        v.extend_from_slice(&set_xon_xoff(80));
        v.extend_from_slice(&set_enq_ack(128));
        v.extend_from_slice(set_hardwire(true));
        assert_eq!(
            show(&v),
            [
                "ESC.R@0''",
                "ESC.I@3'80;;17'",
                "ESC.N@13';19'",
                "ESC.H@20'128;5;6'",
                "ESC.@@31';1'"
            ]
        );
    }

    #[test]
    fn the_esc_lexer_alone_passes_other_bytes() {
        let mut e = EscLexer::new();
        let at = At { offset: 0, line: 1 };
        let mut got = Vec::new();
        for &b in b"P\x1b.B:\x1b.H80;5;6:A" {
            match e.feed(b, at) {
                EscStep::NotMine => got.push(format!("{}", b as char)),
                EscStep::Pending => {}
                EscStep::Control { letter, params, .. } => got.push(format!(
                    "<{}{}>",
                    letter as char,
                    String::from_utf8_lossy(params)
                )),
                EscStep::Error { error, .. } => got.push(format!("!{error}")),
            }
        }
        assert_eq!(got, ["P", "<B>", "<H80;5;6>", "A"]);
    }

    #[test]
    fn unpaired_letters_and_offsets() {
        assert_eq!(
            same_fed_bytewise(b"P1;\nXY"),
            ["E(false, 1)@0:1", "E(false, 3)@1:1", ";@2", "XY@4[]"]
        );
        assert_eq!(show(b"IN;P"), ["IN@0[];", "E(false, 1)@3:1"]);
        let mut ends = Vec::new();
        lex(b"IN;PA1,1PD2,2;;", |t| {
            ends.push((t.end(), t.ends_command()))
        });
        assert_eq!(
            ends,
            [
                (Some(3), true),
                (Some(8), false),
                (Some(14), true),
                (Some(15), true)
            ]
        );
    }
}
