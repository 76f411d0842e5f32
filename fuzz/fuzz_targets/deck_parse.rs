//! Fuzz the deck parser: any bytes give a deck or located errors, never a
//! panic, a hang or a stack overflow.
//!
//! The input is split at its first NUL: the part before is `main.deck`, the
//! part after is `inc.deck`; both (and a small figure, `fig.deck`) can be
//! included, so include loops and errors inside includes are reached too.

#![no_main]

use libfuzzer_sys::fuzz_target;
use ovoid::deck::{MemoryLoader, decode_utf8, parse_str};

const FIG: &str = "ellipsoid a 1 2 3\nellipsoid b 1 1 1\njoint j a 0 1 0 b 0 -1 0\n";

fuzz_target!(|data: &[u8]| {
    // Locating the first bad byte of non-UTF-8 input must not panic either.
    let _ = decode_utf8(data.to_vec());
    let text = String::from_utf8_lossy(data);
    let (main, inc) = text.split_once('\0').unwrap_or((&text, ""));
    let loader = MemoryLoader::new()
        .with("main.deck", main)
        .with("inc.deck", inc)
        .with("fig.deck", FIG);
    if let Err(e) = parse_str(main, "main.deck", &loader) {
        assert!(!e.diagnostics.is_empty(), "an error has a diagnostic");
        let _ = e.to_string();
    }
});
