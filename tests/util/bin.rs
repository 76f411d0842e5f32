//! The real `ovoid` binary, run as a user runs it.

use std::path::Path;
use std::process::{Command, Output};

/// Run `ovoid args` in the repository root and wait for it.
pub fn ovoid(args: &[&str]) -> Output {
    ovoid_in(args, Path::new(env!("CARGO_MANIFEST_DIR")))
}

/// Run `ovoid args` in `dir` and wait for it.
pub fn ovoid_in(args: &[&str], dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ovoid"))
        .current_dir(dir)
        .args(args)
        .output()
        .expect("the ovoid binary runs")
}

/// Output bytes as text (lossy).
pub fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// The command a stopped `plot` or `send` prints after `to resume: ` in
/// `err` (its standard error); panics naming `err` when there is none.
pub fn resume_command(err: &str) -> String {
    err.lines()
        .find_map(|l| l.trim().strip_prefix("to resume: "))
        .unwrap_or_else(|| panic!("no resume command in {err}"))
        .to_string()
}

/// Asserts that `text` (an output or an error message) mentions every one
/// of `parts`, showing `text` when one is missing.
pub fn assert_mentions(text: &str, parts: &[&str]) {
    for part in parts {
        assert!(text.contains(part), "{part:?} is not in:\n{text}");
    }
}
