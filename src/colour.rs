//! Line colours: an ellipsoid's `colour` card, a layer's stroke, a pen.
//!
//! A colour is written `#rrggbb` everywhere ovoid shows one (the frame
//! dump, SVG strokes, `check`, pen prompts) and read back in that form
//! (`--pens "#c82828=2"`).

use std::fmt;
use std::str::FromStr;

/// A colour as red, green and blue, each 0–255.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default, PartialOrd, Ord)]
pub struct Rgb {
    /// Red, 0–255.
    pub r: u8,
    /// Green, 0–255.
    pub g: u8,
    /// Blue, 0–255.
    pub b: u8,
}

impl Rgb {
    /// Black, every line's colour unless a `colour` card says otherwise.
    pub const BLACK: Rgb = Rgb { r: 0, g: 0, b: 0 };

    /// The colour with these components.
    pub const fn new(r: u8, g: u8, b: u8) -> Rgb {
        Rgb { r, g, b }
    }
}

impl fmt::Display for Rgb {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "#{:02x}{:02x}{:02x}", self.r, self.g, self.b)
    }
}

/// The colours of a job in order of first use: the first colour seen is
/// number 1 (the first pen), the next new one number 2, and so on. A job's
/// frames are seen in order, each frame's ellipsoids in definition order.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Palette {
    colours: Vec<Rgb>,
}

impl Palette {
    /// An empty palette.
    pub fn new() -> Palette {
        Palette::default()
    }

    /// The 1-based number of `colour`, numbering it next if it is new.
    pub fn see(&mut self, colour: Rgb) -> usize {
        match self.number(colour) {
            Some(n) => n,
            None => {
                self.colours.push(colour);
                self.colours.len()
            }
        }
    }

    /// The 1-based number of `colour`, if it has been seen.
    pub fn number(&self, colour: Rgb) -> Option<usize> {
        self.colours
            .iter()
            .position(|&c| c == colour)
            .map(|i| i + 1)
    }

    /// The colours, in order of first use.
    pub fn colours(&self) -> &[Rgb] {
        &self.colours
    }

    /// How many colours have been seen.
    pub fn len(&self) -> usize {
        self.colours.len()
    }

    /// Whether none has.
    pub fn is_empty(&self) -> bool {
        self.colours.is_empty()
    }
}

/// A colour that is not written `#rrggbb`.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("`{0}` is not a colour: expected #rrggbb (six hexadecimal digits, e.g. #c82828)")]
pub struct BadColour(pub String);

impl FromStr for Rgb {
    type Err = BadColour;

    /// `#rrggbb` (the `#` may be left out; hex digits in any case).
    fn from_str(s: &str) -> Result<Rgb, BadColour> {
        let t = s.trim();
        let hex = t.strip_prefix('#').unwrap_or(t);
        let bad = || BadColour(s.to_string());
        if hex.len() != 6 || !hex.bytes().all(|b| b.is_ascii_hexdigit()) {
            return Err(bad());
        }
        let part = |i: usize| u8::from_str_radix(&hex[i..i + 2], 16).map_err(|_| bad());
        Ok(Rgb::new(part(0)?, part(2)?, part(4)?))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn written_and_read_as_hex() {
        let c = Rgb::new(200, 40, 40);
        assert_eq!(c.to_string(), "#c82828");
        assert_eq!("#c82828".parse::<Rgb>(), Ok(c));
        assert_eq!("C82828".parse::<Rgb>(), Ok(c));
        assert_eq!(Rgb::default(), Rgb::BLACK);
        assert_eq!(Rgb::BLACK.to_string(), "#000000");
        let mut p = Palette::new();
        let (red, blue) = (Rgb::new(200, 40, 40), Rgb::new(20, 20, 200));
        assert_eq!([p.see(blue), p.see(red), p.see(blue)], [1, 2, 1]);
        assert_eq!(p.colours(), [blue, red]);
        assert_eq!(p.number(Rgb::BLACK), None);
        for bad in ["", "#c8282", "#c828289", "red", "#gg0000", "#+12345"] {
            assert!(bad.parse::<Rgb>().is_err(), "{bad}");
        }
    }
}
