//! The link against real Grbl 1.1h: Grbl's own source, built for the host
//! by `../shared/vendor/build-grbl-sim.sh` (grbl-sim), speaking on a
//! pseudo-terminal as the board would. Its step log (the machine position,
//! in steps, every 10 µs of simulated time: every step) is compared with the
//! job: the machine passed through every move's end point, in order, none
//! lost.
//!
//! The firmware is test equipment: nothing of it is linked or shipped. The
//! tests skip, saying so, when it cannot be built (no `../shared/vendor`,
//! no gcc or make); with `OVOID_REQUIRE_GRBL_SIM=1` (CI) they fail instead.
//! `OVOID_GRBL_SIM=PATH` uses a grbl_sim.exe built elsewhere.

use std::io::{Read, Write};
use std::os::fd::AsRawFd;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex, MutexGuard, OnceLock};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use serialport::{SerialPort, TTYPort};

use crate::util::bin::{self, ovoid_in};

/// Grbl's default steps per mm ($100, $101), which the tests keep.
const STEPS_PER_MM: f64 = 250.0;

/// The grbl-sim executable, built once per test run; `None` (after saying
/// why) when it cannot be had.
fn grbl_sim() -> Option<PathBuf> {
    static EXE: OnceLock<Result<PathBuf, String>> = OnceLock::new();
    let exe = EXE.get_or_init(|| {
        if let Some(p) = std::env::var_os("OVOID_GRBL_SIM") {
            let p = PathBuf::from(p);
            return if p.is_file() {
                Ok(p)
            } else {
                Err(format!("OVOID_GRBL_SIM={} is not a file", p.display()))
            };
        }
        let script =
            Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/vendor/build-grbl-sim.sh");
        if !script.is_file() {
            return Err(format!("{} not found", script.display()));
        }
        let out = Path::new(env!("CARGO_TARGET_TMPDIR")).join("grbl-sim");
        let exe = out.join("grbl_sim.exe");
        if exe.is_file() {
            return Ok(exe);
        }
        let built = Command::new("bash")
            .arg(&script)
            .arg(&out)
            .output()
            .map_err(|e| format!("cannot run {}: {e}", script.display()))?;
        if built.status.success() && exe.is_file() {
            Ok(exe)
        } else {
            Err(format!(
                "{} failed: {}{}",
                script.display(),
                String::from_utf8_lossy(&built.stdout),
                String::from_utf8_lossy(&built.stderr)
            ))
        }
    });
    match exe {
        Ok(p) => Some(p.clone()),
        Err(why) => {
            assert!(
                std::env::var_os("OVOID_REQUIRE_GRBL_SIM").is_none(),
                "real Grbl required (OVOID_REQUIRE_GRBL_SIM) but not available: {why}"
            );
            eprintln!("skipped: real Grbl firmware not available ({why})");
            None
        }
    }
}

/// A device profile like the built-in `grbl-servo` but quick, so that the
/// slower-than-real-time simulation keeps the tests short.
const FAST_PROFILE: &str = r#"
name = "grbl-fast"
model = "Grbl 1.1h (grbl-sim)"
protocol = "gcode"
dialect = "grbl"
unit_mm = 1.0
decimals = 3
pens = 1

[pen]
mode = "spindle"
down_s = 1000.0
down_delay_s = 0.05
up_delay_s = 0.05

[motion]
draw_speed_mm_s = 250.0
travel_speed_mm_s = 250.0
draw_accel_mm_s2 = 4000.0
travel_accel_mm_s2 = 4000.0
junction_deviation_mm = 0.01
planner_blocks = 15
travel_x = [0.0, 300.0]
travel_y = [0.0, 220.0]

[serial]
baud = 115200
data_bits = 8
parity = "none"
stop_bits = 1
flow_control = "none"
handshake = "char-count"
buffer_bytes = 128
max_line_bytes = 80

[[paper]]
name = "a4"
width_mm = 297.0
height_mm = 210.0
x_range = [5.0, 292.0]
y_range = [5.0, 205.0]
origin_mm = [0.0, 0.0]
rotation = 0
"#;

/// Grbl's settings for the fast profile: rates and accelerations to match.
const FAST_SETTINGS: [&str; 4] = ["$110=15000", "$111=15000", "$120=4000", "$121=4000"];

/// Keep `port` out of the processes this test starts. serialport opens a
/// pty's master without close-on-exec, so an `ovoid` started later would
/// hold it open: pulling the cable (closing it here) would then not hang up
/// the port `ovoid` reads.
fn private(port: TTYPort) -> TTYPort {
    use nix::fcntl::{FcntlArg, FdFlag, fcntl};
    fcntl(port.as_raw_fd(), FcntlArg::F_SETFD(FdFlag::FD_CLOEXEC)).expect("close-on-exec");
    port
}

/// A command that runs grbl-sim with both of its threads on one core
/// (`taskset`, when there is one).
///
/// grbl-sim runs Grbl's main loop and the simulated AVR (its timers and the
/// UART's interrupts) as two threads, which share Grbl's serial ring
/// buffers and the UART's control register with none of the atomicity an
/// AVR interrupt has. On two cores at once the transmit side can be left
/// enabled with its buffer empty (the main loop sets the enable bit just
/// after the "interrupt" cleared it), and it then sends the stale buffer
/// round and round: bytes repeated (`okk`), a report without its head, an
/// `ok` lost. On one core, as on the AVR, that window is all but closed.
fn on_one_core(exe: &Path) -> Command {
    let taskset = Command::new("taskset")
        .arg("--version")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success());
    if taskset {
        let mut c = Command::new("taskset");
        c.args(["--cpu-list", "0"]).arg(exe);
        c
    } else {
        Command::new(exe)
    }
}

/// A pty pair, both ends private to this process.
fn pty_pair() -> (TTYPort, TTYPort) {
    // One pair at a time with the simulated devices of other tests (the
    // slave's name is not thread-safe to get).
    let (master, slave) = ovoid::simdev::pty_pair().expect("pty");
    (private(master), private(slave))
}

/// Bytes copied between the host's pty and Grbl's, until unplugged.
struct Relay {
    host_path: String,
    /// Held open so that the host side stays a live terminal between
    /// connections; dropped to unplug.
    host_slave: Option<TTYPort>,
    stop: Arc<AtomicBool>,
    threads: Vec<JoinHandle<()>>,
}

/// Grbl 1.1h on a pty, its working directory (EEPROM.DAT, the block log)
/// and the relay to the host's port.
struct Grbl {
    /// One Grbl at a time: it barely keeps up with real time on its own.
    _turn: MutexGuard<'static, ()>,
    child: Child,
    dir: tempfile::TempDir,
    /// Grbl's side: the master of the pty whose slave is Grbl's stdio.
    grbl: Arc<Mutex<TTYPort>>,
    relay: Option<Relay>,
}

fn read_until(port: &mut TTYPort, what: &str, within: Duration) -> String {
    let t0 = Instant::now();
    let mut got = Vec::new();
    let mut buf = [0u8; 256];
    while t0.elapsed() < within {
        match port.read(&mut buf) {
            Ok(n) => got.extend_from_slice(&buf[..n]),
            Err(e) if e.kind() == std::io::ErrorKind::TimedOut => {}
            Err(e) => panic!("reading Grbl: {e}"),
        }
        if String::from_utf8_lossy(&got).contains(what) {
            return String::from_utf8_lossy(&got).to_string();
        }
    }
    panic!(
        "Grbl did not say {what:?} within {within:?}; it said {:?}",
        String::from_utf8_lossy(&got)
    );
}

impl Grbl {
    /// Start Grbl, wait for its banner, apply `settings` (each answered
    /// `ok`), then connect the host's port.
    fn start(exe: &Path, settings: &[&str]) -> Grbl {
        static TURN: Mutex<()> = Mutex::new(());
        let turn = TURN.lock().unwrap_or_else(|e| e.into_inner());
        let dir = tempfile::tempdir().expect("tempdir");
        let (mut master, slave) = pty_pair();
        let slave_path = slave.name().expect("pty name");
        let stdio = || {
            std::fs::OpenOptions::new()
                .read(true)
                .write(true)
                .open(&slave_path)
                .expect("open Grbl's pty")
        };
        let child = on_one_core(exe)
            // The block log: a line for each block the planner took.
            .args(["-n", "-s", "/dev/null", "-b", "blocks.txt"])
            .current_dir(dir.path())
            .stdin(Stdio::from(stdio()))
            .stdout(Stdio::from(stdio()))
            .stderr(Stdio::null())
            .spawn()
            .expect("grbl_sim runs");
        drop(slave);
        master
            .set_timeout(Duration::from_millis(50))
            .expect("timeout");
        read_until(&mut master, "Grbl 1.1h", Duration::from_secs(20));
        for s in settings {
            master
                .write_all(format!("{s}\n").as_bytes())
                .expect("write");
            read_until(&mut master, "ok\r\n", Duration::from_secs(10));
        }
        let mut g = Grbl {
            _turn: turn,
            child,
            dir,
            grbl: Arc::new(Mutex::new(master)),
            relay: None,
        };
        g.plug();
        g
    }

    /// Connect a new host port (a new pty path, as a re-plugged adapter may
    /// get).
    fn plug(&mut self) {
        assert!(self.relay.is_none(), "already plugged");
        let (host_master, host_slave) = pty_pair();
        let host_path = host_slave.name().expect("pty name");
        let stop = Arc::new(AtomicBool::new(false));
        let mut threads = Vec::new();
        let mut host_rx = private(host_master.try_clone_native().expect("clone"));
        let mut host_tx = host_master;
        host_rx
            .set_timeout(Duration::from_millis(20))
            .expect("timeout");
        let grbl = Arc::clone(&self.grbl);
        let s = Arc::clone(&stop);
        // host → Grbl
        threads.push(std::thread::spawn(move || {
            let mut buf = [0u8; 256];
            while !s.load(Ordering::SeqCst) {
                match host_rx.read(&mut buf) {
                    Ok(n) => {
                        grbl.lock()
                            .expect("grbl port")
                            .write_all(&buf[..n])
                            .expect("write to Grbl");
                    }
                    Err(e) if e.kind() == std::io::ErrorKind::TimedOut => {}
                    Err(_) => std::thread::sleep(Duration::from_millis(5)),
                }
            }
        }));
        // Grbl → host
        let mut grbl_rx = private(
            self.grbl
                .lock()
                .expect("grbl port")
                .try_clone_native()
                .expect("clone"),
        );
        grbl_rx
            .set_timeout(Duration::from_millis(20))
            .expect("timeout");
        let s = Arc::clone(&stop);
        threads.push(std::thread::spawn(move || {
            let mut buf = [0u8; 256];
            while !s.load(Ordering::SeqCst) {
                match grbl_rx.read(&mut buf) {
                    Ok(n) => {
                        // Nobody reading (between connections): lost, as
                        // on a real line.
                        let _ = host_tx.write_all(&buf[..n]);
                    }
                    Err(e) if e.kind() == std::io::ErrorKind::TimedOut => {}
                    Err(_) => std::thread::sleep(Duration::from_millis(5)),
                }
            }
        }));
        self.relay = Some(Relay {
            host_path,
            host_slave: Some(host_slave),
            stop,
            threads,
        });
    }

    /// Pull the cable: the host's port goes dead; Grbl runs on with what it
    /// holds.
    fn unplug(&mut self) {
        if let Some(mut r) = self.relay.take() {
            r.stop.store(true, Ordering::SeqCst);
            for t in r.threads.drain(..) {
                let _ = t.join();
            }
            r.host_slave.take();
        }
    }

    fn port(&self) -> &str {
        &self.relay.as_ref().expect("plugged").host_path
    }

    /// Bytes straight to Grbl, as from a button or a second program
    /// (real-time commands: `!` feed hold, `~` cycle start).
    fn inject(&self, bytes: &[u8]) {
        self.grbl
            .lock()
            .expect("grbl port")
            .write_all(bytes)
            .expect("inject");
    }

    /// The block log as far as it is written: a line `X, Y, Z, V²` for
    /// each block the planner took, the position it ends at in steps as
    /// grbl-sim adds up the blocks it logged.
    fn block_log(&self) -> Vec<(i64, i64)> {
        let text = std::fs::read_to_string(self.dir.path().join("blocks.txt")).unwrap_or_default();
        text.lines()
            .filter_map(|l| {
                let mut f = l.split(',').map(str::trim);
                Some((f.next()?.parse().ok()?, f.next()?.parse().ok()?))
            })
            .collect()
    }

    /// Blocks Grbl has planned so far.
    fn blocks_started(&self) -> usize {
        self.block_log().len()
    }

    /// Let Grbl finish what it holds and exit (grbl-sim's exit byte), then
    /// read the moves it planned, each as its displacement in steps.
    fn executed(mut self) -> Vec<(i64, i64)> {
        self.unplug();
        self.inject(&[0x06]);
        let t0 = Instant::now();
        while self.child.try_wait().ok().flatten().is_none() {
            assert!(t0.elapsed() < Duration::from_secs(60), "Grbl did not exit");
            std::thread::sleep(Duration::from_millis(20));
        }
        displacements(&self.block_log())
    }

    /// Wait until Grbl has started `n` blocks (or the time is up).
    fn wait_blocks(&self, n: usize, within: Duration) {
        let t0 = Instant::now();
        while self.blocks_started() < n && t0.elapsed() < within {
            std::thread::sleep(Duration::from_millis(50));
        }
    }
}

impl Drop for Grbl {
    fn drop(&mut self) {
        self.unplug();
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// Each position's displacement from the one before (the first from the
/// origin).
fn displacements(positions: &[(i64, i64)]) -> Vec<(i64, i64)> {
    let mut at = (0, 0);
    positions
        .iter()
        .map(|&p| {
            let d = (p.0 - at.0, p.1 - at.1);
            at = p;
            d
        })
        .collect()
}

/// The moves of a G-code file as displacements in Grbl's steps, with moves
/// that do not go anywhere left out (Grbl plans no block for them).
fn job_moves(gcode: &str) -> Vec<(i64, i64)> {
    displacements(&job_targets(gcode))
}

/// The targets of a G-code file's moves in Grbl's steps, each once.
fn job_targets(gcode: &str) -> Vec<(i64, i64)> {
    let (mut x, mut y) = (0.0f64, 0.0f64);
    let mut at: Option<(i64, i64)> = Some((0, 0));
    let mut out = Vec::new();
    for line in gcode.lines() {
        let words: Vec<&str> = line.split_whitespace().collect();
        if !words
            .iter()
            .any(|w| matches!(*w, "G0" | "G1" | "G00" | "G01"))
        {
            continue;
        }
        for w in &words {
            if let Some(v) = w.strip_prefix('X') {
                x = v.parse().expect("X");
            } else if let Some(v) = w.strip_prefix('Y') {
                y = v.parse().expect("Y");
            }
        }
        let p = (
            (x * STEPS_PER_MM).round() as i64,
            (y * STEPS_PER_MM).round() as i64,
        );
        if at != Some(p) {
            out.push(p);
            at = Some(p);
        }
    }
    out
}

/// Compare the moves Grbl planned with the job's, both as displacements.
///
/// grbl-sim logs a block when a byte time passes with a new block in the
/// planner, so when several lines are planned within one byte time (a
/// backlog meeting a burst of short blocks) only the last is logged; the
/// position it logs adds up the logged blocks only, so each logged line's
/// displacement is exactly its own block's. The logged blocks must then be
/// the job's moves in order with some left out (`got` a subsequence of
/// `want`): a move out of order, twice, or damaged on the wire (another
/// displacement) fails. A line lost on the wire fails too: the next move,
/// absolute, then goes from the move before the lost one and its
/// displacement is no move of the job — unless that block is itself one the
/// log left out, so the log must also cover at least `coverage` of the
/// moves. `extra` moves not in the job are allowed (a resume's travel to
/// where it starts again). Displacements agree within two steps: Grbl
/// rounds both ends of a move to steps in single precision.
fn in_order(want: &[(i64, i64)], got: &[(i64, i64)], extra: usize) -> Result<Vec<usize>, String> {
    let near = |a: (i64, i64), b: (i64, i64)| (a.0 - b.0).abs() <= 2 && (a.1 - b.1).abs() <= 2;
    let (mut w, mut foreign, mut matched) = (0, Vec::new(), Vec::new());
    for (k, g) in got.iter().enumerate() {
        match want[w..].iter().position(|m| near(*m, *g)) {
            Some(i) => {
                matched.push(w + i);
                w += i + 1;
            }
            None => foreign.push((k, *g)),
        }
    }
    if foreign.len() > extra {
        return Err(format!(
            "Grbl planned {} blocks that are no move of the job (in order) — first {:?}; \
             {} blocks logged for {} moves",
            foreign.len(),
            &foreign[..foreign.len().min(4)],
            got.len(),
            want.len()
        ));
    }
    Ok(matched)
}

/// The share of the job's moves the block log must show.
const COVERAGE: f64 = 0.85;

/// Check the runs of one job (a first run, then resumed runs): each run's
/// blocks are the job's moves in order, each resumed run may add `extra`
/// (its travel to where it starts again), and together they show the
/// moves at least [`COVERAGE`] of the time (a short job may lose one block
/// to the log's blind spot).
fn check_runs(want: &[(i64, i64)], runs: &[&[(i64, i64)]], extra: usize) {
    let mut seen = vec![false; want.len()];
    for (r, got) in runs.iter().enumerate() {
        let allowed = if r == 0 { 0 } else { extra };
        for i in in_order(want, got, allowed).unwrap_or_else(|e| panic!("run {r}: {e}")) {
            seen[i] = true;
        }
    }
    let shown = seen.iter().filter(|&&s| s).count();
    let share = shown as f64 / want.len().max(1) as f64;
    eprintln!(
        "block log: {shown} of {} moves ({:.1} %)",
        want.len(),
        100.0 * share
    );
    assert!(
        share + 1.0 / want.len().max(1) as f64 >= COVERAGE,
        "the block log shows only {:.1} % of the moves",
        100.0 * share
    );
}

fn check_moves(want: &[(i64, i64)], got: &[(i64, i64)]) {
    check_runs(want, &[got], 0);
}

/// `ovoid ARGS --devices DIR` in `dir`, DIR holding the fast profile.
fn ovoid(dir: &Path, args: &[&str]) -> Output {
    let devices = dir.join("devices");
    std::fs::create_dir_all(&devices).expect("devices dir");
    std::fs::write(devices.join("grbl-fast.toml"), FAST_PROFILE).expect("profile");
    let devices = devices.to_str().expect("path");
    let mut all = args.to_vec();
    all.extend(["--devices", devices]);
    ovoid_in(&all, dir)
}

/// What a run printed, both streams.
fn text(o: &Output) -> String {
    bin::text(&o.stdout) + &bin::text(&o.stderr)
}

/// A deck's first frame as G-code for the fast profile, drawn small (a few
/// seconds of plotting).
fn frame_file(dir: &Path, deck: &str) -> PathBuf {
    let file = dir.join("frame.gcode");
    let deck = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("decks")
        .join(deck);
    let o = ovoid(
        dir,
        &[
            "render",
            deck.to_str().expect("path"),
            "--frames",
            "1",
            "--scale",
            "0.3",
            "--format",
            "gcode",
            "--device",
            "grbl-fast",
            "-o",
            file.to_str().expect("path"),
        ],
    );
    assert!(o.status.success(), "{}", text(&o));
    file
}

/// A hand-written G-code file `name` in `dir`, and its moves.
fn gcode_file(dir: &Path, name: &str, gcode: &str) -> (PathBuf, Vec<(i64, i64)>) {
    let file = dir.join(name);
    std::fs::write(&file, gcode).expect("write");
    (file, job_moves(gcode))
}

fn send(dir: &Path, file: &Path, port: &str, extra: &[&str]) -> Output {
    let mut args = vec![
        "send",
        file.to_str().expect("path"),
        "--device",
        "grbl-fast",
        "--port",
        port,
    ];
    args.extend_from_slice(extra);
    ovoid(dir, &args)
}

#[test]
fn a_frame_plots_cleanly_and_every_move_is_executed_in_order() {
    let Some(exe) = grbl_sim() else { return };
    let dir = tempfile::tempdir().expect("tempdir");
    let file = frame_file(dir.path(), "wave.deck");
    let gcode = std::fs::read_to_string(&file).expect("gcode");
    let want = job_moves(&gcode);
    let grbl = Grbl::start(&exe, &FAST_SETTINGS);
    let o = send(dir.path(), &file, grbl.port(), &[]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(text(&o).contains("plotted"), "{}", text(&o));
    check_moves(&want, &grbl.executed());
}

#[test]
fn a_long_dwell_and_a_slow_move_are_not_taken_for_silence() {
    let Some(exe) = grbl_sim() else { return };
    let dir = tempfile::tempdir().expect("tempdir");
    // A 4 s move, then a 4 s dwell queued behind it, with a 2.5 s timeout:
    // Grbl says nothing for longer than the timeout, but answers `?` (the
    // timeout leaves the simulated Grbl, which runs slower than real time
    // on a loaded machine, a second to answer it).
    let (file, want) = gcode_file(
        dir.path(),
        "slow.gcode",
        "G21\nG90\nM5\nG0 X10 Y10\nM3 S1000\nG1 X30 Y10 F300\nG4 P4\nG1 X30 Y12 F300\nM5\nG0 X0 Y0\n",
    );
    let grbl = Grbl::start(&exe, &FAST_SETTINGS);
    let t0 = Instant::now();
    let o = send(dir.path(), &file, grbl.port(), &["--timeout", "2.5"]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(
        t0.elapsed() > Duration::from_secs(8),
        "the job took its time"
    );
    check_moves(&want, &grbl.executed());
}

#[test]
fn a_feed_hold_waits_and_says_so_then_the_job_finishes() {
    let Some(exe) = grbl_sim() else { return };
    let dir = tempfile::tempdir().expect("tempdir");
    let (file, want) = gcode_file(
        dir.path(),
        "hold.gcode",
        "G21\nG90\nM5\nG0 X10 Y10\nM3 S1000\nG1 X40 Y10 F600\nG1 X40 Y20 F600\nM5\nG0 X0 Y0\n",
    );
    let grbl = Grbl::start(&exe, &FAST_SETTINGS);
    let port = grbl.port().to_string();
    let d = dir.path().to_path_buf();
    let f = file.clone();
    let sender = std::thread::spawn(move || send(&d, &f, &port, &["--timeout", "2.5"]));
    std::thread::sleep(Duration::from_secs(2));
    grbl.inject(b"!");
    // Held for longer than the timeout: nothing moves, Grbl reports Hold.
    std::thread::sleep(Duration::from_secs(5));
    grbl.inject(b"~");
    let o = sender.join().expect("sender");
    assert!(o.status.success(), "{}", text(&o));
    assert!(
        text(&o).contains("Hold"),
        "the wait was explained: {}",
        text(&o)
    );
    check_moves(&want, &grbl.executed());
}

#[test]
fn a_bad_line_reports_grbls_error_in_words() {
    let Some(exe) = grbl_sim() else { return };
    let dir = tempfile::tempdir().expect("tempdir");
    // G1 with no feed rate ever set: Grbl's error:22.
    let (file, _) = gcode_file(
        dir.path(),
        "bad.gcode",
        "G21\nG90\nM5\nG1 X10 Y10\nG0 X0 Y0\n",
    );
    let grbl = Grbl::start(&exe, &FAST_SETTINGS);
    let o = send(dir.path(), &file, grbl.port(), &[]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    assert!(text(&o).contains("error:22"), "{}", text(&o));
    assert!(text(&o).contains("feed rate"), "{}", text(&o));
}

#[test]
fn an_unplug_half_way_then_a_resume_draws_every_move() {
    let Some(exe) = grbl_sim() else { return };
    let dir = tempfile::tempdir().expect("tempdir");
    let file = frame_file(dir.path(), "bow.deck");
    let gcode = std::fs::read_to_string(&file).expect("gcode");
    let want = job_moves(&gcode);
    let mut grbl = Grbl::start(&exe, &FAST_SETTINGS);
    let port = grbl.port().to_string();
    let d = dir.path().to_path_buf();
    let f = file.clone();
    // A long timeout: this test is about the unplug, and grbl-sim (unlike
    // real Grbl, which takes `?` at once) reads `?` only when its receive
    // ring has room, so a status can wait behind a full ring.
    let sender = std::thread::spawn(move || send(&d, &f, &port, &["--timeout", "30"]));
    grbl.wait_blocks(want.len() / 2, Duration::from_secs(60));
    grbl.unplug();
    let o = sender.join().expect("sender");
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    let err = text(&o);
    assert!(err.contains("lost the connection"), "{err}");
    let resume = bin::resume_command(&err);
    // Grbl runs on with what it held; once it has planned all of it, the
    // blocks so far are the first run's.
    let mut first_run = grbl.blocks_started();
    loop {
        std::thread::sleep(Duration::from_secs(1));
        let now = grbl.blocks_started();
        if now == first_run {
            break;
        }
        first_run = now;
    }
    // Plugged in again (a new port path): the printed command, new port.
    grbl.plug();
    let mut words: Vec<String> = resume.split(' ').skip(1).map(str::to_string).collect();
    let at = words.iter().position(|w| w == "--port").expect("--port") + 1;
    words[at] = grbl.port().to_string();
    // The printed command names the profiles' folder itself.
    let args: Vec<&str> = words.iter().map(String::as_str).collect();
    let o = ovoid_in(&args, dir.path());
    assert!(o.status.success(), "{}", text(&o));
    // The first run, and the resumed one (which travels to where it starts
    // again: a move not in the job).
    let got = grbl.executed();
    let (first, resumed) = got.split_at(first_run.min(got.len()));
    check_runs(&want, &[first, resumed], 2);
}

#[test]
fn an_m0_in_a_file_is_the_operators_pause_not_a_hold_for_ever() {
    // A coloured job as `render --format gcode` writes it: the pen parked
    // and `M0` before the next colour. Sent to Grbl, `M0` holds the machine
    // until a cycle start that nothing sends; the link waited for ever,
    // reporting Hold. It is the host's pause (the operator asked, here
    // with stdin no terminal, at once) and the job goes on.
    let Some(exe) = grbl_sim() else { return };
    let dir = tempfile::tempdir().expect("tempdir");
    let (file, want) = gcode_file(
        dir.path(),
        "pens.gcode",
        "G21\nG90\nM5\nG0 X10 Y10\nM3 S1000\nG1 X30 Y10 F600\nM5\nG0 X0 Y0\n\
         M0 ; put in the #c82828 pen\nG0 X10 Y20\nM3 S1000\nG1 X30 Y20 F600\nM5\nG0 X0 Y0\n",
    );
    let grbl = Grbl::start(&exe, &FAST_SETTINGS);
    let port = grbl.port().to_string();
    let d = dir.path().to_path_buf();
    let f = file.clone();
    let (tx, rx) = std::sync::mpsc::channel();
    // A long timeout, as for the unplug: this test is about the pause, and
    // grbl-sim on a loaded machine can be slow to take its lines.
    std::thread::spawn(move || {
        let _ = tx.send(send(&d, &f, &port, &["--timeout", "30"]));
    });
    let o = rx
        .recv_timeout(Duration::from_secs(120))
        .expect("the send finished: M0 held Grbl and the link waited for ever");
    assert!(o.status.success(), "{}", text(&o));
    check_moves(&want, &grbl.executed());
}
