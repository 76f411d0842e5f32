//! Grbl 1.1: its error and alarm numbers and what they mean, the real-time
//! bytes, the sync lines, the banner and the line limit.

/// Grbl's `error:N` numbers used by the simulator and the simulated device
/// (the full list with meanings: [`error_meaning`]).
pub mod error {
    /// A word without a letter.
    pub const EXPECTED_COMMAND_LETTER: u8 = 1;
    /// A missing or malformed number.
    pub const BAD_NUMBER_FORMAT: u8 = 2;
    /// An unknown `$` statement.
    pub const INVALID_STATEMENT: u8 = 3;
    /// A negative value where a positive one is expected.
    pub const NEGATIVE_VALUE: u8 = 4;
    /// G-code locked out during an alarm.
    pub const ALARM_LOCK: u8 = 9;
    /// More than [`super::LINE_MAX`] characters kept.
    pub const OVERFLOW: u8 = 11;
    /// An unsupported G or M code or word letter.
    pub const UNSUPPORTED_COMMAND: u8 = 20;
    /// Two commands of one modal group.
    pub const MODAL_GROUP_VIOLATION: u8 = 21;
    /// A feed move with no feed rate set.
    pub const UNDEFINED_FEED_RATE: u8 = 22;
    /// A word repeated in a line.
    pub const WORD_REPEATED: u8 = 25;
    /// A command missing its P or L word.
    pub const VALUE_WORD_MISSING: u8 = 28;
    /// A motion with an invalid target.
    pub const INVALID_TARGET: u8 = 33;
}

/// Grbl's `ALARM:N` numbers used by the simulator.
pub mod alarm {
    /// A target beyond the machine travel.
    pub const SOFT_LIMIT: u8 = 2;
}

/// Real-time status report request (not counted in the receive buffer).
pub const STATUS: u8 = b'?';
/// Real-time feed hold.
pub const FEED_HOLD: u8 = b'!';
/// Real-time cycle start / resume.
pub const CYCLE_START: u8 = b'~';
/// Real-time soft reset (Ctrl-X).
pub const SOFT_RESET: u8 = 0x18;

/// The sync point the link sends: Grbl answers a dwell only once its
/// planner has emptied, and a zero dwell is all the link needs to learn
/// that the moves before it are done.
pub const LINK_SYNC: &[u8] = b"G4 P0\n";

/// The sync point written into a job: a short non-zero dwell, so that a
/// sender or firmware that skips zero dwells still stops there (the link
/// replaces it with [`LINK_SYNC`]; files leave it out).
pub const JOB_SYNC: &[u8] = b"G4 P0.01\n";

/// The banner Grbl prints after a reset.
pub const BANNER: &[u8] = b"\r\nGrbl 1.1h ['$' for help]\r\n";

/// The message after `$X`.
pub const UNLOCKED: &str = "[MSG:Caution: Unlocked]";

/// Grbl 1.1h's answer to `$` (before its `ok`).
pub const HELP: &str = "[HLP:$$ $# $G $I $N $x=val $Nx=line $J=line $SLP $C $X $H ~ ! ? ctrl-x]";

/// Grbl 1.1h's answer to `$I` (before its `ok`): version and build options.
pub const BUILD_INFO: &str = "[VER:1.1h.20190825:]\r\n[OPT:V,15,128]";

/// Most characters Grbl keeps of a line (its buffer holds 80 with the end).
pub const LINE_MAX: usize = 79;

/// What a Grbl `error:N` means (Grbl 1.1 error codes).
pub fn error_meaning(n: u32) -> &'static str {
    match n {
        1 => "G-code words consist of a letter and a value; the letter was not found",
        2 => "numeric value format is not valid or missing an expected value",
        3 => "Grbl '$' system command was not recognized or supported",
        4 => "negative value received for an expected positive value",
        5 => "homing cycle is not enabled via settings",
        6 => "minimum step pulse time must be greater than 3 µs",
        7 => "EEPROM read failed; reset and restored to default values",
        8 => "Grbl '$' command cannot be used unless Grbl is IDLE",
        9 => "G-code locked out during alarm or jog state",
        10 => "soft limits cannot be enabled without homing also enabled",
        11 => "max characters per line exceeded; the line was not processed",
        13 => "safety door detected as opened and door state initiated",
        14 => "build info or startup line exceeded EEPROM line length limit",
        15 => "jog target exceeds machine travel",
        16 => "jog command with no '=' or contains prohibited G-code",
        17 => "laser mode requires PWM output",
        20 => "unsupported or invalid G-code command found in block",
        21 => "more than one G-code command from the same modal group found in block",
        22 => "feed rate has not yet been set or is undefined",
        23 => "G-code command in block requires an integer value",
        24 => "two G-code commands that both require the use of the XYZ axis words",
        25 => "a G-code word was repeated in the block",
        26 => "a G-code command implicitly or explicitly requires XYZ axis words, none found",
        27 => "N line number value is not within the valid range of 1 - 9,999,999",
        28 => "a G-code command was sent, but is missing some required P or L value words",
        29 => "Grbl supports six work coordinate systems G54-G59",
        30 => "the G53 G-code command requires either a G0 seek or G1 feed motion mode",
        31 => "there are unused axis words in the block and G80 motion mode cancel is active",
        32 => "a G2 or G3 arc was commanded but there are no XYZ axis words in the plane",
        33 => "the motion command has an invalid target",
        34 => "arc radius definition error",
        35 => "a G2 or G3 arc in offset mode has no IJK words in the plane",
        36 => "there are unused, leftover G-code words that aren't used by any command",
        37 => "G43.1 dynamic tool length offset is not assigned to a configured tool length axis",
        38 => "tool number greater than max supported value",
        _ => "unknown Grbl error",
    }
}

/// What a Grbl `ALARM:N` means.
pub fn alarm_meaning(n: u32) -> &'static str {
    match n {
        1 => "hard limit triggered; machine position is likely lost, re-homing is recommended",
        2 => "soft limit: the target exceeds the machine travel; position retained, unlock with $X",
        3 => "reset while in motion; position is likely lost, re-homing is recommended",
        4 => "probe fail: the probe is not in the expected initial state",
        5 => "probe fail: the probe did not contact the workpiece",
        6 => "homing fail: reset during the homing cycle",
        7 => "homing fail: safety door opened during the homing cycle",
        8 => "homing fail: pull-off failed to clear the limit switch",
        9 => "homing fail: could not find the limit switch",
        _ => "unknown Grbl alarm",
    }
}

/// A status report with `state` (the simulated device's, position and feed
/// not modelled).
pub fn status_report(state: &str) -> String {
    format!("<{state}|MPos:0.000,0.000,0.000|FS:0,0>\r\n")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_numbers_the_models_use_mean_what_their_names_say() {
        assert!(error_meaning(u32::from(error::UNDEFINED_FEED_RATE)).contains("feed rate"));
        assert!(error_meaning(u32::from(error::ALARM_LOCK)).contains("alarm"));
        assert!(error_meaning(u32::from(error::WORD_REPEATED)).contains("repeated"));
        assert!(alarm_meaning(u32::from(alarm::SOFT_LIMIT)).starts_with("soft limit"));
        assert_eq!(error_meaning(12), "unknown Grbl error");
    }
}
