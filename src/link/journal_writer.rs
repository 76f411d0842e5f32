//! The journal off the streaming path: a writer thread that stores the
//! latest progress it was given, coalescing the updates that arrive while a
//! store (write, fsync, rename) is under way, so that a slow disk never
//! makes the device wait.
//!
//! The sender only ever submits progress the device has confirmed, and the
//! writer only ever reports as saved what its store finished: what is on
//! disk is never ahead of what was drawn, and [`JournalWriter::saved`] is
//! never ahead of what is on disk.

use std::path::{Path, PathBuf};
use std::sync::{Arc, Condvar, Mutex, MutexGuard};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use super::error::LinkError;
use super::journal::Journal;

/// Where journals go: a file (atomically replaced) or, in tests and
/// benchmarks, anything else.
pub trait JournalStore: Send + 'static {
    /// Store `journal` durably; return only when it is.
    fn store(&mut self, journal: &Journal) -> Result<(), LinkError>;
}

impl JournalStore for Box<dyn JournalStore> {
    fn store(&mut self, journal: &Journal) -> Result<(), LinkError> {
        (**self).store(journal)
    }
}

/// Makes the store a journal at a path is kept in (benchmarks and tests
/// give a slow disk this way; by default it is the [`FileStore`]).
#[derive(Clone)]
pub struct StoreMaker(Arc<MakeStore>);

/// What a [`StoreMaker`] calls.
type MakeStore = dyn Fn(&Path) -> Box<dyn JournalStore> + Send + Sync;

impl StoreMaker {
    /// A maker calling `make` with the journal's path.
    pub fn new(make: impl Fn(&Path) -> Box<dyn JournalStore> + Send + Sync + 'static) -> Self {
        StoreMaker(Arc::new(make))
    }

    /// The store for the journal at `path`.
    pub fn make(&self, path: &Path) -> Box<dyn JournalStore> {
        (self.0)(path)
    }
}

impl std::fmt::Debug for StoreMaker {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("StoreMaker(..)")
    }
}

/// The journal file at a path, written by [`Journal::save`].
#[derive(Debug, Clone)]
pub struct FileStore(pub PathBuf);

impl JournalStore for FileStore {
    fn store(&mut self, journal: &Journal) -> Result<(), LinkError> {
        journal.save(&self.0)
    }
}

#[derive(Debug, Default)]
struct State {
    /// The newest journal submitted and not yet taken by the thread.
    pending: Option<Journal>,
    /// Whether the thread is storing one now.
    busy: bool,
    /// The newest journal stored.
    saved: Option<Journal>,
    /// The first store that failed (the journal on disk is older than
    /// `saved` says nothing about since then).
    failed: Option<String>,
    /// No more submissions: the thread stores what is pending and ends.
    closed: bool,
    /// Stores made (for tests and the benchmark: how well updates coalesce).
    stores: u64,
}

struct Shared {
    state: Mutex<State>,
    changed: Condvar,
}

impl Shared {
    fn lock(&self) -> MutexGuard<'_, State> {
        // A panic in a store cannot leave the state half-changed: every
        // change is a few assignments. Go on with what is there.
        self.state.lock().unwrap_or_else(|e| e.into_inner())
    }
}

/// A journal writer thread. Dropping it stores what is pending first.
pub struct JournalWriter {
    shared: Arc<Shared>,
    thread: Option<JoinHandle<()>>,
    path: PathBuf,
}

impl std::fmt::Debug for JournalWriter {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("JournalWriter")
            .field("path", &self.path)
            .finish_non_exhaustive()
    }
}

impl JournalWriter {
    /// A writer of the journal file at `path`.
    pub fn to_file(path: &Path) -> Self {
        Self::spawn(FileStore(path.to_path_buf()), path)
    }

    /// A writer that stores through `store`; `path` names the journal in
    /// errors.
    pub fn spawn(mut store: impl JournalStore, path: &Path) -> Self {
        let shared = Arc::new(Shared {
            state: Mutex::new(State::default()),
            changed: Condvar::new(),
        });
        let worker = Arc::clone(&shared);
        let thread = std::thread::Builder::new()
            .name("journal".into())
            .spawn(move || {
                loop {
                    let next = {
                        let mut s = worker.lock();
                        loop {
                            if let Some(j) = s.pending.take() {
                                s.busy = true;
                                break j;
                            }
                            if s.closed {
                                return;
                            }
                            s = worker.changed.wait(s).unwrap_or_else(|e| e.into_inner());
                        }
                    };
                    let result = store.store(&next);
                    let mut s = worker.lock();
                    s.busy = false;
                    s.stores += 1;
                    match result {
                        Ok(()) => s.saved = Some(next),
                        Err(e) => {
                            let message = match e {
                                LinkError::Journal { message, .. } => message,
                                other => other.to_string(),
                            };
                            s.failed.get_or_insert(message);
                        }
                    }
                    worker.changed.notify_all();
                }
            })
            .ok();
        JournalWriter {
            shared,
            thread,
            path: path.to_path_buf(),
        }
    }

    fn error(&self, message: &str) -> LinkError {
        LinkError::Journal {
            path: self.path.clone(),
            message: message.to_string(),
        }
    }

    /// Hand the writer the newest progress; returns at once. An update not
    /// yet stored is replaced by this one. Fails if an earlier store failed
    /// (the job should stop: its progress can no longer be saved).
    pub fn submit(&self, journal: &Journal) -> Result<(), LinkError> {
        if self.thread.is_none() {
            return journal.save(&self.path);
        }
        let mut s = self.shared.lock();
        if let Some(e) = &s.failed {
            return Err(self.error(e));
        }
        s.pending = Some(journal.clone());
        self.shared.changed.notify_all();
        Ok(())
    }

    /// Wait until everything submitted is stored; the first store error, if
    /// any.
    pub fn flush(&self) -> Result<(), LinkError> {
        let mut s = self.shared.lock();
        while self.thread.is_some() && (s.pending.is_some() || s.busy) {
            s = self
                .shared
                .changed
                .wait(s)
                .unwrap_or_else(|e| e.into_inner());
        }
        match &s.failed {
            Some(e) => Err(self.error(e)),
            None => Ok(()),
        }
    }

    /// Wait up to `timeout` for everything submitted to be stored (less
    /// when it is stored sooner).
    pub fn wait_stored(&self, timeout: Duration) {
        let end = Instant::now() + timeout;
        let mut s = self.shared.lock();
        while self.thread.is_some() && (s.pending.is_some() || s.busy) {
            let left = end.saturating_duration_since(Instant::now());
            if left.is_zero() {
                break;
            }
            s = match self.shared.changed.wait_timeout(s, left) {
                Ok((g, _)) => g,
                Err(e) => e.into_inner().0,
            };
        }
    }

    /// The first store error, if a store has failed.
    pub fn check(&self) -> Result<(), LinkError> {
        match &self.shared.lock().failed {
            Some(e) => Err(self.error(e)),
            None => Ok(()),
        }
    }

    /// The newest journal known stored.
    pub fn saved(&self) -> Option<Journal> {
        self.shared.lock().saved.clone()
    }

    /// How many stores were made so far.
    pub fn stores(&self) -> u64 {
        self.shared.lock().stores
    }

    /// Store what is pending, end the thread, and report the first error.
    pub fn close(mut self) -> Result<(), LinkError> {
        let r = self.flush();
        self.stop();
        r
    }

    fn stop(&mut self) {
        self.shared.lock().closed = true;
        self.shared.changed.notify_all();
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

impl Drop for JournalWriter {
    fn drop(&mut self) {
        self.stop();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::mpsc;
    use std::time::{Duration, Instant};

    fn journal(done: u32) -> Journal {
        Journal {
            version: super::super::journal::JOURNAL_VERSION,
            device: "d".into(),
            job_hash: "0".into(),
            commands: 100,
            strokes: 100,
            next_command: done as usize,
            strokes_done: done,
            complete: false,
            stopped: String::new(),
        }
    }

    /// A store that takes `delay` and tells the test what it stored.
    struct Slow {
        delay: Duration,
        seen: mpsc::Sender<u32>,
        fail_at: Option<u32>,
    }

    impl JournalStore for Slow {
        fn store(&mut self, j: &Journal) -> Result<(), LinkError> {
            std::thread::sleep(self.delay);
            if self.fail_at == Some(j.strokes_done) {
                return Err(LinkError::Journal {
                    path: "j".into(),
                    message: "disk full".into(),
                });
            }
            let _ = self.seen.send(j.strokes_done);
            Ok(())
        }
    }

    #[test]
    fn a_slow_store_never_holds_up_the_sender_and_the_last_update_is_kept() {
        let (tx, rx) = mpsc::channel();
        let w = JournalWriter::spawn(
            Slow {
                delay: Duration::from_millis(50),
                seen: tx,
                fail_at: None,
            },
            Path::new("j"),
        );
        let t0 = Instant::now();
        for done in 1..=200 {
            w.submit(&journal(done)).unwrap();
        }
        // 200 submissions against a 50 ms store: far less than one store each.
        assert!(t0.elapsed() < Duration::from_millis(40 * 200));
        w.flush().unwrap();
        assert_eq!(w.saved().map(|j| j.strokes_done), Some(200));
        let stored: Vec<u32> = rx.try_iter().collect();
        assert!(stored.len() < 200, "coalesced: {} stores", stored.len());
        assert_eq!(stored.last(), Some(&200));
        assert!(
            stored.windows(2).all(|p| p[0] < p[1]),
            "stored in order: {stored:?}"
        );
        assert_eq!(w.stores(), stored.len() as u64);
        w.close().unwrap();
    }

    /// A store that records what it finished in a list the test can read.
    struct Listed(Arc<Mutex<Vec<u32>>>);

    impl JournalStore for Listed {
        fn store(&mut self, j: &Journal) -> Result<(), LinkError> {
            std::thread::sleep(Duration::from_millis(3));
            self.0.lock().unwrap().push(j.strokes_done);
            Ok(())
        }
    }

    #[test]
    fn saved_is_never_ahead_of_the_store() {
        let list = Arc::new(Mutex::new(Vec::new()));
        let w = JournalWriter::spawn(Listed(Arc::clone(&list)), Path::new("j"));
        let mut checked = 0;
        for done in 1..=300 {
            w.submit(&journal(done)).unwrap();
            if let Some(j) = w.saved() {
                // Read after `saved`: the store finished it before.
                assert!(list.lock().unwrap().contains(&j.strokes_done));
                checked += 1;
            }
            std::thread::sleep(Duration::from_micros(100));
        }
        w.close().unwrap();
        assert!(checked > 0);
        assert_eq!(list.lock().unwrap().last(), Some(&300));
    }

    #[test]
    fn a_failed_store_is_reported_on_the_next_submit_and_at_flush() {
        let (tx, _rx) = mpsc::channel();
        let w = JournalWriter::spawn(
            Slow {
                delay: Duration::ZERO,
                seen: tx,
                fail_at: Some(3),
            },
            Path::new("j"),
        );
        w.submit(&journal(3)).unwrap();
        let e = w.flush().unwrap_err().to_string();
        assert!(e.contains("disk full"), "{e}");
        assert!(w.submit(&journal(4)).is_err());
        assert!(w.saved().is_none());
    }

    #[test]
    fn the_file_store_writes_the_journal_atomically() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("x.journal");
        let w = JournalWriter::to_file(&path);
        for done in 0..20 {
            w.submit(&journal(done)).unwrap();
        }
        w.close().unwrap();
        let back = Journal::load(&path).unwrap();
        assert_eq!(back.strokes_done, 19);
        // No temporary left beside it.
        let names: Vec<_> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names.len(), 1, "{names:?}");
    }

    #[test]
    fn dropping_the_writer_stores_what_is_pending() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("y.journal");
        {
            let w = JournalWriter::to_file(&path);
            w.submit(&journal(7)).unwrap();
        }
        assert_eq!(Journal::load(&path).unwrap().strokes_done, 7);
    }
}
