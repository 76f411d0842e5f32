//! `ovoid watch` run as a user runs it: the real binary serving on a port
//! the system chose, asked over HTTP.

use std::io::{BufRead as _, BufReader, Read as _, Write as _};
use std::net::TcpStream;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::sync::mpsc::{self, Receiver};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use serde_json::Value;

/// How long a test waits for the server to do something (generous: the
/// machine may be busy with the rest of the suite).
pub const PATIENCE: Duration = Duration::from_secs(120);

/// A copy of the bundled decks (and their figures) in a fresh folder, to
/// edit freely.
pub fn deck_copy() -> tempfile::TempDir {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let from = super::repo().join("decks");
    let to = dir.path().join("decks");
    std::fs::create_dir_all(to.join("figures")).unwrap();
    for sub in ["", "figures"] {
        for e in std::fs::read_dir(from.join(sub)).unwrap().flatten() {
            if e.path().is_file() {
                std::fs::copy(e.path(), to.join(sub).join(e.file_name())).unwrap();
            }
        }
    }
    dir
}

/// Write `text` to `path` as an editor saves: a new file renamed over the
/// old one.
pub fn save(path: &Path, text: &str) {
    let tmp = path.with_extension("saving");
    std::fs::write(&tmp, text).unwrap();
    std::fs::rename(&tmp, path).unwrap();
}

/// A running `ovoid watch`.
pub struct Watch {
    child: Child,
    /// `http://127.0.0.1:PORT`, without the trailing `/`.
    pub base: String,
    /// `127.0.0.1:PORT`.
    pub addr: String,
    stderr: Arc<Mutex<String>>,
}

impl Watch {
    /// Start `ovoid watch ARGS` in `dir` and read the address it prints.
    pub fn start(dir: &Path, args: &[&str]) -> Watch {
        let mut child = Command::new(env!("CARGO_BIN_EXE_ovoid"))
            .current_dir(dir)
            .arg("watch")
            .args(args)
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .expect("the ovoid binary runs");
        let stderr = Arc::new(Mutex::new(String::new()));
        let mut err = child.stderr.take().unwrap();
        let log = Arc::clone(&stderr);
        std::thread::spawn(move || {
            let mut buf = [0u8; 4096];
            while let Ok(n) = err.read(&mut buf) {
                if n == 0 {
                    break;
                }
                log.lock()
                    .unwrap()
                    .push_str(&String::from_utf8_lossy(&buf[..n]));
            }
        });
        let mut line = String::new();
        BufReader::new(child.stdout.take().unwrap())
            .read_line(&mut line)
            .unwrap();
        let Some(url) = line
            .trim()
            .rsplit(' ')
            .next()
            .filter(|u| u.starts_with("http://"))
        else {
            let _ = child.kill();
            let _ = child.wait();
            panic!(
                "ovoid watch printed no address: {line:?}; stderr: {}",
                stderr.lock().unwrap()
            );
        };
        let base = url.trim_end_matches('/').to_string();
        let addr = base.trim_start_matches("http://").to_string();
        Watch {
            child,
            base,
            addr,
            stderr,
        }
    }

    /// What it has printed on standard error so far.
    pub fn stderr(&self) -> String {
        self.stderr.lock().unwrap().clone()
    }

    /// GET `path`: the status, the Content-Type and the body.
    pub fn get(&self, path: &str) -> (u16, String, String) {
        let agent: ureq::Agent = ureq::Agent::config_builder()
            .http_status_as_error(false)
            .timeout_global(Some(PATIENCE))
            .build()
            .into();
        let mut r = agent
            .get(&format!("{}{path}", self.base))
            .call()
            .unwrap_or_else(|e| panic!("GET {path}: {e}"));
        let kind = r
            .headers()
            .get("content-type")
            .and_then(|v| v.to_str().ok())
            .unwrap_or("")
            .to_string();
        let body = r.body_mut().read_to_string().unwrap_or_default();
        (r.status().as_u16(), kind, body)
    }

    /// The current state (`/state`).
    pub fn state(&self) -> Value {
        let (status, _, body) = self.get("/state");
        assert_eq!(status, 200, "/state: {body}");
        serde_json::from_str(&body).expect("the state is JSON")
    }

    /// The status line of a request sent exactly as `request` (bytes on
    /// the wire, so that nothing normalizes its path) and the body.
    pub fn raw(&self, request: &str) -> (String, String) {
        let mut s = TcpStream::connect(&self.addr).unwrap();
        s.set_read_timeout(Some(PATIENCE)).unwrap();
        s.write_all(request.as_bytes()).unwrap();
        let mut out = Vec::new();
        let _ = s.read_to_end(&mut out);
        let text = String::from_utf8_lossy(&out).into_owned();
        let status = text.lines().next().unwrap_or("").to_string();
        let body = text
            .split_once("\r\n\r\n")
            .map(|(_, b)| b.to_string())
            .unwrap_or_default();
        (status, body)
    }

    /// The states the event stream pushes, as they come (the stream's
    /// reader runs on a thread of its own until the stream ends).
    pub fn events(&self) -> Receiver<Value> {
        let agent: ureq::Agent = ureq::Agent::config_builder()
            .http_status_as_error(false)
            .build()
            .into();
        let r = agent
            .get(&format!("{}/events", self.base))
            .call()
            .expect("the event stream opens");
        assert_eq!(r.status().as_u16(), 200);
        let kind = r.headers().get("content-type").unwrap().to_str().unwrap();
        assert_eq!(kind, "text/event-stream");
        let (tx, rx) = mpsc::channel();
        let reader = BufReader::new(r.into_body().into_reader());
        std::thread::spawn(move || {
            let mut event = String::new();
            for line in reader.lines() {
                let Ok(line) = line else { break };
                if let Some(name) = line.strip_prefix("event: ") {
                    event = name.to_string();
                } else if let Some(data) = line.strip_prefix("data: ") {
                    if event == "state" {
                        let v: Value = serde_json::from_str(data).expect("an event is JSON");
                        if tx.send(v).is_err() {
                            break;
                        }
                    }
                } else if line.is_empty() {
                    event.clear();
                }
            }
        });
        rx
    }

    /// Send SIGINT (as Ctrl-C does) and wait for the exit.
    pub fn interrupt(&mut self) -> ExitStatus {
        let pid = self.child.id().to_string();
        let ok = Command::new("kill")
            .args(["-INT", &pid])
            .status()
            .is_ok_and(|s| s.success());
        assert!(ok, "kill -INT {pid} failed");
        let t0 = Instant::now();
        loop {
            if let Some(status) = self.child.try_wait().unwrap() {
                return status;
            }
            assert!(
                t0.elapsed() < PATIENCE,
                "ovoid watch did not stop after SIGINT; stderr: {}",
                self.stderr()
            );
            std::thread::sleep(Duration::from_millis(20));
        }
    }
}

impl Drop for Watch {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

/// The next state from `rx` for which `want` holds (the others are passed
/// over); panics after [`PATIENCE`].
pub fn wait_for(rx: &Receiver<Value>, what: &str, want: impl Fn(&Value) -> bool) -> Value {
    let t0 = Instant::now();
    loop {
        let left = PATIENCE.saturating_sub(t0.elapsed());
        match rx.recv_timeout(left) {
            Ok(s) if want(&s) => return s,
            Ok(_) => {}
            Err(e) => panic!("no state with {what} came ({e})"),
        }
    }
}

/// A finished build (not one being drawn) of version `v`.
pub fn built(s: &Value, v: u64) -> bool {
    s["building"] == false && s["version"] == v
}

/// The files `ovoid render DECK -o OUT ARGS` writes in `dir`, in order.
pub fn rendered(dir: &Path, deck: &str, args: &[&str]) -> Vec<PathBuf> {
    let out = dir.join("rendered");
    let _ = std::fs::remove_dir_all(&out);
    std::fs::create_dir_all(&out).unwrap();
    let o = super::ovoid_in(
        &[&["-q", "render", deck, "-o", "rendered/f"], args].concat(),
        dir,
    );
    assert!(o.status.success(), "render: {}", super::text(&o.stderr));
    let mut files: Vec<PathBuf> = std::fs::read_dir(&out)
        .unwrap()
        .flatten()
        .map(|e| e.path())
        .collect();
    files.sort();
    files
}
