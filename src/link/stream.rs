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
    /// Strokes that may be lowered beyond the last confirmed one. 0: the
    /// pen goes down for a stroke only when the one before is confirmed
    /// drawn, so a fault redraws at most the stroke in flight; 1 (the
    /// default): the next stroke is queued while one is drawn (no idle time
    /// between strokes; a fault may redraw two).
    pub lookahead: u32,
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
            lookahead: 1,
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
    /// Strokes drawn in the journal written before the run.
    first_saved: u32,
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

    /// Strokes the journal on disk says are drawn.
    fn durable_done(&self) -> u32 {
        match &self.writer {
            Some(w) => w.saved().map_or(self.first_saved, |j| j.strokes_done),
            None => self.journal.strokes_done,
        }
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
        loop {
            self.poll(Wait::ForReply)?;
            if self.driver.pending() == 0 && self.done.is_empty() {
                return Ok(());
            }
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
        while i < job.commands.len() {
            let c = job.commands[i];
            let boundary = c.kind == CommandKind::Travel && i > plan.start;
            if boundary {
                self.driver.sync(self.io, i)?;
                if cancel.requested() {
                    return Err(LinkError::Cancelled { immediate: false });
                }
            }
            let first_down = c.kind == CommandKind::PenDown
                && (i == 0 || job.commands[i - 1].kind != CommandKind::PenDown);
            if first_down && let Some(s) = c.stroke {
                // Lower the pen for stroke s only once all but `lookahead`
                // of the strokes before it are confirmed drawn, and known
                // drawn on disk: the journal's write is hidden behind the
                // stroke in flight, and a failed write still redraws no
                // more than a fault on the line does.
                while s > self.journal.strokes_done.min(self.durable_done()) + self.opts.lookahead {
                    self.poll(Wait::ForReply)?;
                }
            }
            match c.kind {
                CommandKind::Sync => self.driver.sync(self.io, i + 1)?,
                CommandKind::Pause => {
                    self.driver.sync(self.io, i + 1)?;
                    self.drain()?;
                    if !self
                        .progress
                        .pause("change the paper (or pen), then continue")
                    {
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
            if self.journal.next_command != reported {
                reported = self.journal.next_command;
                self.progress.update(&ProgressInfo {
                    strokes_done: self.journal.strokes_done,
                    strokes: job.strokes,
                    bytes_sent: self.sent_bytes,
                    bytes: self.total_bytes,
                    remaining_s: self.remaining(self.journal.next_command),
                });
            }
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
