//! Reference-image tests: every bundled deck's contact sheet, rendered by the
//! real binary, against a committed PNG in `tests/reference/`.
//!
//! * The comparison allows for small rasteriser differences between CPUs: at
//!   most 0.5 % of the pixels may differ by more than 32 levels in a channel.
//! * On failure a three-panel image (expected | differences in red | actual)
//!   is written to `target/preview-diff/DECK.png`.
//! * `OVOID_BLESS=1 cargo test --test tests preview::` rewrites the references; look
//!   at every changed image before committing it.
//! * The method is given explicitly (`--method 1974`) so that a change of the
//!   default method does not change the pictures.

use std::path::{Path, PathBuf};
use std::process::Command;

use crate::util::{decks, repo};

/// Resolution of the reference images: an A4 sheet is 397 × 561 pixels.
const DPI: &str = "48";
/// A channel differing by more than this counts the pixel as different.
const LEVELS: u8 = 32;
/// At most this fraction of the pixels may differ.
pub(crate) const FRACTION: f64 = 0.005;

pub(crate) struct Decoded {
    pub(crate) width: u32,
    pub(crate) height: u32,
    pub(crate) rgb: Vec<u8>,
}

pub(crate) fn decode(bytes: &[u8]) -> Decoded {
    let mut decoder = png::Decoder::new(std::io::Cursor::new(bytes));
    decoder.set_transformations(png::Transformations::EXPAND);
    let mut reader = decoder.read_info().expect("a PNG header");
    let mut buf = vec![0; reader.output_buffer_size().expect("a buffer size")];
    let info = reader.next_frame(&mut buf).expect("PNG image data");
    buf.truncate(info.buffer_size());
    let rgb = match info.color_type {
        png::ColorType::Rgb => buf,
        png::ColorType::Rgba => buf
            .chunks_exact(4)
            .flat_map(|p| [p[0], p[1], p[2]])
            .collect(),
        png::ColorType::Grayscale => buf.iter().flat_map(|&g| [g, g, g]).collect(),
        png::ColorType::GrayscaleAlpha => buf.chunks_exact(2).flat_map(|p| [p[0]; 3]).collect(),
        other => panic!("unexpected PNG colour type {other:?}"),
    };
    Decoded {
        width: info.width,
        height: info.height,
        rgb,
    }
}

pub(crate) fn encode(width: u32, height: u32, rgb: &[u8]) -> Vec<u8> {
    let mut out = Vec::new();
    let mut enc = png::Encoder::new(&mut out, width, height);
    enc.set_color(png::ColorType::Rgb);
    enc.set_depth(png::BitDepth::Eight);
    let mut w = enc.write_header().unwrap();
    w.write_image_data(rgb).unwrap();
    w.finish().unwrap();
    out
}

/// `target/preview-diff/`.
pub(crate) fn diff_dir() -> PathBuf {
    let tmp = PathBuf::from(env!("CARGO_TARGET_TMPDIR"));
    tmp.parent().unwrap_or(&tmp).join("preview-diff")
}

/// Run `ovoid preview` on a bundled deck at the reference resolution.
fn preview(deck: &str, out: &Path) {
    let status = Command::new(env!("CARGO_BIN_EXE_ovoid"))
        .current_dir(repo())
        .args(["-q", "preview", &format!("decks/{deck}.deck"), "--dpi", DPI])
        .args(["--method", "1974", "-o"])
        .arg(out)
        .status()
        .expect("the ovoid binary runs");
    assert!(status.success(), "ovoid preview {deck} failed: {status}");
}

/// For each pixel, whether some channel differs by more than [`LEVELS`].
pub(crate) fn differing(want: &Decoded, got: &Decoded) -> Vec<bool> {
    want.rgb
        .chunks_exact(3)
        .zip(got.rgb.chunks_exact(3))
        .map(|(a, b)| a.iter().zip(b).any(|(x, y)| x.abs_diff(*y) > LEVELS))
        .collect()
}

/// Expected | differences | actual, side by side.
pub(crate) fn diff_panel(want: &Decoded, got: &Decoded, differs: &[bool]) -> Vec<u8> {
    let (w, h) = (want.width as usize, want.height as usize);
    let mut out = Vec::with_capacity(w * 3 * h * 3);
    for y in 0..h {
        let row = y * w * 3..(y + 1) * w * 3;
        out.extend_from_slice(&want.rgb[row.clone()]);
        for x in 0..w {
            let i = y * w + x;
            if differs[i] {
                out.extend_from_slice(&[230, 0, 0]);
            } else {
                // The expected image, faded.
                let p = &want.rgb[i * 3..i * 3 + 3];
                out.extend(p.iter().map(|&c| 255 - (255 - c) / 4));
            }
        }
        out.extend_from_slice(&got.rgb[row]);
    }
    out
}

fn check_reference(deck: &str) {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join(format!("{deck}.png"));
    preview(deck, &out);
    let bytes = std::fs::read(&out).expect("the preview was written");
    let reference = repo().join("tests/reference").join(format!("{deck}.png"));
    if std::env::var_os("OVOID_BLESS").is_some_and(|v| v == "1") {
        std::fs::create_dir_all(reference.parent().unwrap()).unwrap();
        std::fs::write(&reference, &bytes).unwrap();
        eprintln!("blessed {}", reference.display());
        return;
    }
    let got = decode(&bytes);
    // A4 at 48 dpi, by hand: 210 / 25.4 × 48 = 396.85 → 397, 297 / 25.4 × 48 = 561.26 → 561.
    assert_eq!((got.width, got.height), (397, 561), "{deck}: A4 at 48 dpi");
    let want_bytes = std::fs::read(&reference).unwrap_or_else(|e| {
        panic!(
            "{}: {e}; run `OVOID_BLESS=1 cargo test --test tests preview::` to create it",
            reference.display()
        )
    });
    let want = decode(&want_bytes);
    assert_eq!(
        (got.width, got.height),
        (want.width, want.height),
        "{deck}: image size differs from the reference"
    );
    let differs = differing(&want, &got);
    let count = differs.iter().filter(|&&d| d).count();
    let allowed = (FRACTION * differs.len() as f64) as usize;
    if count > allowed {
        let dir = diff_dir();
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join(format!("{deck}.png"));
        let panel = diff_panel(&want, &got, &differs);
        std::fs::write(&path, encode(want.width * 3, want.height, &panel)).unwrap();
        panic!(
            "{deck}: {count} pixels differ from {} (at most {allowed} may); see {} \
             (expected | differences | actual); if the change is intended, \
             rerun with OVOID_BLESS=1 and commit the new reference",
            reference.display(),
            path.display()
        );
    }
    // The picture is not blank: some pixels are dark (the figure's lines).
    let dark = got.rgb.chunks_exact(3).filter(|p| p[0] < 128).count();
    assert!(dark > 100, "{deck}: only {dark} dark pixels");
}

#[test]
fn all_actions() {
    check_reference("all_actions");
}

#[test]
fn bow() {
    check_reference("bow");
}

#[test]
fn dog_trot() {
    check_reference("dog_trot");
}

#[test]
fn dog_colour() {
    check_reference("dog_colour");
}

#[test]
fn jump() {
    check_reference("jump");
}

#[test]
fn throw() {
    check_reference("throw");
}

#[test]
fn walk() {
    check_reference("walk");
}

#[test]
fn walk2() {
    check_reference("walk2");
}

#[test]
fn wave() {
    check_reference("wave");
}

#[test]
fn wave_colour() {
    check_reference("wave_colour");
}

/// Every deck in `decks/` has a reference (and a test above); none is left out.
#[test]
fn every_bundled_deck_has_a_reference() {
    let tested = [
        "all_actions",
        "bow",
        "dog_colour",
        "dog_trot",
        "jump",
        "throw",
        "walk",
        "walk2",
        "wave",
        "wave_colour",
    ];
    let decks: Vec<String> = decks()
        .iter()
        .filter_map(|p| p.file_stem().map(|s| s.to_string_lossy().into_owned()))
        .collect();
    assert_eq!(
        decks, tested,
        "add a test and a reference for each new deck"
    );
    if std::env::var_os("OVOID_BLESS").is_none() {
        for d in tested {
            let r = repo().join("tests/reference").join(format!("{d}.png"));
            assert!(r.is_file(), "{} is missing", r.display());
        }
    }
    // The guide shows every deck, with a picture scripts/guide-images.sh made.
    let guide = std::fs::read_to_string(repo().join("docs/guide.md")).unwrap();
    for d in tested {
        let image = format!("images/{d}.png");
        assert!(
            guide.contains(&image),
            "docs/guide.md does not show {image}"
        );
        let path = repo().join("docs").join(&image);
        let size = std::fs::metadata(&path).map(|m| m.len()).unwrap_or(0);
        assert!(
            size > 0 && size <= 150 * 1024,
            "{}: {size} bytes; run scripts/guide-images.sh",
            path.display()
        );
    }
}

/// The comparator itself: identical images pass, a changed block is counted.
#[test]
fn comparator_counts_changed_pixels() {
    let img = |v: u8| Decoded {
        width: 10,
        height: 10,
        rgb: vec![v; 300],
    };
    let (a, mut b) = (img(255), img(255));
    for i in 0..5 {
        b.rgb[i * 3] = 200; // 55 levels off in red: counts
    }
    b.rgb[30] = 240; // 15 levels off: within tolerance
    let differs = differing(&a, &b);
    assert_eq!(differs.iter().filter(|&&d| d).count(), 5);
    let panel = diff_panel(&a, &b, &differs);
    assert_eq!(panel.len(), 3 * 300);
    let round = decode(&encode(30, 10, &panel));
    assert_eq!((round.width, round.height), (30, 10));
}
