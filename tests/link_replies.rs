//! Device replies that are split across reads, interleaved with status
//! reports, or malformed; Grbl alarm at start with and without --unlock.

use std::path::Path;
use std::time::Duration;

use crate::util::link::*;
use crate::util::{assert_mentions, profile};
use ovoid::link::{HpglHandshake, LinkError};
use ovoid::simdev::{Faults, SimOptions};

fn job(device: &str) -> (ovoid::device::DeviceProfile, ovoid::device::Job) {
    let p = profile(device);
    let deck = Path::new(env!("CARGO_MANIFEST_DIR")).join("decks/bow.deck");
    let j = deck_job(&deck, &p, Some(1));
    (p, j)
}

/// The whole job with `faults`, ESC.B query handshake, no journal.
fn run_with_faults(
    job: &ovoid::device::Job,
    p: &ovoid::device::DeviceProfile,
    faults: Faults,
) -> (
    Result<ovoid::link::StreamReport, Box<ovoid::link::Stopped>>,
    ovoid::simdev::SimResult,
) {
    run_fresh(
        job,
        p,
        sim_opts(200.0, faults),
        &stream_opts(HpglHandshake::Query, None),
    )
}

#[test]
fn replies_split_into_single_bytes() {
    for (dev, hs) in [
        ("hp7475a", HpglHandshake::Query),
        ("hp7475a", HpglHandshake::EnqAck),
        ("grbl-servo", HpglHandshake::Query),
        ("marlin-servo", HpglHandshake::Query),
    ] {
        let (p, job) = job(dev);
        let sim = SimOptions {
            speed: 200.0,
            split_replies: true,
            ..SimOptions::default()
        };
        let (r, d) = run_fresh(&job, &p, sim, &stream_opts(hs, None));
        r.unwrap_or_else(|s| panic!("{dev}: {}", s.error));
        assert_eq!(strokes(&d.report.record), expected(&job, &p), "{dev}");
    }
}

#[test]
fn grbl_status_reports_interleaved_with_oks() {
    let (p, job) = job("grbl-servo");
    let sim = SimOptions {
        speed: 200.0,
        chatty: true,
        split_replies: true,
        ..SimOptions::default()
    };
    let (r, d) = run_fresh(&job, &p, sim, &stream_opts(HpglHandshake::Query, None));
    r.unwrap_or_else(|s| panic!("{}", s.error));
    assert_eq!(d.overflows, 0);
    assert_eq!(strokes(&d.report.record), expected(&job, &p));
}

#[test]
fn malformed_reply_stops_with_the_reply_quoted() {
    for dev in ["hp7475a", "grbl-servo", "marlin-servo"] {
        let (p, job) = job(dev);
        let f = Faults {
            garbage_after: Some(job.bytes.len() as u64 / 3),
            ..Faults::default()
        };
        let (r, _) = run_with_faults(&job, &p, f);
        let s = r.expect_err("garbage must stop the job");
        match &s.error {
            LinkError::Garbage(text) => assert!(text.contains("garbage"), "{dev}: {text:?}"),
            e => panic!("{dev}: {e}"),
        }
    }
}

#[test]
fn grbl_alarm_at_start_needs_unlock() {
    let (p, job) = job("grbl-servo");
    let sim = || SimOptions {
        speed: 200.0,
        start_in_alarm: true,
        ..SimOptions::default()
    };
    let (r, d) = run_fresh(&job, &p, sim(), &stream_opts(HpglHandshake::Query, None));
    let s = r.expect_err("locked");
    assert!(matches!(s.error, LinkError::Locked { .. }), "{}", s.error);
    assert!(s.error.to_string().contains("--unlock"));
    assert!(d.executed.is_empty(), "nothing sent to a locked controller");
    let mut so = stream_opts(HpglHandshake::Query, None);
    so.unlock = true;
    let (r, d) = run_fresh(&job, &p, sim(), &so);
    r.unwrap_or_else(|s| panic!("{}", s.error));
    assert_eq!(strokes(&d.report.record), expected(&job, &p));
}

/// A Grbl status report that comes without its head (`MPos:…|FS:0,0>`, as
/// line noise, or grbl-sim under load, leaves it) is let go and asked for
/// again: at the start, where the link waits for a status before anything
/// else (it waited there for ever), and later in the job.
#[test]
fn a_grbl_status_report_without_its_head_is_asked_for_again() {
    let (p, job) = job("grbl-servo");
    for after in [0, job.bytes.len() as u64 / 2] {
        let f = Faults {
            status_head_lost_after: Some(after),
            ..Faults::default()
        };
        let (tx, rx) = std::sync::mpsc::channel();
        let (p2, job2) = (p.clone(), job.clone());
        std::thread::spawn(move || {
            let _ = tx.send(run_with_faults(&job2, &p2, f));
        });
        let (r, d) = rx
            .recv_timeout(Duration::from_secs(60))
            .unwrap_or_else(|_| panic!("damaged after {after} bytes: the link hangs"));
        r.unwrap_or_else(|s| panic!("damaged after {after} bytes: {}", s.error));
        assert!(
            d.faults_fired.iter().any(|f| f.contains("head lost")),
            "{after}: {:?}",
            d.faults_fired
        );
        assert_eq!(strokes(&d.report.record), expected(&job, &p), "{after}");
    }
}

#[test]
fn grbl_error_names_its_meaning() {
    let (p, job) = job("grbl-servo");
    let f = Faults {
        error_at: Some(40),
        ..Faults::default()
    };
    let (r, _) = run_with_faults(&job, &p, f);
    let s = r.expect_err("error");
    let text = s.error.to_string();
    assert_mentions(&text, &["error:20", "unsupported or invalid G-code"]);
}

#[test]
fn marlin_resend_after_line_noise() {
    let (p, job) = job("marlin-servo");
    let n = job.bytes.len() as u64;
    let f = Faults {
        // Spread so that every position in a line (line number, command,
        // checksum, newline) is hit somewhere.
        corrupt: (0..40)
            .map(|k| n / 5 + k * 53)
            .chain([n / 2, n * 4 / 5])
            .collect(),
        ..Faults::default()
    };
    let (r, d) = run_with_faults(&job, &p, f);
    r.unwrap_or_else(|s| panic!("{}", s.error));
    let hit = d
        .faults_fired
        .iter()
        .filter(|f| f.starts_with("corrupted"))
        .count();
    assert_eq!(hit, 42, "every corruption fired");
    assert_eq!(
        strokes(&d.report.record),
        expected(&job, &p),
        "resent lines drawn once, in order"
    );
}
