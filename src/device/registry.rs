//! The device registry: built-in profiles (embedded from `devices/*.toml`)
//! plus any found in a user directory (`--devices DIR`), which override
//! built-ins of the same name.

use std::path::Path;

use super::{DeviceError, DeviceProfile};
use crate::suggest::edit_distance;

/// The profiles shipped with ovoid, as (file name, text).
pub const BUILTIN: &[(&str, &str)] = &[
    ("hp7470a.toml", include_str!("../../devices/hp7470a.toml")),
    ("hp7475a.toml", include_str!("../../devices/hp7475a.toml")),
    ("hp7440a.toml", include_str!("../../devices/hp7440a.toml")),
    ("hp7550a.toml", include_str!("../../devices/hp7550a.toml")),
    (
        "roland-dxy1300.toml",
        include_str!("../../devices/roland-dxy1300.toml"),
    ),
    (
        "grbl-servo.toml",
        include_str!("../../devices/grbl-servo.toml"),
    ),
    ("grbl-z.toml", include_str!("../../devices/grbl-z.toml")),
    (
        "marlin-servo.toml",
        include_str!("../../devices/marlin-servo.toml"),
    ),
];

/// A set of device profiles by name.
#[derive(Debug, Clone, Default)]
pub struct DeviceRegistry {
    profiles: Vec<(String, DeviceProfile)>,
}

impl DeviceRegistry {
    /// The built-in profiles.
    pub fn builtin() -> Result<Self, DeviceError> {
        let mut reg = DeviceRegistry::default();
        for (file, text) in BUILTIN {
            let p = DeviceProfile::from_toml(text, &format!("<builtin>/devices/{file}"))?;
            reg.insert(p);
        }
        Ok(reg)
    }

    /// The built-in profiles plus every `*.toml` in `dir` (sorted by file
    /// name); a profile in `dir` replaces a built-in of the same name.
    pub fn with_dir(dir: impl AsRef<Path>) -> Result<Self, DeviceError> {
        let dir = dir.as_ref();
        let mut reg = Self::builtin()?;
        let io = |source| DeviceError::Io {
            path: dir.display().to_string(),
            source,
        };
        let mut files = Vec::new();
        for entry in std::fs::read_dir(dir).map_err(io)? {
            let path = entry.map_err(io)?.path();
            if path.extension().is_some_and(|e| e == "toml") {
                files.push(path);
            }
        }
        files.sort();
        for path in files {
            let text = std::fs::read_to_string(&path).map_err(|source| DeviceError::Io {
                path: path.display().to_string(),
                source,
            })?;
            let p = DeviceProfile::from_toml(&text, &path.display().to_string())?;
            reg.insert(p);
        }
        Ok(reg)
    }

    /// Add a profile, replacing one of the same name.
    pub fn insert(&mut self, profile: DeviceProfile) {
        match self.profiles.iter_mut().find(|(n, _)| *n == profile.name) {
            Some(slot) => slot.1 = profile,
            None => self.profiles.push((profile.name.clone(), profile)),
        }
    }

    /// The profile called `name` (case-insensitive). An unknown name gets
    /// the nearest known one as a suggestion.
    pub fn get(&self, name: &str) -> Result<&DeviceProfile, DeviceError> {
        if let Some((_, p)) = self
            .profiles
            .iter()
            .find(|(n, _)| n.eq_ignore_ascii_case(name))
        {
            return Ok(p);
        }
        let lower = name.to_ascii_lowercase();
        let suggestion = self
            .profiles
            .iter()
            .map(|(n, _)| (edit_distance(&lower, n), n))
            .filter(|(d, n)| *d <= (n.len() / 2).max(2) || n.contains(&lower))
            .min()
            .map(|(_, n)| n.clone());
        Err(DeviceError::UnknownDevice {
            name: name.to_string(),
            suggestion,
            known: self.names(),
        })
    }

    /// Every profile name, in registry order.
    pub fn names(&self) -> Vec<String> {
        self.profiles.iter().map(|(n, _)| n.clone()).collect()
    }

    /// Every profile, in registry order.
    pub fn iter(&self) -> impl Iterator<Item = &DeviceProfile> {
        self.profiles.iter().map(|(_, p)| p)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unknown_name_suggests_nearest() {
        let reg = DeviceRegistry::builtin().unwrap();
        let err = reg.get("hp7457a").unwrap_err().to_string();
        assert!(err.contains("did you mean 'hp7475a'"), "{err}");
        assert!(reg.get("HP7475A").is_ok());
    }
}
