//! `ovoid send FILE --device NAME --port PATH`: stream an existing HP-GL or
//! G-code file with the same flow control, checkpoints and resume as
//! `ovoid plot`.

use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::Args;

use super::devices::check_language;
use super::plot::{LinkArgs, run_link};
use ovoid::link::file::file_job;

/// `ovoid send FILE …`
#[derive(Debug, Args)]
pub struct SendArgs {
    /// The HP-GL or G-code file, in the device's protocol.
    pub file: PathBuf,
    /// The serial link.
    #[command(flatten)]
    pub link: LinkArgs,
}

/// Run `ovoid send`.
pub fn run(args: &SendArgs, quiet: bool) -> Result<()> {
    let (reg, profile) = args.link.profile()?;
    let bytes = std::fs::read(&args.file)
        .with_context(|| format!("cannot read {}", args.file.display()))?;
    check_language(&bytes, &args.file, &profile, &reg)?;
    let job = file_job(&bytes, profile.protocol());
    run_link(&job, &profile, &args.link, &args.file, quiet)
}
