//! `ovoid completions SHELL` and `ovoid man [COMMAND]`: shell completions
//! and man pages generated from the command-line definition, printed to
//! standard output.

use std::io::Write as _;

use anyhow::{Context as _, Result};
use clap::Args;
use clap_complete::Shell;

use super::UsageError;

/// `ovoid completions SHELL`
#[derive(Debug, Args)]
#[command(after_help = "Examples:\n  \
    ovoid completions bash > ~/.local/share/bash-completion/completions/ovoid\n  \
    ovoid completions zsh > ~/.zfunc/_ovoid      # with fpath+=~/.zfunc in ~/.zshrc\n  \
    ovoid completions fish > ~/.config/fish/completions/ovoid.fish")]
pub struct CompletionsArgs {
    /// The shell to complete for.
    #[arg(value_enum)]
    pub shell: Shell,
}

/// `ovoid man [COMMAND]`
#[derive(Debug, Args)]
#[command(after_help = "Examples:\n  \
    ovoid man | man -l -\n  \
    ovoid man > ~/.local/share/man/man1/ovoid.1\n  \
    ovoid man preview > ~/.local/share/man/man1/ovoid-preview.1")]
pub struct ManArgs {
    /// A subcommand whose own page to print (default: the page for ovoid itself).
    #[arg(value_name = "COMMAND")]
    pub command: Option<String>,
}

/// Write `bytes` to standard output; a closed pipe (`| head`) is not an error.
fn print(bytes: &[u8]) -> Result<()> {
    let mut out = std::io::stdout().lock();
    match out.write_all(bytes).and_then(|()| out.flush()) {
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        r => r.context("cannot write to standard output"),
    }
}

/// The completion script for `shell`.
pub fn completions(shell: Shell, cmd: &mut clap::Command) -> Vec<u8> {
    let mut buf = Vec::new();
    let name = cmd.get_name().to_string();
    clap_complete::generate(shell, cmd, name, &mut buf);
    buf
}

/// The man page (roff) of `cmd`, or of its subcommand `sub`.
pub fn man_page(mut cmd: clap::Command, sub: Option<&str>) -> Result<Vec<u8>> {
    // Building propagates the version and global options to subcommands.
    cmd.build();
    let cmd = match sub {
        None => cmd,
        Some(name) => {
            let parent = cmd.get_name().to_string();
            let Some(found) = cmd.find_subcommand(name) else {
                let names: Vec<&str> = cmd
                    .get_subcommands()
                    .map(|c| c.get_name())
                    .filter(|n| *n != "help")
                    .collect();
                return Err(UsageError(format!(
                    "no subcommand `{name}`: expected one of {}",
                    names.join(", ")
                ))
                .into());
            };
            // The page is named after the full command, e.g. ovoid-preview(1),
            // and its synopsis reads `ovoid preview …`.
            let name = found.get_name().to_string();
            found
                .clone()
                .display_name(format!("{parent}-{name}"))
                .bin_name(format!("{parent} {name}"))
        }
    };
    let mut buf = Vec::new();
    clap_mangen::Man::new(cmd)
        .render(&mut buf)
        .context("cannot write the man page")?;
    Ok(buf)
}

/// Run `ovoid completions`.
pub fn run(args: &CompletionsArgs, mut cmd: clap::Command) -> Result<()> {
    print(&completions(args.shell, &mut cmd))
}

/// Run `ovoid man`.
pub fn run_man(args: &ManArgs, cmd: clap::Command) -> Result<()> {
    print(&man_page(cmd, args.command.as_deref())?)
}
