//! The built-in device profiles.

use std::sync::OnceLock;

use ovoid::device::{DeviceProfile, DeviceRegistry};

/// The registry of built-in profiles (loaded once).
pub fn registry() -> &'static DeviceRegistry {
    static REGISTRY: OnceLock<DeviceRegistry> = OnceLock::new();
    REGISTRY.get_or_init(|| DeviceRegistry::builtin().expect("built-in profiles"))
}

/// The built-in profile `name`.
pub fn profile(name: &str) -> DeviceProfile {
    registry().get(name).expect("profile").clone()
}
