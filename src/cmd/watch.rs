//! `ovoid watch`: the deck's frames in the browser, redrawn as the deck is
//! saved (the server and the page: `crate::watch`).

use std::net::{IpAddr, Ipv4Addr};
use std::path::PathBuf;

use anyhow::Result;
use clap::Args;

use ovoid::output::svg::SvgOptions;
use ovoid::render::{self, Layout};

use super::render::{DeviceArgs, DrawArgs};
use super::{UsageError, devices};
use crate::watch::{self, build::Setup};

/// `ovoid watch DECK [--port N] [--open] …`
#[derive(Debug, Args)]
#[command(after_help = "Examples:\n  \
    ovoid watch decks/walk.deck                    prints the page's address: open it\n  \
    ovoid watch decks/walk.deck --open --port 8000\n  \
    ovoid watch decks/bow.deck --device hp7475a    the plotter's reach and plot time\n\n\
    Save the deck (or a file it includes) and the page redraws, keeping its frame;\n\
    a deck with errors shows them there while the last good frames stay. Ctrl-C stops.")]
pub struct WatchArgs {
    /// The deck file.
    pub deck: PathBuf,
    /// The port to listen on (default: one that is free, chosen by the system).
    #[arg(long, value_name = "N")]
    pub port: Option<u16>,
    /// The address to listen on. The default, 127.0.0.1, is this machine
    /// only; any other lets others see the frames (said as a warning).
    #[arg(long, value_name = "ADDR", default_value_t = IpAddr::V4(Ipv4Addr::LOCALHOST))]
    pub host: IpAddr,
    /// Open the page in the desktop's browser.
    #[arg(long)]
    pub open: bool,
    /// Stroke width in the SVG, mm.
    #[arg(long, value_name = "MM", default_value_t = 0.3)]
    pub stroke_width: f64,
    #[command(flatten)]
    pub draw: DrawArgs,
    /// Show the plotter's hard-clip area and its estimated plot time; the
    /// frames are laid out inside its reach, as `render --device` does.
    #[command(flatten, next_help_heading = "Plotter")]
    pub target: DeviceArgs,
}

/// Run `ovoid watch` until Ctrl-C.
pub fn run(args: &WatchArgs) -> Result<()> {
    let mut opts = args.draw.options()?;
    if opts.layout != Layout::PerFrame {
        return Err(UsageError(
            "the page shows one frame at a time and has its own contact sheet: drop --layers and --tile"
                .to_string(),
        )
        .into());
    }
    if !(args.stroke_width.is_finite() && args.stroke_width > 0.0) {
        return Err(UsageError(format!(
            "--stroke-width must be a positive number of mm, not {}",
            args.stroke_width
        ))
        .into());
    }
    let device = match &args.target.device {
        None => None,
        Some(name) => {
            let registry = devices::registry(args.target.devices.as_deref())?;
            let profile = registry.get(name)?.clone();
            opts = render::fit_to_device(&opts, &profile)?;
            Some((profile, args.target.job_options()))
        }
    };
    watch::run(watch::Options {
        setup: Setup {
            deck: args.deck.clone(),
            opts,
            svg: SvgOptions {
                stroke_width: args.stroke_width,
                ..SvgOptions::default()
            },
            device,
        },
        host: args.host,
        port: args.port.unwrap_or(0),
        open: args.open,
    })
}
