//! Where and why surge-spiral fails: the figures of the README's
//! "Surge-spiral fidelity" section.
//!
//! `cargo run --release -p sim --example surge_spiral_failures -- [DEFAULTS] [RUNS] [D_GAP]`
//!
//! DEFAULTS is TOML merged under the configuration (e.g.
//! `'source = { reach_margin_m = 0.05 }'`), RUNS the number of runs (150),
//! D_GAP the spiral gap in metres (0.222). Prints one line per failed run
//! (closest approach to the source, how far beside it the robot passed,
//! where its last spiral started) and the failure count.

use datasets::OutcomeKind;
use rayon::prelude::*;
use sim::{simulate_run, Sweep};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let defaults = args.get(1).cloned().unwrap_or_default();
    let runs: usize = args.get(2).and_then(|a| a.parse().ok()).unwrap_or(150);
    let d_gap: f64 = args.get(3).and_then(|a| a.parse().ok()).unwrap_or(0.222);
    let sweep = Sweep::parse(&format!(
        r#"
name = "surge-spiral-failures"
seed = 38
runs_per_configuration = {runs}
[defaults]
plume = {{ model = "filament" }}
robot = {{ kind = "khepera3" }}
wind_sensor = {{ sigma_a_m_s = 0.1 }}
{defaults}
[[configuration]]
label = "E"
algorithm = {{ kind = "surge-spiral", d_gap_m = {d_gap}, d_lost_m = 0.614 }}
"#
    ))
    .unwrap_or_else(|e| panic!("{e}"));
    let results: Vec<_> = sweep
        .plan()
        .par_iter()
        .map(|p| simulate_run(&sweep.configurations[0], &sweep.context(p)).expect("a valid run"))
        .collect();
    let (mut failures, mut overhead, mut successes) = (0, 0.0, 0);
    for run in &results {
        let src = run.metadata.source;
        let from_source = |x: f64, y: f64| (x - src.x).hypot(y - src.y);
        if run.metadata.outcome.kind == OutcomeKind::Success {
            let travelled: f64 = run
                .poses
                .windows(2)
                .map(|w| (w[1].x - w[0].x).hypot(w[1].y - w[0].y))
                .sum();
            overhead += travelled / from_source(run.poses[0].x, run.poses[0].y);
            successes += 1;
            continue;
        }
        failures += 1;
        let closest = run
            .poses
            .iter()
            .map(|p| from_source(p.x, p.y))
            .fold(f64::INFINITY, f64::min);
        let beside = run.poses.iter().find(|p| p.x <= src.x).map(|p| p.y - src.y);
        let spirals: Vec<(f64, f64)> = run
            .behaviour
            .iter()
            .filter(|b| b.behaviour == "spiral")
            .filter_map(|b| {
                run.poses
                    .iter()
                    .find(|p| p.t >= b.t)
                    .map(|p| (p.x, p.y - src.y))
            })
            .collect();
        println!(
            "{} {}: closest {closest:.3} m, passed the source {} m beside its centre, \
             {} spirals, the last from x = {:.3} m",
            run.metadata.run_id,
            run.metadata.outcome.reason,
            beside.map_or("never".into(), |d| format!("{d:+.3}")),
            spirals.len(),
            spirals.last().map_or(f64::NAN, |s| s.0),
        );
    }
    println!(
        "failures {failures}/{}, mean d_o of the successes {:.4}",
        results.len(),
        overhead / successes.max(1) as f64
    );
}
