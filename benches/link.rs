//! Link efficiency against the simulated devices, on every handshake at
//! 9600 and 115200 baud, with the journal on a disk whose fsync takes
//! 50 ms: device idle time, and the plot time against the bound
//! max(motion time, bytes ÷ link rate). Each run is paired with one without
//! a journal in the same run (the baseline). `cargo bench --bench link`;
//! `OVOID_LINK_BENCH=hp7475a` runs only the cases whose device or
//! handshake contains the text, and `OVOID_LINK_BENCH_SPEED=5` runs the
//! simulated clock slower than the default ×20 (less noise on a loaded
//! machine, longer runs); `OVOID_LINK_BENCH_LOOKAHEAD=1` streams with that
//! lookahead instead of the default.

use std::path::{Path, PathBuf};
use std::time::Duration;

use ovoid::device::{DeviceRegistry, JobOptions, write_job};
use ovoid::link::journal_writer::{FileStore, JournalStore, StoreMaker};
use ovoid::link::session::serial_for;
use ovoid::link::{
    CancelToken, HpglHandshake, Io, JobRun, Journal, LinkError, OpenOptions, Operator, Plan,
    Silent, StreamOptions, open, stream_job,
};
use ovoid::render::{self, FrameRange, Layout, RenderOptions};
use ovoid::simdev::{SimDevice, SimOptions, SimResult};

/// Simulated seconds per real second, unless `OVOID_LINK_BENCH_SPEED` says.
fn speed() -> f64 {
    std::env::var("OVOID_LINK_BENCH_SPEED")
        .ok()
        .and_then(|s| s.parse().ok())
        .filter(|s: &f64| s.is_finite() && *s > 0.0)
        .unwrap_or(20.0)
}
/// A slow disk's fsync, in simulated time.
const FSYNC: Duration = Duration::from_millis(50);

/// The journal file, stored after a wait as long as a slow disk's fsync.
struct SlowDisk(FileStore);

impl JournalStore for SlowDisk {
    fn store(&mut self, journal: &Journal) -> Result<(), LinkError> {
        // The device's clock runs SPEED times faster than the real one.
        std::thread::sleep(FSYNC.div_f64(speed()));
        self.0.store(journal)
    }
}

fn slow_disk() -> StoreMaker {
    StoreMaker::new(|p: &Path| Box::new(SlowDisk(FileStore(p.to_path_buf()))))
}

fn plot(
    job: &ovoid::device::Job,
    p: &ovoid::device::DeviceProfile,
    hs: HpglHandshake,
    baud: u32,
    journal: Option<PathBuf>,
) -> Result<SimResult, String> {
    let sim = SimDevice::spawn(
        p,
        SimOptions {
            speed: speed(),
            baud: Some(baud),
            ..SimOptions::default()
        },
    )
    .map_err(|e| e.to_string())?;
    let serial = serial_for(p, hs);
    let port = open(
        sim.path(),
        &serial,
        &OpenOptions::from_serial(&serial, Some(baud)),
    )
    .map_err(|e| e.to_string())?;
    let mut io = Io::new(port, Duration::from_secs(5));
    let so = StreamOptions {
        hpgl_handshake: hs,
        journal_store: journal.is_some().then(slow_disk),
        journal,
        lookahead: std::env::var("OVOID_LINK_BENCH_LOOKAHEAD")
            .ok()
            .and_then(|s| s.parse().ok())
            .unwrap_or_default(),
        ..StreamOptions::default()
    };
    let r = stream_job(
        &mut io,
        JobRun {
            job,
            profile: p,
            plan: &Plan::full(),
            journal: Journal::new(job, &p.name),
        },
        &so,
        Operator {
            progress: &mut Silent,
            cancel: &CancelToken::new(),
        },
    );
    drop(io);
    let d = sim.finish().ok_or("the device failed")?;
    r.map_err(|s| s.error.to_string())?;
    Ok(d)
}

/// The plot time of an ideal sender on a line of `baud` into a buffer of
/// `buffer` bytes, with the plotter's parser as the simulated one: bytes go
/// at the line rate whenever the buffer has room; a command's bytes leave
/// the buffer when the parser reads it, once it has all arrived and the
/// command before it has started (the parser holds one instruction ahead of
/// the one executing); each command starts when it is read and the one
/// before is done, and takes the time model's seconds. No flow control,
/// round trip or journal can do better; unlike max(motion, bytes ÷ rate) it
/// counts the stretches where the buffer cannot hold enough short moves to
/// cover the line's pace.
fn fed_bound(job: &ovoid::device::Job, p: &ovoid::device::DeviceProfile, baud: u32) -> f64 {
    let byte = 10.0 / f64::from(baud);
    let before = ovoid::sim::time_before(job, p);
    let cap = p.serial.buffer_bytes as f64;
    // Cumulative byte ends and read times of the commands so far.
    let mut ends: Vec<f64> = Vec::with_capacity(job.commands.len());
    let mut read: Vec<f64> = Vec::with_capacity(job.commands.len());
    let (mut arrived, mut done, mut started, mut total) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for (i, c) in job.commands.iter().enumerate() {
        let len = job.command_bytes(c).len() as f64;
        total += len;
        // Room for its last byte once the commands up to `total - cap`
        // have been read.
        let need = total - cap;
        let room = if need <= 0.0 {
            0.0
        } else {
            let k = ends.partition_point(|&e| e < need);
            read.get(k).copied().unwrap_or(started)
        };
        arrived = (arrived + len * byte).max(room + len.min(cap) * byte);
        let parsed = arrived.max(started);
        started = parsed.max(done);
        done = started + (before[i + 1] - before[i]).max(0.0);
        ends.push(total);
        read.push(parsed);
    }
    done
}

fn main() {
    let reg = DeviceRegistry::builtin().expect("profiles");
    let deck =
        ovoid::deck::parse_file(&Path::new(env!("CARGO_MANIFEST_DIR")).join("decks/wave.deck"))
            .expect("deck");
    let ropts = RenderOptions {
        layout: Layout::Layers,
        margin: 15.0,
        // The outlines only, as the figures before creases were measured:
        // the link-heavier job of the two (creases add moves, not bytes
        // per second of motion).
        creases: false,
        frames: Some(FrameRange {
            first: 1,
            last: Some(4),
        }),
        ..RenderOptions::default()
    };
    let frames = render::render_frames(&deck, &ropts).expect("render");
    let sheets = render::compose(&frames, &ropts).expect("compose");
    println!(
        "journal fsync {} ms (simulated), clock x{}; bound = max(motion, bytes ÷ link rate); \
         fed = an ideal sender's plot time (fed_bound); idle = time the device was not moving; \
         excess = plot time over the bound",
        FSYNC.as_millis(),
        speed()
    );
    println!(
        "{:<12} {:<8} {:>6} {:>8} {:>8} {:>8} {:>8} {:>7} {:>8} {:>8} {:>9}",
        "device",
        "hs",
        "baud",
        "plot s",
        "motion s",
        "link s",
        "fed s",
        "idle %",
        "excess %",
        "over fed",
        "vs no-jnl"
    );
    let cases = [
        ("hp7475a", HpglHandshake::Query),
        ("hp7475a", HpglHandshake::XonXoff),
        ("hp7475a", HpglHandshake::EnqAck),
        ("grbl-servo", HpglHandshake::Query),
        ("marlin-servo", HpglHandshake::Query),
    ];
    let mut worst = (0.0f64, 0.0f64);
    let mut worst_fed = 0.0f64;
    let only = std::env::var("OVOID_LINK_BENCH").unwrap_or_default();
    for (dev, hs) in cases {
        if !(dev.contains(&only) || format!("{hs:?}").contains(&only)) {
            continue;
        }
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
        let hs_name = if dev.starts_with("hp") {
            format!("{hs:?}")
        } else {
            "own".to_string()
        };
        for baud in [9600, 115200] {
            let dir = tempfile::tempdir().expect("tempdir");
            let base = plot(&job, &p, hs, baud, None);
            let d = plot(&job, &p, hs, baud, Some(dir.path().join("bench.journal")));
            let (base, d) = match (base, d) {
                (Ok(b), Ok(d)) => (b, d),
                (Err(e), _) | (_, Err(e)) => {
                    println!("{dev:<12} {hs_name:<8} {baud:>6} failed: {e}");
                    continue;
                }
            };
            let link = d.received as f64 * 10.0 / f64::from(baud);
            let bound = d.busy_s.max(link);
            let fed = fed_bound(&job, &p, baud);
            let over_fed = 100.0 * (d.elapsed_s / fed - 1.0);
            worst_fed = worst_fed.max(over_fed);
            let idle = 100.0 * (d.elapsed_s - d.busy_s).max(0.0) / d.elapsed_s;
            let excess = 100.0 * (d.elapsed_s / bound - 1.0);
            // Idle the link forces (bytes take longer than the moves) is
            // not the sender's: count only the idle beyond it.
            let idle_own = 100.0 * (d.elapsed_s - bound).max(0.0) / d.elapsed_s;
            worst = (worst.0.max(idle_own), worst.1.max(excess));
            println!(
                "{:<12} {:<8} {:>6} {:>8.2} {:>8.2} {:>8.2} {:>8.2} {:>6.1}% {:>7.2}% {:>7.2}% {:>8.3}x   overflows {}",
                dev,
                hs_name,
                baud,
                d.elapsed_s,
                d.busy_s,
                link,
                fed,
                idle,
                excess,
                over_fed,
                d.elapsed_s / base.elapsed_s,
                d.overflows
            );
        }
    }
    println!(
        "worst: device idle beyond what the link rate forces {:.2}% (target ≤ 1%), plot time over \
         max(motion, link) {:.2}%, over the ideal sender's time {:.2}% (target ≤ 2%)",
        worst.0, worst.1, worst_fed
    );
}
