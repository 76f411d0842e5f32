//! The [`Job`]: a device program as a list of commands over one byte
//! buffer, with sync points, pauses and sheet boundaries, so a serial link
//! can stream it command by command and resume at a stroke.
//!
//! Layout of a job with several sheets:
//!
//! ```text
//! [sheet 1: setup … strokes … end] Sync Pause|PageAdvance [sheet 2: …] … Sync
//! ```
//!
//! Each sheet's commands form a complete program (initialise, draw, store the
//! pen). Between sheets the job waits for the device to finish (a sync point:
//! HP-GL `OA;`, Grbl `G4 P0.01`, Marlin `M400`) and then either advances the
//! paper (`PG;` on a sheet feeder) or pauses for the operator to change paper
//! (a [`CommandKind::Pause`] carries no bytes; the link honours it). HP-GL has
//! no comments, so in files a job without a feeder is written one file per
//! sheet ([`Job::files`]).

use std::ops::Range;

use super::mapping::map_sheet;
use super::profile::{DeviceProfile, Protocol};
use super::{DeviceError, DeviceSheet};
use crate::page::Sheet;

/// What a command does (for the link's progress, pauses and resume).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CommandKind {
    /// Initialisation and profile start instructions.
    Setup,
    /// Select pen n (HP-GL `SP n;`).
    SelectPen(u32),
    /// Pen-up move to the start of a stroke.
    Travel,
    /// Lower the pen (with its settle dwell).
    PenDown,
    /// Pen-down motion.
    Draw,
    /// Raise the pen (with its settle dwell).
    PenUp,
    /// Profile end instructions, pen stored.
    End,
    /// Wait until the device has executed everything before.
    Sync,
    /// Stop for the operator (paper or pen change); may carry bytes (`M0`).
    Pause,
    /// Stop for the operator to put in the pen of `colour` (to be used as
    /// pen `pen`), the pen up and parked first; may carry bytes (`M0`) for a
    /// file, which a link does not send: it asks the operator itself.
    ChangePen {
        /// The stall (1 on a one-pen device).
        pen: u32,
        /// The colour of the pen to put in.
        colour: crate::colour::Rgb,
    },
    /// Sheet feeder: next sheet (`PG;`).
    PageAdvance,
}

/// One command: a slice of [`Job::bytes`] and what it is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Command {
    /// What the command does.
    pub kind: CommandKind,
    /// Byte offset in [`Job::bytes`].
    pub start: usize,
    /// Length in bytes (0 for a pause with no device instruction).
    pub len: usize,
    /// The stroke (0-based, over the whole job) this command draws or
    /// leads to, for checkpoint and resume.
    pub stroke: Option<u32>,
}

/// A device program ready to stream or write.
#[derive(Debug, Clone, PartialEq)]
pub struct Job {
    /// The protocol the bytes are in.
    pub protocol: Protocol,
    /// All command bytes, in order.
    pub bytes: Vec<u8>,
    /// The commands, in order, covering `bytes`.
    pub commands: Vec<Command>,
    /// Command index range of each sheet's program.
    pub sheets: Vec<Range<usize>>,
    /// Whether the device feeds sheets itself (then one file holds all).
    pub sheet_feeder: bool,
    /// Number of strokes (pen-down chains).
    pub strokes: u32,
}

/// Options for [`write_job`].
#[derive(Debug, Clone, PartialEq, Default)]
pub struct JobOptions {
    /// Device paper to use; default: the one matching each sheet.
    pub paper: Option<String>,
    /// Clip drawings to the hard-clip area instead of refusing them.
    pub clip: bool,
    /// Draw layer i with pen `1 + i % pens` (e.g. frames overlaid in
    /// colours). Off by default: every layer is drawn with pen 1, so a
    /// plotter with one pen loaded never reaches for an empty stall and
    /// drops lines. Refused for a coloured deck, whose colours choose.
    pub pen_per_layer: bool,
    /// For a coloured deck: which pen draws which colour (the colours it
    /// leaves out take free stalls in order of first use).
    pub pens: super::PenMap,
    /// A carousel with fewer stalls than colours: the colours past them
    /// share the last stall, the job pausing for the operator to swap the
    /// pen in it (else such a job is refused).
    pub swap_pens: bool,
}

impl Job {
    /// An empty job.
    pub fn new(protocol: Protocol, sheet_feeder: bool) -> Self {
        Job {
            protocol,
            bytes: Vec::new(),
            commands: Vec::new(),
            sheets: Vec::new(),
            sheet_feeder,
            strokes: 0,
        }
    }

    /// Append a command with `bytes`.
    pub fn push(&mut self, kind: CommandKind, bytes: &[u8], stroke: Option<u32>) {
        let start = self.bytes.len();
        self.bytes.extend_from_slice(bytes);
        self.commands.push(Command {
            kind,
            start,
            len: bytes.len(),
            stroke,
        });
    }

    /// The bytes of `cmd`.
    pub fn command_bytes(&self, cmd: &Command) -> &[u8] {
        &self.bytes[cmd.start..cmd.start + cmd.len]
    }

    /// Everything, as a link streams it (sync points and feeder commands
    /// included; pauses carry no bytes).
    pub fn stream_bytes(&self) -> &[u8] {
        &self.bytes
    }

    /// The bytes of sheet `i`'s program (empty when there is no such sheet).
    pub fn sheet_bytes(&self, i: usize) -> &[u8] {
        let Some(r) = self.sheets.get(i) else {
            return &[];
        };
        if r.is_empty() {
            return &[];
        }
        let a = self.commands[r.start].start;
        let last = &self.commands[r.end - 1];
        &self.bytes[a..last.start + last.len]
    }

    /// What to write to disk: with a sheet feeder (or a single sheet) one
    /// file holding every sheet and the page advances between them; else
    /// one file per sheet. Sync points are left out (nobody reads replies
    /// from a file).
    pub fn files(&self) -> Vec<Vec<u8>> {
        if self.sheet_feeder || self.sheets.len() <= 1 {
            let mut out = Vec::with_capacity(self.bytes.len());
            for c in &self.commands {
                if c.kind != CommandKind::Sync {
                    out.extend_from_slice(self.command_bytes(c));
                }
            }
            vec![out]
        } else {
            (0..self.sheets.len())
                .map(|i| self.sheet_bytes(i).to_vec())
                .collect()
        }
    }

    /// Indices of the sync-point commands.
    pub fn sync_points(&self) -> impl Iterator<Item = usize> + '_ {
        self.commands
            .iter()
            .enumerate()
            .filter(|(_, c)| c.kind == CommandKind::Sync)
            .map(|(i, _)| i)
    }
}

/// Map every sheet onto the device (refusing before any output when a
/// drawing does not fit and `opts.clip` is off) and write the job in the
/// profile's protocol.
///
/// ```
/// use glam::DVec2;
/// use ovoid::device::{DeviceRegistry, JobOptions, Protocol, write_job};
/// use ovoid::geom::Polyline;
/// use ovoid::page::{Layer, Paper, Sheet};
///
/// let square = Polyline::closed(vec![
///     DVec2::new(50.0, 50.0),
///     DVec2::new(150.0, 50.0),
///     DVec2::new(150.0, 150.0),
///     DVec2::new(50.0, 150.0),
/// ]);
/// let sheet = Sheet {
///     paper: Paper::new("a4", 210.0, 297.0),
///     layers: vec![Layer::new("square", vec![square])],
/// };
/// let registry = DeviceRegistry::builtin()?;
/// let plotter = registry.get("hp7475a")?;
/// let job = write_job(&[sheet], plotter, &JobOptions::default())?;
/// assert_eq!(job.protocol, Protocol::Hpgl);
/// assert_eq!((job.sheets.len(), job.strokes), (1, 1));
/// assert!(String::from_utf8_lossy(job.stream_bytes()).contains("PD"));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn write_job(
    sheets: &[Sheet],
    profile: &DeviceProfile,
    opts: &JobOptions,
) -> Result<Job, DeviceError> {
    if sheets.is_empty() {
        return Err(DeviceError::Empty);
    }
    let mut mapped: Vec<DeviceSheet> = sheets
        .iter()
        .enumerate()
        .map(|(i, s)| map_sheet(s, i, profile, opts.paper.as_deref(), opts.clip))
        .collect::<Result<_, _>>()?;
    let had_lines = sheets
        .iter()
        .flat_map(|s| &s.layers)
        .any(|l| !l.lines.is_empty());
    let kept = mapped
        .iter()
        .flat_map(|s| &s.layers)
        .any(|l| !l.lines.is_empty());
    if opts.clip && had_lines && !kept {
        let p = &mapped[0].placement;
        let (lo, hi) = p.clip_on_page();
        return Err(DeviceError::ClippedAway {
            device: profile.model.clone(),
            paper: p.paper.name.clone(),
            xmin: lo.x,
            xmax: hi.x,
            ymin: lo.y,
            ymax: hi.y,
        });
    }
    // The colours in order of first use (the layers' numbers say it).
    let mut colours: Vec<(usize, crate::colour::Rgb)> = sheets
        .iter()
        .flat_map(|s| &s.layers)
        .filter_map(|l| Some((l.number?, l.colour?)))
        .collect();
    colours.sort_unstable();
    colours.dedup();
    if !colours.is_empty() {
        if opts.pen_per_layer {
            return Err(DeviceError::PenPerLayerWithColours);
        }
        let order: Vec<_> = colours.iter().map(|&(_, c)| c).collect();
        let pens = super::assign_pens(&order, &opts.pens, profile, opts.swap_pens)?;
        for layer in mapped.iter_mut().flat_map(|s| s.layers.iter_mut()) {
            if let Some(c) = layer.colour {
                layer.pen = pens.iter().find(|&&(k, _)| k == c).map_or(1, |&(_, p)| p);
            }
        }
    } else if !opts.pen_per_layer {
        for layer in mapped.iter_mut().flat_map(|s| s.layers.iter_mut()) {
            layer.pen = 1;
        }
    }
    Ok(match profile.gcode() {
        None => super::hpgl::write_hpgl(&mapped, profile, opts.swap_pens),
        Some(gcode) => super::gcode::write_gcode(&mapped, profile, gcode, opts),
    })
}
