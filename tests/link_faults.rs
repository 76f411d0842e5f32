//! The fault matrix: each fault × protocol × several points in the job,
//! then a resume from the journal; the two runs together draw the
//! uninterrupted drawing, no stroke missing, at most the stroke in flight
//! redrawn (two when the next stroke may be queued, `lookahead` 1; with
//! `lookahead` buffer, no more than the strokes whose pen-down lies within
//! two buffers' worth of bytes past a confirmed one).

use std::path::Path;

use crate::util::link::*;
use crate::util::profile;
use ovoid::device::CommandKind;
use ovoid::device::{DeviceProfile, Job};
use ovoid::link::{HpglHandshake, Journal, LinkError, Lookahead};
use ovoid::simdev::Faults;

const SPEED: f64 = 200.0;

fn setups() -> Vec<(&'static str, HpglHandshake)> {
    vec![
        ("grbl-servo", HpglHandshake::Query),
        ("hp7475a", HpglHandshake::Query),
        ("hp7475a", HpglHandshake::XonXoff),
        ("marlin-servo", HpglHandshake::Query),
    ]
}

fn job_for(p: &DeviceProfile) -> Job {
    let deck = Path::new(env!("CARGO_MANIFEST_DIR")).join("decks/wave.deck");
    deck_job(&deck, p, Some(2))
}

/// Run with `faults`, expect a stop matching `is_expected`, resume, and
/// check the union. Returns the number of strokes drawn twice.
fn fault_then_resume(
    device: &str,
    hs: HpglHandshake,
    faults: Faults,
    lookahead: Lookahead,
    is_expected: &dyn Fn(&LinkError) -> bool,
) -> usize {
    let p = profile(device);
    let job = job_for(&p);
    let want = expected(&job, &p);
    let dir = tempfile::tempdir().expect("tempdir");
    let jpath = dir.path().join("plot.journal");
    let mut so = stream_opts(hs, Some(jpath.clone()));
    so.lookahead = lookahead;
    so.timeout = std::time::Duration::from_millis(800);
    let what = format!("{device} {hs:?} {faults:?}");
    let (r1, d1) = run_fresh(&job, &p, sim_opts(SPEED, faults), &so);
    let stopped = match r1 {
        Ok(_) => panic!(
            "{what}: the fault did not stop the job (fired: {:?})",
            d1.faults_fired
        ),
        Err(s) => s,
    };
    assert!(
        is_expected(&stopped.error),
        "{what}: stopped with {}",
        stopped.error
    );
    assert!(stopped.saved, "{what}: journal not written");
    assert_eq!(d1.overflows, 0, "{what}: overflow");
    let j = Journal::load(&jpath).expect("journal loads");
    j.check_matches(&job, &p.name, &jpath)
        .expect("journal matches");
    assert!(!j.stopped.is_empty());
    let so2 = stream_opts(hs, Some(jpath.clone()));
    let d2 = resume(&job, &p, SPEED, &so2, j, &what);
    assert_eq!(d2.overflows, 0);
    let done = Journal::load(&jpath).expect("journal");
    assert!(done.complete);
    // A finished job's journal does not still say why it once stopped.
    assert!(done.stopped.is_empty(), "{what}: {:?}", done.stopped);
    assert_eq!(done.strokes_done, job.strokes);
    let s1 = strokes(&d1.report.record);
    let s2 = strokes(&d2.report.record);
    let device_error = matches!(stopped.error, LinkError::Device { .. });
    let redrawn = union_redrawn(&want, &s1, &s2, device_error);
    let bound = match lookahead {
        Lookahead::Strokes(n) => n as usize + 1,
        Lookahead::Buffer => strokes_within(&job, 2 * p.serial.buffer_bytes).max(1) + 1,
    };
    assert!(
        redrawn <= bound,
        "{what}: {redrawn} strokes drawn twice (lookahead {lookahead}: at most {bound})"
    );
    redrawn
}

/// The most strokes whose first pen-down lies within `bytes` after some
/// stroke's first pen-down: how many [`Lookahead::Buffer`] may have lowered
/// beyond a confirmed one.
fn strokes_within(job: &Job, bytes: usize) -> usize {
    let downs: Vec<usize> = job
        .commands
        .iter()
        .enumerate()
        .filter(|&(i, c)| {
            c.kind == CommandKind::PenDown
                && (i == 0 || job.commands[i - 1].kind != CommandKind::PenDown)
        })
        .map(|(_, c)| c.start)
        .collect();
    (0..downs.len())
        .map(|a| {
            downs[a..]
                .iter()
                .take_while(|&&d| d - downs[a] <= bytes)
                .count()
        })
        .max()
        .unwrap_or(0)
}

fn points(job: &Job) -> Vec<u64> {
    let n = job.bytes.len() as u64;
    vec![n / 5, n / 2, n * 4 / 5]
}

/// For every set-up and every place `at` of `places(job)`: `fault(at)`
/// stops the job as `is_expected` says, and the resume completes it
/// (lookahead 0, 1 and buffer in turn).
fn at_each_place(
    places: impl Fn(&Job) -> Vec<u64>,
    fault: impl Fn(u64) -> Faults,
    is_expected: &dyn Fn(&LinkError) -> bool,
) {
    for (dev, hs) in setups() {
        let job = job_for(&profile(dev));
        for (k, at) in places(&job).into_iter().enumerate() {
            let la = [
                Lookahead::Strokes(0),
                Lookahead::Strokes(1),
                Lookahead::Buffer,
            ][k % 3];
            fault_then_resume(dev, hs, fault(at), la, is_expected);
        }
    }
}

#[test]
fn disconnect() {
    at_each_place(
        points,
        |at| Faults {
            disconnect_after: Some(at),
            ..Faults::default()
        },
        &|e| matches!(e, LinkError::Disconnected(_)),
    );
}

#[test]
fn reset_banner_or_silence() {
    at_each_place(
        points,
        |at| Faults {
            reset_after: Some(at),
            ..Faults::default()
        },
        // Grbl and Marlin print a banner; an HP plotter just goes quiet.
        &|e| matches!(e, LinkError::Reset { .. } | LinkError::Timeout { .. }),
    );
}

#[test]
fn garbage_on_the_line() {
    at_each_place(
        points,
        |at| Faults {
            garbage_after: Some(at),
            ..Faults::default()
        },
        &|e| matches!(e, LinkError::Garbage(_)),
    );
}

#[test]
fn device_error_mid_job() {
    at_each_place(
        |job| {
            let n = job.commands.len() as u64;
            vec![n / 4, n / 2, n * 3 / 4]
        },
        |at| Faults {
            error_at: Some(at),
            ..Faults::default()
        },
        &|e| matches!(e, LinkError::Device { .. }),
    );
}

#[test]
fn stall_longer_than_the_timeout() {
    for (dev, hs) in setups() {
        let job = job_for(&profile(dev));
        let at = job.bytes.len() as u64 / 2;
        let f = Faults {
            stall_after: Some(at),
            stall_ms: 1500,
            ..Faults::default()
        };
        fault_then_resume(dev, hs, f, Lookahead::Strokes(0), &|e| {
            matches!(e, LinkError::Timeout { .. })
        });
    }
}

#[test]
fn short_stall_and_xoff_storm_are_survived() {
    for (dev, hs) in setups() {
        let p = profile(dev);
        let job = job_for(&p);
        let want = expected(&job, &p);
        let f = Faults {
            stall_after: Some(job.bytes.len() as u64 / 3),
            stall_ms: 300,
            xoff_storm: true,
            ..Faults::default()
        };
        let so = stream_opts(hs, None);
        let (r, d) = run_fresh(&job, &p, sim_opts(SPEED, f), &so);
        r.unwrap_or_else(|s| panic!("{dev} {hs:?}: {}", s.error));
        assert_eq!(d.overflows, 0);
        assert!(d.faults_fired.iter().any(|f| f.starts_with("stall")));
        if hs == HpglHandshake::XonXoff {
            assert!(d.faults_fired.iter().any(|f| f == "xoff storm"));
        }
        assert_eq!(strokes(&d.report.record), want, "{dev} {hs:?}");
    }
}

#[test]
fn an_answer_lost_on_the_line_is_a_timeout_not_a_wait_for_ever() {
    // Grbl keeps answering `?` (Idle) while the link waits for an `ok`
    // that line noise ate: the link stops after the timeout, with the
    // journal, and the resume finishes the job.
    let p = profile("grbl-servo");
    let job = job_for(&p);
    let f = Faults {
        lose_answer_after: Some(job.bytes.len() as u64 / 2),
        ..Faults::default()
    };
    let redrawn = fault_then_resume(
        "grbl-servo",
        HpglHandshake::Query,
        f,
        Lookahead::Strokes(1),
        &|e| matches!(e, LinkError::Timeout { waiting, .. } if waiting.contains("reports Idle")),
    );
    assert!(redrawn <= 2, "{redrawn}");
}
