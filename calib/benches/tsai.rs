//! Fitting 3 500 point pairs (a rose pattern's worth for one camera), and,
//! as the peer, the lab's 2009 fit: a particle swarm of 96 on the maximum
//! world error with Tz fixed (and sx = 1), for a tenth of its 10 000
//! iterations, timed and extrapolated.
//!
//! `cargo bench -p calib --bench tsai` prints one line per measurement.

use std::time::Instant;

use calib::synthetic::{point_pairs, tilted_camera};
use calib::tsai::solvers::{search, ObjectiveCost};
use calib::tsai::solvers::{Parameterization, WorldPlaneProblem};
use calib::tsai::{fit_tsai, FitOptions, Height, Objective};
use calib::tsai::{SensorConstants, TsaiParameters};

fn main() {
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
    let lower: Vec<f64> = centre.iter().zip(widths).map(|(c, w)| c - w).collect();
    let upper: Vec<f64> = centre.iter().zip(widths).map(|(c, w)| c + w).collect();
    let iterations = 1000;
    let t = Instant::now();
    let (_, cost) = search(
        ObjectiveCost {
            problem: &problem,
            objective: Objective::Max,
        },
        (lower, upper),
        96,
        iterations,
        1,
    )
    .expect("pso");
    let s = t.elapsed().as_secs_f64();
    println!(
        "peer: PSO of 96 particles, max objective, {iterations} iterations: {s:.1} s (max error {:.1} mm); its 10 000 iterations: ~{:.0} s",
        cost * 1e3,
        s * 10.0
    );
}
