//! Full plots of every deck over a pseudo-terminal, per protocol: no
//! overflow, and the drawing equals the simulator's run on the job bytes.
//!
//! Every frame of every deck (as layers of one sheet) at 1000× the
//! device's speed and byte rate; Marlin, with one line in flight per round
//! trip, the first eight frames of each deck.

mod link_common;

use link_common::*;
use ovoid::link::{HpglHandshake, Journal, Plan};
use ovoid::simdev::Faults;

fn full_plot(device: &str, handshake: HpglHandshake, speed: f64, frames: Option<u32>) {
    let p = profile(device);
    for deck in decks() {
        let job = deck_job(&deck, &p, frames);
        let want = expected(&job, &p);
        let (r, res) = run(
            &job,
            &p,
            sim_opts(speed, Faults::default()),
            &stream_opts(handshake, None),
            &Plan::full(),
            Journal::new(&job, &p.name),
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
