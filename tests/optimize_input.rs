//! The SVG reader never panics: arbitrary text, and every truncation and
//! many one-byte corruptions of a real fixture, give a sheet or an error.

use ovoid::input::read_svg_str;
use proptest::prelude::*;

const FIXTURE: &str = include_str!("fixtures/svg/layers_curves.svg");

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn arbitrary_text(s in "\\PC{0,200}") {
        let _ = read_svg_str(&s, 0.01, "x.svg");
    }

    #[test]
    fn corrupted_fixture(at in 0usize..2000, byte in prop::sample::select(vec!['<', '>', '"', '0', '-', 'e', ' ', '/', 'M', 'Z'])) {
        let mut s: Vec<char> = FIXTURE.chars().collect();
        let i = at % s.len();
        s[i] = byte;
        let text: String = s.into_iter().collect();
        let _ = read_svg_str(&text, 0.01, "x.svg");
    }
}

#[test]
fn every_truncation_reads_or_fails_cleanly() {
    let mut ok = 0;
    for end in (0..FIXTURE.len()).filter(|&i| FIXTURE.is_char_boundary(i)) {
        match read_svg_str(&FIXTURE[..end], 0.01, "t.svg") {
            Ok(_) => ok += 1,
            Err(e) => assert!(e.to_string().starts_with("t.svg"), "{e}"),
        }
    }
    // Only the complete document (less trailing whitespace) reads.
    assert!(ok <= 2, "{ok} truncations read");
}

#[test]
fn degenerate_but_valid_documents() {
    let cases = [
        // No size at all, only a viewBox.
        r#"<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 10 10"><line x1="0" y1="0" x2="10" y2="10" stroke="black"/></svg>"#,
        // Huge coordinates and a degenerate transform.
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="10mm" height="10mm"><g transform="scale(0)"><line x1="0" y1="0" x2="1e30" y2="1" stroke="black"/></g><path d="M 1e300 0 C 0 0 0 0 0 0"/></svg>"#,
        // Text (not read without fonts), an empty path, a use of a symbol.
        r##"<svg xmlns="http://www.w3.org/2000/svg" xmlns:xlink="http://www.w3.org/1999/xlink" width="10mm" height="10mm"><text x="1" y="1">hi</text><path d=""/><defs><path id="p" d="M0 0 L 5 5"/></defs><use xlink:href="#p" x="1"/></svg>"##,
    ];
    for (i, c) in cases.iter().enumerate() {
        if let Ok(sheet) = read_svg_str(c, 0.01, "d.svg") {
            for l in sheet.lines() {
                assert!(l.points.iter().all(|p| p.is_finite()), "case {i}: {l:?}");
            }
        }
    }
}
