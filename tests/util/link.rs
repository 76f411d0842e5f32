//! Shared helpers for the link tests: jobs from decks, a simulated device
//! on a pty, and an independent comparison of drawings.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::time::Duration;

use glam::DVec2;
use ovoid::device::{DeviceProfile, Job};
use ovoid::link::{
    CancelToken, HpglHandshake, Io, JobRun, Journal, OpenOptions, Operator, Plan, Progress,
    ProgressInfo, Silent, Stopped, StreamOptions, StreamReport, open, stream_job,
};
use ovoid::render::{self, Layout, RenderOptions};
use ovoid::simdev::{Faults, SimDevice, SimOptions, SimResult};

use super::clipped;

/// The job for `deck` on `profile`: every frame as a layer of one sheet
/// (`frames` limits how many), fitted and clipped to the device, as
/// `ovoid plot --layers --margin 15 --clip` makes it.
pub fn deck_job(deck: &Path, profile: &DeviceProfile, frames: Option<u32>) -> Job {
    let d = ovoid::deck::parse_file(deck).expect("deck parses");
    let opts = RenderOptions {
        layout: Layout::Layers,
        margin: 15.0,
        frames: frames.map(|n| ovoid::render::FrameRange {
            first: 1,
            last: Some(n as usize),
        }),
        ..RenderOptions::default()
    };
    render::device_job(&d, &opts, profile, &clipped())
        .expect("job")
        .job
}

/// A drawing as comparable strokes: (sheet, pen, points rounded to 1e-6).
pub type Strokes = Vec<(u32, u32, Vec<(i64, i64)>)>;

/// The strokes of a simulator record.
pub fn strokes(r: &ovoid::sim::MotionRecord) -> Strokes {
    let q = |p: &DVec2| ((p.x * 1e6).round() as i64, (p.y * 1e6).round() as i64);
    r.strokes
        .iter()
        .filter(|s| s.points.len() > 1)
        .map(|s| (s.sheet, s.pen, s.points.iter().map(q).collect()))
        .collect()
}

/// The expected drawing: the simulator run on the job's bytes directly.
pub fn expected(job: &Job, profile: &DeviceProfile) -> Strokes {
    strokes(&ovoid::sim::simulate(job.stream_bytes(), profile).record)
}

/// One run: spawn the device, stream `plan` of `job`, return both sides.
pub fn run(
    job: &Job,
    profile: &DeviceProfile,
    sim: SimOptions,
    stream: &StreamOptions,
    plan: &Plan,
    journal: Journal,
) -> (Result<StreamReport, Box<Stopped>>, SimResult) {
    run_with(
        job,
        profile,
        sim,
        stream,
        plan,
        journal,
        &mut Silent,
        &CancelToken::new(),
    )
}

/// The whole job from its start, with a fresh journal (kept where `stream`
/// says).
pub fn run_fresh(
    job: &Job,
    profile: &DeviceProfile,
    sim: SimOptions,
    stream: &StreamOptions,
) -> (Result<StreamReport, Box<Stopped>>, SimResult) {
    run(
        job,
        profile,
        sim,
        stream,
        &Plan::full(),
        Journal::new(job, &profile.name),
    )
}

/// The resume of a stopped job from its journal `j` (as `--resume` does),
/// with no faults: it must finish (`what` names the case if not). Returns
/// the device side.
pub fn resume(
    job: &Job,
    profile: &DeviceProfile,
    speed: f64,
    stream: &StreamOptions,
    j: Journal,
    what: &str,
) -> SimResult {
    let plan = ovoid::link::plan_resume(job, j.next_command);
    let (r, d) = run(
        job,
        profile,
        sim_opts(speed, Faults::default()),
        stream,
        &plan,
        j,
    );
    r.unwrap_or_else(|s| panic!("{what}: resume: {}", s.error));
    d
}

/// [`run`] with a progress receiver and a cancel token.
#[allow(clippy::too_many_arguments)]
pub fn run_with(
    job: &Job,
    profile: &DeviceProfile,
    sim: SimOptions,
    stream: &StreamOptions,
    plan: &Plan,
    journal: Journal,
    progress: &mut dyn Progress,
    cancel: &CancelToken,
) -> (Result<StreamReport, Box<Stopped>>, SimResult) {
    let _watchdog = Watchdog::start(WATCHDOG);
    let dev = SimDevice::spawn(profile, sim).expect("pty");
    let serial = ovoid::link::session::serial_for(profile, stream.hpgl_handshake);
    let port = open(
        dev.path(),
        &serial,
        &OpenOptions::from_serial(&serial, None),
    )
    .expect("open");
    let mut io = Io::new(port, stream.timeout);
    let r = stream_job(
        &mut io,
        JobRun {
            job,
            profile,
            plan,
            journal,
        },
        stream,
        Operator { progress, cancel },
    );
    drop(io);
    let res = dev.finish().expect("device thread");
    (r, res)
}

/// A progress receiver that runs `act` once, at the first update with at
/// least `at` strokes confirmed and the job not yet done (confirmations may
/// come in batches, so not at a count of updates).
pub struct OnceAt<F: FnMut()> {
    at: u32,
    act: Option<F>,
}

impl<F: FnMut()> OnceAt<F> {
    /// Run `act` once `at` strokes are confirmed.
    pub fn new(at: u32, act: F) -> Self {
        OnceAt { at, act: Some(act) }
    }
}

impl<F: FnMut()> Progress for OnceAt<F> {
    fn update(&mut self, info: &ProgressInfo) {
        if info.strokes_done >= self.at
            && info.strokes_done < info.strokes
            && let Some(mut act) = self.act.take()
        {
            act();
        }
    }
}

/// How long one run may take before the test process gives up: a link
/// test must fail, never hang.
pub const WATCHDOG: Duration = Duration::from_secs(240);

/// Ends the test process if it is not dropped in time.
pub struct Watchdog(Option<std::sync::mpsc::Sender<()>>);

impl Watchdog {
    /// Arm for `limit`.
    pub fn start(limit: Duration) -> Self {
        let (tx, rx) = std::sync::mpsc::channel::<()>();
        std::thread::spawn(move || {
            if let Err(std::sync::mpsc::RecvTimeoutError::Timeout) = rx.recv_timeout(limit) {
                eprintln!(
                    "link test run exceeded {limit:?}: a sender or the simulated device hangs"
                );
                std::process::exit(101);
            }
        });
        Watchdog(Some(tx))
    }
}

impl Drop for Watchdog {
    fn drop(&mut self) {
        if let Some(tx) = self.0.take() {
            let _ = tx.send(());
        }
    }
}

/// Stream options for tests.
pub fn stream_opts(handshake: HpglHandshake, journal: Option<PathBuf>) -> StreamOptions {
    StreamOptions {
        timeout: Duration::from_secs(3),
        hpgl_handshake: handshake,
        journal,
        ..StreamOptions::default()
    }
}

/// Sim options at `speed` with `faults`.
pub fn sim_opts(speed: f64, faults: Faults) -> SimOptions {
    SimOptions {
        speed,
        faults,
        ..SimOptions::default()
    }
}

/// [`union_redrawn`] of a stopped run `first` and its resume `second`
/// (no device error): how many strokes both drew.
pub fn resumed_redraws(want: &Strokes, first: &SimResult, second: &SimResult) -> usize {
    union_redrawn(
        want,
        &strokes(&first.report.record),
        &strokes(&second.report.record),
        false,
    )
}

/// Check `a ∪ b` against `want`: every wanted stroke drawn whole in one of
/// the runs, nothing drawn that is not (a prefix of) a wanted stroke, in
/// order; returns how many strokes were drawn in both runs. With
/// `device_error`, a stroke the second run redraws may differ in the first
/// (the device skipped the command it refused).
pub fn union_redrawn(want: &Strokes, a: &Strokes, b: &Strokes, device_error: bool) -> usize {
    // Run a is a prefix of the job (its last stroke maybe cut short); run
    // b is a suffix starting at some stroke k.
    let k = want.len() - b.len();
    assert_eq!(
        &want[k..],
        &b[..],
        "the resumed run must draw the rest of the job exactly"
    );
    assert!(a.len() <= want.len());
    for (i, s) in a.iter().enumerate() {
        let w = &want[i];
        assert_eq!((s.0, s.1), (w.0, w.1), "stroke {i}: sheet/pen");
        if device_error && i >= k {
            continue;
        }
        assert!(
            w.2.starts_with(&s.2),
            "stroke {i} of the first run is not (a prefix of) the job's stroke {i}"
        );
    }
    for (i, s) in a.iter().enumerate().take(k) {
        assert_eq!(s, &want[i], "stroke {i} was cut short and never redrawn");
    }
    assert!(a.len() >= k, "strokes {}..{k} were never drawn", a.len());
    a.len() - k
}
