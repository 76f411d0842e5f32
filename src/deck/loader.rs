//! Where deck text comes from: the file system, or a map in memory.

use std::collections::BTreeMap;
use std::fmt;
use std::io;
use std::path::{Component, Path, PathBuf};

/// Reads the text of a deck file (the top-level one for [`super::parse_file`],
/// and every `include`d one).
pub trait SourceLoader {
    /// The text of the file at `path`. A missing file should be
    /// [`io::ErrorKind::NotFound`]; text that is not UTF-8 should be an
    /// [`io::ErrorKind::InvalidData`] error wrapping a [`NotUtf8`] (see
    /// [`decode_utf8`]) so that the error can point at the bad byte.
    fn load(&self, path: &Path) -> io::Result<String>;

    /// A key that is equal for two paths naming the same file, used to find
    /// include loops. The default removes `.` and `a/..` components.
    fn identity(&self, path: &Path) -> PathBuf {
        normalize(path)
    }
}

/// Reads decks from the file system.
#[derive(Debug, Clone, Copy, Default)]
pub struct FsLoader;

impl SourceLoader for FsLoader {
    fn load(&self, path: &Path) -> io::Result<String> {
        decode_utf8(std::fs::read(path)?)
    }

    fn identity(&self, path: &Path) -> PathBuf {
        std::fs::canonicalize(path).unwrap_or_else(|_| normalize(path))
    }
}

/// Decks held in memory, by path (for tests and fuzzing). Paths are compared
/// after removing `.` and `a/..` components.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct MemoryLoader(pub BTreeMap<PathBuf, String>);

impl MemoryLoader {
    /// An empty set of files.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds (or replaces) the file `path` with `text`.
    pub fn insert(&mut self, path: impl AsRef<Path>, text: impl Into<String>) {
        self.0.insert(normalize(path.as_ref()), text.into());
    }

    /// `self` with the file `path` added.
    #[must_use]
    pub fn with(mut self, path: impl AsRef<Path>, text: impl Into<String>) -> Self {
        self.insert(path, text);
        self
    }
}

impl SourceLoader for MemoryLoader {
    fn load(&self, path: &Path) -> io::Result<String> {
        self.0.get(&normalize(path)).cloned().ok_or_else(|| {
            io::Error::new(
                io::ErrorKind::NotFound,
                "No such file or directory (in memory)",
            )
        })
    }
}

/// The position of the first byte that is not valid UTF-8 in a file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct NotUtf8 {
    /// 1-based line of the bad byte.
    pub line: u32,
    /// 1-based column (in characters) of the bad byte.
    pub col: u32,
}

impl fmt::Display for NotUtf8 {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "not valid UTF-8 text (line {}, column {})",
            self.line, self.col
        )
    }
}

impl std::error::Error for NotUtf8 {}

/// `bytes` as text, or an [`io::ErrorKind::InvalidData`] error wrapping a
/// [`NotUtf8`] that locates the first bad byte.
pub fn decode_utf8(bytes: Vec<u8>) -> io::Result<String> {
    String::from_utf8(bytes).map_err(|e| {
        let good = e.utf8_error().valid_up_to();
        let prefix = &e.as_bytes()[..good];
        // The prefix is valid UTF-8 by construction; count lossily anyway.
        let prefix = String::from_utf8_lossy(prefix);
        let line = prefix.matches('\n').count() + 1;
        let last_line = prefix.rsplit('\n').next().unwrap_or("");
        let col = last_line.chars().count() + 1;
        io::Error::new(
            io::ErrorKind::InvalidData,
            NotUtf8 {
                line: u32::try_from(line).unwrap_or(u32::MAX),
                col: u32::try_from(col).unwrap_or(u32::MAX),
            },
        )
    })
}

/// `path` with `.` components removed and `name/..` pairs folded away
/// (lexically; symbolic links are not followed).
pub(crate) fn normalize(path: &Path) -> PathBuf {
    let mut out: Vec<Component<'_>> = Vec::new();
    for c in path.components() {
        match c {
            Component::CurDir => {}
            Component::ParentDir => match out.last() {
                Some(Component::Normal(_)) => {
                    out.pop();
                }
                Some(Component::RootDir | Component::Prefix(_)) => {}
                _ => out.push(c),
            },
            _ => out.push(c),
        }
    }
    out.iter().collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normalize_folds_dots() {
        assert_eq!(
            normalize(Path::new("a/./b/../c.deck")),
            Path::new("a/c.deck")
        );
        assert_eq!(normalize(Path::new("../x/../y")), Path::new("../y"));
        assert_eq!(normalize(Path::new("/../z")), Path::new("/z"));
        assert_eq!(normalize(Path::new("./fig.deck")), Path::new("fig.deck"));
    }

    #[test]
    fn memory_loader_finds_by_normalized_path() {
        let m = MemoryLoader::new().with("dir/fig.deck", "draw");
        assert_eq!(
            m.load(Path::new("dir/x/../fig.deck")).ok().as_deref(),
            Some("draw")
        );
        let e = m.load(Path::new("nope.deck")).expect_err("no such file");
        assert_eq!(e.kind(), io::ErrorKind::NotFound);
    }

    #[test]
    fn bad_utf8_is_located() {
        let bytes = b"draw\nsh\xC3\xA9ft \xFF 1".to_vec();
        let e = decode_utf8(bytes).expect_err("not UTF-8");
        assert_eq!(e.kind(), io::ErrorKind::InvalidData);
        let at = e
            .get_ref()
            .and_then(|inner| inner.downcast_ref::<NotUtf8>())
            .copied();
        // line 2 is "shéft " then the bad byte: column 7 in characters
        assert_eq!(at, Some(NotUtf8 { line: 2, col: 7 }));
        assert_eq!(decode_utf8(b"ok".to_vec()).ok().as_deref(), Some("ok"));
    }
}
