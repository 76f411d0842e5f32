//! Full plots of every deck over a pseudo-terminal, per protocol: no
//! overflow, and the drawing equals the simulator's run on the job bytes.
//!
//! Every frame of every deck (as layers of one sheet) at 1000× the
//! device's speed and byte rate; Marlin, with one line in flight per round
//! trip, the first eight frames of each deck.

use crate::util::link::*;
use crate::util::{decks, profile};
use ovoid::link::{HpglHandshake, Journal, Plan};
use ovoid::simdev::Faults;

fn full_plot(device: &str, handshake: HpglHandshake, speed: f64, frames: Option<u32>) {
    let p = profile(device);
    for deck in decks() {
        let job = deck_job(&deck, &p, frames);
        let want = expected(&job, &p);
        let (r, res) = run_fresh(
            &job,
            &p,
            sim_opts(speed, Faults::default()),
            &stream_opts(handshake, None),
        );
        let rep = r.unwrap_or_else(|s| panic!("{}: {device}: {}", deck.display(), s.error));
        assert_eq!(
            res.overflows,
            0,
            "{}: {device}: buffer overflow",
            deck.display()
        );
        let got = strokes(&res.report.record);
        assert_eq!(
            got.len(),
            want.len(),
            "{}: {device}: stroke count",
            deck.display()
        );
        assert_eq!(got, want, "{}: {device}: drawing differs", deck.display());
        assert_eq!(rep.strokes, job.strokes);
    }
}

#[test]
fn grbl_every_deck() {
    full_plot("grbl-servo", HpglHandshake::Query, 1000.0, None);
}

#[test]
fn hpgl_query_every_deck() {
    full_plot("hp7475a", HpglHandshake::Query, 1000.0, None);
}

#[test]
fn hpgl_xon_xoff_every_deck() {
    full_plot("hp7475a", HpglHandshake::XonXoff, 1000.0, None);
}

#[test]
fn hpgl_enq_ack_every_deck() {
    full_plot("hp7440a", HpglHandshake::EnqAck, 1000.0, None);
}

#[test]
fn marlin_every_deck() {
    // One line in flight per round trip: the first 8 frames keep the file
    // under a minute.
    full_plot("marlin-servo", HpglHandshake::Query, 1000.0, Some(8));
}

/// Counts pauses and goes on.
struct Pauses(usize);
impl ovoid::link::Progress for Pauses {
    fn pause(&mut self, _message: &str) -> bool {
        self.0 += 1;
        true
    }
}

#[test]
fn sheets_pause_for_the_operator_between_them() {
    for dev in ["hp7475a", "grbl-servo"] {
        let p = profile(dev);
        let deck = ovoid::deck::parse_file(&decks()[0]).expect("deck");
        let opts = ovoid::render::RenderOptions {
            margin: 15.0,
            frames: Some(ovoid::render::FrameRange {
                first: 1,
                last: Some(3),
            }),
            ..ovoid::render::RenderOptions::default()
        };
        let frames = ovoid::render::render_frames(&deck, &opts).expect("render");
        let sheets = ovoid::render::compose(&frames, &opts).expect("compose");
        assert_eq!(sheets.len(), 3);
        let job = ovoid::device::write_job(
            &sheets,
            &p,
            &ovoid::device::JobOptions {
                clip: true,
                ..Default::default()
            },
        )
        .expect("job");
        let mut pauses = Pauses(0);
        let (r, d) = run_with(
            &job,
            &p,
            sim_opts(200.0, Faults::default()),
            &stream_opts(HpglHandshake::Query, None),
            &Plan::full(),
            Journal::new(&job, &p.name),
            &mut pauses,
            &ovoid::link::CancelToken::new(),
        );
        r.unwrap_or_else(|s| panic!("{dev}: {}", s.error));
        assert_eq!(pauses.0, 2, "{dev}: one pause between each two sheets");
        let want = expected(&job, &p);
        assert_eq!(strokes(&d.report.record), want, "{dev}");
        // A fault on the second sheet, then resume from the journal.
        let dir = tempfile::tempdir().expect("tempdir");
        let jp = dir.path().join("j");
        let mut so = stream_opts(HpglHandshake::Query, Some(jp.clone()));
        // The stroke in flight and one queued at most, to be redrawn.
        so.lookahead = ovoid::link::Lookahead::Strokes(1);
        let f = Faults {
            disconnect_after: Some(job.bytes.len() as u64 / 2),
            ..Faults::default()
        };
        let (r, d1) = run_fresh(&job, &p, sim_opts(200.0, f), &so);
        assert!(r.is_err(), "{dev}: the fault stops the job");
        let j = Journal::load(&jp).expect("journal");
        let d2 = resume(&job, &p, 200.0, &so, j, dev);
        let redrawn = resumed_redraws(&want, &d1, &d2);
        assert!(redrawn <= 2, "{dev}: {redrawn}");
    }
}
