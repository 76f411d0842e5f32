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
//!
//! The TOML is read into a private raw form (the file's shape,
//! `profile/raw.rs`) and converted once, with every check, into
//! [`DeviceProfile`], whose [`Machine`] says what the device speaks and
//! carries the pen that machine can have: HP-GL its solenoid, Grbl a
//! spindle servo or a Z axis, Marlin those or an `M280` servo. Ask the
//! profile ([`DeviceProfile::protocol`], [`DeviceProfile::dialect`],
//! [`DeviceProfile::language_name`], [`DeviceProfile::pen`],
//! [`DeviceProfile::gcode`]) rather than deciding again from its parts.

use serde::{Deserialize, Serialize};

use super::DeviceError;

mod raw;

/// What the device reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Protocol {
    /// HP-GL/1.
    Hpgl,
    /// G-code; see [`Dialect`].
    Gcode,
}

impl Protocol {
    /// `hpgl` or `gcode`, as the profile and `--format` spell it.
    pub fn name(self) -> &'static str {
        match self {
            Protocol::Hpgl => "hpgl",
            Protocol::Gcode => "gcode",
        }
    }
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

/// The machine a profile drives: its language and the mechanism and
/// settings only that machine has.
#[derive(Debug, Clone, PartialEq)]
pub enum Machine {
    /// An HP-GL/1 pen plotter.
    Hpgl(HpglMachine),
    /// A Grbl 1.1 G-code machine.
    Grbl(GrblMachine),
    /// A Marlin 2 G-code machine.
    Marlin(MarlinMachine),
}

/// An HP-GL plotter: a solenoid pen in a carousel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HpglMachine {
    /// The solenoid's `PU`/`PD` settle times.
    pub pen: SolenoidPen,
    /// Seconds a pen change (`SP`) takes.
    pub pen_change_s: f64,
    /// The profile's `decimals` as written. HP-GL coordinates are integer
    /// plotter units, so nothing uses it; it is kept so that the profile
    /// prints back as it was read (`ovoid devices show`).
    pub decimals_as_written: u32,
}

/// A Grbl machine.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GrblMachine {
    /// How the pen is raised and lowered (Grbl has no `M280`).
    pub pen: GrblPen,
    /// Decimal places of the G-code numbers (1..=6).
    pub decimals: u32,
}

/// A Marlin machine.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MarlinMachine {
    /// How the pen is raised and lowered (any G-code pen).
    pub pen: GcodePen,
    /// Decimal places of the G-code numbers (1..=6).
    pub decimals: u32,
}

/// HP-GL `PU`/`PD`; the delays model the solenoid for the time estimate.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SolenoidPen {
    /// Seconds for the pen to settle after `PD`.
    pub down_delay_s: f64,
    /// Seconds for the pen to clear the paper after `PU`.
    pub up_delay_s: f64,
}

/// A servo on the spindle PWM: down `M3 S<down_s>`, up `M5` (when `up_s`
/// is absent) or `M3 S<up_s>`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpindlePen {
    /// Spindle value that lowers the pen.
    pub down_s: f64,
    /// Spindle value that raises it; `M5` when absent.
    pub up_s: Option<f64>,
    /// Dwell after lowering, seconds.
    pub down_delay_s: f64,
    /// Dwell after raising, seconds.
    pub up_delay_s: f64,
}

/// A Z axis: pen down at `down_z`, up at `up_z` (mm).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ZPen {
    /// Z of the pen on the paper.
    pub down_z: f64,
    /// Z of the raised pen.
    pub up_z: f64,
    /// Feed for the Z moves, mm/min.
    pub z_feed_mm_min: f64,
    /// Dwell after lowering, seconds (0 for none).
    pub down_delay_s: f64,
    /// Dwell after raising, seconds (0 for none).
    pub up_delay_s: f64,
}

/// Marlin `M280 P<servo> S<angle>`, preceded by `M400` (M280 does not wait
/// for the planner) and followed by a dwell.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ServoPen {
    /// Servo index.
    pub servo: u32,
    /// Angle that lowers the pen.
    pub down_angle: f64,
    /// Angle that raises it.
    pub up_angle: f64,
    /// Dwell after lowering, seconds.
    pub down_delay_s: f64,
    /// Dwell after raising, seconds.
    pub up_delay_s: f64,
}

/// The pens a Grbl machine can have.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum GrblPen {
    /// A servo on the spindle PWM.
    Spindle(SpindlePen),
    /// A Z axis.
    Z(ZPen),
}

/// The pens of G-code machines (all of them Marlin's).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum GcodePen {
    /// A servo on the spindle PWM.
    Spindle(SpindlePen),
    /// A Z axis.
    Z(ZPen),
    /// A Marlin `M280` servo.
    M280(ServoPen),
}

impl From<GrblPen> for GcodePen {
    fn from(pen: GrblPen) -> Self {
        match pen {
            GrblPen::Spindle(s) => GcodePen::Spindle(s),
            GrblPen::Z(z) => GcodePen::Z(z),
        }
    }
}

/// Any machine's pen mechanism, as [`DeviceProfile::pen`] gives it (the
/// variants are the profile's `pen.mode`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PenLift {
    /// `mode = "hpgl"`: an HP-GL solenoid.
    Hpgl(SolenoidPen),
    /// `mode = "spindle"`: a servo on the spindle PWM.
    Spindle(SpindlePen),
    /// `mode = "z"`: a Z axis.
    Z(ZPen),
    /// `mode = "m280"`: a Marlin servo.
    M280(ServoPen),
}

impl GcodePen {
    /// Settle time after lowering, seconds.
    pub fn down_delay_s(&self) -> f64 {
        PenLift::from(*self).down_delay_s()
    }

    /// Settle time after raising, seconds.
    pub fn up_delay_s(&self) -> f64 {
        PenLift::from(*self).up_delay_s()
    }
}

impl From<GcodePen> for PenLift {
    fn from(pen: GcodePen) -> Self {
        match pen {
            GcodePen::Spindle(s) => PenLift::Spindle(s),
            GcodePen::Z(z) => PenLift::Z(z),
            GcodePen::M280(m) => PenLift::M280(m),
        }
    }
}

impl PenLift {
    /// Settle time after lowering, seconds.
    pub fn down_delay_s(&self) -> f64 {
        match self {
            PenLift::Hpgl(p) => p.down_delay_s,
            PenLift::Spindle(p) => p.down_delay_s,
            PenLift::Z(p) => p.down_delay_s,
            PenLift::M280(p) => p.down_delay_s,
        }
    }

    /// Settle time after raising, seconds.
    pub fn up_delay_s(&self) -> f64 {
        match self {
            PenLift::Hpgl(p) => p.up_delay_s,
            PenLift::Spindle(p) => p.up_delay_s,
            PenLift::Z(p) => p.up_delay_s,
            PenLift::M280(p) => p.up_delay_s,
        }
    }
}

/// What the G-code writer and simulator need of a Grbl or Marlin machine
/// ([`Machine::gcode`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GcodeSpec {
    /// The firmware.
    pub dialect: Dialect,
    /// Decimal places of the numbers.
    pub decimals: u32,
    /// The pen mechanism.
    pub pen: GcodePen,
}

impl Machine {
    /// The language the machine reads.
    pub fn protocol(&self) -> Protocol {
        match self {
            Machine::Hpgl(_) => Protocol::Hpgl,
            Machine::Grbl(_) | Machine::Marlin(_) => Protocol::Gcode,
        }
    }

    /// The G-code firmware; `None` for HP-GL.
    pub fn dialect(&self) -> Option<Dialect> {
        match self {
            Machine::Hpgl(_) => None,
            Machine::Grbl(_) => Some(Dialect::Grbl),
            Machine::Marlin(_) => Some(Dialect::Marlin),
        }
    }

    /// `hpgl`, `gcode/grbl` or `gcode/marlin` (as `ovoid devices` lists it).
    pub fn language_name(&self) -> &'static str {
        match self {
            Machine::Hpgl(_) => "hpgl",
            Machine::Grbl(_) => "gcode/grbl",
            Machine::Marlin(_) => "gcode/marlin",
        }
    }

    /// The pen mechanism.
    pub fn pen(&self) -> PenLift {
        match self {
            Machine::Hpgl(m) => PenLift::Hpgl(m.pen),
            Machine::Grbl(m) => GcodePen::from(m.pen).into(),
            Machine::Marlin(m) => m.pen.into(),
        }
    }

    /// Dialect, decimals and pen of a G-code machine; `None` for HP-GL.
    pub fn gcode(&self) -> Option<GcodeSpec> {
        match self {
            Machine::Hpgl(_) => None,
            Machine::Grbl(m) => Some(GcodeSpec {
                dialect: Dialect::Grbl,
                decimals: m.decimals,
                pen: m.pen.into(),
            }),
            Machine::Marlin(m) => Some(GcodeSpec {
                dialect: Dialect::Marlin,
                decimals: m.decimals,
                pen: m.pen,
            }),
        }
    }

    /// Device units per device quantum: the step the writer rounds to
    /// (1 for HP-GL, `10^-decimals` for G-code).
    pub fn quantum(&self) -> f64 {
        match self {
            Machine::Hpgl(_) => 1.0,
            Machine::Grbl(GrblMachine { decimals, .. })
            | Machine::Marlin(MarlinMachine { decimals, .. }) => 10f64.powi(-(*decimals as i32)),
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

impl Handshake {
    /// The profile's word for it (`serial.handshake`).
    pub fn name(self) -> &'static str {
        match self {
            Handshake::XonXoff => "xon-xoff",
            Handshake::EnqAck => "enq-ack",
            Handshake::Query => "query",
            Handshake::Hardwire => "hardwire",
            Handshake::SendResponse => "send-response",
            Handshake::CharCount => "char-count",
        }
    }
}

impl FlowControl {
    /// The profile's word for it (`serial.flow_control`).
    pub fn name(self) -> &'static str {
        match self {
            FlowControl::None => "none",
            FlowControl::Software => "software",
            FlowControl::Hardware => "hardware",
        }
    }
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

/// Direction of device +x on the sheet, counter-clockwise from page +x
/// (`paper.rotation` in the profile, in degrees).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Rotation {
    /// 0°: device +x along page +x.
    #[default]
    Deg0,
    /// 90°: device +x up the page.
    Deg90,
    /// 180°: device +x along page −x.
    Deg180,
    /// 270°: device +x down the page.
    Deg270,
}

impl Rotation {
    /// The four rotations, in increasing angle.
    pub const ALL: [Rotation; 4] = [
        Rotation::Deg0,
        Rotation::Deg90,
        Rotation::Deg180,
        Rotation::Deg270,
    ];

    /// The angle in degrees: 0, 90, 180 or 270.
    pub fn degrees(self) -> u16 {
        match self {
            Rotation::Deg0 => 0,
            Rotation::Deg90 => 90,
            Rotation::Deg180 => 180,
            Rotation::Deg270 => 270,
        }
    }

    /// The rotation of `degrees` (0, 90, 180 or 270; `None` otherwise).
    pub fn from_degrees(degrees: u16) -> Option<Self> {
        Self::ALL.into_iter().find(|r| r.degrees() == degrees)
    }
}

/// One paper size the device takes, with its hard-clip limits.
#[derive(Debug, Clone, PartialEq)]
pub struct PaperSpec {
    /// Name used on the command line (`a4`).
    pub name: String,
    /// Other names (`letter`, `ansi_a`).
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
    /// Direction of device +x on the sheet.
    pub rotation: Rotation,
    /// Instructions sent after the start sequence for this paper (`PS4;`).
    pub start: Vec<String>,
    /// Where to leave the pen at the end, device units.
    pub park: Option<[f64; 2]>,
    /// Setup notes for the operator.
    pub notes: String,
}

impl PaperSpec {
    /// Whether `name` is this paper's name or an alias (case-insensitive).
    pub fn is_named(&self, name: &str) -> bool {
        self.name.eq_ignore_ascii_case(name)
            || self.aliases.iter().any(|a| a.eq_ignore_ascii_case(name))
    }
}

/// A plotter: machine (language and pen), units, papers, pens, motion and
/// serial settings. Made only by [`DeviceProfile::from_toml`] (or by
/// changing a loaded one); it serializes back to the profile TOML.
#[derive(Debug, Clone, PartialEq)]
pub struct DeviceProfile {
    /// Registry key (`hp7475a`).
    pub name: String,
    /// Model for messages (`HP 7475A`).
    pub model: String,
    /// Notes and sources.
    pub notes: String,
    /// What the device speaks, with its pen mechanism.
    pub machine: Machine,
    /// Millimetres per device unit.
    pub unit_mm: f64,
    /// Pens the device holds (carousel size); layer i uses pen 1 + i % pens.
    pub pens: u32,
    /// Whether a sheet feeder advances paper (`PG;`).
    pub sheet_feeder: bool,
    /// Speeds and accelerations.
    pub motion: Motion,
    /// Serial defaults.
    pub serial: Serial,
    /// Instructions (HP-GL) or lines (G-code) sent first.
    pub start: Vec<String>,
    /// Instructions or lines sent last.
    pub end: Vec<String>,
    /// Paper sizes, the first is the default.
    pub papers: Vec<PaperSpec>,
}

/// Largest magnitude of an HP-GL plotter-unit coordinate.
pub const HPGL_MAX: f64 = 32767.0;

impl DeviceProfile {
    /// Parse a profile from TOML text; `file` names it in messages. The
    /// values are checked against each other on the way (a G-code profile
    /// needs a dialect, Grbl has no `M280`, the clip must lie on the sheet…).
    pub fn from_toml(text: &str, file: &str) -> Result<Self, DeviceError> {
        let raw: raw::RawProfile = toml::from_str(text).map_err(|e| {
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
        raw.into_profile(file)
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

    /// The language the device reads ([`Machine::protocol`]).
    pub fn protocol(&self) -> Protocol {
        self.machine.protocol()
    }

    /// The G-code firmware, `None` for HP-GL ([`Machine::dialect`]).
    pub fn dialect(&self) -> Option<Dialect> {
        self.machine.dialect()
    }

    /// `hpgl`, `gcode/grbl` or `gcode/marlin` ([`Machine::language_name`]).
    pub fn language_name(&self) -> &'static str {
        self.machine.language_name()
    }

    /// The pen mechanism ([`Machine::pen`]).
    pub fn pen(&self) -> PenLift {
        self.machine.pen()
    }

    /// Dialect, decimals and pen of a G-code device, `None` for HP-GL
    /// ([`Machine::gcode`]).
    pub fn gcode(&self) -> Option<GcodeSpec> {
        self.machine.gcode()
    }

    /// Device units per device quantum: the step the writer rounds to
    /// (1 for HP-GL, `10^-decimals` for G-code).
    pub fn quantum(&self) -> f64 {
        self.machine.quantum()
    }
}

impl Serialize for DeviceProfile {
    /// As the profile TOML reads (the raw form's shape).
    fn serialize<S: serde::Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        raw::RawProfile::from_profile(self).serialize(serializer)
    }
}

/// A device point carried onto the sheet (page mm, lower-left origin).
pub(crate) fn device_to_sheet(p: &PaperSpec, unit_mm: f64, d: [f64; 2]) -> [f64; 2] {
    let (x, y) = (d[0] * unit_mm, d[1] * unit_mm);
    let (rx, ry) = match p.rotation {
        Rotation::Deg90 => (-y, x),
        Rotation::Deg180 => (-x, -y),
        Rotation::Deg270 => (y, -x),
        Rotation::Deg0 => (x, y),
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
            rotation: Rotation::Deg90,
            start: vec![],
            park: None,
            notes: String::new(),
        };
        // Device +x points up the page when rotated by 90 degrees.
        assert_eq!(device_to_sheet(&p, 1.0, [10.0, 0.0]), [50.0, 35.0]);
        assert_eq!(device_to_sheet(&p, 1.0, [0.0, 10.0]), [40.0, 25.0]);
    }

    #[test]
    fn rotation_degrees_round_trip() {
        for r in Rotation::ALL {
            assert_eq!(Rotation::from_degrees(r.degrees()), Some(r));
        }
        assert_eq!(Rotation::from_degrees(45), None);
        assert_eq!(Rotation::default(), Rotation::Deg0);
    }
}
