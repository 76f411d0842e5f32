//! `ovoid sim FILE --device NAME`: run an HP-GL or G-code file through the
//! simulated plotter and report plot time, distances, pen lifts and device
//! errors; optionally draw what the plotter drew as SVG.

use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::{Context, bail};

use super::UsageError;
use super::devices::{check_language, registry};
use super::render::{DeviceArgs, DrawArgs, deck_job};
use ovoid::device::Placement;
use ovoid::output::files::{self, OutputFile};
use ovoid::render::DeviceJob;
use ovoid::sim::{DeviceCode, SimReport, simulate_job, simulate_on, svg::render_svg};

/// Arguments of `ovoid sim`.
#[derive(Debug, clap::Args)]
pub struct SimArgs {
    /// A deck (`.deck`: rendered and written for the device first), or an
    /// HP-GL or G-code file in the device's protocol.
    pub input: PathBuf,
    /// Write what was drawn as SVG (sheet 2 onwards to NAME-2.svg, …).
    #[arg(long, short = 'o', value_name = "SVG")]
    pub output: Option<PathBuf>,
    /// Draw pen-up moves in the SVG too.
    #[arg(long)]
    pub travel: bool,
    #[command(flatten)]
    pub target: DeviceArgs,
    #[command(flatten)]
    pub draw: DrawArgs,
}

/// Run `ovoid sim`, printing to stdout. Fails when the device reported
/// errors (after printing them).
pub fn run(args: &SimArgs) -> anyhow::Result<()> {
    let stdout = std::io::stdout();
    run_to(args, &mut stdout.lock())
}

/// Run `ovoid sim`, printing to `out`.
pub fn run_to(args: &SimArgs, out: &mut dyn Write) -> anyhow::Result<()> {
    let Some(name) = &args.target.device else {
        return Err(
            UsageError("sim needs --device NAME (`ovoid devices` lists them)".into()).into(),
        );
    };
    let reg = registry(args.target.devices.as_deref())?;
    let profile = reg.get(name)?;
    let is_deck = args
        .input
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("deck"));
    let (report, paper) = if is_deck {
        let DeviceJob {
            frames,
            sheets,
            job,
            ..
        } = deck_job(&args.input, &args.draw, profile, &args.target.job_options())?;
        let paper = Placement::new(profile, &sheets[0].paper, None)?.paper.name;
        writeln!(
            out,
            "frames:       {} on {} sheet(s)",
            frames.len(),
            sheets.len()
        )?;
        // Command by command: the paper changes between sheets are the
        // operator's, with no bytes for the device.
        (simulate_job(&job, profile, &paper)?, paper)
    } else {
        let bytes = std::fs::read(&args.input)
            .with_context(|| format!("reading {}", args.input.display()))?;
        check_language(&bytes, &args.input, profile, &reg)?;
        // The paper named by --paper when the device has it, else its first.
        let paper = match profile.paper(&args.draw.paper.name) {
            Ok(p) => p.name.clone(),
            Err(_) => match profile.papers.first() {
                Some(p) => p.name.clone(),
                None => bail!("device '{}' has no papers", profile.name),
            },
        };
        (simulate_on(&bytes, profile, &paper)?, paper)
    };
    writeln!(
        out,
        "device:       {} ({}) on {}",
        profile.model,
        profile.language_name(),
        paper
    )?;
    print_report(&report, out)?;
    if let Some(path) = &args.output {
        let files: Vec<OutputFile> = (0..report.record.sheets)
            .map(|sheet| OutputFile {
                path: sheet_path(path, sheet),
                bytes: render_svg(&report.record, sheet, args.travel).into_bytes(),
            })
            .collect();
        files::write_all(&files)?;
        for f in &files {
            writeln!(out, "wrote         {}", f.path.display())?;
        }
    }
    let errors = report.errors().count();
    if errors > 0 {
        bail!(
            "{}: the device reported {errors} error(s)",
            args.input.display()
        );
    }
    Ok(())
}

/// Print the figures of a simulated run.
pub fn print_report(r: &SimReport, out: &mut dyn Write) -> std::io::Result<()> {
    let rec = &r.record;
    writeln!(out, "bytes:        {} ({} commands)", r.bytes, r.commands)?;
    writeln!(out, "plot time:    {} ({:.1} s)", clock(r.time_s), r.time_s)?;
    writeln!(
        out,
        "pen down:     {:.1} mm in {} strokes",
        rec.pen_down_mm,
        rec.strokes.len()
    )?;
    writeln!(out, "pen up:       {:.1} mm", rec.pen_up_mm)?;
    writeln!(out, "pen lifts:    {}", rec.pen_downs)?;
    if rec.operator_pen_changes > 0 {
        writeln!(
            out,
            "pen changes:  {} by the operator (pen parked first: {:.1} s, and the operator's own time)",
            rec.operator_pen_changes, rec.pen_change_s
        )?;
    } else {
        writeln!(
            out,
            "pen changes:  {} ({:.1} s)",
            rec.pen_changes, rec.pen_change_s
        )?;
    }
    writeln!(out, "pauses:       {}", rec.pauses)?;
    writeln!(out, "sheets:       {}", rec.sheets)?;
    writeln!(out, "device errors: {}", r.errors().count())?;
    // Each kind of message at most a few times: a file the device cannot
    // read gives the same error thousands of times.
    let mut shown: Vec<(&DeviceCode, usize)> = Vec::new();
    let mut held = 0;
    for m in &r.messages {
        let seen = match shown.iter_mut().find(|(c, _)| *c == &m.code) {
            Some((_, n)) => {
                *n += 1;
                *n
            }
            None => {
                shown.push((&m.code, 1));
                1
            }
        };
        if seen <= SAME_SHOWN {
            writeln!(out, "  {m}")?;
        } else {
            held += 1;
        }
    }
    if held > 0 {
        writeln!(
            out,
            "  … and {held} more like these (each kind shown {SAME_SHOWN} times at most)"
        )?;
    }
    Ok(())
}

/// Messages of one kind shown before the rest are only counted.
const SAME_SHOWN: usize = 5;

/// `h:mm:ss` / `m:ss.s`.
fn clock(s: f64) -> String {
    let total = s.max(0.0);
    let h = (total / 3600.0).floor();
    let m = ((total - h * 3600.0) / 60.0).floor();
    let sec = total - h * 3600.0 - m * 60.0;
    if h > 0.0 {
        format!("{h}:{m:02}:{sec:04.1}")
    } else {
        format!("{m}:{sec:04.1}")
    }
}

fn sheet_path(path: &Path, sheet: u32) -> PathBuf {
    if sheet == 0 {
        return path.to_path_buf();
    }
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let ext = path
        .extension()
        .map(|e| format!(".{}", e.to_string_lossy()))
        .unwrap_or_default();
    path.with_file_name(format!("{stem}-{}{ext}", sheet + 1))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clock_formats() {
        assert_eq!(clock(83.44), "1:23.4");
        assert_eq!(clock(3725.0), "1:02:05.0");
        assert_eq!(
            sheet_path(Path::new("/t/a.svg"), 1),
            Path::new("/t/a-2.svg")
        );
    }
}
