//! What every simulated device has whatever its language: the wire from
//! the host, the receive buffer, the replies waiting to go out, the clock
//! of its execution, its counters and the faults that fired.

use std::collections::VecDeque;

use super::SimOptions;

/// How a device restarts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Reset {
    /// A soft reset (Grbl's Ctrl-X): at once.
    Soft,
    /// A reboot (power, DTR, watchdog): [`BOOT_S`] during which arriving
    /// bytes are lost, then the banner.
    Reboot,
}

/// Simulated seconds a reboot takes (a bootloader's wait).
pub(super) const BOOT_S: f64 = 0.5;

/// The language-neutral part of a simulated device.
#[derive(Debug)]
pub(super) struct Wire {
    pub opts: SimOptions,
    /// Seconds one byte takes on the wire at the baud.
    pub byte_time: f64,
    /// Host bytes read off the pty and when, not yet arrived.
    pub wire: VecDeque<(u8, f64)>,
    /// When the wire is next free.
    pub wire_free: f64,
    /// The receive buffer: bytes and their arrival times.
    pub input: VecDeque<(u8, f64)>,
    /// Its size.
    pub cap: usize,
    pub overflows: u64,
    pub received: u64,
    /// The bytes executed (what the record is of).
    pub executed: Vec<u8>,
    /// When execution is next free.
    pub exec_free: f64,
    /// Replies and when their last byte has reached the host.
    pub out: VecDeque<(f64, Vec<u8>)>,
    /// When the one outgoing line is next free: a reply starts only once
    /// the one before it has been sent.
    pub line_free: f64,
    /// Seconds between a reply becoming ready and its first byte (the
    /// plotter's turnaround delay).
    pub turnaround: f64,
    /// Simulated seconds spent executing.
    pub busy: f64,
    /// Simulated seconds the wire carried host bytes.
    pub wire_busy: f64,
    pub first_byte: Option<f64>,
    /// Commands taken for execution (counted for `Faults::error_at`).
    pub commands: u64,
    pub fired: Vec<String>,
    /// An Xoff storm holds the wire until then.
    pub storm_until: f64,
    /// Stopped for good (a Marlin kill, an HP-GL plotter reset).
    pub halted: bool,
    /// Rebooting until then: bytes arriving are lost.
    pub boot_until: f64,
    /// Output instructions executed: mnemonic, and the executed bytes
    /// before it.
    pub outputs: Vec<(String, usize)>,
}

impl Wire {
    /// A device with a `cap`-byte buffer at `baud`.
    pub fn new(opts: SimOptions, cap: usize, baud: u32) -> Self {
        Wire {
            byte_time: 10.0 / f64::from(baud.max(1)),
            wire: VecDeque::new(),
            wire_free: 0.0,
            input: VecDeque::new(),
            cap,
            overflows: 0,
            received: 0,
            executed: Vec::new(),
            exec_free: 0.0,
            out: VecDeque::new(),
            line_free: 0.0,
            turnaround: opts.turnaround_s.max(0.0),
            busy: 0.0,
            wire_busy: 0.0,
            first_byte: None,
            commands: 0,
            fired: Vec::new(),
            storm_until: 0.0,
            halted: false,
            boot_until: 0.0,
            outputs: Vec::new(),
            opts,
        }
    }

    /// Free bytes in the receive buffer.
    pub fn free(&self) -> usize {
        self.cap.saturating_sub(self.input.len())
    }

    /// Send `bytes`, ready at time `t`: on the one outgoing line after
    /// the reply before it (and the turnaround delay), each byte taking
    /// its time at the baud. Returns when the last byte has gone.
    pub fn reply(&mut self, t: f64, bytes: &[u8]) -> f64 {
        let start = (t + self.turnaround).max(self.line_free);
        let done = start + bytes.len() as f64 * self.byte_time;
        self.line_free = done;
        self.out.push_back((done, bytes.to_vec()));
        done
    }

    /// A flow-control byte (XON, XOFF, ACK) ready at `t`: on the same line,
    /// after the reply being sent, but without the turnaround delay.
    pub fn control(&mut self, t: f64, b: u8) -> f64 {
        let start = t.max(self.line_free);
        let done = start + self.byte_time;
        self.line_free = done;
        self.out.push_back((done, vec![b]));
        done
    }

    /// A byte arrives at `t`: counted; whether the device takes it (not
    /// while rebooting).
    pub fn arrive(&mut self, t: f64) -> bool {
        self.received += 1;
        self.first_byte.get_or_insert(t);
        t >= self.boot_until
    }

    /// Into the receive buffer; `false` when it was full (the byte lost).
    pub fn push_input(&mut self, b: u8, t: f64) -> bool {
        if self.input.len() >= self.cap {
            self.overflows += 1;
            false
        } else {
            self.input.push_back((b, t));
            true
        }
    }

    /// Count a command taken for execution; whether the fault says it
    /// fails.
    pub fn next_command_fails(&mut self) -> bool {
        let fails = self.opts.faults.error_at == Some(self.commands);
        self.commands += 1;
        fails
    }

    /// Charge `seconds` of execution starting at `start`; when it ends.
    pub fn execute_for(&mut self, start: f64, seconds: f64) -> f64 {
        self.busy += seconds;
        self.exec_free = start + seconds;
        self.exec_free
    }

    /// What every reset does (the language adds its own): returns when the
    /// device is back and whether it was moving.
    pub fn reset(&mut self, t: f64, why: &str, kind: Reset) -> (f64, bool) {
        self.fired.push(format!("reset ({why})"));
        let t = match kind {
            Reset::Reboot => {
                self.boot_until = t + BOOT_S;
                self.boot_until
            }
            Reset::Soft => t,
        };
        let moving = self.exec_free > t;
        self.input.clear();
        self.exec_free = t;
        self.out.clear();
        self.line_free = t;
        (t, moving)
    }
}
