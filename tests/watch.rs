//! `ovoid watch` over HTTP: the real binary on a port of its own, asked as
//! a browser asks (the page, the state, the frames, the event stream), and
//! the deck's files changed under it as an editor saves them.

use std::time::Duration;

use serde_json::Value;

use crate::util::watch::{Watch, built, deck_copy, rendered, save, wait_for};
use crate::util::{ovoid_in, text};

const BOW: &str = "decks/bow.deck";
const HUMAN: &str = "decks/figures/human.deck";

/// `human.deck` with line `n` (1-based) replaced by `line`.
fn with_line(original: &str, n: usize, line: &str) -> String {
    let mut lines: Vec<&str> = original.lines().collect();
    lines[n - 1] = line;
    lines.join("\n") + "\n"
}

/// The first line `ovoid check DECK` prints on standard error: a deck
/// error as the command line says it (`file:line:col: error: message`).
fn check_error(dir: &std::path::Path, deck: &str) -> String {
    let o = ovoid_in(&["check", deck], dir);
    assert!(!o.status.success(), "the deck checks");
    text(&o.stderr).lines().next().unwrap_or("").to_string()
}

#[test]
fn the_page_and_its_script_and_style_are_built_in_and_load_nothing_from_elsewhere() {
    let dir = deck_copy();
    let w = Watch::start(dir.path(), &[BOW]);
    let (status, kind, html) = w.get("/");
    assert_eq!(status, 200);
    assert_eq!(kind, "text/html; charset=utf-8");
    assert!(
        html.contains("<script src=\"/page.js\"></script>"),
        "{html}"
    );
    assert!(html.contains("href=\"/page.css\""), "{html}");
    let (status, kind, js) = w.get("/page.js");
    assert_eq!(
        (status, kind.as_str()),
        (200, "text/javascript; charset=utf-8")
    );
    assert!(js.contains("new EventSource('/events')"));
    let (status, kind, _) = w.get("/page.css");
    assert_eq!((status, kind.as_str()), (200, "text/css; charset=utf-8"));
    // Nothing fetched from another host: every src and href is the page's own.
    for page in [&html, &js] {
        for attr in [
            "src=\"http",
            "href=\"http",
            "fetch('http",
            "url(http",
            "//cdn",
        ] {
            assert!(!page.contains(attr), "{attr} in the page");
        }
    }
    let (line, _) = w.raw(&format!(
        "HEAD / HTTP/1.1\r\nHost: {}\r\nConnection: close\r\n\r\n",
        w.addr
    ));
    assert!(line.starts_with("HTTP/1.1 200"), "{line}");
}

#[test]
fn every_frame_is_the_svg_render_writes_with_its_numbers() {
    frames_as_render_writes(&[]);
}

#[test]
fn with_render_options_every_frame_is_still_what_render_writes() {
    frames_as_render_writes(&[
        "--frames",
        "3-5",
        "--paper",
        "a5-landscape",
        "--tolerance",
        "0.2",
    ]);
    frames_as_render_writes(&["--scale", "0.1", "--points", "40", "--stroke-width", "0.5"]);
}

#[test]
fn the_frames_of_an_animate_block_are_served_as_render_writes_them() {
    frames_of_as_render_writes("decks/throw.deck", &["--frames", "17-19"]);
}

/// `ovoid watch BOW ARGS` serves the frames `ovoid render BOW ARGS` writes.
fn frames_as_render_writes(args: &[&str]) {
    frames_of_as_render_writes(BOW, args);
}

/// `ovoid watch DECK ARGS` serves the frames `ovoid render DECK ARGS` writes.
fn frames_of_as_render_writes(deck: &str, args: &[&str]) {
    let dir = deck_copy();
    let w = Watch::start(dir.path(), &[&[deck], args].concat());
    let events = w.events();
    let s = wait_for(&events, "the first build", |s| built(s, 1));
    // What the stream pushed is what /state says.
    assert_eq!(w.state(), s);
    let files = rendered(dir.path(), deck, args);
    let frames = s["frames"].as_array().unwrap();
    if args.is_empty() {
        // `ovoid check` says how many frames the deck makes; render wrote as many.
        let check = text(&ovoid_in(&["check", deck], dir.path()).stdout);
        assert!(
            check.contains(&format!("frames: {}", files.len())),
            "{check}"
        );
    }
    assert_eq!(frames.len(), files.len());
    assert_eq!(s["totals"]["frames"], files.len());
    for (f, file) in frames.iter().zip(&files) {
        let n = f["index"].as_u64().unwrap();
        let (status, kind, svg) = w.get(&format!("/frame/{n}.svg"));
        assert_eq!((status, kind.as_str()), (200, "image/svg+xml"));
        let want = std::fs::read_to_string(file).unwrap();
        assert_eq!(svg, want, "frame {n} differs from {}", file.display());
        // The numbers, counted from render's own file: a <path> per line.
        assert_eq!(f["lines"], want.matches("<path").count(), "frame {n}");
        assert!(f["pen_down_mm"].as_f64().unwrap() > 0.0);
        assert!(f["time_s"].is_null(), "no device, no plot time");
        // The travel: a move to each line's start (from the pen's home).
        let (status, _, travel) = w.get(&format!("/frame/{n}.json"));
        assert_eq!(status, 200);
        let travel: Value = serde_json::from_str(&travel).unwrap();
        assert_eq!(
            travel["starts"].as_array().unwrap().len(),
            f["lines"].as_u64().unwrap() as usize
        );
    }
    let sum: u64 = frames.iter().map(|f| f["lines"].as_u64().unwrap()).sum();
    assert_eq!(s["totals"]["lines"], sum);
    // A frame the deck does not make (or that is not selected) is not there.
    let last = frames.last().unwrap()["index"].as_u64().unwrap();
    let (status, _, _) = w.get(&format!("/frame/{}.svg", last + 1));
    assert_eq!(status, 404);
}

#[test]
fn with_a_device_the_frames_fit_its_reach_and_the_plot_time_is_the_simulators() {
    let dir = deck_copy();
    let w = Watch::start(dir.path(), &[BOW, "--device", "hp7475a"]);
    let events = w.events();
    let s = wait_for(&events, "the first build", |s| built(s, 1));
    assert_eq!(s["device"], "HP 7475A");
    let clip: Vec<f64> = s["clip"]
        .as_array()
        .expect("the hard-clip area")
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect();
    let [x, y, cw, ch] = clip[..] else {
        panic!("the hard-clip area is x, y, width, height: {clip:?}")
    };
    // On the A4 paper, inside it.
    assert!(
        x >= 0.0 && y >= 0.0 && x + cw <= 210.0 && y + ch <= 297.0,
        "{clip:?}"
    );
    // Every point every frame draws is inside the plotter's reach.
    for f in s["frames"].as_array().unwrap() {
        let svg = w.get(&format!("/frame/{}.svg", f["index"])).2;
        let mut points = 0;
        for d in svg.split(" d=\"").skip(1) {
            let d = &d[..d.find('"').unwrap()];
            let nums: Vec<f64> = d
                .split(|c: char| c.is_ascii_alphabetic() || c.is_whitespace())
                .filter(|t| !t.is_empty())
                .map(|t| t.parse().unwrap())
                .collect();
            for p in nums.chunks(2) {
                assert!(
                    p[0] >= x && p[0] <= x + cw && p[1] >= y && p[1] <= y + ch,
                    "frame {}: ({}, {}) is outside the hard-clip area {clip:?}",
                    f["index"],
                    p[0],
                    p[1]
                );
                points += 1;
            }
        }
        assert!(points > 100, "frame {} draws {points} points", f["index"]);
    }
    let total = s["totals"]["time_s"].as_f64().expect("a plot time");
    let frames = s["frames"].as_array().unwrap();
    assert!(
        frames
            .iter()
            .all(|f| f["time_s"].as_f64().is_some_and(|t| t > 0.0))
    );
    // `ovoid preview --device` estimates the same plot, frame by frame.
    let o = ovoid_in(
        &[
            "preview",
            BOW,
            "--device",
            "hp7475a",
            "--animate",
            "-o",
            "bow.apng",
        ],
        dir.path(),
    );
    let said = text(&o.stderr);
    let t = total.round() as u64;
    let clock = if t >= 3600 {
        format!("{}:{:02}:{:02}", t / 3600, t / 60 % 60, t % 60)
    } else {
        format!("{}:{:02}", t / 60, t % 60)
    };
    // The preview's line goes on with the pen changes, when there are any.
    let want = format!(
        "HP 7475A: estimated plot time {clock} in all (pen down {:.0} mm, pen up {:.0} mm",
        s["totals"]["pen_down_mm"].as_f64().unwrap(),
        s["totals"]["pen_up_mm"].as_f64().unwrap()
    );
    assert!(said.contains(&want), "{want:?} not in {said}");
}

#[test]
fn a_save_is_pushed_to_the_page_and_the_new_frames_are_what_render_writes_now() {
    let dir = deck_copy();
    let w = Watch::start(dir.path(), &[BOW]);
    let events = w.events();
    wait_for(&events, "the first build", |s| built(s, 1));
    let before = w.get("/frame/1.svg").2;
    // The included figure changes: a bigger head.
    let human = dir.path().join(HUMAN);
    let original = std::fs::read_to_string(&human).unwrap();
    let head = original
        .lines()
        .position(|l| l.starts_with("ellipsoid head"))
        .unwrap()
        + 1;
    save(
        &human,
        &with_line(&original, head, "ellipsoid head 12 15 12"),
    );
    let s = wait_for(&events, "the second build", |s| built(s, 2));
    assert_eq!(s["errors"].as_array().unwrap().len(), 0);
    let after = w.get("/frame/1.svg").2;
    assert_ne!(after, before, "the frame did not change");
    let files = rendered(dir.path(), BOW, &["--frames", "1-"]);
    assert_eq!(after, std::fs::read_to_string(&files[0]).unwrap());
    // The deck itself changes: one frame fewer (the last `draw` goes).
    let bow = dir.path().join(BOW);
    let deck = std::fs::read_to_string(&bow).unwrap();
    let last = deck.rfind("\ndraw").expect("a draw card");
    save(&bow, &format!("{}\n", &deck[..last]));
    let s = wait_for(&events, "the third build", |s| built(s, 3));
    let n = rendered(dir.path(), BOW, &[]).len();
    assert_eq!(s["frames"].as_array().unwrap().len(), n);
}

#[test]
fn a_deck_with_errors_shows_them_located_while_the_last_good_frames_stay() {
    let dir = deck_copy();
    let w = Watch::start(dir.path(), &[BOW]);
    let events = w.events();
    let good = wait_for(&events, "the first build", |s| built(s, 1));
    let frame1 = w.get("/frame/1.svg").2;
    let human = dir.path().join(HUMAN);
    let original = std::fs::read_to_string(&human).unwrap();
    let head = original
        .lines()
        .position(|l| l.starts_with("ellipsoid head"))
        .unwrap()
        + 1;
    let broken = "ellipsoid head 8.5 11.5 -10";
    save(&human, &with_line(&original, head, broken));
    let s = wait_for(&events, "the errors", |s| {
        s["building"] == false && !s["errors"].as_array().unwrap().is_empty()
    });
    let e = &s["errors"][0];
    // As the command line says it: file:line:col: error: message.
    let cli = check_error(dir.path(), BOW);
    let said = format!(
        "{}:{}:{}: error: {}",
        e["file"].as_str().unwrap(),
        e["line"],
        e["col"],
        e["message"].as_str().unwrap()
    );
    assert_eq!(said, cli);
    assert_eq!(e["line"], head);
    assert_eq!(e["source"], broken);
    // The last good frames stay, and so does their version.
    assert_eq!(s["version"], 1);
    assert_eq!(s["frames"], good["frames"]);
    assert_eq!(w.get("/frame/1.svg").2, frame1);
    // Fixed: the errors go, a new version comes.
    save(&human, &original);
    let s = wait_for(&events, "the fixed build", |s| built(s, 2));
    assert_eq!(s["errors"].as_array().unwrap().len(), 0);
    assert_eq!(w.get("/frame/1.svg").2, frame1);
}

#[test]
fn an_include_that_is_missing_is_followed_until_it_appears() {
    let dir = deck_copy();
    let bow = dir.path().join(BOW);
    let deck = std::fs::read_to_string(&bow).unwrap();
    save(
        &bow,
        &deck.replace("figures/human.deck", "figures/person.deck"),
    );
    let w = Watch::start(dir.path(), &[BOW]);
    let events = w.events();
    let s = wait_for(&events, "the missing include", |s| {
        s["building"] == false && !s["errors"].as_array().unwrap().is_empty()
    });
    assert!(
        s["errors"][0]["message"]
            .as_str()
            .unwrap()
            .contains("person.deck"),
        "{s}"
    );
    assert_eq!(s["version"], 0, "nothing good yet");
    let human = std::fs::read_to_string(dir.path().join(HUMAN)).unwrap();
    save(&dir.path().join("decks/figures/person.deck"), &human);
    let s = wait_for(&events, "the build", |s| built(s, 1));
    assert!(s["errors"].as_array().unwrap().is_empty());
}

#[test]
fn a_long_render_is_cancelled_by_a_newer_save() {
    let dir = deck_copy();
    // 2 700 frames of the 18-ellipsoid figure (under the 50 000 outlines
    // that may be held): seconds of drawing, even on a fast machine.
    let long = dir.path().join("decks/long.deck");
    let deck = |frames: u32| {
        format!(
            "include \"figures/human.deck\"\nrotate -90 y pelvis\nground\nshift 0 0 1000\n\
             view 14 86 1000\nrepeat {frames}\n  rotate 1 y pelvis\n  draw\nend\n"
        )
    };
    std::fs::write(&long, deck(2700)).unwrap();
    let w = Watch::start(dir.path(), &["decks/long.deck"]);
    let events = w.events();
    wait_for(&events, "the long build under way", |s| {
        s["building"] == true
    });
    std::thread::sleep(Duration::from_millis(200));
    // A newer save: three frames.
    save(&long, &deck(3));
    let s = wait_for(&events, "a finished build", |s| s["building"] == false);
    assert_eq!(
        s["frames"].as_array().unwrap().len(),
        3,
        "the long render was not cancelled: it finished first"
    );
    assert_eq!(s["version"], 1);
}

#[test]
fn many_pages_and_reconnects_all_get_the_new_state() {
    let dir = deck_copy();
    let w = Watch::start(dir.path(), &[BOW]);
    let first = w.events();
    wait_for(&first, "the first build", |s| built(s, 1));
    let mut pages: Vec<_> = (0..6).map(|_| w.events()).collect();
    for p in &pages {
        wait_for(p, "the state now, at once", |s| built(s, 1));
    }
    // Half the pages close (their streams dropped), one reconnects.
    drop(pages.split_off(3));
    let kept = pages;
    let again = w.events();
    let human = dir.path().join(HUMAN);
    let original = std::fs::read_to_string(&human).unwrap();
    save(
        &human,
        &original.replace(
            "ellipsoid head           8.5",
            "ellipsoid head           9.5",
        ),
    );
    for p in kept.iter().chain([&first, &again]) {
        wait_for(p, "the new state", |s| built(s, 2));
    }
}

#[test]
fn no_request_reaches_the_file_system() {
    let dir = deck_copy();
    let w = Watch::start(dir.path(), &[BOW]);
    let events = w.events();
    wait_for(&events, "the first build", |s| built(s, 1));
    let deck_text = std::fs::read_to_string(dir.path().join(BOW)).unwrap();
    for target in [
        "/../../etc/passwd",
        "/../../../../../../etc/passwd",
        "/%2e%2e/%2e%2e/etc/passwd",
        "/%2E%2E%2F%2E%2E%2Fetc%2Fpasswd",
        "/..%2f..%2fetc%2fpasswd",
        "/%252e%252e/etc/passwd",
        "/..\\..\\etc\\passwd",
        "/frame/..%2f..%2fdecks%2fbow.deck",
        "/frame/../../decks/bow.deck",
        "/frame/1.svg/../../decks/bow.deck",
        "/frame/1.svg%00.deck",
        "/frame/%31.svg",
        "/decks/bow.deck",
        "/bow.deck",
        "//etc/passwd",
        "/etc/passwd",
        "/page.js/../../decks/bow.deck",
        "/src/watch/page.js",
    ] {
        let (status, body) = w.raw(&format!(
            "GET {target} HTTP/1.1\r\nHost: {}\r\nConnection: close\r\n\r\n",
            w.addr
        ));
        assert!(status.starts_with("HTTP/1.1 404"), "{target}: {status}");
        assert!(!body.contains("root:"), "{target}: {body}");
        assert!(
            !body.contains("include"),
            "{target} served the deck: {body}"
        );
        assert!(body.len() < deck_text.len());
    }
    let (status, _) = w.raw(&format!(
        "POST / HTTP/1.1\r\nHost: {}\r\nContent-Length: 0\r\nConnection: close\r\n\r\n",
        w.addr
    ));
    assert!(status.starts_with("HTTP/1.1 405"), "{status}");
    // A page of another site that renames itself to 127.0.0.1 gets nothing.
    let (status, _) =
        w.raw("GET /state HTTP/1.1\r\nHost: evil.example:80\r\nConnection: close\r\n\r\n");
    assert!(status.starts_with("HTTP/1.1 403"), "{status}");
}

#[test]
fn ctrl_c_stops_it_cleanly_with_pages_open() {
    let dir = deck_copy();
    let mut w = Watch::start(dir.path(), &[BOW]);
    let events = w.events();
    wait_for(&events, "the first build", |s| built(s, 1));
    let status = w.interrupt();
    assert!(status.success(), "{status:?}; stderr: {}", w.stderr());
    assert!(
        w.stderr().contains("stopped watching decks/bow.deck"),
        "{}",
        w.stderr()
    );
    // The page's stream ended with it.
    loop {
        match events.recv_timeout(crate::util::watch::PATIENCE) {
            Ok(_) => {}
            Err(std::sync::mpsc::RecvTimeoutError::Disconnected) => break,
            Err(e) => panic!("the event stream is still open: {e}"),
        }
    }
}

#[test]
fn layers_and_tiles_are_refused_as_usage() {
    let dir = deck_copy();
    let o = ovoid_in(&["watch", BOW, "--tile", "2x2"], dir.path());
    assert_eq!(o.status.code(), Some(2), "{}", text(&o.stderr));
    assert!(text(&o.stderr).contains("drop --layers and --tile"));
}
