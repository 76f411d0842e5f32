//! Marlin: the checksum and the `N<n> <command>*<checksum>` framing, how a
//! received line's frame is read and checked, the sync line and the texts
//! of Marlin's refusals (`queue.cpp`).

use super::gcode;

/// The sync point, for the link and in jobs alike: Marlin answers `M400`
/// only once its planner is empty.
pub const SYNC: &[u8] = b"M400\n";

/// Refusal: a line number without a checksum.
pub const NO_CHECKSUM: &str = "No Checksum with line number";
/// Refusal: a checksum without a line number.
pub const NO_LINE_NUMBER: &str = "No Line Number with checksum";
/// Refusal: the checksum does not match.
pub const CHECKSUM_MISMATCH: &str = "checksum mismatch";
/// Refusal: the line number is not the one expected.
pub const LINE_NUMBER_MISMATCH: &str = "Line Number is not Last Line Number+1";

/// How `M115`'s answer (the firmware's name and capabilities) begins.
pub const FIRMWARE_NAME: &str = "FIRMWARE_NAME:";

/// How a host action command begins (HOST_ACTION_COMMANDS,
/// `host_actions.cpp`): `//action:pause`, `//action:resume`,
/// `//action:cancel`, …
pub const ACTION: &str = "//action:";

/// The host action a line asks for (`pause`, `resume`, `cancel`, …), if it
/// is one.
pub fn host_action(line: &str) -> Option<&str> {
    line.strip_prefix(ACTION).map(str::trim)
}

/// The line number an `ok` acknowledges, when Marlin says it (ADVANCED_OK:
/// `ok N<line> P<planner free> B<queue free>`); `None` for a plain `ok`.
pub fn ok_line_number(line: &str) -> Option<u64> {
    let rest = line.strip_prefix("ok")?;
    rest.split_whitespace()
        .find_map(|w| w.strip_prefix('N'))
        .and_then(|n| n.parse().ok())
}

/// Whether an `Error:` text means Marlin has stopped for good (it needs a
/// reset): `kill()` and the thermal and stop faults that call it.
pub fn is_fatal_error(text: &str) -> bool {
    [
        "kill()",
        "halted",
        "stopped",
        "MINTEMP",
        "MAXTEMP",
        "Thermal Runaway",
        "Heating failed",
    ]
    .iter()
    .any(|k| text.contains(k))
}

/// Longest command Marlin keeps (MAX_CMD_SIZE less its terminator).
pub const MAX_CMD: usize = 95;

/// The Marlin checksum: XOR of every byte before `*`.
pub fn checksum(bytes: &[u8]) -> u8 {
    bytes.iter().fold(0, |a, &b| a ^ b)
}

/// `N<n> <cmd>*<cs>\n`.
pub fn frame(n: u64, cmd: &[u8]) -> Vec<u8> {
    let cmd = cmd.strip_suffix(b"\n").unwrap_or(cmd);
    let mut v = format!("N{n} ").into_bytes();
    v.extend_from_slice(cmd);
    let cs = checksum(&v);
    v.extend_from_slice(format!("*{cs}\n").as_bytes());
    v
}

/// Whether an `Error:` text is one of the transmission refusals (the line
/// is asked for again) rather than a fault.
pub fn is_transmission_error(text: &str) -> bool {
    ["checksum", "Line Number", "No Checksum", "No Line Number"]
        .iter()
        .any(|k| text.contains(k))
}

/// The refusal of a bad line as Marlin sends it: the error, the resend
/// request for the line after `last`, and the `ok` that acknowledges
/// nothing.
pub fn refusal(why: &str, last: i64) -> String {
    format!("Error:{why}, Last Line: {last}\nResend: {}\nok\n", last + 1)
}

/// A numbered line, read.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Numbered<'a> {
    /// Its line number (-1 when it does not parse).
    pub number: i64,
    /// The command between the number and the `*`, leading spaces removed.
    pub command: &'a [u8],
    /// Whether the checksum after `*` matches the bytes before it.
    pub checksum_ok: bool,
}

/// Read the frame of `line` (leading whitespace ignored): `None` when it
/// has no line number; `Err(NO_CHECKSUM)` when it has one but no `*`.
pub fn unframe(line: &[u8]) -> Option<Result<Numbered<'_>, &'static str>> {
    let start = line.iter().position(|c| !c.is_ascii_whitespace())?;
    let body = &line[start..];
    if !body.first()?.eq_ignore_ascii_case(&b'N') {
        return None;
    }
    let Some(star) = body.iter().position(|&c| c == b'*') else {
        return Some(Err(NO_CHECKSUM));
    };
    let given = std::str::from_utf8(&body[star + 1..])
        .ok()
        .and_then(|s| s.trim().parse::<u32>().ok());
    let end = body[1..star]
        .iter()
        .position(|c| !c.is_ascii_digit() && *c != b'-')
        .map_or(star, |p| p + 1);
    let number = std::str::from_utf8(&body[1..end])
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(-1);
    let command = &body[end..star];
    let skip = command
        .iter()
        .position(|c| !c.is_ascii_whitespace())
        .unwrap_or(command.len());
    Some(Ok(Numbered {
        number,
        command: &command[skip..],
        checksum_ok: given == Some(u32::from(checksum(&body[..star]))),
    }))
}

/// `M110 [N<n>]` (set the line number): the number it sets, or `None` for
/// any other command.
pub fn set_line_number(command: &[u8]) -> Option<i64> {
    let words = gcode::words(command);
    if !words.first()?.is(b'M', 110.0) {
        return None;
    }
    Some(
        words
            .iter()
            .find(|w| w.letter == b'N')
            .map_or(0, |w| w.value as i64),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn checksum_of_a_known_line() {
        // "N1 G28": N=0x4e ^ '1'=0x31 ^ ' '=0x20 ^ 'G'=0x47 ^ '2'=0x32 ^ '8'=0x38.
        let x = 0x4eu8 ^ 0x31 ^ 0x20 ^ 0x47 ^ 0x32 ^ 0x38;
        assert_eq!(frame(1, b"G28\n"), format!("N1 G28*{x}\n").into_bytes());
    }

    #[test]
    fn frames_read_back() {
        let f = frame(7, b"G1 X1 Y2\n");
        let line = &f[..f.len() - 1];
        assert_eq!(
            unframe(line),
            Some(Ok(Numbered {
                number: 7,
                command: b"G1 X1 Y2",
                checksum_ok: true
            }))
        );
        let mut bad = line.to_vec();
        bad[4] ^= 0x02;
        assert!(!unframe(&bad).unwrap().unwrap().checksum_ok);
        assert_eq!(unframe(b"N3 G1"), Some(Err(NO_CHECKSUM)));
        assert_eq!(unframe(b"G1 X1"), None);
        assert_eq!(unframe(b""), None);
    }

    #[test]
    fn m110_and_refusals() {
        assert_eq!(set_line_number(b"M110 N5"), Some(5));
        assert_eq!(set_line_number(b"m110"), Some(0));
        assert_eq!(set_line_number(b"M1100"), None);
        assert_eq!(set_line_number(b"G1 X1"), None);
        assert_eq!(
            refusal(CHECKSUM_MISMATCH, 4),
            "Error:checksum mismatch, Last Line: 4\nResend: 5\nok\n"
        );
        assert!(is_transmission_error(&refusal(LINE_NUMBER_MISMATCH, 0)));
        assert!(!is_transmission_error("Printer halted. kill() called!"));
    }

    #[test]
    fn advanced_ok_actions_and_fatal_errors() {
        // queue.cpp ok_to_send: "ok", then " N<n>" when the line was
        // numbered, then " P<planner free> B<queue free>".
        assert_eq!(ok_line_number("ok N12 P15 B3"), Some(12));
        assert_eq!(ok_line_number("ok P15 B3"), None);
        assert_eq!(ok_line_number("ok"), None);
        assert_eq!(ok_line_number("ok T:20.0 /0.0"), None);
        assert_eq!(host_action("//action:pause"), Some("pause"));
        assert_eq!(host_action("//action:cancel "), Some("cancel"));
        assert_eq!(host_action("echo:pause"), None);
        assert!(is_fatal_error("Printer halted. kill() called!"));
        assert!(is_fatal_error(
            "MINTEMP triggered, system stopped! Heater_ID: 0"
        ));
        assert!(!is_fatal_error("checksum mismatch, Last Line: 3"));
        assert!(!is_fatal_error("Invalid extruder"));
    }
}
