//! Marlin's reading of a line for the simulated machine: comments and
//! MAX_CMD_SIZE, `N… *cs` line numbers and checksums checked
//! ([`crate::protocol::marlin`]), unknown commands echoed and skipped.

use super::DeviceCode;
use super::DeviceMessage;
use super::gcode::{Gcode, LineResult};
use crate::protocol::gcode::{self, Word};
use crate::protocol::marlin;

/// The state only Marlin keeps.
#[derive(Debug, Default)]
pub(super) struct MarlinReader {
    last_n: Option<i64>,
}

impl MarlinReader {
    /// Read and execute one line.
    pub(super) fn line(&mut self, g: &mut Gcode, raw: &[u8], words: &mut Vec<Word>) -> LineResult {
        let marlin = |t: String| (DeviceCode::Marlin, t);
        let mut line: &[u8] = raw;
        if let Some(p) = line.iter().position(|&c| c == b';') {
            line = &line[..p];
        }
        let mut note = None;
        if line.len() > marlin::MAX_CMD {
            note = Some("line longer than MAX_CMD_SIZE (96): truncated".to_string());
            line = &line[..marlin::MAX_CMD];
        }
        let trimmed: Vec<u8> = line
            .iter()
            .copied()
            .skip_while(|c| c.is_ascii_whitespace())
            .collect();
        let mut body: &[u8] = &trimmed;
        if let Some(framed) = marlin::unframe(body) {
            let f = framed.map_err(|why| marlin(why.into()))?;
            let last = self.last_n.unwrap_or(0);
            if !f.checksum_ok {
                return Err(marlin(format!(
                    "{}, Last Line: {last}",
                    marlin::CHECKSUM_MISMATCH
                )));
            }
            let is_m110 = gcode::words(f.command).iter().any(|w| w.is(b'M', 110.0));
            if !is_m110 && self.last_n.is_some_and(|l| f.number != l + 1) {
                return Err(marlin(format!(
                    "{}, Last Line: {last}",
                    marlin::LINE_NUMBER_MISMATCH
                )));
            }
            self.last_n = Some(f.number);
            body = f.command;
        }
        let upper: Vec<u8> = body
            .iter()
            .filter(|c| !c.is_ascii_whitespace())
            .map(|c| c.to_ascii_uppercase())
            .collect();
        if let Some(t) = note {
            g.messages.push(DeviceMessage {
                offset: 0,
                line: 0,
                code: DeviceCode::Note,
                text: t,
            });
        }
        if upper.is_empty() {
            return Ok(());
        }
        let unknown = || {
            (
                DeviceCode::MarlinUnknown,
                format!(
                    "Unknown command: \"{}\"",
                    String::from_utf8_lossy(body).trim()
                ),
            )
        };
        if gcode::parse_words(&upper, words).is_err() {
            return Err(unknown());
        }
        g.execute(words)
    }
}
