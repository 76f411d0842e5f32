//! Pens for colours: a coloured job's layers are drawn each with the pen
//! of its colour, chosen by a `--pens` map (`"#c82828=2,#1414c8=3"`) or, for
//! the colours it leaves out, the lowest free stall in order of first use.
//! A device with one pen draws every colour with it, pausing for the
//! operator to change it ([`CommandKind::ChangePen`](super::CommandKind)).

use std::fmt;
use std::str::FromStr;

use super::DeviceError;
use super::profile::DeviceProfile;
use crate::colour::Rgb;

/// The `--pens` map: which pen draws which colour.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct PenMap {
    /// Colour and pen (1-based stall), in the order written.
    pub entries: Vec<(Rgb, u32)>,
}

/// A `--pens` map that is not `#rrggbb=PEN,…`.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("bad --pens entry `{entry}`: {reason} (write e.g. --pens \"#c82828=2,#1414c8=3\")")]
pub struct BadPenMap {
    /// The entry as written.
    pub entry: String,
    /// What is wrong with it.
    pub reason: String,
}

impl FromStr for PenMap {
    type Err = BadPenMap;

    fn from_str(s: &str) -> Result<PenMap, BadPenMap> {
        let mut entries: Vec<(Rgb, u32)> = Vec::new();
        for entry in s.split(',').map(str::trim).filter(|e| !e.is_empty()) {
            let bad = |reason: String| BadPenMap {
                entry: entry.to_string(),
                reason,
            };
            let (colour, pen) = entry
                .split_once('=')
                .ok_or_else(|| bad("expected COLOUR=PEN".into()))?;
            let colour: Rgb = colour
                .parse()
                .map_err(|e: crate::colour::BadColour| bad(e.to_string()))?;
            let pen: u32 = pen
                .trim()
                .parse()
                .ok()
                .filter(|&p| p >= 1)
                .ok_or_else(|| bad(format!("pen `{}` is not a number from 1", pen.trim())))?;
            if entries.iter().any(|&(c, _)| c == colour) {
                return Err(bad(format!("{colour} is given a pen twice")));
            }
            entries.push((colour, pen));
        }
        Ok(PenMap { entries })
    }
}

impl fmt::Display for PenMap {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for (i, (c, p)) in self.entries.iter().enumerate() {
            if i > 0 {
                f.write_str(",")?;
            }
            write!(f, "{c}={p}")?;
        }
        Ok(())
    }
}

impl PenMap {
    /// The pen the map gives `colour`.
    pub fn pen(&self, colour: Rgb) -> Option<u32> {
        self.entries
            .iter()
            .find(|&&(c, _)| c == colour)
            .map(|&(_, p)| p)
    }
}

/// The pen of each of `colours` (in order of first use) on `profile`: the
/// map's pen, else the lowest stall the map does not use and no earlier
/// colour took. On a device with one pen every colour gets pen 1; with
/// `swap`, a colour with no stall left gets the last stall, where the
/// operator swaps pens ([`JobOptions::swap_pens`](super::JobOptions)).
///
/// Errors, before anything is written: a map entry naming a pen the device
/// does not have ([`DeviceError::NoSuchPen`]); a colour with no stall left
/// ([`DeviceError::NoPenLeft`]) without `swap`.
pub fn assign_pens(
    colours: &[Rgb],
    map: &PenMap,
    profile: &DeviceProfile,
    swap: bool,
) -> Result<Vec<(Rgb, u32)>, DeviceError> {
    let stalls = profile.pens;
    if let Some(&(colour, pen)) = map.entries.iter().find(|&&(_, p)| p > stalls) {
        return Err(DeviceError::NoSuchPen {
            entry: format!("{colour}={pen}"),
            device: profile.model.clone(),
            pens: stalls,
        });
    }
    let mut taken: Vec<u32> = map.entries.iter().map(|&(_, p)| p).collect();
    let mut out = Vec::with_capacity(colours.len());
    for &colour in colours {
        let pen = match map.pen(colour) {
            Some(p) => p,
            None if stalls == 1 => 1,
            None => {
                let Some(free) = (1..=stalls).find(|p| !taken.contains(p)) else {
                    if swap {
                        out.push((colour, stalls));
                        continue;
                    }
                    return Err(DeviceError::NoPenLeft {
                        colour: colour.to_string(),
                        device: profile.model.clone(),
                        pens: stalls,
                        colours: colours.len(),
                    });
                };
                taken.push(free);
                free
            }
        };
        out.push((colour, pen));
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::device::DeviceRegistry;

    const RED: Rgb = Rgb::new(200, 40, 40);
    const BLUE: Rgb = Rgb::new(20, 20, 200);
    const GREEN: Rgb = Rgb::new(20, 160, 20);

    #[test]
    fn the_map_parses_and_prints() {
        let m: PenMap = "#c82828=2, #1414c8=3".parse().unwrap();
        assert_eq!(m.entries, [(RED, 2), (BLUE, 3)]);
        assert_eq!(m.to_string(), "#c82828=2,#1414c8=3");
        for bad in [
            "#c82828",
            "red=2",
            "#c82828=0",
            "#c82828=x",
            "#c82828=1,#c82828=2",
        ] {
            assert!(bad.parse::<PenMap>().is_err(), "{bad}");
        }
        assert_eq!("".parse::<PenMap>().unwrap(), PenMap::default());
    }

    #[test]
    fn mapped_colours_keep_their_pens_and_the_rest_take_free_stalls() {
        let reg = DeviceRegistry::builtin().unwrap();
        let hp = reg.get("hp7475a").unwrap();
        let m: PenMap = "#1414c8=1".parse().unwrap();
        let got = assign_pens(&[RED, BLUE, GREEN], &m, hp, false).unwrap();
        assert_eq!(got, [(RED, 2), (BLUE, 1), (GREEN, 3)]);
        let got = assign_pens(&[RED, BLUE], &PenMap::default(), hp, false).unwrap();
        assert_eq!(got, [(RED, 1), (BLUE, 2)]);
        // One pen: every colour on it.
        let grbl = reg.get("grbl-servo").unwrap();
        let got = assign_pens(&[RED, BLUE, GREEN], &PenMap::default(), grbl, false).unwrap();
        assert_eq!(got, [(RED, 1), (BLUE, 1), (GREEN, 1)]);
    }

    #[test]
    fn no_such_pen_and_no_pen_left_are_errors_naming_the_entry_or_colour() {
        let reg = DeviceRegistry::builtin().unwrap();
        let hp = reg.get("hp7470a").unwrap();
        let m: PenMap = "#c82828=7".parse().unwrap();
        let e = assign_pens(&[RED], &m, hp, false).unwrap_err().to_string();
        assert!(e.contains("#c82828=7") && e.contains("2 pens"), "{e}");
        let e = assign_pens(&[RED, BLUE, GREEN], &PenMap::default(), hp, false)
            .unwrap_err()
            .to_string();
        assert!(e.contains("#14a014") && e.contains("no pen left"), "{e}");
        // Swapping: the colours past the stalls share the last one.
        let got = assign_pens(&[RED, BLUE, GREEN], &PenMap::default(), hp, true).unwrap();
        assert_eq!(got, [(RED, 1), (BLUE, 2), (GREEN, 2)]);
    }
}
