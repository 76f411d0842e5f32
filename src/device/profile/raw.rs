//! The profile TOML as written: the file's shape, read by serde (unknown
//! keys refused), checked and converted once into the typed
//! [`DeviceProfile`]; and the typed profile written back in this shape
//! (`ovoid devices show`).

use serde::{Deserialize, Serialize};

use super::{
    DeviceProfile, Dialect, FlowControl, GcodePen, GrblMachine, GrblPen, HPGL_MAX, Handshake,
    HpglMachine, Machine, MarlinMachine, Motion, PaperSpec, Protocol, Rotation, Serial, ServoPen,
    SolenoidPen, SpindlePen, ZPen, device_to_sheet,
};
use crate::device::DeviceError;

/// `[pen]`: how the pen is raised and lowered, tagged by `mode`.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(tag = "mode", rename_all = "kebab-case", deny_unknown_fields)]
enum RawPen {
    Hpgl {
        down_delay_s: f64,
        up_delay_s: f64,
        pen_change_s: f64,
    },
    Spindle {
        down_s: f64,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        up_s: Option<f64>,
        down_delay_s: f64,
        up_delay_s: f64,
    },
    Z {
        down_z: f64,
        up_z: f64,
        z_feed_mm_min: f64,
        down_delay_s: f64,
        up_delay_s: f64,
    },
    M280 {
        servo: u32,
        down_angle: f64,
        up_angle: f64,
        down_delay_s: f64,
        up_delay_s: f64,
    },
}

impl RawPen {
    fn down_delay_s(&self) -> f64 {
        match self {
            RawPen::Hpgl { down_delay_s, .. }
            | RawPen::Spindle { down_delay_s, .. }
            | RawPen::Z { down_delay_s, .. }
            | RawPen::M280 { down_delay_s, .. } => *down_delay_s,
        }
    }

    fn up_delay_s(&self) -> f64 {
        match self {
            RawPen::Hpgl { up_delay_s, .. }
            | RawPen::Spindle { up_delay_s, .. }
            | RawPen::Z { up_delay_s, .. }
            | RawPen::M280 { up_delay_s, .. } => *up_delay_s,
        }
    }

    /// The pen as a G-code pen; `None` for the HP-GL solenoid.
    fn gcode_pen(&self) -> Option<GcodePen> {
        Some(match *self {
            RawPen::Hpgl { .. } => return None,
            RawPen::Spindle {
                down_s,
                up_s,
                down_delay_s,
                up_delay_s,
            } => GcodePen::Spindle(SpindlePen {
                down_s,
                up_s,
                down_delay_s,
                up_delay_s,
            }),
            RawPen::Z {
                down_z,
                up_z,
                z_feed_mm_min,
                down_delay_s,
                up_delay_s,
            } => GcodePen::Z(ZPen {
                down_z,
                up_z,
                z_feed_mm_min,
                down_delay_s,
                up_delay_s,
            }),
            RawPen::M280 {
                servo,
                down_angle,
                up_angle,
                down_delay_s,
                up_delay_s,
            } => GcodePen::M280(ServoPen {
                servo,
                down_angle,
                up_angle,
                down_delay_s,
                up_delay_s,
            }),
        })
    }

    /// The `[pen]` table of a machine.
    fn of(machine: &Machine) -> Self {
        match machine {
            Machine::Hpgl(HpglMachine {
                pen, pen_change_s, ..
            }) => RawPen::Hpgl {
                down_delay_s: pen.down_delay_s,
                up_delay_s: pen.up_delay_s,
                pen_change_s: *pen_change_s,
            },
            Machine::Grbl(m) => Self::of_gcode(m.pen.into()),
            Machine::Marlin(m) => Self::of_gcode(m.pen),
        }
    }

    fn of_gcode(pen: GcodePen) -> Self {
        match pen {
            GcodePen::Spindle(p) => RawPen::Spindle {
                down_s: p.down_s,
                up_s: p.up_s,
                down_delay_s: p.down_delay_s,
                up_delay_s: p.up_delay_s,
            },
            GcodePen::Z(p) => RawPen::Z {
                down_z: p.down_z,
                up_z: p.up_z,
                z_feed_mm_min: p.z_feed_mm_min,
                down_delay_s: p.down_delay_s,
                up_delay_s: p.up_delay_s,
            },
            GcodePen::M280(p) => RawPen::M280 {
                servo: p.servo,
                down_angle: p.down_angle,
                up_angle: p.up_angle,
                down_delay_s: p.down_delay_s,
                up_delay_s: p.up_delay_s,
            },
        }
    }
}

/// `[[paper]]`, with `rotation` in degrees.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
struct RawPaper {
    name: String,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    aliases: Vec<String>,
    width_mm: f64,
    height_mm: f64,
    x_range: [f64; 2],
    y_range: [f64; 2],
    origin_mm: [f64; 2],
    #[serde(default)]
    rotation: u16,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    start: Vec<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    park: Option<[f64; 2]>,
    #[serde(default, skip_serializing_if = "String::is_empty")]
    notes: String,
}

impl RawPaper {
    fn is_named(&self, name: &str) -> bool {
        self.name.eq_ignore_ascii_case(name)
            || self.aliases.iter().any(|a| a.eq_ignore_ascii_case(name))
    }

    fn of(p: &PaperSpec) -> Self {
        RawPaper {
            name: p.name.clone(),
            aliases: p.aliases.clone(),
            width_mm: p.width_mm,
            height_mm: p.height_mm,
            x_range: p.x_range,
            y_range: p.y_range,
            origin_mm: p.origin_mm,
            rotation: p.rotation.degrees(),
            start: p.start.clone(),
            park: p.park,
            notes: p.notes.clone(),
        }
    }
}

/// The whole profile file.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub(super) struct RawProfile {
    name: String,
    model: String,
    #[serde(default, skip_serializing_if = "String::is_empty")]
    notes: String,
    protocol: Protocol,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    dialect: Option<Dialect>,
    unit_mm: f64,
    /// Decimal places of G-code numbers (ignored for HP-GL).
    #[serde(default = "default_decimals")]
    decimals: u32,
    pens: u32,
    #[serde(default)]
    sheet_feeder: bool,
    pen: RawPen,
    motion: Motion,
    serial: Serial,
    #[serde(default)]
    start: Vec<String>,
    #[serde(default)]
    end: Vec<String>,
    #[serde(rename = "paper")]
    papers: Vec<RawPaper>,
}

fn default_decimals() -> u32 {
    3
}

impl RawProfile {
    /// Check the values against each other and convert; `file` names the
    /// source in messages.
    pub(super) fn into_profile(self, file: &str) -> Result<DeviceProfile, DeviceError> {
        let (machine, papers) = self.validate(file)?;
        Ok(DeviceProfile {
            name: self.name,
            model: self.model,
            notes: self.notes,
            machine,
            unit_mm: self.unit_mm,
            pens: self.pens,
            sheet_feeder: self.sheet_feeder,
            motion: self.motion,
            serial: self.serial,
            start: self.start,
            end: self.end,
            papers,
        })
    }

    /// The file form of a typed profile.
    pub(super) fn from_profile(p: &DeviceProfile) -> Self {
        let decimals = match &p.machine {
            Machine::Hpgl(HpglMachine {
                decimals_as_written,
                ..
            }) => *decimals_as_written,
            Machine::Grbl(GrblMachine { decimals, .. })
            | Machine::Marlin(MarlinMachine { decimals, .. }) => *decimals,
        };
        RawProfile {
            name: p.name.clone(),
            model: p.model.clone(),
            notes: p.notes.clone(),
            protocol: p.protocol(),
            dialect: p.dialect(),
            unit_mm: p.unit_mm,
            decimals,
            pens: p.pens,
            sheet_feeder: p.sheet_feeder,
            pen: RawPen::of(&p.machine),
            motion: p.motion.clone(),
            serial: p.serial.clone(),
            start: p.start.clone(),
            end: p.end.clone(),
            papers: p.papers.iter().map(RawPaper::of).collect(),
        }
    }

    /// Check that the values agree with each other, building the machine
    /// and the papers on the way.
    fn validate(&self, file: &str) -> Result<(Machine, Vec<PaperSpec>), DeviceError> {
        let bad = |message: String| DeviceError::Invalid {
            file: file.to_string(),
            device: self.name.clone(),
            message,
        };
        if self.name.is_empty()
            || !self
                .name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_')
        {
            return Err(bad(
                "name must be non-empty ASCII letters, digits, '-' or '_'".into(),
            ));
        }
        if !(self.unit_mm.is_finite() && self.unit_mm > 0.0) {
            return Err(bad(format!("unit_mm must be > 0, got {}", self.unit_mm)));
        }
        if self.pens == 0 {
            return Err(bad("pens must be at least 1".into()));
        }
        let machine = match (self.protocol, self.dialect) {
            (Protocol::Hpgl, Some(_)) => {
                return Err(bad("HP-GL profiles take no dialect".into()));
            }
            (Protocol::Hpgl, None) => match self.pen {
                RawPen::Hpgl {
                    down_delay_s,
                    up_delay_s,
                    pen_change_s,
                } => Machine::Hpgl(HpglMachine {
                    pen: SolenoidPen {
                        down_delay_s,
                        up_delay_s,
                    },
                    pen_change_s,
                    decimals_as_written: self.decimals,
                }),
                _ => return Err(bad("HP-GL profiles need pen mode 'hpgl'".into())),
            },
            (Protocol::Gcode, None) => {
                return Err(bad("G-code profiles need dialect 'grbl' or 'marlin'".into()));
            }
            (Protocol::Gcode, Some(dialect)) => {
                let Some(pen) = self.pen.gcode_pen() else {
                    return Err(bad(
                        "G-code profiles need pen mode 'spindle', 'z' or 'm280'".into(),
                    ));
                };
                let decimals = self.decimals;
                match (dialect, pen) {
                    (Dialect::Marlin, pen) => Machine::Marlin(MarlinMachine { pen, decimals }),
                    (Dialect::Grbl, GcodePen::Spindle(s)) => Machine::Grbl(GrblMachine {
                        pen: GrblPen::Spindle(s),
                        decimals,
                    }),
                    (Dialect::Grbl, GcodePen::Z(z)) => Machine::Grbl(GrblMachine {
                        pen: GrblPen::Z(z),
                        decimals,
                    }),
                    (Dialect::Grbl, GcodePen::M280(_)) => {
                        return Err(bad("Grbl has no M280; use pen mode 'spindle' or 'z'".into()));
                    }
                }
            }
        };
        if self.protocol == Protocol::Gcode && (self.decimals == 0 || self.decimals > 6) {
            return Err(bad(format!(
                "decimals must be 1..=6, got {}",
                self.decimals
            )));
        }
        let pos = |v: f64| v.is_finite() && v > 0.0;
        let nonneg = |v: f64| v.is_finite() && v >= 0.0;
        if !(nonneg(self.pen.down_delay_s()) && nonneg(self.pen.up_delay_s())) {
            return Err(bad("pen delays must be finite and >= 0".into()));
        }
        match &self.pen {
            RawPen::Hpgl { pen_change_s, .. } if !nonneg(*pen_change_s) => {
                return Err(bad("pen_change_s must be >= 0".into()));
            }
            RawPen::Spindle { down_s, up_s, .. }
                if !(pos(*down_s) && up_s.is_none_or(|u| nonneg(u) && u != *down_s)) =>
            {
                return Err(bad(
                    "spindle pen: down_s must be > 0 and differ from up_s".into()
                ));
            }
            RawPen::Z {
                down_z,
                up_z,
                z_feed_mm_min,
                ..
            } if !(down_z.is_finite()
                && up_z.is_finite()
                && up_z > down_z
                && pos(*z_feed_mm_min)) =>
            {
                return Err(bad(
                    "z pen: up_z must be above down_z and z_feed_mm_min > 0".into(),
                ));
            }
            RawPen::M280 {
                down_angle,
                up_angle,
                ..
            } if !((0.0..=180.0).contains(down_angle)
                && (0.0..=180.0).contains(up_angle)
                && down_angle != up_angle) =>
            {
                return Err(bad("m280 pen: angles must be 0..=180 and differ".into()));
            }
            _ => {}
        }
        let m = &self.motion;
        for (what, v) in [
            ("draw_speed_mm_s", m.draw_speed_mm_s),
            ("travel_speed_mm_s", m.travel_speed_mm_s),
            ("draw_accel_mm_s2", m.draw_accel_mm_s2),
            ("travel_accel_mm_s2", m.travel_accel_mm_s2),
        ] {
            if !pos(v) {
                return Err(bad(format!("{what} must be > 0, got {v}")));
            }
        }
        if m.planner_blocks == Some(0) {
            return Err(bad("planner_blocks must be at least 1".into()));
        }
        if !nonneg(m.junction_deviation_mm) {
            return Err(bad("junction_deviation_mm must be >= 0".into()));
        }
        let s = &self.serial;
        const BAUDS: [u32; 13] = [
            300, 600, 1200, 2400, 4800, 9600, 19200, 38400, 57600, 115200, 230400, 250000, 500000,
        ];
        if !BAUDS.contains(&s.baud) {
            return Err(bad(format!("baud {} is not a standard rate", s.baud)));
        }
        if !(s.data_bits == 7 || s.data_bits == 8) || !(s.stop_bits == 1 || s.stop_bits == 2) {
            return Err(bad("data_bits must be 7 or 8 and stop_bits 1 or 2".into()));
        }
        if !(32..=1 << 20).contains(&s.buffer_bytes) {
            return Err(bad(format!(
                "buffer_bytes must be 32..=1048576, got {}",
                s.buffer_bytes
            )));
        }
        // The handshake is the link's default: it must be the language's,
        // and the port's flow control must be the one it works with (a
        // hardwire says so: it needs the DTR/CTS cable).
        let flow = match (self.protocol, s.handshake) {
            (Protocol::Hpgl, Handshake::XonXoff) => Some(FlowControl::Software),
            (Protocol::Hpgl, Handshake::Hardwire) => Some(FlowControl::Hardware),
            (Protocol::Hpgl, Handshake::Query | Handshake::EnqAck) => Some(FlowControl::None),
            (Protocol::Gcode, Handshake::CharCount) if self.dialect == Some(Dialect::Grbl) => None,
            (Protocol::Gcode, Handshake::SendResponse) if self.dialect == Some(Dialect::Marlin) => {
                None
            }
            (_, h) => {
                let fits = match (self.protocol, self.dialect) {
                    (Protocol::Hpgl, _) => "query, xon-xoff, enq-ack or hardwire",
                    (_, Some(Dialect::Grbl)) => "char-count",
                    _ => "send-response",
                };
                return Err(bad(format!(
                    "serial.handshake '{}' is not one this device speaks (use {fits})",
                    h.name()
                )));
            }
        };
        if let Some(want) = flow.filter(|f| *f != s.flow_control) {
            return Err(bad(format!(
                "serial.handshake '{}' works with flow_control '{}', not '{}'",
                s.handshake.name(),
                want.name(),
                s.flow_control.name()
            )));
        }
        match (self.protocol, s.max_line_bytes) {
            (Protocol::Gcode, None) => {
                return Err(bad("G-code profiles need serial.max_line_bytes".into()));
            }
            (Protocol::Gcode, Some(n)) if !(40..=s.buffer_bytes.max(40)).contains(&n) => {
                return Err(bad(format!(
                    "max_line_bytes must be 40..=buffer_bytes, got {n}"
                )));
            }
            _ => {}
        }
        if self.papers.is_empty() {
            return Err(bad("at least one [[paper]] is needed".into()));
        }
        let mut papers = Vec::with_capacity(self.papers.len());
        for (i, p) in self.papers.iter().enumerate() {
            if self.papers[..i]
                .iter()
                .any(|q| q.is_named(&p.name) || p.aliases.iter().any(|a| q.is_named(a)))
            {
                return Err(bad(format!("paper '{}' is named twice", p.name)));
            }
            papers.push(
                self.validate_paper(p)
                    .map_err(|m| bad(format!("paper '{}': {m}", p.name)))?,
            );
        }
        match self.protocol {
            Protocol::Hpgl => {
                for line in self
                    .start
                    .iter()
                    .chain(&self.end)
                    .chain(self.papers.iter().flat_map(|p| &p.start))
                {
                    if line.len() > s.buffer_bytes || !line.ends_with(';') {
                        return Err(bad(format!(
                            "HP-GL instruction '{line}' must end with ';' and fit the buffer"
                        )));
                    }
                }
            }
            Protocol::Gcode => {
                let max = s.max_line_bytes.unwrap_or(80);
                for line in self
                    .start
                    .iter()
                    .chain(&self.end)
                    .chain(self.papers.iter().flat_map(|p| &p.start))
                {
                    if line.len() + 1 > max || line.contains('\n') {
                        return Err(bad(format!(
                            "G-code line '{line}' is longer than {max} bytes or holds a newline"
                        )));
                    }
                }
            }
        }
        Ok((machine, papers))
    }

    /// Check one paper and convert it.
    fn validate_paper(&self, p: &RawPaper) -> Result<PaperSpec, String> {
        if !(p.width_mm.is_finite()
            && p.width_mm > 0.0
            && p.height_mm.is_finite()
            && p.height_mm > 0.0)
        {
            return Err("width_mm and height_mm must be > 0".into());
        }
        let [x0, x1] = p.x_range;
        let [y0, y1] = p.y_range;
        if !(x0.is_finite()
            && x1.is_finite()
            && y0.is_finite()
            && y1.is_finite()
            && x0 < x1
            && y0 < y1)
        {
            return Err("x_range and y_range must be finite [min, max] with min < max".into());
        }
        let Some(rotation) = Rotation::from_degrees(p.rotation) else {
            return Err(format!(
                "rotation must be 0, 90, 180 or 270, got {}",
                p.rotation
            ));
        };
        if self.protocol == Protocol::Hpgl {
            let int = |v: f64| v.fract() == 0.0 && v.abs() <= HPGL_MAX;
            if !(int(x0) && int(x1) && int(y0) && int(y1)) {
                return Err("HP-GL clip ranges must be integers within -32767..=32767".into());
            }
        }
        if let (Some(tx), Some(ty)) = (self.motion.travel_x, self.motion.travel_y) {
            if x0 < tx[0] || x1 > tx[1] || y0 < ty[0] || y1 > ty[1] {
                return Err("clip range exceeds the machine travel".into());
            }
        } else if self.protocol == Protocol::Gcode {
            return Err("G-code profiles need motion.travel_x and motion.travel_y".into());
        }
        let paper = PaperSpec {
            name: p.name.clone(),
            aliases: p.aliases.clone(),
            width_mm: p.width_mm,
            height_mm: p.height_mm,
            x_range: p.x_range,
            y_range: p.y_range,
            origin_mm: p.origin_mm,
            rotation,
            start: p.start.clone(),
            park: p.park,
            notes: p.notes.clone(),
        };
        // The clip rectangle, carried onto the sheet, must lie on the sheet.
        let corners = [[x0, y0], [x1, y0], [x0, y1], [x1, y1]];
        let tol = 0.01;
        for c in corners {
            let q = device_to_sheet(&paper, self.unit_mm, c);
            if q[0] < -tol || q[1] < -tol || q[0] > p.width_mm + tol || q[1] > p.height_mm + tol {
                return Err(format!(
                    "hard-clip corner ({}, {}) lies at ({:.2}, {:.2}) mm, off the {}x{} mm sheet",
                    c[0], c[1], q[0], q[1], p.width_mm, p.height_mm
                ));
            }
        }
        if let Some(k) = p.park
            && (k[0] < x0 || k[0] > x1 || k[1] < y0 || k[1] > y1)
        {
            return Err("park position lies outside the clip range".into());
        }
        Ok(paper)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::device::registry::BUILTIN;

    const GRBL: &str = include_str!("../../../devices/grbl-servo.toml");
    const MARLIN: &str = include_str!("../../../devices/marlin-servo.toml");
    const HP: &str = include_str!("../../../devices/hp7475a.toml");

    fn message(text: &str) -> String {
        match DeviceProfile::from_toml(text, "t.toml") {
            Err(DeviceError::Invalid { message, .. }) => message,
            other => panic!("expected an invalid profile, got {other:?}"),
        }
    }

    #[test]
    fn every_language_and_pen_combination_gives_its_machine_or_message() {
        let hpgl_pen =
            "[pen]\nmode = \"hpgl\"\ndown_delay_s = 0.05\nup_delay_s = 0.05\npen_change_s = 2.0\n";
        let m280 = "[pen]\nmode = \"m280\"\nservo = 0\ndown_angle = 30.0\nup_angle = 90.0\ndown_delay_s = 0.2\nup_delay_s = 0.2\n";
        let z = "[pen]\nmode = \"z\"\ndown_z = 0.0\nup_z = 3.0\nz_feed_mm_min = 1000.0\ndown_delay_s = 0.0\nup_delay_s = 0.0\n";
        let swap_pen = |text: &str, pen: &str| {
            let a = text.find("[pen]").unwrap();
            let b = text.find("[motion]").unwrap();
            format!("{}{pen}\n{}", &text[..a], &text[b..])
        };
        let cases = [
            (
                HP.replacen("pens = 6", "pens = 6\ndialect = \"grbl\"", 1),
                "HP-GL profiles take no dialect",
            ),
            (swap_pen(HP, z), "HP-GL profiles need pen mode 'hpgl'"),
            (
                GRBL.replacen("dialect = \"grbl\"\n", "", 1),
                "G-code profiles need dialect 'grbl' or 'marlin'",
            ),
            (
                swap_pen(GRBL, hpgl_pen),
                "G-code profiles need pen mode 'spindle', 'z' or 'm280'",
            ),
            (
                swap_pen(GRBL, m280),
                "Grbl has no M280; use pen mode 'spindle' or 'z'",
            ),
        ];
        for (text, want) in &cases {
            assert_eq!(message(text), *want, "profile:\n{text}");
        }
        let grbl_z = DeviceProfile::from_toml(&swap_pen(GRBL, z), "t.toml").unwrap();
        assert!(matches!(
            grbl_z.machine,
            Machine::Grbl(GrblMachine {
                pen: GrblPen::Z(_),
                decimals: 3
            })
        ));
        let marlin_z = DeviceProfile::from_toml(&swap_pen(MARLIN, z), "t.toml").unwrap();
        assert!(matches!(
            marlin_z.machine,
            Machine::Marlin(MarlinMachine {
                pen: GcodePen::Z(_),
                ..
            })
        ));
        let hp = DeviceProfile::from_toml(HP, "t.toml").unwrap();
        assert_eq!((hp.protocol(), hp.dialect()), (Protocol::Hpgl, None));
        assert_eq!(hp.language_name(), "hpgl");
        assert_eq!(marlin_z.language_name(), "gcode/marlin");
        assert_eq!(grbl_z.gcode().map(|g| g.dialect), Some(Dialect::Grbl));
    }

    #[test]
    fn a_bad_rotation_is_refused_with_its_degrees() {
        let text = GRBL.replacen(
            "origin_mm = [0.0, 0.0]",
            "origin_mm = [0.0, 0.0]\nrotation = 45",
            1,
        );
        assert_eq!(
            message(&text),
            "paper 'a4': rotation must be 0, 90, 180 or 270, got 45"
        );
    }

    #[test]
    fn profiles_print_back_as_they_were_read() {
        for (file, text) in BUILTIN {
            let p = DeviceProfile::from_toml(text, file).unwrap();
            let shown = toml::to_string(&p).unwrap();
            assert_eq!(DeviceProfile::from_toml(&shown, file).unwrap(), p, "{file}");
            let raw: RawProfile = toml::from_str(text).unwrap();
            assert_eq!(RawProfile::from_profile(&p), raw, "{file}");
        }
        // HP-GL has no decimals, yet a profile that sets them shows them.
        let hp = HP.replacen("pens = 6", "pens = 6\ndecimals = 5", 1);
        let shown = toml::to_string(&DeviceProfile::from_toml(&hp, "t.toml").unwrap()).unwrap();
        assert!(shown.contains("\ndecimals = 5\n"), "{shown}");
    }
}
