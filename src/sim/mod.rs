//! The simulated plotter: reads HP-GL or G-code bytes as the device's
//! firmware would (never the writer's state), reports what the device
//! would report, records its motion and estimates plot time.
//!
//! * [`hpgl`] — HP-GL/1 interpreter: `IN DF SP PU PD PA PR PG VS IP SC`,
//!   output and setup instructions accepted, arcs, circles, fills and labels
//!   accepted but not drawn (reported as notes); HP-GL error codes 1, 2, 3;
//!   device-control `ESC.` sequences skipped (I/O error 11 for a bad one);
//!   pen-down motion clipped at the paper's hard-clip limits.
//! * [`gcode`] — Grbl 1.1 and Marlin readers: `ok`/`error:N`/`ALARM:N` for
//!   Grbl, `echo:Unknown command` and checksum errors for Marlin.
//! * [`plotter`] — either of them behind one type, executing one command
//!   at a time as bytes are fed and reporting each command's duration and
//!   messages; [`simulate`] is a loop over it.
//! * [`motion`] — the record; [`time`] — the trapezoid time model;
//!   [`svg`] — the record drawn as SVG.

pub mod gcode;
mod grbl;
pub mod hpgl;
mod marlin;
pub mod motion;
pub mod plotter;
pub mod svg;
pub mod time;

use std::fmt;

use crate::device::{CommandKind, DeviceError, DeviceProfile, Job, PaperSpec, Placement, Rotation};
pub use motion::{MotionRecord, Stroke, Travel};
pub use plotter::{Plotter, Step, time_before};

/// What a device said about one place in its input.
#[derive(Debug, Clone, PartialEq)]
pub enum DeviceCode {
    /// HP-GL error (`OE`): 1 unknown instruction, 2 wrong number of
    /// parameters, 3 out-of-range parameter or illegal character.
    Hpgl(u8),
    /// HP-GL I/O error (`ESC.E`), e.g. 11 invalid byte after `ESC.`.
    HpglIo(u8),
    /// Grbl `error:N`.
    Grbl(u8),
    /// Grbl `ALARM:N` (2 = soft limit).
    GrblAlarm(u8),
    /// Marlin `Error:` line.
    Marlin,
    /// Marlin `echo:Unknown command`.
    MarlinUnknown,
    /// Not a device error: pen-down motion crossed the paper's hard-clip
    /// limits (HP-GL: the plotter clips; G-code: drawn off the paper), a
    /// clamped move, or an instruction the simulator does not draw.
    Note,
}

impl DeviceCode {
    /// Whether the device itself reports this as an error.
    pub fn is_error(&self) -> bool {
        !matches!(self, DeviceCode::Note | DeviceCode::MarlinUnknown)
    }
}

/// One report, with where in the input it happened.
#[derive(Debug, Clone, PartialEq)]
pub struct DeviceMessage {
    /// Byte offset of the instruction or line.
    pub offset: usize,
    /// 1-based line of the input.
    pub line: usize,
    /// The code.
    pub code: DeviceCode,
    /// What the device (or the simulator) says.
    pub text: String,
}

impl fmt::Display for DeviceMessage {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let code = match &self.code {
            DeviceCode::Hpgl(n) => format!("HP-GL error {n}"),
            DeviceCode::HpglIo(n) => format!("HP-GL I/O error {n}"),
            DeviceCode::Grbl(n) => format!("error:{n}"),
            DeviceCode::GrblAlarm(n) => format!("ALARM:{n}"),
            DeviceCode::Marlin => "Error".to_string(),
            DeviceCode::MarlinUnknown => "echo".to_string(),
            DeviceCode::Note => "note".to_string(),
        };
        write!(
            f,
            "line {} (byte {}): {code}: {}",
            self.line, self.offset, self.text
        )
    }
}

/// The outcome of a simulated run.
#[derive(Debug, Clone, PartialEq)]
pub struct SimReport {
    /// What was drawn and travelled.
    pub record: MotionRecord,
    /// Everything the device reported, in input order.
    pub messages: Vec<DeviceMessage>,
    /// Estimated plot time, seconds.
    pub time_s: f64,
    /// Input size, bytes.
    pub bytes: usize,
    /// Instructions (HP-GL) or lines (G-code) read.
    pub commands: usize,
}

impl SimReport {
    /// The report of a run: the record and the plot time of `rec`.
    pub(crate) fn of(
        mut rec: motion::Recorder,
        messages: Vec<DeviceMessage>,
        bytes: usize,
        commands: usize,
    ) -> Self {
        let time_s = rec.planner.total();
        SimReport {
            record: rec.record,
            messages,
            time_s,
            bytes,
            commands,
        }
    }

    /// The messages the device reports as errors or alarms.
    pub fn errors(&self) -> impl Iterator<Item = &DeviceMessage> {
        self.messages.iter().filter(|m| m.code.is_error())
    }
}

/// Run `bytes` through the simulated `profile` on its first (default)
/// paper (a profile without papers gets the whole HP-GL coordinate range,
/// or its machine travel).
pub fn simulate(bytes: &[u8], profile: &DeviceProfile) -> SimReport {
    match profile.papers.first() {
        Some(p) => simulate_paper(bytes, profile, p),
        None => simulate_paper(bytes, profile, &unbounded_paper(profile)),
    }
}

/// The paper [`simulate`] uses.
fn default_paper(profile: &DeviceProfile) -> PaperSpec {
    match profile.papers.first() {
        Some(p) => p.clone(),
        None => unbounded_paper(profile),
    }
}

/// The placement [`simulate`] uses: `profile`'s default paper as is.
pub fn default_placement(profile: &DeviceProfile) -> Placement {
    Placement::identity(profile, &default_paper(profile))
}

fn unbounded_paper(profile: &DeviceProfile) -> PaperSpec {
    let max = crate::device::profile::HPGL_MAX;
    let (x, y) = match (profile.motion.travel_x, profile.motion.travel_y) {
        (Some(x), Some(y)) => (x, y),
        _ => ([-max, max], [-max, max]),
    };
    PaperSpec {
        name: "unbounded".into(),
        aliases: Vec::new(),
        width_mm: (x[1] - x[0]) * profile.unit_mm,
        height_mm: (y[1] - y[0]) * profile.unit_mm,
        x_range: x,
        y_range: y,
        origin_mm: [-x[0] * profile.unit_mm, -y[0] * profile.unit_mm],
        rotation: Rotation::Deg0,
        start: Vec::new(),
        park: None,
        notes: String::new(),
    }
}

/// Run `bytes` through the simulated `profile` on the paper named `paper`.
pub fn simulate_on(
    bytes: &[u8],
    profile: &DeviceProfile,
    paper: &str,
) -> Result<SimReport, DeviceError> {
    Ok(simulate_paper(bytes, profile, profile.paper(paper)?))
}

/// Run `job` through the simulated `profile` on the paper named `paper`,
/// command by command, with the operator's part in it: a pause with no bytes
/// (a paper or pen change on an HP plotter) is counted, and without a sheet
/// feeder each sheet after the first is a new sheet of paper. A pen change
/// for the operator ([`CommandKind::ChangePen`]) is counted with the time of
/// the moves that parked the pen before it.
pub fn simulate_job(
    job: &Job,
    profile: &DeviceProfile,
    paper: &str,
) -> Result<SimReport, DeviceError> {
    let spec = profile.paper(paper)?;
    let mut m = Plotter::new(profile, Placement::identity(profile, spec));
    // Seconds of the park move and sync just before a pen change.
    let mut parking = 0.0;
    for (i, c) in job.commands.iter().enumerate() {
        if !job.sheet_feeder && job.sheets.iter().skip(1).any(|r| r.start == i) {
            m.next_sheet();
        }
        let bytes = job.command_bytes(c);
        if c.kind == CommandKind::Pause && bytes.is_empty() {
            m.operator_pause();
        }
        if let CommandKind::ChangePen { .. } = c.kind {
            m.operator_pen_change(parking, bytes.is_empty());
        }
        let s = m.feed(bytes);
        parking = match c.kind {
            CommandKind::End | CommandKind::Sync => parking + s,
            _ => 0.0,
        };
    }
    m.finish();
    Ok(m.report())
}

/// Run `bytes` through the simulated `profile` on `paper`.
pub fn simulate_paper(bytes: &[u8], profile: &DeviceProfile, paper: &PaperSpec) -> SimReport {
    let mut m = Plotter::new(profile, Placement::identity(profile, paper));
    m.feed(bytes);
    m.finish();
    m.report()
}
