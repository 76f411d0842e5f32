//! Grbl 1.1 streaming: character counting against the receive buffer.
//!
//! Grbl answers every line with `ok` or `error:N` once it has parsed it
//! (queued in the planner, not drawn). The host keeps the byte lengths of
//! the lines not yet answered and never lets their sum exceed the receive
//! buffer less one byte. Real-time `?` (status) is picked off by the serial
//! interrupt and not counted. A sync point is `G4 P0`: Grbl answers a dwell
//! only after the planner has emptied. A start-up banner mid-job means the
//! controller reset (its position is lost); `ALARM:N` locks it until `$X`,
//! which the link sends only when the user allows it.
//!
//! Liveness: `ok` can be many seconds away (a full planner, a dwell behind
//! a long move, a feed hold), but Grbl answers `?` at once in every state.
//! While an answer is due and Grbl is quiet, the driver asks for a status
//! report every [`STATUS_EVERY`], never with one already outstanding, and
//! times out only when status reports stop. The state is told in words when
//! it is one that holds the job up (Hold, Door, Sleep, …). Grbl that
//! reports Idle with lines unanswered for longer than the timeout (and the
//! dwells among them, which it spends Idle) has lost an answer on the line:
//! that is a timeout too, not a wait for ever.

use std::collections::VecDeque;
use std::time::{Duration, Instant};

use super::driver::{Driver, Wait, read_replies};
use super::error::LinkError;
use super::stream::CancelToken;
use super::transport::Io;

/// The sync point (see [`crate::protocol::grbl::LINK_SYNC`]).
pub use crate::protocol::grbl::LINK_SYNC as SYNC;
use crate::protocol::grbl::{FEED_HOLD, SOFT_RESET, STATUS};
pub use crate::protocol::grbl::{alarm_meaning, error_meaning};

/// How long Grbl may be quiet, with an answer due, before the driver asks
/// for its status.
pub const STATUS_EVERY: Duration = Duration::from_millis(250);

/// A Grbl driver.
#[derive(Debug)]
pub struct Grbl {
    rx_size: usize,
    /// Lines sent and not answered: length, sync tag, dwell seconds.
    inflight: VecDeque<(usize, Option<usize>, f64)>,
    inflight_bytes: usize,
    syncs: usize,
    state: Option<String>,
    unlock: bool,
    cancel: CancelToken,
    pending_done: Vec<usize>,
    /// When the `?` now outstanding was sent (never more than one).
    status_sent: Option<Instant>,
    /// Since when Grbl has reported Idle with lines unanswered (reset by an
    /// answer or another state).
    idle_since: Option<Instant>,
    /// The state last told to the operator.
    told: String,
    /// What to tell the operator.
    notes: Vec<String>,
    /// Getting in step (from the start of a connection until [`IN_STEP`]
    /// is answered): every `ok`, `error:` or `[…]` line is an earlier
    /// connection's or [`LINE_FLUSH`]'s, not this job's.
    flushing: bool,
    /// The build info (`[VER:…]`) came: the next `ok` is `$I`'s.
    version_seen: bool,
}

/// Sent first on every connection: ends any line an earlier connection left
/// half-sent (a pulled cable) with a byte no G-code line may hold, so that
/// Grbl refuses that line (`error:1`) instead of running it joined to the
/// first line of this one; alone, `$` prints Grbl's help. Either way one
/// answer comes, and it is no error of this job.
pub const LINE_FLUSH: &[u8] = b"$\n";

/// Sent after [`LINE_FLUSH`]: `$I` answers `[VER:…]` and `ok`, which no
/// earlier line can, so the answers before it (an earlier connection's, a
/// dwell's `ok` that comes after an Idle report, the flush's) are known for
/// what they are, and counting starts in step.
pub const IN_STEP: &[u8] = b"$I\n";

/// The seconds a line dwells (`G4 P…`: Grbl 1.1 takes P in seconds), 0 for
/// any other line.
fn dwell_seconds(line: &[u8]) -> f64 {
    let words = crate::protocol::gcode::words(line);
    if !words.iter().any(|w| w.is(b'G', 4.0)) {
        return 0.0;
    }
    match words.iter().find(|w| w.letter == b'P') {
        Some(p) if p.value.is_finite() && p.value > 0.0 => p.value,
        _ => 0.0,
    }
}

/// What the operator is told when Grbl enters `state` (its first word), if
/// anything: the states that hold a job up.
fn state_note(state: &str) -> Option<String> {
    let why = match state {
        "Hold" => "feed hold: the job waits until cycle start (~ or the machine's button)",
        "Door" => "the safety door is open: close it, then cycle start",
        "Sleep" => "asleep: it needs a reset, the job cannot go on",
        "Check" => "in check mode ($C): lines are checked, nothing moves",
        "Jog" => "jogging: the job waits until the jog ends",
        "Home" => "homing: the job waits until homing ends",
        "Tool" => "waiting for a tool change",
        _ => return None,
    };
    Some(format!("Grbl is in {state} — {why}"))
}

impl Grbl {
    /// A driver for a receive buffer of `rx_size` bytes.
    pub fn new(rx_size: usize, unlock: bool, cancel: CancelToken) -> Self {
        Grbl {
            rx_size,
            inflight: VecDeque::new(),
            inflight_bytes: 0,
            syncs: 0,
            state: None,
            unlock,
            cancel,
            pending_done: Vec::new(),
            status_sent: None,
            idle_since: None,
            told: String::new(),
            notes: Vec::new(),
            flushing: false,
            version_seen: false,
        }
    }

    /// A status report arrived with state word `state`.
    fn observe(&mut self, state: &str) {
        self.status_sent = None;
        if state == self.told {
            return;
        }
        if let Some(n) = state_note(state) {
            self.notes.push(n);
        } else if state_note(&self.told).is_some() {
            self.notes
                .push(format!("Grbl is in {state} again — the job goes on"));
        }
        self.told = state.to_string();
    }

    /// With an answer due: ask for the status when Grbl has been quiet for
    /// [`STATUS_EVERY`]; fail when a status report asked for does not come
    /// within the timeout.
    fn keep_alive(&mut self, io: &mut Io) -> Result<(), LinkError> {
        if let Some(since) = self.idle_since {
            let dwells: f64 = self.inflight.iter().map(|l| l.2).sum();
            let quiet = since.elapsed();
            if quiet.as_secs_f64() > io.timeout.as_secs_f64() + dwells {
                return Err(LinkError::Timeout {
                    seconds: quiet.as_secs_f64(),
                    waiting: format!(
                        "an 'ok' from Grbl for {} line(s): it reports Idle with them unanswered \
                         (an answer was lost on the line)",
                        self.inflight.len()
                    ),
                });
            }
        }
        match self.status_sent {
            Some(t) => overdue(t, io),
            None if io.quiet_for() >= STATUS_EVERY => self.ask_status(io),
            None => Ok(()),
        }
    }

    fn handle(&mut self, line: &str, done: &mut Vec<usize>) -> Result<(), LinkError> {
        if self.flushing && (line == "ok" || line.starts_with("error:") || line.starts_with('[')) {
            if line.starts_with("[VER:") {
                self.version_seen = true;
            } else if line == "ok" && self.version_seen {
                // In step: nothing of ours is left outstanding.
                self.flushing = false;
                self.inflight.clear();
                self.inflight_bytes = 0;
            } else {
                log::debug!("grbl: {line} (before this connection's first line)");
            }
            return Ok(());
        }
        if line == "ok" {
            self.idle_since = None;
            let Some((len, tag, _)) = self.inflight.pop_front() else {
                return Err(LinkError::Garbage(format!(
                    "{line} with no line outstanding"
                )));
            };
            self.inflight_bytes -= len;
            if let Some(t) = tag {
                self.syncs -= 1;
                done.push(t);
            }
        } else if let Some(n) = line.strip_prefix("error:") {
            let n: u32 = n.trim().parse().unwrap_or(0);
            return Err(LinkError::Device {
                code: format!("error:{n}"),
                meaning: error_meaning(n).to_string(),
            });
        } else if let Some(n) = line.strip_prefix("ALARM:") {
            let n: u32 = n.trim().parse().unwrap_or(0);
            return Err(LinkError::Device {
                code: format!("ALARM:{n}"),
                meaning: alarm_meaning(n).to_string(),
            });
        } else if line.starts_with("Grbl ") {
            return Err(LinkError::Reset {
                banner: line.to_string(),
            });
        } else if let Some(s) = line.strip_prefix('<') {
            let state = s.split(['|', '>', ':']).next().unwrap_or("").to_string();
            self.observe(&state);
            if state == "Idle" && !self.inflight.is_empty() {
                self.idle_since.get_or_insert_with(Instant::now);
            } else {
                self.idle_since = None;
            }
            if state == "Alarm" && !self.inflight.is_empty() {
                return Err(LinkError::Locked { state });
            }
            self.state = Some(state);
        } else if line.starts_with('[') {
            log::debug!("grbl: {line}");
        } else if is_status_fragment(line) {
            // A status report that lost its head on the line: it carries no
            // answer (the character count is the `ok`s'), so it is let go,
            // and the next report asked for is whole. A damaged `ok` or
            // `error:` stays an error: counting on would be a guess.
            log::debug!("grbl: a damaged status report let go: {line:?}");
            self.status_sent = None;
        } else {
            return Err(LinkError::Garbage(line.to_string()));
        }
        Ok(())
    }

    fn poll_once(&mut self, io: &mut Io, done: &mut Vec<usize>) -> Result<(), LinkError> {
        self.poll_with(io, done, Wait::ForReply)
    }

    fn poll_with(
        &mut self,
        io: &mut Io,
        done: &mut Vec<usize>,
        wait: Wait,
    ) -> Result<(), LinkError> {
        read_replies(io, &self.cancel, wait)?;
        while let Some(line) = io.next_line() {
            self.handle(&line, done)?;
        }
        if !self.inflight.is_empty() {
            self.keep_alive(io)?;
        }
        Ok(())
    }

    /// Ask for the status until it comes; returns the state word. A report
    /// that comes damaged (let go by [`Self::handle`]) is asked for again,
    /// within the timeout from the first asking.
    fn status(&mut self, io: &mut Io, done: &mut Vec<usize>) -> Result<String, LinkError> {
        self.state = None;
        // A `?` already outstanding counts from when it went.
        let asked = self.status_sent.unwrap_or_else(Instant::now);
        io.expect_reply();
        loop {
            if self.status_sent.is_none() {
                self.ask_status(io)?;
            }
            self.poll_once(io, done)?;
            if let Some(s) = self.state.take() {
                return Ok(s);
            }
            // From the first asking (each `?` is no older), so that damaged
            // reports coming for ever do not keep it waiting.
            overdue(asked, io)?;
        }
    }

    /// Send `?`, the one status request outstanding.
    fn ask_status(&mut self, io: &mut Io) -> Result<(), LinkError> {
        io.write_all(&[STATUS])?;
        self.status_sent = Some(Instant::now());
        Ok(())
    }
}

/// Fail when a status report asked for at `since` has not come within the
/// timeout.
fn overdue(since: Instant, io: &Io) -> Result<(), LinkError> {
    if since.elapsed() > io.timeout {
        return Err(LinkError::Timeout {
            seconds: since.elapsed().as_secs_f64(),
            waiting: "a status report from Grbl (it answers '?' at once in every state)".into(),
        });
    }
    Ok(())
}

impl Driver for Grbl {
    fn start(&mut self, io: &mut Io) -> Result<(), LinkError> {
        let mut done = Vec::new();
        // A banner at this point is the reset caused by opening the port;
        // nothing was drawn yet, so it is not an error.
        //
        // Grbl may still be running lines an earlier connection sent (the
        // cable was pulled): their answers come here, and are not this
        // job's. Wait until it is idle, letting them go by.
        self.flushing = true;
        self.version_seen = false;
        let mut waited = false;
        let state = loop {
            match self.status(io, &mut done) {
                Err(LinkError::Reset { .. }) => continue,
                Ok(s) if matches!(s.as_str(), "Run" | "Hold" | "Jog" | "Home") => {
                    if !waited {
                        waited = true;
                        self.notes.push(format!(
                            "Grbl is in {s} with lines of an earlier connection: waiting for them to end"
                        ));
                    }
                    std::thread::sleep(STATUS_EVERY);
                }
                other => break other?,
            }
        };
        self.send(io, LINE_FLUSH)?;
        self.send(io, IN_STEP)?;
        while !self.inflight.is_empty() {
            self.poll_once(io, &mut done)?;
        }
        if state.starts_with("Alarm") {
            if !self.unlock {
                return Err(LinkError::Locked { state });
            }
            self.send(io, b"$X\n")?;
            while !self.inflight.is_empty() {
                self.poll_once(io, &mut done)?;
            }
        }
        Ok(())
    }

    fn send(&mut self, io: &mut Io, bytes: &[u8]) -> Result<(), LinkError> {
        let len = bytes.len();
        if len > self.rx_size - 1 {
            return Err(LinkError::Config(format!(
                "a {len}-byte line does not fit Grbl's {}-byte receive buffer",
                self.rx_size
            )));
        }
        let mut done = Vec::new();
        while self.inflight_bytes + len > self.rx_size - 1 {
            self.poll_once(io, &mut done)?;
        }
        self.pending_done.append(&mut done);
        if self.inflight.is_empty() {
            io.expect_reply();
        }
        io.write_all(bytes)?;
        self.inflight.push_back((len, None, dwell_seconds(bytes)));
        self.inflight_bytes += len;
        Ok(())
    }

    fn sync(&mut self, io: &mut Io, tag: usize) -> Result<(), LinkError> {
        self.send(io, SYNC)?;
        if let Some(last) = self.inflight.back_mut() {
            last.1 = Some(tag);
        }
        self.syncs += 1;
        Ok(())
    }

    fn poll(&mut self, io: &mut Io, done: &mut Vec<usize>, wait: Wait) -> Result<(), LinkError> {
        done.append(&mut self.pending_done);
        self.poll_with(io, done, wait)
    }

    fn pending(&self) -> usize {
        self.syncs
    }

    fn take_notes(&mut self) -> Vec<String> {
        std::mem::take(&mut self.notes)
    }

    fn finish(&mut self, io: &mut Io) -> Result<(), LinkError> {
        let mut done = Vec::new();
        while !self.inflight.is_empty() {
            self.poll_once(io, &mut done)?;
        }
        loop {
            let s = self.status(io, &mut done)?;
            if s == "Idle" {
                return Ok(());
            }
            if s.starts_with("Alarm") {
                return Err(LinkError::Locked { state: s });
            }
            std::thread::sleep(Duration::from_millis(20));
        }
    }

    fn abort(&mut self, io: &mut Io, _pen_up: &[u8]) {
        // Feed hold, then soft reset: Grbl stops the spindle (the pen servo
        // lifts) and discards its buffers. The position is lost.
        let _ = io.write_all(&[FEED_HOLD]);
        std::thread::sleep(Duration::from_millis(50));
        let _ = io.write_all(&[SOFT_RESET]);
        let _ = io.drain();
    }
}

/// Whether `line` is the tail of a status report whose head was lost on
/// the line (`|MPos:…|FS:0,0>`, `RHS>`): it ends a report (`>`) or carries
/// a report's fields, and is no answer Grbl gives otherwise.
fn is_status_fragment(line: &str) -> bool {
    let fields = [
        "MPos:", "WPos:", "FS:", "Pn:", "Ov:", "WCO:", "Bf:", "Ln:", "F:",
    ];
    !line.starts_with('<')
        && !line.starts_with("ok")
        && !line.starts_with("error")
        && (line.ends_with('>') || fields.iter().any(|f| line.contains(&format!("|{f}"))))
}

#[cfg(test)]
mod tests {
    use super::{dwell_seconds, is_status_fragment};

    #[test]
    fn a_dwell_is_read_from_its_g4_and_p_words() {
        assert_eq!(dwell_seconds(b"G4 P0.15\n"), 0.15);
        assert_eq!(dwell_seconds(b"g4p2\n"), 2.0);
        assert_eq!(dwell_seconds(b"G04 P1.5\n"), 1.5);
        assert_eq!(dwell_seconds(b"G4 P0\n"), 0.0);
        // Not dwells: G40..G49, a P on another command, a comment.
        assert_eq!(dwell_seconds(b"G43 P3\n"), 0.0);
        assert_eq!(dwell_seconds(b"G1 X4 Y5 F600\n"), 0.0);
        assert_eq!(dwell_seconds(b"G1 X1 ; G4 P9\n"), 0.0);
        assert_eq!(dwell_seconds(b"\xff\xfe"), 0.0);
    }

    #[test]
    fn only_the_tail_of_a_status_report_is_taken_for_one() {
        for tail in [
            "|MPos:0.000,0.000,0.000|FS:0,0|Pn:PXYZRHS|WCO:0.000,0.000,0.000>",
            "e|MPos:172.200,106.156,0.000|FS:0,0|Pn:PXYZRHS|Ov:100,100,100>",
            "RHS>",
            "00,100>",
        ] {
            assert!(is_status_fragment(tail), "{tail}");
        }
        for other in [
            "ok",
            "okk",
            "oo",
            "o1",
            "error:2",
            "<Idle|MPos:0,0,0>",
            "Grbl 1.1h",
            "?",
        ] {
            assert!(!is_status_fragment(other), "{other}");
        }
    }
}
