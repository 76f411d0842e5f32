//! `ovoid preview`, `ovoid completions` and `ovoid man` through the real
//! binary: animations, SVG input, the travel overlay, errors that write
//! nothing, completion scripts and man pages.

use std::path::Path;
use std::process::Command;

use crate::util::{assert_mentions, ovoid, ovoid_in, repo, text};

fn deck(name: &str) -> String {
    repo().join("decks").join(name).display().to_string()
}

/// The frame count `ovoid check` prints (`frames: N`).
fn checked_frames(deck_path: &str) -> u32 {
    let out = ovoid_in(&["check", deck_path], &repo());
    assert!(out.status.success(), "{}", text(&out.stderr));
    text(&out.stdout)
        .lines()
        .find_map(|l| l.strip_prefix("frames: "))
        .and_then(|n| n.trim().parse().ok())
        .expect("check prints the frame count")
}

/// Decode every frame of a PNG or APNG: width, height, the acTL frame
/// count, the number of frames decoded and each frame as RGB.
fn decode_all(path: &Path) -> (u32, u32, Option<u32>, u32, Vec<Vec<u8>>) {
    let file = std::fs::File::open(path).expect("the file was written");
    let mut reader = png::Decoder::new(std::io::BufReader::new(file))
        .read_info()
        .expect("a PNG header");
    let (w, h) = (reader.info().width, reader.info().height);
    let declared = reader.info().animation_control().map(|a| a.num_frames);
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let mut frames = Vec::new();
    while frames.len() < declared.unwrap_or(1) as usize {
        let info = reader.next_frame(&mut buf).expect("every frame decodes");
        let data = &buf[..info.buffer_size()];
        // As RGB, whichever way the file stores it.
        frames.push(match info.color_type {
            png::ColorType::Grayscale => data.iter().flat_map(|&g| [g, g, g]).collect(),
            png::ColorType::Rgb => data.to_vec(),
            other => panic!("unexpected colour type {other:?}"),
        });
    }
    (w, h, declared, frames.len() as u32, frames)
}

#[test]
fn animation_has_one_frame_per_drawn_frame() {
    let dir = tempfile::tempdir().unwrap();
    let bow = deck("bow.deck");
    let out = ovoid_in(
        &[
            "-q", "preview", &bow, "--method", "1974", "--dpi", "16", "-o", "bow.apng",
        ],
        dir.path(),
    );
    assert!(out.status.success(), "{}", text(&out.stderr));
    let want = checked_frames(&bow);
    let (w, h, declared, decoded, frames) = decode_all(&dir.path().join("bow.apng"));
    // A4 at 16 dpi: 210 / 25.4 × 16 = 132.3 → 132; 297 / 25.4 × 16 = 187.1 → 187.
    assert_eq!((w, h), (132, 187));
    assert_eq!(declared, Some(want));
    assert_eq!(decoded, want);
    // The bow moves: not every frame is the same picture.
    assert!(
        frames.windows(2).any(|p| p[0] != p[1]),
        "the frames all look alike"
    );
}

#[test]
fn animate_flag_and_frame_range() {
    let dir = tempfile::tempdir().unwrap();
    let out = ovoid_in(
        &[
            "-q",
            "preview",
            &deck("wave.deck"),
            "--animate",
            "--frames",
            "2-4",
            "--dpi",
            "12",
            "--fps",
            "5",
            "-o",
            "w",
        ],
        dir.path(),
    );
    assert!(out.status.success(), "{}", text(&out.stderr));
    let path = dir.path().join("w.apng");
    let (_, _, declared, decoded, _) = decode_all(&path);
    assert_eq!((declared, decoded), (Some(3), 3));
    let file = std::fs::File::open(&path).unwrap();
    let mut reader = png::Decoder::new(std::io::BufReader::new(file))
        .read_info()
        .unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    reader.next_frame(&mut buf).unwrap();
    let fctl = reader
        .info()
        .frame_control()
        .expect("a frame control chunk");
    assert_eq!(
        (fctl.delay_num, fctl.delay_den),
        (1, 5),
        "5 frames a second"
    );
}

#[test]
fn contact_sheet_is_a_still_png() {
    let dir = tempfile::tempdir().unwrap();
    let out = ovoid_in(
        &[
            "-q",
            "preview",
            &deck("walk.deck"),
            "--dpi",
            "10",
            "--paper",
            "a5",
        ],
        dir.path(),
    );
    assert!(out.status.success(), "{}", text(&out.stderr));
    // Default name: the deck's, with .png; A5 at 10 dpi is 58 × 83 pixels.
    let (w, h, declared, _, _) = decode_all(&dir.path().join("walk.png"));
    assert_eq!((w, h, declared), (58, 83, None));
}

/// Red pixels: the travel overlay's colour and nothing else on a preview.
fn reddish(rgb_or_rgba: &[u8], channels: usize) -> usize {
    rgb_or_rgba
        .chunks_exact(channels)
        .filter(|p| p[0] > p[1].saturating_add(60) && p[0] > p[2].saturating_add(60))
        .count()
}

#[test]
fn travel_overlay_is_drawn_only_when_asked() {
    let dir = tempfile::tempdir().unwrap();
    let walk = deck("walk.deck");
    let base = [
        "-q",
        "preview",
        walk.as_str(),
        "--frames",
        "1",
        "--dpi",
        "48",
    ];
    for (name, travel) in [("plain.png", false), ("travel.png", true)] {
        let mut args = base.to_vec();
        args.extend(["-o", name]);
        if travel {
            args.push("--travel");
        }
        let out = ovoid_in(&args, dir.path());
        assert!(out.status.success(), "{}", text(&out.stderr));
    }
    let (.., plain) = decode_all(&dir.path().join("plain.png"));
    let (.., travel) = decode_all(&dir.path().join("travel.png"));
    assert_eq!(reddish(&plain[0], 3), 0);
    assert!(reddish(&travel[0], 3) > 50, "travel lines are drawn in red");
}

#[test]
fn an_svg_is_rendered_as_it_is() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("box.svg"),
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="100mm" height="50mm" viewBox="0 0 100 50">
             <rect x="0" y="0" width="50" height="50" fill="black"/></svg>"#,
    )
    .unwrap();
    let out = ovoid_in(
        &["preview", "box.svg", "--dpi", "25.4", "-o", "box.png"],
        dir.path(),
    );
    assert!(out.status.success(), "{}", text(&out.stderr));
    let (w, h, _, _, frames) = decode_all(&dir.path().join("box.png"));
    // One pixel a millimetre; the left half black, the right half white.
    assert_eq!((w, h), (100, 50));
    let px = |x: usize, y: usize| &frames[0][(y * 100 + x) * 3..(y * 100 + x) * 3 + 3];
    assert_eq!(px(10, 25), [0, 0, 0]);
    assert_eq!(px(90, 25), [255, 255, 255]);
}

#[test]
fn bad_input_exits_1_and_writes_no_png() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("bad.deck"), "ellipsoid body 1 1\ndraw\n").unwrap();
    std::fs::write(dir.path().join("bad.svg"), "this is not svg").unwrap();
    let cases: [&[&str]; 4] = [
        &["preview", "bad.deck", "-o", "out.png"],
        &["preview", "bad.deck", "-o", "out.apng"],
        &["preview", "bad.svg", "-o", "out.png"],
        &["preview", "missing.svg", "-o", "out.png"],
    ];
    for args in cases {
        let out = ovoid_in(args, dir.path());
        assert_eq!(
            out.status.code(),
            Some(1),
            "{args:?}: {}",
            text(&out.stderr)
        );
        let err = text(&out.stderr);
        assert!(
            err.contains("bad.deck:1:") || err.contains(".svg"),
            "{args:?}: {err}"
        );
        assert!(!dir.path().join("out.png").exists(), "{args:?} wrote a PNG");
        assert!(
            !dir.path().join("out.apng").exists(),
            "{args:?} wrote an APNG"
        );
    }
}

#[test]
fn usage_mistakes_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    let walk = deck("walk.deck");
    let cases: [&[&str]; 4] = [
        &["preview", &walk, "--dpi", "0"],
        &["preview", &walk, "--animate", "--tile", "2x2"],
        &["preview", &walk, "--fps", "0"],
        &["man", "no-such-command"],
    ];
    for args in cases {
        let out = ovoid_in(args, dir.path());
        assert_eq!(
            out.status.code(),
            Some(2),
            "{args:?}: {}",
            text(&out.stderr)
        );
    }
    assert_eq!(
        std::fs::read_dir(dir.path()).unwrap().count(),
        0,
        "nothing written"
    );
}

#[test]
fn completions_for_every_shell() {
    for (shell, marker) in [
        ("bash", "complete -F"),
        ("zsh", "#compdef ovoid"),
        ("fish", "complete -c ovoid"),
        ("elvish", "edit:completion"),
        ("powershell", "Register-ArgumentCompleter"),
    ] {
        let out = ovoid_in(&["completions", shell], &repo());
        assert!(out.status.success(), "{shell}: {}", text(&out.stderr));
        let script = text(&out.stdout);
        assert!(script.contains(marker), "{shell} script lacks {marker:?}");
        // Every subcommand is offered.
        for sub in ["render", "check", "preview", "completions", "man"] {
            assert!(script.contains(sub), "{shell} script lacks {sub}");
        }
    }
}

#[test]
fn man_pages_are_roff() {
    let out = ovoid_in(&["man"], &repo());
    assert!(out.status.success(), "{}", text(&out.stderr));
    let page = text(&out.stdout);
    assert!(
        page.starts_with(".ie") || page.starts_with(".TH"),
        "{}",
        &page[..40.min(page.len())]
    );
    assert!(page.contains(".TH ovoid 1"), "a title header");
    assert_mentions(&page, &[".SH SYNOPSIS", ".SH SUBCOMMANDS"]);
    let sub = text(&ovoid_in(&["man", "preview"], &repo()).stdout);
    assert!(sub.contains(".TH ovoid-preview 1"), "{sub}");
    assert!(
        sub.contains("\\-\\-travel"),
        "the preview page documents --travel"
    );
}

#[test]
fn device_preview_is_drawn_from_the_simulated_plotter() {
    let dir = tempfile::tempdir().unwrap();
    let walk = deck("walk.deck");
    let out = ovoid_in(
        &[
            "preview", &walk, "--frames", "1", "--dpi", "24", "--device", "hp7475a", "-o",
            "plot.png",
        ],
        dir.path(),
    );
    assert!(out.status.success(), "{}", text(&out.stderr));
    let err = text(&out.stderr);
    assert!(err.contains("HP 7475A: estimated plot time"), "{err}");
    let (w, h, _, _, frames) = decode_all(&dir.path().join("plot.png"));
    assert_eq!((w, h), (198, 281));
    // The time is written in blue in the top-left corner.
    let blue_in_corner = (0..20).any(|y| {
        (0..40).any(|x| {
            let p = &frames[0][(y * 198 + x) * 3..(y * 198 + x) * 3 + 3];
            p[2] > p[0].saturating_add(40)
        })
    });
    assert!(blue_in_corner, "the plot time in the corner");

    let unknown = ovoid_in(
        &[
            "preview",
            &walk,
            "--device",
            "no-such-plotter",
            "-o",
            "x.png",
        ],
        dir.path(),
    );
    assert_eq!(unknown.status.code(), Some(1), "{}", text(&unknown.stderr));
    assert!(text(&unknown.stderr).contains("known devices"));
    assert!(!dir.path().join("x.png").exists());
}

/// The number after `key` in `text` (up to the next space), e.g. `pen down 12 mm`.
fn number_after(text: &str, key: &str) -> f64 {
    let at = text
        .find(key)
        .unwrap_or_else(|| panic!("{key:?} in {text}"))
        + key.len();
    text[at..]
        .trim_start_matches([' ', ':'])
        .split(' ')
        .next()
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("a number after {key:?} in {text}"))
}

/// `preview --device` shows what `render --device` writes: the simulator's
/// distances for the rendered HP-GL file match the preview's.
#[test]
fn device_preview_matches_the_rendered_job() {
    let dir = tempfile::tempdir().unwrap();
    let walk = deck("walk.deck");
    let common = ["--frames", "13", "--device", "hp7475a"];
    let mut render = vec![
        "-q",
        "render",
        walk.as_str(),
        "--format",
        "hpgl",
        "-o",
        "job",
    ];
    render.extend(common);
    let out = ovoid_in(&render, dir.path());
    assert!(out.status.success(), "{}", text(&out.stderr));
    let sim = ovoid_in(&["sim", "job.hpgl", "--device", "hp7475a"], dir.path());
    assert!(sim.status.success(), "{}", text(&sim.stderr));
    let sim = text(&sim.stdout);
    // Not -q: the estimate is one of the lines -q silences.
    let mut preview = vec!["preview", walk.as_str(), "--dpi", "12", "-o", "p.png"];
    preview.extend(common);
    let out = ovoid_in(&preview, dir.path());
    assert!(out.status.success(), "{}", text(&out.stderr));
    let said = text(&out.stderr);
    for key in ["pen down", "pen up"] {
        let (a, b) = (number_after(&sim, key), number_after(&said, key));
        assert!((a - b).abs() <= 1.0, "{key}: sim {a} mm, preview {b} mm");
    }
}

/// `ovoid … | head`: when the reader goes away, ovoid stops quietly with 0.
#[test]
fn a_closed_pipe_is_not_an_error() {
    use std::io::Read as _;
    use std::process::Stdio;
    let mut child = Command::new(env!("CARGO_BIN_EXE_ovoid"))
        .current_dir(repo())
        .args([
            "-q",
            "render",
            "decks/walk.deck",
            "--format",
            "json",
            "-o",
            "-",
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the ovoid binary runs");
    let mut first = [0u8; 16];
    let mut stdout = child.stdout.take().unwrap();
    stdout.read_exact(&mut first).unwrap();
    drop(stdout);
    let out = child.wait_with_output().unwrap();
    assert!(first.starts_with(b"{\"frames\""), "{:?}", text(&first));
    assert!(
        out.status.success(),
        "{:?}: {}",
        out.status,
        text(&out.stderr)
    );
    assert!(out.stderr.is_empty(), "{}", text(&out.stderr));
}

/// An SVG read as polylines for --travel: the optimizer's output travels no
/// further than its input, as the preview measures it.
#[test]
fn travel_of_an_svg_before_and_after_optimizing() {
    let dir = tempfile::tempdir().unwrap();
    let walk = deck("walk.deck");
    let run = |args: &[&str]| {
        let out = ovoid_in(args, dir.path());
        assert!(out.status.success(), "{args:?}: {}", text(&out.stderr));
        text(&out.stderr)
    };
    run(&[
        "-q", "render", &walk, "--frames", "13", "--method", "1974", "-o", "f.svg",
    ]);
    run(&["-q", "optimize", "f-0013.svg", "-o", "o.svg"]);
    let before = run(&[
        "preview",
        "f-0013.svg",
        "--travel",
        "--dpi",
        "12",
        "-o",
        "f.png",
    ]);
    let after = run(&["preview", "o.svg", "--travel", "--dpi", "12", "-o", "o.png"]);
    let (b, a) = (
        number_after(&before, "pen-up travel"),
        number_after(&after, "pen-up travel"),
    );
    assert!(a <= b, "optimized travel {a} mm > original {b} mm");
    assert!(b > 0.0);
    let (.., frames) = decode_all(&dir.path().join("o.png"));
    assert!(reddish(&frames[0], 3) > 0, "travel is drawn");
    // An SVG cannot be animated.
    let out = ovoid_in(
        &["preview", "o.svg", "--animate", "-o", "x.png"],
        dir.path(),
    );
    assert_eq!(out.status.code(), Some(2));
}

/// Errors end with what to do next.
#[test]
fn errors_end_with_a_next_step() {
    let dir = tempfile::tempdir().unwrap();
    let walk = deck("walk.deck");
    let cases: [(&[&str], &str); 4] = [
        (
            &["render", &walk, "--margin", "200", "-o", "-"],
            "help: use a smaller --margin",
        ),
        (&["check", "missing.deck"], "help: check the path"),
        (
            &["preview", "missing.svg", "--travel"],
            "help: check the path",
        ),
        (
            &["preview", &walk, "--dpi", "2400", "--paper", "2000x2000mm"],
            "help: use a lower --dpi",
        ),
    ];
    for (args, hint) in cases {
        let out = ovoid_in(args, dir.path());
        assert_eq!(out.status.code(), Some(1), "{args:?}");
        let err = text(&out.stderr);
        let last = err.trim_end().lines().last().unwrap_or_default();
        assert!(last.trim_start().starts_with(hint), "{args:?}: {err}");
    }
}

#[test]
fn an_existing_special_file_is_written_as_given() {
    let null = Path::new("/dev/null");
    if !std::fs::metadata(null).is_ok_and(|m| !m.is_file()) {
        eprintln!("skipped: no /dev/null device here");
        return;
    }
    let before = std::fs::metadata("/dev/null.png").is_ok();
    let out = ovoid(&["preview", &deck("bow.deck"), "-o", "/dev/null"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    assert!(
        text(&out.stderr).contains("→ /dev/null "),
        "{}",
        text(&out.stderr)
    );
    assert!(
        std::fs::metadata(null).is_ok_and(|m| !m.is_file()),
        "still a device"
    );
    assert_eq!(
        std::fs::metadata("/dev/null.png").is_ok(),
        before,
        "no /dev/null.png"
    );
}
