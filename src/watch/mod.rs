//! `ovoid watch`: a page in the browser that shows a deck's frames and
//! follows the deck as it is saved.
//!
//! Four parts, each on its own threads:
//!
//! * [`files`]: the deck's files (the deck and every `include`d file, as the
//!   parser read them) are watched; a change is told to the main loop,
//!   which waits for the saving to settle (a quiet spell of
//!   [`QUIET`], at most [`SETTLE`] in all) and then asks for a build.
//! * [`build`]: a build draws every frame as `render` does. Each request
//!   has a number; a build whose number is no longer the latest stops at
//!   the next frame (a newer save cancels a long render).
//! * [`Shared`]: the last good frames and the state the page shows (the
//!   numbers, and the errors of a deck that failed, while the frames of the
//!   last good build stay).
//! * [`server`]: the HTTP server: the page, the state, the frames, and a
//!   stream of Server-Sent Events that pushes each new state to every page.
//!
//! Ctrl-C (or SIGTERM, SIGHUP) stops it: the server closes, the event
//! streams end and the command exits with success.

pub mod build;
pub mod files;
pub mod server;

use std::net::{IpAddr, SocketAddr};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::mpsc::{self, RecvTimeoutError};
use std::sync::{Arc, Condvar, Mutex, MutexGuard, PoisonError};
use std::time::{Duration, Instant};

use anyhow::{Context as _, Result};
use serde_json::json;

use build::{Built, Frame, Outcome, Problem, Setup};

/// A save is taken as finished once its files have been quiet this long.
pub const QUIET: Duration = Duration::from_millis(20);
/// … or once this long has passed since the first change, however busy.
pub const SETTLE: Duration = Duration::from_millis(80);

/// What `ovoid watch` was asked to do.
#[derive(Debug, Clone)]
pub struct Options {
    /// The deck and how to draw it.
    pub setup: Setup,
    /// The address to listen on.
    pub host: IpAddr,
    /// The port (0: one the system chooses).
    pub port: u16,
    /// Open the page in the browser.
    pub open: bool,
}

/// What every page is shown: the state as JSON, and the last good frames.
#[derive(Debug, Default)]
pub struct Current {
    /// Bumped with every new state.
    pub seq: u64,
    /// The state as the page gets it (JSON).
    pub json: Arc<String>,
    /// The frames of the last good build.
    pub frames: Arc<Vec<Frame>>,
    /// The server is stopping.
    pub closing: bool,
}

/// [`Current`], shared by the builder and the server's threads.
#[derive(Debug, Default)]
pub struct Shared {
    current: Mutex<Current>,
    changed: Condvar,
}

impl Shared {
    /// The current state, locked.
    pub fn lock(&self) -> MutexGuard<'_, Current> {
        self.current.lock().unwrap_or_else(PoisonError::into_inner)
    }

    /// Wait until the state is newer than `seen`, the server closes, or
    /// `timeout` passes; the state then.
    pub fn wait_newer(&self, seen: u64, timeout: Duration) -> MutexGuard<'_, Current> {
        let guard = self.lock();
        self.changed
            .wait_timeout_while(guard, timeout, |c| c.seq == seen && !c.closing)
            .unwrap_or_else(PoisonError::into_inner)
            .0
    }

    /// Change the state and tell every waiting page.
    fn update(&self, f: impl FnOnce(&mut Current)) {
        let mut c = self.lock();
        f(&mut c);
        c.seq += 1;
        drop(c);
        self.changed.notify_all();
    }
}

/// What the page is told of the deck apart from the frames: the parts of
/// the state that every build shares.
#[derive(Debug)]
struct Page {
    deck: String,
    paper: serde_json::Value,
    clip: Option<[f64; 4]>,
    device: Option<String>,
}

/// The last good build, as the state tells it (the frames themselves are
/// shared with [`Current`], not copied).
#[derive(Debug)]
struct Good {
    frames: Arc<Vec<Frame>>,
    warnings: Vec<String>,
    elapsed_ms: f64,
}

/// The state's JSON.
struct StateJson<'a> {
    page: &'a Page,
    version: u64,
    building: bool,
    good: Option<&'a Good>,
    errors: &'a [Problem],
    files: &'a [String],
}

impl StateJson<'_> {
    fn to_json(&self) -> String {
        let frames: Vec<_> = self
            .good
            .map(|b| b.frames.iter().map(|f| &f.info).collect())
            .unwrap_or_default();
        let sum = |f: fn(&build::FrameInfo) -> f64| frames.iter().map(|i| f(i)).sum::<f64>();
        let time: Option<f64> = frames.iter().map(|i| i.time_s).sum();
        json!({
            "version": self.version,
            "deck": self.page.deck,
            "building": self.building,
            "paper": self.page.paper,
            "clip": self.page.clip,
            "device": self.page.device,
            "frames": frames,
            "totals": {
                "frames": frames.len(),
                "lines": frames.iter().map(|i| i.lines).sum::<usize>(),
                "pen_down_mm": sum(|i| i.pen_down_mm),
                "pen_up_mm": sum(|i| i.pen_up_mm),
                "time_s": time,
            },
            "warnings": self.good.map(|b| b.warnings.clone()).unwrap_or_default(),
            "elapsed_ms": self.good.map(|b| b.elapsed_ms),
            "errors": self.errors,
            "files": self.files,
        })
        .to_string()
    }
}

/// The builder's own state between builds.
struct Builder {
    page: Page,
    version: u64,
    good: Option<Good>,
    errors: Vec<Problem>,
    files: Vec<String>,
}

impl Builder {
    fn json(&self, building: bool) -> String {
        StateJson {
            page: &self.page,
            version: self.version,
            building,
            good: self.good.as_ref(),
            errors: &self.errors,
            files: &self.files,
        }
        .to_json()
    }
}

/// Run `ovoid watch` until an interrupt.
pub fn run(opts: Options) -> Result<()> {
    let setup = Arc::new(opts.setup);
    let server = tiny_http::Server::http(SocketAddr::new(opts.host, opts.port))
        .map_err(|e| {
            anyhow::anyhow!(
                "cannot listen on {}: {e}",
                SocketAddr::new(opts.host, opts.port)
            )
        })
        .context("choose another --port, or leave it out to have one chosen")?;
    let addr = server
        .server_addr()
        .to_ip()
        .context("the server has no IP address")?;
    let url = format!("http://{addr}/");
    if !opts.host.is_loopback() {
        log::warn!(
            "listening on {}: anyone who can reach that address can see this deck's frames \
             (leave out --host to listen on 127.0.0.1, this machine only)",
            opts.host
        );
    }
    {
        use std::io::Write as _;
        let mut out = std::io::stdout();
        writeln!(out, "watching {}: {url}", setup.deck.display())?;
        out.flush()?;
    }
    log::info!("the page updates as the deck is saved; Ctrl-C stops");

    let stop = Arc::new(AtomicBool::new(false));
    crate::cmd::signals::stop_on_interrupt(&stop)?;
    let shared = Arc::new(Shared::default());
    let page = Page {
        deck: setup.deck.display().to_string(),
        paper: json!({
            "name": setup.opts.paper.name,
            "width": setup.opts.paper.width,
            "height": setup.opts.paper.height,
        }),
        clip: build::clip_area(&setup),
        device: setup.device.as_ref().map(|(p, _)| p.model.clone()),
    };
    let mut builder = Builder {
        page,
        version: 0,
        good: None,
        errors: Vec::new(),
        files: vec![setup.deck.display().to_string()],
    };
    shared.update(|c| c.json = Arc::new(builder.json(true)));

    let (changes, changed) = mpsc::channel();
    let watcher = Arc::new(Mutex::new(
        files::Watcher::new(changes).context("cannot watch the deck's files")?,
    ));
    lock(&watcher).follow(std::slice::from_ref(&setup.deck));

    let generation = Arc::new(AtomicU64::new(1));
    let (requests, requested) = mpsc::channel::<u64>();
    let builder_thread = {
        let (setup, shared, generation, stop, watcher) = (
            Arc::clone(&setup),
            Arc::clone(&shared),
            Arc::clone(&generation),
            Arc::clone(&stop),
            Arc::clone(&watcher),
        );
        std::thread::Builder::new()
            .name("build".into())
            .spawn(move || {
                while let Ok(mut ticket) = requested.recv() {
                    while let Ok(g) = requested.try_recv() {
                        ticket = g;
                    }
                    let cancelled = || {
                        generation.load(Ordering::SeqCst) != ticket || stop.load(Ordering::SeqCst)
                    };
                    if cancelled() {
                        continue;
                    }
                    let json = builder.json(true);
                    shared.update(|c| c.json = Arc::new(json));
                    let b = build::build(&setup, &cancelled);
                    // Followed before the state is shown: a save after the
                    // page has the state is seen.
                    lock(&watcher).follow(&b.files);
                    builder.files = b.files.iter().map(|f| f.display().to_string()).collect();
                    let frames = match b.outcome {
                        Outcome::Cancelled => {
                            log::debug!("build {ticket} cancelled by a newer save");
                            continue;
                        }
                        Outcome::Built(built) => {
                            log::info!(
                                "{} frame(s) drawn in {:.0} ms",
                                built.frames.len(),
                                built.elapsed_ms
                            );
                            builder.version += 1;
                            builder.errors.clear();
                            let Built {
                                frames,
                                warnings,
                                elapsed_ms,
                            } = built;
                            let frames = Arc::new(frames);
                            builder.good = Some(Good {
                                frames: Arc::clone(&frames),
                                warnings,
                                elapsed_ms,
                            });
                            Some(frames)
                        }
                        Outcome::Failed(problems) => {
                            for p in &problems {
                                log::error!("{}", problem_text(p));
                            }
                            builder.errors = problems;
                            None
                        }
                    };
                    let json = Arc::new(builder.json(false));
                    shared.update(|c| {
                        c.json = json;
                        if let Some(frames) = frames {
                            c.frames = frames;
                        }
                    });
                }
            })
            .context("cannot start the build thread")?
    };
    let _ = requests.send(1);

    let server = Arc::new(server);
    let workers = server::start(
        &server,
        &shared,
        &stop,
        opts.host.is_loopback(),
        addr.port(),
    )?;
    if opts.open {
        open_browser(&url);
    }

    while !stop.load(Ordering::SeqCst) {
        match changed.recv_timeout(Duration::from_millis(100)) {
            Ok(()) => {
                // Let the save settle: editors write a file in several steps.
                let first = Instant::now();
                while first.elapsed() < SETTLE {
                    match changed.recv_timeout(QUIET) {
                        Ok(()) => {}
                        Err(_) => break,
                    }
                }
                let ticket = generation.fetch_add(1, Ordering::SeqCst) + 1;
                log::debug!("a file changed: build {ticket}");
                let _ = requests.send(ticket);
            }
            Err(RecvTimeoutError::Timeout) => {}
            Err(RecvTimeoutError::Disconnected) => break,
        }
    }
    shared.update(|c| c.closing = true);
    drop(requests);
    for w in workers {
        let _ = w.join();
    }
    let _ = builder_thread.join();
    eprintln!("stopped watching {}", setup.deck.display());
    Ok(())
}

/// The watcher, locked.
fn lock(w: &Mutex<files::Watcher>) -> MutexGuard<'_, files::Watcher> {
    w.lock().unwrap_or_else(PoisonError::into_inner)
}

/// A problem as the terminal says it: `file:line:col: message`.
fn problem_text(p: &Problem) -> String {
    match (&p.file, p.line) {
        (Some(f), 0) => format!("{f}: {}", p.message),
        (Some(f), l) => format!("{f}:{l}:{}: {}", p.col, p.message),
        (None, _) => p.message.clone(),
    }
}

/// Open `url` in the desktop's browser (said as a warning when it cannot be).
fn open_browser(url: &str) {
    let mut cmd = if cfg!(target_os = "macos") {
        std::process::Command::new("open")
    } else if cfg!(windows) {
        let mut c = std::process::Command::new("cmd");
        c.args(["/C", "start", ""]);
        c
    } else {
        std::process::Command::new("xdg-open")
    };
    cmd.arg(url)
        .stdin(std::process::Stdio::null())
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null());
    match cmd.spawn() {
        Ok(mut child) => {
            std::thread::spawn(move || child.wait());
        }
        Err(e) => log::warn!("cannot open a browser ({e}); open {url} yourself"),
    }
}
