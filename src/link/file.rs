//! An existing HP-GL or G-code file as a [`Job`]: split into commands by
//! the protocol, with stroke numbers so it can be checkpointed and resumed
//! like a job written from a deck.
//!
//! HP-GL: one command per instruction (up to `;`); `PU` with coordinates is
//! a travel that leads to a new stroke, a `PD` after the pen was up starts
//! it. G-code: one command per line; `G0` is a travel leading to a new
//! stroke; the non-motion lines just before it are the lift, those after it
//! the lowering; lines before the first travel are setup.

use crate::device::{CommandKind, Job, Protocol};

/// Split `bytes` in `protocol` into a one-sheet job.
pub fn file_job(bytes: &[u8], protocol: Protocol) -> Job {
    let mut job = Job::new(protocol, false);
    match protocol {
        Protocol::Hpgl => hpgl(bytes, &mut job),
        Protocol::Gcode => gcode(bytes, &mut job),
    }
    let n = job.commands.len();
    job.sheets.push(0..n);
    job
}

fn hpgl(bytes: &[u8], job: &mut Job) {
    let mut stroke: Option<u32> = None;
    let mut pen_down = false;
    let mut start = 0;
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == 0x1b {
            // Device-control: up to ':' or two bytes after "ESC.".
            let mut j = (i + 3).min(bytes.len());
            if let Some(k) = bytes[i..].iter().position(|&b| b == b':') {
                let letter = bytes.get(i + 2).copied().unwrap_or(0).to_ascii_uppercase();
                if b"@HIMNPST".contains(&letter) {
                    j = i + k + 1;
                }
            }
            i = j;
            continue;
        }
        if bytes[i] != b';' {
            i += 1;
            continue;
        }
        i += 1;
        let cmd = &bytes[start..i];
        let text = String::from_utf8_lossy(cmd).trim().to_ascii_uppercase();
        let has_params = text.len() > 3;
        let kind = if text.starts_with("PU") && has_params {
            pen_down = false;
            stroke = Some(stroke.map_or(0, |s| s + 1));
            CommandKind::Travel
        } else if text.starts_with("PU") {
            pen_down = false;
            CommandKind::PenUp
        } else if text.starts_with("PD") {
            let k = if pen_down {
                CommandKind::Draw
            } else {
                CommandKind::PenDown
            };
            pen_down = true;
            k
        } else if let Some(n) = text.strip_prefix("SP") {
            pen_down = false;
            CommandKind::SelectPen(n.trim_end_matches(';').trim().parse().unwrap_or(0))
        } else if text.starts_with("OA") {
            CommandKind::Sync
        } else {
            CommandKind::Setup
        };
        let s = match kind {
            CommandKind::Travel | CommandKind::PenDown | CommandKind::Draw => stroke,
            _ => None,
        };
        job.push(kind, cmd, s);
        start = i;
    }
    if start < bytes.len() && !bytes[start..].iter().all(u8::is_ascii_whitespace) {
        job.push(CommandKind::End, &bytes[start..], None);
    }
    job.strokes = stroke.map_or(0, |s| s + 1);
}

fn gcode(bytes: &[u8], job: &mut Job) {
    let lines: Vec<&[u8]> = bytes.split_inclusive(|&b| b == b'\n').collect();
    let word = |l: &[u8]| -> String {
        let t = String::from_utf8_lossy(l).to_ascii_uppercase();
        t.split([';', '(']).next().unwrap_or("").trim().to_string()
    };
    let is_travel = |t: &str| t.starts_with("G0 ") || t.starts_with("G00 ") || t == "G0";
    let is_draw = |t: &str| t.starts_with("G1 ") || t.starts_with("G01 ");
    let mut kinds = vec![CommandKind::Setup; lines.len()];
    let mut strokes = vec![None; lines.len()];
    let mut stroke: Option<u32> = None;
    let mut after_travel = false;
    for (i, l) in lines.iter().enumerate() {
        let t = word(l);
        if is_travel(&t) {
            stroke = Some(stroke.map_or(0, |s| s + 1));
            kinds[i] = CommandKind::Travel;
            after_travel = true;
            // The non-motion lines just before are the lift.
            let mut k = i;
            while k > 0 && kinds[k - 1] == CommandKind::Draw && !is_draw(&word(lines[k - 1])) {
                k -= 1;
                kinds[k] = CommandKind::PenUp;
            }
        } else if stroke.is_some() {
            kinds[i] = if after_travel && !is_draw(&t) {
                CommandKind::PenDown
            } else {
                after_travel = false;
                CommandKind::Draw
            };
        }
        strokes[i] = match kinds[i] {
            CommandKind::Setup | CommandKind::PenUp => None,
            _ => stroke,
        };
    }
    for (i, l) in lines.iter().enumerate() {
        job.push(kinds[i], l, strokes[i]);
    }
    job.strokes = stroke.map_or(0, |s| s + 1);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hpgl_strokes_and_kinds() {
        let job = file_job(
            b"IN;SP1;PU10,10;PD20,20;PD30,30;PU;PU40,40;PD50,50;SP0;",
            Protocol::Hpgl,
        );
        let kinds: Vec<CommandKind> = job.commands.iter().map(|c| c.kind).collect();
        use CommandKind::*;
        assert_eq!(
            kinds,
            vec![
                Setup,
                SelectPen(1),
                Travel,
                PenDown,
                Draw,
                PenUp,
                Travel,
                PenDown,
                SelectPen(0)
            ]
        );
        assert_eq!(job.strokes, 2);
        assert_eq!(job.commands[7].stroke, Some(1));
    }

    #[test]
    fn gcode_lift_travel_lower() {
        let g = b"G21\nG90\nM5\nG0 X1 Y1\nM3 S1000\nG4 P0.1\nG1 X2 Y2 F100\nM5\nG4 P0.1\nG0 X3 Y3\nM3\nG1 X4 Y4\n";
        let job = file_job(g, Protocol::Gcode);
        use CommandKind::*;
        let kinds: Vec<CommandKind> = job.commands.iter().map(|c| c.kind).collect();
        assert_eq!(
            kinds,
            vec![
                Setup, Setup, Setup, Travel, PenDown, PenDown, Draw, PenUp, PenUp, Travel, PenDown,
                Draw
            ]
        );
        assert_eq!(job.strokes, 2);
        assert_eq!(job.bytes, g.to_vec());
    }
}
