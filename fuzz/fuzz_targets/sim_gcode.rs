//! Fuzz the simulated Grbl and Marlin plotters: any bytes give a report
//! (`error:N`, `ALARM:N`, Marlin errors, a finite plot time), never a panic
//! or a hang.

#![no_main]

use libfuzzer_sys::fuzz_target;
use std::sync::OnceLock;

use ovoid::device::{DeviceRegistry, Protocol};
use ovoid::sim::simulate;

static REGISTRY: OnceLock<DeviceRegistry> = OnceLock::new();

fuzz_target!(|data: &[u8]| {
    let reg = REGISTRY.get_or_init(|| DeviceRegistry::builtin().expect("built-in profiles load"));
    for profile in reg.iter().filter(|p| p.protocol() == Protocol::Gcode) {
        let r = simulate(data, profile);
        assert!(
            r.time_s.is_finite() && r.time_s >= 0.0,
            "plot time {}",
            r.time_s
        );
        for m in &r.messages {
            let _ = m.to_string();
        }
    }
});
