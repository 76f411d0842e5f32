//! The device loop: wire, buffer, handshake, execution, replies, faults.

use std::collections::VecDeque;
use std::io::{ErrorKind, Read, Write};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use serialport::TTYPort;

use super::exec::Executor;
use super::{SimOptions, SimResult};
use crate::device::{DeviceProfile, Dialect, Protocol};
use crate::protocol::marlin::checksum;

const XON: u8 = 0x11;
const XOFF: u8 = 0x13;
const PLANNER_BLOCKS: usize = 16;
/// Simulated seconds a reboot takes (a bootloader's wait).
const BOOT_S: f64 = 0.5;
/// How long a device told to stop may make no progress before it quits.
const JAMMED: Duration = Duration::from_secs(2);

struct Dev {
    profile: DeviceProfile,
    opts: SimOptions,
    byte_time: f64,
    wire: VecDeque<(u8, f64)>,
    wire_free: f64,
    input: VecDeque<(u8, f64)>,
    cap: usize,
    overflows: u64,
    received: u64,
    executed: Vec<u8>,
    exec: Executor,
    exec_free: f64,
    /// Grbl/Marlin: end times of planned blocks.
    planner: VecDeque<f64>,
    parse_after: f64,
    out: VecDeque<(f64, Vec<u8>)>,
    busy: f64,
    wire_busy: f64,
    first_byte: Option<f64>,
    commands: u64,
    fired: Vec<String>,
    // HP-GL
    esc: Option<Vec<u8>>,
    xon_xoff: Option<(usize, usize)>,
    xoff_char_set: bool,
    xon_char_set: bool,
    xoff_sent: bool,
    enq_block: Option<usize>,
    enq_pending: bool,
    hpgl_error: u32,
    io_error: u32,
    storm_until: f64,
    // Grbl / Marlin
    alarm: bool,
    hold: bool,
    last_n: i64,
    halted: bool,
    /// Rebooting until then: bytes arriving are lost.
    boot_until: f64,
}

impl Dev {
    fn free(&self) -> usize {
        self.cap.saturating_sub(self.input.len())
    }

    fn reply(&mut self, t: f64, bytes: &[u8]) {
        self.out.push_back((t, bytes.to_vec()));
    }

    fn is_hpgl(&self) -> bool {
        self.profile.protocol == Protocol::Hpgl
    }

    fn wire_held(&self, now: f64) -> bool {
        self.xoff_sent || now < self.storm_until
    }

    /// A byte arrives at the device at time `t`.
    fn receive(&mut self, b: u8, t: f64) {
        self.received += 1;
        self.first_byte.get_or_insert(t);
        if t < self.boot_until {
            return;
        }
        if self.is_hpgl() {
            self.receive_hpgl(b, t);
        } else {
            self.receive_line(b, t);
        }
    }

    fn push_input(&mut self, b: u8, t: f64) {
        if self.input.len() >= self.cap {
            self.overflows += 1;
            self.io_error = 16;
        } else {
            self.input.push_back((b, t));
        }
    }

    fn receive_hpgl(&mut self, b: u8, t: f64) {
        if let Some(seq) = &mut self.esc {
            seq.push(b);
            let seq = seq.clone();
            if seq.len() == 1 {
                if b != b'.' {
                    self.esc = None;
                    self.io_error = 11;
                }
                return;
            }
            let letter = seq[1].to_ascii_uppercase();
            let with_params = b"@HIMNPST".contains(&letter);
            if with_params && b != b':' {
                return;
            }
            self.esc = None;
            self.device_control(letter, &seq[2..], t);
            return;
        }
        match b {
            0x1b => self.esc = Some(Vec::new()),
            0x05 if self.enq_block.is_some() => {
                if self.free() >= self.enq_block.unwrap_or(0) {
                    self.reply(t, &[0x06]);
                } else {
                    self.enq_pending = true;
                }
            }
            _ => self.push_input(b, t),
        }
    }

    fn device_control(&mut self, letter: u8, params: &[u8], t: f64) {
        let text = String::from_utf8_lossy(params.strip_suffix(b":").unwrap_or(params)).to_string();
        let p: Vec<Option<usize>> = text.split(';').map(|s| s.trim().parse().ok()).collect();
        let at = |i: usize| p.get(i).copied().flatten();
        match letter {
            b'B' => {
                let f = format!("{}\r", self.free());
                self.reply(t, f.as_bytes());
            }
            b'E' => {
                let f = format!("{}\r", self.io_error);
                self.io_error = 0;
                self.reply(t, f.as_bytes());
            }
            b'L' => {
                let f = format!("{}\r", self.cap);
                self.reply(t, f.as_bytes());
            }
            b'K' => self.input.clear(),
            b'R' => {
                self.xon_xoff = None;
                self.enq_block = None;
                self.xoff_char_set = false;
                self.xon_char_set = false;
            }
            b'H' | b'I' => {
                let block = at(0).unwrap_or(80).clamp(1, self.cap);
                if at(1).is_some_and(|c| c != 0) {
                    self.enq_block = Some(block);
                } else if at(2).is_some_and(|c| c == XON as usize) {
                    self.xon_char_set = true;
                    self.xon_xoff = Some((block, (block + 1).max(self.cap.min(128))));
                }
            }
            b'N' if at(1).is_some_and(|c| c == XOFF as usize) => self.xoff_char_set = true,
            _ => {}
        }
    }

    fn flow(&mut self, t: f64) {
        if let (Some((thr, on)), true, true) =
            (self.xon_xoff, self.xon_char_set, self.xoff_char_set)
        {
            let free = self.free();
            if !self.xoff_sent && free < thr {
                self.xoff_sent = true;
                self.reply(t, &[XOFF]);
            } else if self.xoff_sent && free >= on.min(self.cap) {
                self.xoff_sent = false;
                self.reply(t, &[XON]);
            }
        }
        if self.enq_pending && self.free() >= self.enq_block.unwrap_or(0) {
            self.enq_pending = false;
            self.reply(t, &[0x06]);
        }
    }

    fn run_exec(&mut self, cmd: &[u8], start: f64) -> f64 {
        let d = self.exec.exec(cmd);
        self.busy += d;
        self.exec_free = start + d;
        self.exec_free
    }

    fn execute_hpgl(&mut self, now: f64) {
        loop {
            let Some(end) = self.input.iter().position(|&(b, _)| b == b';') else {
                // A plotter parses as bytes come: the complete coordinate
                // pairs of a PU/PD/PA/PR still being received are plotted
                // before its terminator arrives, so a command longer than
                // the buffer (or than the Xoff threshold) never jams it.
                if !self.execute_partial(now) {
                    return;
                }
                continue;
            };
            let complete = self.input[end].1;
            let start = self.exec_free.max(complete);
            if start > now {
                return;
            }
            let bytes: Vec<u8> = self.input.drain(..=end).map(|(b, _)| b).collect();
            self.flow(start);
            let text = String::from_utf8_lossy(&bytes).trim().to_ascii_uppercase();
            if self.opts.faults.error_at == Some(self.commands) {
                self.hpgl_error = 1;
                self.fired
                    .push(format!("HP-GL error 1 at command {}", self.commands));
            }
            self.commands += 1;
            if text.starts_with("OA") {
                self.exec_free = start;
                self.reply(start, b"0,0,0\r");
                continue;
            }
            if text.starts_with("OE") {
                let e = format!("{}\r", self.hpgl_error);
                self.hpgl_error = 0;
                self.reply(start, e.as_bytes());
                continue;
            }
            self.executed.extend_from_slice(&bytes);
            self.run_exec(&bytes, start);
        }
    }

    /// Plot the complete coordinate pairs at the head of an unterminated
    /// PU/PD/PA/PR, keeping its mnemonic for the rest. Returns whether any
    /// were plotted.
    fn execute_partial(&mut self, now: f64) -> bool {
        let bytes: Vec<u8> = self.input.iter().map(|&(b, _)| b).collect();
        let Some(split) = pairs_prefix(&bytes) else {
            return false;
        };
        let complete = self.input[split.separator].1;
        let start = self.exec_free.max(complete);
        if start > now {
            return false;
        }
        let mut cmd = bytes[..split.separator].to_vec();
        cmd.push(b';');
        self.input.drain(split.numbers..=split.separator);
        self.flow(start);
        self.executed.extend_from_slice(&cmd);
        self.run_exec(&cmd, start);
        true
    }

    fn receive_line(&mut self, b: u8, t: f64) {
        let grbl = self.profile.dialect != Some(Dialect::Marlin);
        if grbl {
            match b {
                b'?' => {
                    let state = if self.alarm {
                        "Alarm"
                    } else if self.hold {
                        "Hold:0"
                    } else if self.exec_free > t || !self.input.is_empty() {
                        "Run"
                    } else {
                        "Idle"
                    };
                    let s = format!("<{state}|MPos:0.000,0.000,0.000|FS:0,0>\r\n");
                    self.reply(t, s.as_bytes());
                    return;
                }
                b'!' => {
                    self.hold = true;
                    return;
                }
                b'~' => {
                    self.hold = false;
                    return;
                }
                0x18 => {
                    self.reset(t, "soft reset", false);
                    return;
                }
                _ => {}
            }
        }
        self.push_input(b, t);
    }

    /// Reset. A `reboot` (power, DTR, watchdog) takes [`BOOT_S`] during
    /// which arriving bytes are lost, then the banner; a soft reset is
    /// at once.
    fn reset(&mut self, t: f64, why: &str, reboot: bool) {
        self.fired.push(format!("reset ({why})"));
        let t = if reboot {
            self.boot_until = t + BOOT_S;
            self.boot_until
        } else {
            t
        };
        let moving = self.exec_free > t;
        self.input.clear();
        self.planner.clear();
        self.exec = Executor::new(&self.profile);
        self.exec_free = t;
        self.parse_after = t;
        self.hold = false;
        self.out.clear();
        match (self.profile.protocol, self.profile.dialect) {
            (Protocol::Gcode, Some(Dialect::Marlin)) => {
                self.last_n = 0;
                self.reply(t, b"start\n");
            }
            (Protocol::Gcode, _) => {
                self.alarm |= moving;
                self.reply(t, b"\r\nGrbl 1.1h ['$' for help]\r\n");
            }
            _ => {
                self.halted = true;
            }
        }
    }

    fn execute_lines(&mut self, now: f64) {
        let grbl = self.profile.dialect != Some(Dialect::Marlin);
        loop {
            if self.hold || self.halted {
                return;
            }
            let Some(end) = self.input.iter().position(|&(b, _)| b == b'\n') else {
                return;
            };
            let complete = self.input[end].1;
            while self.planner.front().is_some_and(|&e| e <= now) {
                self.planner.pop_front();
            }
            let raw: Vec<u8> = self.input.iter().take(end).map(|&(b, _)| b).collect();
            let mut cmd = String::from_utf8_lossy(&raw).trim().to_string();
            let upper = cmd.to_ascii_uppercase();
            let sync = upper.contains("G4")
                || upper.contains("M3")
                || upper.contains("M5")
                || upper.contains("M400")
                || upper.contains("M110");
            let room = if sync {
                self.exec_free
            } else if self.planner.len() >= PLANNER_BLOCKS {
                self.planner[self.planner.len() - PLANNER_BLOCKS]
            } else {
                f64::NEG_INFINITY
            };
            let parse = complete.max(room).max(self.parse_after);
            if parse > now {
                return;
            }
            self.input.drain(..=end);
            if !grbl && cmd.is_empty() {
                // Marlin skips empty lines without a reply (Grbl answers ok).
                continue;
            }
            if !grbl {
                // A checksum without a line number is refused, as Marlin does.
                if !cmd.starts_with('N') && cmd.contains('*') {
                    let last = self.last_n;
                    let r = format!(
                        "Error:No Line Number with checksum, Last Line: {last}\nResend: {}\nok\n",
                        last + 1
                    );
                    self.reply(parse, r.as_bytes());
                    // Marlin empties its receive buffer after a bad line.
                    self.input.clear();
                    continue;
                }
                // N<n> … *<cs>
                if let Some(rest) = cmd.strip_prefix('N') {
                    let star = cmd.rfind('*');
                    let (body, cs) = match star {
                        Some(s) => (&cmd[..s], cmd[s + 1..].trim().parse::<u32>().ok()),
                        None => (&cmd[..], None),
                    };
                    let n: i64 = rest
                        .split(|c: char| !c.is_ascii_digit())
                        .next()
                        .and_then(|d| d.parse().ok())
                        .unwrap_or(-1);
                    let ok_cs = cs == Some(u32::from(checksum(body.as_bytes())));
                    let last = self.last_n;
                    if !ok_cs || n != last + 1 {
                        let why = if ok_cs {
                            "Line Number is not Last Line Number+1"
                        } else {
                            "checksum mismatch"
                        };
                        let r =
                            format!("Error:{why}, Last Line: {last}\nResend: {}\nok\n", last + 1);
                        self.reply(parse, r.as_bytes());
                        self.input.clear();
                        continue;
                    }
                    self.last_n = n;
                    let after = body.find(' ').map_or("", |s| &body[s + 1..]).trim();
                    cmd = after.to_string();
                }
                if cmd.to_ascii_uppercase().starts_with("M110") {
                    self.last_n = cmd
                        .to_ascii_uppercase()
                        .split('N')
                        .nth(1)
                        .and_then(|v| v.trim().parse().ok())
                        .unwrap_or(0);
                    self.reply(parse, b"ok\n");
                    continue;
                }
            }
            let is_error = self.opts.faults.error_at == Some(self.commands);
            self.commands += 1;
            if grbl && cmd.starts_with('$') {
                if cmd == "$X" {
                    self.alarm = false;
                    self.reply(parse, b"[MSG:Caution: Unlocked]\r\nok\r\n");
                } else {
                    self.reply(parse, b"ok\r\n");
                }
                continue;
            }
            if grbl && self.alarm {
                self.reply(parse, b"error:9\r\n");
                continue;
            }
            if is_error {
                self.fired
                    .push(format!("device error at command {}", self.commands - 1));
                if grbl {
                    self.reply(parse, b"error:20\r\n");
                } else {
                    self.reply(parse, b"Error:Printer halted. kill() called!\n");
                    self.halted = true;
                }
                continue;
            }
            self.executed.extend_from_slice(cmd.as_bytes());
            self.executed.push(b'\n');
            let start = self.exec_free.max(parse);
            let end_t = self.run_exec(cmd.as_bytes(), start);
            let ok_at = if sync { end_t } else { parse };
            if sync {
                self.parse_after = end_t;
            } else {
                self.planner.push_back(end_t);
            }
            let ok: &[u8] = if grbl { b"ok\r\n" } else { b"ok\n" };
            self.reply(ok_at, ok);
            if self.opts.chatty && grbl {
                self.reply(ok_at, b"<Run|MPos:0.000,0.000,0.000|FS:0,0>\r\n");
            }
        }
    }
}

pub(super) fn run(
    mut master: TTYPort,
    slave: TTYPort,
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
    let mut d = Dev {
        cap: profile.serial.buffer_bytes,
        exec: Executor::new(&profile),
        byte_time: 10.0 / f64::from(baud),
        profile,
        wire: VecDeque::new(),
        wire_free: 0.0,
        input: VecDeque::new(),
        overflows: 0,
        received: 0,
        executed: Vec::new(),
        exec_free: 0.0,
        planner: VecDeque::new(),
        parse_after: 0.0,
        out: VecDeque::new(),
        busy: 0.0,
        wire_busy: 0.0,
        first_byte: None,
        commands: 0,
        fired: Vec::new(),
        esc: None,
        xon_xoff: None,
        xoff_char_set: false,
        xon_char_set: false,
        xoff_sent: false,
        enq_block: None,
        enq_pending: false,
        hpgl_error: 0,
        io_error: 0,
        storm_until: 0.0,
        alarm: opts.start_in_alarm,
        hold: false,
        last_n: 0,
        halted: false,
        boot_until: 0.0,
        opts,
    };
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
            if d.wire_held(now) {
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
            d.receive(b, arrive);
            if d.is_hpgl() {
                d.flow(arrive);
            }
            let r = d.received;
            if faults.xoff_storm && d.xon_xoff.is_some() && r >= storm_next {
                storm_next = r + 97;
                d.reply(arrive, &[XOFF]);
                d.storm_until = arrive + 0.02;
                d.fired.push("xoff storm".into());
                let until = d.storm_until;
                d.reply(until, &[XON]);
            }
            if faults.disconnect_after.is_some_and(|n| r >= n) && connected {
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
                d.reset(arrive, "injected", true);
            }
            if !garbage_done && faults.garbage_after.is_some_and(|n| r >= n) {
                garbage_done = true;
                d.fired.push(format!("garbage after {r} bytes"));
                d.reply(arrive, b"\x7f#~%garbage\xfe\r\n");
            }
        }
        if !connected {
            break;
        }
        if !d.halted {
            if d.is_hpgl() {
                d.execute_hpgl(now);
            } else {
                d.execute_lines(now);
            }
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
    let end = d.exec.finish();
    d.busy += end;
    let report = crate::sim::simulate(&d.executed, &d.profile);
    SimResult {
        elapsed_s: (d.exec_free + end).max(d.wire_free) - d.first_byte.unwrap_or(0.0),
        executed: d.executed,
        report,
        overflows: d.overflows,
        received: d.received,
        busy_s: d.busy,
        wire_busy_s: d.wire_busy,
        faults_fired: d.fired,
    }
}

/// Where the complete coordinate pairs of an unterminated PU/PD/PA/PR end.
#[derive(Debug, PartialEq, Eq)]
struct PairsPrefix {
    /// Index of the first number (just after the mnemonic).
    numbers: usize,
    /// Index of the separator after the last complete pair.
    separator: usize,
}

/// The complete pairs of `bytes` (an HP-GL command without its `;`): a
/// number is complete once a separator follows it.
fn pairs_prefix(bytes: &[u8]) -> Option<PairsPrefix> {
    let start = bytes.iter().position(|b| !b.is_ascii_whitespace())?;
    let mnemonic = bytes.get(start..start + 2)?.to_ascii_uppercase();
    if !matches!(&mnemonic[..], b"PU" | b"PD" | b"PA" | b"PR") {
        return None;
    }
    let numbers = start + 2;
    let mut count = 0usize;
    let mut in_number = false;
    let mut last_pair_end = None;
    for (i, &b) in bytes.iter().enumerate().skip(numbers) {
        match b {
            b'0'..=b'9' | b'+' | b'-' | b'.' => in_number = true,
            b',' | b' ' | b'\r' | b'\n' | b'\t' => {
                if in_number {
                    in_number = false;
                    count += 1;
                    if count.is_multiple_of(2) {
                        last_pair_end = Some(i);
                    }
                }
            }
            // Anything else: leave it to the terminator.
            _ => return None,
        }
    }
    last_pair_end.map(|separator| PairsPrefix { numbers, separator })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn complete_pairs_before_the_terminator() {
        assert_eq!(
            pairs_prefix(b"PD10,20,30,40,5"),
            Some(PairsPrefix {
                numbers: 2,
                separator: 13
            })
        );
        // The second pair's y has no separator yet: only the first pair.
        assert_eq!(
            pairs_prefix(b" PA1,2,3,4"),
            Some(PairsPrefix {
                numbers: 3,
                separator: 6
            })
        );
        assert_eq!(pairs_prefix(b"PD10,20"), None);
        assert_eq!(pairs_prefix(b"PD10,"), None);
        assert_eq!(pairs_prefix(b"SP1,2,"), None);
        assert_eq!(pairs_prefix(b"LBab,cd,"), None);
        assert_eq!(pairs_prefix(b""), None);
    }
}
