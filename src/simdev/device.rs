//! The device loop: the wire, faults on demand, the language's firmware
//! ([`Firmware`]: HP-GL, Grbl or Marlin) receiving and executing, replies
//! going out when due.

use std::io::{ErrorKind, Read, Write};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use serialport::TTYPort;

use super::grbl::Grbl;
use super::hpgl::Hpgl;
use super::marlin::Marlin;
use super::wire::{Reset, Wire};
use super::{SimOptions, SimResult};
use crate::device::{DeviceProfile, Machine};
use crate::protocol::hpgl::{XOFF, XON};
use crate::sim::SimReport;

/// How long a device told to stop may make no progress before it quits.
const JAMMED: Duration = Duration::from_secs(2);

/// What one device language does with the bytes that reach it.
pub(super) trait Firmware: Send {
    /// A byte arrives at `t` (not while rebooting).
    fn receive(&mut self, w: &mut Wire, b: u8, t: f64);
    /// After a byte arrived: flow control.
    fn after_receive(&mut self, _w: &mut Wire, _t: f64) {}
    /// Parse and execute what can be by `now`.
    fn execute(&mut self, w: &mut Wire, now: f64);
    /// Reset (the wire's part included).
    fn reset(&mut self, w: &mut Wire, t: f64, why: &str, kind: Reset);
    /// Switched off and on again (unplugged and plugged back): as after a
    /// reboot, whatever a reset would leave stopped.
    fn power_cycle(&mut self, w: &mut Wire, t: f64) {
        self.reset(w, t, "power cycle", Reset::Reboot);
    }
    /// Whether the device holds the wire (it has sent XOFF).
    fn holds_wire(&self) -> bool {
        false
    }
    /// Whether Xon/Xoff is configured.
    fn xon_xoff(&self) -> bool {
        false
    }
    /// The end: seconds still owed for the last moves, and the record.
    fn finish(self: Box<Self>, w: &Wire) -> (f64, SimReport);
}

fn firmware(profile: &DeviceProfile, opts: &SimOptions) -> Box<dyn Firmware> {
    match (&profile.machine, profile.gcode()) {
        (Machine::Hpgl(_), _) | (_, None) => Box::new(Hpgl::new(profile, opts)),
        (Machine::Marlin(_), Some(spec)) => Box::new(Marlin::new(profile, spec)),
        (Machine::Grbl(_), Some(spec)) => Box::new(Grbl::new(profile, spec, opts.start_in_alarm)),
    }
}

/// How long an unplugged device stays away before it is plugged back.
const UNPLUGGED: Duration = Duration::from_millis(300);

/// How long a replugged device waits for its old port's name to come free.
const SAME_NAME: Duration = Duration::from_secs(3);

/// Plug the device back in: a new pty, under the old name if it comes free
/// in time (as a USB adapter comes back as the same `/dev/ttyUSB0`),
/// else under a new one, written to `port`.
fn replug(port: &Mutex<(String, u64)>, stop: &AtomicBool) -> std::io::Result<(TTYPort, TTYPort)> {
    std::thread::sleep(UNPLUGGED);
    let old = port.lock().unwrap_or_else(|e| e.into_inner()).0.clone();
    let since = Instant::now();
    loop {
        let (mut master, slave) = super::pair()?;
        let name = serialport::SerialPort::name(&slave).unwrap_or_default();
        if name == old || since.elapsed() > SAME_NAME || stop.load(Ordering::SeqCst) {
            let _ = serialport::SerialPort::set_timeout(&mut master, Duration::from_millis(0));
            let mut p = port.lock().unwrap_or_else(|e| e.into_inner());
            *p = (name, p.1 + 1);
            return Ok((master, slave));
        }
        drop((master, slave));
        std::thread::sleep(Duration::from_millis(50));
    }
}

pub(super) fn run(
    (mut master, mut slave): (TTYPort, TTYPort),
    port: Arc<Mutex<(String, u64)>>,
    profile: DeviceProfile,
    opts: SimOptions,
    stop: Arc<AtomicBool>,
    (started, last_input_ms): (Instant, Arc<std::sync::atomic::AtomicU64>),
) -> SimResult {
    let _ = serialport::SerialPort::set_timeout(&mut master, Duration::from_millis(0));
    let baud = opts.baud.unwrap_or(profile.serial.baud).max(1);
    let speed = if opts.speed.is_finite() && opts.speed > 0.0 {
        opts.speed
    } else {
        1.0
    };
    let mut fw = firmware(&profile, &opts);
    let mut d = Wire::new(opts, profile.serial.buffer_bytes, baud);
    let faults = d.opts.faults.clone();
    let mut now = 0.0f64;
    let mut last = Instant::now();
    let mut stalled_until: Option<Instant> = None;
    let mut stall_done = false;
    let mut garbage_done = false;
    let mut reset_done = false;
    let mut storm_next = 64u64;
    let mut buf = [0u8; 4096];
    let mut connected = true;
    let mut disconnect_done = false;
    let mut stuck: Option<((u64, u64, usize, usize), Instant)> = None;
    loop {
        let real = Instant::now();
        if let Some(u) = stalled_until {
            if real < u {
                std::thread::sleep(Duration::from_micros(500));
                last = Instant::now();
                continue;
            }
            stalled_until = None;
            last = real;
        }
        now += real.duration_since(last).as_secs_f64() * speed;
        last = real;
        let mut active = false;
        // Host bytes onto the wire.
        if connected {
            match master.read(&mut buf) {
                Ok(n) => {
                    if n > 0 {
                        active = true;
                    }
                    for &b in &buf[..n] {
                        d.wire.push_back((b, now));
                    }
                }
                Err(e) if e.kind() == ErrorKind::TimedOut || e.kind() == ErrorKind::WouldBlock => {}
                Err(_) => {}
            }
        }
        // Wire → device.
        while let Some(&(b, t)) = d.wire.front() {
            if fw.holds_wire() || now < d.storm_until {
                break;
            }
            let start = d.wire_free.max(t);
            let arrive = start + d.byte_time;
            if arrive > now {
                break;
            }
            d.wire.pop_front();
            d.wire_free = arrive;
            d.wire_busy += d.byte_time;
            let b = if faults.corrupt.contains(&(d.received + 1)) {
                d.fired.push(format!("corrupted byte {}", d.received + 1));
                b ^ 0x02
            } else {
                b
            };
            if d.arrive(arrive) {
                fw.receive(&mut d, b, arrive);
            }
            fw.after_receive(&mut d, arrive);
            let r = d.received;
            if faults.xoff_storm && fw.xon_xoff() && r >= storm_next {
                storm_next = r + 97;
                d.reply(arrive, &[XOFF]);
                d.storm_until = arrive + 0.02;
                d.fired.push("xoff storm".into());
                let until = d.storm_until;
                d.reply(until, &[XON]);
            }
            if !disconnect_done && faults.disconnect_after.is_some_and(|n| r >= n) {
                disconnect_done = true;
                d.fired.push(format!("disconnect after {r} bytes"));
                connected = false;
                d.wire.clear();
                break;
            }
            if !stall_done && faults.stall_after.is_some_and(|n| r >= n) {
                stall_done = true;
                d.fired.push(format!("stall after {r} bytes"));
                stalled_until = Some(Instant::now() + Duration::from_millis(faults.stall_ms));
                break;
            }
            if !reset_done && faults.reset_after.is_some_and(|n| r >= n) {
                reset_done = true;
                fw.reset(&mut d, arrive, "injected", Reset::Reboot);
            }
            if !garbage_done && faults.garbage_after.is_some_and(|n| r >= n) {
                garbage_done = true;
                d.fired.push(format!("garbage after {r} bytes"));
                d.reply(arrive, b"\x7f#~%garbage\xfe\r\n");
            }
        }
        if !connected {
            // Unplugged: the line drops (the host's port fails), the device
            // loses power and comes back as after a power cycle, with what
            // it drew still on the paper.
            drop((master, slave));
            fw.power_cycle(&mut d, now);
            match replug(&port, &stop) {
                Ok(pair) => (master, slave) = pair,
                Err(e) => {
                    d.fired.push(format!("could not come back: {e}"));
                    let (end, report) = fw.finish(&d);
                    return result(d, end, report);
                }
            }
            d.fired.push("plugged back in".into());
            connected = true;
            // The clock ran on while it was unplugged: it is booted by now.
            continue;
        }
        if !d.halted {
            fw.execute(&mut d, now);
        }
        // Replies due.
        while d.out.front().is_some_and(|o| o.0 <= now) {
            let Some((_, bytes)) = d.out.pop_front() else {
                break;
            };
            let r = if d.opts.split_replies {
                bytes.iter().try_for_each(|b| {
                    master
                        .write_all(std::slice::from_ref(b))
                        .and_then(|_| master.flush())
                })
            } else {
                master.write_all(&bytes)
            };
            if r.is_err() {
                break;
            }
        }
        let idle = d.wire.is_empty() && d.out.is_empty() && d.exec_free <= now;
        // Busy since input first came: receiving or executing.
        if active || (d.received > 0 && !idle && !d.halted) {
            let ms = started.elapsed().as_millis() as u64 + 1;
            last_input_ms.store(ms, Ordering::SeqCst);
        }
        if stop.load(Ordering::SeqCst) {
            if idle || d.halted {
                break;
            }
            // Told to stop but jammed (the wire held by an Xoff no one
            // will lift, a command that never completes): once nothing
            // has moved for a while and nothing is executing, give up
            // rather than wait for ever.
            let mark = (d.received, d.commands, d.executed.len(), d.out.len());
            if stuck.as_ref().is_none_or(|(m, _)| *m != mark) || d.exec_free > now {
                stuck = Some((mark, Instant::now()));
            } else if stuck.as_ref().is_some_and(|(_, t)| t.elapsed() > JAMMED) {
                d.fired.push("stopped while jammed".into());
                break;
            }
        }
        std::thread::sleep(Duration::from_micros(150));
    }
    drop(master);
    drop(slave);
    let (end, report) = fw.finish(&d);
    result(d, end, report)
}

/// What the device did, from its wire and its firmware's record.
fn result(mut d: Wire, end: f64, report: SimReport) -> SimResult {
    d.busy += end;
    SimResult {
        elapsed_s: (d.exec_free + end).max(d.wire_free) - d.first_byte.unwrap_or(0.0),
        executed: d.executed,
        report,
        overflows: d.overflows,
        received: d.received,
        busy_s: d.busy,
        wire_busy_s: d.wire_busy,
        faults_fired: d.fired,
        outputs: d.outputs,
    }
}
