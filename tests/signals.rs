//! Interrupt signals: a render stopped by SIGINT, SIGTERM or SIGHUP leaves
//! no temporary file and nothing half-written; a serial link stopped by
//! SIGTERM or SIGHUP stops at once (pen up, journal) as a second Ctrl-C
//! does, and exits 128 + the signal's number.

use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use crate::util::repo;

const OVOID: &str = env!("CARGO_BIN_EXE_ovoid");

fn kill(pid: u32, sig: &str) {
    let ok = Command::new("kill")
        .args([&format!("-{sig}"), &pid.to_string()])
        .status()
        .expect("kill");
    assert!(ok.success());
}

fn names(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .expect("dir")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect()
}

#[test]
fn an_interrupted_render_removes_its_temporaries_and_writes_nothing() {
    for (sig, code) in [("TERM", 143), ("INT", 130), ("HUP", 129)] {
        let dir = tempfile::tempdir().expect("tempdir");
        // Thousands of small frames: the files are being written for a
        // while, which is when the interrupt comes.
        let deck = dir.path().join("many.deck");
        std::fs::write(
            &deck,
            "ellipsoid ball 20 20 20\nview 0 0 300\nshift 0 0 300\n\
             repeat 4000\nrotate 1 y ball\ndraw\nend\n",
        )
        .unwrap();
        let out = dir.path().join("out");
        let mut child = Command::new(OVOID)
            .arg("render")
            .arg(&deck)
            .args(["--points", "8", "-o"])
            .arg(out.join("many"))
            .stderr(Stdio::piped())
            .spawn()
            .expect("render runs");
        // Wait until the first temporary file is there.
        let t0 = Instant::now();
        let mut seen = false;
        while t0.elapsed() < Duration::from_secs(60) {
            if out.is_dir() && names(&out).iter().any(|n| n.ends_with(".partial")) {
                seen = true;
                break;
            }
            if child.try_wait().expect("wait").is_some() {
                break;
            }
            std::thread::sleep(Duration::from_millis(2));
        }
        assert!(seen, "SIG{sig}: no temporary file was seen being written");
        kill(child.id(), sig);
        let status = child.wait().expect("render exits");
        let mut err = String::new();
        let _ = std::io::Read::read_to_string(&mut child.stderr.take().unwrap(), &mut err);
        assert_eq!(status.code(), Some(code), "SIG{sig}: {err}");
        assert!(err.contains("interrupted"), "SIG{sig}: {err}");
        let left = names(&out);
        assert!(
            left.is_empty(),
            "SIG{sig}: an interrupted render left {} file(s), e.g. {:?}",
            left.len(),
            left.first()
        );
    }
}

#[test]
fn sigterm_and_sighup_stop_a_send_at_once_with_the_journal() {
    for (sig, code) in [("TERM", 143), ("HUP", 129)] {
        let dir = tempfile::tempdir().expect("tempdir");
        let file = dir.path().join("bow.hpgl");
        let render = Command::new(OVOID)
            .current_dir(dir.path())
            .arg("render")
            .arg(repo().join("decks/bow.deck"))
            .args(["--frames", "1-4", "--layers", "--margin", "15", "--clip"])
            .args(["--format", "hpgl", "--device", "hp7475a", "-o", "bow"])
            .output()
            .expect("render");
        assert!(render.status.success());
        // Slow: one stroke takes longer than the test waits.
        let mut dev = Command::new(OVOID)
            .args(["sim-device", "--device", "hp7475a", "--speed", "0.05"])
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .expect("sim-device");
        let mut port = String::new();
        BufReader::new(dev.stdout.take().unwrap())
            .read_line(&mut port)
            .unwrap();
        let port = port.trim().to_string();
        let child = Command::new(OVOID)
            .current_dir(dir.path())
            .arg("send")
            .arg(&file)
            .args(["--device", "hp7475a", "--port", &port, "--no-progress"])
            .stderr(Stdio::piped())
            .spawn()
            .expect("send runs");
        std::thread::sleep(Duration::from_millis(1500));
        let t0 = Instant::now();
        kill(child.id(), sig);
        let out = child.wait_with_output().expect("send exits");
        let took = t0.elapsed();
        // Its record is not needed: no waiting for its slow moves to end.
        let _ = dev.kill();
        let _ = dev.wait();
        let err = String::from_utf8_lossy(&out.stderr).to_string();
        assert_eq!(out.status.code(), Some(code), "SIG{sig}: {err}");
        assert!(err.contains("stopped at once"), "SIG{sig}: {err}");
        assert!(err.contains("to resume: ovoid send"), "SIG{sig}: {err}");
        // At once: not after the stroke being drawn (minutes at this speed),
        // within the link's timeout.
        assert!(took < Duration::from_secs(10), "SIG{sig}: took {took:?}");
        let j =
            ovoid::link::Journal::load(&dir.path().join("bow.hp7475a.journal")).expect("journal");
        assert!(!j.complete);
    }
}
