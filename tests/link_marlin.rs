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

/// The job's own strokes, from its bytes: each stroke is the travel's end
/// and then the end of every pen-down move after it (X and Y words read
/// here, modal as G-code is).
fn job_strokes(job: &Job) -> Vec<Vec<(f64, f64)>> {
    use ovoid::device::CommandKind;
    let (mut x, mut y) = (0.0f64, 0.0f64);
    let mut out: Vec<Vec<(f64, f64)>> = Vec::new();
    let mut current: Option<Vec<(f64, f64)>> = None;
    for c in &job.commands {
        let text = String::from_utf8_lossy(job.command_bytes(c)).to_string();
        for line in text.lines() {
            let code = line.split(';').next().unwrap_or("");
            let words: Vec<&str> = code.split_whitespace().collect();
            if !words.first().is_some_and(|w| *w == "G0" || *w == "G1") {
                continue;
            }
            for w in &words[1..] {
                let v = w[1..].parse::<f64>();
                match (w.as_bytes()[0], v) {
                    (b'X', Ok(v)) => x = v,
                    (b'Y', Ok(v)) => y = v,
                    _ => {}
                }
            }
            if c.kind == CommandKind::Draw
                && let Some(s) = current.as_mut()
            {
                s.push((x, y));
            }
        }
        match c.kind {
            CommandKind::PenDown => current = Some(vec![(x, y)]),
            CommandKind::PenUp => {
                if let Some(s) = current.take().filter(|s| s.len() > 1) {
                    out.push(s);
                }
            }
            _ => {}
        }
    }
    out
}

/// Whether the record's strokes are the job's, in order (to 1 µm).
fn same_strokes(record: &ovoid::sim::MotionRecord, job: &[Vec<(f64, f64)>]) -> Result<(), String> {
    let drawn: Vec<&ovoid::sim::Stroke> = record
        .strokes
        .iter()
        .filter(|s| s.points.len() > 1)
        .collect();
    if drawn.len() != job.len() {
        return Err(format!(
            "{} strokes drawn, the job has {}",
            drawn.len(),
            job.len()
        ));
    }
    for (i, (d, j)) in drawn.iter().zip(job).enumerate() {
        let pts: Vec<(f64, f64)> = d.points.iter().map(|p| (p.x, p.y)).collect();
        let close = pts.len() == j.len()
            && pts
                .iter()
                .zip(j)
                .all(|(a, b)| (a.0 - b.0).abs() < 1e-3 && (a.1 - b.1).abs() < 1e-3);
        if !close {
            return Err(format!("stroke {i}: drawn {pts:?}, the job's {j:?}"));
        }
    }
    Ok(())
}

#[test]
fn the_job_s_own_strokes_are_what_the_simulator_draws() {
    // The comparison itself, on a clean run.
    let (p, job) = job(1);
    let (r, d) = run_fresh(&job, &p, sim_opts(200.0, Faults::default()), &opts());
    r.unwrap_or_else(|s| panic!("{}", s.error));
    same_strokes(&d.report.record, &job_strokes(&job)).unwrap();
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig {
        cases: 6,
        failure_persistence: None,
        ..proptest::prelude::ProptestConfig::default()
    })]

    /// Random timing against the simulated Marlin — replies split into
    /// single bytes or not, its baud and speed, line noise anywhere,
    /// ADVANCED_OK or plain `ok`, a boot as the port opens or not: the job
    /// completes, nothing overflows, and every stroke of the job is drawn,
    /// in order.
    #[test]
    fn marlin_link_under_random_timing(
        split in proptest::bool::ANY,
        baud in proptest::sample::select(vec![57_600u32, 115_200, 250_000]),
        speed in 50.0f64..400.0,
        corrupt in proptest::collection::vec(1u64..11_000, 0..8),
        advanced_ok in proptest::bool::ANY,
        boot_on_open in proptest::bool::ANY,
    ) {
        let (p, job) = job(1);
        let mut corrupt = corrupt;
        corrupt.sort_unstable();
        corrupt.dedup();
        let sim = SimOptions {
            speed,
            baud: Some(baud),
            split_replies: split,
            advanced_ok,
            boot_on_open,
            faults: Faults { corrupt, ..Faults::default() },
            ..SimOptions::default()
        };
        let (r, d) = run_fresh(&job, &p, sim, &opts());
        if let Err(s) = r {
            return Err(proptest::test_runner::TestCaseError::fail(format!(
                "{} (fired: {:?})",
                s.error, d.faults_fired
            )));
        }
        proptest::prop_assert_eq!(d.overflows, 0);
        if let Err(e) = same_strokes(&d.report.record, &job_strokes(&job)) {
            return Err(proptest::test_runner::TestCaseError::fail(e));
        }
    }
}
