//! Which files a deck is made of, and word when one of them changes.
//!
//! The deck is read through [`Recording`], a loader that keeps the path and
//! text of every file the parser asked for (the deck and each `include`d
//! file, including one that was missing, so that creating it is noticed).
//! [`Watcher`] watches the folders those files are in (an editor that saves
//! by writing a new file and renaming it over the old one replaces the file,
//! so a watch on the file itself would be lost) and sends a message for each
//! change to one of them.

use std::collections::{BTreeMap, BTreeSet};
use std::io;
use std::path::{Path, PathBuf};
use std::sync::mpsc::Sender;
use std::sync::{Arc, Mutex, PoisonError};

use notify::{EventKind, RecursiveMode, Watcher as _};

use ovoid::deck::{FsLoader, SourceLoader};

/// A loader that reads from the file system, as the deck parser's own does,
/// and keeps what it read.
#[derive(Debug, Default)]
pub struct Recording {
    /// Every path asked for, as the parser gave it, with its text when it
    /// could be read.
    read: Mutex<BTreeMap<PathBuf, Option<String>>>,
}

impl Recording {
    /// The paths the parser asked for, in path order.
    pub fn paths(&self) -> Vec<PathBuf> {
        self.lock().keys().cloned().collect()
    }

    /// The text of the file the parser knew as `shown` (a span's file name),
    /// if it was read.
    pub fn text(&self, shown: &str) -> Option<String> {
        self.lock()
            .iter()
            .find(|(p, _)| p.to_string_lossy() == shown)
            .and_then(|(_, t)| t.clone())
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, BTreeMap<PathBuf, Option<String>>> {
        self.read.lock().unwrap_or_else(PoisonError::into_inner)
    }
}

impl SourceLoader for Recording {
    fn load(&self, path: &Path) -> io::Result<String> {
        let text = FsLoader.load(path);
        self.lock()
            .insert(path.to_path_buf(), text.as_ref().ok().cloned());
        text
    }

    fn identity(&self, path: &Path) -> PathBuf {
        FsLoader.identity(path)
    }
}

/// Where a file is for the watcher: its folder made absolute (symbolic
/// links resolved) and its name. `None` for a path with no file name.
fn absolute(path: &Path) -> Option<(PathBuf, PathBuf)> {
    let name = path.file_name()?;
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let dir = std::fs::canonicalize(&dir)
        .or_else(|_| std::path::absolute(&dir))
        .ok()?;
    let file = dir.join(name);
    Some((dir, file))
}

/// Watches the folders of a set of files and sends `()` on `tx` whenever
/// one of the files is created, written, renamed or removed.
pub struct Watcher {
    inner: notify::RecommendedWatcher,
    /// The folders being watched.
    dirs: BTreeSet<PathBuf>,
    /// The files whose changes count, absolute.
    files: Arc<Mutex<BTreeSet<PathBuf>>>,
}

impl std::fmt::Debug for Watcher {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Watcher")
            .field("dirs", &self.dirs)
            .finish_non_exhaustive()
    }
}

impl Watcher {
    /// A watcher that watches nothing yet and tells `tx` of changes.
    pub fn new(tx: Sender<()>) -> notify::Result<Self> {
        let files: Arc<Mutex<BTreeSet<PathBuf>>> = Arc::default();
        let ours = Arc::clone(&files);
        let inner = notify::recommended_watcher(move |res: notify::Result<notify::Event>| {
            let Ok(event) = res else { return };
            // Reading a file (ours included) is no change.
            if matches!(event.kind, EventKind::Access(_)) {
                return;
            }
            let files = ours.lock().unwrap_or_else(PoisonError::into_inner);
            if event.paths.iter().any(|p| files.contains(p)) {
                let _ = tx.send(());
            }
        })?;
        Ok(Self {
            inner,
            dirs: BTreeSet::new(),
            files,
        })
    }

    /// Follow exactly `paths` from now on (their folders are watched; a
    /// folder that cannot be watched is said once, as a warning).
    pub fn follow(&mut self, paths: &[PathBuf]) {
        let mut files = BTreeSet::new();
        for (dir, file) in paths.iter().filter_map(|p| absolute(p)) {
            if !self.dirs.contains(&dir) {
                match self.inner.watch(&dir, RecursiveMode::NonRecursive) {
                    Ok(()) => {
                        log::debug!("watching {}", dir.display());
                        self.dirs.insert(dir);
                    }
                    Err(e) => log::warn!(
                        "cannot watch {}: {e}; changes to {} will not be seen",
                        dir.display(),
                        file.display()
                    ),
                }
            }
            files.insert(file);
        }
        *self.files.lock().unwrap_or_else(PoisonError::into_inner) = files;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::mpsc;
    use std::time::Duration;

    #[test]
    fn the_recording_loader_keeps_what_it_read_and_what_was_missing() {
        let dir = tempfile::tempdir().unwrap();
        let deck = dir.path().join("a.deck");
        std::fs::write(&deck, "include \"b.deck\"\n").unwrap();
        let rec = Recording::default();
        assert_eq!(rec.load(&deck).unwrap(), "include \"b.deck\"\n");
        assert!(rec.load(&dir.path().join("b.deck")).is_err());
        assert_eq!(rec.paths(), vec![deck.clone(), dir.path().join("b.deck")]);
        let shown = deck.to_string_lossy().into_owned();
        assert_eq!(rec.text(&shown).as_deref(), Some("include \"b.deck\"\n"));
        assert_eq!(rec.text(&dir.path().join("b.deck").to_string_lossy()), None);
    }

    #[test]
    fn a_change_to_a_followed_file_is_told_and_others_are_not() {
        let dir = tempfile::tempdir().unwrap();
        let followed = dir.path().join("a.deck");
        let other = dir.path().join("other.txt");
        std::fs::write(&followed, "draw\n").unwrap();
        let (tx, rx) = mpsc::channel();
        let mut w = Watcher::new(tx).unwrap();
        w.follow(std::slice::from_ref(&followed));
        std::fs::write(&other, "x").unwrap();
        // Nothing for a file that is not followed (given time to arrive).
        assert!(rx.recv_timeout(Duration::from_millis(300)).is_err());
        // Replaced by a rename, as editors save.
        let tmp = dir.path().join(".a.deck.swp");
        std::fs::write(&tmp, "draw\ndraw\n").unwrap();
        std::fs::rename(&tmp, &followed).unwrap();
        assert!(rx.recv_timeout(Duration::from_secs(10)).is_ok());
    }
}
