//! Fuzz the device-profile loader: any text gives a validated profile or an
//! error with its location, never a panic.

#![no_main]

use libfuzzer_sys::fuzz_target;

use ovoid::device::DeviceProfile;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    match DeviceProfile::from_toml(text, "fuzz.toml") {
        Ok(p) => assert!(p.unit_mm > 0.0 && p.unit_mm.is_finite(), "unit {}", p.unit_mm),
        Err(e) => {
            let _ = e.to_string();
        }
    }
});
