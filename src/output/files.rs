//! Writing output files all-or-nothing.
//!
//! Every file is first written in full to a temporary file beside its target;
//! only when all of them are written are they renamed into place. A failure
//! part-way removes the temporary files and leaves every existing file as it
//! was. A target that exists and is not a regular file (`/dev/null`, a
//! FIFO, a terminal) is written to as it is, after the files, since renaming
//! over it would replace it.
//!
//! [`write_all`] takes the files' contents at once; [`StagedFiles`] takes
//! them one at a time (a file per frame, however many frames), keeping
//! none of them in memory, with the same all-or-nothing outcome.
//!
//! An interrupted program calls [`abandon`] (from its signal handler's
//! thread) before it exits: the temporary files go, and a batch being
//! renamed into place is finished first, so an interrupt never leaves a
//! batch half-way either.

use std::fs;
use std::io::{self, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// The temporary files being written, and whether the program gave up on
/// them. Held while a temporary file is written and while a batch is
/// renamed into place.
static STAGED: Mutex<Staged> = Mutex::new(Staged {
    temps: Vec::new(),
    abandoned: false,
});

#[derive(Debug)]
struct Staged {
    temps: Vec<PathBuf>,
    abandoned: bool,
}

fn staged() -> std::sync::MutexGuard<'static, Staged> {
    STAGED.lock().unwrap_or_else(|e| e.into_inner())
}

/// Give up every batch being written: remove their temporary files (after
/// a batch being renamed into place is done) and refuse to write more. For
/// a program about to exit on an interrupt; returns the number removed.
pub fn abandon() -> usize {
    let mut s = staged();
    s.abandoned = true;
    let n = s.temps.len();
    for t in s.temps.drain(..) {
        // A temporary file, or a staging directory (StagedFiles).
        if t.is_dir() {
            let _ = fs::remove_dir_all(t);
        } else {
            let _ = fs::remove_file(t);
        }
    }
    n
}

fn interrupted() -> io::Error {
    io::Error::new(io::ErrorKind::Interrupted, "interrupted")
}

/// A file to write: where, and what.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct OutputFile {
    /// The target path. `-` means standard output.
    pub path: PathBuf,
    /// The whole content.
    pub bytes: Vec<u8>,
}

/// Why a batch of files could not be written.
#[derive(Debug, thiserror::Error)]
#[error("cannot write {path}")]
pub struct WriteError {
    /// The file that failed.
    pub path: PathBuf,
    /// What the operating system said.
    #[source]
    pub source: io::Error,
}

fn temp_path(target: &Path, n: usize) -> PathBuf {
    let name = target
        .file_name()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".into());
    target.with_file_name(format!(".{name}.{}-{n}.partial", std::process::id()))
}

/// Whether `path` names something that exists and is not a regular file.
fn is_special(path: &Path) -> bool {
    fs::metadata(path).is_ok_and(|m| !m.is_file() && !m.is_dir())
}

/// Write every file, or none: see the module docs. Parent directories are
/// created as needed. A path of `-` goes to standard output, and an
/// existing special file is written as it is (both after every real file
/// has been renamed into place).
pub fn write_all(files: &[OutputFile]) -> Result<(), WriteError> {
    let mut staged: Vec<(PathBuf, &Path)> = Vec::new();
    let fail = |staged: &[(PathBuf, &Path)], path: &Path, source: io::Error| {
        let mut s = self::staged();
        for (tmp, _) in staged {
            let _ = fs::remove_file(tmp);
            s.temps.retain(|t| t != tmp);
        }
        WriteError {
            path: path.to_path_buf(),
            source,
        }
    };
    for (n, f) in files.iter().enumerate() {
        if f.path.as_os_str() == "-" || is_special(&f.path) {
            continue;
        }
        if let Some(dir) = f.path.parent().filter(|d| !d.as_os_str().is_empty()) {
            fs::create_dir_all(dir).map_err(|e| fail(&staged, &f.path, e))?;
        }
        let tmp = temp_path(&f.path, n);
        let written = {
            let mut s = self::staged();
            if s.abandoned {
                Err(interrupted())
            } else {
                s.temps.push(tmp.clone());
                fs::File::create(&tmp).and_then(|mut file| {
                    file.write_all(&f.bytes)?;
                    file.sync_all()
                })
            }
        };
        if let Err(e) = written {
            let _ = fs::remove_file(&tmp);
            staged.push((tmp, &f.path));
            return Err(fail(&staged, &f.path, e));
        }
        staged.push((tmp, &f.path));
    }
    {
        // Renamed into place as one: an interrupt waits for the batch.
        let mut s = self::staged();
        if s.abandoned {
            drop(s);
            let first = staged.first().map_or(Path::new("-"), |f| f.1);
            return Err(fail(&staged, first, interrupted()));
        }
        for (i, (tmp, target)) in staged.iter().enumerate() {
            if let Err(e) = fs::rename(tmp, target) {
                drop(s);
                return Err(fail(&staged[i..], target, e));
            }
            s.temps.retain(|t| t != tmp);
        }
    }
    for f in files
        .iter()
        .filter(|f| f.path.as_os_str() != "-" && is_special(&f.path))
    {
        fs::OpenOptions::new()
            .write(true)
            .open(&f.path)
            .and_then(|mut d| d.write_all(&f.bytes))
            .map_err(|e| WriteError {
                path: f.path.clone(),
                source: e,
            })?;
    }
    let mut out = io::stdout().lock();
    for f in files.iter().filter(|f| f.path.as_os_str() == "-") {
        out.write_all(&f.bytes)
            .and_then(|_| out.flush())
            .map_err(|e| WriteError {
                path: f.path.clone(),
                source: e,
            })?;
    }
    Ok(())
}

/// Files written one at a time into one directory, all-or-nothing: each is
/// written in full into a hidden staging directory inside it
/// (`.ovoid.PID.partial`), and only [`StagedFiles::commit`] moves them to
/// their names. Dropped without a commit (a render that failed part-way),
/// the staging directory is removed and every existing file is left as it
/// was. Memory does not grow with the number of files: their names are the
/// staging directory's entries.
#[derive(Debug)]
pub struct StagedFiles {
    dir: PathBuf,
    stage: PathBuf,
    committed: bool,
}

impl StagedFiles {
    /// Start staging files for `dir` (created, with its parents, as needed).
    pub fn new(dir: &Path) -> Result<Self, WriteError> {
        let dir = if dir.as_os_str().is_empty() {
            Path::new(".")
        } else {
            dir
        };
        let fail = |source| WriteError {
            path: dir.to_path_buf(),
            source,
        };
        fs::create_dir_all(dir).map_err(fail)?;
        let stage = dir.join(format!(".ovoid.{}.partial", std::process::id()));
        // A stale one of this process id (a run killed long ago) goes first.
        let _ = fs::remove_dir_all(&stage);
        {
            let mut s = staged();
            if s.abandoned {
                return Err(fail(interrupted()));
            }
            s.temps.push(stage.clone());
            fs::create_dir(&stage).map_err(fail)?;
        }
        Ok(StagedFiles {
            dir: dir.to_path_buf(),
            stage,
            committed: false,
        })
    }

    /// Write `bytes` as the file `name` of the directory, staged until the
    /// commit. `name` is a bare file name (a path's directory part is
    /// ignored).
    pub fn add(&mut self, name: &Path, bytes: &[u8]) -> Result<(), WriteError> {
        let file = name.file_name().unwrap_or(name.as_os_str());
        let fail = |source| WriteError {
            path: self.dir.join(file),
            source,
        };
        // Written whole or not at all before an interrupt removes the stage.
        let s = staged();
        if s.abandoned {
            return Err(fail(interrupted()));
        }
        let mut f = fs::File::create(self.stage.join(file)).map_err(fail)?;
        f.write_all(bytes).and_then(|_| f.sync_all()).map_err(fail)
    }

    /// Move every staged file to its name. An existing special file of that
    /// name is written to as it is, not replaced.
    pub fn commit(mut self) -> Result<(), WriteError> {
        let fail = |path: PathBuf| {
            move |source| WriteError {
                path: path.clone(),
                source,
            }
        };
        // Moved into place as one: an interrupt waits for the batch.
        let mut s = staged();
        if s.abandoned {
            return Err(fail(self.dir.clone())(interrupted()));
        }
        for entry in fs::read_dir(&self.stage).map_err(fail(self.dir.clone()))? {
            let entry = entry.map_err(fail(self.dir.clone()))?;
            let target = self.dir.join(entry.file_name());
            if is_special(&target) {
                let mut from = fs::File::open(entry.path()).map_err(fail(target.clone()))?;
                let mut to = fs::OpenOptions::new()
                    .write(true)
                    .open(&target)
                    .map_err(fail(target.clone()))?;
                io::copy(&mut from, &mut to).map_err(fail(target.clone()))?;
            } else {
                fs::rename(entry.path(), &target).map_err(fail(target.clone()))?;
            }
        }
        self.committed = true;
        let _ = fs::remove_dir_all(&self.stage);
        s.temps.retain(|t| t != &self.stage);
        Ok(())
    }
}

impl Drop for StagedFiles {
    fn drop(&mut self) {
        if !self.committed {
            let mut s = staged();
            let _ = fs::remove_dir_all(&self.stage);
            s.temps.retain(|t| t != &self.stage);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_special_file_is_written_as_it_is_not_replaced() {
        let null = Path::new("/dev/null");
        if !is_special(null) {
            eprintln!("skipped: no /dev/null device here");
            return;
        }
        let dir = tempfile::tempdir().unwrap();
        let a = dir.path().join("a.svg");
        write_all(&[
            OutputFile {
                path: a.clone(),
                bytes: b"a".to_vec(),
            },
            OutputFile {
                path: null.to_path_buf(),
                bytes: b"gone".to_vec(),
            },
        ])
        .unwrap();
        assert_eq!(fs::read(&a).unwrap(), b"a");
        // Still the device, and nothing left beside it.
        assert!(is_special(null));
        let partial = fs::read_dir("/dev")
            .unwrap()
            .filter_map(|e| e.ok())
            .any(|e| e.file_name().to_string_lossy().starts_with(".null."));
        assert!(!partial);
    }

    #[test]
    fn staged_files_appear_only_on_commit() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("sub");
        let keep = out.join("x-0001.svg");
        fs::create_dir(&out).unwrap();
        fs::write(&keep, b"old").unwrap();
        let names = |d: &Path| -> Vec<String> {
            let mut v: Vec<String> = fs::read_dir(d)
                .unwrap()
                .filter_map(|e| e.ok())
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .collect();
            v.sort();
            v
        };
        // Abandoned half-way: the old file stays, nothing new, nothing left.
        let mut staged = StagedFiles::new(&out).unwrap();
        staged.add(&out.join("x-0001.svg"), b"new 1").unwrap();
        staged.add(Path::new("x-0002.svg"), b"new 2").unwrap();
        assert_eq!(fs::read(&keep).unwrap(), b"old");
        drop(staged);
        assert_eq!(names(&out), ["x-0001.svg"]);
        assert_eq!(fs::read(&keep).unwrap(), b"old");
        // Committed: both, and no staging directory.
        let mut staged = StagedFiles::new(&out).unwrap();
        staged.add(Path::new("x-0001.svg"), b"new 1").unwrap();
        staged.add(Path::new("x-0002.svg"), b"new 2").unwrap();
        staged.commit().unwrap();
        assert_eq!(names(&out), ["x-0001.svg", "x-0002.svg"]);
        assert_eq!(fs::read(&keep).unwrap(), b"new 1");
        assert_eq!(fs::read(out.join("x-0002.svg")).unwrap(), b"new 2");
        // A directory that does not exist yet is created.
        let deep = dir.path().join("a/b");
        let mut staged = StagedFiles::new(&deep).unwrap();
        staged.add(Path::new("y.svg"), b"y").unwrap();
        staged.commit().unwrap();
        assert_eq!(names(&deep), ["y.svg"]);
    }

    #[test]
    fn writes_every_file_and_creates_directories() {
        let dir = tempfile::tempdir().unwrap();
        let a = dir.path().join("sub/a.svg");
        let b = dir.path().join("b.svg");
        write_all(&[
            OutputFile {
                path: a.clone(),
                bytes: b"A".to_vec(),
            },
            OutputFile {
                path: b.clone(),
                bytes: b"B".to_vec(),
            },
        ])
        .unwrap();
        assert_eq!(fs::read(&a).unwrap(), b"A");
        assert_eq!(fs::read(&b).unwrap(), b"B");
        let leftovers: Vec<_> = fs::read_dir(dir.path())
            .unwrap()
            .filter_map(|e| e.ok())
            .filter(|e| e.file_name().to_string_lossy().ends_with(".partial"))
            .collect();
        assert!(leftovers.is_empty(), "temporary files left behind");
    }

    #[test]
    fn a_failure_leaves_existing_files_untouched() {
        let dir = tempfile::tempdir().unwrap();
        let keep = dir.path().join("keep.svg");
        fs::write(&keep, b"old").unwrap();
        // A directory stands where the second file should go: creating it fails.
        let blocked = dir.path().join("blocked");
        fs::create_dir(&blocked).unwrap();
        fs::write(blocked.join("x"), b"").unwrap();
        let err = write_all(&[
            OutputFile {
                path: keep.clone(),
                bytes: b"new".to_vec(),
            },
            OutputFile {
                path: blocked.join("x/y.svg"),
                bytes: b"y".to_vec(),
            },
        ])
        .unwrap_err();
        assert!(err.to_string().contains("y.svg"), "{err}");
        assert_eq!(fs::read(&keep).unwrap(), b"old");
        let names: Vec<String> = fs::read_dir(dir.path())
            .unwrap()
            .filter_map(|e| e.ok())
            .map(|e| e.file_name().to_string_lossy().into_owned())
            .collect();
        assert!(names.iter().all(|n| !n.ends_with(".partial")), "{names:?}");
    }
}
