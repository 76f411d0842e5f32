//! The sender loop: stream a [`Job`] through a protocol driver, place a
//! sync point before every stroke, write the journal after each one the
//! device confirms, honour pauses and interrupts, and on any fault leave a
//! journal to resume from.

use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

use super::driver::{Driver, Wait};
use super::error::LinkError;
use super::grbl::Grbl;
use super::hpgl::{Hpgl, HpglHandshake};
use super::journal::Journal;
use super::journal_writer::{JournalStore, JournalWriter, StoreMaker};
use super::marlin::Marlin;
use super::resume::Plan;
use super::transport::Io;
use crate::device::{CommandKind, DeviceProfile, Job, Machine};

/// Interrupt requests: the first asks for a clean stop at the next stroke
/// boundary, the second for an immediate stop. The library never installs
/// signal handlers; the caller calls [`CancelToken::request`].
#[derive(Debug, Clone, Default)]
pub struct CancelToken(Arc<AtomicUsize>);

impl CancelToken {
    /// A token with no request.
    pub fn new() -> Self {
        Self::default()
    }
    /// One more request (Ctrl-C).
    pub fn request(&self) {
        self.0.fetch_add(1, Ordering::SeqCst);
    }
    /// An immediate stop (SIGTERM, SIGHUP: what a second Ctrl-C asks).
    pub fn stop_now(&self) {
        self.0.fetch_max(2, Ordering::SeqCst);
    }
    /// Whether a clean stop was asked for.
    pub fn requested(&self) -> bool {
        self.0.load(Ordering::SeqCst) >= 1
    }
    /// Whether an immediate stop was asked for.
    pub fn immediate(&self) -> bool {
        self.0.load(Ordering::SeqCst) >= 2
    }
}

/// Where a job stands, for a progress display.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ProgressInfo {
    /// Strokes confirmed drawn.
    pub strokes_done: u32,
    /// Strokes in the job.
    pub strokes: u32,
    /// Job bytes sent.
    pub bytes_sent: u64,
    /// Job bytes in the run.
    pub bytes: u64,
    /// Estimated seconds left (time model, from the confirmed stroke).
    pub remaining_s: f64,
}

/// Receives progress and decides pauses.
pub trait Progress {
    /// Progress changed.
    fn update(&mut self, _info: &ProgressInfo) {}
    /// The job pauses for the operator (`message` says why); return
    /// whether to go on.
    fn pause(&mut self, _message: &str) -> bool {
        true
    }
    /// Something worth telling the user.
    fn note(&mut self, _message: &str) {}
}

/// A [`Progress`] that shows nothing and goes on at pauses.
#[derive(Debug, Default)]
pub struct Silent;
impl Progress for Silent {}

/// How far beyond the last stroke confirmed drawn the sender may lower
/// the pen: what a fault can cost in strokes drawn twice, against how far
/// ahead of the device a slow line can keep.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Lookahead {
    /// At most this many strokes beyond the last one confirmed drawn. 0:
    /// the pen goes down for a stroke only when the one before is
    /// confirmed drawn, so a fault redraws at most the stroke in flight.
    Strokes(u32),
    /// One stroke beyond the last confirmed (as `Strokes(1)`), and more
    /// while the bytes sent past the last confirmed sync point fit in twice
    /// the device's buffer (the default): what the device holds, and as
    /// much again that it may have drawn since it last confirmed one. On a
    /// slow line the device's buffer stays full across short strokes, and a
    /// fault redraws no more than two buffers' worth.
    #[default]
    Buffer,
}

impl Lookahead {
    /// Whether stroke `s`, whose first pen-down is `unconfirmed` bytes past
    /// the last confirmed sync point, may be lowered with `done` strokes
    /// confirmed, on a device buffer of `buffer` bytes.
    pub fn allows(self, s: u32, done: u32, unconfirmed: usize, buffer: usize) -> bool {
        match self {
            Lookahead::Strokes(n) => s <= done.saturating_add(n),
            Lookahead::Buffer => {
                s <= done.saturating_add(1) || unconfirmed <= buffer.saturating_mul(2)
            }
        }
    }
}

impl std::fmt::Display for Lookahead {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Lookahead::Strokes(n) => write!(f, "{n}"),
            Lookahead::Buffer => f.write_str("buffer"),
        }
    }
}

impl std::str::FromStr for Lookahead {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        if s.eq_ignore_ascii_case("buffer") {
            return Ok(Lookahead::Buffer);
        }
        s.parse().map(Lookahead::Strokes).map_err(|_| {
            format!("'{s}' is not a lookahead: give a number of strokes (0, 1, 2 …) or 'buffer'")
        })
    }
}

/// How to stream.
#[derive(Debug, Clone)]
pub struct StreamOptions {
    /// How long the device may stay silent while a reply is due.
    pub timeout: Duration,
    /// Grbl: send `$X` when the controller is in alarm at start.
    pub unlock: bool,
    /// HP-GL handshake (G-code devices use their own).
    pub hpgl_handshake: HpglHandshake,
    /// Where to keep the journal (none: no journal).
    pub journal: Option<PathBuf>,
    /// What stores it there (none: the file, [`FileStore`](super::journal_writer::FileStore)).
    pub journal_store: Option<StoreMaker>,
    /// How far beyond the last confirmed stroke the pen may be lowered
    /// (default [`Lookahead::Buffer`]).
    pub lookahead: Lookahead,
    /// Estimated plot seconds before each command (for the remaining
    /// time), if known.
    pub time_before: Option<Vec<f64>>,
}

impl Default for StreamOptions {
    fn default() -> Self {
        StreamOptions {
            timeout: Duration::from_secs(10),
            unlock: false,
            hpgl_handshake: HpglHandshake::Query,
            journal: None,
            journal_store: None,
            lookahead: Lookahead::Buffer,
            time_before: None,
        }
    }
}

/// A finished run.
#[derive(Debug, Clone, PartialEq)]
pub struct StreamReport {
    /// Bytes written to the port (preamble, sync points and queries included).
    pub bytes_sent: u64,
    /// Job bytes sent.
    pub job_bytes: u64,
    /// Wall time.
    pub elapsed_s: f64,
    /// Strokes drawn in this run.
    pub strokes: u32,
}

/// A run that stopped before the end: why, and the progress saved.
#[derive(Debug)]
pub struct Stopped {
    /// What happened.
    pub error: LinkError,
    /// The progress known drawn (saved to the journal when there is one).
    pub journal: Journal,
    /// Whether the journal file was written.
    pub saved: bool,
}

/// The driver for `profile`.
pub(crate) fn driver_for(
    profile: &DeviceProfile,
    opts: &StreamOptions,
    cancel: &CancelToken,
) -> Box<dyn Driver> {
    match profile.machine {
        Machine::Hpgl(_) => Box::new(Hpgl::new(
            opts.hpgl_handshake,
            profile.serial.buffer_bytes,
            cancel.clone(),
        )),
        Machine::Marlin(_) => Box::new(Marlin::new(
            profile.serial.buffer_bytes,
            profile.serial.baud,
            cancel.clone(),
        )),
        Machine::Grbl(_) => Box::new(Grbl::new(
            profile.serial.buffer_bytes,
            opts.unlock,
            cancel.clone(),
        )),
    }
}

/// Strokes fully drawn before each command index (0..=len).
pub fn strokes_before(job: &Job) -> Vec<u32> {
    let mut v = vec![job.strokes; job.commands.len() + 1];
    let mut next = job.strokes;
    for i in (0..job.commands.len()).rev() {
        if let Some(s) = job.commands[i].stroke {
            next = next.min(s);
        }
        v[i] = next;
    }
    v
}

/// What one run streams: the job, the device it is for, where the run
/// starts, and the progress known so far.
#[derive(Debug, Clone)]
pub struct JobRun<'a> {
    /// The job.
    pub job: &'a Job,
    /// The device it was written for.
    pub profile: &'a DeviceProfile,
    /// Where the run starts and what it sends first.
    pub plan: &'a Plan,
    /// The progress so far (fresh, or loaded for a resume).
    pub journal: Journal,
}

/// How long the sender waits for the journal writer at a time before it
/// reads the device's replies again.
const STORE_WAIT: Duration = Duration::from_millis(5);

/// The operator's side of a run: who sees progress and decides pauses,
/// and the interrupt requests.
pub struct Operator<'a> {
    /// Receives progress and decides pauses.
    pub progress: &'a mut dyn Progress,
    /// Interrupt requests.
    pub cancel: &'a CancelToken,
}

/// Stream `run` over `io`, as `opts` say, reporting to `operator`.
pub fn stream_job(
    io: &mut Io,
    run: JobRun<'_>,
    opts: &StreamOptions,
    operator: Operator<'_>,
) -> Result<StreamReport, Box<Stopped>> {
    let JobRun {
        job,
        profile,
        plan,
        journal,
    } = run;
    let Operator { progress, cancel } = operator;
    let t0 = Instant::now();
    let before = strokes_before(job);
    // A pause's bytes (`M0`) are for files: the link does not send them.
    let total_bytes: u64 = job.commands[plan.start..]
        .iter()
        .filter(|c| !matches!(c.kind, CommandKind::Pause | CommandKind::ChangePen { .. }))
        .map(|c| c.len as u64)
        .sum();
    let first_stroke = before[plan.start];
    let mut s = Sender {
        io,
        driver: driver_for(profile, opts, cancel),
        buffer: profile.serial.buffer_bytes,
        job,
        before,
        journal,
        done: Vec::new(),
        opts,
        sent_bytes: 0,
        total_bytes,
        progress,
        writer: None,
        first_saved: 0,
        first_command: 0,
        profile_pens: profile.pens,
    };
    // The journal must be writable before anything moves; after that it is
    // written off the streaming path.
    if let Err(e) = s.save_now() {
        return Err(Box::new(Stopped {
            error: e,
            journal: s.journal,
            saved: false,
        }));
    }
    s.first_saved = s.journal.strokes_done;
    s.first_command = s.journal.next_command;
    s.writer = opts.journal.as_deref().map(|p| match &opts.journal_store {
        Some(m) => JournalWriter::spawn(m.make(p), p),
        None => JournalWriter::to_file(p),
    });
    let pen_up: Vec<u8> = job
        .commands
        .iter()
        .filter(|c| c.kind == CommandKind::PenUp)
        .take_while(|_| true)
        .take(3)
        .flat_map(|c| job.command_bytes(c).to_vec())
        .collect();
    match s.run(plan, cancel) {
        Ok(()) => {
            s.journal.next_command = job.commands.len();
            s.journal.strokes_done = job.strokes;
            s.journal.complete = true;
            s.journal.stopped.clear();
            if let Err(e) = s.close_writer().and_then(|()| s.save_now()) {
                return Err(s.stop(e));
            }
            s.progress.update(&ProgressInfo {
                strokes_done: job.strokes,
                strokes: job.strokes,
                bytes_sent: s.sent_bytes,
                bytes: total_bytes,
                remaining_s: 0.0,
            });
            Ok(StreamReport {
                bytes_sent: s.io.sent,
                job_bytes: s.sent_bytes,
                elapsed_s: t0.elapsed().as_secs_f64(),
                strokes: job.strokes - first_stroke,
            })
        }
        Err(LinkError::Cancelled { immediate: false }) => {
            let error = match s.clean_stop() {
                Err(e @ LinkError::Cancelled { immediate: true }) => {
                    s.driver.abort(s.io, &pen_up);
                    e
                }
                Err(e) => e,
                Ok(()) => LinkError::Cancelled { immediate: false },
            };
            Err(s.stop(error))
        }
        Err(e) => {
            // Stop the device now unless it is gone or reset itself: what it
            // still holds would be drawn past the journal.
            if matches!(
                e,
                LinkError::Cancelled { immediate: true }
                    | LinkError::Garbage(_)
                    | LinkError::Device { .. }
                    | LinkError::Timeout { .. }
                    | LinkError::Stalled { .. }
                    | LinkError::Journal { .. }
            ) {
                s.driver.abort(s.io, &pen_up);
            }
            Err(s.stop(e))
        }
    }
}

/// The sender's state during one run.
struct Sender<'a> {
    io: &'a mut Io,
    driver: Box<dyn Driver>,
    /// The device's receive buffer, in bytes (for [`Lookahead::Buffer`]).
    buffer: usize,
    job: &'a Job,
    /// Strokes fully drawn before each command index.
    before: Vec<u32>,
    journal: Journal,
    /// Sync tags confirmed and not yet applied to the journal.
    done: Vec<usize>,
    opts: &'a StreamOptions,
    sent_bytes: u64,
    total_bytes: u64,
    /// Receives progress and notes, decides pauses.
    progress: &'a mut dyn Progress,
    /// Writes the journal while the job streams.
    writer: Option<JournalWriter>,
    /// Strokes drawn, and the command reached, in the journal written
    /// before the run.
    first_saved: u32,
    first_command: usize,
    /// The device's pen stalls (a pen change names the stall when > 1).
    profile_pens: u32,
}

impl Sender<'_> {
    /// Write the journal where the options say, now.
    fn save_now(&self) -> Result<(), LinkError> {
        match (&self.opts.journal, &self.opts.journal_store) {
            (Some(p), Some(m)) => m.make(p).store(&self.journal),
            (Some(p), None) => self.journal.save(p),
            (None, _) => Ok(()),
        }
    }

    /// Hand the progress to the journal writer (it never waits for the
    /// disk); fails when an earlier write failed.
    fn save(&self) -> Result<(), LinkError> {
        match &self.writer {
            Some(w) => w.submit(&self.journal),
            None => self.save_now(),
        }
    }

    /// Strokes confirmed drawn and known so on disk, and the command they
    /// reach: the journal's own progress, or the one last written when a
    /// writer keeps it.
    fn durable(&self) -> (u32, usize) {
        let now = (self.journal.strokes_done, self.journal.next_command);
        match &self.writer {
            Some(w) => match w.saved() {
                Some(j) => (now.0.min(j.strokes_done), now.1.min(j.next_command)),
                None => (now.0.min(self.first_saved), now.1.min(self.first_command)),
            },
            None => now,
        }
    }

    /// Whether stroke `s`, its pen first lowered by command `i`, may go:
    /// the lookahead against `(done, at)`, strokes confirmed and the command
    /// they reach.
    fn may_lower(&self, s: u32, i: usize, (done, at): (u32, usize)) -> bool {
        let start = |k: usize| {
            self.job
                .commands
                .get(k)
                .map_or(self.job.bytes.len(), |c| c.start)
        };
        let unconfirmed = start(i).saturating_sub(start(at));
        self.opts
            .lookahead
            .allows(s, done, unconfirmed, self.buffer)
    }

    /// Fail as soon as a journal write has failed.
    fn check_writer(&self) -> Result<(), LinkError> {
        self.writer.as_ref().map_or(Ok(()), JournalWriter::check)
    }

    /// Let the writer finish what it holds and end it.
    fn close_writer(&mut self) -> Result<(), LinkError> {
        match self.writer.take() {
            Some(w) => w.close(),
            None => Ok(()),
        }
    }

    /// The run stopped with `error`: record why, save what is known drawn.
    fn stop(mut self, error: LinkError) -> Box<Stopped> {
        // The writer first, so that nothing older lands after this.
        let _ = self.close_writer();
        self.journal.stopped = error.to_string();
        let saved = match &self.opts.journal {
            Some(p) => self.journal.save(p).is_ok(),
            None => false,
        };
        Box::new(Stopped {
            error,
            journal: self.journal,
            saved,
        })
    }

    /// Estimated seconds left from command `i`.
    fn remaining(&self, i: usize) -> f64 {
        self.opts
            .time_before
            .as_ref()
            .and_then(|t| Some(t.last()? - t.get(i)?))
            .unwrap_or(f64::NAN)
    }

    /// Read replies (waiting a little for one with `wait`) and apply the
    /// confirmed sync points to the journal.
    fn poll(&mut self, wait: Wait) -> Result<(), LinkError> {
        let polled = self.driver.poll(self.io, &mut self.done, wait);
        for note in self.driver.take_notes() {
            self.progress.note(&note);
        }
        polled?;
        if confirm(&mut self.done, &mut self.journal, &self.before) {
            self.save()?;
        }
        self.check_writer()
    }

    /// Wait until every sync point sent is confirmed.
    fn drain(&mut self) -> Result<(), LinkError> {
        let mut reported = self.journal.next_command;
        loop {
            self.poll(Wait::ForReply)?;
            self.report(&mut reported);
            if self.driver.pending() == 0 && self.done.is_empty() {
                return Ok(());
            }
        }
    }

    /// Tell the progress when the confirmed command has moved on from
    /// `reported`.
    fn report(&mut self, reported: &mut usize) {
        if self.journal.next_command != *reported {
            *reported = self.journal.next_command;
            self.progress.update(&ProgressInfo {
                strokes_done: self.journal.strokes_done,
                strokes: self.job.strokes,
                bytes_sent: self.sent_bytes,
                bytes: self.total_bytes,
                remaining_s: self.remaining(self.journal.next_command),
            });
        }
    }

    /// The whole run from `plan`: preamble, every command with a sync point
    /// before each stroke, pauses, and the final sync.
    fn run(&mut self, plan: &Plan, cancel: &CancelToken) -> Result<(), LinkError> {
        let job = self.job;
        self.driver.start(self.io)?;
        // Resumed past a pen change: the pen of that colour must be in.
        if let Some((colour, pen)) = super::resume::pen_due(job, plan.start) {
            let stall = (self.profile_pens > 1).then_some(pen);
            let ask = format!("{} (the job resumes with it)", pen_prompt(colour, stall));
            if !self.progress.pause(&ask) {
                return Err(LinkError::Cancelled { immediate: false });
            }
        }
        for p in &plan.preamble {
            self.driver.send(self.io, p)?;
        }
        let mut i = plan.start;
        let mut reported = self.journal.next_command;
        // The start of the stroke being sent, and what the last sync point
        // placed confirms.
        let mut stroke_start = plan.start;
        let mut synced = plan.start;
        while i < job.commands.len() {
            let c = job.commands[i];
            let boundary = c.kind == CommandKind::Travel && i > plan.start;
            if boundary {
                stroke_start = i;
            }
            // A sync point offered before the command ([`Driver::offer_sync`]:
            // the driver places them where they cost the line nothing); the
            // lookahead below asks for one when it needs it. A sync confirms
            // all strokes before `stroke_start`.
            if i > plan.start
                && !matches!(
                    c.kind,
                    CommandKind::Sync | CommandKind::Pause | CommandKind::ChangePen { .. }
                )
                && self.driver.offer_sync(self.io, stroke_start, boundary)?
            {
                synced = stroke_start;
            }
            if boundary && cancel.requested() {
                // A clean stop: what is sent is confirmed up to here.
                if synced != i {
                    self.driver.sync(self.io, i)?;
                }
                return Err(LinkError::Cancelled { immediate: false });
            }
            let first_down = c.kind == CommandKind::PenDown
                && (i == 0 || job.commands[i - 1].kind != CommandKind::PenDown);
            if first_down && let Some(s) = c.stroke {
                // Lower the pen for stroke s only once the lookahead allows
                // it against what is confirmed drawn and known drawn on
                // disk: the journal's write is hidden behind the strokes in
                // flight, and a failed write still redraws no more than a
                // fault on the line does.
                while !self.may_lower(s, i, self.durable()) {
                    let confirmed = (self.journal.strokes_done, self.journal.next_command);
                    if let Some(w) = &self.writer
                        && self.may_lower(s, i, confirmed)
                    {
                        // Confirmed, and only the disk is behind: wait for
                        // the writer, not for a reply that is not due.
                        w.wait_stored(STORE_WAIT);
                        self.check_writer()?;
                        continue;
                    }
                    if self.driver.pending() == 0 && synced < stroke_start {
                        // Nothing pending confirms the strokes before this
                        // one: a sync point for them (tagged with the
                        // stroke's start, where a resume begins).
                        self.driver.sync(self.io, stroke_start)?;
                        synced = stroke_start;
                    }
                    self.poll(Wait::ForReply)?;
                }
            }
            match c.kind {
                CommandKind::Sync => self.driver.sync(self.io, i + 1)?,
                CommandKind::Pause => {
                    self.driver.sync(self.io, i + 1)?;
                    self.drain()?;
                    if !self.progress.pause(&pause_prompt(job, &c)) {
                        return Err(LinkError::Cancelled { immediate: false });
                    }
                }
                // The host asks for the pen itself: its `M0` is for files.
                CommandKind::ChangePen { colour, pen } => {
                    self.driver.sync(self.io, i + 1)?;
                    self.drain()?;
                    let stall = (self.profile_pens > 1).then_some(pen);
                    if !self.progress.pause(&pen_prompt(colour, stall)) {
                        return Err(LinkError::Cancelled { immediate: false });
                    }
                }
                _ => {
                    self.driver.send(self.io, job.command_bytes(&c))?;
                    self.sent_bytes += c.len as u64;
                }
            }
            self.poll(Wait::ArrivedOnly)?;
            self.report(&mut reported);
            i += 1;
        }
        self.driver.sync(self.io, job.commands.len())?;
        self.drain()?;
        self.driver.finish(self.io)
    }

    /// Clean stop: everything sent is a whole number of strokes; let it
    /// finish, lift the pen and park (the sheet's end commands).
    fn clean_stop(&mut self) -> Result<(), LinkError> {
        let job = self.job;
        let end = job
            .sheets
            .iter()
            .find(|r| r.contains(&self.journal.next_command))
            .map(|r| r.end)
            .unwrap_or(job.commands.len());
        let tail: Vec<usize> = (0..end)
            .rev()
            .take_while(|&k| job.commands[k].kind == CommandKind::End)
            .collect();
        let mut tag = None;
        // The pending syncs first, so the journal is as late as can be.
        self.drain()?;
        let lift = crate::protocol::before_park(job.protocol);
        if !lift.is_empty() {
            self.driver.send(self.io, lift)?;
        }
        for &k in tail.iter().rev() {
            self.driver
                .send(self.io, job.command_bytes(&job.commands[k]))?;
            tag = Some(k);
        }
        if tag.is_some() {
            self.driver.sync(self.io, usize::MAX)?;
            while self.driver.pending() > 0 {
                self.driver.poll(self.io, &mut self.done, Wait::ForReply)?;
                self.done.retain(|&t| t != usize::MAX);
            }
        }
        Ok(())
    }
}

/// What the operator is asked at a pen change (the pen is up and parked):
/// on a carousel, which stall the pen goes in.
pub fn pen_prompt(colour: crate::colour::Rgb, stall: Option<u32>) -> String {
    match stall {
        Some(s) => format!("put the {colour} pen in stall {s}"),
        None => format!("put in the {colour} pen"),
    }
}

/// What the operator is asked at a pause: what the file's own comment on
/// its `M0` says (`M0 ; put in the #c82828 pen`), else to change the paper
/// or pen.
fn pause_prompt(job: &Job, c: &crate::device::Command) -> String {
    match job.protocol {
        crate::device::Protocol::Gcode => crate::protocol::gcode::comment(job.command_bytes(c)),
        crate::device::Protocol::Hpgl => None,
    }
    .map_or_else(
        || "change the paper (or pen), then continue".to_string(),
        |said| format!("{said} (the file pauses here), then continue"),
    )
}

/// Apply confirmed sync tags to the journal; returns whether anything
/// changed (then the journal is to be saved).
fn confirm(done: &mut Vec<usize>, journal: &mut Journal, before: &[u32]) -> bool {
    let mut changed = false;
    for t in done.drain(..) {
        if t == usize::MAX || t < journal.next_command {
            continue;
        }
        journal.next_command = t;
        journal.strokes_done = before[t.min(before.len() - 1)];
        changed = true;
    }
    changed
}

#[cfg(test)]
mod tests {
    use super::Lookahead;

    #[test]
    fn lookahead_reads_a_stroke_count_or_buffer() {
        assert_eq!("0".parse(), Ok(Lookahead::Strokes(0)));
        assert_eq!("3".parse(), Ok(Lookahead::Strokes(3)));
        assert_eq!("Buffer".parse(), Ok(Lookahead::Buffer));
        let e = "-1".parse::<Lookahead>().unwrap_err();
        assert!(
            e.contains("'-1' is not a lookahead") && e.contains("'buffer'"),
            "{e}"
        );
        assert!("".parse::<Lookahead>().is_err());
        for la in [Lookahead::Strokes(2), Lookahead::Buffer] {
            assert_eq!(la.to_string().parse(), Ok(la));
        }
    }

    #[test]
    fn a_stroke_count_bounds_the_strokes_only() {
        let la = Lookahead::Strokes(1);
        // Stroke 5 with 4 confirmed: one beyond, whatever the bytes.
        assert!(la.allows(5, 4, 1 << 20, 1024));
        assert!(!la.allows(6, 4, 0, 1024));
        assert!(Lookahead::Strokes(0).allows(4, 4, 0, 1024));
        assert!(!Lookahead::Strokes(0).allows(5, 4, 0, 1024));
    }

    #[test]
    fn buffer_allows_one_stroke_and_what_fits_in_two_buffers() {
        let la = Lookahead::Buffer;
        // One stroke beyond the confirmed one, however long it is.
        assert!(la.allows(5, 4, 1 << 20, 1024));
        // More while the unconfirmed bytes fit in twice the buffer.
        assert!(la.allows(9, 4, 2048, 1024));
        assert!(!la.allows(9, 4, 2049, 1024));
        // A 128-byte Grbl buffer: many short strokes, never 257 bytes.
        assert!(la.allows(40, 0, 256, 128));
        assert!(!la.allows(40, 0, 257, 128));
    }
}
