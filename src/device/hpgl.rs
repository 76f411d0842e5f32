//! The HP-GL writer.
//!
//! Per sheet: `IN;`, the profile's and paper's start instructions, then per
//! layer `SP n;` and per stroke a pen-up move to its start and `PD` through
//! its points, then `PU;`, an optional park move, `SP0;` (pen stored) and
//! `IN;` (plotter left initialised).
//!
//! Coordinates are integer plotter units. Every point is rounded on its
//! absolute position first; relative deltas are differences of rounded
//! absolutes, so error cannot accumulate. Each stroke uses whichever of
//! absolute (`PA`) and relative (`PR`) coordinates gives fewer bytes, the
//! mode switch counted. A long stroke is split over several `PD`
//! instructions of at most a quarter of the device's buffer (32 to 256
//! bytes, [`instruction_cap`]): the plotter draws an instruction once it has
//! read it whole, so on a slow line a long one keeps the pen waiting for its
//! last byte while the buffer could be feeding it.

use glam::DVec2;

use super::fmt::push_int;
use super::job::{CommandKind, Job};
use super::mapping::DeviceSheet;
use super::profile::{DeviceProfile, Protocol};
use crate::protocol::hpgl::JOB_SYNC;

/// An integer point in plotter units.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct IVec2 {
    x: i32,
    y: i32,
}

impl IVec2 {
    fn new(x: i32, y: i32) -> Self {
        IVec2 { x, y }
    }
}

impl std::ops::Sub for IVec2 {
    type Output = IVec2;
    fn sub(self, o: IVec2) -> IVec2 {
        IVec2::new(self.x - o.x, self.y - o.y)
    }
}

/// Write the HP-GL job for sheets already mapped to `profile`.
///
/// A coloured layer whose stall holds another colour's pen (a one-pen
/// plotter, or `swap` with more colours than stalls) is preceded by a
/// pause for the operator to put its pen in ([`CommandKind::ChangePen`]),
/// the pen up and parked first.
pub fn write_hpgl(sheets: &[DeviceSheet], profile: &DeviceProfile, swap: bool) -> Job {
    let mut w = Writer {
        job: Job::new(Protocol::Hpgl, profile.sheet_feeder),
        max: instruction_cap(profile.serial.buffer_bytes),
        pos: None,
        relative: false,
        pen_down: false,
        abs: Vec::new(),
        rel: Vec::new(),
        pts: Vec::new(),
    };
    let mut stroke = 0u32;
    // The colour of the pen in each stall (index pen - 1), once known.
    let mut stalls: Vec<Option<crate::colour::Rgb>> = vec![None; profile.pens as usize];
    for (si, sheet) in sheets.iter().enumerate() {
        if si > 0 {
            w.job.push(CommandKind::Sync, JOB_SYNC, None);
            if profile.sheet_feeder {
                w.job.push(CommandKind::PageAdvance, b"PG;", None);
            } else {
                w.job.push(CommandKind::Pause, b"", None);
            }
        }
        let first = w.job.commands.len();
        w.job.push(CommandKind::Setup, b"IN;", None);
        w.pos = None;
        w.relative = false;
        w.pen_down = false;
        for s in profile.start.iter().chain(&sheet.placement.paper.start) {
            w.job.push(CommandKind::Setup, s.as_bytes(), None);
        }
        let mut pen = 0;
        for layer in &sheet.layers {
            if layer.lines.is_empty() {
                continue;
            }
            let stall = (layer.pen as usize).checked_sub(1);
            if let (Some(colour), Some(s)) = (
                layer.colour.filter(|_| profile.pens == 1 || swap),
                stall.filter(|&s| s < stalls.len()),
            ) {
                // A stall holding another colour's pen: the operator's pen
                // change, the pen up (and parked) first.
                if stalls[s].is_some_and(|h| h != colour) {
                    w.pen_up();
                    if let Some(k) = sheet.placement.paper.park {
                        w.park(k);
                    }
                    // The pen back in its stall, where the operator swaps
                    // it; it is selected again after.
                    w.job.push(CommandKind::SelectPen(0), b"SP0;", None);
                    pen = 0;
                    w.job.push(CommandKind::Sync, JOB_SYNC, None);
                    w.job.push(
                        CommandKind::ChangePen {
                            pen: layer.pen,
                            colour,
                        },
                        b"",
                        None,
                    );
                }
                stalls[s] = Some(colour);
            }
            if layer.pen != pen {
                w.pen_up();
                pen = layer.pen;
                let mut b = b"SP".to_vec();
                push_int(&mut b, i64::from(pen));
                b.push(b';');
                w.job.push(CommandKind::SelectPen(pen), &b, None);
            }
            for line in &layer.lines {
                w.stroke(line, stroke);
                stroke += 1;
            }
        }
        w.pen_up();
        if let Some(k) = sheet.placement.paper.park {
            w.park(k);
        }
        for s in &profile.end {
            w.job.push(CommandKind::End, s.as_bytes(), None);
        }
        w.job.push(CommandKind::End, b"SP0;", None);
        w.job.push(CommandKind::End, b"IN;", None);
        let end = w.job.commands.len();
        w.job.sheets.push(first..end);
    }
    w.job.push(CommandKind::Sync, JOB_SYNC, None);
    w.job.strokes = stroke;
    w.job
}

/// The longest `PD` instruction written for a device buffer of `buffer`
/// bytes: a quarter of it, at least 32 bytes (never more than the buffer)
/// and at most 256. Each split costs 3 bytes (`;PD`), about 1 % at 256.
pub fn instruction_cap(buffer: usize) -> usize {
    (buffer / 4).clamp(32.min(buffer), 256)
}

struct Writer {
    job: Job,
    max: usize,
    /// The rounded position the plotter's pen is at, when known.
    pos: Option<IVec2>,
    relative: bool,
    pen_down: bool,
    abs: Vec<u8>,
    rel: Vec<u8>,
    pts: Vec<IVec2>,
}

impl Writer {
    fn pen_up(&mut self) {
        if self.pen_down {
            self.job.push(CommandKind::PenUp, b"PU;", None);
            self.pen_down = false;
        }
    }

    /// The pen (already up) to the park position `k`, in absolute
    /// coordinates; the pen's position is then left unknown, so the next
    /// stroke starts absolute.
    fn park(&mut self, k: [f64; 2]) {
        self.set_mode(false, None);
        let mut b = b"PU".to_vec();
        push_pair(&mut b, IVec2::new(k[0] as i32, k[1] as i32));
        b.push(b';');
        self.job.push(CommandKind::End, &b, None);
        self.pos = None;
    }

    fn set_mode(&mut self, relative: bool, stroke: Option<u32>) {
        if relative != self.relative {
            self.job.push(
                CommandKind::Setup,
                if relative { b"PR;" } else { b"PA;" },
                stroke,
            );
            self.relative = relative;
        }
    }

    fn stroke(&mut self, line: &[DVec2], stroke: u32) {
        self.pts.clear();
        for p in line {
            let q = IVec2::new(p.x.round() as i32, p.y.round() as i32);
            if self.pts.last() != Some(&q) {
                self.pts.push(q);
            }
        }
        let Some(&start) = self.pts.first() else {
            return;
        };
        // Encode both ways; keep the shorter (mode switch included).
        let pts = std::mem::take(&mut self.pts);
        let mut abs = std::mem::take(&mut self.abs);
        let mut rel = std::mem::take(&mut self.rel);
        abs.clear();
        rel.clear();
        let mut abs_cmds = Vec::new();
        let mut rel_cmds = Vec::new();
        encode(&pts, None, self.max, &mut abs, &mut abs_cmds);
        let use_rel = match self.pos {
            Some(from) => {
                encode(&pts, Some(from), self.max, &mut rel, &mut rel_cmds);
                let switch = |to_rel: bool| if self.relative == to_rel { 0 } else { 3 };
                rel.len() + switch(true) < abs.len() + switch(false)
            }
            None => false,
        };
        self.set_mode(use_rel, Some(stroke));
        let (buf, cmds) = if use_rel {
            (&rel, &rel_cmds)
        } else {
            (&abs, &abs_cmds)
        };
        for (i, r) in cmds.iter().enumerate() {
            let kind = match i {
                0 => CommandKind::Travel,
                1 => CommandKind::PenDown,
                _ => CommandKind::Draw,
            };
            self.job.push(kind, &buf[r.clone()], Some(stroke));
        }
        self.pen_down = true;
        self.pos = pts.last().copied().or(Some(start));
        self.pts = pts;
        self.abs = abs;
        self.rel = rel;
    }
}

/// Encode `PU p0; PD p1,…;` into `buf`, one range per instruction in
/// `cmds`; relative to `from` when given. `PD` instructions are split so
/// none is longer than `max` bytes. A single point gets `PD;`.
fn encode(
    pts: &[IVec2],
    from: Option<IVec2>,
    max: usize,
    buf: &mut Vec<u8>,
    cmds: &mut Vec<std::ops::Range<usize>>,
) {
    let mut prev = from;
    let mut put = |buf: &mut Vec<u8>, p: IVec2| {
        let v = match prev {
            Some(f) => p - f,
            None => p,
        };
        if from.is_some() {
            prev = Some(p);
        }
        push_pair(buf, v);
    };
    let s = buf.len();
    buf.extend_from_slice(b"PU");
    put(buf, pts[0]);
    buf.push(b';');
    cmds.push(s..buf.len());
    if pts.len() == 1 {
        let s = buf.len();
        buf.extend_from_slice(b"PD;");
        cmds.push(s..buf.len());
        return;
    }
    let mut s = buf.len();
    buf.extend_from_slice(b"PD");
    let mut scratch = Vec::with_capacity(16);
    for &p in &pts[1..] {
        scratch.clear();
        put(&mut scratch, p);
        let open = buf.len() - s > 2;
        // +1 for the comma, +1 for the closing ';'.
        if open && buf.len() - s + 1 + scratch.len() + 1 > max {
            buf.push(b';');
            cmds.push(s..buf.len());
            s = buf.len();
            buf.extend_from_slice(b"PD");
        }
        if buf.len() - s > 2 {
            buf.push(b',');
        }
        buf.extend_from_slice(&scratch);
    }
    buf.push(b';');
    cmds.push(s..buf.len());
}

fn push_pair(buf: &mut Vec<u8>, v: IVec2) {
    push_int(buf, i64::from(v.x));
    buf.push(b',');
    push_int(buf, i64::from(v.y));
}

#[cfg(test)]
mod tests {
    use super::*;

    fn enc(pts: &[(i32, i32)], from: Option<(i32, i32)>, max: usize) -> Vec<String> {
        let pts: Vec<IVec2> = pts.iter().map(|&(x, y)| IVec2::new(x, y)).collect();
        let mut buf = Vec::new();
        let mut cmds = Vec::new();
        encode(
            &pts,
            from.map(|(x, y)| IVec2::new(x, y)),
            max,
            &mut buf,
            &mut cmds,
        );
        cmds.into_iter()
            .map(|r| String::from_utf8(buf[r].to_vec()).unwrap())
            .collect()
    }

    #[test]
    fn absolute_and_relative_encodings_by_hand() {
        assert_eq!(
            enc(&[(10, 20), (30, 20), (30, 50)], None, 100),
            ["PU10,20;", "PD30,20,30,50;"]
        );
        assert_eq!(
            enc(&[(10, 20), (30, 20), (30, 50)], Some((0, 0)), 100),
            ["PU10,20;", "PD20,0,0,30;"]
        );
        assert_eq!(enc(&[(5, 5)], None, 100), ["PU5,5;", "PD;"]);
    }

    #[test]
    fn long_strokes_split_within_the_buffer() {
        let pts: Vec<(i32, i32)> = (0..10).map(|i| (1000 + i, 2000)).collect();
        // "PD1001,2000,1002,2000;" is 22 bytes; a 22-byte limit holds two pairs.
        let cmds = enc(&pts, None, 22);
        assert_eq!(cmds[1], "PD1001,2000,1002,2000;");
        assert!(cmds.iter().all(|c| c.len() <= 22));
        assert_eq!(cmds.len(), 1 + 5);
    }

    #[test]
    fn instructions_are_a_quarter_of_the_buffer_within_32_to_256_bytes() {
        // HP 7475A (1 KB), 7470A (255 bytes), 7440A (60 bytes).
        assert_eq!(instruction_cap(1024), 256);
        assert_eq!(instruction_cap(12800), 256);
        assert_eq!(instruction_cap(255), 63);
        assert_eq!(instruction_cap(60), 32);
        assert_eq!(instruction_cap(20), 20);
    }

    #[test]
    fn a_long_stroke_for_the_7475a_goes_in_instructions_of_at_most_256_bytes() {
        use crate::device::{Command, DeviceRegistry};
        let p = DeviceRegistry::builtin()
            .unwrap()
            .get("hp7475a")
            .unwrap()
            .clone();
        // A 400-point zigzag: about 4 KB of coordinates in one stroke.
        let line: Vec<DVec2> = (0..400)
            .map(|i| {
                DVec2::new(
                    1000.0 + 10.0 * f64::from(i),
                    2000.0 + f64::from(i % 2) * 3000.0,
                )
            })
            .collect();
        let sheet = DeviceSheet {
            placement: crate::sim::default_placement(&p),
            layers: vec![crate::device::mapping::DeviceLayer {
                name: "1".into(),
                pen: 1,
                colour: None,
                lines: vec![line],
            }],
        };
        let job = write_hpgl(&[sheet], &p, false);
        let pd: Vec<&Command> = job
            .commands
            .iter()
            .filter(|c| matches!(c.kind, CommandKind::PenDown | CommandKind::Draw))
            .collect();
        assert!(pd.len() >= 16, "{} instructions", pd.len());
        for c in pd {
            let b = job.command_bytes(c);
            assert!(
                b.len() <= 256 && b.starts_with(b"PD"),
                "{}",
                String::from_utf8_lossy(b)
            );
        }
    }
}
