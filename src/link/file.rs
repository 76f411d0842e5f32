//! An existing HP-GL or G-code file as a [`Job`]: split into commands by
//! the protocol, with stroke numbers so it can be checkpointed and resumed
//! like a job written from a deck.
//!
//! HP-GL (read by [`crate::protocol::hpgl`]'s tokenizer): one command per
//! `;` outside labels and device-control sequences, named by its first
//! instruction; `PU` with coordinates is a travel that leads to a new
//! stroke, a `PD` after the pen was up starts it. G-code: one command per
//! line; a line whose first word ([`crate::protocol::gcode`]) is `G0` is a
//! travel leading to a new stroke; the non-motion lines just before it are
//! the lift, those after it the lowering; lines before the first travel are
//! setup. `M0` and `M1` (a pause for the operator) are the host's pauses, as
//! in a job written from a deck: the link asks the operator there and does
//! not send them (Grbl would hold until a cycle start, Marlin until its
//! button is pressed).

use crate::device::{CommandKind, Job, Protocol};
use crate::protocol::gcode;
use crate::protocol::hpgl::{self, Token};

/// Split `bytes` in `protocol` into a one-sheet job.
pub fn file_job(bytes: &[u8], protocol: Protocol) -> Job {
    let mut job = Job::new(protocol, false);
    match protocol {
        Protocol::Hpgl => hpgl(bytes, &mut job),
        Protocol::Gcode => gcode(bytes, &mut job),
    }
    number_strokes(&mut job);
    let n = job.commands.len();
    job.sheets.push(0..n);
    job
}

/// Number the strokes as the writers do: a stroke is a travel followed by
/// drawing. A travel with nothing drawn before the next one (the park move
/// at the end, or a travel that leads to another) starts no stroke, so
/// `render`, `sim` and `send` count the same strokes in the same file.
fn number_strokes(job: &mut Job) {
    // HP-GL's first `PD` draws; G-code's lowering lines (`M3`, a dwell) do
    // not, its `G1` lines do.
    let hpgl = job.protocol == Protocol::Hpgl;
    let draws = |k: CommandKind| k == CommandKind::Draw || (hpgl && k == CommandKind::PenDown);
    let marks = |k: CommandKind| matches!(k, CommandKind::PenDown | CommandKind::Draw);
    let mut next = 0u32;
    let mut current: Option<u32> = None;
    for i in 0..job.commands.len() {
        let kind = job.commands[i].kind;
        if kind == CommandKind::Travel {
            let leads_to_drawing = job.commands[i + 1..]
                .iter()
                .take_while(|c| c.kind != CommandKind::Travel)
                .any(|c| draws(c.kind));
            current = leads_to_drawing.then(|| {
                next += 1;
                next - 1
            });
            job.commands[i].stroke = current;
        } else if marks(kind) {
            job.commands[i].stroke = current;
        }
    }
    job.strokes = next;
}

fn hpgl(bytes: &[u8], job: &mut Job) {
    let mut pen_down = false;
    let mut start = 0;
    // The first instruction of the command under way: mnemonic, whether it
    // has parameters, and its pen number.
    let mut first: Option<([u8; 2], bool, u32)> = None;
    hpgl::lex(bytes, |t| {
        if first.is_none() {
            first = match &t {
                Token::Instruction(i) => {
                    let pen = match i.params {
                        [p] if p.fract() == 0.0 && (0.0..=f64::from(u32::MAX)).contains(p) => {
                            *p as u32
                        }
                        _ => 0,
                    };
                    Some((i.mnemonic, !i.params.is_empty(), pen))
                }
                Token::Separator { .. } => None,
                // A label, a device-control sequence or garbage first: setup.
                _ => Some(([0; 2], false, 0)),
            };
        }
        if !t.ends_command() {
            return;
        }
        let Some(end) = t.end() else { return };
        let kind = match first.take() {
            Some((m, params, pen)) => match &m {
                b"PU" if params => {
                    pen_down = false;
                    CommandKind::Travel
                }
                b"PU" => {
                    pen_down = false;
                    CommandKind::PenUp
                }
                b"PD" => {
                    let k = if pen_down {
                        CommandKind::Draw
                    } else {
                        CommandKind::PenDown
                    };
                    pen_down = true;
                    k
                }
                b"SP" => {
                    pen_down = false;
                    CommandKind::SelectPen(pen)
                }
                b"OA" => CommandKind::Sync,
                _ => CommandKind::Setup,
            },
            None => CommandKind::Setup,
        };
        // Strokes are numbered once the commands are known ([`number_strokes`]).
        job.push(kind, &bytes[start..end], None);
        start = end;
    });
    if start < bytes.len() && !bytes[start..].iter().all(u8::is_ascii_whitespace) {
        job.push(CommandKind::End, &bytes[start..], None);
    }
}

fn gcode(bytes: &[u8], job: &mut Job) {
    let lines: Vec<&[u8]> = bytes.split_inclusive(|&b| b == b'\n').collect();
    // Each line's first word, read once.
    let first: Vec<Option<gcode::Word>> = lines
        .iter()
        .map(|l| gcode::words(l).first().copied())
        .collect();
    let is = |i: usize, letter: u8, value: f64| first[i].is_some_and(|w| w.is(letter, value));
    let is_travel = |i: usize| is(i, b'G', 0.0);
    let is_draw = |i: usize| is(i, b'G', 1.0);
    let is_pause = |i: usize| is(i, b'M', 0.0) || is(i, b'M', 1.0);
    let mut kinds = vec![CommandKind::Setup; lines.len()];
    let mut travelled = false;
    let mut after_travel = false;
    for i in 0..lines.len() {
        if is_pause(i) {
            kinds[i] = CommandKind::Pause;
        } else if is_travel(i) {
            travelled = true;
            kinds[i] = CommandKind::Travel;
            after_travel = true;
            // The non-motion lines just before are the lift (a pause among
            // them stays a pause).
            let mut k = i;
            while k > 0 {
                match kinds[k - 1] {
                    CommandKind::Pause => k -= 1,
                    CommandKind::Draw if !is_draw(k - 1) => {
                        k -= 1;
                        kinds[k] = CommandKind::PenUp;
                    }
                    _ => break,
                }
            }
        } else if travelled {
            kinds[i] = if after_travel && !is_draw(i) {
                CommandKind::PenDown
            } else {
                after_travel = false;
                CommandKind::Draw
            };
        }
    }
    // Strokes are numbered once the commands are known ([`number_strokes`]).
    for (i, l) in lines.iter().enumerate() {
        job.push(kinds[i], l, None);
    }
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
    fn m0_and_m1_are_the_operators_pauses_and_draw_no_stroke() {
        // As the writers lay out a pen change (park, pause, next travel),
        // and a pause between a stroke and its lift.
        let g = b"G21\nG0 X1 Y1\nM3\nG1 X2 Y2\nM5\nG0 X0 Y0\nM0 ; put in the #c82828 pen\nG0 X3 Y3\nM3\nG1 X4 Y4\nM1\nM5\nG0 X0 Y0\nM30\n";
        let job = file_job(g, Protocol::Gcode);
        let kinds: Vec<CommandKind> = job.commands.iter().map(|c| c.kind).collect();
        use CommandKind::*;
        assert_eq!(
            kinds,
            vec![
                Setup, Travel, PenDown, Draw, PenUp, Travel, Pause, Travel, PenDown, Draw, Pause,
                PenUp, Travel, PenDown
            ]
        );
        assert_eq!(job.strokes, 2);
    }

    #[test]
    fn a_travel_that_draws_nothing_starts_no_stroke() {
        // The park move at the end, and a travel straight to another.
        let g = b"G21\nG0 X1 Y1\nM3\nG1 X2 Y2\nM5\nG0 X5 Y5\nG0 X3 Y3\nM3\nG1 X4 Y4\nM5\nG0 X0 Y0\nM2\n";
        let job = file_job(g, Protocol::Gcode);
        assert_eq!(job.strokes, 2);
        let travels: Vec<Option<u32>> = job
            .commands
            .iter()
            .filter(|c| c.kind == CommandKind::Travel)
            .map(|c| c.stroke)
            .collect();
        assert_eq!(travels, vec![Some(0), None, Some(1), None]);
        let h = b"IN;SP1;PU10,10;PD20,20;PU;PU40,40;PD50,50;PU;PU0,0;SP0;";
        let job = file_job(h, Protocol::Hpgl);
        assert_eq!(job.strokes, 2);
        assert_eq!(job.commands.last().map(|c| c.stroke), Some(None));
    }

    #[test]
    fn a_written_job_read_back_has_the_writers_strokes() {
        use crate::device::{DeviceRegistry, JobOptions};
        use crate::render::{RenderOptions, device_job};
        let deck = crate::deck::parse_str(
            "ellipsoid a 20 30 10\nellipsoid b 10 10 10\njoint j a 0 30 0 b 0 -10 0\n\
             view 0 20 300\nshift 0 0 300\ndraw\n",
            "t.deck",
            &crate::deck::MemoryLoader::new(),
        )
        .unwrap();
        let registry = DeviceRegistry::builtin().unwrap();
        for profile in registry.iter() {
            let made = device_job(
                &deck,
                &RenderOptions::default(),
                profile,
                &JobOptions::default(),
            )
            .unwrap();
            let back = file_job(made.job.stream_bytes(), profile.protocol());
            assert!(made.job.strokes > 0, "{}", profile.name);
            assert_eq!(back.strokes, made.job.strokes, "{}", profile.name);
        }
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
