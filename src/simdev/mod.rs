//! A simulated plotter on a pseudo-terminal: the device's buffer, its
//! handshake, the byte rate of its baud, execution at the time model's
//! speed (scaled), faults on demand, and a record of what it drew (the
//! record of the simulator's machine, [`crate::sim::Plotter`], that
//! executed each command as the device took it).
//!
//! [`SimDevice::spawn`] opens a pty pair, runs the device on the master
//! side in a thread and gives the slave path to open like a serial port.
//!
//! The wire: bytes the host wrote are read off the pty at once and then
//! arrive at the device one every `10 / baud` seconds; when the device has
//! sent XOFF (or withheld ACK) the wire holds what the host's UART has not
//! sent yet, as a real serial line does. A byte arriving at a full buffer
//! is lost and counted as an overflow.

mod device;
pub mod exec;
mod grbl;
mod hpgl;
mod lines;
mod marlin;
mod wire;

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;

use serialport::{SerialPort, TTYPort};

use crate::device::DeviceProfile;
use crate::sim::SimReport;

/// Faults to inject, counted in bytes the device received or commands it
/// executed.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Faults {
    /// Unplug after this many bytes: the line drops, and the device comes
    /// back (on the same port if its name is free) as after a power cycle.
    pub disconnect_after: Option<u64>,
    /// Stop reading, executing and answering after this many bytes…
    pub stall_after: Option<u64>,
    /// … for this many (real) milliseconds.
    pub stall_ms: u64,
    /// Xon/Xoff: send XOFF/XON pairs at random while streaming.
    pub xoff_storm: bool,
    /// Report an error when executing this command (0-based, counted over
    /// the commands the device executed).
    pub error_at: Option<u64>,
    /// Reboot (lose everything, ignore what arrives while booting, then
    /// print the banner) after this many bytes.
    pub reset_after: Option<u64>,
    /// Write garbage on the line after this many bytes.
    pub garbage_after: Option<u64>,
    /// Flip a bit of these received bytes (1-based counts): line noise.
    pub corrupt: Vec<u64>,
    /// HP-GL: the plotter pauses after this many bytes (see
    /// [`Faults::pause_kind`]): it stops parsing and drawing, still answers
    /// device-control instructions, and reports the pause in `ESC.O`.
    pub pause_after: Option<u64>,
    /// … for this many (real) milliseconds; `None`: for ever.
    pub pause_ms: Option<u64>,
    /// … for this reason.
    pub pause_kind: PauseKind,
    /// Marlin: send a host action command (`//action:pause`, `resume`,
    /// `cancel`: the name given) once this many bytes are received, as the
    /// printer's own buttons do.
    pub host_actions: Vec<(u64, String)>,
    /// Grbl: the answer (`ok`) to the first motion line parsed once this
    /// many bytes are received is lost on the line, as line noise can eat
    /// it; the device goes on as if it had been sent.
    pub lose_answer_after: Option<u64>,
    /// Grbl: the first status report asked for once this many bytes are
    /// received loses its head on the line (`<Idle` and the field bar: what
    /// arrives is `MPos:…|FS:0,0>`), as line noise, or grbl-sim's output
    /// under load, can leave it.
    pub status_head_lost_after: Option<u64>,
}

/// Why a simulated HP plotter pauses (what `ESC.O` reports).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum PauseKind {
    /// The VIEW button pressed: graphics suspended (`ESC.O` bit 4, 16).
    #[default]
    View,
    /// The paper lever and pinch wheels raised (`ESC.O` bit 5, 32).
    PaperLever,
    /// Jammed: nothing parsed or drawn, no status bit says why (the
    /// buffer fills and stays full).
    Jam,
}

/// How a simulated HP plotter answers an output request (an output
/// instruction reached by the parser, or `ESC.B`/`ESC.E`/`ESC.O`/`ESC.L`)
/// that comes while an earlier answer is still being sent.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum OutputOverlap {
    /// As the real plotter: the later request is ignored (its answer is
    /// lost) and `ESC.E` reports 10.
    #[default]
    Refused,
    /// Each answered in turn after the one on the line (a lenient model).
    Queued,
}

/// The rate at which a simulated HP plotter parses its buffer, bytes per
/// simulated second, unless [`SimOptions::parse_rate`] says otherwise.
/// The manuals give no figure; this is about twenty times the byte rate
/// of a 9600-baud line, so that parsing is hidden behind the moves on a
/// real job while the answers of two output instructions in a row still
/// overlap on the line.
pub const DEFAULT_PARSE_RATE: f64 = 20_000.0;

/// How the simulated device runs.
#[derive(Debug, Clone)]
pub struct SimOptions {
    /// Simulated seconds per real second (100 = a hundred times faster).
    pub speed: f64,
    /// Baud (default: the profile's).
    pub baud: Option<u32>,
    /// Faults to inject.
    pub faults: Faults,
    /// Split replies into single-byte writes (tests replies split across
    /// reads).
    pub split_replies: bool,
    /// Grbl: send an unsolicited status report after every reply.
    pub chatty: bool,
    /// Grbl: come up in alarm state.
    pub start_in_alarm: bool,
    /// HP-GL: bytes parsed per simulated second (the parser holds at most
    /// one instruction beyond the one executing).
    pub parse_rate: f64,
    /// HP-GL: how an output request that overlaps an answer is handled.
    pub overlap: OutputOverlap,
    /// Simulated seconds between a reply being ready and its first byte
    /// on the line (an HP plotter's `ESC.M` turnaround delay).
    pub turnaround_s: f64,
    /// Marlin: reboot as the port opens (bytes arriving while it boots are
    /// lost, then the boot banner), as boards whose USB-serial chip resets
    /// them do.
    pub boot_on_open: bool,
    /// Marlin: answer `ok N<line> P<planner free> B<queue free>`
    /// (ADVANCED_OK) instead of `ok`.
    pub advanced_ok: bool,
}

impl Default for SimOptions {
    fn default() -> Self {
        SimOptions {
            speed: 1.0,
            baud: None,
            faults: Faults::default(),
            split_replies: false,
            chatty: false,
            start_in_alarm: false,
            parse_rate: DEFAULT_PARSE_RATE,
            overlap: OutputOverlap::Refused,
            turnaround_s: 0.0,
            boot_on_open: false,
            advanced_ok: false,
        }
    }
}

/// What the simulated device did.
#[derive(Debug, Clone)]
pub struct SimResult {
    /// The bytes it executed (device-control, framing and sync queries
    /// removed), in order.
    pub executed: Vec<u8>,
    /// The simulator's report of what the device executed (message offsets
    /// count the bytes the device parsed).
    pub report: SimReport,
    /// Bytes lost to a full buffer.
    pub overflows: u64,
    /// Bytes received.
    pub received: u64,
    /// Simulated seconds from the first byte to the end of the last move.
    pub elapsed_s: f64,
    /// Simulated seconds the device was executing.
    pub busy_s: f64,
    /// Simulated seconds the wire carried host bytes.
    pub wire_busy_s: f64,
    /// Faults that fired, in words.
    pub faults_fired: Vec<String>,
    /// HP-GL output instructions executed (answered or refused), in order:
    /// the mnemonic, and how many bytes of [`SimResult::executed`] came
    /// before it.
    pub outputs: Vec<(String, usize)>,
}

/// A running simulated device.
#[derive(Debug)]
pub struct SimHandle {
    path: String,
    /// The port now (another after an unplug, if the old name was taken),
    /// and how many times the device was plugged back in.
    port: Arc<Mutex<(String, u64)>>,
    stop: Arc<AtomicBool>,
    started: std::time::Instant,
    last_input_ms: Arc<AtomicU64>,
    thread: Option<JoinHandle<SimResult>>,
}

static PAIR_LOCK: Mutex<()> = Mutex::new(());

/// A new pseudo-terminal pair (master, slave). Every pair this process
/// opens should come from here: `TTYPort::pair` names the slave with
/// `ptsname`, which is not thread-safe, so two threads opening pairs at
/// once can each be given the other's name (and talk on the other's line).
pub fn pty_pair() -> std::io::Result<(TTYPort, TTYPort)> {
    pair()
}

/// A new pty pair, one at a time.
fn pair() -> std::io::Result<(TTYPort, TTYPort)> {
    // TTYPort::pair is not thread-safe (ptsname).
    let _g = PAIR_LOCK.lock().unwrap_or_else(|e| e.into_inner());
    TTYPort::pair().map_err(std::io::Error::other)
}

/// The simulated device.
#[derive(Debug)]
pub struct SimDevice;

impl SimDevice {
    /// Open a pty pair and run `profile` on it.
    pub fn spawn(profile: &DeviceProfile, opts: SimOptions) -> std::io::Result<SimHandle> {
        let (master, slave) = pair()?;
        let path = slave
            .name()
            .ok_or_else(|| std::io::Error::other("the pty has no name"))?;
        let port = Arc::new(Mutex::new((path.clone(), 0)));
        let port2 = port.clone();
        let stop = Arc::new(AtomicBool::new(false));
        let stop2 = stop.clone();
        let profile = profile.clone();
        let started = std::time::Instant::now();
        let last_input_ms = Arc::new(AtomicU64::new(0));
        let last2 = last_input_ms.clone();
        let thread = std::thread::Builder::new()
            .name("simdev".into())
            .spawn(move || {
                device::run(
                    (master, slave),
                    port2,
                    profile,
                    opts,
                    stop2,
                    (started, last2),
                )
            })?;
        Ok(SimHandle {
            path,
            port,
            stop,
            started,
            last_input_ms,
            thread: Some(thread),
        })
    }
}

impl SimHandle {
    /// The port to open.
    pub fn path(&self) -> &str {
        &self.path
    }

    /// The port to open now: [`SimHandle::path`], or the one the device
    /// came back on after an unplug if that name was no longer free.
    pub fn port_now(&self) -> String {
        self.port
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .0
            .clone()
    }

    /// How many times the device came back after an unplug.
    pub fn replugs(&self) -> u64 {
        self.port.lock().unwrap_or_else(|e| e.into_inner()).1
    }

    /// Whether input came once and the device has been idle (nothing
    /// received, on the wire or executing) for `d` since.
    pub fn is_quiet_for(&self, d: std::time::Duration) -> bool {
        let last = self.last_input_ms.load(Ordering::SeqCst);
        last > 0 && self.started.elapsed().as_millis() as u64 > last + d.as_millis() as u64
    }

    /// Finish executing what the device holds, stop, and return what it
    /// drew (`None` if the device thread panicked).
    pub fn finish(mut self) -> Option<SimResult> {
        self.stop.store(true, Ordering::SeqCst);
        self.thread.take().and_then(|t| t.join().ok())
    }
}

impl Drop for SimHandle {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::SeqCst);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}
