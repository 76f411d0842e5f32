//! `ovoid optimize` run as a real binary on SVG fixtures. The output is read
//! back with a plain XML parser here (not the crate's reader) and compared
//! with strokes worked out by hand from each fixture.

use std::path::{Path, PathBuf};
use std::process::Output;

use glam::DVec2;
use resvg::usvg::roxmltree;

use crate::util::{assert_mentions, ovoid, seg_dist, text};

const INKSCAPE_NS: &str = "http://www.inkscape.org/namespaces/inkscape";

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/svg")
        .join(name)
}

/// A stroke as drawn: its points (SVG coordinates) and whether it closes.
#[derive(Debug, Clone)]
struct Stroke {
    points: Vec<DVec2>,
    closed: bool,
}

impl Stroke {
    fn open(p: &[(f64, f64)]) -> Self {
        Stroke {
            points: p.iter().map(|&(x, y)| DVec2::new(x, y)).collect(),
            closed: false,
        }
    }

    fn segments(&self) -> Vec<(DVec2, DVec2)> {
        let mut pts = self.points.clone();
        if self.closed {
            pts.push(pts[0]);
        }
        pts.windows(2).map(|w| (w[0], w[1])).collect()
    }
}

/// The output's size attributes and its layers' strokes, in document order.
struct Parsed {
    width: String,
    height: String,
    view_box: String,
    layers: Vec<(String, Vec<Stroke>)>,
}

fn parse_output(text: &str) -> Parsed {
    let doc = roxmltree::Document::parse(text).expect("the output is well-formed XML");
    let root = doc.root_element();
    assert_eq!(root.tag_name().name(), "svg");
    let mut layers = Vec::new();
    for g in root.children().filter(|n| n.has_tag_name("g")) {
        assert_eq!(g.attribute((INKSCAPE_NS, "groupmode")), Some("layer"));
        let label = g
            .attribute((INKSCAPE_NS, "label"))
            .unwrap_or("")
            .to_string();
        let mut strokes = Vec::new();
        for e in g.children().filter(|n| n.is_element()) {
            assert_eq!(e.tag_name().name(), "path", "strokes are <path> elements");
            let s = parse_path(e.attribute("d").expect("d"));
            strokes.push(s);
        }
        layers.push((label, strokes));
    }
    Parsed {
        width: root.attribute("width").unwrap_or("").into(),
        height: root.attribute("height").unwrap_or("").into(),
        view_box: root.attribute("viewBox").unwrap_or("").into(),
        layers,
    }
}

/// Path data of straight moves only: `M x y L x y … [Z]`.
fn parse_path(d: &str) -> Stroke {
    let mut toks = d.split_whitespace().peekable();
    let mut points = Vec::new();
    let mut closed = false;
    while let Some(t) = toks.next() {
        if t == "Z" {
            closed = true;
            continue;
        }
        let (cmd, x) = t.split_at(1);
        assert!(cmd == "M" || cmd == "L", "unexpected path command in {d}");
        let y = toks.next().expect("y");
        points.push(DVec2::new(x.parse().expect("x"), y.parse().expect("y")));
    }
    Stroke { points, closed }
}

/// The largest distance from points sampled along `a` to the strokes `b`.
fn directed(a: &[Stroke], b: &[Stroke]) -> f64 {
    let sb: Vec<_> = b.iter().flat_map(Stroke::segments).collect();
    let mut worst: f64 = 0.0;
    for (u, v) in a.iter().flat_map(Stroke::segments) {
        for i in 0..=50 {
            let p = u.lerp(v, f64::from(i) / 50.0);
            worst = worst.max(
                sb.iter()
                    .map(|&s| seg_dist(p, s))
                    .fold(f64::INFINITY, f64::min),
            );
        }
    }
    worst
}

fn same_drawing(got: &[Stroke], want: &[Stroke], tol: f64) {
    let (ab, ba) = (directed(got, want), directed(want, got));
    assert!(
        ab <= tol && ba <= tol,
        "drawings differ by {ab} / {ba}\ngot {got:#?}"
    );
}

/// `ovoid optimize` on the fixture `svg`, written to `out`, with `extra`
/// flags.
fn optimize(svg: &str, out: &str, extra: &[&str]) -> Output {
    let input = fixture(svg);
    let mut args = vec!["optimize", input.to_str().unwrap(), "-o", out];
    args.extend_from_slice(extra);
    ovoid(&args)
}

/// `run` exited 0 (its stderr shown if not).
fn assert_success(run: &Output) {
    assert!(run.status.success(), "{}", text(&run.stderr));
}

fn temp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("ovoid-optimize-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("temp dir");
    d
}

#[test]
fn transforms_and_nested_groups() {
    let dir = temp_dir("transforms");
    let out = dir.join("out.svg");
    let run = optimize("transforms.svg", out.to_str().unwrap(), &["--stats"]);
    assert_success(&run);
    let text = std::fs::read_to_string(&out).expect("output written");
    let p = parse_output(&text);
    assert_eq!(
        (p.width.as_str(), p.height.as_str(), p.view_box.as_str()),
        ("200mm", "100mm", "0 0 200 100")
    );
    assert_eq!(p.layers.len(), 1);
    let strokes = &p.layers[0].1;
    // Worked out by hand from the fixture's transforms.
    let want = vec![
        Stroke::open(&[(10.0, 20.0), (10.0, 30.0)]),
        Stroke::open(&[(60.0, 60.0), (80.0, 60.0), (80.0, 80.0)]),
        Stroke {
            closed: true,
            ..Stroke::open(&[(100.0, 10.0), (120.0, 10.0), (120.0, 20.0), (100.0, 20.0)])
        },
        Stroke::open(&[(150.0, 50.0), (160.0, 50.0)]),
        Stroke::open(&[(170.0, 50.0), (180.0, 50.0), (180.0, 60.0)]),
        Stroke::open(&[(0.0, 90.0), (20.0, 90.0)]),
    ];
    same_drawing(strokes, &want, 1e-3);
    // The two touching lines became one stroke; the rectangle stayed closed.
    assert_eq!(strokes.len(), 6, "{strokes:#?}");
    assert_eq!(strokes.iter().filter(|s| s.closed).count(), 1);
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert_mentions(&stderr, &["before:", "after:"]);
    assert_mentions(&stderr, &["7 lifts", "6 lifts"]);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn layers_units_and_curves() {
    let run = optimize("layers_curves.svg", "-", &[]);
    assert_success(&run);
    let p = parse_output(&String::from_utf8(run.stdout).expect("UTF-8"));
    // 8 in × 4 in, and one user unit is 0.254 mm.
    assert_eq!(
        (p.width.as_str(), p.height.as_str()),
        ("203.2mm", "101.6mm")
    );
    assert_eq!(p.view_box, "0 0 203.2 101.6");
    let names: Vec<&str> = p.layers.iter().map(|(n, _)| n.as_str()).collect();
    assert_eq!(names, vec!["unlayered", "Outline", "Detail"]);
    let k = 0.254;
    same_drawing(
        &p.layers[0].1,
        &[Stroke::open(&[(0.0, 390.0 * k), (100.0 * k, 390.0 * k)])],
        1e-3,
    );
    // The circle: one closed stroke within 0.02 mm of the true circle.
    let circle = &p.layers[1].1;
    assert_eq!(circle.len(), 1);
    assert!(
        circle[0].closed && circle[0].points.len() >= 24,
        "{:?}",
        circle[0]
    );
    let c = DVec2::new(400.0 * k, 200.0 * k);
    for (u, v) in circle[0].segments() {
        for i in 0..=10 {
            let q = u.lerp(v, f64::from(i) / 10.0);
            assert!(
                (q.distance(c) - 100.0 * k).abs() < 0.02,
                "{q} off the circle"
            );
        }
    }
    // The cubic, scaled by ½ and moved by (600,100): compare with the curve
    // sampled densely from its control points.
    let ctrl = [
        (600.0, 100.0),
        (600.0, 150.0),
        (700.0, 150.0),
        (700.0, 100.0),
    ]
    .map(|(x, y)| DVec2::new(x * k, y * k));
    let curve: Vec<DVec2> = (0..=2000)
        .map(|i| {
            let t = f64::from(i) / 2000.0;
            let u = 1.0 - t;
            ctrl[0] * (u * u * u)
                + ctrl[1] * (3.0 * u * u * t)
                + ctrl[2] * (3.0 * u * t * t)
                + ctrl[3] * (t * t * t)
        })
        .collect();
    let want = Stroke {
        points: curve,
        closed: false,
    };
    same_drawing(&p.layers[2].1, &[want], 0.025);
}

#[test]
fn malformed_svg_fails_with_a_message_and_writes_nothing() {
    let dir = temp_dir("malformed");
    let out = dir.join("out.svg");
    let run = optimize("malformed.svg", out.to_str().unwrap(), &[]);
    assert_eq!(run.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(stderr.contains("malformed.svg:4:"), "{stderr}");
    assert!(stderr.contains("malformed SVG"), "{stderr}");
    assert!(!out.exists(), "no output file");
    assert_eq!(
        std::fs::read_dir(&dir).unwrap().count(),
        0,
        "no temporary file left behind"
    );
    // A file already there is left as it was.
    std::fs::write(&out, "keep me").unwrap();
    let run = optimize("malformed.svg", out.to_str().unwrap(), &[]);
    assert_eq!(run.status.code(), Some(1));
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "keep me");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn missing_input_and_bad_tolerance_fail_cleanly() {
    let run = ovoid(&["optimize", "/nonexistent/in.svg", "-o", "-"]);
    assert_eq!(run.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(
        stderr.contains("/nonexistent/in.svg: cannot read: "),
        "{stderr}"
    );
    let run = optimize("transforms.svg", "-", &["--join-tolerance=-1"]);
    assert_eq!(run.status.code(), Some(2), "a usage error");
    assert!(String::from_utf8_lossy(&run.stderr).contains("--join-tolerance"));
}

#[test]
fn switches_turn_stages_off() {
    // With joining and simplifying off, the two touching lines stay two
    // strokes and every input vertex survives.
    let run = optimize(
        "transforms.svg",
        "-",
        &["--no-join", "--no-simplify", "--no-reloop", "--no-improve"],
    );
    assert_success(&run);
    let p = parse_output(&String::from_utf8(run.stdout).unwrap());
    let strokes = &p.layers[0].1;
    assert_eq!(strokes.len(), 7);
    let points: usize = strokes.iter().map(|s| s.points.len()).sum();
    assert_eq!(points, 2 + 3 + 4 + 2 + 3 + 2 + 2);
}

#[test]
fn what_cannot_be_drawn_is_said_and_an_svg_with_nothing_to_draw_is_an_error() {
    let dir = tempfile::tempdir().expect("tempdir");
    let input = dir.path().join("mixed.svg");
    std::fs::write(
        &input,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="100mm" height="100mm" viewBox="0 0 100 100">
<path d="M 0 0 L 10 10 L 20 NaN L 30 30" stroke="black" fill="none"/>
<line x1="50" y1="50" x2="60" y2="60" stroke="black"/>
<text x="10" y="10">Hello</text>
<image x="0" y="0" width="10" height="10" href="a.png"/>
</svg>"#,
    )
    .unwrap();
    let out = dir.path().join("out.svg");
    let run = ovoid(&[
        "optimize",
        input.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_success(&run);
    let err = text(&run.stderr);
    // Each left out, where and why, in ovoid's own words.
    assert_mentions(
        &err,
        &["mixed.svg:2:1: warning: <path> drawn only up to", "`NaN`"],
    );
    assert_mentions(&err, &["mixed.svg:4:1: warning: <text> not drawn"]);
    assert_mentions(&err, &["mixed.svg:5:1: warning: <image> not drawn"]);
    assert!(!err.contains("Error during path parsing"), "{err}");
    // What could be drawn is: the line, and the path up to its error.
    let drawn = parse_output(&std::fs::read_to_string(&out).unwrap());
    let got: Vec<Stroke> = drawn.layers.into_iter().flat_map(|l| l.1).collect();
    let line = |a: (f64, f64), b: (f64, f64)| Stroke {
        points: vec![DVec2::new(a.0, a.1), DVec2::new(b.0, b.1)],
        closed: false,
    };
    let want = [
        line((0.0, 0.0), (10.0, 10.0)),
        line((50.0, 50.0), (60.0, 60.0)),
    ];
    same_drawing(&got, &want, 1e-3);

    // Only text: nothing to draw is an error, and no file is written.
    let only_text = dir.path().join("words.svg");
    std::fs::write(
        &only_text,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="100mm" height="100mm"><text x="1" y="1">Hi</text></svg>"#,
    )
    .unwrap();
    let out2 = dir.path().join("out2.svg");
    let run = ovoid(&[
        "optimize",
        only_text.to_str().unwrap(),
        "-o",
        out2.to_str().unwrap(),
    ]);
    assert_eq!(run.status.code(), Some(1), "{}", text(&run.stderr));
    assert_mentions(
        &text(&run.stderr),
        &["words.svg has nothing a pen can draw"],
    );
    assert!(!out2.exists());
}
