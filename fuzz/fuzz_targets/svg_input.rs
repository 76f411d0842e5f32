//! Fuzz the SVG reader behind `ovoid optimize`: any text gives a sheet of
//! finite polylines or an error, never a panic.

#![no_main]

use libfuzzer_sys::fuzz_target;

use ovoid::input::read_svg_str;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    match read_svg_str(text, 0.05, "fuzz.svg") {
        Ok(sheet) => {
            for line in sheet.lines() {
                assert!(line.points.iter().all(|p| p.is_finite()), "non-finite point");
            }
        }
        Err(e) => {
            let _ = e.to_string();
        }
    }
});
