//! The simulated device executes at the time model's speed: its busy time
//! over a job equals the simulator's plot-time estimate for the same bytes.

use crate::util::link::*;
use crate::util::{decks, profile};
use ovoid::simdev::exec::Executor;

#[test]
fn executor_total_matches_the_time_model() {
    for dev in ["hp7475a", "hp7440a", "grbl-servo", "grbl-z", "marlin-servo"] {
        let p = profile(dev);
        for deck in decks().iter().take(3) {
            let job = deck_job(deck, &p, Some(2));
            let mut ex = Executor::new(&p);
            let mut t = 0.0;
            for c in &job.commands {
                t += ex.exec(job.command_bytes(c));
            }
            t += ex.finish();
            let model = ovoid::sim::simulate(job.stream_bytes(), &p).time_s;
            assert!(
                (t - model).abs() <= 1e-6 * model.max(1.0),
                "{dev} {}: executor {t} s vs time model {model} s",
                deck.display()
            );
        }
    }
}
