//! HP-GL flow control: software checking (`ESC.B`), Xon/Xoff, ENQ/ACK and
//! hardwire, with `OA;OE;` sync points.
//!
//! * Query (default): before a command that may not fit, ask `ESC.B` (free
//!   bytes, answered on receipt) and send at most that many bytes; a long
//!   command goes in pieces (the plotter parses as bytes come).
//! * Xon/Xoff: `ESC.I<threshold>;;17:` + `ESC.N;19:`; the port's software
//!   flow control holds writes while the plotter has sent XOFF.
//! * ENQ/ACK: `ESC.H<block>;5;6:`; before each block of at most `block`
//!   bytes send ENQ and wait for ACK.
//! * Hardwire: `ESC.@;1:`; the plotter's DTR is wired to the host's CTS and
//!   the port uses RTS/CTS flow control (not testable on a pty).
//!
//! A sync point is `OA;OE;`: the plotter answers `OA` only once the moves
//! before it are done, and `OE` reports the last HP-GL error. Replies are
//! told apart by shape: `OA` has commas; the single number right after an
//! `OA` reply is the `OE`; any other single number answers the one
//! immediate query (`ESC.B` or `ESC.E`) outstanding.

use std::collections::VecDeque;
use std::time::Duration;

use super::driver::{Driver, Wait, read_replies};
use super::error::LinkError;
use super::stream::CancelToken;
use super::transport::Io;

/// The HP-GL handshakes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum HpglHandshake {
    /// `ESC.B` buffer-space query before each block.
    Query,
    /// Xon/Xoff from the plotter, honoured by the port.
    XonXoff,
    /// ENQ before each block, ACK from the plotter.
    EnqAck,
    /// DTR/CTS hardwire, honoured by the port.
    Hardwire,
}

/// The sync point (see [`crate::protocol::hpgl::LINK_SYNC`]).
pub use crate::protocol::hpgl::LINK_SYNC as SYNC;
use crate::protocol::hpgl::{
    ABORT_GRAPHICS, ACK, ENQ, QUERY_FREE, QUERY_IO_ERROR, RESET_HANDSHAKE, set_enq_ack,
    set_hardwire, set_xon_xoff,
};
pub use crate::protocol::hpgl::{error_meaning, io_error_meaning};

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Immediate {
    Space,
    IoError,
}

/// An HP-GL driver.
#[derive(Debug)]
pub struct Hpgl {
    mode: HpglHandshake,
    buffer: usize,
    block: usize,
    /// Query: bytes known free in the plotter's buffer.
    free: usize,
    /// ENQ/ACK: bytes sent since the last ACK.
    credit: usize,
    /// Sync points outstanding, and whether their `OA` reply came.
    syncs: VecDeque<(usize, bool)>,
    immediate: Option<Immediate>,
    space: Option<usize>,
    cancel: CancelToken,
    done: Vec<usize>,
    acked: bool,
    waiting_ack: bool,
}

impl Hpgl {
    /// A driver for a plotter buffer of `buffer` bytes.
    pub fn new(mode: HpglHandshake, buffer: usize, cancel: CancelToken) -> Self {
        Hpgl {
            mode,
            buffer,
            block: (buffer / 2).clamp(16, 255),
            free: 0,
            credit: 0,
            syncs: VecDeque::new(),
            immediate: None,
            space: None,
            cancel,
            done: Vec::new(),
            acked: false,
            waiting_ack: false,
        }
    }

    /// The configuration sent at start for the handshake.
    pub fn setup_bytes(&self) -> Vec<u8> {
        let mut v = RESET_HANDSHAKE.to_vec();
        match self.mode {
            HpglHandshake::Query => v.extend_from_slice(set_hardwire(false)),
            HpglHandshake::XonXoff => v.extend_from_slice(&set_xon_xoff(self.block)),
            HpglHandshake::EnqAck => v.extend_from_slice(&set_enq_ack(self.block)),
            HpglHandshake::Hardwire => v.extend_from_slice(set_hardwire(true)),
        }
        v
    }

    fn handle(&mut self, line: &str) -> Result<(), LinkError> {
        if line.contains(',') {
            // OA reply.
            match self.syncs.iter_mut().find(|s| !s.1) {
                Some(s) => s.1 = true,
                None => return Err(LinkError::Garbage(line.to_string())),
            }
            return Ok(());
        }
        let n: u32 = line
            .parse()
            .map_err(|_| LinkError::Garbage(line.to_string()))?;
        if self.syncs.front().is_some_and(|s| s.1) {
            let (tag, _) = self.syncs.pop_front().unwrap_or((0, true));
            if n != 0 {
                return Err(LinkError::Device {
                    code: format!("HP-GL error {n}"),
                    meaning: error_meaning(n).to_string(),
                });
            }
            self.done.push(tag);
            return Ok(());
        }
        match self.immediate.take() {
            Some(Immediate::Space) => self.space = Some(n as usize),
            Some(Immediate::IoError) => {
                if n != 0 {
                    return Err(LinkError::Device {
                        code: format!("HP-GL I/O error {n}"),
                        meaning: io_error_meaning(n).to_string(),
                    });
                }
            }
            None => return Err(LinkError::Garbage(line.to_string())),
        }
        Ok(())
    }

    fn poll_once(&mut self, io: &mut Io) -> Result<(), LinkError> {
        self.poll_with(io, Wait::ForReply)
    }

    fn poll_with(&mut self, io: &mut Io, wait: Wait) -> Result<(), LinkError> {
        read_replies(io, &self.cancel, wait)?;
        if self.mode == HpglHandshake::EnqAck {
            while io.take_byte(ACK) {
                self.credit = 0;
                self.acked = true;
            }
        }
        while let Some(line) = io.next_line() {
            self.handle(&line)?;
        }
        if !self.syncs.is_empty() || self.immediate.is_some() || self.waiting_ack {
            io.check_silence("a reply from the plotter")?;
        }
        Ok(())
    }

    fn query(&mut self, io: &mut Io, q: Immediate) -> Result<(), LinkError> {
        while self.immediate.is_some() {
            self.poll_once(io)?;
        }
        io.write_all(match q {
            Immediate::Space => QUERY_FREE,
            Immediate::IoError => QUERY_IO_ERROR,
        })?;
        if self.syncs.is_empty() {
            io.expect_reply();
        }
        self.immediate = Some(q);
        while self.immediate.is_some() {
            self.poll_once(io)?;
        }
        Ok(())
    }

    fn free_space(&mut self, io: &mut Io) -> Result<usize, LinkError> {
        self.space = None;
        self.query(io, Immediate::Space)?;
        Ok(self.space.unwrap_or(0))
    }

    fn write_block(&mut self, io: &mut Io, chunk: &[u8]) -> Result<(), LinkError> {
        match self.mode {
            HpglHandshake::Query => {
                // The plotter parses as bytes come, so a command may go in
                // pieces: send what fits as soon as a block's room is free
                // rather than wait for the whole command's.
                let mut rest = chunk;
                while !rest.is_empty() {
                    let need = rest.len().min(self.block);
                    while self.free < need {
                        self.free = self.free_space(io)?;
                        if self.free < need {
                            std::thread::sleep(Duration::from_millis(2));
                        }
                    }
                    let n = rest.len().min(self.free);
                    io.write_all(&rest[..n])?;
                    self.free -= n;
                    rest = &rest[n..];
                }
            }
            HpglHandshake::EnqAck => {
                if self.credit + chunk.len() > self.block {
                    self.acked = false;
                    self.waiting_ack = true;
                    io.write_all(&[ENQ])?;
                    io.expect_reply();
                    while !self.acked {
                        self.poll_once(io)?;
                    }
                    self.waiting_ack = false;
                }
                io.write_all(chunk)?;
                self.credit += chunk.len();
            }
            HpglHandshake::XonXoff | HpglHandshake::Hardwire => io.write_all(chunk)?,
        }
        Ok(())
    }
}

impl Driver for Hpgl {
    fn start(&mut self, io: &mut Io) -> Result<(), LinkError> {
        let setup = self.setup_bytes();
        io.write_all(&setup)?;
        // The plotter answers ESC.B whatever the handshake: it shows that
        // it is there and how much room it has.
        self.free = self.free_space(io)?;
        self.query(io, Immediate::IoError)?;
        Ok(())
    }

    fn send(&mut self, io: &mut Io, bytes: &[u8]) -> Result<(), LinkError> {
        let step = match self.mode {
            HpglHandshake::EnqAck => self.block,
            _ => self.buffer,
        };
        for chunk in bytes.chunks(step) {
            self.write_block(io, chunk)?;
        }
        self.poll_with(io, Wait::ArrivedOnly)
    }

    fn sync(&mut self, io: &mut Io, tag: usize) -> Result<(), LinkError> {
        if self.syncs.is_empty() {
            io.expect_reply();
        }
        // Registered first: the reply may come while the bytes go out.
        self.syncs.push_back((tag, false));
        self.send(io, SYNC)
    }

    fn poll(&mut self, io: &mut Io, done: &mut Vec<usize>, wait: Wait) -> Result<(), LinkError> {
        let r = self.poll_with(io, wait);
        done.append(&mut self.done);
        r
    }

    fn pending(&self) -> usize {
        self.syncs.len()
    }

    fn finish(&mut self, io: &mut Io) -> Result<(), LinkError> {
        while !self.syncs.is_empty() {
            self.poll_once(io)?;
        }
        self.query(io, Immediate::IoError)
    }

    fn abort(&mut self, io: &mut Io, _pen_up: &[u8]) {
        // Abort graphics (discard the buffer), then lift and store the pen.
        let _ = io.write_all(ABORT_GRAPHICS);
        let _ = io.write_all(b"PU;SP0;");
        let _ = io.drain();
    }
}
