//! Any text as a sweep file; what parses is planned and one run of each
//! configuration simulated for a few seconds of simulated time.
#![no_main]

use sim::{simulate_run, Sweep};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let Ok(sweep) = Sweep::parse(text) else { return };
    let plan = sweep.plan();
    for p in plan.iter().take(3) {
        let mut config = sweep.configurations[p.configuration].clone();
        config.time_limit_s = Some(config.time_limit_s.map_or(2.0, |t| t.min(2.0)));
        let _ = simulate_run(&config, &sweep.context(p));
    }
});
