//! Device profiles: what a plotter speaks, its units, papers and hard-clip
//! limits, pen mechanism, speeds and serial settings, read from TOML.
//!
//! Conventions used throughout:
//! * device units: HP-GL plotter units (`unit_mm` mm each, integers on the
//!   wire); for G-code devices `unit_mm = 1` (millimetres, `decimals` places).
//! * page mm: origin at the sheet's lower-left corner, y up.
//! * `paper.origin_mm` is where device (0,0) lies on the sheet in page mm,
//!   and `paper.rotation` the direction of device +x on the sheet
//!   (degrees counter-clockwise from page +x: 0, 90, 180 or 270).
//!
//! A profile file (unknown keys are refused; errors carry file:line:col):
//!
//! ```toml
//! name = "hp7550a"              # registry key
//! model = "HP 7550A"
//! protocol = "hpgl"             # or "gcode" with dialect = "grbl" | "marlin"
//! unit_mm = 0.025               # mm per device unit (G-code: 1.0, see `decimals`)
//! pens = 8
//! sheet_feeder = true           # PG; between sheets
//! start = []                    # instructions / lines after initialisation
//! end = []
//!
//! [pen]                         # mode = "hpgl" | "spindle" | "z" | "m280"
//! mode = "hpgl"
//! down_delay_s = 0.05
//! up_delay_s = 0.05
//! pen_change_s = 2.0
//!
//! [motion]                      # mm/s, mm/s², mm; G-code adds travel_x/travel_y
//! draw_speed_mm_s = 381.0
//! travel_speed_mm_s = 381.0
//! draw_accel_mm_s2 = 19600.0
//! travel_accel_mm_s2 = 19600.0
//! junction_deviation_mm = 0.05
//!
//! [serial]
//! baud = 9600
//! data_bits = 8
//! parity = "none"               # none | even | odd
//! stop_bits = 1
//! flow_control = "hardware"     # none | software | hardware
//! handshake = "hardwire"        # xon-xoff | enq-ack | query | hardwire | send-response | char-count
//! buffer_bytes = 1024           # no HP-GL instruction is longer
//! # max_line_bytes = 80         # G-code only, newline included
//!
//! [[paper]]
//! name = "a4"
//! aliases = ["A4"]
//! width_mm = 297.0              # as loaded, along page x
//! height_mm = 210.0
//! x_range = [0, 10870]          # hard clip, device units
//! y_range = [0, 7600]
//! origin_mm = [12.0, 4.0]       # device (0,0) on the sheet, page mm
//! rotation = 0                  # device +x on the sheet, degrees CCW
//! park = [10870, 7600]          # optional final pen-up position
//! ```

use serde::{Deserialize, Serialize};

use super::DeviceError;

/// What the device reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Protocol {
    /// HP-GL/1.
    Hpgl,
    /// G-code; see [`Dialect`].
    Gcode,
}

/// The G-code firmware.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Dialect {
    /// Grbl 1.1: `G4 P` in seconds, 80-byte line buffer, soft-limit alarms.
    Grbl,
    /// Marlin 2: `G4 P` in milliseconds, `M280` servos, `M400` sync.
    Marlin,
}

/// How the pen is raised and lowered.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(tag = "mode", rename_all = "kebab-case", deny_unknown_fields)]
pub enum PenLift {
    /// HP-GL `PU`/`PD`; the delays model the solenoid for the time estimate.
    Hpgl {
        /// Seconds for the pen to settle after `PD`.
        down_delay_s: f64,
        /// Seconds for the pen to clear the paper after `PU`.
        up_delay_s: f64,
        /// Seconds a pen change (`SP`) takes.
        pen_change_s: f64,
    },
    /// A servo on the spindle PWM: down `M3 S<down_s>`, up `M5` (when
    /// `up_s` is absent) or `M3 S<up_s>`.
    Spindle {
        /// Spindle value that lowers the pen.
        down_s: f64,
        /// Spindle value that raises it; `M5` when absent.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        up_s: Option<f64>,
        /// Dwell after lowering, seconds.
        down_delay_s: f64,
        /// Dwell after raising, seconds.
        up_delay_s: f64,
    },
    /// A Z axis: pen down at `down_z`, up at `up_z` (mm).
    Z {
        /// Z of the pen on the paper.
        down_z: f64,
        /// Z of the raised pen.
        up_z: f64,
        /// Feed for the Z moves, mm/min.
        z_feed_mm_min: f64,
        /// Dwell after lowering, seconds (0 for none).
        down_delay_s: f64,
        /// Dwell after raising, seconds (0 for none).
        up_delay_s: f64,
    },
    /// Marlin `M280 P<servo> S<angle>`, preceded by `M400` (M280 does not
    /// wait for the planner) and followed by a dwell.
    M280 {
        /// Servo index.
        servo: u32,
        /// Angle that lowers the pen.
        down_angle: f64,
        /// Angle that raises it.
        up_angle: f64,
        /// Dwell after lowering, seconds.
        down_delay_s: f64,
        /// Dwell after raising, seconds.
        up_delay_s: f64,
    },
}

impl PenLift {
    /// Settle time after lowering, seconds.
    pub fn down_delay_s(&self) -> f64 {
        match self {
            PenLift::Hpgl { down_delay_s, .. }
            | PenLift::Spindle { down_delay_s, .. }
            | PenLift::Z { down_delay_s, .. }
            | PenLift::M280 { down_delay_s, .. } => *down_delay_s,
        }
    }

    /// Settle time after raising, seconds.
    pub fn up_delay_s(&self) -> f64 {
        match self {
            PenLift::Hpgl { up_delay_s, .. }
            | PenLift::Spindle { up_delay_s, .. }
            | PenLift::Z { up_delay_s, .. }
            | PenLift::M280 { up_delay_s, .. } => *up_delay_s,
        }
    }
}

/// Speeds and accelerations for the writer's feeds and the time model.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Motion {
    /// Pen-down speed, mm/s (G-code: the `G1 F` feed).
    pub draw_speed_mm_s: f64,
    /// Pen-up speed, mm/s (G-code: the `G0` rate).
    pub travel_speed_mm_s: f64,
    /// Pen-down acceleration, mm/s².
    pub draw_accel_mm_s2: f64,
    /// Pen-up acceleration, mm/s².
    pub travel_accel_mm_s2: f64,
    /// Cornering: Grbl's junction deviation, mm (see `sim::time`).
    pub junction_deviation_mm: f64,
    /// Planner look-ahead in blocks (Grbl, Marlin: 15); unlimited when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub planner_blocks: Option<usize>,
    /// G-code machine travel (soft limits) in device units, x: `[min, max]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub travel_x: Option<[f64; 2]>,
    /// G-code machine travel (soft limits) in device units, y: `[min, max]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub travel_y: Option<[f64; 2]>,
}

/// Parity of the serial line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Parity {
    /// No parity bit.
    None,
    /// Even parity.
    Even,
    /// Odd parity.
    Odd,
}

/// Serial flow control (what the port driver does).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum FlowControl {
    /// None.
    None,
    /// XON/XOFF in the line discipline.
    Software,
    /// RTS/CTS (the plotter's DTR wired to the host's CTS).
    Hardware,
}

/// The application-level handshake a link uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Handshake {
    /// HP: the plotter sends XOFF/XON around its threshold.
    XonXoff,
    /// HP: ENQ, wait for ACK per block.
    EnqAck,
    /// HP: `ESC.B` free-space query before each block.
    Query,
    /// HP: DTR hardwire.
    Hardwire,
    /// G-code: send a line, wait for `ok`.
    SendResponse,
    /// Grbl: character counting against the RX buffer.
    CharCount,
}

/// Serial defaults.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Serial {
    /// Baud rate.
    pub baud: u32,
    /// Data bits (7 or 8).
    pub data_bits: u8,
    /// Parity.
    pub parity: Parity,
    /// Stop bits (1 or 2).
    pub stop_bits: u8,
    /// Port flow control.
    pub flow_control: FlowControl,
    /// Application handshake.
    pub handshake: Handshake,
    /// The device's input buffer, bytes. The HP-GL writer keeps every
    /// instruction within it.
    pub buffer_bytes: usize,
    /// Longest line the firmware accepts, newline included (G-code).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_line_bytes: Option<usize>,
}

/// One paper size the device takes, with its hard-clip limits.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct PaperSpec {
    /// Name used on the command line (`a4`).
    pub name: String,
    /// Other names (`letter`, `ansi_a`).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub aliases: Vec<String>,
    /// Width of the sheet as loaded, mm (along page x).
    pub width_mm: f64,
    /// Height of the sheet as loaded, mm.
    pub height_mm: f64,
    /// Hard-clip range of device x, device units `[min, max]`.
    pub x_range: [f64; 2],
    /// Hard-clip range of device y, device units `[min, max]`.
    pub y_range: [f64; 2],
    /// Device (0,0) on the sheet, page mm from the lower-left corner.
    pub origin_mm: [f64; 2],
    /// Direction of device +x on the sheet, degrees CCW: 0, 90, 180, 270.
    #[serde(default)]
    pub rotation: u16,
    /// Instructions sent after the start sequence for this paper (`PS4;`).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub start: Vec<String>,
    /// Where to leave the pen at the end, device units.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub park: Option<[f64; 2]>,
    /// Setup notes for the operator.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub notes: String,
}

impl PaperSpec {
    /// Whether `name` is this paper's name or an alias (case-insensitive).
    pub fn is_named(&self, name: &str) -> bool {
        self.name.eq_ignore_ascii_case(name)
            || self.aliases.iter().any(|a| a.eq_ignore_ascii_case(name))
    }
}

/// A plotter: protocol, units, papers, pens, motion and serial settings.
#[derive(Debug, Clone, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct DeviceProfile {
    /// Registry key (`hp7475a`).
    pub name: String,
    /// Model for messages (`HP 7475A`).
    pub model: String,
    /// Notes and sources.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub notes: String,
    /// HP-GL or G-code.
    pub protocol: Protocol,
    /// G-code firmware; required for G-code, absent for HP-GL.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dialect: Option<Dialect>,
    /// Millimetres per device unit.
    pub unit_mm: f64,
    /// Decimal places of G-code numbers (ignored for HP-GL).
    #[serde(default = "default_decimals")]
    pub decimals: u32,
    /// Pens the device holds (carousel size); layer i uses pen 1 + i % pens.
    pub pens: u32,
    /// Whether a sheet feeder advances paper (`PG;`).
    #[serde(default)]
    pub sheet_feeder: bool,
    /// Pen mechanism.
    pub pen: PenLift,
    /// Speeds and accelerations.
    pub motion: Motion,
    /// Serial defaults.
    pub serial: Serial,
    /// Instructions (HP-GL) or lines (G-code) sent first.
    #[serde(default)]
    pub start: Vec<String>,
    /// Instructions or lines sent last.
    #[serde(default)]
    pub end: Vec<String>,
    /// Paper sizes, the first is the default.
    #[serde(rename = "paper")]
    pub papers: Vec<PaperSpec>,
}

fn default_decimals() -> u32 {
    3
}

/// Largest magnitude of an HP-GL plotter-unit coordinate.
pub const HPGL_MAX: f64 = 32767.0;

impl DeviceProfile {
    /// Parse a profile from TOML text; `file` names it in messages. The
    /// profile is validated ([`DeviceProfile::validate`]).
    pub fn from_toml(text: &str, file: &str) -> Result<Self, DeviceError> {
        let profile: DeviceProfile = toml::from_str(text).map_err(|e| {
            let (line, col) = match e.span() {
                Some(span) => line_col(text, span.start),
                None => (1, 1),
            };
            DeviceError::Parse {
                file: file.to_string(),
                line,
                col,
                message: e.message().trim().to_string(),
            }
        })?;
        profile.validate(file)?;
        Ok(profile)
    }

    /// The paper named `name` (or an alias).
    pub fn paper(&self, name: &str) -> Result<&PaperSpec, DeviceError> {
        self.papers
            .iter()
            .find(|p| p.is_named(name))
            .ok_or_else(|| DeviceError::Paper {
                device: self.name.clone(),
                message: format!("no paper named '{name}'"),
                known: self.paper_names(),
            })
    }

    /// The paper names, in profile order.
    pub fn paper_names(&self) -> Vec<String> {
        self.papers.iter().map(|p| p.name.clone()).collect()
    }

    /// Device units per device quantum: the step the writer rounds to
    /// (1 for HP-GL, `10^-decimals` for G-code).
    pub fn quantum(&self) -> f64 {
        match self.protocol {
            Protocol::Hpgl => 1.0,
            Protocol::Gcode => 10f64.powi(-(self.decimals as i32)),
        }
    }

    /// Check that the values agree with each other; `file` names the source.
    pub fn validate(&self, file: &str) -> Result<(), DeviceError> {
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
        match (self.protocol, self.dialect, &self.pen) {
            (Protocol::Hpgl, None, PenLift::Hpgl { .. }) => {}
            (Protocol::Hpgl, Some(_), _) => {
                return Err(bad("HP-GL profiles take no dialect".into()));
            }
            (Protocol::Hpgl, None, _) => {
                return Err(bad("HP-GL profiles need pen mode 'hpgl'".into()));
            }
            (Protocol::Gcode, None, _) => {
                return Err(bad("G-code profiles need dialect 'grbl' or 'marlin'".into()));
            }
            (Protocol::Gcode, Some(_), PenLift::Hpgl { .. }) => {
                return Err(bad(
                    "G-code profiles need pen mode 'spindle', 'z' or 'm280'".into(),
                ));
            }
            (Protocol::Gcode, Some(Dialect::Grbl), PenLift::M280 { .. }) => {
                return Err(bad("Grbl has no M280; use pen mode 'spindle' or 'z'".into()));
            }
            (Protocol::Gcode, Some(_), _) => {}
        }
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
            PenLift::Hpgl { pen_change_s, .. } if !nonneg(*pen_change_s) => {
                return Err(bad("pen_change_s must be >= 0".into()));
            }
            PenLift::Spindle { down_s, up_s, .. }
                if !(pos(*down_s) && up_s.is_none_or(|u| nonneg(u) && u != *down_s)) =>
            {
                return Err(bad(
                    "spindle pen: down_s must be > 0 and differ from up_s".into()
                ));
            }
            PenLift::Z {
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
            PenLift::M280 {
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
        for (i, p) in self.papers.iter().enumerate() {
            if self.papers[..i]
                .iter()
                .any(|q| q.is_named(&p.name) || p.aliases.iter().any(|a| q.is_named(a)))
            {
                return Err(bad(format!("paper '{}' is named twice", p.name)));
            }
            self.validate_paper(p)
                .map_err(|m| bad(format!("paper '{}': {m}", p.name)))?;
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
        Ok(())
    }

    fn validate_paper(&self, p: &PaperSpec) -> Result<(), String> {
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
        if ![0, 90, 180, 270].contains(&p.rotation) {
            return Err(format!(
                "rotation must be 0, 90, 180 or 270, got {}",
                p.rotation
            ));
        }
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
        // The clip rectangle, carried onto the sheet, must lie on the sheet.
        let corners = [[x0, y0], [x1, y0], [x0, y1], [x1, y1]];
        let tol = 0.01;
        for c in corners {
            let q = device_to_sheet(p, self.unit_mm, c);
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
        Ok(())
    }
}

/// A device point carried onto the sheet (page mm, lower-left origin).
pub(crate) fn device_to_sheet(p: &PaperSpec, unit_mm: f64, d: [f64; 2]) -> [f64; 2] {
    let (x, y) = (d[0] * unit_mm, d[1] * unit_mm);
    let (rx, ry) = match p.rotation {
        90 => (-y, x),
        180 => (-x, -y),
        270 => (y, -x),
        _ => (x, y),
    };
    [p.origin_mm[0] + rx, p.origin_mm[1] + ry]
}

/// 1-based line and column of byte offset `at` in `text`.
pub(crate) fn line_col(text: &str, at: usize) -> (usize, usize) {
    let at = at.min(text.len());
    let before = &text.as_bytes()[..at];
    let line = before.iter().filter(|&&b| b == b'\n').count() + 1;
    let start = before
        .iter()
        .rposition(|&b| b == b'\n')
        .map_or(0, |i| i + 1);
    let col = String::from_utf8_lossy(&before[start..]).chars().count() + 1;
    (line, col)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_col_counts_from_one() {
        assert_eq!(line_col("ab\ncd", 0), (1, 1));
        assert_eq!(line_col("ab\ncd", 4), (2, 2));
    }

    #[test]
    fn rotation_maps_device_axes_onto_the_sheet() {
        let p = PaperSpec {
            name: "t".into(),
            aliases: vec![],
            width_mm: 100.0,
            height_mm: 50.0,
            x_range: [0.0, 10.0],
            y_range: [0.0, 10.0],
            origin_mm: [50.0, 25.0],
            rotation: 90,
            start: vec![],
            park: None,
            notes: String::new(),
        };
        // Device +x points up the page when rotated by 90 degrees.
        assert_eq!(device_to_sheet(&p, 1.0, [10.0, 0.0]), [50.0, 35.0]);
        assert_eq!(device_to_sheet(&p, 1.0, [0.0, 10.0]), [40.0, 25.0]);
    }
}
