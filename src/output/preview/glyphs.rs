//! Tiny stroked seven-segment glyphs for numbers drawn on previews.
//!
//! resvg is built without text support (no fonts, no fontconfig), so a
//! preview cannot use SVG `<text>`. Digits are drawn instead as strokes of a
//! seven-segment display: legible at a few millimetres, and as plain
//! polylines they go through the same SVG path as everything else.

use glam::DVec2;

use crate::geom::Polyline;

/// The seven segments, each a pair of corners of a cell 1 wide and 2 tall
/// (y up): `a` top, `b` upper right, `c` lower right, `d` bottom, `e` lower
/// left, `f` upper left, `g` middle.
const SEGMENTS: [[(f64, f64); 2]; 7] = [
    [(0.0, 2.0), (1.0, 2.0)], // a
    [(1.0, 2.0), (1.0, 1.0)], // b
    [(1.0, 1.0), (1.0, 0.0)], // c
    [(0.0, 0.0), (1.0, 0.0)], // d
    [(0.0, 1.0), (0.0, 0.0)], // e
    [(0.0, 2.0), (0.0, 1.0)], // f
    [(0.0, 1.0), (1.0, 1.0)], // g
];

/// Which segments each digit lights, as bits `a` = 1, `b` = 2, … `g` = 64.
const DIGITS: [u8; 10] = [
    0b011_1111, // 0: abcdef
    0b000_0110, // 1: bc
    0b101_1011, // 2: abdeg
    0b100_1111, // 3: abcdg
    0b110_0110, // 4: bcfg
    0b110_1101, // 5: acdfg
    0b111_1101, // 6: acdefg
    0b000_0111, // 7: abc
    0b111_1111, // 8: all
    0b110_1111, // 9: abcdfg
];

/// The segments lit for a digit character, as bits `a` = 1 … `g` = 64, or
/// `None` for anything that is not an ASCII digit.
pub fn digit_segments(c: char) -> Option<u8> {
    c.to_digit(10).map(|d| DIGITS[d as usize])
}

/// The width of a glyph cell, as a fraction of the text height.
const CELL: f64 = 0.5;
/// The space between glyphs, as a fraction of the text height.
const GAP: f64 = 0.25;

/// How far `text` reaches to the right of its origin at this `height`.
pub fn text_width(text: &str, height: f64) -> f64 {
    let mut w = 0.0;
    for (i, c) in text.chars().enumerate() {
        if i > 0 {
            w += GAP * height;
        }
        w += advance(c) * height;
    }
    w
}

/// A glyph's own width, as a fraction of the height.
fn advance(c: char) -> f64 {
    match c {
        ':' | '.' | ' ' => 0.15,
        _ => CELL,
    }
}

/// `text` as stroked polylines, its lower-left corner at `origin`, `height`
/// tall (page units, y up). Digits, `:`, `.` and `-` are drawn; a space
/// leaves a gap; any other character is skipped with its cell left empty.
pub fn text(text: &str, origin: DVec2, height: f64) -> Vec<Polyline> {
    let mut lines = Vec::new();
    let mut x = origin.x;
    let unit = height / 2.0;
    for c in text.chars() {
        let at = |px: f64, py: f64| DVec2::new(x + px * unit, origin.y + py * unit);
        let dot = |lines: &mut Vec<Polyline>, py: f64| {
            lines.push(Polyline::open(vec![at(0.15, py), at(0.15, py + 0.1)]));
        };
        match c {
            ':' => {
                dot(&mut lines, 0.45);
                dot(&mut lines, 1.45);
            }
            '.' => dot(&mut lines, 0.0),
            '-' => lines.push(Polyline::open(vec![at(0.0, 1.0), at(1.0, 1.0)])),
            c => {
                if let Some(bits) = digit_segments(c) {
                    for (i, [p, q]) in SEGMENTS.iter().enumerate() {
                        if bits & (1 << i) != 0 {
                            lines.push(Polyline::open(vec![at(p.0, p.1), at(q.0, q.1)]));
                        }
                    }
                }
            }
        }
        x += (advance(c) + GAP) * height;
    }
    lines
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Segment counts of a seven-segment display, from any datasheet:
    /// 0 → 6, 1 → 2, 2 → 5, 3 → 5, 4 → 4, 5 → 5, 6 → 6, 7 → 3, 8 → 7, 9 → 6.
    #[test]
    fn digits_light_the_usual_number_of_segments() {
        let expected = [6, 2, 5, 5, 4, 5, 6, 3, 7, 6];
        for (d, n) in expected.iter().enumerate() {
            let c = char::from_digit(d as u32, 10).unwrap();
            assert_eq!(
                text(&c.to_string(), DVec2::ZERO, 2.0).len(),
                *n,
                "digit {c}"
            );
        }
    }

    #[test]
    fn one_is_two_strokes_on_the_right_side() {
        let lines = text("1", DVec2::new(10.0, 20.0), 4.0);
        // Cell 2 wide (half the height), 4 tall: both strokes at x = 12.
        for l in &lines {
            assert!(l.points.iter().all(|p| (p.x - 12.0).abs() < 1e-12), "{l:?}");
        }
        let ys: Vec<f64> = lines
            .iter()
            .flat_map(|l| l.points.iter().map(|p| p.y))
            .collect();
        assert!(ys.contains(&24.0) && ys.contains(&20.0));
    }

    #[test]
    fn text_advances_and_stays_in_its_box() {
        let h = 3.0;
        let s = "10:42";
        let w = text_width(s, h);
        // Four digits of 1.5 and a colon of 0.45, four gaps of 0.75.
        assert!((w - (4.0 * 1.5 + 0.45 + 4.0 * 0.75)).abs() < 1e-12, "{w}");
        for l in text(s, DVec2::ZERO, h) {
            for p in &l.points {
                assert!(p.x >= 0.0 && p.x <= w + 1e-12 && p.y >= 0.0 && p.y <= h + 1e-12);
            }
        }
        assert!(text("x", DVec2::ZERO, h).is_empty());
    }
}
