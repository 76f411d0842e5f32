//! The journal: a stale or foreign journal is refused, an unwritable one
//! stops the job before anything moves, a disk that fills up mid-job stops
//! it safely with the last good journal intact, and Ctrl-C stops cleanly.

use std::path::{Path, PathBuf};
use std::process::Command;

use crate::util::link::*;
use crate::util::profile;
use ovoid::device::{DeviceProfile, Job};
use ovoid::link::{
    CancelToken, HpglHandshake, Journal, LinkError, Plan, Stopped, StreamOptions, StreamReport,
};
use ovoid::simdev::{Faults, SimResult};

fn wave(device: &str, frames: u32) -> (DeviceProfile, Job) {
    let p = profile(device);
    let deck = Path::new(env!("CARGO_MANIFEST_DIR")).join("decks/wave.deck");
    let job = deck_job(&deck, &p, Some(frames));
    (p, job)
}

/// The wave's first two frames on `device`, the drawing they should give,
/// and a scratch directory for the journal.
fn two_frame_wave(device: &str) -> (DeviceProfile, Job, Strokes, tempfile::TempDir) {
    let (p, job) = wave(device, 2);
    let want = expected(&job, &p);
    let dir = tempfile::tempdir().expect("tempdir");
    (p, job, want, dir)
}

#[test]
fn foreign_and_stale_journals_are_refused() {
    let (p, job) = wave("hp7475a", 2);
    let (_, other) = wave("hp7475a", 3);
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("j.json");
    let mut j = Journal::new(&job, &p.name);
    j.next_command = 10;
    j.save(&path).expect("save");
    let loaded = Journal::load(&path).expect("load");
    assert_eq!(loaded, j);
    loaded
        .check_matches(&job, &p.name, &path)
        .expect("same job matches");
    // Another job (the deck or options changed).
    let e = loaded.check_matches(&other, &p.name, &path).unwrap_err();
    assert!(e.to_string().contains("different job"), "{e}");
    // Another device.
    let e = loaded.check_matches(&job, "hp7550a", &path).unwrap_err();
    assert!(
        e.to_string().contains("written for device 'hp7475a'"),
        "{e}"
    );
    // A finished job.
    let mut done = j.clone();
    done.complete = true;
    let e = done.check_matches(&job, &p.name, &path).unwrap_err();
    assert!(e.to_string().contains("already finished"), "{e}");
    // Not a journal at all.
    std::fs::write(&path, "{\"hello\": 1}").expect("write");
    let e = Journal::load(&path).unwrap_err();
    assert!(e.to_string().contains("not an ovoid plot journal"), "{e}");
}

#[test]
fn unwritable_journal_stops_before_anything_moves() {
    let (p, job) = wave("grbl-servo", 1);
    // Root can write almost anywhere, but not new files under /proc.
    let path = PathBuf::from("/proc/ovoid-no-such-dir/plot.journal");
    let so = stream_opts(HpglHandshake::Query, Some(path));
    let (r, d) = run_fresh(&job, &p, sim_opts(200.0, Faults::default()), &so);
    let s = r.expect_err("must refuse");
    assert!(matches!(s.error, LinkError::Journal { .. }), "{}", s.error);
    assert!(!s.saved);
    assert!(
        d.executed.is_empty(),
        "nothing may be sent when the journal cannot be kept"
    );
}

/// A small tmpfs, unmounted on drop.
struct Tmpfs(PathBuf);
impl Drop for Tmpfs {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg(&self.0).status();
    }
}

/// Fills the file system holding `dir`.
fn fill_disk(dir: &Path) {
    let chunk = vec![0u8; 4096];
    let mut f = std::fs::File::create(dir.join("filler")).expect("filler");
    use std::io::Write;
    while f.write_all(&chunk).is_ok() {}
    let _ = f.sync_all();
}

#[test]
fn disk_full_mid_job_stops_safely_and_keeps_the_last_journal() {
    let (p, job) = wave("grbl-servo", 2);
    let want = expected(&job, &p);
    let dir = tempfile::tempdir().expect("tempdir");
    let mnt = dir.path().join("small");
    std::fs::create_dir(&mnt).expect("mkdir");
    let ok = Command::new("mount")
        .args(["-t", "tmpfs", "-o", "size=64k", "tmpfs"])
        .arg(&mnt)
        .status()
        .is_ok_and(|s| s.success());
    assert!(ok, "this test mounts a 64 KiB tmpfs (needs root)");
    let _guard = Tmpfs(mnt.clone());
    let jpath = mnt.join("plot.journal");
    let mut so = stream_opts(HpglHandshake::Query, Some(jpath.clone()));
    // One stroke at a time, so that the progress sees stroke 4 confirmed
    // whatever the machine's load (with more in flight the confirmations
    // can come in one jump past it, and the disk is never filled).
    so.lookahead = ovoid::link::Lookahead::Strokes(0);
    let mut fill = OnceAt::new(4, || fill_disk(&mnt));
    let (r, d1) = run_with(
        &job,
        &p,
        sim_opts(200.0, Faults::default()),
        &so,
        &Plan::full(),
        Journal::new(&job, &p.name),
        &mut fill,
        &CancelToken::new(),
    );
    let s = r.expect_err("a full disk must stop the job");
    assert!(matches!(s.error, LinkError::Journal { .. }), "{}", s.error);
    assert!(s.error.to_string().contains("No space left"), "{}", s.error);
    // The last journal written whole is still there and valid.
    let j = Journal::load(&jpath).expect("the previous journal survives");
    assert!(j.strokes_done > 0 && j.strokes_done < job.strokes);
    // Free the space, resume.
    std::fs::remove_file(mnt.join("filler")).expect("rm");
    let d2 = resume(&job, &p, 200.0, &so, j, "full disk");
    let redrawn = resumed_redraws(&want, &d1, &d2);
    assert!(redrawn <= 2, "{redrawn}");
}

/// The whole job streamed to a simulated device, with Ctrl-C pressed (twice
/// when `twice`) once 5 strokes are confirmed drawn.
fn run_interrupted(
    job: &Job,
    p: &DeviceProfile,
    so: &StreamOptions,
    twice: bool,
) -> (Result<StreamReport, Box<Stopped>>, SimResult) {
    let cancel = CancelToken::new();
    // Ctrl-C once (or twice) when 5 strokes are confirmed drawn.
    let mut int = OnceAt::new(5, || {
        cancel.request();
        if twice {
            cancel.request();
        }
    });
    run_with(
        job,
        p,
        sim_opts(200.0, Faults::default()),
        so,
        &Plan::full(),
        Journal::new(job, &p.name),
        &mut int,
        &cancel,
    )
}

/// [`run_interrupted`], which must stop cancelled: at once when
/// interrupted `twice`, else after the stroke in flight.
fn cancelled(
    job: &Job,
    p: &DeviceProfile,
    so: &StreamOptions,
    twice: bool,
) -> (Box<Stopped>, SimResult) {
    let (r, d1) = run_interrupted(job, p, so, twice);
    let s = r.expect_err("interrupted");
    assert!(
        matches!(s.error, LinkError::Cancelled { immediate } if immediate == twice),
        "{}",
        s.error
    );
    (s, d1)
}

#[test]
fn first_interrupt_finishes_the_stroke_parks_and_resumes_cleanly() {
    for (dev, hs) in [
        ("hp7475a", HpglHandshake::Query),
        ("grbl-servo", HpglHandshake::Query),
        ("marlin-servo", HpglHandshake::Query),
    ] {
        let (p, job, want, dir) = two_frame_wave(dev);
        let jpath = dir.path().join("j");
        let mut so = stream_opts(hs, Some(jpath.clone()));
        so.lookahead = ovoid::link::Lookahead::Strokes(0);
        let (s, d1) = cancelled(&job, &p, &so, false);
        assert!(s.saved);
        let s1 = strokes(&d1.report.record);
        // A clean stop: every stroke drawn is whole, and the journal says so.
        assert_eq!(s1.len() as u32, s.journal.strokes_done, "{dev}");
        assert_eq!(&want[..s1.len()], &s1[..], "{dev}");
        // The pen was lifted and parked (the sheet's end commands).
        if dev == "hp7475a" {
            let tail = String::from_utf8_lossy(&d1.executed).to_string();
            assert!(
                tail.ends_with("PU;PA;PU11040,7721;SP0;IN;"),
                "{dev}: ends {:?}",
                &tail[tail.len() - 40..]
            );
        } else {
            let tail = String::from_utf8_lossy(&d1.executed).to_string();
            assert!(
                tail[tail.len() - 30..].contains("G0 X5.000 Y5.000\n"),
                "{dev}: ends {:?}",
                &tail[tail.len() - 60..]
            );
        }
        let j = Journal::load(&jpath).expect("journal");
        let so = stream_opts(hs, Some(jpath.clone()));
        let d2 = resume(&job, &p, 200.0, &so, j, dev);
        let redrawn = union_redrawn(&want, &s1, &strokes(&d2.report.record), false);
        assert_eq!(redrawn, 0, "{dev}: a clean stop redraws nothing");
    }
}

#[test]
fn second_interrupt_stops_at_once() {
    let (p, job, want, dir) = two_frame_wave("hp7475a");
    let jpath = dir.path().join("j");
    let so = stream_opts(HpglHandshake::Query, Some(jpath.clone()));
    let (_, d1) = cancelled(&job, &p, &so, true);
    // The plotter was told to discard its buffer and lift the pen.
    let tail =
        String::from_utf8_lossy(&d1.executed[d1.executed.len().saturating_sub(20)..]).to_string();
    assert!(tail.ends_with("PU;SP0;"), "{tail:?}");
    let j = Journal::load(&jpath).expect("journal");
    let d2 = resume(&job, &p, 200.0, &so, j, "second interrupt");
    resumed_redraws(&want, &d1, &d2);
}
