//! Progress over many frames, for a command that may run for minutes
//! (`check` or `render` of a long `repeat`).
//!
//! Nothing is shown for a run that ends within two seconds. After that, on
//! a terminal, a bar with the frames done, the rate and the time left; to a
//! pipe or a file, one line saying how many frames there are and how to
//! choose fewer, then a line a minute.

use std::io::IsTerminal;
use std::time::{Duration, Instant};

/// How long a run goes before progress is shown.
const QUIET_FOR: Duration = Duration::from_secs(2);
/// How often a line is written when standard error is not a terminal.
const LINE_EVERY: Duration = Duration::from_secs(60);

/// The progress of one pass over the frames.
#[derive(Debug)]
pub struct Progress {
    what: &'static str,
    total: u64,
    done: u64,
    start: Instant,
    shown: Shown,
}

#[derive(Debug)]
enum Shown {
    Nothing,
    Bar(indicatif::ProgressBar),
    Lines { last: Instant },
    Never,
}

impl Progress {
    /// A pass of `total` frames, called `what` ("checking", "drawing");
    /// `quiet` (`-q`) shows nothing.
    pub fn new(what: &'static str, total: u64, quiet: bool) -> Self {
        Progress {
            what,
            total,
            done: 0,
            start: Instant::now(),
            shown: if quiet { Shown::Never } else { Shown::Nothing },
        }
    }

    /// One more frame done.
    pub fn tick(&mut self) {
        self.done += 1;
        // The clock is read only every 256 frames: a frame can take
        // microseconds.
        if !self.done.is_multiple_of(256) {
            return;
        }
        match &mut self.shown {
            Shown::Never => {}
            Shown::Nothing => {
                if self.start.elapsed() < QUIET_FOR {
                    return;
                }
                self.shown = if std::io::stderr().is_terminal() {
                    let bar = indicatif::ProgressBar::new(self.total);
                    bar.set_style(
                        indicatif::ProgressStyle::with_template(
                            "{msg} {bar:30} {human_pos}/{human_len} frames  {per_sec}  {eta} left",
                        )
                        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
                    );
                    bar.set_message(self.what);
                    bar.set_position(self.done);
                    Shown::Bar(bar)
                } else {
                    eprintln!(
                        "{} {} frames: this takes a while (--frames A-B chooses fewer)",
                        self.what, self.total
                    );
                    Shown::Lines {
                        last: Instant::now(),
                    }
                };
            }
            Shown::Bar(bar) => bar.set_position(self.done),
            Shown::Lines { last } => {
                if last.elapsed() >= LINE_EVERY {
                    *last = Instant::now();
                    eprintln!("{} frame {} of {}", self.what, self.done, self.total);
                }
            }
        }
    }
}

impl Drop for Progress {
    fn drop(&mut self) {
        if let Shown::Bar(bar) = &self.shown {
            bar.finish_and_clear();
        }
    }
}
