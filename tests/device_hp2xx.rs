//! The HP-GL the writer emits is read by hp2xx (an independent HP-GL
//! interpreter) with no ignored commands and no unexpected events, and its
//! coordinate range matches the drawing's plotter-unit bounds.
//!
//! Needs `hp2xx` (Debian: `apt-get install -y hp2xx`). Without it the test
//! fails when `CI` is set and is skipped with a message otherwise.

use std::process::Command;

use glam::DVec2;
use ovoid::device::{JobOptions, Protocol, write_job};
use ovoid::geom::Polyline;

use crate::util::{paper_of, registry, sheet_on};

fn hp2xx_available() -> bool {
    Command::new("hp2xx").arg("-V").output().is_ok()
}

#[test]
fn hp2xx_reads_every_hpgl_profile_output() {
    if !hp2xx_available() {
        assert!(
            std::env::var_os("CI").is_none(),
            "hp2xx is not installed: apt-get install -y hp2xx"
        );
        eprintln!("skipping: hp2xx is not installed (apt-get install -y hp2xx)");
        return;
    }
    let reg = registry();
    let dir = tempfile::tempdir().unwrap();
    for profile in reg.iter().filter(|p| p.protocol() == Protocol::Hpgl) {
        let paper = &profile.papers[0];
        let o = DVec2::new(paper.origin_mm[0], paper.origin_mm[1]);
        let u = profile.unit_mm;
        // Plotter-unit corners of the drawing, chosen on the grid.
        let lo = DVec2::new(400.0, 300.0);
        let hi = DVec2::new(4000.0, 3000.0);
        let mm = |d: DVec2| o + d * u;
        let walk: Vec<DVec2> = (0..200)
            .map(|i| {
                mm(lo + (hi - lo) * DVec2::new(i as f64 / 199.0, ((i * 37) % 101) as f64 / 100.0))
            })
            .collect();
        let border = Polyline::closed(vec![
            mm(lo),
            mm(DVec2::new(hi.x, lo.y)),
            mm(hi),
            mm(DVec2::new(lo.x, hi.y)),
        ]);
        let sheet = sheet_on(
            paper_of(paper),
            [("walk", vec![Polyline::open(walk)]), ("box", vec![border])],
        );
        let job = write_job(&[sheet], profile, &JobOptions::default()).unwrap();
        let path = dir.path().join(format!("{}.hpgl", profile.name));
        std::fs::write(&path, &job.files()[0]).unwrap();
        let out = Command::new("hp2xx")
            .args(["-m", "eps", "-f"])
            .arg(dir.path().join(format!("{}.eps", profile.name)))
            .arg(&path)
            .output()
            .unwrap();
        let log = String::from_utf8_lossy(&out.stderr).to_string()
            + &String::from_utf8_lossy(&out.stdout);
        assert!(
            out.status.success(),
            "{}: hp2xx failed:\n{log}",
            profile.name
        );
        assert!(
            log.contains("HPGL command(s) ignored: 0"),
            "{}: hp2xx ignored commands:\n{log}",
            profile.name
        );
        assert!(
            log.contains("Unexpected event(s):  0"),
            "{}: hp2xx saw unexpected events:\n{log}",
            profile.name
        );
        let want = format!(
            "Coordinate range: ({}, {}) ... ({}, {})",
            lo.x, lo.y, hi.x, hi.y
        );
        assert!(
            log.contains(&want),
            "{}: expected '{want}' in:\n{log}",
            profile.name
        );
    }
}
