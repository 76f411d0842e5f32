//! What the interrupt signals do, per kind of command (the library installs
//! no handler; it takes a cancel token, or gives files up when told).
//!
//! * Commands that write files: SIGINT, SIGTERM or SIGHUP remove the
//!   temporary files being written (a batch being renamed into place is
//!   finished first) and exit with 128 + the signal's number, nothing
//!   written half-way.
//! * Serial links (`plot`, `send`): SIGINT asks for a clean stop at the next
//!   stroke (twice: at once); SIGTERM and SIGHUP stop at once, as a second
//!   Ctrl-C does (pen up, journal, exit).
//! * `sim-device`: any of them stops the device, which writes its record.
//! * `watch`: any of them stops the server (exit 0).

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicI32, Ordering};

use anyhow::{Context, Result};
use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
use signal_hook::iterator::Signals;

use ovoid::link::CancelToken;

/// The last signal that came (0: none).
static LAST: AtomicI32 = AtomicI32::new(0);

/// The exit status for a run stopped by the last signal: 128 + its number,
/// 130 (SIGINT) when none came.
pub fn exit_status() -> u8 {
    match LAST.load(Ordering::SeqCst) {
        0 => 130,
        n => 128u8.saturating_add(n.clamp(0, 127) as u8),
    }
}

/// Whether an interrupt signal has come.
pub fn received() -> bool {
    LAST.load(Ordering::SeqCst) != 0
}

/// For the main thread of a command that writes files, failing after an
/// interrupt came: the failure is the interrupt's doing (a write refused
/// because the files were given up), and the signal's thread is exiting
/// with the signal's status. Wait for it, rather than race it with an
/// error of its own and status 1; returns only if it has not exited after
/// a while.
pub fn await_interrupt_exit() {
    std::thread::sleep(std::time::Duration::from_secs(5));
}

/// Run `on` on a thread of its own for each of SIGINT, SIGTERM, SIGHUP.
fn handle(mut on: impl FnMut(i32) + Send + 'static) -> Result<()> {
    let mut signals =
        Signals::new([SIGINT, SIGTERM, SIGHUP]).context("cannot install the signal handlers")?;
    std::thread::Builder::new()
        .name("signals".into())
        .spawn(move || {
            for sig in signals.forever() {
                LAST.store(sig, Ordering::SeqCst);
                on(sig);
            }
        })
        .context("cannot start the signal thread")?;
    Ok(())
}

/// For a command that writes files: an interrupt abandons them and exits.
pub fn abandon_files_on_interrupt() -> Result<()> {
    handle(|sig| {
        let removed = ovoid::output::files::abandon();
        let what = if removed > 0 {
            "; the files being written were removed"
        } else {
            ""
        };
        eprintln!("interrupted: nothing was written half-way{what}");
        std::process::exit(i32::from(128u8.saturating_add(sig.clamp(0, 127) as u8)));
    })
}

/// For a serial link: SIGINT is one more request, SIGTERM and SIGHUP an
/// immediate stop.
pub fn cancel_on_interrupt(cancel: &CancelToken) -> Result<()> {
    let c = cancel.clone();
    handle(move |sig| match sig {
        SIGINT => c.request(),
        _ => c.stop_now(),
    })
}

/// For the simulated device and `watch`: any of them sets `stop`.
pub fn stop_on_interrupt(stop: &Arc<AtomicBool>) -> Result<()> {
    let s = stop.clone();
    handle(move |_| s.store(true, Ordering::SeqCst))
}
