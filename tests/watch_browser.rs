//! `ovoid watch` in a real browser: headless Chromium driven through
//! ChromeDriver's WebDriver API (plain HTTP), on the page the real binary
//! serves.
//!
//! * Needs `chromium` and `chromedriver` (Debian: `apt-get install chromium
//!   chromium-driver`; other paths with `OVOID_CHROMIUM` and
//!   `OVOID_CHROMEDRIVER`). Without them the test says "skipped", unless
//!   `OVOID_REQUIRE_CHROMIUM=1` (CI sets it), when it fails instead.
//! * The screenshot of frame 1 at actual size is compared with `ovoid
//!   preview`'s picture of frame 1 with the reference-image tests' tolerance
//!   (`tests/preview.rs`); on failure the three-panel difference goes to
//!   `target/preview-diff/watch-frame1.png`.

use std::net::TcpListener;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use base64::Engine as _;
use serde_json::{Value, json};

use crate::preview::{FRACTION, decode, diff_dir, diff_panel, differing, encode};
use crate::util::watch::{PATIENCE, Watch, deck_copy, save};
use crate::util::{ovoid_in, text};

const BOW: &str = "decks/bow.deck";
const HUMAN: &str = "decks/figures/human.deck";
/// How the key of a WebDriver element reference starts.
const ELEMENT_KEY: &str = "element-6066-11e4-";

/// The programs, or `None` (and why) when one is missing.
fn programs() -> Result<(PathBuf, PathBuf), String> {
    let find = |var: &str, names: &[&str]| -> Option<PathBuf> {
        if let Some(p) = std::env::var_os(var) {
            return Some(PathBuf::from(p));
        }
        let path = std::env::var_os("PATH")?;
        std::env::split_paths(&path)
            .flat_map(|d| names.iter().map(move |n| d.join(n)))
            .find(|p| p.is_file())
    };
    let chromium = find(
        "OVOID_CHROMIUM",
        &["chromium", "chromium-browser", "google-chrome"],
    )
    .ok_or("no chromium on PATH")?;
    let driver = find("OVOID_CHROMEDRIVER", &["chromedriver"]).ok_or("no chromedriver on PATH")?;
    Ok((chromium, driver))
}

/// A WebDriver session in headless Chromium.
struct Browser {
    driver: Child,
    base: String,
    session: String,
    agent: ureq::Agent,
    _profile: tempfile::TempDir,
}

impl Browser {
    fn start(chromium: &Path, chromedriver: &Path) -> Browser {
        let port = TcpListener::bind("127.0.0.1:0")
            .and_then(|l| l.local_addr())
            .expect("a free port")
            .port();
        let driver = Command::new(chromedriver)
            .arg(format!("--port={port}"))
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("chromedriver runs");
        let agent: ureq::Agent = ureq::Agent::config_builder()
            .http_status_as_error(false)
            .timeout_global(Some(PATIENCE))
            .build()
            .into();
        let base = format!("http://127.0.0.1:{port}");
        let profile = tempfile::tempdir().unwrap();
        let mut b = Browser {
            driver,
            base,
            session: String::new(),
            agent,
            _profile: profile,
        };
        let t0 = Instant::now();
        while !b.call("GET", "/status", None)["ready"]
            .as_bool()
            .unwrap_or(false)
        {
            assert!(t0.elapsed() < PATIENCE, "chromedriver did not start");
            std::thread::sleep(Duration::from_millis(100));
        }
        let args = [
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--disable-dev-shm-usage",
            "--hide-scrollbars",
            "--force-device-scale-factor=1",
            "--window-size=1100,1500",
            &format!("--user-data-dir={}", b._profile.path().display()),
        ];
        let caps = json!({"capabilities": {"alwaysMatch": {
            "browserName": "chrome",
            "goog:chromeOptions": {"binary": chromium, "args": args},
            "goog:loggingPrefs": {"browser": "ALL"},
        }}});
        let v = b.call("POST", "/session", Some(caps));
        b.session = v["sessionId"]
            .as_str()
            .unwrap_or_else(|| panic!("no session: {v}"))
            .to_string();
        b
    }

    /// A WebDriver command: its `value`.
    fn call(&self, method: &str, path: &str, body: Option<Value>) -> Value {
        let url = format!("{}{path}", self.base);
        let r = match (method, body) {
            ("GET", _) => self.agent.get(&url).call(),
            ("DELETE", _) => self.agent.delete(&url).call(),
            (_, body) => self
                .agent
                .post(&url)
                .header("Content-Type", "application/json")
                .send(body.unwrap_or(json!({})).to_string()),
        };
        let Ok(mut r) = r else {
            return Value::Null;
        };
        let body = r.body_mut().read_to_string().unwrap_or_default();
        let v: Value = serde_json::from_str(&body).unwrap_or(Value::Null);
        v["value"].clone()
    }

    fn session(&self, method: &str, path: &str, body: Option<Value>) -> Value {
        let p = format!("/session/{}{path}", self.session);
        let v = self.call(method, &p, body);
        if let Some(e) = v.get("error") {
            panic!("WebDriver {path}: {e}: {}", v["message"]);
        }
        v
    }

    fn go(&self, url: &str) {
        self.session("POST", "/url", Some(json!({ "url": url })));
    }

    /// Run `script` (a function body) in the page.
    fn js(&self, script: &str) -> Value {
        self.session(
            "POST",
            "/execute/sync",
            Some(json!({"script": script, "args": []})),
        )
    }

    /// Wait until `script` returns true.
    fn until(&self, what: &str, script: &str) {
        let t0 = Instant::now();
        while self.js(script) != Value::Bool(true) {
            assert!(t0.elapsed() < PATIENCE, "the page never showed {what}");
            std::thread::sleep(Duration::from_millis(50));
        }
    }

    /// A PNG of the element `css` selects, as the screen shows it.
    fn shot(&self, css: &str) -> Vec<u8> {
        let e = self.session(
            "POST",
            "/element",
            Some(json!({"using": "css selector", "value": css})),
        );
        // The reference's key is the spec's, or (some versions) another
        // constant starting the same way.
        let id = e
            .as_object()
            .and_then(|o| o.iter().find(|(k, _)| k.starts_with(ELEMENT_KEY)))
            .and_then(|(_, v)| v.as_str())
            .unwrap_or_else(|| panic!("no element {css}: {e}"))
            .to_string();
        let b64 = self.session("GET", &format!("/element/{id}/screenshot"), None);
        base64::engine::general_purpose::STANDARD
            .decode(b64.as_str().unwrap())
            .unwrap()
    }

    /// A PNG of the window.
    fn window_shot(&self) -> Vec<u8> {
        let b64 = self.session("GET", "/screenshot", None);
        base64::engine::general_purpose::STANDARD
            .decode(b64.as_str().unwrap())
            .unwrap()
    }

    /// The console's messages of level SEVERE (errors) since the last call.
    fn console_errors(&self) -> Vec<String> {
        let v = self.session("POST", "/se/log", Some(json!({"type": "browser"})));
        v.as_array()
            .map(|a| {
                a.iter()
                    .filter(|e| e["level"] == "SEVERE")
                    .map(|e| e["message"].to_string())
                    .collect()
            })
            .unwrap_or_default()
    }
}

impl Drop for Browser {
    fn drop(&mut self) {
        if !self.session.is_empty() {
            let _ = self.call("DELETE", &format!("/session/{}", self.session), None);
        }
        let _ = self.driver.kill();
        let _ = self.driver.wait();
    }
}

/// Frame 1 as `ovoid preview` draws it (at 96 dpi, one pixel per CSS
/// pixel): the first image of the animation, whose frames share the page's
/// fit as the page's frames do.
fn preview_frame1(dir: &Path) -> Vec<u8> {
    let o = ovoid_in(&["-q", "preview", BOW, "--animate", "-o", "bow.apng"], dir);
    assert!(o.status.success(), "{}", text(&o.stderr));
    std::fs::read(dir.join("bow.apng")).unwrap()
}

/// The screenshot and the preview agree within the reference-image
/// tolerance (the screenshot may be a pixel larger or smaller: the common
/// part is compared).
fn assert_matches(shot: &[u8], preview: &[u8]) {
    let (mut got, mut want) = (decode(shot), decode(preview));
    assert!(
        got.width.abs_diff(want.width) <= 1 && got.height.abs_diff(want.height) <= 1,
        "the screenshot is {}x{}, the preview {}x{}",
        got.width,
        got.height,
        want.width,
        want.height
    );
    let (w, h) = (got.width.min(want.width), got.height.min(want.height));
    for img in [&mut got, &mut want] {
        let rows: Vec<u8> = (0..h as usize)
            .flat_map(|y| {
                let start = y * img.width as usize * 3;
                img.rgb[start..start + w as usize * 3].to_vec()
            })
            .collect();
        img.rgb = rows;
        img.width = w;
        img.height = h;
    }
    let differs = differing(&want, &got);
    let count = differs.iter().filter(|&&d| d).count();
    let allowed = (FRACTION * differs.len() as f64) as usize;
    if count > allowed {
        let dir = diff_dir();
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("watch-frame1.png");
        std::fs::write(&path, encode(w * 3, h, &diff_panel(&want, &got, &differs))).unwrap();
        panic!(
            "{count} pixels of the page's frame 1 differ from the preview (at most {allowed} may); \
             see {} (preview | differences | page)",
            path.display()
        );
    }
    let dark = got.rgb.chunks_exact(3).filter(|p| p[0] < 128).count();
    assert!(dark > 100, "only {dark} dark pixels: the frame is blank");
}

#[test]
fn the_page_in_chromium_plays_follows_saves_shows_errors_and_draws_frame_1_as_the_preview() {
    let (chromium, chromedriver) = match programs() {
        Ok(p) => p,
        Err(why) if std::env::var_os("OVOID_REQUIRE_CHROMIUM").is_some_and(|v| v == "1") => {
            panic!("OVOID_REQUIRE_CHROMIUM=1 but {why} (apt-get install chromium chromium-driver)")
        }
        Err(why) => {
            eprintln!("skipped: {why} (apt-get install chromium chromium-driver)");
            return;
        }
    };
    let dir = deck_copy();
    let w = Watch::start(dir.path(), &[BOW]);
    let b = Browser::start(&chromium, &chromedriver);
    b.go(&format!("{}/?actual=1", w.base));
    b.until(
        "frame 1",
        "return document.body.dataset.version === '1' && \
         document.getElementById('stage').dataset.frame === '1' && \
         document.querySelector('#stage svg') !== null;",
    );
    // The deck's frame count, as `ovoid check` says it.
    let check = text(&ovoid_in(&["check", BOW], dir.path()).stdout);
    let count = b.js("return document.getElementById('frame-count').textContent;");
    assert!(
        check.contains(&format!("frames: {}", count.as_str().unwrap())),
        "the page says {count}; check says {check}"
    );
    assert_matches(&b.shot("#stage svg"), &preview_frame1(dir.path()));

    // Play: the frames go by (at 30 a second); pause stops them.
    b.js("document.getElementById('fps').value = '30'; \
          document.getElementById('play').click(); return true;");
    b.until(
        "the frames playing",
        "return Number(document.getElementById('stage').dataset.frame) > 3;",
    );
    b.js("document.getElementById('play').click(); return true;");
    let paused = b.js("return document.getElementById('frame-number').textContent;");
    std::thread::sleep(Duration::from_millis(300));
    assert_eq!(
        b.js("return document.getElementById('frame-number').textContent;"),
        paused,
        "still playing after pause"
    );
    // To frame 5 with the scrubber, then a save: the page redraws, on frame 5.
    b.js(
        "const s = document.getElementById('scrub'); s.value = '4'; \
          s.dispatchEvent(new Event('input')); return true;",
    );
    b.until(
        "frame 5",
        "return document.getElementById('stage').dataset.frame === '5';",
    );
    let before = b.js("return document.querySelector('#stage svg').outerHTML;");
    let human = dir.path().join(HUMAN);
    let original = std::fs::read_to_string(&human).unwrap();
    let head = original
        .lines()
        .position(|l| l.starts_with("ellipsoid head"))
        .unwrap();
    let mut lines: Vec<&str> = original.lines().collect();
    lines[head] = "ellipsoid head 12 15 12";
    save(&human, &(lines.join("\n") + "\n"));
    b.until(
        "the saved deck",
        "return document.body.dataset.version === '2' && \
         document.getElementById('stage').dataset.version === '2';",
    );
    assert_eq!(
        b.js(
            "return document.getElementById('stage').dataset.frame + ' ' + \
              document.getElementById('frame-number').textContent;"
        ),
        "5 5",
        "the page left its frame"
    );
    let after = b.js("return document.querySelector('#stage svg').outerHTML;");
    assert_ne!(before, after, "the frame was not redrawn");
    // The pen-up travel and the line order: a dashed move to each line's
    // start and a number at each, as /frame/5.json has them.
    let travel: Value = serde_json::from_str(&w.get("/frame/5.json").2).unwrap();
    b.js("document.getElementById('actual').click(); \
          document.getElementById('travel').click(); return true;");
    b.until(
        "the travel",
        "return document.querySelector('#stage.fit svg g.travel') !== null;",
    );
    let drawn = b.js(
        "return [document.querySelectorAll('#stage g.travel line').length, \
                 document.querySelectorAll('#stage g.order text').length];",
    );
    assert_eq!(drawn[0], travel["moves"].as_array().unwrap().len());
    assert_eq!(drawn[1], travel["starts"].as_array().unwrap().len());
    // The picture of the page (the README's: target/watch-page.png).
    let _ = std::fs::write(diff_dir().with_file_name("watch-page.png"), b.window_shot());
    // The contact sheet: every frame, each picture loaded.
    b.js("document.getElementById('sheet-view').click(); return true;");
    b.until(
        "the contact sheet",
        "const imgs = [...document.querySelectorAll('#sheet img')]; \
         imgs.forEach((i) => { i.loading = 'eager'; }); \
         return imgs.length > 0 && imgs.every((i) => i.complete && i.naturalWidth > 0);",
    );
    assert_eq!(
        b.js("return String(document.querySelectorAll('#sheet figure').length);"),
        count
    );
    b.js("document.getElementById('sheet-view').click(); return true;");

    // A broken deck: the error, located, with its line and the word marked.
    lines[head] = "ellipsoid head 8.5 11.5 -10";
    save(&human, &(lines.join("\n") + "\n"));
    b.until(
        "the error",
        "return !document.getElementById('errors').hidden;",
    );
    let o = ovoid_in(&["check", BOW], dir.path());
    let cli = text(&o.stderr);
    let place = cli.split(": error:").next().unwrap().to_string();
    let shown = b.js("const p = document.querySelector('#problems .problem'); \
         return [p.querySelector('.where').textContent, p.querySelector('.message').textContent, \
                 p.querySelector('.source').textContent, p.querySelector('mark').textContent];");
    assert_eq!(shown[0], place.as_str(), "{cli}");
    let message = cli
        .lines()
        .next()
        .unwrap()
        .split(": error: ")
        .nth(1)
        .unwrap();
    assert_eq!(shown[1], format!(": {message}").as_str());
    assert!(
        shown[2]
            .as_str()
            .unwrap()
            .ends_with("ellipsoid head 8.5 11.5 -10"),
        "{shown}"
    );
    let col: usize = place.rsplit(':').next().unwrap().parse().unwrap();
    let word: String = "ellipsoid head 8.5 11.5 -10"
        .chars()
        .skip(col - 1)
        .take_while(|c| !c.is_whitespace())
        .collect();
    assert_eq!(shown[3], word.as_str());
    // The last good frames stay.
    assert_eq!(
        b.js("return document.getElementById('stage').dataset.version;"),
        "2"
    );
    // Fixed: the error goes.
    save(&human, &original);
    b.until(
        "the fixed deck",
        "return document.body.dataset.version === '3' && \
         document.getElementById('errors').hidden;",
    );
    let errors = b.console_errors();
    assert!(errors.is_empty(), "console errors: {errors:?}");
}
