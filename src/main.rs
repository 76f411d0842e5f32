//! The `ovoid` command line: a thin shell over the library.
//!
//! Exit codes: 0 success, 1 bad input (deck, file, device), 2 usage.

use std::process::ExitCode;

use clap::{CommandFactory as _, Parser, Subcommand};

mod cmd;
mod watch;

/// Animated cartoons of ellipsoid figures (Herbison-Evans 1974), drawn as SVG
/// or on pen plotters.
#[derive(Debug, Parser)]
#[command(
    name = "ovoid",
    version,
    about,
    long_about = None,
    propagate_version = true,
    after_help = "Start here:\n  \
        ovoid check decks/walk.deck                 validate a deck, list its figure\n  \
        ovoid preview decks/walk.deck -o walk.png   see every frame on one picture\n  \
        ovoid render decks/walk.deck -o out/walk    SVG pages to plot or print\n  \
        ovoid watch decks/walk.deck                 a live page that follows your edits\n\n\
        A first plot step by step: docs/guide.md. The deck language: docs/decks.md."
)]
struct Cli {
    /// Say less: no warnings, only errors.
    #[arg(short, long, global = true)]
    quiet: bool,
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Render a deck's frames with hidden lines removed: SVG, JSON, or HP-GL
    /// or G-code for a plotter.
    #[command(after_help = "Examples:\n  \
        ovoid render decks/walk.deck -o out/walk              out/walk-0001.svg, -0002.svg …\n  \
        ovoid render decks/walk.deck --tile 4x3 -o walk.svg   contact sheets of 12 frames\n  \
        ovoid render decks/walk.deck --frames 1 -o -          frame 1 to standard output\n  \
        ovoid render decks/walk.deck --format hpgl --device hp7475a -o walk   for an HP 7475A")]
    Render(cmd::render::RenderArgs),
    /// Validate a deck: print the figure and the number of frames.
    #[command(after_help = "Example:\n  ovoid check decks/walk.deck\n\n\
        Errors name file:line:col and suggest a fix; a deck that checks renders.")]
    Check(cmd::check::CheckArgs),
    /// List the plotter profiles, or show one.
    #[command(after_help = "Examples:\n  \
        ovoid devices                          the built-in profiles\n  \
        ovoid devices show hp7475a             one profile as TOML (a start for your own)\n  \
        ovoid devices --devices my-plotters/   with the *.toml profiles in a folder")]
    Devices(cmd::devices::DevicesArgs),
    /// Run a deck, or an HP-GL or G-code file, through the simulated plotter.
    #[command(after_help = "Examples:\n  \
        ovoid sim decks/bow.deck --device hp7475a\n  \
        ovoid sim drawing.hpgl --device hp7475a -o drawn.svg --travel\n\n\
        Prints the estimated plot time, the pen-down and pen-up distances and every\n\
        error the device would report; exits 1 when it reports any.")]
    Sim(cmd::sim::SimArgs),
    /// Join, simplify and reorder the strokes of an SVG for plotting.
    Optimize(cmd::optimize::OptimizeArgs),
    /// Plot a deck on a plotter over a serial port.
    Plot(cmd::plot::PlotArgs),
    /// Stream an HP-GL or G-code file to a plotter over a serial port.
    Send(cmd::send::SendArgs),
    /// Run a simulated plotter on a pseudo-terminal (prints its port).
    SimDevice(cmd::simdev::SimDeviceArgs),
    /// Preview a deck (or an SVG) as PNG: a contact sheet of its frames, an
    /// animation (APNG), or the pen-up travel drawn over the lines.
    Preview(cmd::preview::PreviewArgs),
    /// Serve a page that shows the deck's frames and redraws them as the
    /// deck is saved.
    Watch(cmd::watch::WatchArgs),
    /// Print a shell completion script (bash, zsh, fish, elvish, powershell).
    Completions(cmd::completions::CompletionsArgs),
    /// Print the man page (roff) of ovoid or of one subcommand.
    Man(cmd::completions::ManArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    // What was written is said (info) unless -q; OVOID_LOG=debug says what
    // was read, drawn, optimized and written, with timings (OVOID_LOG, when
    // set, decides alone).
    let ours = if cli.quiet {
        log::LevelFilter::Error
    } else {
        log::LevelFilter::Info
    };
    let mut logger = env_logger::Builder::new();
    match std::env::var("OVOID_LOG") {
        Ok(spec) if !spec.trim().is_empty() => logger.parse_filters(&spec),
        _ => logger
            .filter_level(ours.min(log::LevelFilter::Warn))
            .filter_module("ovoid", ours),
    };
    logger
        // What the SVG reader's own messages say, ovoid says in its words
        // (`input::svg::Skipped`).
        .filter_module("usvg", log::LevelFilter::Error)
        .format(|buf, record| {
            use std::io::Write as _;
            let level = match record.level() {
                log::Level::Error => "error",
                log::Level::Warn => "warning",
                // What the command did: said as it is.
                log::Level::Info => return writeln!(buf, "{}", record.args()),
                _ => "debug",
            };
            let text = record.args().to_string();
            // A message about a card starts with its place, as errors do:
            // `file:line:col: warning: …`.
            match cmd::located_prefix(&text) {
                Some(at) => writeln!(buf, "{}: {level}: {}", &text[..at], &text[at + 2..]),
                None => writeln!(buf, "{level}: {text}"),
            }
        })
        .init();
    // Commands that write files give them up on an interrupt; the serial
    // link and the simulated device handle interrupts their own way.
    let writes_files = !matches!(
        cli.command,
        Command::Plot(_) | Command::Send(_) | Command::SimDevice(_) | Command::Watch(_)
    );
    if writes_files && let Err(err) = cmd::signals::abandon_files_on_interrupt() {
        return cmd::report(&err);
    }
    let result = match &cli.command {
        Command::Render(args) => cmd::render::run(args, cli.quiet),
        Command::Check(args) => cmd::check::run(args, cli.quiet),
        Command::Devices(args) => cmd::devices::run(args),
        Command::Sim(args) => cmd::sim::run(args),
        Command::Optimize(args) => cmd::optimize::run(args),
        Command::Plot(args) => cmd::plot::run(args, cli.quiet),
        Command::Send(args) => cmd::send::run(args, cli.quiet),
        Command::SimDevice(args) => cmd::simdev::run(args),
        Command::Preview(args) => cmd::preview::run(args),
        Command::Watch(args) => cmd::watch::run(args),
        Command::Completions(args) => cmd::completions::run(args, Cli::command()),
        Command::Man(args) => cmd::completions::run_man(args, Cli::command()),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(err) => {
            if writes_files && cmd::signals::received() {
                cmd::signals::await_interrupt_exit();
            }
            cmd::report(&err)
        }
    }
}

#[cfg(test)]
mod tests {
    use clap::CommandFactory;

    #[test]
    fn cli_definition_is_consistent() {
        super::Cli::command().debug_assert();
    }
}
