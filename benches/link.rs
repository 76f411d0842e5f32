//! Link efficiency against the simulated devices: link utilization, device
//! idle time, and the plot time against max(motion time, bytes ÷ link
//! rate). Runs a few short plots (sped-up simulated clock, journal kept as
//! `ovoid plot` keeps it) and prints the figures; `cargo bench --bench link`.

use std::path::Path;
use std::time::Duration;

use ovoid::device::{DeviceRegistry, FlowControl, JobOptions, write_job};
use ovoid::link::{
    CancelToken, HpglHandshake, Io, JobRun, Journal, OpenOptions, Operator, Plan, Silent,
    StreamOptions, open, stream_job,
};
use ovoid::render::{self, FrameRange, Layout, RenderOptions};
use ovoid::simdev::{SimDevice, SimOptions};

fn main() {
    let reg = DeviceRegistry::builtin().expect("profiles");
    let deck =
        ovoid::deck::parse_file(&Path::new(env!("CARGO_MANIFEST_DIR")).join("decks/wave.deck"))
            .expect("deck");
    let ropts = RenderOptions {
        layout: Layout::Layers,
        margin: 15.0,
        frames: Some(FrameRange {
            first: 1,
            last: Some(4),
        }),
        ..RenderOptions::default()
    };
    let frames = render::render_frames(&deck, &ropts).expect("render");
    let sheets = render::compose(&frames, &ropts).expect("compose");
    println!(
        "{:<12} {:<8} {:>3} {:>7} {:>8} {:>8} {:>8} {:>8} {:>7} {:>7}",
        "device", "hs", "la", "baud", "plot s", "motion s", "link s", "bound s", "link %", "idle %"
    );
    for (dev, hs, speed) in [
        ("hp7475a", HpglHandshake::Query, 20.0),
        ("hp7475a", HpglHandshake::XonXoff, 20.0),
        ("grbl-servo", HpglHandshake::Query, 20.0),
        ("marlin-servo", HpglHandshake::Query, 20.0),
    ] {
        for lookahead in [1, 0] {
            let p = reg.get(dev).expect("profile").clone();
            let job = write_job(
                &sheets,
                &p,
                &JobOptions {
                    clip: true,
                    ..JobOptions::default()
                },
            )
            .expect("job");
            let sim = SimDevice::spawn(
                &p,
                SimOptions {
                    speed,
                    ..SimOptions::default()
                },
            )
            .expect("pty");
            let mut serial = p.serial.clone();
            serial.flow_control = if hs == HpglHandshake::XonXoff {
                FlowControl::Software
            } else {
                FlowControl::None
            };
            let port = open(
                sim.path(),
                &serial,
                &OpenOptions::from_serial(&serial, None),
            )
            .expect("open");
            let mut io = Io::new(port, Duration::from_secs(5));
            // With a journal, as `ovoid plot` streams: its atomic writes
            // after every confirmed stroke are part of the cost.
            let dir = tempfile::tempdir().expect("tempdir");
            let so = StreamOptions {
                hpgl_handshake: hs,
                lookahead,
                journal: Some(dir.path().join("bench.journal")),
                ..StreamOptions::default()
            };
            let r = stream_job(
                &mut io,
                JobRun {
                    job: &job,
                    profile: &p,
                    plan: &Plan::full(),
                    journal: Journal::new(&job, &p.name),
                },
                &so,
                Operator {
                    progress: &mut Silent,
                    cancel: &CancelToken::new(),
                },
            );
            drop(io);
            let d = sim.finish().expect("device");
            if let Err(s) = r {
                println!("{dev}: failed: {}", s.error);
                continue;
            }
            let baud = f64::from(p.serial.baud);
            let link = d.received as f64 * 10.0 / baud;
            let bound = d.busy_s.max(link);
            println!(
                "{:<12} {:<8} {:>3} {:>7} {:>8.2} {:>8.2} {:>8.2} {:>8.2} {:>6.1}% {:>6.1}%   plot/bound = {:.3}, overflows {}",
                dev,
                format!("{hs:?}"),
                lookahead,
                p.serial.baud,
                d.elapsed_s,
                d.busy_s,
                link,
                bound,
                100.0 * d.wire_busy_s / d.elapsed_s,
                100.0 * (d.elapsed_s - d.busy_s).max(0.0) / d.elapsed_s,
                d.elapsed_s / bound,
                d.overflows
            );
        }
    }
}
