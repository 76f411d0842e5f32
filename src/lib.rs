//! # ovoid
//!
//! Animated cartoons of articulated figures made of ellipsoids, after
//! D. Herbison-Evans, *Animated Cartoons by Computer Using Ellipsoids*
//! (Basser Dept. of Computer Science, Univ. of Sydney, Tech. Report 94, 1974),
//! drawn as SVG or on pen plotters.
//!
//! The pipeline, one module per stage:
//!
//! ```text
//!  deck text ─► deck::Deck ─► figure::Figure + script ─► script::Frame* ─► hidden::Drawing
//!                                                                               │
//!               render::render_frames (the stages above, frames in parallel) ◄──┘
//!                                  │
//!                                  ▼
//!    page::Sheet (render::layout) ─► optimize::optimize_sheet ─┬─► output::svg / output::json
//!    input::read_svg_* ──────────────────────────────────────► │   output::preview (PNG, APNG)
//!                                                              ▼
//!                device::write_job (device::DeviceProfile: HP-GL, Grbl, Marlin) ─► device::Job
//!                                                              │
//!                   ┌──────────────────────────────────────────┼────────────────────────┐
//!                   ▼                                          ▼                        ▼
//!      sim::simulate (time, pen moves,            link::Session (journal, resume,   Job::files()
//!      device errors; sim::svg)                   handshake) ─► link::stream_job    (HP-GL / G-code
//!                                                 ─► serial port / simdev::SimDevice  files)
//! ```
//!
//! [`render::device_job`] runs everything from a deck to a [`device::Job`]
//! (fitted inside the device's reach, as the binary's `render --device`,
//! `sim` and `plot` do).
//!
//! The modules:
//!
//! * [`deck`] parses and validates a deck of cards (errors carry `file:line:col`).
//! * [`figure`] holds the posed ellipsoids and joints and performs the report's actions.
//! * [`script`] runs the action cards and yields one [`script::Frame`] per `draw`
//!   and per frame of an `animate` block ([`pace`] cuts the shares).
//! * [`hidden`] computes each ellipsoid's outline and keeps its visible runs
//!   ([`hidden::exact`], the default, or the report's [`hidden::method_1974`]).
//! * [`render`] is the picture pipeline as one call: [`render::render_frames`],
//!   [`render::compose`], [`render::device_job`].
//! * [`page`] maps the picture plane onto paper in millimetres.
//! * [`optimize`] joins, simplifies and orders a sheet's polylines for the pen.
//! * [`input`] reads SVG drawings made elsewhere into sheets.
//! * [`output`] writes SVG, the JSON frame dump, PNG previews and files.
//! * [`device`] holds the plotter profiles and writes jobs in HP-GL or G-code.
//! * [`sim`] runs a job through a simulated plotter: time, distances, errors.
//! * [`link`] streams a job to a plotter over a serial link, with a resume
//!   journal ([`link::Session`]).
//! * [`simdev`] is a simulated plotter on a pseudo-terminal, for the link.
//! * [`geom`] holds the small geometry shared by the stages.
//! * [`protocol`] owns each device language's lexing, framing, error tables
//!   and sync commands, for the writers, the simulator and the link.
//!
//! From a deck to a plotter's bytes and what the plotter would draw:
//!
//! ```
//! use ovoid::device::{DeviceRegistry, JobOptions};
//! use ovoid::render::{self, RenderOptions};
//!
//! let deck = ovoid::deck::parse_str(
//!     "ellipsoid ball 20 20 20\nview 0 0 300\nshift 0 0 300\ndraw\n",
//!     "ball.deck",
//!     &ovoid::deck::MemoryLoader::new(),
//! )?;
//! let registry = DeviceRegistry::builtin()?;
//! let plotter = registry.get("hp7475a")?;
//! let made = render::device_job(&deck, &RenderOptions::default(), plotter, &JobOptions::default())?;
//! let report = ovoid::sim::simulate(made.job.stream_bytes(), plotter);
//! assert_eq!(report.errors().count(), 0);
//! assert!(report.time_s > 0.0);
//! assert!(!report.record.strokes.is_empty());
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod colour;
pub mod deck;
pub mod device;
pub mod figure;
pub mod geom;
pub mod hidden;
pub mod input;
pub mod link;
pub mod optimize;
pub mod output;
pub mod pace;
pub mod page;
pub mod protocol;
pub mod render;
pub mod script;
pub mod sim;
pub mod simdev;
mod suggest;

#[cfg(test)]
mod test_rng;
