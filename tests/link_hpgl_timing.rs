//! The HP-GL link against a plotter with the real plotter's timing
//! (`simdev`'s HP-GL model): device-control instructions answered on
//! arrival, output instructions when the parser executes them, every
//! answer taking its time on the one outgoing line, an output request that
//! overlaps an answer refused with `ESC.E` 10. The job is the 18-frame
//! contact sheet a user makes with `ovoid render DECK --tile 6x3 --format
//! hpgl --device hp7475a`; what the plotter drew is compared, stroke by
//! stroke and in order, with the job's own moves.

use std::path::Path;
use std::time::Duration;

use crate::util::link::*;
use crate::util::{ovoid_in, profile, repo, text};
use ovoid::device::{CommandKind, Job, Protocol};
use ovoid::link::file::file_job;
use ovoid::link::{CancelToken, HpglHandshake, Journal, LinkError, Plan, Progress};
use ovoid::simdev::{DEFAULT_PARSE_RATE, Faults, OutputOverlap, PauseKind, SimOptions, SimResult};

const SPEED: f64 = 200.0;

/// The 18-frame contact sheet, written by the binary as a user writes it.
pub fn contact_sheet(dir: &Path) -> Job {
    let out = dir.join("sheet");
    let deck = repo().join("decks/walk.deck");
    let deck = deck.to_str().expect("utf-8 path");
    let o = out.to_str().expect("utf-8 path");
    let args = [
        "render", deck, "--frames", "1-18", "--tile", "6x3", "--format", "hpgl", "--device",
        "hp7475a", "-o", o,
    ];
    let r = ovoid_in(&args, dir);
    assert!(r.status.success(), "{}", text(&r.stderr));
    // 18 frames in 6x3 cells are one sheet, written as one file.
    let bytes = std::fs::read(dir.join("sheet.hpgl")).expect("the sheet is written");
    file_job(&bytes, Protocol::Hpgl)
}

/// The simulated 7475A: `overlap` as given, the rest its defaults.
pub fn plotter(overlap: OutputOverlap, faults: Faults) -> SimOptions {
    SimOptions {
        speed: SPEED,
        overlap,
        faults,
        ..SimOptions::default()
    }
}

/// Check that the run completed and the plotter drew every stroke of the
/// job, in order, nothing lost, no overflow.
pub fn assert_whole(what: &str, job: &Job, r: Result<(), String>, d: &SimResult) {
    let p = profile("hp7475a");
    if let Err(e) = r {
        panic!(
            "{what}: {e} ({} of {} strokes drawn; device: {:?})",
            strokes(&d.report.record).len(),
            job.strokes,
            d.faults_fired
        );
    }
    assert_eq!(d.overflows, 0, "{what}: buffer overflow");
    let want = expected(job, &p);
    let got = strokes(&d.report.record);
    assert_eq!(got.len(), want.len(), "{what}: strokes drawn");
    assert!(
        got == want,
        "{what}: the strokes drawn differ from the job's"
    );
}

#[test]
fn xon_xoff_does_not_hold_the_line_at_every_stroke_boundary() {
    // With Xon/Xoff the room comes on its own, and the link waited at each
    // stroke boundary for the sync before it: the line stood still while
    // the plotter had only the last stroke's bytes to draw (1.7 % of the
    // plot time idle at 9600 baud on the link benchmark). A boundary whose
    // sync before it is still due, less than a buffer behind, is now left
    // to the next sync; past a buffer the link waits, so that the plotter
    // never goes more than a buffer and a stroke without a sync point.
    let dir = tempfile::tempdir().expect("tempdir");
    let job = contact_sheet(dir.path());
    let p = profile("hp7475a");
    let so = stream_opts(HpglHandshake::XonXoff, None);
    let (r, d) = run_fresh(
        &job,
        &p,
        plotter(OutputOverlap::Refused, Faults::default()),
        &so,
    );
    assert_whole(
        "Xon/Xoff",
        &job,
        r.map(|_| ()).map_err(|s| s.error.to_string()),
        &d,
    );
    let syncs: Vec<usize> = d
        .outputs
        .iter()
        .filter(|(m, _)| m == "OE")
        .map(|&(_, at)| at)
        .collect();
    // The strokes of the sheet are short beside the buffer: a sync at each
    // boundary would be one per stroke.
    assert!(
        syncs.len() * 2 < job.strokes as usize,
        "{} sync points for {} strokes",
        syncs.len(),
        job.strokes
    );
    // The longest stroke, travel to travel, in the job's bytes.
    let travels: Vec<usize> = job
        .commands
        .iter()
        .filter(|c| c.kind == CommandKind::Travel)
        .map(|c| c.start)
        .chain([job.bytes.len()])
        .collect();
    let longest = travels.windows(2).map(|w| w[1] - w[0]).max().unwrap_or(0);
    let bound = p.serial.buffer_bytes + longest;
    for w in syncs.windows(2) {
        assert!(
            w[1] - w[0] <= bound,
            "{} bytes drawn between two sync points (at {}), over a buffer and the longest \
             stroke ({bound})",
            w[1] - w[0],
            w[0]
        );
    }
}

/// Everything the link said in words.
#[derive(Default)]
struct Notes(Vec<String>);

impl Progress for Notes {
    fn note(&mut self, message: &str) {
        self.0.push(message.to_string());
    }
}

#[test]
fn contact_sheet_in_query_mode_against_answers_queued_on_one_line() {
    // Issue item 1: an ESC.B answered between two sync answers was taken
    // for the OE answer ("HP-GL error 961").
    let dir = tempfile::tempdir().expect("tempdir");
    let job = contact_sheet(dir.path());
    let p = profile("hp7475a");
    let so = stream_opts(HpglHandshake::Query, None);
    // Parsers of several speeds: when the sync answers leave the plotter
    // relative to the ESC.B queries differs.
    for rate in [DEFAULT_PARSE_RATE, 4000.0, 1500.0] {
        let sim = SimOptions {
            parse_rate: rate,
            ..plotter(OutputOverlap::Queued, Faults::default())
        };
        let (r, d) = run_fresh(&job, &p, sim, &so);
        assert_whole(
            &format!("query, queued answers, parse rate {rate}"),
            &job,
            r.map(|_| ()).map_err(|s| s.error.to_string()),
            &d,
        );
    }
}

#[test]
fn contact_sheet_with_every_handshake_against_overlaps_refused() {
    // Issue item 1: the real plotter refuses an output request while an
    // answer is still on the line; the sync point's second output
    // instruction was lost and the link timed out with 0 strokes drawn.
    let dir = tempfile::tempdir().expect("tempdir");
    let job = contact_sheet(dir.path());
    let p = profile("hp7475a");
    for hs in [
        HpglHandshake::Query,
        HpglHandshake::XonXoff,
        HpglHandshake::EnqAck,
    ] {
        let so = stream_opts(hs, None);
        let (r, d) = run_fresh(
            &job,
            &p,
            plotter(OutputOverlap::Refused, Faults::default()),
            &so,
        );
        let what = format!("{hs:?}, overlaps refused");
        assert_whole(
            &what,
            &job,
            r.map(|_| ()).map_err(|s| s.error.to_string()),
            &d,
        );
        assert!(
            !d.faults_fired.iter().any(|f| f.contains("refused")),
            "{what}: the link made an output request overlap another: {:?}",
            d.faults_fired
        );
    }
}

#[test]
fn a_pause_at_the_plotter_is_waited_out_and_said_in_words() {
    // The paper lever left raised (or VIEW pressed) as the job starts, for
    // longer than the link's timeout: the plotter still answers ESC.O, so
    // the link waits, says why, and finishes.
    let dir = tempfile::tempdir().expect("tempdir");
    let job = contact_sheet(dir.path());
    let p = profile("hp7475a");
    for (kind, words) in [
        (PauseKind::View, "VIEW"),
        (PauseKind::PaperLever, "paper lever"),
    ] {
        let mut so = stream_opts(HpglHandshake::Query, None);
        so.timeout = Duration::from_millis(800);
        let faults = Faults {
            pause_after: Some(18),
            pause_ms: Some(2500),
            pause_kind: kind,
            ..Faults::default()
        };
        let mut notes = Notes::default();
        let (r, d) = run_with(
            &job,
            &p,
            plotter(OutputOverlap::Refused, faults),
            &so,
            &Plan::full(),
            Journal::new(&job, &p.name),
            &mut notes,
            &CancelToken::new(),
        );
        let what = format!("{kind:?} pause");
        assert_whole(
            &what,
            &job,
            r.map(|_| ()).map_err(|s| s.error.to_string()),
            &d,
        );
        assert!(
            d.faults_fired.iter().any(|f| f.starts_with("pause")),
            "{what}: the pause never began"
        );
        assert!(
            notes.0.iter().any(|n| n.contains(words)),
            "{what}: not said in words: {:?}",
            notes.0
        );
    }
}

/// An HP-GL file as other programs write it: one `PD` through `points`
/// points, far longer than the plotter's buffer.
fn one_long_stroke(points: usize) -> Job {
    let mut s = String::from("IN;SP1;PU100,100;PD");
    for i in 0..points {
        let (x, y) = (100 + (i * 37) % 8000, 100 + (i * 53) % 6000);
        s.push_str(&format!("{}{x},{y}", if i == 0 { "" } else { "," }));
    }
    s.push_str(";PU0,0;SP0;");
    file_job(s.as_bytes(), Protocol::Hpgl)
}

#[test]
fn a_buffer_that_never_makes_room_is_a_stall_that_stops_the_job() {
    // Issue item 4: a plotter that stops taking bytes (jammed: its buffer
    // full, ESC.B answering too little for ever, no pause reported) while
    // a command longer than its buffer goes out. The link stops with a
    // stall once the timeout has passed, journal written, and the resume
    // finishes the job — with each handshake (XOFF held, no ACK).
    let dir = tempfile::tempdir().expect("tempdir");
    // Longer than the kernel's buffers on the way too, so that XOFF holds the
    // writes.
    let job = one_long_stroke(3000);
    let p = profile("hp7475a");
    assert!(job.bytes.len() > 3 * p.serial.buffer_bytes);
    let want = expected(&job, &p);
    for hs in [
        HpglHandshake::Query,
        HpglHandshake::XonXoff,
        HpglHandshake::EnqAck,
    ] {
        let jpath = dir.path().join(format!("{hs:?}.journal"));
        let mut so = stream_opts(hs, Some(jpath.clone()));
        so.timeout = Duration::from_millis(800);
        let faults = Faults {
            pause_after: Some(job.bytes.len() as u64 / 2),
            pause_ms: None,
            pause_kind: PauseKind::Jam,
            ..Faults::default()
        };
        let what = format!("{hs:?} jam");
        let (r, d1) = run_fresh(&job, &p, plotter(OutputOverlap::Refused, faults), &so);
        let s = match r {
            Ok(_) => panic!("{what}: a jammed plotter did not stop the job"),
            Err(s) => s,
        };
        // Under Xon/Xoff the host's writes go on into the line's buffers
        // while XOFF holds them (the simulated line's are unbounded), so
        // the link reaches the next sync point, and the jam shows as that
        // answer not coming.
        let stall = matches!(s.error, LinkError::Stalled { .. });
        let silent = hs == HpglHandshake::XonXoff && matches!(s.error, LinkError::Timeout { .. });
        assert!(stall || silent, "{what}: stopped with {}", s.error);
        assert!(s.saved, "{what}: journal not written");
        assert_eq!(d1.overflows, 0, "{what}: overflow");
        let j = Journal::load(&jpath).expect("journal loads");
        assert!(
            silent || j.stopped.contains("took no more bytes"),
            "{what}: {:?}",
            j.stopped
        );
        let so2 = stream_opts(hs, Some(jpath.clone()));
        let d2 = resume(&job, &p, SPEED, &so2, j, &what);
        assert_eq!(d2.overflows, 0);
        union_redrawn(
            &want,
            &strokes(&d1.report.record),
            &strokes(&d2.report.record),
            false,
        );
    }
}

/// The contact sheet, rendered once for the property test.
fn sheet() -> &'static Job {
    static SHEET: std::sync::OnceLock<Job> = std::sync::OnceLock::new();
    SHEET.get_or_init(|| {
        let dir = tempfile::tempdir().expect("tempdir");
        contact_sheet(dir.path())
    })
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig {
        cases: 16,
        failure_persistence: None,
        ..proptest::prelude::ProptestConfig::default()
    })]

    /// Every HP-GL handshake that runs on a pty, against the timed plotter
    /// with random timing — its parse rate, a turnaround delay before each
    /// answer, answers split into single-byte writes, the baud, overlaps
    /// refused or queued: no confusion (the job completes), no overflow,
    /// nothing lost (every stroke of the job drawn, in order). Each run is
    /// bounded by the link's timeout and the test watchdog.
    #[test]
    fn any_timing_no_confusion_no_overflow_nothing_lost(
        hs in proptest::sample::select(vec![
            HpglHandshake::Query,
            HpglHandshake::XonXoff,
            HpglHandshake::EnqAck,
        ]),
        parse_rate in 300.0f64..50_000.0,
        turnaround_ms in 0.0f64..8.0,
        split in proptest::bool::ANY,
        baud in proptest::sample::select(vec![2400u32, 4800, 9600, 19200]),
        refused in proptest::bool::ANY,
    ) {
        let p = profile("hp7475a");
        let job = sheet();
        let sim = SimOptions {
            parse_rate,
            turnaround_s: turnaround_ms / 1000.0,
            split_replies: split,
            baud: Some(baud),
            ..plotter(
                if refused { OutputOverlap::Refused } else { OutputOverlap::Queued },
                Faults::default(),
            )
        };
        let what = format!(
            "{hs:?}, parse {parse_rate:.0} B/s, turnaround {turnaround_ms:.1} ms, split {split}, \
             {baud} baud, refused {refused}"
        );
        let (r, d) = run_fresh(job, &p, sim, &stream_opts(hs, None));
        assert_whole(&what, job, r.map(|_| ()).map_err(|s| s.error.to_string()), &d);
        proptest::prop_assert!(
            !d.faults_fired.iter().any(|f| f.contains("refused")),
            "{}: an output request overlapped another: {:?}",
            what,
            d.faults_fired
        );
    }
}
