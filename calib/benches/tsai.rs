//! Fitting 3 500 point pairs (a rose pattern's worth for one camera), and,
//! as the peer, the lab's 2009 fit: a particle swarm of 96 on the maximum
//! world error with Tz fixed (and sx = 1), for a tenth of its 10 000
//! iterations, timed and extrapolated.
//!
//!
//! Then the maximum-error refinement on a case like a real lab camera (a
//! lens with a second radial term fitted with Tsai's single one, a few
//! border points off by 1-3 cm, 3 500 points): the earlier method (every
//! point at once) against the active set, both from the same least-squares
//! fit, and a slow search (the swarm, long, around the better of the two)
//! as the model's limit.
//!
//! `cargo bench -p calib --bench tsai` prints one line per measurement.

use std::time::Instant;

use calib::synthetic::{point_pairs, shift_border_points, tilted_camera};
use calib::tsai::solvers::{minimise_max_error_with, search, MinimaxSettings, ObjectiveCost};
use calib::tsai::solvers::{Parameterization, WorldPlaneProblem};
use calib::tsai::{fit_tsai, FitOptions, Height, Objective};
use calib::tsai::{SensorConstants, TsaiParameters};

fn main() {
    minimax_against_a_slow_search();
    // A camera of the lab's make (`lab::LAB_CAMERAS`, which calib sits below).
    let camera = tilted_camera(SensorConstants::square(0.0046, 1024, 768), 1.8, 1.6);
    let points = point_pairs(&camera, 3500, 0.05, 0.5, 1);
    let mut options = FitOptions::new(camera.sensor);
    options.plane_z_m = 0.05;
    options.height = Height::Fixed(1.6);
    options.focal_mm = Some(1.8);
    for (label, objective, folds) in [
        ("rms objective, 5-fold cross-validation", Objective::Rms, 5),
        ("rms objective, no cross-validation", Objective::Rms, 0),
        ("max objective, no cross-validation", Objective::Max, 0),
    ] {
        options.objective = objective;
        options.folds = folds;
        let t = Instant::now();
        let fit = fit_tsai(&points, &options).expect("fit");
        println!(
            "plumelab fit of {} points ({label}): {:.2} s; rms {:.2} mm, max {:.2} mm world error, {:.3} px reprojection",
            points.len(),
            t.elapsed().as_secs_f64(),
            fit.report.rms_world_error_m * 1e3,
            fit.report.max_world_error_m * 1e3,
            fit.report.rms_reprojection_px
        );
    }

    // The peer: the lab's PSO configuration.
    let mut truth = camera.params.to_array();
    let mut free = [true; TsaiParameters::COUNT];
    free[TsaiParameters::KAPPA2] = false; // Tsai's single radial term
    free[5] = false; // Tz fixed at 1.60 m
    free[10] = false; // sx = 1
    truth[10] = 1.0;
    let problem = WorldPlaneProblem {
        points: &points,
        sensor: camera.sensor,
        plane_z_m: 0.05,
        parameterization: Parameterization {
            base: truth,
            free,
            lens_height: None,
        },
        weights: None,
    };
    let centre = problem.parameterization.free_values(&truth);
    let widths = [0.1, 0.1, 0.1, 0.3, 0.3, 0.3, 0.02, 60.0, 60.0];
    let iterations = 1000;
    let t = Instant::now();
    let cost = swarm_max(&problem, &centre, &widths, 96, iterations, 1);
    let s = t.elapsed().as_secs_f64();
    println!(
        "peer: PSO of 96 particles, max objective, {iterations} iterations: {s:.1} s (max error {:.1} mm); its 10 000 iterations: ~{:.0} s",
        cost * 1e3,
        s * 10.0
    );
}

/// The minimax refinement, earlier and now, on a lens the model cannot fit.
fn minimax_against_a_slow_search() {
    let mut truth = tilted_camera(SensorConstants::square(0.0046, 1024, 768), 1.8, 1.6);
    truth.params.kappa2 = 0.002;
    let plane_z_m = 0.1;
    let mut points = point_pairs(&truth, 3500, plane_z_m, 0.5, 71);
    shift_border_points(&mut points, &truth.sensor, 540.0, 4, (0.01, 0.03), 72);
    let lens_height = truth.params.lens_height();
    let mut options = FitOptions::new(truth.sensor);
    options.plane_z_m = plane_z_m;
    options.height = Height::Fixed(lens_height);
    options.focal_mm = Some(1.8);
    options.folds = 0;
    let t = Instant::now();
    let rms = fit_tsai(&points, &options).expect("fit");
    let rms_seconds = t.elapsed().as_secs_f64();
    options.objective = Objective::Max;
    let t = Instant::now();
    let max = fit_tsai(&points, &options).expect("fit");
    println!(
        "max objective, single-term model of a two-term lens, 4 border outliers, {} points: whole fit {:.2} s (least squares alone {rms_seconds:.2} s), max error {:.2} mm",
        points.len(),
        t.elapsed().as_secs_f64(),
        max.report.max_world_error_m * 1e3
    );
    // Both refinements from the least-squares fit, in the points' frame.
    let mut free = [true; TsaiParameters::COUNT];
    free[5] = false; // Tz follows the stated lens height
    free[TsaiParameters::KAPPA2] = false;
    let base = rms.camera.params.to_array();
    let problem = WorldPlaneProblem {
        points: &points,
        sensor: truth.sensor,
        plane_z_m,
        parameterization: Parameterization {
            base,
            free,
            lens_height: Some(lens_height),
        },
        weights: None,
    };
    let start = problem.parameterization.free_values(&base);
    let max_of = |x: &[f64]| problem.errors(x).into_iter().fold(0.0, f64::max);
    let mut reached = Vec::new();
    for (label, settings) in [
        (
            "every point at once (earlier)",
            MinimaxSettings::EVERY_POINT,
        ),
        ("active set (now)", MinimaxSettings::ACTIVE_SET),
    ] {
        let t = Instant::now();
        let x = minimise_max_error_with(&problem, &start, &settings);
        let s = t.elapsed().as_secs_f64();
        println!(
            "minimax refinement, {label}: {s:.2} s, max error {:.2} mm (least squares {:.2} mm)",
            max_of(&x) * 1e3,
            max_of(&start) * 1e3
        );
        reached.push(x);
    }
    // The slow search: a long swarm in a small box around the better one.
    let better = if max_of(&reached[0]) < max_of(&reached[1]) {
        &reached[0]
    } else {
        &reached[1]
    };
    let idx = problem.parameterization.free_indices();
    let widths: Vec<f64> = idx
        .iter()
        .map(|&i| 2e-3 * WorldPlaneProblem::scale(i))
        .collect();
    let t = Instant::now();
    let cost = swarm_max(&problem, better, &widths, 64, 800, 3);
    println!(
        "slow search (swarm of 64, 800 iterations, around the better result): {:.0} s, max error {:.2} mm",
        t.elapsed().as_secs_f64(),
        cost.min(max_of(better)) * 1e3
    );
}

/// The smallest maximum error a seeded swarm finds in the box `centre` +-
/// `widths`.
fn swarm_max(
    problem: &WorldPlaneProblem,
    centre: &[f64],
    widths: &[f64],
    particles: usize,
    iterations: u64,
    seed: u64,
) -> f64 {
    let lower: Vec<f64> = centre.iter().zip(widths).map(|(c, w)| c - w).collect();
    let upper: Vec<f64> = centre.iter().zip(widths).map(|(c, w)| c + w).collect();
    let objective = ObjectiveCost {
        problem,
        objective: Objective::Max,
    };
    search(objective, (lower, upper), particles, iterations, seed)
        .expect("pso")
        .1
}
