//! The simulated device of either language behind one type: fed bytes as
//! they come, it executes each command as soon as it is complete and
//! reports what that command took (the time model's charge) and said.
//!
//! [`super::simulate`] is a loop over it; the simulated serial device
//! ([`crate::simdev`]) executes the commands it receives through it; the
//! link's progress estimate ([`time_before`]) charges a job's commands with
//! it.

use std::ops::Range;

use super::gcode::GcodePlotter;
use super::hpgl::HpglPlotter;
use super::{DeviceMessage, SimReport};
use crate::device::{DeviceProfile, Job, Placement};

/// What executing one command did.
#[derive(Debug, Clone, PartialEq)]
pub struct Step {
    /// Seconds it takes, charged by the time model's rule (see
    /// [`super::time::Planner::charged`]).
    pub seconds: f64,
    /// The messages it raised, as indices into the machine's messages.
    pub messages: Range<usize>,
}

/// A simulated device, HP-GL or G-code.
#[derive(Debug)]
pub enum Plotter {
    /// An HP-GL plotter.
    Hpgl(HpglPlotter),
    /// A Grbl or Marlin machine.
    Gcode(GcodePlotter),
}

impl Plotter {
    /// A device for `profile` on the paper of `placement`, just switched on.
    pub fn new(profile: &DeviceProfile, placement: Placement) -> Self {
        match profile.gcode() {
            None => Plotter::Hpgl(HpglPlotter::new(profile, placement)),
            Some(spec) => Plotter::Gcode(GcodePlotter::new(profile, spec, placement)),
        }
    }

    /// A device for `profile` on its default paper (as [`super::simulate`]).
    pub fn for_profile(profile: &DeviceProfile) -> Self {
        Self::new(profile, super::default_placement(profile))
    }

    /// Execute every command `bytes` complete; the seconds they take.
    pub fn feed(&mut self, bytes: &[u8]) -> f64 {
        match self {
            Plotter::Hpgl(m) => m.feed(bytes),
            Plotter::Gcode(m) => m.feed(bytes),
        }
    }

    /// The end of the input: the command under way, the end-of-run notes and
    /// the rest of the last chain of moves; their seconds.
    pub fn finish(&mut self) -> f64 {
        match self {
            Plotter::Hpgl(m) => m.finish(),
            Plotter::Gcode(m) => m.finish(),
        }
    }

    /// Everything the device reported so far, in input order.
    pub fn messages(&self) -> &[DeviceMessage] {
        match self {
            Plotter::Hpgl(m) => m.messages(),
            Plotter::Gcode(m) => m.messages(),
        }
    }

    /// Commands (HP-GL instructions, G-code lines) executed so far.
    pub fn commands(&self) -> usize {
        match self {
            Plotter::Hpgl(m) => m.commands(),
            Plotter::Gcode(m) => m.commands(),
        }
    }

    /// A pause of the job the device is not told of (no bytes: the
    /// operator's turn), counted with the device's own.
    pub fn operator_pause(&mut self) {
        match self {
            Plotter::Hpgl(m) => m.operator_pause(),
            Plotter::Gcode(m) => m.operator_pause(),
        }
    }

    /// The operator changed the pen (after `park_s` seconds of moves that
    /// parked it): counted as a pen change, a pause when the device was not
    /// told of it (`untold`: no bytes).
    pub fn operator_pen_change(&mut self, park_s: f64, untold: bool) {
        if untold {
            self.operator_pause();
        }
        let rec = match self {
            Plotter::Hpgl(m) => m.record_mut(),
            Plotter::Gcode(m) => m.record_mut(),
        };
        rec.operator_pen_changes += 1;
        rec.pen_change_s += park_s;
    }

    /// The operator put in the next sheet (a device with no sheet feeder).
    pub fn next_sheet(&mut self) {
        match self {
            Plotter::Hpgl(m) => m.next_sheet(),
            Plotter::Gcode(m) => m.next_sheet(),
        }
    }

    /// What it did over the bytes it was fed.
    pub fn report(self) -> SimReport {
        match self {
            Plotter::Hpgl(m) => m.report(),
            Plotter::Gcode(m) => m.report(),
        }
    }
}

/// Estimated plot seconds before each command of `job`, and the total at
/// the end (one more entry than commands): each command charged as the
/// simulated device executes it.
pub fn time_before(job: &Job, profile: &DeviceProfile) -> Vec<f64> {
    let mut m = Plotter::for_profile(profile);
    let mut t = 0.0;
    let mut v = Vec::with_capacity(job.commands.len() + 1);
    for c in &job.commands {
        v.push(t);
        t += m.feed(job.command_bytes(c));
    }
    v.push(t + m.finish());
    v
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::device::{DeviceRegistry, Protocol};

    const HPGL: &[u8] = b"IN;SP1;PU100,100;PD200,100,200,200;PU;PA300,300;PD400,300;\
        LBlabel\x03PD;PU;SP2;PR;PD10,10,-5,3;PU;XX;OA;SP0;IN;";
    const GRBL: &[u8] = b"G21\nG90\nM3 S0\nG0 X10 Y10\nM3 S1000\nG4 P0.1\nG1 X20 Y10 F600\n\
        G1 X20 Y20\nG1 X10 Y20\nM3 S0\nG4 P0.1\nG0 X0 Y0\nM30\nG4 P0.01\n";

    fn profile(name: &str) -> DeviceProfile {
        DeviceRegistry::builtin()
            .unwrap()
            .get(name)
            .unwrap()
            .clone()
    }

    #[test]
    fn fed_a_byte_at_a_time_it_reports_what_a_whole_run_does() {
        for (dev, bytes) in [("hp7475a", HPGL), ("grbl-servo", GRBL)] {
            let p = profile(dev);
            let whole = super::super::simulate(bytes, &p);
            let mut m = Plotter::for_profile(&p);
            let mut charged = 0.0;
            for b in bytes {
                charged += m.feed(std::slice::from_ref(b));
            }
            charged += m.finish();
            let stepped = m.report();
            assert_eq!(stepped, whole, "{dev}");
            assert!(
                (charged - whole.time_s).abs() <= 1e-9 * whole.time_s,
                "{dev}: {charged} charged vs {} s",
                whole.time_s
            );
            assert!(whole.time_s > 0.0);
        }
    }

    #[test]
    fn a_move_is_charged_when_it_is_read_and_a_stop_takes_the_rest_of_its_chain() {
        let p = profile("grbl-servo");
        let mut m = Plotter::for_profile(&p);
        assert_eq!(m.feed(b"G21\nG90\n"), 0.0);
        let v = p.motion.travel_speed_mm_s;
        let first = m.feed(b"G0 X10 Y0\n");
        assert!((first - 10.0 / v).abs() < 1e-12, "{first}");
        // The dwell brings the chain to rest: the acceleration's extra time
        // and the dwell itself.
        let stop = m.feed(b"G4 P0.5\n");
        assert!(stop > 0.5, "{stop}");
        let total = first + stop;
        assert!((total - m.report().time_s).abs() < 1e-12);
    }

    #[test]
    fn time_before_ends_at_the_time_model_total() {
        let p = profile("hp7475a");
        let mut job = Job::new(Protocol::Hpgl, false);
        use crate::device::CommandKind::*;
        for (k, b) in [
            (Setup, &b"IN;"[..]),
            (SelectPen(1), b"SP1;"),
            (Travel, b"PU100,100;"),
            (PenDown, b"PD1000,100,1000,1000;"),
            (PenUp, b"PU;"),
            (Sync, b"OA;"),
        ] {
            job.push(k, b, None);
        }
        let t = time_before(&job, &p);
        assert_eq!(t.len(), job.commands.len() + 1);
        assert!(t.windows(2).all(|w| w[0] <= w[1]));
        let model = super::super::simulate(&job.bytes, &p).time_s;
        assert!((t[t.len() - 1] - model).abs() <= 1e-9 * model);
    }
}
