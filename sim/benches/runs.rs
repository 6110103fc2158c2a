//! Simulator throughput: 1 000 single-robot runs of about 14 m upwind on
//! the filament plume (Khepera III, the thesis's plume and sensor), once in
//! memory and once written as run files, on every core.
//!
//! The peer is the straightforward implementation of the same filament
//! model: every filament takes its random-walk step every 32 ms, and every
//! concentration query sums over every filament. It is timed on the plume
//! work of one run (the same steps and queries), since that is all it
//! changes.
//!
//! `cargo bench -p sim --bench runs [-- RUNS]`
//! (no polars needed) prints one line per measurement.

use std::collections::VecDeque;
use std::time::Instant;

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use rayon::prelude::*;
use sim::{run_sweep, simulate_run, Sweep, SweepOptions};

fn main() {
    let runs: usize = std::env::args()
        .skip(1)
        .find_map(|a| a.parse().ok())
        .unwrap_or(1000);
    let sweep = Sweep::parse(&format!(
        r#"
        name = "bench"
        seed = 1
        runs_per_configuration = {runs}
        [[configuration]]
        label = "surge-spiral"
        algorithm = {{ kind = "surge-spiral", d_gap_m = 0.222, d_lost_m = 0.614 }}
        "#
    ))
    .expect("bench sweep");
    let plan = sweep.plan();
    let threads = rayon::current_num_threads();

    let t = Instant::now();
    let steps: Vec<(f64, usize)> = plan
        .par_iter()
        .map(|p| {
            let run = simulate_run(&sweep.configurations[0], &sweep.context(p)).expect("run");
            let upwind = run.poses[0].x - run.poses.last().expect("poses").x;
            (upwind, (run.metadata.duration_s / 0.032).round() as usize)
        })
        .collect();
    let s = t.elapsed().as_secs_f64();
    let mean_upwind = steps.iter().map(|x| x.0).sum::<f64>() / runs as f64;
    let mean_steps = steps.iter().map(|x| x.1).sum::<usize>() / runs;
    println!(
        "simulate {runs} runs (mean {mean_upwind:.1} m upwind, {mean_steps} steps) on {threads} threads: {s:.2} s, {:.0} runs/s",
        runs as f64 / s
    );

    let dir = tempfile::tempdir().expect("temp dir");
    let t = Instant::now();
    run_sweep(&sweep, &plan, dir.path(), &SweepOptions::default(), &|_| {}).expect("sweep");
    let s = t.elapsed().as_secs_f64();
    println!(
        "simulate and write {runs} run files: {s:.2} s, {:.0} runs/s",
        runs as f64 / s
    );

    // The peer: the same plume work of one mean run, done plainly.
    let t = Instant::now();
    let peer_runs = 3;
    for seed in 0..peer_runs {
        std::hint::black_box(naive_plume_run(seed, mean_steps));
    }
    let naive = t.elapsed().as_secs_f64() / peer_runs as f64;
    println!(
        "peer (naive filament plume, one thread): {naive:.3} s per run of plume work alone -> {:.1} runs/s on {threads} threads",
        threads as f64 / naive
    );
}

/// The thesis's filament model implemented plainly: warm-up, then one step
/// and one concentration query per step for `steps` steps.
fn naive_plume_run(seed: u64, steps: usize) -> f64 {
    struct F {
        p: [f64; 3],
        w: f64,
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let (dt, sd, s, gamma) = (0.032, 0.1 * 0.032, 8.3e9, 4e-7);
    let mut fil: VecDeque<F> = VecDeque::new();
    let mut due = 0.0;
    let mut robot = 15.25;
    let mut sum = 0.0;
    let warm = (20.0 / dt) as usize;
    for k in 0..warm + steps {
        for f in fil.iter_mut() {
            for (i, p) in f.p.iter_mut().enumerate() {
                let n: f64 = StandardNormal.sample(&mut rng);
                *p += if i == 0 { dt } else { 0.0 } + sd * n;
            }
            f.w += gamma * dt / (2.0 * f.w);
        }
        while fil.front().is_some_and(|f| f.p[0] > 17.0) {
            fil.pop_front();
        }
        due += 100.0 * dt;
        while due >= 1.0 {
            due -= 1.0;
            let r = 0.12 * rng.random::<f64>().sqrt();
            let phi = std::f64::consts::TAU * rng.random::<f64>();
            fil.push_back(F {
                p: [1.0 + r * phi.cos(), 2.0 + r * phi.sin(), 0.0],
                w: 0.1,
            });
        }
        if k >= warm {
            robot -= 0.106 * dt;
            let mut c = 0.0;
            for f in &fil {
                let d2 = (f.p[0] - robot).powi(2) + (f.p[1] - 2.0).powi(2) + f.p[2].powi(2);
                c += s / f.w.powi(3) * (-d2 / (f.w * f.w)).exp();
            }
            sum += c;
        }
    }
    sum
}
