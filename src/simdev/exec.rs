//! How long the simulated device takes for each command, under the name
//! callers knew: the simulator's machine ([`crate::sim::Plotter`]), which
//! charges the time model command by command (each move at its cruise time
//! while its chain runs, the rest of the chain on the command that brings
//! it to rest), so the total equals the time model's.

use crate::device::DeviceProfile;
use crate::sim::Plotter;

/// The per-command clock of a device.
#[derive(Debug)]
pub struct Executor(Plotter);

impl Executor {
    /// An executor for `profile` (on its default paper).
    pub fn new(profile: &DeviceProfile) -> Self {
        Executor(Plotter::for_profile(profile))
    }

    /// Seconds to execute `cmd`: the commands it completes (one HP-GL
    /// instruction group or one G-code line, framing removed).
    pub fn exec(&mut self, cmd: &[u8]) -> f64 {
        self.0.feed(cmd)
    }

    /// Seconds still owed at the end (the last chain).
    pub fn finish(&mut self) -> f64 {
        self.0.finish()
    }
}
