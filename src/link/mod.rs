//! Plotting over a serial link: flow control per device, sync points and a
//! resume journal, faults survived with nothing lost.
//!
//! * [`transport`] — opening the port (DTR left alone), buffered replies.
//! * `hpgl`, `grbl`, `marlin` — the protocol drivers (crate-internal), chosen
//!   by the profile.
//! * [`stream`] — the sender loop, progress, cancel token.
//! * [`journal`] — job identity and progress, written atomically;
//!   [`journal_writer`] — the thread that writes it off the streaming path.
//! * [`resume`] — re-planning from a checkpoint.
//! * [`session`] — one job on one port: journal, resume plan, handshake,
//!   port and stream together, as `ovoid plot` and `ovoid send` run it.
//!
//! "Accepted" is not "drawn": the link places a sync point before every
//! stroke (HP-GL `OE;`, Grbl `G4 P0`, Marlin `M400`) and only what the
//! device has confirmed past one counts as drawn. The pen goes down beyond
//! the confirmed strokes only as far as the [`Lookahead`] allows (by
//! default, one stroke and what fits in the device's buffer), so a fault
//! redraws no more than the device held.

pub(crate) mod driver;
pub mod error;
pub mod file;
pub(crate) mod grbl;
pub(crate) mod hpgl;
pub mod journal;
pub mod journal_writer;
pub(crate) mod marlin;
pub mod resume;
pub mod session;
pub mod stream;
pub mod transport;

pub use error::LinkError;
pub use hpgl::HpglHandshake;
pub use journal::Journal;
pub use resume::{Plan, plan_resume};
pub use session::{Connected, Session, SessionOptions, profile_handshake};
pub use stream::{
    CancelToken, JobRun, Lookahead, Operator, Progress, ProgressInfo, Silent, Stopped,
    StreamOptions, StreamReport, pen_prompt, stream_job,
};
pub use transport::{Io, OpenOptions, open};
