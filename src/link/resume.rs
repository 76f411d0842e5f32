//! Re-planning a job from a checkpoint: which command to continue from and
//! what the device must be told first (initialisation, pen, position, mode)
//! so the pen comes back up and moves cleanly before it goes down.

use crate::device::{CommandKind, Job, Protocol};
use crate::protocol::gcode;
use crate::protocol::hpgl::{self, Token};

/// Where a (resumed) run starts and what it sends first.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Plan {
    /// Commands sent before `start`, not part of the job's progress.
    pub preamble: Vec<Vec<u8>>,
    /// First job command to send.
    pub start: usize,
}

impl Plan {
    /// The whole job from its first command.
    pub fn full() -> Self {
        Plan {
            preamble: Vec::new(),
            start: 0,
        }
    }
}

/// Plan a run of `job` that continues at command `from` (a checkpoint: a
/// command boundary between strokes, where the pen is up or about to be
/// lifted by the next travel).
pub fn plan_resume(job: &Job, from: usize) -> Plan {
    let from = from.min(job.commands.len());
    let Some(sheet) = job.sheets.iter().find(|r| r.contains(&from)) else {
        // Between sheets (a sync, pause or page advance) or at the end.
        return Plan {
            preamble: Vec::new(),
            start: from,
        };
    };
    let first_travel =
        (sheet.start..sheet.end).find(|&i| job.commands[i].kind == CommandKind::Travel);
    if first_travel.is_none_or(|t| from <= t) {
        return Plan {
            preamble: Vec::new(),
            start: sheet.start,
        };
    }
    // The sheet's opening setup (initialise, profile and paper start).
    let mut preamble: Vec<Vec<u8>> = (sheet.start..sheet.end)
        .take_while(|&i| job.commands[i].kind == CommandKind::Setup)
        .map(|i| job.command_bytes(&job.commands[i]).to_vec())
        .collect();
    match job.protocol {
        Protocol::Hpgl => {
            let st = hpgl_state(job, sheet.start, from);
            if st.pen != 0 {
                preamble.push(format!("SP{};", st.pen).into_bytes());
            }
            preamble.push(format!("PA;PU{},{};", st.x, st.y).into_bytes());
            if st.relative {
                preamble.push(b"PR;".to_vec());
            }
        }
        Protocol::Gcode => {
            // The pen selection and the lift that ended the last stroke
            // done: pen up before the travel moves (absolute coordinates).
            let mut lift: Vec<usize> = (sheet.start..from)
                .rev()
                .take_while(|&i| job.commands[i].kind == CommandKind::PenUp)
                .collect();
            if lift.is_empty() {
                // Use the first lift of the sheet.
                lift = (sheet.start..sheet.end)
                    .skip_while(|&i| job.commands[i].kind != CommandKind::PenUp)
                    .take_while(|&i| job.commands[i].kind == CommandKind::PenUp)
                    .collect();
            }
            lift.sort_unstable();
            for i in lift {
                preamble.push(job.command_bytes(&job.commands[i]).to_vec());
            }
            // The modal feed the skipped lines set (Grbl refuses G1 without
            // one: error:22).
            if let Some(f) = (0..from)
                .rev()
                .find_map(|i| feed_of(job.command_bytes(&job.commands[i])))
            {
                preamble.push(format!("F{f}\n").into_bytes());
            }
        }
    }
    Plan {
        preamble,
        start: from,
    }
}

/// The colour of the pen a run from command `from` draws with when a pen
/// change for the operator ([`CommandKind::ChangePen`]) came before it:
/// that of the last such change (a run that starts at a change asks for
/// its pen there), and the stall it went in.
pub fn pen_due(job: &Job, from: usize) -> Option<(crate::colour::Rgb, u32)> {
    job.commands[..from.min(job.commands.len())]
        .iter()
        .rev()
        .find_map(|c| match c.kind {
            CommandKind::ChangePen { colour, pen } => Some((colour, pen)),
            _ => None,
        })
}

/// The `F` word of a G-code line, its number as written.
fn feed_of(line: &[u8]) -> Option<String> {
    let mut compact = Vec::with_capacity(line.len());
    gcode::compact(line, &mut compact);
    let (_, num) = gcode::scan(&compact)
        .map_while(Result::ok)
        .find(|(letter, _)| *letter == b'F')?;
    let plain = num.iter().all(|c| c.is_ascii_digit() || *c == b'.');
    plain.then(|| String::from_utf8_lossy(num).into_owned())
}

/// HP-GL state after commands `from..to`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct HpglState {
    /// Pen position, plotter units.
    pub x: i64,
    /// Pen position, plotter units.
    pub y: i64,
    /// Relative mode (`PR`).
    pub relative: bool,
    /// Selected pen.
    pub pen: u32,
}

/// Track `PA PR PU PD SP IN` over commands `from..to` of `job`.
pub fn hpgl_state(job: &Job, from: usize, to: usize) -> HpglState {
    let mut st = HpglState::default();
    for c in &job.commands[from..to] {
        hpgl::lex(job.command_bytes(c), |t| {
            let Token::Instruction(i) = t else { return };
            let (m, params) = (i.mnemonic, i.params);
            match &m {
                b"IN" => st = HpglState::default(),
                b"PA" | b"PR" | b"PU" | b"PD" => {
                    if &m == b"PA" {
                        st.relative = false;
                    } else if &m == b"PR" {
                        st.relative = true;
                    }
                    for p in params.chunks_exact(2) {
                        let (x, y) = (p[0].round() as i64, p[1].round() as i64);
                        // A file's numbers can be anything: saturate
                        // rather than overflow.
                        if st.relative {
                            st.x = st.x.saturating_add(x);
                            st.y = st.y.saturating_add(y);
                        } else {
                            st.x = x;
                            st.y = y;
                        }
                    }
                }
                b"SP" => st.pen = params.first().map_or(0, |&p| p.max(0.0) as u32),
                _ => {}
            }
        });
    }
    st
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn relative_moves_accumulate() {
        let mut job = Job::new(Protocol::Hpgl, false);
        job.push(CommandKind::Setup, b"IN;", None);
        job.push(CommandKind::SelectPen(2), b"SP2;", None);
        job.push(CommandKind::Travel, b"PU100,200;", Some(0));
        job.push(CommandKind::Setup, b"PR;", None);
        job.push(CommandKind::PenDown, b"PD10,-5,10,-5;", Some(0));
        job.push(CommandKind::Travel, b"PU-20,0;", Some(1));
        job.sheets.push(0..6);
        let st = hpgl_state(&job, 0, 5);
        assert_eq!(
            st,
            HpglState {
                x: 120,
                y: 190,
                relative: true,
                pen: 2
            }
        );
        let plan = plan_resume(&job, 5);
        assert_eq!(plan.start, 5);
        assert_eq!(
            plan.preamble,
            vec![
                b"IN;".to_vec(),
                b"SP2;".to_vec(),
                b"PA;PU120,190;".to_vec(),
                b"PR;".to_vec()
            ]
        );
        assert_eq!(plan_resume(&job, 2), Plan::full());
    }

    #[test]
    fn huge_relative_moves_saturate_instead_of_overflowing() {
        // From a fuzzed file: relative moves far beyond any device's range.
        let mut job = Job::new(Protocol::Hpgl, false);
        job.push(CommandKind::Setup, b"PR;", None);
        job.push(CommandKind::Travel, b"PU4444444444444444444444,1;", Some(0));
        job.push(
            CommandKind::PenDown,
            b"PD4444444444444444444444,-1;",
            Some(0),
        );
        job.push(
            CommandKind::Travel,
            b"PU-4444444444444444444444,0;",
            Some(1),
        );
        job.sheets.push(0..4);
        let st = hpgl_state(&job, 0, 3);
        assert_eq!((st.x, st.y), (i64::MAX, 0));
        let st = hpgl_state(&job, 0, 4);
        // i64::MAX, then i64::MIN: back to -1, without a panic.
        assert_eq!((st.x, st.y), (-1, 0));
        assert_eq!(plan_resume(&job, 3).start, 3);
    }
}
