//! Colours end to end (issue 18): the `colour` card (also `color`), its
//! errors located at the card, each ellipsoid's colour per frame in the
//! script and the frame dump, `check`'s list, colour layers in SVG, pens on
//! HP-GL plotters and pen changes on one-pen devices.

use std::path::{Path, PathBuf};

use ovoid::colour::Rgb;
use ovoid::deck::{Action, ErrorKind, MemoryLoader, parse_str};
use ovoid::script;

use crate::util::bin::{assert_mentions, ovoid, ovoid_in, text};

const RED: Rgb = Rgb::new(200, 40, 40);
const BLUE: Rgb = Rgb::new(20, 20, 200);
const GREEN: Rgb = Rgb::new(20, 160, 20);

/// The four-colour deck: body black (red from frame 3), head red, left
/// arm blue, right arm green.
fn four() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/four_colours.deck")
}

/// The four-colour deck's frame 1, rendered to an SVG page in `dir`.
fn four_page(dir: &Path) -> PathBuf {
    let out = dir.join("four");
    let run = ovoid(&[
        "render",
        four().to_str().unwrap(),
        "--frames",
        "1",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(run.status.success(), "{}", text(&run.stderr));
    dir.join("four-0001.svg")
}

const FIG: &str = "\
ellipsoid body 20 30 15
ellipsoid head 10 12 10
joint neck body 0 30 0 head 0 -12 0
";

fn errors(text: &str) -> Vec<ovoid::deck::Diagnostic> {
    parse_str(text, "t.deck", &MemoryLoader::new())
        .expect_err("the deck has errors")
        .diagnostics
}

#[test]
fn colour_and_color_cards_name_an_ellipsoid_by_name_or_number() {
    let deck = parse_str(
        &format!("{FIG}colour head 200 40 40\nCOLOR 1 20 20 200\nview 0 0 400\ndraw\n"),
        "t.deck",
        &MemoryLoader::new(),
    )
    .unwrap();
    assert_eq!(
        deck.actions[0].action,
        Action::Colour {
            ellipsoid: 1,
            colour: RED
        }
    );
    assert_eq!(
        deck.actions[1].action,
        Action::Colour {
            ellipsoid: 0,
            colour: BLUE
        }
    );
    assert_eq!(
        (deck.actions[1].span.line, deck.actions[1].span.col),
        (5, 1)
    );
}

#[test]
fn a_component_outside_0_to_255_is_located_at_its_word() {
    for (card, col, word) in [
        ("colour head 256 0 0", 13, "256"),
        ("colour head 0 -1 0", 15, "-1"),
        ("colour head 0 0 12.5", 17, "12.5"),
    ] {
        let d = errors(&format!("{FIG}{card}\nview 0 0 400\ndraw\n"));
        assert_eq!(d.len(), 1, "{card}: {d:#?}");
        assert_eq!(d[0].kind, ErrorKind::BadColourComponent, "{card}");
        assert_eq!((d[0].span.line, d[0].span.col), (4, col), "{card}");
        assert!(
            d[0].message.contains("from 0 to 255") && d[0].message.contains(word),
            "{card}: {}",
            d[0].message
        );
        assert!(d[0].help.as_deref().is_some_and(|h| h.contains("0 to 255")));
    }
    // A word that is no number is the number reader's error, at its word.
    let d = errors(&format!("{FIG}colour head red 0 0\nview 0 0 400\ndraw\n"));
    assert_eq!((d[0].kind, d[0].span.col), (ErrorKind::ExpectedNumber, 13));
}

#[test]
fn an_unknown_ellipsoid_offers_the_nearest_name() {
    let d = errors(&format!("{FIG}color haed 1 2 3\nview 0 0 400\ndraw\n"));
    assert_eq!(d.len(), 1, "{d:#?}");
    assert_eq!(d[0].kind, ErrorKind::UnknownName);
    assert_eq!((d[0].span.line, d[0].span.col), (4, 7));
    assert_eq!(d[0].message, "unknown ellipsoid 'haed'");
    assert_eq!(d[0].help.as_deref(), Some("did you mean `head`?"));
    let d = errors(&format!("{FIG}colour 3 1 2 3\nview 0 0 400\ndraw\n"));
    assert_eq!(d[0].kind, ErrorKind::NumberOutOfRange);
    let d = errors(&format!("{FIG}colour head 1 2\nview 0 0 400\ndraw\n"));
    assert_eq!(d[0].kind, ErrorKind::WrongArgumentCount);
    assert_eq!(d[0].help.as_deref(), Some("write: colour ELLIPSOID R G B"));
}

#[test]
fn a_bad_colour_card_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("bad.deck"),
        format!("{FIG}colour head 300 0 0\nview 0 0 400\nshift 0 0 400\ndraw\n"),
    )
    .unwrap();
    for args in [
        vec!["render", "bad.deck", "-o", "out"],
        vec!["render", "bad.deck", "--format", "json", "-o", "out"],
        vec![
            "render", "bad.deck", "--format", "hpgl", "--device", "hp7475a", "-o", "out",
        ],
    ] {
        let out = ovoid_in(&args, dir.path());
        assert_eq!(out.status.code(), Some(1), "{args:?}");
        assert_mentions(
            &text(&out.stderr),
            &["bad.deck:4:13: error: 'colour' component R", "help:"],
        );
        let files: Vec<_> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(files, ["bad.deck"], "{args:?} wrote something");
    }
}

#[test]
fn each_frame_carries_the_colours_from_the_card_on() {
    let deck = ovoid::deck::parse_file(&four()).unwrap();
    let frames: Vec<_> = script::frames(&deck)
        .unwrap()
        .collect::<Result<_, _>>()
        .unwrap();
    assert_eq!(frames.len(), 3);
    let black = Rgb::BLACK;
    assert_eq!(frames[0].colours, [black, RED, BLUE, GREEN]);
    assert_eq!(frames[1].colours, [black, RED, BLUE, GREEN]);
    assert_eq!(frames[2].colours, [RED, RED, BLUE, GREEN]);
    // A deck without a colour card carries none: every line the default.
    let plain = parse_str(
        &format!("{FIG}view 0 0 400\nshift 0 0 400\ndraw\n"),
        "t.deck",
        &MemoryLoader::new(),
    )
    .unwrap();
    let f = script::frames(&plain).unwrap().next().unwrap().unwrap();
    assert!(!f.coloured());
    assert_eq!(f.colour(1), Rgb::BLACK);
}

#[test]
fn the_frame_dump_gives_every_ellipsoid_its_colour_in_every_frame() {
    let out = ovoid(&[
        "render",
        four().to_str().unwrap(),
        "--format",
        "json",
        "-o",
        "-",
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let colours: Vec<Vec<String>> = v["frames"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| {
            f["ellipsoids"]
                .as_array()
                .unwrap()
                .iter()
                .map(|e| e["colour"].as_str().unwrap().to_string())
                .collect()
        })
        .collect();
    let row = |body: &'static str| vec![body, "#c82828", "#1414c8", "#14a014"];
    assert_eq!(colours, [row("#000000"), row("#000000"), row("#c82828")]);
    // A deck without colour cards dumps black.
    let walk = Path::new(env!("CARGO_MANIFEST_DIR")).join("decks/walk.deck");
    let out = ovoid(&[
        "render",
        walk.to_str().unwrap(),
        "--format",
        "json",
        "--frames",
        "1",
        "-o",
        "-",
    ]);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    for e in v["frames"][0]["ellipsoids"].as_array().unwrap() {
        assert_eq!(e["colour"], "#000000");
    }
}

#[test]
fn check_lists_the_colours_in_order_of_first_use() {
    let out = ovoid(&["check", four().to_str().unwrap()]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let t = text(&out.stdout);
    assert_mentions(
        &t,
        &[
            "colours: 4 (pens in order of first use)",
            "    1 #000000  body\n",
            "    2 #c82828  head, body\n",
            "    3 #1414c8  larm\n",
            "    4 #14a014  rarm\n",
        ],
    );
    // A deck without colour cards lists none.
    let walk = Path::new(env!("CARGO_MANIFEST_DIR")).join("decks/walk.deck");
    let out = ovoid(&["check", walk.to_str().unwrap()]);
    assert!(!text(&out.stdout).contains("colours:"));
}

// ---------------------------------------------------------------------
// The lines of each colour, computed independently of the layers and pens:
// the engine's runs of the first frame, each given its ellipsoid's colour
// in that frame, carried onto the page with the mapping the job uses.

use glam::DVec2;
use ovoid::device::{CommandKind, DeviceProfile, JobOptions, Placement};
use ovoid::render::{self, Layout, RenderOptions};

use crate::util::profile;

/// The first frame's runs on the page (mm), by colour, with `opts`.
fn lines_by_colour(opts: &RenderOptions) -> Vec<(Rgb, Vec<Vec<DVec2>>)> {
    let deck = ovoid::deck::parse_file(&four()).unwrap();
    let frames = render::render_frames(&deck, opts).unwrap();
    let map = render::held_page_map(&frames, opts).unwrap();
    let f = &frames[0];
    let mut out: Vec<(Rgb, Vec<Vec<DVec2>>)> = Vec::new();
    for r in &f.drawing.runs {
        let c = f.frame.colours[r.ellipsoid];
        let line: Vec<DVec2> = map.polyline(&r.line).stroke_points().collect();
        match out.iter_mut().find(|(k, _)| *k == c) {
            Some((_, v)) => v.push(line),
            None => out.push((c, vec![line])),
        }
    }
    out
}

fn length(lines: &[Vec<DVec2>]) -> f64 {
    lines
        .iter()
        .map(|l| l.windows(2).map(|w| w[0].distance(w[1])).sum::<f64>())
        .sum()
}

fn seg_dist(p: DVec2, a: DVec2, b: DVec2) -> f64 {
    let d = b - a;
    let t = if d.length_squared() > 0.0 {
        ((p - a).dot(d) / d.length_squared()).clamp(0.0, 1.0)
    } else {
        0.0
    };
    p.distance(a + d * t)
}

/// How far the farthest point of `a` lies from the lines of `b`.
fn farthest(a: &[Vec<DVec2>], b: &[Vec<DVec2>]) -> f64 {
    let segs: Vec<(DVec2, DVec2)> = b
        .iter()
        .flat_map(|l| l.windows(2).map(|w| (w[0], w[1])))
        .collect();
    a.iter()
        .flatten()
        .map(|&p| {
            segs.iter()
                .map(|&(u, v)| seg_dist(p, u, v))
                .fold(f64::INFINITY, f64::min)
        })
        .fold(0.0, f64::max)
}

/// `got` draws the same ink as `want`: each lies within `tol` of the other
/// and their lengths agree to 1 %.
fn same_ink(got: &[Vec<DVec2>], want: &[Vec<DVec2>], tol: f64, what: &str) {
    let (g, w) = (length(got), length(want));
    assert!(
        (g - w).abs() <= 0.01 * w + tol,
        "{what}: {g:.3} mm drawn, {w:.3} mm expected"
    );
    let (a, b) = (farthest(got, want), farthest(want, got));
    assert!(a <= tol && b <= tol, "{what}: {a:.4} / {b:.4} mm apart");
}

/// The paths of an SVG layer group (`<g … inkscape:label="LABEL" …>`) as
/// page mm (y up on a sheet `height` tall), read straight from the text.
fn svg_layers(svg: &str, height: f64) -> Vec<(String, String, Vec<Vec<DVec2>>)> {
    let attr = |tag: &str, name: &str| -> Option<String> {
        let at = tag.find(&format!(" {name}=\""))? + name.len() + 3;
        Some(tag[at..].split('"').next()?.to_string())
    };
    let mut out = Vec::new();
    for part in svg.split("<g ").skip(1) {
        let tag = &part[..part.find('>').unwrap()];
        let (Some(label), Some(stroke)) = (attr(tag, "inkscape:label"), attr(tag, "stroke")) else {
            continue;
        };
        let body = &part[..part.find("</g>").unwrap_or(part.len())];
        let mut lines = Vec::new();
        for p in body.split("<path ").skip(1) {
            let d = attr(&format!(" {p}"), "d").unwrap();
            let mut pts: Vec<DVec2> = Vec::new();
            for cmd in d.split(['M', 'L']).map(str::trim).filter(|c| !c.is_empty()) {
                if cmd == "Z" {
                    continue;
                }
                let xy: Vec<f64> = cmd
                    .trim_end_matches('Z')
                    .split_whitespace()
                    .map(|n| n.parse().unwrap())
                    .collect();
                pts.push(DVec2::new(xy[0], height - xy[1]));
            }
            if d.trim_end().ends_with('Z') {
                pts.push(pts[0]);
            }
            lines.push(pts);
        }
        out.push((label, stroke, lines));
    }
    out
}

#[test]
fn an_svg_page_has_one_stroked_inkscape_layer_per_colour_holding_that_colours_lines() {
    let dir = tempfile::tempdir().unwrap();
    let svg = std::fs::read_to_string(four_page(dir.path())).unwrap();
    let layers = svg_layers(&svg, 297.0);
    let labels: Vec<(&str, &str)> = layers
        .iter()
        .map(|(l, s, _)| (l.as_str(), s.as_str()))
        .collect();
    assert_eq!(
        labels,
        [
            ("1 #000000", "#000000"),
            ("2 #c82828", "#c82828"),
            ("3 #1414c8", "#1414c8"),
            ("4 #14a014", "#14a014")
        ]
    );
    assert_eq!(svg.matches(r#"inkscape:groupmode="layer""#).count(), 4);
    for n in 1..=4 {
        assert!(svg.contains(&format!(r#"id="layer{n}""#)), "{svg}");
    }
    let opts = RenderOptions {
        frames: Some("1".parse().unwrap()),
        ..RenderOptions::default()
    };
    let want = lines_by_colour(&opts);
    assert_eq!(want.len(), 4);
    for ((label, _, got), (colour, lines)) in layers.iter().zip(&want) {
        assert!(label.ends_with(&colour.to_string()), "{label} {colour}");
        // Simplified by at most 0.01 mm, written to 1 µm.
        same_ink(got, lines, 0.02, label);
    }
}

#[test]
fn frames_as_layers_hold_their_colours_as_sub_layers() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("four");
    let run = ovoid(&[
        "render",
        four().to_str().unwrap(),
        "--layers",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(run.status.success(), "{}", text(&run.stderr));
    let svg = std::fs::read_to_string(dir.path().join("four.svg")).unwrap();
    // Three frame layers at the top, each holding its colours: frame 3
    // has no black left (the body turned red).
    let mut frames = Vec::new();
    for part in svg.split(r#"inkscape:label="frame "#).skip(1) {
        let body = &part[..part.find(r#"inkscape:label="frame "#).unwrap_or(part.len())];
        let subs: Vec<&str> = body
            .split(r#"inkscape:label=""#)
            .skip(1)
            .map(|s| s.split('"').next().unwrap())
            .collect();
        frames.push((part[..4].to_string(), subs));
    }
    assert_eq!(
        frames,
        [
            (
                "0001".into(),
                vec!["1 #000000", "2 #c82828", "3 #1414c8", "4 #14a014"]
            ),
            (
                "0002".into(),
                vec!["1 #000000", "2 #c82828", "3 #1414c8", "4 #14a014"]
            ),
            ("0003".into(), vec!["2 #c82828", "3 #1414c8", "4 #14a014"]),
        ]
    );
    // Every id is unique.
    let mut ids: Vec<&str> = svg
        .split(" id=\"")
        .skip(1)
        .map(|s| s.split('"').next().unwrap())
        .collect();
    let n = ids.len();
    ids.sort_unstable();
    ids.dedup();
    assert_eq!(ids.len(), n, "{svg}");
}

/// The device job of the four-colour deck's first frame.
fn device_job(device: &DeviceProfile, job: &JobOptions) -> (RenderOptions, render::DeviceJob) {
    let deck = ovoid::deck::parse_file(&four()).unwrap();
    let opts = RenderOptions {
        frames: Some("1".parse().unwrap()),
        layout: Layout::PerFrame,
        ..RenderOptions::default()
    };
    let fitted = render::fit_to_device(&opts, device).unwrap();
    let out = render::device_job(&deck, &opts, device, job).unwrap();
    (fitted, out)
}

/// Expected lines by colour in device units on the job's paper.
fn device_lines(
    device: &DeviceProfile,
    fitted: &RenderOptions,
    sheet: &ovoid::page::Sheet,
) -> Vec<(Rgb, Vec<Vec<DVec2>>)> {
    let place = Placement::new(device, &sheet.paper, None).unwrap();
    lines_by_colour(fitted)
        .into_iter()
        .map(|(c, lines)| {
            let dev = lines
                .into_iter()
                .map(|l| {
                    l.into_iter()
                        .map(|p| place.to_device(p) * device.unit_mm)
                        .collect()
                })
                .collect();
            (c, dev)
        })
        .collect()
}

#[test]
fn the_hp7475a_draws_each_colour_with_its_own_pen_and_only_that_colours_lines() {
    let hp = profile("hp7475a");
    let (fitted, out) = device_job(&hp, &JobOptions::default());
    let want = device_lines(&hp, &fitted, &out.sheets[0]);
    // Read back as the plotter reads the bytes.
    let report = ovoid::sim::simulate_job(
        &out.job,
        &hp,
        &ovoid::sim::default_placement(&hp).paper.name,
    )
    .unwrap();
    assert_eq!(report.errors().count(), 0);
    let text = String::from_utf8_lossy(out.job.stream_bytes()).into_owned();
    let selects: Vec<&str> = text.split(';').filter(|i| i.starts_with("SP")).collect();
    assert_eq!(selects, ["SP1", "SP2", "SP3", "SP4", "SP0"]);
    // Pens in order of first use: black, red, blue, green.
    for (pen, (colour, lines)) in (1u32..).zip(&want) {
        let got: Vec<Vec<DVec2>> = report
            .record
            .strokes
            .iter()
            .filter(|s| s.pen == pen)
            .map(|s| s.points.iter().map(|&p| p * hp.unit_mm).collect())
            .collect();
        // Plotter units are 0.025 mm.
        same_ink(&got, lines, 0.05, &format!("pen {pen} ({colour})"));
    }
    assert_eq!(report.record.pen_changes, 4);
    // Each pen selection takes the profile's time.
    let per = match hp.machine {
        ovoid::device::Machine::Hpgl(m) => m.pen_change_s,
        _ => unreachable!("the 7475A speaks HP-GL"),
    };
    assert!((report.record.pen_change_s - 4.0 * per).abs() < 1e-9);
}

#[test]
fn a_pens_map_chooses_the_pens_and_the_rest_take_free_stalls() {
    let hp = profile("hp7475a");
    let job = JobOptions {
        pens: "#c82828=6,#000000=5".parse().unwrap(),
        ..JobOptions::default()
    };
    let (fitted, out) = device_job(&hp, &job);
    let want = device_lines(&hp, &fitted, &out.sheets[0]);
    let report = ovoid::sim::simulate(out.job.stream_bytes(), &hp);
    // black 5, red 6 (mapped); blue and green the first free stalls.
    let pens = [(Rgb::BLACK, 5), (RED, 6), (BLUE, 1), (GREEN, 2)];
    for (colour, pen) in pens {
        let lines = &want.iter().find(|(c, _)| *c == colour).unwrap().1;
        let got: Vec<Vec<DVec2>> = report
            .record
            .strokes
            .iter()
            .filter(|s| s.pen == pen)
            .map(|s| s.points.iter().map(|&p| p * hp.unit_mm).collect())
            .collect();
        same_ink(&got, lines, 0.05, &format!("pen {pen} ({colour})"));
    }
}

#[test]
fn pen_errors_are_named_at_the_flag_or_colour_and_write_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let deck = four();
    let d = deck.to_str().unwrap();
    for (args, says) in [
        (
            vec!["--device", "hp7475a", "--pens", "#c82828=7"],
            vec!["--pens \"#c82828=7\"", "HP 7475A has 6 pens", "help:"],
        ),
        (
            vec!["--device", "hp7470a"],
            vec![
                "colour #1414c8 has no pen left",
                "4 colours",
                "2 pens",
                "help:",
            ],
        ),
        (
            vec!["--device", "hp7475a", "--pen-per-layer"],
            vec!["--pen-per-layer", "colour cards choose the pens"],
        ),
    ] {
        let mut all = vec!["render", d, "--format", "hpgl", "-o", "out"];
        all.extend(&args);
        let out = ovoid_in(&all, dir.path());
        assert_eq!(
            out.status.code(),
            Some(1),
            "{args:?}: {}",
            text(&out.stderr)
        );
        assert_mentions(&text(&out.stderr), &says);
        assert_eq!(
            std::fs::read_dir(dir.path()).unwrap().count(),
            0,
            "{args:?}"
        );
    }
    // A malformed map is a usage error of the flag.
    let out = ovoid_in(
        &[
            "render", d, "--format", "hpgl", "--device", "hp7475a", "--pens", "#c82828", "-o",
            "out",
        ],
        dir.path(),
    );
    assert_eq!(out.status.code(), Some(2));
    assert_mentions(&text(&out.stderr), &["--pens", "expected COLOUR=PEN"]);
}

#[test]
fn grbl_pauses_for_each_new_colour_with_the_pen_parked_and_draws_each_colour_between_pauses() {
    let grbl = profile("grbl-servo");
    let (fitted, out) = device_job(&grbl, &JobOptions::default());
    let want = device_lines(&grbl, &fitted, &out.sheets[0]);
    let file = out.job.files().remove(0);
    let text = String::from_utf8(file.clone()).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    let pauses: Vec<usize> = (0..lines.len())
        .filter(|&i| lines[i] == "M0" || lines[i].starts_with("M0 "))
        .collect();
    assert_eq!(pauses.len(), 3, "{text}");
    // Each pause names the pen to put in, for whoever runs the file.
    for (&i, want) in pauses.iter().zip(["#c82828", "#1414c8", "#14a014"]) {
        assert_eq!(lines[i], format!("M0 ; put in the {want} pen"));
    }
    // Parked before each: the line before is the park move with the pen up.
    for &i in &pauses {
        assert!(lines[i - 1].starts_with("G0"), "{}", lines[i - 1]);
    }
    // The colours asked for, in order.
    let asked: Vec<Rgb> = out
        .job
        .commands
        .iter()
        .filter_map(|c| match c.kind {
            CommandKind::ChangePen { colour, .. } => Some(colour),
            _ => None,
        })
        .collect();
    assert_eq!(asked, [RED, BLUE, GREEN]);
    // What the firmware draws before each pause, read back by the
    // simulator on the file cut at the pauses.
    let mut cuts: Vec<usize> = pauses
        .iter()
        .map(|&i| lines[..i].iter().map(|l| l.len() + 1).sum())
        .collect();
    cuts.push(file.len());
    let mut before = 0;
    for (k, cut) in cuts.iter().enumerate() {
        let r = ovoid::sim::simulate(&file[..*cut], &grbl);
        assert_eq!(r.errors().count(), 0);
        let got: Vec<Vec<DVec2>> = r.record.strokes[before..]
            .iter()
            .map(|s| s.points.iter().map(|&p| p * grbl.unit_mm).collect())
            .collect();
        before = r.record.strokes.len();
        same_ink(&got, &want[k].1, 0.05, &format!("between pauses {k}"));
    }
    let whole = ovoid::sim::simulate(&file, &grbl);
    assert_eq!(whole.record.pauses, 3);
}

#[test]
fn sim_counts_the_pen_changes_and_their_time() {
    let d = four();
    let out = ovoid(&[
        "sim",
        d.to_str().unwrap(),
        "--device",
        "grbl-servo",
        "--frames",
        "1",
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let t = text(&out.stdout);
    assert_mentions(
        &t,
        &[
            "pen changes:  3 by the operator (pen parked first: ",
            "pauses:       3",
        ],
    );
    // The parking time: more than nothing, less than the whole plot.
    let secs = |after: &str| -> f64 {
        let at = t.find(after).unwrap() + after.len();
        t[at..].split(' ').next().unwrap().parse().unwrap()
    };
    let parking = secs("pen parked first: ");
    let total: f64 = {
        let at = t.find("plot time:").unwrap();
        let line = t[at..].lines().next().unwrap();
        line.split('(')
            .nth(1)
            .unwrap()
            .trim_end_matches(" s)")
            .parse()
            .unwrap()
    };
    assert!(parking > 0.0 && parking < total, "{t}");
    let out = ovoid(&[
        "sim",
        d.to_str().unwrap(),
        "--device",
        "hp7475a",
        "--frames",
        "1",
    ]);
    assert_mentions(&text(&out.stdout), &["pen changes:  4 ("]);
}

/// Records what the operator is asked; asks for a clean stop (Ctrl-C)
/// once `stop_at` strokes are confirmed.
struct Operator {
    asked: Vec<String>,
    cancel: ovoid::link::CancelToken,
    stop_at: Option<u32>,
}

impl ovoid::link::Progress for Operator {
    fn pause(&mut self, message: &str) -> bool {
        self.asked.push(message.to_string());
        true
    }

    fn update(&mut self, info: &ovoid::link::ProgressInfo) {
        if self
            .stop_at
            .is_some_and(|at| info.strokes_done >= at && info.strokes_done < info.strokes)
        {
            self.stop_at = None;
            self.cancel.request();
        }
    }
}

#[test]
fn plotting_asks_for_each_pen_and_a_resume_after_a_pen_change_asks_for_the_pen_it_draws_with() {
    use crate::util::link::{run_with, sim_opts, stream_opts};
    use ovoid::link::{HpglHandshake, Journal, Plan};
    let grbl = profile("grbl-servo");
    let (fitted, out) = device_job(&grbl, &JobOptions::default());
    let want = device_lines(&grbl, &fitted, &out.sheets[0]);
    let job = &out.job;
    let dir = tempfile::tempdir().unwrap();
    let journal = dir.path().join("four.journal");
    let stream = stream_opts(HpglHandshake::Query, Some(journal.clone()));
    let sim = || sim_opts(40.0, ovoid::simdev::Faults::default());

    // The whole job: a prompt for each new colour, in order.
    let cancel = ovoid::link::CancelToken::new();
    let mut op = Operator {
        asked: Vec::new(),
        cancel: cancel.clone(),
        stop_at: None,
    };
    let (r, _) = run_with(
        job,
        &grbl,
        sim(),
        &stream,
        &Plan::full(),
        Journal::new(job, &grbl.name),
        &mut op,
        &cancel,
    );
    r.unwrap_or_else(|s| panic!("{}", s.error));
    assert_eq!(
        op.asked,
        [
            "put in the #c82828 pen",
            "put in the #1414c8 pen",
            "put in the #14a014 pen"
        ]
    );

    // Stopped by the operator after the third stroke (the red head's),
    // past the first pen change.
    let cancel = ovoid::link::CancelToken::new();
    let mut op = Operator {
        asked: Vec::new(),
        cancel: cancel.clone(),
        stop_at: Some(3),
    };
    let (r, _) = run_with(
        job,
        &grbl,
        sim(),
        &stream,
        &Plan::full(),
        Journal::new(job, &grbl.name),
        &mut op,
        &cancel,
    );
    assert!(r.is_err(), "the job was to stop");
    assert_eq!(op.asked[0], "put in the #c82828 pen");
    let j = Journal::load(&journal).unwrap();
    assert!(j.strokes_done >= 3 && !j.complete, "{j:?}");

    // The resume: the first thing asked is the pen of the colour of the
    // first line it draws, whichever that is.
    let cancel = ovoid::link::CancelToken::new();
    let mut op = Operator {
        asked: Vec::new(),
        cancel: cancel.clone(),
        stop_at: None,
    };
    let plan = ovoid::link::plan_resume(job, j.next_command);
    let (r, dev) = run_with(job, &grbl, sim(), &stream, &plan, j, &mut op, &cancel);
    r.unwrap_or_else(|s| panic!("{}", s.error));
    let first: Vec<DVec2> = dev.report.record.strokes[0]
        .points
        .iter()
        .map(|&p| p * grbl.unit_mm)
        .collect();
    let (colour, _) = want
        .iter()
        .min_by(|a, b| {
            farthest(std::slice::from_ref(&first), &a.1)
                .total_cmp(&farthest(std::slice::from_ref(&first), &b.1))
        })
        .unwrap();
    assert!(
        farthest(
            std::slice::from_ref(&first),
            &want.iter().find(|(c, _)| c == colour).unwrap().1
        ) < 0.05
    );
    assert!(
        op.asked
            .first()
            .is_some_and(|m| m.starts_with(&format!("put in the {colour} pen"))),
        "asked {:?}, drew {colour} first",
        op.asked
    );
    assert_ne!(
        *colour,
        Rgb::BLACK,
        "the resume was to come after a pen change"
    );
}

#[test]
fn a_device_preview_reports_the_pen_changes_and_their_time() {
    let dir = tempfile::tempdir().unwrap();
    let d = four();
    let png = dir.path().join("p.png");
    let run = |device: &str| {
        let out = ovoid(&[
            "preview",
            d.to_str().unwrap(),
            "--device",
            device,
            "--frames",
            "1",
            "-o",
            png.to_str().unwrap(),
        ]);
        assert!(out.status.success(), "{}", text(&out.stderr));
        text(&out.stderr)
    };
    assert_mentions(&run("grbl-servo"), &["3 pen change(s) by the operator: "]);
    let hp = profile("hp7475a");
    let per = match hp.machine {
        ovoid::device::Machine::Hpgl(m) => m.pen_change_s,
        _ => unreachable!("the 7475A speaks HP-GL"),
    };
    assert_mentions(
        &run("hp7475a"),
        &[&format!("4 pen changes: {:.0} s", 4.0 * per)],
    );
}

// ---------------------------------------------------------------------
// vpype, the real one: it reads our layers as we write them, and we read
// its output as it writes it.

/// vpype's reading of `svg`: (layer id, name, colour, line count) per
/// layer, by its own multilayer reader or, with `by_stroke`, by stroke
/// colour (`vpype read --attr stroke`). `None` when vpype is not
/// installed (CI sets OVOID_REQUIRE_VPYPE=1: then it is a failure).
fn vpype_layers(svg: &Path, by_stroke: bool) -> Option<Vec<(usize, String, String, usize)>> {
    let script = r#"
import sys, vpype as vp
path, by = sys.argv[1], sys.argv[2] == "1"
doc = vp.read_svg_by_attributes(path, ["stroke"], 0.05) if by else vp.read_multilayer_svg(path, 0.05)
for lid, lc in sorted(doc.layers.items()):
    c = lc.property("vp_color")
    print("%d\t%s\t#%02x%02x%02x\t%d" % (lid, lc.property("vp_name") or "", c.red, c.green, c.blue, len(lc)))
"#;
    let out = std::process::Command::new("python3")
        .args([
            "-c",
            script,
            svg.to_str().unwrap(),
            if by_stroke { "1" } else { "0" },
        ])
        .output();
    let installed = out.as_ref().is_ok_and(|o| o.status.success());
    if !installed {
        let why = out.map_or_else(|e| e.to_string(), |o| text(&o.stderr));
        assert!(
            std::env::var_os("OVOID_REQUIRE_VPYPE").is_none(),
            "vpype is required (OVOID_REQUIRE_VPYPE) but did not run: {why}"
        );
        eprintln!("vpype interop skipped: vpype is not installed (pip install vpype)");
        return None;
    }
    let stdout = text(&out.unwrap().stdout);
    Some(
        stdout
            .lines()
            .map(|l| {
                let f: Vec<&str> = l.split('\t').collect();
                (
                    f[0].parse().unwrap(),
                    f[1].into(),
                    f[2].into(),
                    f[3].parse().unwrap(),
                )
            })
            .collect(),
    )
}

/// How ovoid's reader sees `svg`: (number, name, colour, line count).
fn our_layers(svg: &Path, by_stroke: bool) -> Vec<(Option<usize>, String, Option<String>, usize)> {
    let opts = ovoid::input::ReadOptions {
        tolerance: 0.01,
        by_stroke,
    };
    ovoid::input::read_svg_file_with(svg, &opts)
        .unwrap()
        .sheet
        .layers
        .into_iter()
        .map(|l| {
            (
                l.number,
                l.name,
                l.colour.map(|c| c.to_string()),
                l.lines.len(),
            )
        })
        .collect()
}

#[test]
fn vpype_reads_our_four_colour_page_as_four_layers_and_we_read_its_output_the_same() {
    let dir = tempfile::tempdir().unwrap();
    let ours = four_page(dir.path());
    let Some(theirs) = vpype_layers(&ours, false) else {
        return;
    };
    let paths = |svg: &Path| -> Vec<usize> {
        let t = std::fs::read_to_string(svg).unwrap();
        t.split("<g ")
            .skip(1)
            .map(|g| g.matches("<path").count())
            .collect()
    };
    let expected: Vec<(usize, String, String, usize)> = [
        (1, "1 #000000", "#000000"),
        (2, "2 #c82828", "#c82828"),
        (3, "3 #1414c8", "#1414c8"),
        (4, "4 #14a014", "#14a014"),
    ]
    .iter()
    .zip(paths(&ours))
    .map(|(&(n, name, c), lines)| (n, name.to_string(), c.to_string(), lines))
    .collect();
    assert_eq!(theirs, expected);
    // By stroke too: the same four colours.
    let by: Vec<(usize, String, usize)> = vpype_layers(&ours, true)
        .unwrap()
        .into_iter()
        .map(|(n, _, c, k)| (n, c, k))
        .collect();
    let want: Vec<(usize, String, usize)> = expected
        .iter()
        .map(|(n, _, c, k)| (*n, c.clone(), *k))
        .collect();
    assert_eq!(by, want);

    // vpype's own output of our page, read back by ovoid: the same layers,
    // numbers, names, colours and lines (vpype may have joined none).
    let written = dir.path().join("vpype.svg");
    let v = std::process::Command::new("vpype")
        .args([
            "read",
            ours.to_str().unwrap(),
            "write",
            written.to_str().unwrap(),
        ])
        .output()
        .expect("vpype runs");
    assert!(v.status.success(), "{}", text(&v.stderr));
    let again = vpype_layers(&written, false).unwrap();
    let read = our_layers(&written, false);
    let read: Vec<(usize, String, String, usize)> = read
        .into_iter()
        .map(|(n, name, c, k)| (n.unwrap(), name, c.unwrap(), k))
        .collect();
    assert_eq!(read, again);
    assert_eq!(read, expected);
    // And ovoid's --by-stroke agrees with vpype's on its file.
    let by: Vec<(String, usize)> = our_layers(&written, true)
        .into_iter()
        .map(|(_, _, c, k)| (c.unwrap(), k))
        .collect();
    let theirs: Vec<(String, usize)> = vpype_layers(&written, true)
        .unwrap()
        .into_iter()
        .map(|(_, _, c, k)| (c, k))
        .collect();
    assert_eq!(by, theirs);
}

#[test]
fn optimize_keeps_layer_names_numbers_and_colours_and_leaves_out_documentation_layers() {
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("in.svg");
    std::fs::write(
        &input,
        r##"<svg xmlns="http://www.w3.org/2000/svg" xmlns:inkscape="http://www.inkscape.org/namespaces/inkscape" width="100mm" height="100mm" viewBox="0 0 100 100">
  <g id="layer2" inkscape:groupmode="layer" inkscape:label="hands" stroke="#1414c8" fill="none">
    <path d="M10 10 L20 10"/><path d="M20 10 L30 10"/>
  </g>
  <g id="layer5" inkscape:label="head" style="stroke:#c82828;fill:none"><circle cx="50" cy="50" r="10"/></g>
  <g inkscape:groupmode="layer" inkscape:label="%notes"><path d="M0 0 L90 90" stroke="black"/></g>
</svg>"##,
    )
    .unwrap();
    let output = dir.path().join("out.svg");
    let run = ovoid(&[
        "optimize",
        input.to_str().unwrap(),
        "-o",
        output.to_str().unwrap(),
    ]);
    assert!(run.status.success(), "{}", text(&run.stderr));
    assert_mentions(&text(&run.stderr), &["'%notes' not drawn"]);
    let svg = std::fs::read_to_string(&output).unwrap();
    let layers = svg_layers(&svg, 100.0);
    let got: Vec<(&str, &str, usize)> = layers
        .iter()
        .map(|(l, s, lines)| (l.as_str(), s.as_str(), lines.len()))
        .collect();
    // The two halves of the hands' line joined into one.
    assert_eq!(got, [("hands", "#1414c8", 1), ("head", "#c82828", 1)]);
    assert!(
        svg.contains(r#"id="layer2""#) && svg.contains(r#"id="layer5""#),
        "{svg}"
    );
    if let Some(v) = vpype_layers(&output, false) {
        let ids: Vec<(usize, String, String)> =
            v.into_iter().map(|(n, name, c, _)| (n, name, c)).collect();
        assert_eq!(
            ids,
            [
                (2, "hands".to_string(), "#1414c8".to_string()),
                (5, "head".to_string(), "#c82828".to_string())
            ]
        );
    }
}

#[test]
fn the_bundled_colour_decks_draw_their_figures_in_several_pens() {
    for (deck, colours) in [("wave_colour", 4), ("dog_colour", 3)] {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("decks/{deck}.deck"));
        let out = ovoid(&["check", path.to_str().unwrap()]);
        assert!(out.status.success(), "{deck}: {}", text(&out.stderr));
        assert_mentions(
            &text(&out.stdout),
            &[&format!("colours: {colours} (pens in order of first use)")],
        );
        // On a one-pen plotter, the first frame: a pause before each new
        // colour.
        let deck_ = ovoid::deck::parse_file(&path).unwrap();
        let grbl = profile("grbl-servo");
        let opts = RenderOptions {
            frames: Some("1".parse().unwrap()),
            ..RenderOptions::default()
        };
        let job = render::device_job(&deck_, &opts, &grbl, &JobOptions::default())
            .unwrap()
            .job;
        let pauses = job
            .commands
            .iter()
            .filter(|c| matches!(c.kind, CommandKind::ChangePen { .. }))
            .count();
        assert_eq!(pauses, colours - 1, "{deck}");
    }
}

#[test]
fn a_two_pen_7470a_swaps_the_pen_in_its_last_stall_for_the_colours_past_its_stalls() {
    let hp = profile("hp7470a");
    let job = JobOptions {
        swap_pens: true,
        ..JobOptions::default()
    };
    let (fitted, out) = device_job(&hp, &job);
    let want = device_lines(&hp, &fitted, &out.sheets[0]);
    // Black in stall 1, red in stall 2; blue and then green swapped into
    // stall 2, the pen stored (SP0) before each swap.
    let changes: Vec<(u32, Rgb)> = out
        .job
        .commands
        .iter()
        .filter_map(|c| match c.kind {
            CommandKind::ChangePen { pen, colour } => Some((pen, colour)),
            _ => None,
        })
        .collect();
    assert_eq!(changes, [(2, BLUE), (2, GREEN)]);
    let text = String::from_utf8_lossy(out.job.stream_bytes()).into_owned();
    let selects: Vec<&str> = text.split(';').filter(|i| i.starts_with("SP")).collect();
    assert_eq!(selects, ["SP1", "SP2", "SP0", "SP2", "SP0", "SP2", "SP0"]);
    // Each colour's lines drawn between the pauses, read back command by
    // command.
    let cuts: Vec<usize> = out
        .job
        .commands
        .iter()
        .enumerate()
        .filter(|(_, c)| matches!(c.kind, CommandKind::ChangePen { .. }))
        .map(|(i, _)| i)
        .chain([out.job.commands.len()])
        .collect();
    let mut before = 0;
    let mut drawn: Vec<Vec<Vec<DVec2>>> = Vec::new();
    for cut in cuts {
        let bytes: Vec<u8> = out.job.commands[..cut]
            .iter()
            .flat_map(|c| out.job.command_bytes(c).to_vec())
            .collect();
        let r = ovoid::sim::simulate(&bytes, &hp);
        assert_eq!(r.errors().count(), 0);
        drawn.push(
            r.record.strokes[before..]
                .iter()
                .map(|s| s.points.iter().map(|&p| p * hp.unit_mm).collect())
                .collect(),
        );
        before = r.record.strokes.len();
    }
    // Before the first swap: black and red; then blue; then green.
    let lines = |c: Rgb| want.iter().find(|(k, _)| *k == c).unwrap().1.clone();
    let first: Vec<Vec<DVec2>> = lines(Rgb::BLACK).into_iter().chain(lines(RED)).collect();
    same_ink(&drawn[0], &first, 0.05, "black and red");
    same_ink(&drawn[1], &lines(BLUE), 0.05, "blue");
    same_ink(&drawn[2], &lines(GREEN), 0.05, "green");
    let report = ovoid::sim::simulate_job(
        &out.job,
        &hp,
        &ovoid::sim::default_placement(&hp).paper.name,
    )
    .unwrap();
    assert_eq!(report.record.operator_pen_changes, 2);
    // Without --swap-pens the same job is refused (above); the prompt
    // names the stall.
    assert_eq!(
        ovoid::link::pen_prompt(GREEN, Some(2)),
        "put the #14a014 pen in stall 2"
    );
}
