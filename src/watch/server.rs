//! The HTTP side of `ovoid watch`: a fixed set of routes, none of which
//! reaches the file system.
//!
//! | path | what |
//! |---|---|
//! | `/` | the page (built into the binary) |
//! | `/page.js`, `/page.css` | its script and style (built in) |
//! | `/state` | the state as JSON: the frames' numbers, the errors |
//! | `/events` | Server-Sent Events: each new state as an `event: state` |
//! | `/frame/N.svg` | frame N of the last good build, the SVG `render` writes |
//! | `/frame/N.json` | its pen-up moves and line starts |
//!
//! Any other path — `/../../etc/passwd`, its percent-encoded forms, a
//! frame that is not there — is a 404; a method other than GET or HEAD is
//! a 405. On the loopback address a request must name the server itself in
//! its `Host` (a page elsewhere that renames itself to 127.0.0.1 cannot
//! read the frames).

use std::io::Write as _;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::thread::JoinHandle;
use std::time::Duration;

use anyhow::{Context as _, Result};
use tiny_http::{Header, Method, Request, Response, Server, StatusCode};

use super::Shared;

/// The page, its script and its style.
const PAGE_HTML: &str = include_str!("page.html");
const PAGE_JS: &str = include_str!("page.js");
const PAGE_CSS: &str = include_str!("page.css");

/// Threads answering requests (an event stream gets a thread of its own).
const WORKERS: usize = 4;
/// At most this many event streams at once (each page has one).
pub const MAX_STREAMS: usize = 64;
/// An event stream with nothing new says so this often (a comment line),
/// which also finds the pages that went away.
const KEEP_ALIVE: Duration = Duration::from_secs(10);

/// What a route answers.
enum Reply {
    /// A body of this type.
    Body(&'static str, Vec<u8>),
    /// The event stream.
    Events,
    /// An error status with a short text.
    Status(u16, &'static str),
}

/// The reply for `method` and `url` (the request's target as sent: its
/// query, if any, is ignored).
fn route(method: &Method, url: &str, shared: &Shared) -> Reply {
    if !matches!(method, Method::Get | Method::Head) {
        return Reply::Status(405, "only GET and HEAD are served");
    }
    let path = url.split(['?', '#']).next().unwrap_or("");
    match path {
        "/" | "/index.html" => Reply::Body("text/html; charset=utf-8", PAGE_HTML.into()),
        "/page.js" => Reply::Body("text/javascript; charset=utf-8", PAGE_JS.into()),
        "/page.css" => Reply::Body("text/css; charset=utf-8", PAGE_CSS.into()),
        "/state" => Reply::Body("application/json", shared.lock().json.as_bytes().to_vec()),
        "/events" if *method == Method::Head => Reply::Body("text/event-stream", Vec::new()),
        "/events" => Reply::Events,
        _ => frame(path, shared).unwrap_or(Reply::Status(404, "not found")),
    }
}

/// `/frame/N.svg` or `/frame/N.json`: frame N (its number in the deck),
/// digits only.
fn frame(path: &str, shared: &Shared) -> Option<Reply> {
    let rest = path.strip_prefix("/frame/")?;
    let (n, ext) = rest.split_once('.')?;
    if n.is_empty() || n.len() > 12 || !n.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    let n: usize = n.parse().ok()?;
    let frames = Arc::clone(&shared.lock().frames);
    let f = frames.iter().find(|f| f.info.index == n)?;
    match ext {
        "svg" => Some(Reply::Body("image/svg+xml", f.svg.as_bytes().to_vec())),
        "json" => Some(Reply::Body(
            "application/json",
            f.travel.as_bytes().to_vec(),
        )),
        _ => None,
    }
}

/// A header of ours (every name and value here is a constant in plain
/// ASCII, which is all a header needs).
fn header(name: &str, value: &str) -> Header {
    Header::from_bytes(name.as_bytes(), value.as_bytes()).expect("an ASCII header")
}

/// The headers every answer has: no caching, no sniffing, nothing loaded
/// from elsewhere.
fn common_headers() -> Vec<Header> {
    vec![
        header("Cache-Control", "no-store"),
        header("X-Content-Type-Options", "nosniff"),
        header(
            "Content-Security-Policy",
            "default-src 'self'; img-src 'self' data:; frame-ancestors 'none'",
        ),
        header("Referrer-Policy", "no-referrer"),
    ]
}

/// Whether the request's `Host` names this server on the loopback address.
fn host_is_ours(req: &Request, port: u16) -> bool {
    let Some(host) = req
        .headers()
        .iter()
        .find(|h| h.field.equiv("Host"))
        .map(|h| h.value.as_str().to_ascii_lowercase())
    else {
        return false;
    };
    ["127.0.0.1", "localhost", "[::1]"]
        .iter()
        .any(|name| host == format!("{name}:{port}"))
}

/// Answer one request.
fn answer(
    req: Request,
    shared: &Arc<Shared>,
    streams: &Arc<AtomicUsize>,
    loopback: bool,
    port: u16,
) {
    let reply = if loopback && !host_is_ours(&req, port) {
        Reply::Status(403, "this server answers only to its own address")
    } else {
        route(req.method(), req.url(), shared)
    };
    log::debug!("{} {}", req.method(), req.url());
    let (status, kind, body) = match reply {
        Reply::Body(kind, body) => (200, kind, body),
        Reply::Status(code, text) => (
            code,
            "text/plain; charset=utf-8",
            format!("{text}\n").into_bytes(),
        ),
        Reply::Events => {
            if streams.fetch_add(1, Ordering::SeqCst) >= MAX_STREAMS {
                streams.fetch_sub(1, Ordering::SeqCst);
                (
                    503,
                    "text/plain; charset=utf-8",
                    b"too many pages open\n".to_vec(),
                )
            } else {
                let (shared, streams) = (Arc::clone(shared), Arc::clone(streams));
                let spawned = std::thread::Builder::new()
                    .name("events".into())
                    .spawn(move || {
                        events(req, &shared);
                        streams.fetch_sub(1, Ordering::SeqCst);
                    });
                if let Err(e) = spawned {
                    log::warn!("cannot start an event stream: {e}");
                }
                return;
            }
        }
    };
    let mut response = Response::from_data(body).with_status_code(StatusCode(status));
    response.add_header(header("Content-Type", kind));
    for h in common_headers() {
        response.add_header(h);
    }
    if let Err(e) = req.respond(response) {
        log::debug!("a page went away before its answer: {e}");
    }
}

/// An event stream: the state now, then each new state, until the page goes
/// away or the server stops.
fn events(req: Request, shared: &Shared) {
    let mut w = req.into_writer();
    let head = "HTTP/1.1 200 OK\r\nContent-Type: text/event-stream\r\nCache-Control: no-store\r\n\
                X-Content-Type-Options: nosniff\r\nConnection: close\r\n\r\nretry: 500\n\n";
    if w.write_all(head.as_bytes())
        .and_then(|()| w.flush())
        .is_err()
    {
        return;
    }
    let mut seen = 0;
    loop {
        let (seq, json, closing) = {
            let c = shared.wait_newer(seen, KEEP_ALIVE);
            (c.seq, Arc::clone(&c.json), c.closing)
        };
        if closing {
            return;
        }
        let sent = if seq == seen {
            w.write_all(b": still here\n\n")
        } else {
            seen = seq;
            write!(w, "event: state\ndata: {json}\n\n")
        };
        if sent.and_then(|()| w.flush()).is_err() {
            return;
        }
    }
}

/// Start the threads that answer `server`'s requests until `stop`.
pub fn start(
    server: &Arc<Server>,
    shared: &Arc<Shared>,
    stop: &Arc<AtomicBool>,
    loopback: bool,
    port: u16,
) -> Result<Vec<JoinHandle<()>>> {
    let streams = Arc::new(AtomicUsize::new(0));
    (0..WORKERS)
        .map(|i| {
            let (server, shared, stop, streams) = (
                Arc::clone(server),
                Arc::clone(shared),
                Arc::clone(stop),
                Arc::clone(&streams),
            );
            std::thread::Builder::new()
                .name(format!("http-{i}"))
                .spawn(move || {
                    while !stop.load(Ordering::SeqCst) {
                        match server.recv_timeout(Duration::from_millis(100)) {
                            Ok(Some(req)) => answer(req, &shared, &streams, loopback, port),
                            Ok(None) => {}
                            Err(e) => log::debug!("a connection failed: {e}"),
                        }
                    }
                })
                .context("cannot start the server's threads")
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn status(url: &str) -> u16 {
        match route(&Method::Get, url, &Shared::default()) {
            Reply::Body(..) | Reply::Events => 200,
            Reply::Status(code, _) => code,
        }
    }

    #[test]
    fn only_the_routes_answer() {
        assert_eq!(status("/"), 200);
        assert_eq!(status("/?frame=3"), 200);
        assert_eq!(status("/page.js"), 200);
        for bad in [
            "/../../etc/passwd",
            "/%2e%2e/%2e%2e/etc/passwd",
            "/frame/../../etc/passwd",
            "/frame/1.svg/../../Cargo.toml",
            "/frame/%31.svg",
            "/frame/-1.svg",
            "/frame/1.txt",
            "/page.js/",
            "//etc/passwd",
            "/Cargo.toml",
        ] {
            assert_eq!(status(bad), 404, "{bad}");
        }
        assert!(matches!(
            route(&Method::Post, "/", &Shared::default()),
            Reply::Status(405, _)
        ));
    }
}
