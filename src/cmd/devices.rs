//! `ovoid devices`: list the device profiles, or print one.

use std::io::Write;
use std::path::PathBuf;

use anyhow::Context;

use ovoid::device::DeviceRegistry;

/// Arguments of `ovoid devices`.
#[derive(Debug, Clone, clap::Args)]
pub struct DevicesArgs {
    /// What to do (default: list).
    #[command(subcommand)]
    pub command: Option<DevicesCommand>,
    /// Also load every `*.toml` profile in this directory (overriding
    /// built-ins of the same name).
    #[arg(long, global = true, value_name = "DIR")]
    pub devices: Option<PathBuf>,
}

/// Subcommands of `ovoid devices`.
#[derive(Debug, Clone, clap::Subcommand)]
pub enum DevicesCommand {
    /// List the profiles (the default).
    List,
    /// Print one profile as TOML.
    Show {
        /// The profile's name (`ovoid devices` lists them).
        name: String,
    },
}

/// The registry for `--devices DIR` (built-ins when `None`).
pub fn registry(dir: Option<&std::path::Path>) -> anyhow::Result<DeviceRegistry> {
    Ok(match dir {
        Some(d) => DeviceRegistry::with_dir(d)?,
        None => DeviceRegistry::builtin()?,
    })
}

/// Refuse a file whose bytes are not in `profile`'s language, before
/// anything is sent or simulated, naming the devices that would take it.
pub fn check_language(
    bytes: &[u8],
    file: &std::path::Path,
    profile: &ovoid::device::DeviceProfile,
    registry: &DeviceRegistry,
) -> anyhow::Result<()> {
    use ovoid::protocol::sniff::{self, Looks};
    let Err(e) = sniff::check(bytes, profile.protocol()) else {
        return Ok(());
    };
    let takers: Vec<String> = match e.found.looks {
        Looks::Like(p) => registry
            .iter()
            .filter(|d| d.protocol() == p)
            .map(|d| d.name.clone())
            .collect(),
        Looks::Unknown => Vec::new(),
    };
    let who = if takers.is_empty() {
        "no device takes it: render a deck with --format hpgl or gcode".to_string()
    } else {
        format!("the devices that take it: {}", takers.join(", "))
    };
    anyhow::bail!(
        "{}: {e}; {} is {}; {who}",
        file.display(),
        profile.name,
        profile.model
    )
}

/// Run `ovoid devices`, printing to stdout.
pub fn run(args: &DevicesArgs) -> anyhow::Result<()> {
    let stdout = std::io::stdout();
    run_to(args, &mut stdout.lock())
}

/// Run `ovoid devices`, printing to `out`.
pub fn run_to(args: &DevicesArgs, out: &mut dyn Write) -> anyhow::Result<()> {
    let reg = registry(args.devices.as_deref())?;
    match &args.command {
        None | Some(DevicesCommand::List) => {
            writeln!(
                out,
                "{:<16} {:<26} {:<13} {:>4}  papers",
                "name", "model", "protocol", "pens"
            )?;
            for p in reg.iter() {
                writeln!(
                    out,
                    "{:<16} {:<26} {:<13} {:>4}  {}",
                    p.name,
                    p.model,
                    p.language_name(),
                    p.pens,
                    p.paper_names().join(", ")
                )?;
            }
        }
        Some(DevicesCommand::Show { name }) => {
            let p = reg.get(name)?;
            let text = toml::to_string(p).context("writing the profile as TOML")?;
            write!(out, "{text}")?;
        }
    }
    Ok(())
}
