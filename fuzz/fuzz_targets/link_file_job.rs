//! Fuzz the splitting of an existing HP-GL or G-code file into a job (what
//! `ovoid send` streams and resumes): any bytes give commands that cover
//! the file in order, and a resume can be planned from every command.

#![no_main]

use libfuzzer_sys::fuzz_target;

use ovoid::device::Protocol;
use ovoid::link::file::file_job;
use ovoid::link::plan_resume;

fuzz_target!(|data: &[u8]| {
    for protocol in [Protocol::Hpgl, Protocol::Gcode] {
        let job = file_job(data, protocol);
        let mut at = 0;
        for c in &job.commands {
            assert_eq!(c.start, at, "commands cover the bytes in order");
            at += c.len;
        }
        assert_eq!(at, job.bytes.len());
        let n = job.commands.len();
        for from in (0..=n).step_by(1 + n / 64) {
            let plan = plan_resume(&job, from);
            assert!(plan.start <= n);
        }
    }
});
