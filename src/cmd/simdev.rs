//! `ovoid sim-device --device NAME`: a simulated plotter on a
//! pseudo-terminal. Prints the port path, behaves like the device until
//! Ctrl-C (or `--exit-after`), then writes what it drew.

use std::io::Write;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use anyhow::{Context, Result, bail};
use clap::Args;

use super::devices::registry;
use ovoid::simdev::{Faults, OutputOverlap, PauseKind, SimDevice, SimOptions};

/// `ovoid sim-device …`
#[derive(Debug, Args)]
pub struct SimDeviceArgs {
    /// The device profile to behave like.
    #[arg(long, short = 'd')]
    pub device: String,
    /// Simulated seconds per real second (byte rate and execution).
    #[arg(long, default_value_t = 1.0)]
    pub speed: f64,
    /// Baud (default: the profile's).
    #[arg(long)]
    pub baud: Option<u32>,
    /// Write what was drawn here on exit (.svg or .json).
    #[arg(long, value_name = "OUT")]
    pub record: Option<PathBuf>,
    /// Exit once the device has been idle (no input, nothing to draw) this
    /// many seconds after something came.
    #[arg(long, value_name = "S")]
    pub exit_after: Option<f64>,
    /// Unplug after this many bytes: the line drops, then the device comes
    /// back as after a power cycle and prints its port again (the same one
    /// when its name is free).
    #[arg(long, value_name = "BYTES")]
    pub disconnect_after: Option<u64>,
    /// Stop answering after this many bytes …
    #[arg(long, value_name = "BYTES")]
    pub stall_after: Option<u64>,
    /// … for this long.
    #[arg(long, value_name = "MS", default_value_t = 5000)]
    pub stall_ms: u64,
    /// Xon/Xoff: send spurious XOFF/XON pairs.
    #[arg(long)]
    pub xoff_storm: bool,
    /// Report an error at this command (0-based).
    #[arg(long, value_name = "COMMAND")]
    pub error_at: Option<u64>,
    /// Reboot (buffer lost, then the banner) after this many bytes.
    #[arg(long, value_name = "BYTES")]
    pub reset_after: Option<u64>,
    /// Put garbage on the line after this many bytes.
    #[arg(long, value_name = "BYTES")]
    pub garbage_after: Option<u64>,
    /// Grbl: lose the `ok` of the first line parsed after this many bytes
    /// (line noise ate it; the device goes on).
    #[arg(long, value_name = "BYTES")]
    pub lose_answer_after: Option<u64>,
    /// HP-GL: pause after this many bytes (VIEW pressed, paper lever
    /// raised or a jam: see --pause-kind) …
    #[arg(long, value_name = "BYTES")]
    pub pause_after: Option<u64>,
    /// … for this long (default: for ever).
    #[arg(long, value_name = "MS")]
    pub pause_ms: Option<u64>,
    /// … for this reason.
    #[arg(long, value_enum, default_value_t = PauseArg::View)]
    pub pause_kind: PauseArg,
    /// HP-GL: bytes the plotter parses per second.
    #[arg(long, value_name = "BYTES_PER_S", default_value_t = ovoid::simdev::DEFAULT_PARSE_RATE)]
    pub parse_rate: f64,
    /// HP-GL: an output request while an answer is still being sent is
    /// refused (ESC.E 10, as the real plotter) or queued.
    #[arg(long, value_enum, default_value_t = OverlapArg::Refused)]
    pub overlap: OverlapArg,
    /// Delay before every reply (the plotter's turnaround delay).
    #[arg(long, value_name = "MS", default_value_t = 0.0)]
    pub turnaround_ms: f64,
    /// Marlin: reboot as the port opens (what arrives while it boots is
    /// lost), then print the boot banner.
    #[arg(long)]
    pub boot_on_open: bool,
    /// Marlin: answer `ok N<line> P<planner> B<buffer>` (ADVANCED_OK).
    #[arg(long)]
    pub advanced_ok: bool,
    /// Marlin: send a host action command (`pause`, `resume`, `cancel`) as
    /// the printer's buttons do, once BYTES are received (repeatable).
    #[arg(long, value_name = "BYTES:NAME", value_parser = parse_host_action)]
    pub host_action: Vec<(u64, String)>,
    /// Also load every `*.toml` profile in this directory.
    #[arg(long, value_name = "DIR")]
    pub devices: Option<PathBuf>,
}

/// Why the plotter pauses (`--pause-kind`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum PauseArg {
    /// The VIEW button pressed.
    View,
    /// The paper lever raised.
    Lever,
    /// Jammed: no status says why.
    Jam,
}

/// `--overlap`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum OverlapArg {
    /// ESC.E 10, the later answer lost (the real plotter).
    Refused,
    /// Each answered in turn.
    Queued,
}

/// `BYTES:NAME` of `--host-action`.
fn parse_host_action(s: &str) -> Result<(u64, String), String> {
    let (n, name) = s
        .split_once(':')
        .ok_or_else(|| format!("{s:?}: expected BYTES:NAME, e.g. 3000:pause"))?;
    let n = n
        .trim()
        .parse()
        .map_err(|_| format!("{n:?} is not a byte count"))?;
    match name.trim() {
        "pause" | "resume" | "cancel" => Ok((n, name.trim().to_string())),
        other => Err(format!(
            "{other:?}: the host actions are pause, resume and cancel"
        )),
    }
}

/// Run `ovoid sim-device`.
pub fn run(args: &SimDeviceArgs) -> Result<()> {
    let reg = registry(args.devices.as_deref())?;
    let profile = reg.get(&args.device)?.clone();
    if !(args.speed.is_finite() && args.speed > 0.0) {
        bail!("--speed must be a positive number");
    }
    if !(args.parse_rate.is_finite() && args.parse_rate > 0.0) {
        bail!("--parse-rate must be a positive number");
    }
    if !(args.turnaround_ms.is_finite() && args.turnaround_ms >= 0.0) {
        bail!("--turnaround-ms must be a number of milliseconds, 0 or more");
    }
    let opts = SimOptions {
        speed: args.speed,
        baud: args.baud,
        faults: Faults {
            disconnect_after: args.disconnect_after,
            stall_after: args.stall_after,
            stall_ms: args.stall_ms,
            xoff_storm: args.xoff_storm,
            error_at: args.error_at,
            reset_after: args.reset_after,
            garbage_after: args.garbage_after,
            lose_answer_after: args.lose_answer_after,
            status_head_lost_after: None,
            corrupt: Vec::new(),
            pause_after: args.pause_after,
            pause_ms: args.pause_ms,
            pause_kind: match args.pause_kind {
                PauseArg::View => PauseKind::View,
                PauseArg::Lever => PauseKind::PaperLever,
                PauseArg::Jam => PauseKind::Jam,
            },
            host_actions: {
                let mut a = args.host_action.clone();
                a.sort_by_key(|x| x.0);
                a
            },
        },
        parse_rate: args.parse_rate,
        overlap: match args.overlap {
            OverlapArg::Refused => OutputOverlap::Refused,
            OverlapArg::Queued => OutputOverlap::Queued,
        },
        turnaround_s: args.turnaround_ms / 1000.0,
        boot_on_open: args.boot_on_open,
        advanced_ok: args.advanced_ok,
        ..SimOptions::default()
    };
    let dev = SimDevice::spawn(&profile, opts).context("cannot open a pseudo-terminal")?;
    println!("{}", dev.path());
    std::io::stdout().flush()?;
    let stop = Arc::new(AtomicBool::new(false));
    super::signals::stop_on_interrupt(&stop)?;
    let t0 = Instant::now();
    let mut plugged = 0;
    while !stop.load(Ordering::SeqCst) {
        std::thread::sleep(Duration::from_millis(50));
        if dev.replugs() != plugged {
            // Back after an unplug: the port to open now (the same one when
            // its name was free).
            plugged = dev.replugs();
            // Whoever read the first port may have stopped listening.
            let mut out = std::io::stdout();
            let _ = writeln!(out, "{}", dev.port_now()).and_then(|_| out.flush());
        }
        if let Some(s) = args.exit_after
            && t0.elapsed().as_secs_f64() > s
            && dev.is_quiet_for(Duration::from_secs_f64(s))
        {
            break;
        }
    }
    let r = dev.finish().context("the simulated device failed")?;
    eprintln!(
        "{}: received {} bytes, executed {} commands, {} strokes; {:.1} s simulated ({:.1} s moving); overflows: {}",
        profile.model,
        r.received,
        r.report.commands,
        r.report.record.strokes.len(),
        r.elapsed_s,
        r.busy_s,
        r.overflows
    );
    for f in &r.faults_fired {
        eprintln!("fault: {f}");
    }
    if let Some(out) = &args.record {
        let text = if out.extension().is_some_and(|e| e == "json") {
            let strokes: Vec<serde_json::Value> = r
                .report
                .record
                .strokes
                .iter()
                .map(|s| {
                    serde_json::json!({
                        "pen": s.pen,
                        "sheet": s.sheet,
                        "points": s.points.iter().map(|p| [p.x, p.y]).collect::<Vec<_>>(),
                    })
                })
                .collect();
            serde_json::to_string_pretty(&serde_json::json!({
                "device": profile.name,
                "overflows": r.overflows,
                "received": r.received,
                "strokes": strokes,
            }))?
        } else {
            ovoid::sim::svg::render_svg(&r.report.record, 0, false)
        };
        std::fs::write(out, text).with_context(|| format!("cannot write {}", out.display()))?;
    }
    if r.overflows > 0 {
        bail!("{} byte(s) overflowed the device's buffer", r.overflows);
    }
    Ok(())
}
