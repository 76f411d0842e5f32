//! Marlin as the firmware behaves (`queue.cpp`, `MarlinCore.cpp`,
//! `host_actions.cpp`): a board that boots as the port opens, ADVANCED_OK
//! answers, `echo:` and `Error:` lines, host action commands from the
//! printer's own buttons, and room after a resend under line noise.

use std::path::Path;

use crate::util::link::*;
use crate::util::profile;
use ovoid::device::{DeviceProfile, Job};
use ovoid::link::{HpglHandshake, StreamOptions};
use ovoid::simdev::{Faults, SimOptions};

fn job(frames: u32) -> (DeviceProfile, Job) {
    let p = profile("marlin-servo");
    let deck = Path::new(env!("CARGO_MANIFEST_DIR")).join("decks/bow.deck");
    let j = deck_job(&deck, &p, Some(frames));
    (p, j)
}

fn opts() -> StreamOptions {
    stream_opts(HpglHandshake::Query, None)
}

#[test]
fn a_board_that_boots_as_the_port_opens_is_waited_for() {
    let (p, job) = job(1);
    // Slow enough that the boot (half a simulated second) outlasts the
    // link's first bytes, which are lost to it.
    let sim = SimOptions {
        speed: 20.0,
        boot_on_open: true,
        ..SimOptions::default()
    };
    let (r, d) = run_fresh(&job, &p, sim, &opts());
    let rep = r.unwrap_or_else(|s| panic!("{} (fired: {:?})", s.error, d.faults_fired));
    assert!(
        d.faults_fired.iter().any(|f| f.contains("boot on open")),
        "{:?}",
        d.faults_fired
    );
    assert_eq!(rep.strokes, job.strokes);
    assert_eq!(d.overflows, 0);
    assert_eq!(strokes(&d.report.record), expected(&job, &p));
}

/// Collects the notes the link gives the operator.
#[derive(Default)]
struct Notes(Vec<String>);

impl ovoid::link::Progress for Notes {
    fn note(&mut self, message: &str) {
        self.0.push(message.to_string());
    }
}

#[test]
fn advanced_ok_answers_are_counted_by_their_line_numbers() {
    let (p, job) = job(1);
    let n = job.bytes.len() as u64;
    let sim = SimOptions {
        speed: 200.0,
        advanced_ok: true,
        split_replies: true,
        faults: Faults {
            corrupt: vec![n / 4, n / 2, n * 3 / 4],
            ..Faults::default()
        },
        ..SimOptions::default()
    };
    let (r, d) = run_fresh(&job, &p, sim, &opts());
    r.unwrap_or_else(|s| panic!("{}", s.error));
    assert_eq!(d.overflows, 0);
    assert_eq!(strokes(&d.report.record), expected(&job, &p));
}

/// The job with Marlin's buttons pressed at `actions` (byte counts).
fn with_actions(
    job: &Job,
    p: &DeviceProfile,
    actions: Vec<(u64, &str)>,
    so: &StreamOptions,
) -> (
    Result<ovoid::link::StreamReport, Box<ovoid::link::Stopped>>,
    ovoid::simdev::SimResult,
    Vec<String>,
) {
    let sim = SimOptions {
        speed: 200.0,
        faults: Faults {
            host_actions: actions.into_iter().map(|(n, a)| (n, a.into())).collect(),
            ..Faults::default()
        },
        ..SimOptions::default()
    };
    let mut notes = Notes::default();
    let (r, d) = run_with(
        job,
        p,
        sim,
        so,
        &ovoid::link::Plan::full(),
        ovoid::link::Journal::new(job, &p.name),
        &mut notes,
        &ovoid::link::CancelToken::new(),
    );
    (r, d, notes.0)
}

#[test]
fn pause_on_the_printer_waits_past_the_timeout_then_resume_goes_on() {
    let (p, job) = job(1);
    let n = job.bytes.len() as u64;
    let mut so = opts();
    so.timeout = std::time::Duration::from_secs(1);
    let at = n / 3;
    // Resumed only once the link, holding, has kept the line alive for a
    // while: well after the stroke in progress and the window have gone.
    let (r, d, notes) = with_actions(&job, &p, vec![(at, "pause"), (at + 700, "resume")], &so);
    r.unwrap_or_else(|s| panic!("{} (notes: {notes:?})", s.error));
    assert!(notes.iter().any(|m| m.contains("paused")), "{notes:?}");
    assert!(notes.iter().any(|m| m.contains("resumed")), "{notes:?}");
    // While it held it asked Marlin for the temperature to know it is
    // there (the pause outlasted the timeout).
    let asked = String::from_utf8_lossy(&d.executed)
        .lines()
        .filter(|l| l.trim() == "M105")
        .count();
    assert!(asked >= 2, "{asked} M105 while paused");
    assert_eq!(d.overflows, 0);
    assert_eq!(strokes(&d.report.record), expected(&job, &p));
}

#[test]
fn cancel_on_the_printer_stops_as_an_interrupt_does_and_resumes() {
    let p = profile("marlin-servo");
    let deck = Path::new(env!("CARGO_MANIFEST_DIR")).join("decks/wave.deck");
    let job = deck_job(&deck, &p, Some(2));
    let want = expected(&job, &p);
    let dir = tempfile::tempdir().expect("tempdir");
    let jpath = dir.path().join("plot.journal");
    let so = stream_opts(HpglHandshake::Query, Some(jpath.clone()));
    let n = job.bytes.len() as u64;
    let (r, d1, notes) = with_actions(&job, &p, vec![(n / 2, "cancel")], &so);
    let stopped = match r {
        Ok(_) => panic!("cancel on the printer did not stop the job ({notes:?})"),
        Err(s) => s,
    };
    assert!(
        matches!(
            stopped.error,
            ovoid::link::LinkError::Cancelled { immediate: false }
        ),
        "{}",
        stopped.error
    );
    assert!(notes.iter().any(|m| m.contains("cancel")), "{notes:?}");
    assert!(stopped.saved);
    let j = ovoid::link::Journal::load(&jpath).expect("journal");
    assert!(!j.complete && j.strokes_done > 0 && j.strokes_done < job.strokes);
    let d2 = resume(&job, &p, 200.0, &so, j, "cancel");
    let redrawn = union_redrawn(
        &want,
        &strokes(&d1.report.record),
        &strokes(&d2.report.record),
        false,
    );
    // A clean stop: the strokes sent were finished, none is drawn twice.
    assert_eq!(redrawn, 0);
}

#[test]
fn line_noise_on_a_slow_marlin_never_overflows_its_buffer() {
    // Moves that take long against the byte rate: lines wait in the
    // receive buffer for room in the planner, so the lines sent after a
    // corrupted one are still there (not yet refused) long after the
    // line has gone quiet.
    let (p, job) = job(1);
    let n = job.bytes.len() as u64;
    let sim = SimOptions {
        speed: 8.0,
        faults: Faults {
            corrupt: (1..60).map(|k| k * n / 61).collect(),
            ..Faults::default()
        },
        ..SimOptions::default()
    };
    let (r, d) = run_fresh(&job, &p, sim, &opts());
    r.unwrap_or_else(|s| panic!("{}", s.error));
    assert_eq!(d.overflows, 0, "bytes lost to a full receive buffer");
    assert_eq!(strokes(&d.report.record), expected(&job, &p));
}
