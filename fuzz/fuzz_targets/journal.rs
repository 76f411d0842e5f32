//! Fuzz the plot journal reader: any text is a journal or a clear error;
//! a journal that passes the job check can always be resumed from.

#![no_main]

use std::path::Path;

use libfuzzer_sys::fuzz_target;

use ovoid::device::Protocol;
use ovoid::link::file::file_job;
use ovoid::link::journal::job_hash;
use ovoid::link::{Journal, plan_resume};

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let path = Path::new("fuzz.journal");
    match Journal::parse(text, path) {
        Ok(mut j) => {
            let job = file_job(b"IN;SP1;PU0,0;PD100,0,100,100;PU;SP0;", Protocol::Hpgl);
            // Make it this job's, so the progress checks are what is tested.
            j.job_hash = job_hash(&job, &j.device);
            j.commands = job.commands.len();
            j.strokes = job.strokes;
            if j.check_matches(&job, &j.device, path).is_ok() {
                let plan = plan_resume(&job, j.next_command);
                assert!(plan.start <= job.commands.len());
            }
        }
        Err(e) => assert!(e.to_string().contains("fuzz.journal")),
    }
});
