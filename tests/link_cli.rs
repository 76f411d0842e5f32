//! The command line over real pseudo-terminals: `ovoid sim-device` in one
//! process, `ovoid plot` / `ovoid send` in another; a fault stops the plot
//! with the command to resume, which then finishes it; Ctrl-C exits 130.

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::Duration;

use crate::util::link::*;
use crate::util::{ovoid_in, profile, repo, resume_command, text};

const OVOID: &str = env!("CARGO_BIN_EXE_ovoid");

/// A sim-device process, its port, and what else it prints (the port
/// again when it is plugged back in after an unplug).
struct Dev {
    child: Child,
    port: String,
    out: BufReader<std::process::ChildStdout>,
}

fn sim_device(device: &str, speed: f64, extra: &[&str], record: &Path) -> Dev {
    let mut child = Command::new(OVOID)
        .args(["sim-device", "--device", device])
        .args(["--speed", &speed.to_string()])
        .arg("--record")
        .arg(record)
        .args(extra)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("sim-device runs");
    let mut out = BufReader::new(child.stdout.take().expect("stdout"));
    let mut line = String::new();
    out.read_line(&mut line).expect("port line");
    let port = line.trim().to_string();
    assert!(port.starts_with("/dev/pts/"), "{port:?}");
    Dev { child, port, out }
}

impl Dev {
    /// Stop the device as a user would (Ctrl-C: it writes its record and
    /// exits 0) once the sender is done with it, and wait for it.
    fn stop(&mut self) -> std::process::ExitStatus {
        let ok = Command::new("kill")
            .args(["-INT", &self.child.id().to_string()])
            .status()
            .expect("kill");
        assert!(ok.success());
        self.child.wait().expect("sim-device exits")
    }
}

fn recorded_strokes(path: &Path) -> usize {
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(path).expect("record")).expect("json");
    v["strokes"].as_array().expect("strokes").len()
}

fn deck() -> PathBuf {
    repo().join("decks/bow.deck")
}

/// `ovoid render` of the bow deck's frames `frames` for `device` in
/// `format` (with `extra` flags), into `dir/bow.FORMAT`; the file and the
/// strokes the simulator draws from it.
fn rendered(
    dir: &Path,
    device: &str,
    format: &str,
    frames: &str,
    extra: &[&str],
) -> (PathBuf, usize) {
    let deck = deck();
    let mut args = vec!["render", deck.to_str().unwrap(), "--frames", frames];
    args.extend(extra);
    args.extend(["--format", format, "--device", device, "-o", "bow"]);
    let render = ovoid_in(&args, dir);
    assert!(render.status.success(), "{}", text(&render.stderr));
    let file = dir.join(format!("bow.{format}"));
    let bytes = std::fs::read(&file).expect("the rendered file");
    let n = strokes(&ovoid::sim::simulate(&bytes, &profile(device)).record).len();
    (file, n)
}

const DRAW: [&str; 6] = ["--frames", "1-2", "--layers", "--margin", "15", "--clip"];

#[test]
fn fault_message_names_the_resume_command_which_finishes_the_plot() {
    let dir = tempfile::tempdir().expect("tempdir");
    let journal = dir.path().join("bow.journal");
    let (rec1, rec2) = (dir.path().join("1.json"), dir.path().join("2.json"));
    let p = profile("grbl-servo");
    let job = deck_job(&deck(), &p, Some(2));
    let cut = (job.bytes.len() / 2).to_string();
    let mut d1 = sim_device("grbl-servo", 200.0, &["--disconnect-after", &cut], &rec1);
    let out = Command::new(OVOID)
        .current_dir(dir.path())
        .arg("plot")
        .arg(deck())
        .args(DRAW)
        .args([
            "--device",
            "grbl-servo",
            "--port",
            &d1.port,
            "--lookahead",
            "0",
        ])
        .arg("--journal")
        .arg(&journal)
        .output()
        .expect("plot runs");
    let err = String::from_utf8_lossy(&out.stderr).to_string();
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("lost the connection to the device"), "{err}");
    assert!(err.contains("strokes are known drawn"), "{err}");
    let resume = resume_command(&err);
    assert!(
        resume.contains(&format!("--resume {}", journal.display())),
        "{resume}"
    );
    let _ = d1.stop();
    // The device is back (a new pty): the same command with the new port.
    let mut d2 = sim_device("grbl-servo", 200.0, &[], &rec2);
    let words: Vec<String> = resume.split(' ').skip(1).map(str::to_string).collect();
    let at = words.iter().position(|w| w == "--port").expect("--port") + 1;
    let mut words = words;
    words[at] = d2.port.clone();
    let out = Command::new(OVOID)
        .current_dir(dir.path())
        .args(&words)
        .output()
        .expect("resume runs");
    let err = String::from_utf8_lossy(&out.stderr).to_string();
    assert!(out.status.success(), "{err}");
    assert!(err.contains("plotted"), "{err}");
    assert!(d2.stop().success());
    let (a, b) = (recorded_strokes(&rec1), recorded_strokes(&rec2));
    let n = job.strokes as usize;
    assert!(
        a + b >= n && a + b <= n + 1,
        "{a} + {b} strokes for a job of {n}"
    );
}

#[test]
fn send_streams_a_gcode_file() {
    let dir = tempfile::tempdir().expect("tempdir");
    let p = profile("marlin-servo");
    let job = deck_job(&deck(), &p, Some(1));
    let file = dir.path().join("bow.gcode");
    std::fs::write(&file, &job.files()[0]).expect("write");
    let rec = dir.path().join("r.json");
    let mut d = sim_device("marlin-servo", 200.0, &[], &rec);
    let out = ovoid_in(
        &[
            "send",
            file.to_str().unwrap(),
            "--device",
            "marlin-servo",
            "--port",
            &d.port,
            "--quiet",
        ],
        dir.path(),
    );
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(
        out.stderr.is_empty(),
        "--quiet prints nothing: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(d.stop().success());
    let want = strokes(&ovoid::sim::simulate(&job.files()[0], &p).record).len();
    assert_eq!(recorded_strokes(&rec), want);
    assert!(dir.path().join("bow.marlin-servo.journal").exists());
}

#[test]
fn ctrl_c_stops_cleanly_with_exit_130() {
    let dir = tempfile::tempdir().expect("tempdir");
    let rec = dir.path().join("r.json");
    // Slow enough that the plot is still running when interrupted.
    let mut d = sim_device("hp7475a", 2.0, &[], &rec);
    let child = Command::new(OVOID)
        .current_dir(dir.path())
        .arg("plot")
        .arg(deck())
        .args(DRAW)
        .args(["--device", "hp7475a", "--port", &d.port])
        .stderr(Stdio::piped())
        .spawn()
        .expect("plot runs");
    std::thread::sleep(Duration::from_millis(1500));
    let ok = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .expect("kill");
    assert!(ok.success());
    let out = child.wait_with_output().expect("plot exits");
    let err = String::from_utf8_lossy(&out.stderr).to_string();
    assert_eq!(out.status.code(), Some(130), "{err}");
    assert!(err.contains("interrupted by the user"), "{err}");
    assert!(err.contains("to resume: ovoid plot"), "{err}");
    let _ = d.stop();
    let j = ovoid::link::Journal::load(&dir.path().join("bow.hp7475a.journal")).expect("journal");
    assert!(!j.complete);
}

#[test]
fn plot_fits_the_drawing_to_the_device_as_render_does() {
    // With default options the page margin lies inside the HP 7475A's hard
    // clip; plot must widen it as render does, and draw what render writes.
    let dir = tempfile::tempdir().expect("tempdir");
    let (_, want) = rendered(dir.path(), "hp7475a", "hpgl", "1", &[]);
    assert!(want > 0);
    let rec = dir.path().join("r.json");
    let mut d = sim_device("hp7475a", 200.0, &[], &rec);
    let out = ovoid_in(
        &[
            "plot",
            deck().to_str().unwrap(),
            "--frames",
            "1",
            "--device",
            "hp7475a",
            "--port",
            &d.port,
        ],
        dir.path(),
    );
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(d.stop().success());
    assert_eq!(recorded_strokes(&rec), want);
}

#[test]
fn the_handshake_is_the_profiles_unless_overridden_and_the_first_line_says_which() {
    let dir = tempfile::tempdir().expect("tempdir");
    let (file, want) = rendered(dir.path(), "hp7470a", "hpgl", "1", &[]);
    // The HP 7470A profile says Xon/Xoff: that is what runs, and the first
    // line says so and where it came from.
    for (extra, says) in [
        (
            &[][..],
            "Xon/Xoff handshake (the profile's; --handshake to change)",
        ),
        (
            &["--handshake", "enq-ack"][..],
            "ENQ/ACK handshake (--handshake)",
        ),
    ] {
        let rec = dir.path().join("r.json");
        let mut d = sim_device("hp7470a", 200.0, &[], &rec);
        let mut args = vec!["send", file.to_str().unwrap(), "--device", "hp7470a"];
        args.extend(["--port", &d.port]);
        args.extend(extra);
        let out = ovoid_in(&args, dir.path());
        let err = text(&out.stderr);
        assert!(out.status.success(), "{err}");
        let first = err.lines().next().unwrap_or_default();
        assert!(first.starts_with("HP 7470A on /dev/pts/"), "{first}");
        assert!(first.contains(says), "{first}");
        assert!(d.stop().success());
        assert_eq!(recorded_strokes(&rec), want);
    }
    // A G-code device has its own: --handshake is refused before the port
    // is opened.
    let p = profile("grbl-servo");
    let job = deck_job(&deck(), &p, Some(1));
    let gcode = dir.path().join("bow.gcode");
    std::fs::write(&gcode, &job.bytes).unwrap();
    let out = ovoid_in(
        &[
            "send",
            gcode.to_str().unwrap(),
            "--device",
            "grbl-servo",
            "--port",
            "/nonexistent/port",
            "--handshake",
            "xon-xoff",
        ],
        dir.path(),
    );
    let err = text(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert!(err.contains("--handshake is for HP-GL plotters"), "{err}");
    assert!(err.contains("character-counting"), "{err}");
    assert!(!err.contains("nonexistent"), "{err}");
}

#[test]
fn a_lookahead_is_a_stroke_count_or_buffer_checked_before_the_port_opens() {
    let dir = tempfile::tempdir().expect("tempdir");
    let file = dir.path().join("j.hpgl");
    std::fs::write(&file, b"IN;SP1;PU0,0;PD100,100;PU;SP0;").unwrap();
    let out = ovoid_in(
        &[
            "send",
            file.to_str().unwrap(),
            "--device",
            "hp7475a",
            "--port",
            "/nonexistent/port",
            "--lookahead",
            "many",
        ],
        dir.path(),
    );
    let err = text(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("'many' is not a lookahead"), "{err}");
    assert!(!err.contains("nonexistent"), "{err}");
    let help = text(&ovoid_in(&["send", "--help"], dir.path()).stdout);
    assert!(help.contains("--lookahead <N|buffer>"), "{help}");
    assert!(help.contains("[default: buffer]"), "{help}");
}

#[test]
fn after_an_unplug_the_resume_command_works_as_printed_on_the_same_port() {
    // The simulated device survives an unplug as a plotter does: the line
    // drops, it comes back as after a power cycle on the same port, and the
    // printed command resumes the job there, with nothing drawn twice but
    // the stroke in flight (asked for with `--lookahead 1`, which the
    // printed command keeps).
    for (device, format) in [
        ("hp7475a", "hpgl"),
        ("grbl-servo", "gcode"),
        ("marlin-servo", "gcode"),
    ] {
        let dir = tempfile::tempdir().expect("tempdir");
        // (Without creases: the cut at a third of the bytes then falls
        // where the Grbl model comes back idle, not in alarm.)
        let clip = ["--layers", "--margin", "15", "--clip", "--no-creases"];
        let (file, n) = rendered(dir.path(), device, format, "1-2", &clip);
        let bytes = std::fs::read(&file).unwrap();
        let rec = dir.path().join("r.json");
        let cut = (bytes.len() / 3).to_string();
        let mut d = sim_device(device, 200.0, &["--disconnect-after", &cut], &rec);
        let args = [
            "send",
            file.to_str().unwrap(),
            "--device",
            device,
            "--port",
            &d.port,
            "--lookahead",
            "1",
        ];
        let out = ovoid_in(&args, dir.path());
        let err = text(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{device}: {err}");
        assert!(err.contains("lost the connection"), "{device}: {err}");
        let resume = resume_command(&err);
        assert!(resume.contains(&d.port), "{resume}");
        assert!(resume.contains("--lookahead 1"), "{resume}");
        // Plugged back in a moment later: the device says where.
        let mut back = String::new();
        d.out.read_line(&mut back).expect("the port again");
        let back = back.trim();
        let resume = resume.replace(&d.port, back);
        let words: Vec<&str> = resume.split(' ').skip(1).collect();
        let out = ovoid_in(&words, dir.path());
        let err = text(&out.stderr);
        assert!(out.status.success(), "{device}: resumed as printed: {err}");
        assert!(d.stop().success());
        let drawn = recorded_strokes(&rec);
        assert!(
            drawn >= n && drawn <= n + 1,
            "{device}: {drawn} strokes drawn for a job of {n}"
        );
    }
}
