//! Opening the port and moving bytes: partial writes, reads into a buffer,
//! replies split into lines however the reads cut them.
//!
//! Opening a serial port on Linux raises DTR (the driver does it; see the
//! serialport crate's `dtr_on_open` notes), and an Arduino-based controller
//! resets when DTR rises after having been low. The link keeps DTR as it
//! was ([`OpenOptions::reset`] off) and recognises a reset by the
//! firmware's banner; with `reset` on it pulses DTR and waits for the
//! banner on purpose.

use std::io::{ErrorKind, Read, Write};
use std::time::{Duration, Instant};

use serialport::SerialPort;

use super::error::{LinkError, io_error};
use crate::device::{FlowControl, Parity, Serial};

/// How to open a port.
#[derive(Debug, Clone)]
pub struct OpenOptions {
    /// Baud rate (the profile's unless overridden).
    pub baud: u32,
    /// Port-level flow control.
    pub flow: FlowControl,
    /// Pulse DTR to reset the device on purpose.
    pub reset: bool,
}

impl OpenOptions {
    /// The profile's serial settings, with `baud` overriding its rate.
    pub fn from_serial(serial: &Serial, baud: Option<u32>) -> Self {
        OpenOptions {
            baud: baud.unwrap_or(serial.baud),
            flow: serial.flow_control,
            reset: false,
        }
    }
}

/// Open `path` with the profile's framing and `opts`.
pub fn open(
    path: &str,
    serial: &Serial,
    opts: &OpenOptions,
) -> Result<Box<dyn SerialPort>, LinkError> {
    let bad = |e: serialport::Error| LinkError::Open {
        port: path.to_string(),
        message: e.to_string(),
    };
    let builder = serialport::new(path, opts.baud)
        .data_bits(if serial.data_bits == 7 {
            serialport::DataBits::Seven
        } else {
            serialport::DataBits::Eight
        })
        .parity(match serial.parity {
            Parity::None => serialport::Parity::None,
            Parity::Even => serialport::Parity::Even,
            Parity::Odd => serialport::Parity::Odd,
        })
        .stop_bits(if serial.stop_bits == 2 {
            serialport::StopBits::Two
        } else {
            serialport::StopBits::One
        })
        .flow_control(port_flow(opts.flow))
        .timeout(Duration::from_millis(5))
        .preserve_dtr_on_open();
    let mut port = builder.open().map_err(bad)?;
    if opts.reset {
        // Not every port has modem lines (a pty has none): best effort.
        let _ = port.write_data_terminal_ready(false);
        std::thread::sleep(Duration::from_millis(100));
        let _ = port.write_data_terminal_ready(true);
    }
    Ok(port)
}

/// The serialport crate's flow control for the profile's.
pub fn port_flow(f: FlowControl) -> serialport::FlowControl {
    match f {
        FlowControl::None => serialport::FlowControl::None,
        FlowControl::Software => serialport::FlowControl::Software,
        FlowControl::Hardware => serialport::FlowControl::Hardware,
    }
}

/// A port with a receive buffer and byte counters.
pub struct Io {
    port: Box<dyn SerialPort>,
    rx: Vec<u8>,
    /// Bytes written so far.
    pub sent: u64,
    /// Bytes read so far.
    pub received: u64,
    /// When the device last said anything.
    pub last_heard: Instant,
    /// How long the device may stay silent while a reply is due.
    pub timeout: Duration,
}

impl std::fmt::Debug for Io {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Io")
            .field("sent", &self.sent)
            .field("received", &self.received)
            .finish_non_exhaustive()
    }
}

impl Io {
    /// Wrap an open port.
    pub fn new(port: Box<dyn SerialPort>, timeout: Duration) -> Self {
        Io {
            port,
            rx: Vec::new(),
            sent: 0,
            received: 0,
            last_heard: Instant::now(),
            timeout,
        }
    }

    /// Write all of `bytes`. A write that times out (XOFF held, CTS low)
    /// is retried while the device keeps talking or until the timeout;
    /// incoming bytes are buffered meanwhile.
    pub fn write_all(&mut self, bytes: &[u8]) -> Result<(), LinkError> {
        let mut rest = bytes;
        let mut blocked_since: Option<Instant> = None;
        while !rest.is_empty() {
            match self.port.write(rest) {
                Ok(0) => return Err(LinkError::Disconnected("the port accepts no bytes".into())),
                Ok(n) => {
                    rest = &rest[n..];
                    self.sent += n as u64;
                    blocked_since = None;
                }
                Err(e) if e.kind() == ErrorKind::TimedOut || e.kind() == ErrorKind::WouldBlock => {
                    let since = *blocked_since.get_or_insert_with(Instant::now);
                    self.fill()?;
                    if since.elapsed() > self.timeout && self.last_heard.elapsed() > self.timeout {
                        return Err(LinkError::Timeout {
                            seconds: self.timeout.as_secs_f64(),
                            waiting: "the device to accept more bytes (flow control held)".into(),
                        });
                    }
                }
                Err(e) if e.kind() == ErrorKind::Interrupted => {}
                Err(e) => return Err(io_error(e)),
            }
        }
        Ok(())
    }

    /// Read whatever has arrived (waiting up to the port's short timeout
    /// for something to come) into the buffer; returns how many bytes came.
    pub fn fill(&mut self) -> Result<usize, LinkError> {
        self.fill_with(true)
    }

    /// Read what has already arrived, without waiting.
    pub fn fill_ready(&mut self) -> Result<usize, LinkError> {
        self.fill_with(false)
    }

    fn fill_with(&mut self, wait: bool) -> Result<usize, LinkError> {
        if !wait {
            match self.port.bytes_to_read() {
                Ok(0) => return Ok(0),
                Ok(_) => {}
                Err(e) => return Err(LinkError::Disconnected(e.to_string())),
            }
        }
        let mut buf = [0u8; 512];
        match self.port.read(&mut buf) {
            Ok(0) => Err(LinkError::Disconnected("end of file on the port".into())),
            Ok(n) => {
                self.rx.extend_from_slice(&buf[..n]);
                self.received += n as u64;
                self.last_heard = Instant::now();
                Ok(n)
            }
            Err(e) if e.kind() == ErrorKind::TimedOut || e.kind() == ErrorKind::WouldBlock => Ok(0),
            Err(e) if e.kind() == ErrorKind::Interrupted => Ok(0),
            Err(e) => Err(io_error(e)),
        }
    }

    /// Take one byte equal to `b` out of the buffer if present (ACK).
    pub fn take_byte(&mut self, b: u8) -> bool {
        match self.rx.iter().position(|&c| c == b) {
            Some(i) => {
                self.rx.remove(i);
                true
            }
            None => false,
        }
    }

    /// The next complete reply line (terminated by CR or LF; empty lines
    /// skipped), without reading the port.
    pub fn next_line(&mut self) -> Option<String> {
        loop {
            let end = self.rx.iter().position(|&b| b == b'\r' || b == b'\n')?;
            let line: Vec<u8> = self.rx.drain(..=end).collect();
            let text = String::from_utf8_lossy(&line[..end]).trim().to_string();
            if !text.is_empty() {
                return Some(text);
            }
        }
    }

    /// Fail when a reply is due and the device has been silent too long.
    pub fn check_silence(&self, waiting: &str) -> Result<(), LinkError> {
        if self.last_heard.elapsed() > self.timeout {
            return Err(LinkError::Timeout {
                seconds: self.last_heard.elapsed().as_secs_f64(),
                waiting: waiting.to_string(),
            });
        }
        Ok(())
    }

    /// How long since the device was last heard (or a reply last became
    /// due).
    pub fn quiet_for(&self) -> Duration {
        self.last_heard.elapsed()
    }

    /// Restart the silence clock (a reply became due now).
    pub fn expect_reply(&mut self) {
        self.last_heard = Instant::now();
    }

    /// The port's baud rate, when it has one.
    pub fn baud(&self) -> Option<u32> {
        self.port.baud_rate().ok().filter(|&b| b > 0)
    }

    /// Wait until everything written has left the host.
    pub fn drain(&mut self) -> Result<(), LinkError> {
        self.port.flush().map_err(io_error)
    }
}
