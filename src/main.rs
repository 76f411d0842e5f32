//! The `ovoid` command line: a thin shell over the library.
//!
//! Exit codes: 0 success, 1 bad input (deck, file, device), 2 usage.

use std::process::ExitCode;

use clap::{Parser, Subcommand};

mod cmd;

/// Animated cartoons of ellipsoid figures (Herbison-Evans 1974), drawn as SVG
/// or on pen plotters.
#[derive(Debug, Parser)]
#[command(name = "ovoid", version, about, long_about = None, propagate_version = true)]
struct Cli {
    /// Say less: no warnings, only errors.
    #[arg(short, long, global = true)]
    quiet: bool,
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Render a deck's frames with hidden lines removed (SVG or JSON).
    Render(cmd::render::RenderArgs),
    /// Validate a deck: print the figure and the number of frames.
    Check(cmd::check::CheckArgs),
    /// List the plotter profiles, or show one.
    Devices(cmd::devices::DevicesArgs),
    /// Run an HP-GL or G-code file through the simulated plotter.
    Sim(cmd::sim::SimArgs),
    /// Join, simplify and reorder the strokes of an SVG for plotting.
    Optimize(cmd::optimize::OptimizeArgs),
    /// Plot a deck on a plotter over a serial port.
    Plot(cmd::plot::PlotArgs),
    /// Stream an HP-GL or G-code file to a plotter over a serial port.
    Send(cmd::send::SendArgs),
    /// Run a simulated plotter on a pseudo-terminal (prints its port).
    SimDevice(cmd::simdev::SimDeviceArgs),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    env_logger::Builder::new()
        .filter_level(if cli.quiet {
            log::LevelFilter::Error
        } else {
            log::LevelFilter::Warn
        })
        .parse_env("OVOID_LOG")
        .format(|buf, record| {
            use std::io::Write as _;
            let level = match record.level() {
                log::Level::Error => "error",
                log::Level::Warn => "warning",
                _ => "note",
            };
            writeln!(buf, "{level}: {}", record.args())
        })
        .init();
    let result = match &cli.command {
        Command::Render(args) => cmd::render::run(args),
        Command::Check(args) => cmd::check::run(args),
        Command::Devices(args) => cmd::devices::run(args),
        Command::Sim(args) => cmd::sim::run(args),
        Command::Optimize(args) => cmd::optimize::run(args),
        Command::Plot(args) => cmd::plot::run(args, cli.quiet),
        Command::Send(args) => cmd::send::run(args, cli.quiet),
        Command::SimDevice(args) => cmd::simdev::run(args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(err) => cmd::report(&err),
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
