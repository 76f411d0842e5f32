//! The device languages, one module each, owning what every user of a
//! language needs to agree on: how its bytes are lexed and framed, what its
//! error numbers mean, and its sync commands.
//!
//! * [`hpgl`] — HP-GL/1: the one tokenizer (instructions and their
//!   parameters, labels, `ESC .` device-control sequences), fed byte by byte
//!   or over a whole buffer; the `OE` and `ESC.E` error tables; sync points.
//! * [`gcode`] — G-code lines and words, as Grbl reads them.
//! * [`grbl`] — Grbl 1.1: error and alarm numbers and their meanings,
//!   real-time bytes, the sync line, the banner.
//! * [`marlin`] — Marlin: the checksum, `N… *cs` framing and its checks,
//!   the sync line, the refusal texts.
//! * [`sniff`] — which language a file's bytes look like, checked before a
//!   file is sent to (or simulated on) a device.
//!
//! The users: the device writers ([`crate::device`]), the simulator
//! ([`crate::sim`]), the simulated device ([`crate::simdev`]) and the serial
//! link ([`crate::link`]). Nothing here does I/O or keeps a device's state
//! beyond what lexing needs.

pub mod gcode;
pub mod grbl;
pub mod hpgl;
pub mod marlin;
pub mod sniff;

use crate::device::Protocol;

/// What the link sends before a sheet's end commands when a run stops
/// cleanly half-way (the pen lifted and, for HP-GL, absolute coordinates for
/// the park move); empty when the language needs nothing.
pub fn before_park(protocol: Protocol) -> &'static [u8] {
    match protocol {
        Protocol::Hpgl => hpgl::LIFT_ABSOLUTE,
        Protocol::Gcode => b"",
    }
}
