//! One job on one port, as `ovoid plot` and `ovoid send` run it: the
//! journal (fresh, or loaded and checked against the job for a resume),
//! the resume plan, the serial settings the HP-GL handshake needs, the
//! port, and the stream with its time estimate.
//!
//! A [`Session`] holds the job's progress; [`Session::connect`] opens the
//! port and gives a [`Connected`] session, whose [`Connected::stream`]
//! sends the job.

use std::path::{Path, PathBuf};
use std::time::Duration;

use super::error::LinkError;
use super::hpgl::HpglHandshake;
use super::journal::Journal;
use super::resume::{Plan, plan_resume};
use super::stream::{
    CancelToken, JobRun, Lookahead, Operator, Progress, Stopped, StreamOptions, StreamReport,
    stream_job,
};
use super::transport::{Io, OpenOptions, open};
use crate::device::{DeviceProfile, FlowControl, Handshake, Job, Protocol, Serial};
use crate::sim::time_before;

/// How to reach the device and stream to it.
#[derive(Debug, Clone, PartialEq)]
pub struct SessionOptions {
    /// Baud rate (`None`: the profile's).
    pub baud: Option<u32>,
    /// Pulse DTR on open to reset the device; by default DTR is left alone.
    pub reset: bool,
    /// How long the device may stay silent while a reply is due.
    pub timeout: Duration,
    /// Grbl: send `$X` when the controller is in alarm at start.
    pub unlock: bool,
    /// HP-GL handshake; it also sets the port's flow control. `None`: the
    /// profile's ([`profile_handshake`]); G-code devices use their own.
    pub hpgl_handshake: Option<HpglHandshake>,
    /// How far beyond the last stroke confirmed drawn the pen may go down
    /// ([`StreamOptions::lookahead`]).
    pub lookahead: Lookahead,
}

impl Default for SessionOptions {
    fn default() -> Self {
        let stream = StreamOptions::default();
        SessionOptions {
            baud: None,
            reset: false,
            timeout: stream.timeout,
            unlock: stream.unlock,
            hpgl_handshake: None,
            lookahead: stream.lookahead,
        }
    }
}

/// One job for one device, with its progress: where a run starts and the
/// journal it keeps.
///
/// ```
/// use ovoid::device::{DeviceRegistry, JobOptions};
/// use ovoid::link::{CancelToken, Session, SessionOptions, Silent};
/// use ovoid::render::{self, RenderOptions};
/// use ovoid::simdev::{SimDevice, SimOptions};
///
/// let deck = ovoid::deck::parse_str(
///     "ellipsoid ball 20 20 20\nview 0 0 300\nshift 0 0 300\ndraw\n",
///     "ball.deck",
///     &ovoid::deck::MemoryLoader::new(),
/// )?;
/// let registry = DeviceRegistry::builtin()?;
/// let plotter = registry.get("hp7475a")?;
/// let job = render::device_job(&deck, &RenderOptions::default(), plotter, &JobOptions::default())?.job;
///
/// // A simulated HP 7475A on a pseudo-terminal, a hundred times faster.
/// let device = SimDevice::spawn(plotter, SimOptions { speed: 100.0, ..SimOptions::default() })?;
/// // No journal file here; `Some(path)` keeps one to resume from.
/// let session = Session::new(&job, plotter, None);
/// let report = session
///     .connect(device.path(), SessionOptions::default())?
///     .stream(&mut Silent, &CancelToken::new())
///     .map_err(|stopped| stopped.error)?;
/// assert_eq!(report.strokes, job.strokes);
/// let drawn = device.finish().expect("the device ran");
/// assert!(drawn.executed.len() > 0);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone)]
pub struct Session<'a> {
    job: &'a Job,
    profile: &'a DeviceProfile,
    journal: Journal,
    journal_path: Option<PathBuf>,
    plan: Plan,
}

impl<'a> Session<'a> {
    /// The whole job from its start, with a fresh journal kept at
    /// `journal_path` (none: no journal file).
    pub fn new(job: &'a Job, profile: &'a DeviceProfile, journal_path: Option<PathBuf>) -> Self {
        Session {
            job,
            profile,
            journal: Journal::new(job, &profile.name),
            journal_path,
            plan: Plan::full(),
        }
    }

    /// The rest of the job recorded in the journal at `journal_path`: the
    /// journal loaded, checked to be this job's on this device, and the
    /// run planned from its checkpoint. Progress is kept in the same file.
    pub fn resume(
        job: &'a Job,
        profile: &'a DeviceProfile,
        journal_path: PathBuf,
    ) -> Result<Self, LinkError> {
        let journal = Journal::load(&journal_path)?;
        journal.check_matches(job, &profile.name, &journal_path)?;
        let plan = plan_resume(job, journal.next_command);
        Ok(Session {
            job,
            profile,
            journal,
            journal_path: Some(journal_path),
            plan,
        })
    }

    /// Where the run starts and what it sends first.
    pub fn plan(&self) -> &Plan {
        &self.plan
    }

    /// The progress known so far.
    pub fn journal(&self) -> &Journal {
        &self.journal
    }

    /// Where the journal is kept, if anywhere.
    pub fn journal_path(&self) -> Option<&Path> {
        self.journal_path.as_deref()
    }

    /// Open `port` with the profile's framing, the flow control the
    /// handshake needs and `opts`.
    pub fn connect(self, port: &str, opts: SessionOptions) -> Result<Connected<'a>, LinkError> {
        let handshake = opts
            .hpgl_handshake
            .or_else(|| profile_handshake(self.profile))
            .unwrap_or(HpglHandshake::Query);
        let serial = serial_for(self.profile, handshake);
        let mut oo = OpenOptions::from_serial(&serial, opts.baud);
        oo.reset = opts.reset;
        let io = Io::new(open(port, &serial, &oo)?, opts.timeout);
        let stream = StreamOptions {
            timeout: opts.timeout,
            unlock: opts.unlock,
            hpgl_handshake: handshake,
            journal: self.journal_path.clone(),
            journal_store: None,
            lookahead: opts.lookahead,
            time_before: None,
        };
        Ok(Connected {
            session: self,
            io,
            stream,
        })
    }
}

/// A [`Session`] with its port open.
pub struct Connected<'a> {
    session: Session<'a>,
    io: Io,
    stream: StreamOptions,
}

impl Connected<'_> {
    /// The HP-GL handshake in use (`None` on a G-code device).
    pub fn hpgl_handshake(&self) -> Option<HpglHandshake> {
        (self.session.profile.protocol() == Protocol::Hpgl).then_some(self.stream.hpgl_handshake)
    }

    /// Stream the job from the session's plan, keeping the journal, with
    /// the time model's estimate of the time left ([`time_before`]).
    pub fn stream(
        mut self,
        progress: &mut dyn Progress,
        cancel: &CancelToken,
    ) -> Result<StreamReport, Box<Stopped>> {
        let s = self.session;
        self.stream.time_before = Some(time_before(s.job, s.profile));
        stream_job(
            &mut self.io,
            JobRun {
                job: s.job,
                profile: s.profile,
                plan: &s.plan,
                journal: s.journal,
            },
            &self.stream,
            Operator { progress, cancel },
        )
    }
}

/// The HP-GL handshake the profile names (`serial.handshake`), the default
/// of every link to it; `None` for a G-code device, which has its own.
pub fn profile_handshake(profile: &DeviceProfile) -> Option<HpglHandshake> {
    match profile.serial.handshake {
        Handshake::Query => Some(HpglHandshake::Query),
        Handshake::XonXoff => Some(HpglHandshake::XonXoff),
        Handshake::EnqAck => Some(HpglHandshake::EnqAck),
        Handshake::Hardwire => Some(HpglHandshake::Hardwire),
        Handshake::SendResponse | Handshake::CharCount => None,
    }
}

/// The profile's serial settings with the port's flow control for the
/// HP-GL handshake (Xon/Xoff: software, hardwire: hardware, else none);
/// G-code devices keep the profile's.
pub fn serial_for(profile: &DeviceProfile, handshake: HpglHandshake) -> Serial {
    let mut serial = profile.serial.clone();
    if profile.protocol() == Protocol::Hpgl {
        serial.flow_control = match handshake {
            HpglHandshake::XonXoff => FlowControl::Software,
            HpglHandshake::Hardwire => FlowControl::Hardware,
            _ => FlowControl::None,
        };
    }
    serial
}
