//! `ovoid optimize IN.svg -o OUT.svg`: join, simplify and reorder the
//! strokes of any SVG for plotting.

use std::path::{Path, PathBuf};
use std::time::Duration;

use clap::Args;

use ovoid::input::{ReadOptions, read_svg_file_with};
use ovoid::optimize::{Improve, LayerStats, OptimizeOptions, PlotStats, optimize_sheet};
use ovoid::output::files::{OutputFile, write_all};
use ovoid::output::svg::{SvgOptions, sheet_to_string};
use ovoid::page::Sheet;

use super::UsageError;

/// The optimizer's switches, shared by `optimize`, `render` and `sim`.
#[derive(Debug, Clone, Args)]
pub struct OptimizeFlags {
    /// Join polylines whose ends are within this distance.
    #[arg(long, value_name = "MM", default_value_t = 0.05)]
    pub join_tolerance: f64,
    /// Drop vertices that move the drawing by at most this distance (for an
    /// SVG also the curve flattening tolerance; with a device, at least its
    /// resolution).
    #[arg(long, value_name = "MM", default_value_t = 0.01)]
    pub simplify_tolerance: f64,
    /// Do not join polylines.
    #[arg(long)]
    pub no_join: bool,
    /// Keep every vertex.
    #[arg(long)]
    pub no_simplify: bool,
    /// Keep the start point of closed polylines.
    #[arg(long)]
    pub no_reloop: bool,
    /// Greedy order only (no 2-opt / Or-opt improvement).
    #[arg(long)]
    pub no_improve: bool,
    /// Improvement passes at most.
    #[arg(long, value_name = "N", default_value_t = 100)]
    pub passes: u32,
    /// Stop improving after this many seconds instead of counting passes.
    #[arg(long, value_name = "SECONDS")]
    pub time_budget: Option<f64>,
}

fn tolerance(name: &str, v: f64) -> anyhow::Result<f64> {
    if !v.is_finite() || v < 0.0 {
        return Err(UsageError(format!("--{name} must be a distance in mm ≥ 0, got {v}")).into());
    }
    Ok(v)
}

impl OptimizeFlags {
    /// The library's options for these switches.
    pub fn options(&self) -> anyhow::Result<OptimizeOptions> {
        let join = tolerance("join-tolerance", self.join_tolerance)?;
        let simplify = tolerance("simplify-tolerance", self.simplify_tolerance)?;
        let improve = if self.no_improve {
            Improve::None
        } else if let Some(t) = self.time_budget {
            if !t.is_finite() || t < 0.0 {
                return Err(
                    UsageError(format!("--time-budget must be seconds ≥ 0, got {t}")).into(),
                );
            }
            Improve::TimeBudget(Duration::from_secs_f64(t))
        } else {
            Improve::Passes(self.passes)
        };
        Ok(OptimizeOptions {
            join_tolerance: (!self.no_join).then_some(join),
            simplify_tolerance: (!self.no_simplify).then_some(simplify),
            reloop: !self.no_reloop,
            improve,
            ..OptimizeOptions::default()
        })
    }
}

/// Print per-layer and total pen statistics, before and after, to stderr.
pub fn print_stats(stats: &[LayerStats]) {
    let mut before = PlotStats::default();
    let mut after = PlotStats::default();
    for s in stats {
        eprintln!("layer {:?}", s.name);
        eprintln!("  before: {}", s.before);
        eprintln!("  after:  {}", s.after);
        before = before + s.before;
        after = after + s.after;
    }
    eprintln!("total");
    eprintln!("  before: {before}");
    eprintln!("  after:  {after}");
}

/// Arguments of `ovoid optimize`.
#[derive(Debug, Clone, Args)]
pub struct OptimizeArgs {
    /// The SVG to optimize.
    pub input: PathBuf,
    /// Where to write the optimized SVG (`-` for standard output).
    #[arg(short, long, value_name = "OUT.svg")]
    pub output: PathBuf,
    /// Print pen-down / pen-up length, lifts, polylines and points, before and after (to stderr).
    #[arg(long)]
    pub stats: bool,
    /// One layer per distinct stroke colour (as `vpype read --attr
    /// stroke`) instead of one per top-level group.
    #[arg(long)]
    pub by_stroke: bool,
    #[command(flatten)]
    pub flags: OptimizeFlags,
}

/// Read the SVG at `path` as `optimize` and `preview` do: what it left out
/// is said as warnings, and an SVG with nothing to draw is an error.
pub fn read_svg_input(path: &Path, tolerance: f64) -> anyhow::Result<Sheet> {
    read_svg_input_with(
        path,
        &ReadOptions {
            tolerance,
            by_stroke: false,
        },
    )
}

/// [`read_svg_input`] with `opts`.
pub fn read_svg_input_with(path: &Path, opts: &ReadOptions) -> anyhow::Result<Sheet> {
    let read = read_svg_file_with(path, opts)?;
    let file = path.display();
    for s in &read.skipped {
        let more = match s.count {
            1 => String::new(),
            n => format!(" ({n} in all; the first here)"),
        };
        log::warn!("{file}:{}:{}: {}{more}", s.line, s.col, s.why);
    }
    if read.sheet.layers.iter().all(|l| l.lines.is_empty()) {
        let why = if read.skipped.is_empty() {
            String::new()
        } else {
            " (see the warnings above)".to_string()
        };
        anyhow::bail!("{file} has nothing a pen can draw: no lines, shapes or paths{why}");
    }
    Ok(read.sheet)
}

/// Runs `ovoid optimize`.
pub fn run(args: &OptimizeArgs) -> anyhow::Result<()> {
    let opts = args.flags.options()?;
    let simplify = args.flags.simplify_tolerance;
    let flatten = if simplify > 0.0 { simplify } else { 0.01 };
    let sheet = read_svg_input_with(
        &args.input,
        &ReadOptions {
            tolerance: flatten,
            by_stroke: args.by_stroke,
        },
    )?;
    let (out, stats) = optimize_sheet(&sheet, &opts);
    let text = sheet_to_string(&out, &SvgOptions::default());
    if args.stats {
        print_stats(&stats);
    }
    write_all(&[OutputFile {
        path: args.output.clone(),
        bytes: text.into_bytes(),
    }])?;
    Ok(())
}
