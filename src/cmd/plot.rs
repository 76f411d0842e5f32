//! `ovoid plot DECK --device NAME --port PATH`: draw a deck's frames on a
//! plotter over a serial link, with a progress bar, a resume journal and
//! clean stops. The link options are shared with `ovoid send`.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::Duration;

use anyhow::{Result, bail};
use clap::{Args, ValueEnum};

use super::devices::registry;
use super::render::{DrawArgs, deck_job};
use ovoid::device::{DeviceProfile, DeviceRegistry, Handshake, Job, JobOptions, PenMap};
use ovoid::link::{
    CancelToken, Connected, HpglHandshake, Lookahead, Progress, ProgressInfo, Session,
    SessionOptions, profile_handshake,
};

/// Exit with this status after the message was printed.
#[derive(Debug, thiserror::Error)]
#[error("{message}")]
pub struct Exit {
    /// The status.
    pub code: u8,
    /// What to print.
    pub message: String,
}

/// HP-GL handshakes on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum HandshakeArg {
    /// `ESC.B` buffer-space query (works on any cable).
    Query,
    /// Xon/Xoff from the plotter.
    XonXoff,
    /// ENQ/ACK blocks.
    EnqAck,
    /// DTR→CTS hardwire (needs the cable for it).
    Hardwire,
}

/// Link options shared by `plot` and `send`.
#[derive(Debug, Clone, Args)]
pub struct LinkArgs {
    /// The device profile (`ovoid devices` lists them).
    #[arg(long, short = 'd')]
    pub device: String,
    /// The serial port (`/dev/ttyUSB0`, or the path `ovoid sim-device` prints).
    #[arg(long)]
    pub port: String,
    /// Baud rate (default: the profile's).
    #[arg(long)]
    pub baud: Option<u32>,
    /// HP-GL handshake (default: the profile's `serial.handshake`, which
    /// `ovoid devices show NAME` prints).
    #[arg(long, value_enum)]
    pub handshake: Option<HandshakeArg>,
    /// Where to keep the journal (default: NAME.DEVICE.journal here).
    #[arg(long, value_name = "PATH")]
    pub journal: Option<PathBuf>,
    /// Continue the job recorded in this journal.
    #[arg(long, value_name = "JOURNAL", conflicts_with = "journal")]
    pub resume: Option<PathBuf>,
    /// Grbl: unlock ($X) a controller that is in alarm at start.
    #[arg(long)]
    pub unlock: bool,
    /// Reset the device on open (pulse DTR); by default DTR is left alone.
    #[arg(long)]
    pub reset: bool,
    /// Seconds the device may stay silent while a reply is due.
    #[arg(long, value_name = "S", default_value_t = 10.0)]
    pub timeout: f64,
    /// How far the pen may go down beyond the last stroke confirmed drawn:
    /// N strokes (0: a fault redraws at most the stroke in flight; 1: the
    /// next stroke is sent while one is drawn), or `buffer`: one stroke, and
    /// more while what is unconfirmed fits in the device's buffer (keeps a
    /// slow line ahead of short strokes; a fault redraws no more than the
    /// device held).
    #[arg(long, value_name = "N|buffer", default_value_t = Lookahead::Buffer)]
    pub lookahead: Lookahead,
    /// Go on at paper changes without asking.
    #[arg(long, short = 'y')]
    pub yes: bool,
    /// No progress bar.
    #[arg(long)]
    pub no_progress: bool,
    /// Also load every `*.toml` profile in this directory.
    #[arg(long, value_name = "DIR")]
    pub devices: Option<PathBuf>,
}

impl LinkArgs {
    /// The device registry (`--devices` added to the built-in profiles) and
    /// the profile `--device` names in it.
    pub fn profile(&self) -> Result<(DeviceRegistry, DeviceProfile)> {
        let reg = registry(self.devices.as_deref())?;
        let profile = reg.get(&self.device)?.clone();
        Ok((reg, profile))
    }
}

/// `ovoid plot DECK …`
#[derive(Debug, Args)]
pub struct PlotArgs {
    /// The deck file.
    pub deck: PathBuf,
    /// How to draw the deck (as for `render`).
    #[command(flatten)]
    pub draw: DrawArgs,
    /// The device paper (default: the one matching --paper).
    #[arg(long, value_name = "NAME")]
    pub device_paper: Option<String>,
    /// Clip to the device's hard-clip area instead of refusing.
    #[arg(long)]
    pub clip: bool,
    /// Draw each layer (each frame, with --layers or --tile) with the next
    /// pen in the carousel instead of pen 1 throughout.
    #[arg(long)]
    pub pen_per_layer: bool,
    /// For a deck with colour cards: which pen draws which colour, e.g.
    /// "#c82828=2,#1414c8=3"; colours left out take the free pens in order
    /// of first use.
    #[arg(long, value_name = "COLOUR=PEN,…")]
    pub pens: Option<PenMap>,
    /// More colours than the plotter has pens: the colours past its stalls
    /// share the last one, the job pausing for you to swap the pen in it.
    #[arg(long)]
    pub swap_pens: bool,
    /// The serial link.
    #[command(flatten)]
    pub link: LinkArgs,
}

/// Run `ovoid plot`.
pub fn run(args: &PlotArgs, quiet: bool) -> Result<()> {
    let (_, profile) = args.link.profile()?;
    let opts = JobOptions {
        paper: args.device_paper.clone(),
        clip: args.clip,
        pen_per_layer: args.pen_per_layer,
        pens: args.pens.clone().unwrap_or_default(),
        swap_pens: args.swap_pens,
    };
    let job = deck_job(&args.deck, &args.draw, &profile, &opts)?.job;
    run_link(&job, &profile, &args.link, &args.deck, quiet)
}

/// A handshake in words.
fn handshake_words(h: Handshake) -> &'static str {
    match h {
        Handshake::CharCount => "character-counting",
        Handshake::SendResponse => "send-and-wait-for-ok",
        Handshake::Query => "the ESC.B query",
        Handshake::XonXoff => "Xon/Xoff",
        Handshake::EnqAck => "ENQ/ACK",
        Handshake::Hardwire => "the DTR/CTS hardwire",
    }
}

/// The line said before streaming: device, port, baud and handshake, and
/// where the handshake came from.
fn link_line(
    profile: &DeviceProfile,
    port: &str,
    baud: Option<u32>,
    overridden: bool,
    connected: &Connected<'_>,
) -> String {
    let baud = baud.unwrap_or(profile.serial.baud);
    let handshake = match connected.hpgl_handshake() {
        Some(h) => {
            let h = match h {
                HpglHandshake::Query => Handshake::Query,
                HpglHandshake::XonXoff => Handshake::XonXoff,
                HpglHandshake::EnqAck => Handshake::EnqAck,
                HpglHandshake::Hardwire => Handshake::Hardwire,
            };
            let from = if overridden {
                "--handshake"
            } else {
                "the profile's; --handshake to change"
            };
            format!("{} handshake ({from})", handshake_words(h))
        }
        None => format!("{} handshake", handshake_words(profile.serial.handshake)),
    };
    format!("{} on {port} at {baud} baud, {handshake}", profile.model)
}

/// The default journal path for `input` on `device`: NAME.DEVICE.journal
/// in the current directory.
pub fn default_journal(input: &Path, device: &str) -> PathBuf {
    let stem = input.file_stem().unwrap_or_default().to_string_lossy();
    PathBuf::from(format!("{stem}.{device}.journal"))
}

struct Bar {
    bar: Option<indicatif::ProgressBar>,
    yes: bool,
}

impl Progress for Bar {
    fn update(&mut self, info: &ProgressInfo) {
        if let Some(b) = &self.bar {
            b.set_length(u64::from(info.strokes));
            b.set_position(u64::from(info.strokes_done));
            let left = if info.remaining_s.is_finite() {
                format!("{:.0} s left", info.remaining_s.max(0.0))
            } else {
                String::new()
            };
            b.set_message(format!(
                "{} / {} bytes  {left}",
                info.bytes_sent, info.bytes
            ));
        }
    }

    fn pause(&mut self, message: &str) -> bool {
        if self.yes || !std::io::stdin().is_terminal() {
            return true;
        }
        let prompt = format!("{message}; press Enter to go on, Ctrl-C to stop");
        match &self.bar {
            Some(b) => b.suspend(|| eprintln!("{prompt}")),
            None => eprintln!("{prompt}"),
        }
        let mut line = String::new();
        std::io::stdin().read_line(&mut line).is_ok()
    }

    fn note(&mut self, message: &str) {
        match &self.bar {
            Some(b) => b.println(message),
            None => eprintln!("{message}"),
        }
    }
}

/// The command line to resume: this one with `--resume JOURNAL`, and with
/// `--unlock` when the device is locked in alarm (the resume would stop at
/// once without it).
fn resume_command(journal: &Path, unlock: bool) -> String {
    resume_words(std::env::args().skip(1), journal, unlock).join(" ")
}

fn resume_words(
    mut args: impl Iterator<Item = String>,
    journal: &Path,
    unlock: bool,
) -> Vec<String> {
    let mut out = vec!["ovoid".to_string()];
    while let Some(a) = args.next() {
        if a == "--resume" || a == "--journal" {
            args.next();
            continue;
        }
        if a.starts_with("--resume=") || a.starts_with("--journal=") {
            continue;
        }
        out.push(if a.contains(' ') { format!("'{a}'") } else { a });
    }
    if unlock && !out.iter().any(|a| a == "--unlock") {
        out.push("--unlock".into());
    }
    out.push("--resume".into());
    out.push(journal.display().to_string());
    out
}

/// Stream `job` as the link arguments say; `input` names the journal.
pub fn run_link(
    job: &Job,
    profile: &DeviceProfile,
    la: &LinkArgs,
    input: &Path,
    quiet: bool,
) -> Result<()> {
    let journal_path = la
        .resume
        .clone()
        .or_else(|| la.journal.clone())
        .unwrap_or_else(|| default_journal(input, &profile.name));
    let session = match &la.resume {
        Some(p) => Session::resume(job, profile, p.clone())?,
        None => Session::new(job, profile, Some(journal_path.clone())),
    };
    let hpgl_handshake = la.handshake.map(|h| match h {
        HandshakeArg::Query => HpglHandshake::Query,
        HandshakeArg::XonXoff => HpglHandshake::XonXoff,
        HandshakeArg::EnqAck => HpglHandshake::EnqAck,
        HandshakeArg::Hardwire => HpglHandshake::Hardwire,
    });
    if hpgl_handshake.is_some() && profile_handshake(profile).is_none() {
        bail!(
            "--handshake is for HP-GL plotters; {} ({}) keeps its own ({})",
            profile.name,
            profile.model,
            handshake_words(profile.serial.handshake)
        );
    }
    if !(la.timeout.is_finite() && la.timeout > 0.0) {
        bail!("--timeout must be a positive number of seconds");
    }
    let connected = session.connect(
        &la.port,
        SessionOptions {
            baud: la.baud,
            reset: la.reset,
            timeout: Duration::from_secs_f64(la.timeout),
            unlock: la.unlock,
            hpgl_handshake,
            lookahead: la.lookahead,
        },
    )?;
    if !quiet {
        eprintln!(
            "{}",
            link_line(
                profile,
                &la.port,
                la.baud,
                la.handshake.is_some(),
                &connected
            )
        );
    }
    let cancel = CancelToken::new();
    super::signals::cancel_on_interrupt(&cancel)?;
    let show = !quiet && !la.no_progress && std::io::stderr().is_terminal();
    let bar = show.then(|| {
        let b = indicatif::ProgressBar::new(u64::from(job.strokes));
        b.set_style(
            indicatif::ProgressStyle::with_template(
                "{bar:30} {pos}/{len} strokes  {msg}  [{elapsed_precise}]",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
        );
        b
    });
    let mut progress = Bar { bar, yes: la.yes };
    let r = connected.stream(&mut progress, &cancel);
    if let Some(b) = &progress.bar {
        b.finish_and_clear();
    }
    match r {
        Ok(rep) => {
            if !quiet {
                eprintln!(
                    "plotted {} strokes ({} bytes) on {} in {:.1} s",
                    rep.strokes, rep.job_bytes, profile.model, rep.elapsed_s
                );
            }
            Ok(())
        }
        Err(s) => {
            let j = &s.journal;
            let mut msg = format!(
                "{}\n  {} of {} strokes are known drawn",
                s.error, j.strokes_done, j.strokes
            );
            if s.saved && s.error.resumable() {
                msg.push_str(&format!(
                    "; journal written to {}\n  to resume: {}",
                    journal_path.display(),
                    resume_command(
                        &journal_path,
                        matches!(s.error, ovoid::link::LinkError::Locked { .. })
                    )
                ));
            } else if !s.saved {
                msg.push_str("; the journal could not be written");
            }
            let code = match s.error {
                ovoid::link::LinkError::Cancelled { .. } => super::signals::exit_status(),
                _ => 1,
            };
            Err(Exit { code, message: msg }.into())
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn words(line: &str) -> impl Iterator<Item = String> {
        line.split(' ')
            .map(str::to_string)
            .collect::<Vec<_>>()
            .into_iter()
    }

    #[test]
    fn the_resume_command_replaces_the_journal_and_unlocks_a_locked_device() {
        let j = Path::new("x.journal");
        let line = "send f.gcode --device grbl-servo --port /dev/ttyUSB0 --resume old.journal";
        assert_eq!(
            resume_words(words(line), j, false).join(" "),
            "ovoid send f.gcode --device grbl-servo --port /dev/ttyUSB0 --resume x.journal"
        );
        assert_eq!(
            resume_words(words(line), j, true).join(" "),
            "ovoid send f.gcode --device grbl-servo --port /dev/ttyUSB0 --unlock --resume x.journal"
        );
        // Already there: not twice.
        let line = "send f.gcode --unlock --journal=a.journal";
        assert_eq!(
            resume_words(words(line), j, true).join(" "),
            "ovoid send f.gcode --unlock --resume x.journal"
        );
    }
}
