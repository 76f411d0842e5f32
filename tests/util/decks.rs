//! The decks shipped in `decks/`.

use std::fs;
use std::path::{Path, PathBuf};

/// The repository root.
pub fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The animation decks, `decks/*.deck`, sorted (the files in
/// `decks/figures/` only define figures).
pub fn decks() -> Vec<PathBuf> {
    let mut out: Vec<PathBuf> = fs::read_dir(repo().join("decks"))
        .expect("decks/ is readable")
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|e| e == "deck"))
        .collect();
    out.sort();
    out
}

/// Every `.deck` file under `decks/`, figures included, sorted.
pub fn all_decks() -> Vec<PathBuf> {
    fn walk(dir: &Path, out: &mut Vec<PathBuf>) {
        for entry in fs::read_dir(dir).expect("decks/ is readable").flatten() {
            let p = entry.path();
            if p.is_dir() {
                walk(&p, out);
            } else if p.extension().is_some_and(|e| e == "deck") {
                out.push(p);
            }
        }
    }
    let mut out = Vec::new();
    walk(&repo().join("decks"), &mut out);
    out.sort();
    out
}
