//! HP-GL flow control: software checking (`ESC.B`), Xon/Xoff, ENQ/ACK and
//! hardwire, with `OE;` sync points and one reply outstanding at a time.
//!
//! * Query (default): before a command that may not fit, ask `ESC.B` (free
//!   bytes, answered on receipt) and send at most that many bytes; a long
//!   command goes in pieces (the plotter parses as bytes come). Once the
//!   room known falls under a quarter of the buffer the link asks again
//!   ahead and sends what it knows while the answer comes: the answer is the
//!   room when `ESC.B` arrived, so what was sent after it is counted off.
//! * Xon/Xoff: `ESC.I<threshold>;;17:` + `ESC.N;19:`; the port's software
//!   flow control holds writes while the plotter has sent XOFF.
//! * ENQ/ACK: `ESC.H<block>;5;6:`; before each block of at most `block`
//!   bytes send ENQ and wait for ACK — unless the room the last `ESC.B`
//!   reported (asked before each sync point) still holds the block: while a
//!   sync's answer is due no ENQ can go, and the plotter keeps drawing.
//! * Hardwire: `ESC.@;1:`; the plotter's DTR is wired to the host's CTS and
//!   the port uses RTS/CTS flow control (not testable on a pty).
//!
//! **One reply outstanding, by construction.** The plotter has one
//! outgoing line; device-control answers (`ESC.B`, `ESC.E`, `ESC.O`) come
//! on arrival, an output instruction's answer when the parser executes it,
//! and an output request that comes while another answer is pending is
//! refused (`ESC.E` 10, its answer lost). So every request — `ESC.B`,
//! `ESC.E`, `ESC.O`, the sync's output instruction, ENQ — takes the one
//! reply slot and is sent only once the answer before it has come: a reply
//! always answers the request in the slot, whatever its shape and timing.
//!
//! **The sync point is `OE;`**, one output instruction: the plotter
//! executes its instructions in order, so `OE` is answered only once the
//! moves before it are done, and its answer is the last HP-GL error — "drawn"
//! and "drawn without error" from one answer (`OA;OE;` was two output
//! instructions back to back, the second refused while the first's answer
//! was on the line). A sync confirms every stroke before it. In query and
//! ENQ/ACK modes, while a sync's answer is due the link keeps sending within
//! the room the last `ESC.B` reported, and asks again only once the answer
//! has come; a stroke boundary reached meanwhile gets no sync point of its
//! own (the next one confirms it).
//!
//! **Room that does not come is a stall.** When the plotter reports too
//! little room for the next block, the link asks `ESC.O`: a pause (VIEW
//! pressed, paper lever raised) is waited out and said in words; room that
//! stays short for longer than the timeout with no pause reported (a
//! plotter that stopped taking bytes) stops the job with
//! [`LinkError::Stalled`], as a fault does.

use std::time::{Duration, Instant};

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
    ABORT_GRAPHICS, ACK, ENQ, QUERY_FREE, QUERY_IO_ERROR, QUERY_STATUS, RESET_HANDSHAKE,
    STATUS_LEVER, STATUS_VIEW, set_enq_ack, set_hardwire, set_xon_xoff,
};
pub use crate::protocol::hpgl::{error_meaning, io_error_meaning};

/// What the one outstanding request waits for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Request {
    /// `ESC.B`: free bytes.
    Space,
    /// `ESC.E`: the last I/O error.
    IoError,
    /// `ESC.O`: extended status.
    Status,
    /// The sync's `OE`: tag confirmed when it comes.
    Sync(usize),
    /// ENQ: the ACK.
    Ack,
}

impl Request {
    fn waiting(self) -> &'static str {
        match self {
            Request::Space => "the plotter's answer to ESC.B (free buffer space)",
            Request::IoError => "the plotter's answer to ESC.E (I/O error)",
            Request::Status => "the plotter's answer to ESC.O (status)",
            Request::Sync(_) => "the plotter's answer to the sync point's OE",
            Request::Ack => "the plotter's ACK to ENQ",
        }
    }
}

/// How long to wait between two `ESC.B` that showed too little room.
const ROOM_POLL: Duration = Duration::from_millis(2);
/// How often a paused plotter is asked whether it goes on.
const PAUSE_POLL: Duration = Duration::from_millis(50);

/// An HP-GL driver.
#[derive(Debug)]
pub struct Hpgl {
    mode: HpglHandshake,
    buffer: usize,
    block: usize,
    /// Query: bytes known free in the plotter's buffer (the last `ESC.B`
    /// answer less what was sent since).
    free: usize,
    /// ENQ/ACK: bytes sent since the last ACK.
    credit: usize,
    /// The one request outstanding.
    slot: Option<Request>,
    /// Buffered bytes written since the `ESC.B` whose answer is due.
    space_after: Option<usize>,
    /// The answer to `ESC.O`, once it came.
    status: Option<u32>,
    /// The pause the plotter last reported (`ESC.O` bits), for the notes.
    paused: u32,
    /// Since when the link has waited for room, and the most room seen
    /// meanwhile (progress resets the clock).
    short_since: Option<(Instant, usize)>,
    notes: Vec<String>,
    cancel: CancelToken,
    done: Vec<usize>,
    /// Sync points sent and not yet confirmed (0 or 1).
    pending: usize,
    /// Whether a sync point has been sent in this run.
    synced: bool,
    /// Bytes written since the last sync point was placed.
    since_sync: usize,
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
            slot: None,
            space_after: None,
            status: None,
            paused: 0,
            short_since: None,
            notes: Vec::new(),
            cancel,
            done: Vec::new(),
            pending: 0,
            synced: false,
            since_sync: 0,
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

    /// A reply line: the answer to the request in the slot.
    fn handle(&mut self, line: &str) -> Result<(), LinkError> {
        let garbage = || LinkError::Garbage(line.to_string());
        let Some(req) = self.slot else {
            return Err(garbage());
        };
        if req == Request::Ack {
            // ENQ/ACK is answered by a byte, never a line.
            return Err(garbage());
        }
        let n: u32 = line.parse().map_err(|_| garbage())?;
        self.slot = None;
        match req {
            Request::Space => {
                let after = self.space_after.take().unwrap_or(0);
                self.free = (n as usize).saturating_sub(after);
            }
            Request::Status => self.status = Some(n),
            Request::IoError if n != 0 => {
                return Err(LinkError::Device {
                    code: format!("HP-GL I/O error {n}"),
                    meaning: io_error_meaning(n).to_string(),
                });
            }
            Request::IoError | Request::Ack => {}
            Request::Sync(tag) => {
                self.pending = 0;
                if n != 0 {
                    return Err(LinkError::Device {
                        code: format!("HP-GL error {n}"),
                        meaning: error_meaning(n).to_string(),
                    });
                }
                self.done.push(tag);
            }
        }
        Ok(())
    }

    fn poll_once(&mut self, io: &mut Io) -> Result<(), LinkError> {
        self.poll_with(io, Wait::ForReply)
    }

    fn poll_with(&mut self, io: &mut Io, wait: Wait) -> Result<(), LinkError> {
        read_replies(io, &self.cancel, wait)?;
        if self.slot == Some(Request::Ack) && io.take_byte(ACK) {
            self.slot = None;
            self.credit = 0;
        }
        while let Some(line) = io.next_line() {
            self.handle(&line)?;
        }
        if let Some(req) = self.slot {
            io.check_silence(req.waiting())?;
        }
        Ok(())
    }

    /// Wait until the slot is free.
    fn wait_slot(&mut self, io: &mut Io) -> Result<(), LinkError> {
        while self.slot.is_some() {
            self.poll_once(io)?;
        }
        Ok(())
    }

    /// Put `req` in the free slot and send its bytes.
    fn request(&mut self, io: &mut Io, req: Request, bytes: &[u8]) -> Result<(), LinkError> {
        self.wait_slot(io)?;
        // Registered first: the answer may come while the bytes go out.
        self.slot = Some(req);
        io.expect_reply();
        io.write_all(bytes)
    }

    /// Ask an immediate query and wait for its answer.
    fn query(&mut self, io: &mut Io, req: Request, bytes: &[u8]) -> Result<(), LinkError> {
        self.request(io, req, bytes)?;
        self.wait_slot(io)
    }

    fn free_space(&mut self, io: &mut Io) -> Result<usize, LinkError> {
        self.ask_space(io)?;
        self.wait_slot(io)?;
        Ok(self.free)
    }

    /// Send `ESC.B` (the slot free) without waiting for its answer: the
    /// answer is the room when it arrived, so the buffered bytes sent after
    /// it are counted off the answer ([`Hpgl::buffered`]).
    fn ask_space(&mut self, io: &mut Io) -> Result<(), LinkError> {
        self.request(io, Request::Space, QUERY_FREE)?;
        self.space_after = Some(0);
        Ok(())
    }

    /// `n` bytes that go into the plotter's buffer were written: they come
    /// off the room known, and off an `ESC.B` answer still due.
    fn buffered(&mut self, n: usize) {
        self.free = self.free.saturating_sub(n);
        if let Some(after) = self.space_after.as_mut() {
            *after += n;
        }
    }

    /// Ask `ESC.O` (the slot free); returns the pause bits (VIEW, paper
    /// lever), telling a change in words.
    fn pause_status(&mut self, io: &mut Io) -> Result<u32, LinkError> {
        self.status = None;
        self.query(io, Request::Status, QUERY_STATUS)?;
        let pause = self.status.unwrap_or(0) & (STATUS_VIEW | STATUS_LEVER);
        if pause != self.paused {
            self.paused = pause;
            self.notes.push(if pause & STATUS_LEVER != 0 {
                "the plotter's paper lever is raised (pinch wheels up): waiting for it to be lowered"
                    .to_string()
            } else if pause & STATUS_VIEW != 0 {
                "VIEW is pressed on the plotter: waiting for it to be pressed again".to_string()
            } else {
                "the plotter goes on".to_string()
            });
        }
        Ok(pause)
    }

    /// While no answer is due: a plotter that reports a pause is waited for
    /// (it answers `ESC.O` meanwhile, so it is there). Once a sync's `OE`
    /// is sent, no query can go until it is answered.
    fn wait_out_pause(&mut self, io: &mut Io) -> Result<(), LinkError> {
        while self.pause_status(io)? != 0 {
            super::driver::check_immediate(&self.cancel)?;
            std::thread::sleep(PAUSE_POLL);
        }
        Ok(())
    }

    /// The room (or ACK) for the next block has not come: ask the plotter's
    /// status; a pause is waited out and said in words, a shortage longer
    /// than the timeout with no pause is a stall. `room` is the room the
    /// plotter last reported (query mode), for progress.
    fn short_of_room(&mut self, io: &mut Io, room: usize, need: usize) -> Result<(), LinkError> {
        let pause = self.pause_status(io)?;
        let now = Instant::now();
        match self.short_since {
            // Paused, or the room grew: not stalled.
            _ if pause != 0 => self.short_since = Some((now, room)),
            Some((_, best)) if room > best => self.short_since = Some((now, room)),
            None => self.short_since = Some((now, room)),
            Some((since, _)) if since.elapsed() > io.timeout => {
                return Err(LinkError::Stalled {
                    seconds: since.elapsed().as_secs_f64(),
                    waiting: format!(
                        "room in the plotter's buffer for {need} bytes (it reports {room} free, \
                         and no pause)"
                    ),
                });
            }
            Some(_) => {}
        }
        std::thread::sleep(ROOM_POLL);
        Ok(())
    }

    /// ENQ/ACK: before `len` more bytes that would pass the block, ENQ
    /// and wait for the ACK (a byte: nothing else can be taken for it).
    /// No ACK within the timeout is a stall.
    fn enq_room(&mut self, io: &mut Io, len: usize) -> Result<(), LinkError> {
        loop {
            if self.credit + len <= self.block || len <= self.free {
                // Room from the last ACK, or from the last ESC.B less what
                // went since (asked before a sync: while its answer is due
                // no ENQ can go, and the plotter keeps drawing).
                return Ok(());
            }
            if self.slot.is_none() {
                break;
            }
            self.poll_once(io)?;
        }
        self.request(io, Request::Ack, &[ENQ])?;
        let asked = Instant::now();
        while self.slot.is_some() {
            read_replies(io, &self.cancel, Wait::ForReply)?;
            if io.take_byte(ACK) {
                self.slot = None;
                self.credit = 0;
            }
            if let Some(line) = io.next_line() {
                return Err(LinkError::Garbage(line));
            }
            if self.slot.is_some() && asked.elapsed() > io.timeout {
                return Err(LinkError::Stalled {
                    seconds: asked.elapsed().as_secs_f64(),
                    waiting: format!(
                        "the plotter's ACK to ENQ (room for a block of {} bytes)",
                        self.block
                    ),
                });
            }
        }
        Ok(())
    }

    /// Send the sync point `OE;` (the slot free) with room for its bytes.
    fn place_sync(&mut self, io: &mut Io, tag: usize) -> Result<(), LinkError> {
        if !self.synced {
            // Before the first answer that can take long: a plotter left
            // paused (paper lever up, VIEW) as the job starts.
            self.wait_out_pause(io)?;
            self.synced = true;
        }
        if self.mode == HpglHandshake::Query {
            while self.free < SYNC.len() {
                self.wait_slot(io)?;
                self.free = self.free_space(io)?;
                if self.free < SYNC.len() {
                    let room = self.free;
                    self.short_of_room(io, room, SYNC.len())?;
                }
            }
            self.buffered(SYNC.len());
        } else if self.mode == HpglHandshake::EnqAck {
            self.enq_room(io, SYNC.len())?;
            self.buffered(SYNC.len());
        }
        self.request(io, Request::Sync(tag), SYNC)?;
        self.credit += SYNC.len();
        self.pending = 1;
        self.since_sync = 0;
        self.poll_with(io, Wait::ArrivedOnly)
    }

    fn write_block(&mut self, io: &mut Io, chunk: &[u8]) -> Result<(), LinkError> {
        self.since_sync += chunk.len();
        match self.mode {
            HpglHandshake::Query => {
                // The plotter parses as bytes come, so a command may go in
                // pieces: send what fits as soon as a block's room is free
                // rather than wait for the whole command's.
                let mut rest = chunk;
                while !rest.is_empty() {
                    let need = rest.len().min(self.block);
                    if self.slot.is_none() && self.free >= need && self.free < self.buffer / 4 {
                        // The room known runs low: ask ahead, and send what
                        // is known while the answer comes, so the line does
                        // not wait for the round trip.
                        self.ask_space(io)?;
                    }
                    if self.free < need {
                        if self.slot.is_some() {
                            // An answer is due: no query until it has
                            // come; meanwhile what fits goes.
                            if self.free > 0 {
                                let n = rest.len().min(self.free);
                                io.write_all(&rest[..n])?;
                                self.buffered(n);
                                rest = &rest[n..];
                            } else {
                                self.poll_once(io)?;
                            }
                            continue;
                        }
                        self.free = self.free_space(io)?;
                        if self.free < need {
                            let room = self.free;
                            self.short_of_room(io, room, need)?;
                            continue;
                        }
                    }
                    self.short_since = None;
                    let n = rest.len().min(self.free);
                    io.write_all(&rest[..n])?;
                    self.buffered(n);
                    rest = &rest[n..];
                }
            }
            HpglHandshake::EnqAck => {
                self.enq_room(io, chunk.len())?;
                io.write_all(chunk)?;
                self.credit += chunk.len();
                self.buffered(chunk.len());
            }
            _ => io.write_all(chunk).map_err(|e| match e {
                LinkError::Timeout { seconds, waiting } => LinkError::Stalled { seconds, waiting },
                e => e,
            })?,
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
        self.query(io, Request::IoError, QUERY_IO_ERROR)?;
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
        self.wait_slot(io)?;
        // Once its OE is sent no query can go until it is answered, so the
        // room is refreshed now when much of it is used up.
        if matches!(self.mode, HpglHandshake::Query | HpglHandshake::EnqAck)
            && self.free < self.buffer / 2
        {
            self.free = self.free_space(io)?;
        }
        self.place_sync(io, tag)
    }

    fn poll(&mut self, io: &mut Io, done: &mut Vec<usize>, wait: Wait) -> Result<(), LinkError> {
        let r = self.poll_with(io, wait);
        done.append(&mut self.done);
        r
    }

    fn offer_sync(&mut self, io: &mut Io, tag: usize, boundary: bool) -> Result<bool, LinkError> {
        if !boundary {
            return Ok(false);
        }
        if self.slot.is_some() {
            match self.mode {
                // The sync before this one is still due, and until it is
                // answered no ESC.B or ENQ can go: the link keeps sending
                // within the room it knows rather than wait, and the next
                // sync confirms this stroke too.
                HpglHandshake::Query | HpglHandshake::EnqAck => return Ok(false),
                // The room comes on its own. Waiting here for the sync
                // before would hold the line while the plotter has only the
                // bytes since it left to draw: under a buffer of them, the
                // next boundary's sync confirms this stroke too. Past a
                // buffer the wait costs nothing (the plotter has a buffer to
                // draw while its answer comes) and keeps the confirmed
                // stroke within reach of the lookahead.
                HpglHandshake::XonXoff | HpglHandshake::Hardwire
                    if self.since_sync < self.buffer =>
                {
                    return Ok(false);
                }
                _ => {}
            }
        }
        self.wait_slot(io)?;
        if self.mode == HpglHandshake::EnqAck && self.free < self.buffer / 2 {
            // While its answer is due no ENQ can go: the room ESC.B
            // reports now is what the link may send meanwhile.
            self.free = self.free_space(io)?;
        }
        self.place_sync(io, tag)?;
        Ok(true)
    }

    fn pending(&self) -> usize {
        self.pending
    }

    fn take_notes(&mut self) -> Vec<String> {
        std::mem::take(&mut self.notes)
    }

    fn finish(&mut self, io: &mut Io) -> Result<(), LinkError> {
        self.wait_slot(io)?;
        self.query(io, Request::IoError, QUERY_IO_ERROR)
    }

    fn abort(&mut self, io: &mut Io, _pen_up: &[u8]) {
        // Abort graphics (discard the buffer), then lift and store the pen.
        let _ = io.write_all(ABORT_GRAPHICS);
        let _ = io.write_all(b"PU;SP0;");
        let _ = io.drain();
    }
}
