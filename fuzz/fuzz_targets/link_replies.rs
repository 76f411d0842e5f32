//! Fuzz the serial link's reading of a device's replies: whatever bytes an
//! HP-GL plotter, a Grbl or a Marlin sends back, in whatever pieces, the
//! link ends with the job done or a clear error, never a panic, and never
//! claims more drawn than the job holds.
//!
//! The first byte picks the device (and the HP-GL handshake); the rest is
//! what the device says, handed to the link a piece a read: each piece is
//! one of the replies real devices give ([`REPLIES`], so that runs get deep
//! into the exchanges) or, for a byte with its top bit set, up to 32 raw
//! bytes. Then the device falls silent, and the link's short timeout ends
//! the run.

#![no_main]

use std::io::{self, Read, Write};
use std::time::Duration;

use libfuzzer_sys::fuzz_target;
use serialport::{ClearBuffer, DataBits, FlowControl, Parity, SerialPort, StopBits};

use ovoid::device::DeviceRegistry;
use ovoid::link::file::file_job;
use ovoid::link::stream::{CancelToken, JobRun, Operator, Silent, StreamOptions, stream_job};
use ovoid::link::{HpglHandshake, Io, Journal, plan_resume};

/// A port whose device says `replies`, a piece a read, and takes any bytes.
struct Replies {
    pieces: Vec<Vec<u8>>,
    next: usize,
}

impl Replies {
    fn new(data: &[u8]) -> Self {
        let mut pieces = Vec::new();
        let mut rest = data;
        while let Some((&k, tail)) = rest.split_first() {
            if k & 0x80 == 0 {
                pieces.push(REPLIES[usize::from(k) % REPLIES.len()].to_vec());
                rest = tail;
            } else {
                let n = (usize::from(k & 0x1f) + 1).min(tail.len());
                pieces.push(tail[..n].to_vec());
                rest = &tail[n..];
            }
        }
        Replies { pieces, next: 0 }
    }
}

impl Read for Replies {
    fn read(&mut self, buf: &mut [u8]) -> io::Result<usize> {
        match self.pieces.get(self.next) {
            Some(p) if !p.is_empty() => {
                self.next += 1;
                let n = p.len().min(buf.len());
                buf[..n].copy_from_slice(&p[..n]);
                Ok(n)
            }
            _ => {
                // Silent: as a real port, a short wait for nothing.
                std::thread::sleep(Duration::from_micros(200));
                Err(io::ErrorKind::TimedOut.into())
            }
        }
    }
}

impl Write for Replies {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        Ok(buf.len())
    }
    fn flush(&mut self) -> io::Result<()> {
        Ok(())
    }
}

impl SerialPort for Replies {
    fn name(&self) -> Option<String> {
        Some("fuzz".into())
    }
    fn baud_rate(&self) -> serialport::Result<u32> {
        Ok(115_200)
    }
    fn data_bits(&self) -> serialport::Result<DataBits> {
        Ok(DataBits::Eight)
    }
    fn flow_control(&self) -> serialport::Result<FlowControl> {
        Ok(FlowControl::None)
    }
    fn parity(&self) -> serialport::Result<Parity> {
        Ok(Parity::None)
    }
    fn stop_bits(&self) -> serialport::Result<StopBits> {
        Ok(StopBits::One)
    }
    fn timeout(&self) -> Duration {
        Duration::from_millis(1)
    }
    fn set_baud_rate(&mut self, _: u32) -> serialport::Result<()> {
        Ok(())
    }
    fn set_data_bits(&mut self, _: DataBits) -> serialport::Result<()> {
        Ok(())
    }
    fn set_flow_control(&mut self, _: FlowControl) -> serialport::Result<()> {
        Ok(())
    }
    fn set_parity(&mut self, _: Parity) -> serialport::Result<()> {
        Ok(())
    }
    fn set_stop_bits(&mut self, _: StopBits) -> serialport::Result<()> {
        Ok(())
    }
    fn set_timeout(&mut self, _: Duration) -> serialport::Result<()> {
        Ok(())
    }
    fn write_request_to_send(&mut self, _: bool) -> serialport::Result<()> {
        Ok(())
    }
    fn write_data_terminal_ready(&mut self, _: bool) -> serialport::Result<()> {
        Ok(())
    }
    fn read_clear_to_send(&mut self) -> serialport::Result<bool> {
        Ok(true)
    }
    fn read_data_set_ready(&mut self) -> serialport::Result<bool> {
        Ok(true)
    }
    fn read_ring_indicator(&mut self) -> serialport::Result<bool> {
        Ok(false)
    }
    fn read_carrier_detect(&mut self) -> serialport::Result<bool> {
        Ok(true)
    }
    fn bytes_to_read(&self) -> serialport::Result<u32> {
        let left = self.pieces.get(self.next).map_or(0, Vec::len);
        Ok(u32::try_from(left).unwrap_or(u32::MAX))
    }
    fn bytes_to_write(&self) -> serialport::Result<u32> {
        Ok(0)
    }
    fn clear(&self, _: ClearBuffer) -> serialport::Result<()> {
        Ok(())
    }
    fn try_clone(&self) -> serialport::Result<Box<dyn SerialPort>> {
        Err(serialport::Error::new(
            serialport::ErrorKind::Unknown,
            "not cloned",
        ))
    }
    fn set_break(&self) -> serialport::Result<()> {
        Ok(())
    }
    fn clear_break(&self) -> serialport::Result<()> {
        Ok(())
    }
}

/// Replies of Grbl 1.1h, Marlin 2 and HP-GL plotters (answers to `ESC.B`,
/// `ESC.E`, `ESC.O`, `OE`, `OA`; Xon, Xoff, ACK).
const REPLIES: &[&[u8]] = &[
    b"ok\r\n",
    b"<Idle|MPos:0.000,0.000,0.000|FS:0,0>\r\n",
    b"<Run|MPos:1.000,2.000,0.000|FS:500,0|Bf:14,120>\r\n",
    b"<Hold:0|MPos:1.000,2.000,0.000|FS:0,0>\r\n",
    b"<Alarm|MPos:0.000,0.000,0.000|FS:0,0>\r\n",
    b"<Door:1|MPos:0.000,0.000,0.000|FS:0,0>\r\n",
    b"error:20\r\n",
    b"ALARM:1\r\n",
    b"\r\nGrbl 1.1h ['$' for help]\r\n",
    b"[MSG:Caution: Unlocked]\r\n",
    b"[MSG:Pgm End]\r\n",
    b"start\r\n",
    b"echo:Marlin 2.1.2.1\r\n",
    b"ok N3 P15 B3\r\n",
    b"ok T:25.00 /0.00 B:24.00 /0.00\r\n",
    b"Resend: 2\r\n",
    b"Error:checksum mismatch, Last Line: 1\r\n",
    b"Error:Line Number is not Last Line Number+1, Last Line: 1\r\n",
    b"echo:busy: processing\r\n",
    b"//action:pause\r\n",
    b"//action:resume\r\n",
    b"//action:cancel\r\n",
    b"X:0.00 Y:0.00 Z:0.00 E:0.00 Count X:0 Y:0 Z:0\r\n",
    b"1024\r",
    b"512\r",
    b"0\r",
    b"8\r",
    b"24\r",
    b"10\r",
    b"400,400,0\r",
    b"\x06",
    b"\x11",
    b"\x13",
];

/// Two short strokes in each language.
const HPGL: &[u8] = b"IN;SP1;PU0,0;PD400,0,400,400;PU800,0;PD800,400;PU;SP0;";
const GCODE: &[u8] = b"G21\nG90\nM3 S0\nG0 X0 Y0\nM3 S1000\nG1 X10 Y0 F3000\nG1 X10 Y10\nM3 S0\nG0 X20 Y0\nM3 S1000\nG1 X20 Y10\nM3 S0\nG0 X0 Y0\n";

fuzz_target!(|data: &[u8]| {
    let Some((&pick, replies)) = data.split_first() else {
        return;
    };
    let registry = DeviceRegistry::builtin().expect("built-in profiles");
    let (name, handshake) = match pick % 6 {
        0 => ("hp7475a", HpglHandshake::Query),
        1 => ("hp7475a", HpglHandshake::XonXoff),
        2 => ("hp7475a", HpglHandshake::EnqAck),
        3 => ("roland-dxy1300", HpglHandshake::Hardwire),
        4 => ("grbl-servo", HpglHandshake::Query),
        _ => ("marlin-servo", HpglHandshake::Query),
    };
    let profile = registry.get(name).expect("a built-in profile");
    let job = file_job(
        if pick % 6 < 4 { HPGL } else { GCODE },
        profile.protocol(),
    );
    let plan = plan_resume(&job, 0);
    let opts = StreamOptions {
        timeout: Duration::from_millis(20),
        unlock: pick & 0x80 != 0,
        hpgl_handshake: handshake,
        ..StreamOptions::default()
    };
    let mut io = Io::new(Box::new(Replies::new(replies)), opts.timeout);
    let cancel = CancelToken::default();
    let run = JobRun {
        job: &job,
        profile,
        plan: &plan,
        journal: Journal::new(&job, name),
    };
    match stream_job(
        &mut io,
        run,
        &opts,
        Operator {
            progress: &mut Silent,
            cancel: &cancel,
        },
    ) {
        Ok(report) => assert!(report.strokes <= job.strokes),
        Err(stopped) => {
            assert!(!stopped.error.to_string().is_empty());
            let j = &stopped.journal;
            assert!(j.strokes_done <= job.strokes && j.next_command <= job.commands.len());
        }
    }
});
