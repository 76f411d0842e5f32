//! Grbl 1.1's reading of a line for the simulated machine: its line buffer
//! ([`crate::protocol::gcode::compact`], at most 79 characters kept), `$`
//! system commands, and the alarm lock a soft limit raises (every G-code
//! line is `error:9` until `$X` or `$H`).

use glam::DVec3;

use super::DeviceCode;
use super::DeviceMessage;
use super::gcode::{Gcode, LineResult, grbl};
use crate::protocol::gcode::{self, Word};
use crate::protocol::grbl::{self, error};

/// The state only Grbl keeps.
#[derive(Debug, Default)]
pub(super) struct GrblReader {
    alarm: bool,
}

impl GrblReader {
    /// Read and execute one line.
    pub(super) fn line(&mut self, g: &mut Gcode, raw: &[u8], words: &mut Vec<Word>) -> LineResult {
        // Keep what Grbl's line buffer keeps.
        let mut line = Vec::with_capacity(raw.len());
        gcode::compact(raw, &mut line);
        if line.len() > grbl::LINE_MAX {
            return Err(grbl(
                error::OVERFLOW,
                "line overflow: more than 79 characters",
            ));
        }
        if line.is_empty() {
            return Ok(());
        }
        if line[0] == b'$' {
            return self.system(g, &line);
        }
        if self.alarm {
            return Err(grbl(
                error::ALARM_LOCK,
                "G-code locked out during alarm; send $X to unlock",
            ));
        }
        gcode::parse_words(&line, words)
            .map_err(|e| (DeviceCode::Grbl(e.grbl_code()), e.to_string()))?;
        let r = g.execute(words);
        if let Err((DeviceCode::GrblAlarm(_), _)) = &r {
            // A soft limit locks the machine until $X or $H.
            self.alarm = true;
        }
        r
    }

    fn system(&mut self, g: &mut Gcode, line: &[u8]) -> LineResult {
        match line {
            b"$X" => {
                self.alarm = false;
                g.messages.push(DeviceMessage {
                    offset: 0,
                    line: 0,
                    code: DeviceCode::Note,
                    text: grbl::UNLOCKED.into(),
                });
                Ok(())
            }
            b"$H" => {
                self.alarm = false;
                g.rec.stop();
                g.rec.pos = DVec3::ZERO;
                Ok(())
            }
            b"$" | b"$$" | b"$#" | b"$G" | b"$I" | b"$N" | b"$C" | b"$SLP" => Ok(()),
            _ if line.starts_with(b"$J=")
                || line.starts_with(b"$N")
                || line.starts_with(b"$RST=") =>
            {
                Ok(())
            }
            _ if line.len() > 1 && line[1].is_ascii_digit() && line.contains(&b'=') => Ok(()),
            _ => Err(grbl(error::INVALID_STATEMENT, "invalid $ statement")),
        }
    }
}
