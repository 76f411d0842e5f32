//! Bounded memory: the real binary under a memory ceiling of 300 MB,
//! on every bundled deck and on a billion-frame `repeat`.
//!
//! The ceiling is the data limit of the child (`ulimit -d`, which counts
//! the heap and every private writable mapping): past it an allocation
//! fails and the process aborts. Long runs are also watched through
//! `/proc/PID/status` (the resident high-water mark, `VmHWM`) and stopped
//! after a few seconds: what is asserted is that memory stayed bounded while
//! they ran, not how far they got.

use std::path::Path;
use std::process::{Child, Command, ExitStatus, Stdio};
use std::time::{Duration, Instant};

use crate::util::bin::text;
use crate::util::decks;

/// The ceiling, in KiB (the unit of `ulimit -d` and of `VmHWM`).
const CEILING_KIB: u64 = 300 * 1024;

/// A figure of one ball drawn a billion times.
const BILLION: &str = "ellipsoid ball 20 30 15\n\
                       view 0 0 400\n\
                       shift 0 0 400\n\
                       repeat 1000000000\n\
                       \x20 rotate 1 y ball\n\
                       \x20 draw\n\
                       end\n";

/// `ovoid args` in `dir` under the ceiling, its standard output piped and
/// its standard error into `stderr`.
fn spawn_capped(args: &[&str], dir: &Path, stderr: std::fs::File) -> Child {
    Command::new("sh")
        .arg("-c")
        .arg(format!("ulimit -d {CEILING_KIB} && exec \"$0\" \"$@\""))
        .arg(env!("CARGO_BIN_EXE_ovoid"))
        .args(args)
        .current_dir(dir)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(stderr)
        .spawn()
        .expect("sh runs the ovoid binary")
}

/// The child's resident high-water mark in KiB, while it lives.
fn high_water(child: &Child) -> Option<u64> {
    let status = std::fs::read_to_string(format!("/proc/{}/status", child.id())).ok()?;
    status
        .lines()
        .find_map(|l| l.strip_prefix("VmHWM:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
}

/// How a watched run ended.
struct Watched {
    /// The exit status, or `None` when it was still running at the end
    /// of the watch and was killed.
    status: Option<ExitStatus>,
    /// The largest high-water mark seen, KiB.
    peak: u64,
    stdout: String,
    stderr: String,
}

/// Runs `ovoid args` under the ceiling for at most `watch`, sampling its
/// memory, and kills it if it is still running then.
fn watch(args: &[&str], dir: &Path, watch: Duration) -> Watched {
    watch_until(args, dir, watch, |_| false)
}

/// [`watch`], but the run is also stopped as soon as its standard error
/// so far satisfies `enough` (no fixed wait on a loaded machine).
fn watch_until(
    args: &[&str],
    dir: &Path,
    watch: Duration,
    enough: impl Fn(&str) -> bool,
) -> Watched {
    let log = tempfile::NamedTempFile::new().unwrap();
    let mut child = spawn_capped(args, dir, log.reopen().unwrap());
    let start = Instant::now();
    let mut peak = 0;
    let stderr = || text(&std::fs::read(log.path()).unwrap_or_default());
    let status = loop {
        if let Some(kib) = high_water(&child) {
            peak = peak.max(kib);
        }
        if let Some(status) = child.try_wait().expect("wait for ovoid") {
            break Some(status);
        }
        if start.elapsed() > watch || enough(&stderr()) {
            child.kill().expect("kill ovoid");
            child.wait().expect("reap ovoid");
            break None;
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    let out = child.wait_with_output().expect("ovoid's output");
    Watched {
        status,
        peak,
        stdout: text(&out.stdout),
        stderr: stderr(),
    }
}

/// Asserts that a watched run neither broke the ceiling nor failed.
fn assert_bounded(run: &Watched, what: &str) {
    assert!(
        run.peak < CEILING_KIB,
        "{what}: {} MiB resident, over the ceiling\n{}",
        run.peak / 1024,
        run.stderr
    );
    if let Some(status) = run.status {
        assert!(
            status.success(),
            "{what} failed under the ceiling ({status}):\n{}{}",
            run.stdout,
            run.stderr
        );
    }
}

fn billion_deck() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("billion.deck"), BILLION).unwrap();
    dir
}

#[test]
fn check_of_a_billion_frames_stays_under_the_ceiling() {
    let dir = billion_deck();
    // Stopped once it has shown its progress (after two seconds), or
    // after a minute.
    let run = watch_until(
        &["check", "billion.deck"],
        dir.path(),
        Duration::from_secs(60),
        |err| err.contains("checking 1000000000 frames"),
    );
    assert_bounded(&run, "check of a billion frames");
    assert!(run.status.is_none(), "a billion frames checked so soon?");
    // Not silent: after two seconds it says what it is doing.
    assert!(
        run.stderr.contains("checking 1000000000 frames"),
        "no progress: {}",
        run.stderr
    );
}

#[test]
fn check_of_a_frame_range_of_a_billion_checks_only_those() {
    let dir = billion_deck();
    let run = watch(
        &["check", "billion.deck", "--frames", "2-5"],
        dir.path(),
        Duration::from_secs(60),
    );
    assert_eq!(
        run.status.map(|s| s.success()),
        Some(true),
        "{}",
        run.stderr
    );
    assert!(
        run.stdout.contains("frames: 1000000000"),
        "the deck's frame count: {}",
        run.stdout
    );
    assert!(
        run.stdout.contains("checked: frames 2-5 (4 frames)"),
        "{}",
        run.stdout
    );
}

#[test]
fn render_of_a_billion_frames_to_files_stays_under_the_ceiling() {
    let dir = billion_deck();
    // Fitting the page needs every frame's extent first: this pass runs
    // for hours on a billion frames, and must stay small while it does.
    let run = watch_until(
        &["render", "billion.deck", "-o", "out/b"],
        dir.path(),
        Duration::from_secs(60),
        |err| err.contains("measuring 1000000000 frames"),
    );
    assert_bounded(&run, "render of a billion frames");
    assert!(run.status.is_none(), "a billion frames rendered so soon?");
    assert!(
        run.stderr
            .contains("1000000000 frames: the page is fitted to all of them"),
        "{}",
        run.stderr
    );
    // With a fixed scale the files are written as the frames are drawn.
    let run = watch_until(
        &["render", "billion.deck", "--scale", "0.5", "-o", "out/s"],
        dir.path(),
        Duration::from_secs(60),
        |err| err.contains("drawing 1000000000 frames"),
    );
    assert_bounded(&run, "render --scale of a billion frames");
    assert!(run.status.is_none(), "a billion frames rendered so soon?");
    assert!(
        run.stderr.contains("drawing 1000000000 frames"),
        "no progress: {}",
        run.stderr
    );
    // Killed half-way: nothing appears under the final names.
    let out = dir.path().join("out");
    let finals: Vec<_> = std::fs::read_dir(&out)
        .map(|d| {
            d.filter_map(|e| e.ok())
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .filter(|n| n.ends_with(".svg"))
                .collect()
        })
        .unwrap_or_default();
    assert!(finals.is_empty(), "files of a killed render: {finals:?}");
    // A range is drawn and written, one file per frame (numbered by its
    // frame, each holding its frame's layer).
    let run = watch(
        &["render", "billion.deck", "--frames", "7-9", "-o", "out/r"],
        dir.path(),
        Duration::from_secs(60),
    );
    assert_eq!(
        run.status.map(|s| s.success()),
        Some(true),
        "{}",
        run.stderr
    );
    assert_bounded(&run, "render --frames 7-9 of a billion frames");
    for frame in 7..=9 {
        let svg = std::fs::read_to_string(out.join(format!("r-{frame:04}.svg"))).unwrap();
        assert!(
            svg.contains(&format!("frame {frame:04}")),
            "frame {frame}'s layer"
        );
    }
    assert!(!out.join("r-0001.svg").exists() && !out.join("r-0010.svg").exists());
}

#[test]
fn a_contact_sheet_or_layers_of_a_billion_frames_is_refused_up_front() {
    let dir = billion_deck();
    let cases: [&[&str]; 6] = [
        &["render", "billion.deck", "-o", "out/t.svg", "--tile", "4x3"],
        &["render", "billion.deck", "-o", "out/t.svg", "--layers"],
        &["render", "billion.deck", "-o", "out/t", "--format", "json"],
        &["preview", "billion.deck", "-o", "out/p.png"],
        &["preview", "billion.deck", "-o", "out/p.apng"],
        &[
            "render",
            "billion.deck",
            "-o",
            "out/t",
            "--format",
            "hpgl",
            "--device",
            "hp7475a",
        ],
    ];
    for args in cases {
        let run = watch(args, dir.path(), Duration::from_secs(30));
        let status = run.status.unwrap_or_else(|| {
            panic!("{args:?}: still running after 30 s instead of refusing at once")
        });
        assert_eq!(status.code(), Some(1), "{args:?}: {}", run.stderr);
        assert!(
            run.stderr.contains("1000000000 frames"),
            "{args:?}: the count is not said: {}",
            run.stderr
        );
        assert!(run.stderr.contains("--frames"), "{}", run.stderr);
        assert!(!dir.path().join("out").exists(), "{args:?} wrote something");
    }
}

#[test]
fn an_animation_is_encoded_a_picture_at_a_time() {
    // 48 frames of A4 at 150 dpi: 8.7 MB a picture, 418 MB had they all
    // been held; one at a time they fit.
    let out = tempfile::tempdir().unwrap();
    let apng = out.path().join("walk.apng");
    let run = watch(
        &[
            "preview",
            "decks/walk.deck",
            "--dpi",
            "150",
            "-o",
            apng.to_str().unwrap(),
        ],
        &decks::repo(),
        Duration::from_secs(600),
    );
    assert!(
        run.status.is_some(),
        "preview --animate took over 10 minutes"
    );
    assert_bounded(&run, "preview --animate --dpi 150 of walk");
    let bytes = std::fs::read(&apng).unwrap();
    let reader = png::Decoder::new(std::io::Cursor::new(bytes))
        .read_info()
        .unwrap();
    let info = reader.info();
    assert_eq!((info.width, info.height), (1240, 1754));
    assert_eq!(info.animation_control().map(|a| a.num_frames), Some(48));
}

#[test]
fn every_bundled_deck_renders_under_the_ceiling() {
    let out = tempfile::tempdir().unwrap();
    for deck in decks::decks() {
        let d = deck.to_str().unwrap();
        let stem = out.path().join(deck.file_stem().unwrap());
        let stem = stem.to_str().unwrap();
        let tile = format!("{stem}-tile.svg");
        let png = format!("{stem}.png");
        let apng = format!("{stem}.apng");
        for args in [
            vec!["check", d],
            vec!["render", d, "-o", stem],
            vec!["render", d, "--tile", "4x3", "-o", &tile],
            vec!["render", d, "--layers", "-o", &tile],
            vec!["preview", d, "-o", &png],
            vec!["preview", d, "-o", &apng],
        ] {
            let run = watch(&args, &decks::repo(), Duration::from_secs(300));
            assert!(run.status.is_some(), "{args:?} took over 5 minutes");
            assert_bounded(&run, &format!("{args:?}"));
        }
    }
}
