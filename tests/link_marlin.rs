//! Marlin as the firmware behaves (`queue.cpp`, `MarlinCore.cpp`,
//! `host_actions.cpp`): a board that boots as the port opens, ADVANCED_OK
//! answers, `echo:` and `Error:` lines, host action commands from the
//! printer's own buttons, and room after a resend under line noise.

use std::path::Path;

use crate::util::link::*;
use crate::util::profile;
use ovoid::device::{DeviceProfile, Job};
use ovoid::link::{HpglHandshake, StreamOptions};
use ovoid::simdev::SimOptions;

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
