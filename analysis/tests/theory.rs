//! `analysis::theory` against the thesis's printed values (Lochmatter
//! 2010, sections 3.3 and 3.5.1) and against Monte Carlo runs of the same
//! model written here from the equations, independently of the crate.

use analysis::theory::*;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

const W: f64 = LaminarModel::THESIS_PLUME_WIDTH_M;
const D_LOST: f64 = LaminarModel::THESIS_D_LOST_M;

/// Section 3.3.3.1, eq. (3.5), the values the issue quotes from the
/// thesis at f = 1.734 (Table 3.2: 61.4 cm / 35.4 cm).
#[test]
fn eq_3_5_at_the_thesis_f() {
    let f = 1.734;
    let at = |deg: f64| ideal_casting_overhead(deg.to_radians(), f, 1.0);
    assert!((at(10.0) - 1.056).abs() < 5e-4, "{}", at(10.0));
    assert!((at(30.0) - 1.423).abs() < 5e-4, "{}", at(30.0));
    // Only the ratio d_lost / w matters (eq. 3.6), and eq. 3.5's bound holds.
    for deg in [5.0, 10.0, 25.0, 45.0] {
        let beta = f64::to_radians(deg);
        let a = ideal_casting_overhead(beta, f, 1.0);
        let b = ideal_casting_overhead(beta, 0.614, 0.614 / f);
        assert!((a - b).abs() < 1e-12);
        assert!(a >= 1.0 / beta.cos());
    }
}

/// Sections 3.3.4.1 and 3.3.5.1, eqs. (3.18) and (3.24): d_o = 1 for
/// surge-spiral and surge-cast with an ideal sensor, whatever the gap or
/// cast distance; and the noisy model with a noiseless sensor gives the
/// same, as it gives eq. (3.5) for casting.
#[test]
fn ideal_sensor_values_and_the_noiseless_model() {
    for d in [0.05, 0.222, 0.8] {
        assert_eq!(ideal_surge_spiral_overhead(d), 1.0);
        assert_eq!(ideal_surge_cast_overhead(d), 1.0);
    }
    let algorithms = [
        TheoryAlgorithm::SurgeSpiral { d_gap_m: 0.222 },
        TheoryAlgorithm::SurgeCast { d_cast_m: 0.27 },
        TheoryAlgorithm::Casting {
            beta_rad: 10f64.to_radians(),
        },
        TheoryAlgorithm::Casting {
            beta_rad: 30f64.to_radians(),
        },
    ];
    for algorithm in algorithms {
        let mut model = LaminarModel::thesis(algorithm);
        model.sigma_rad = 0.0;
        let d = model.distribution(&Grid::REPORT).unwrap();
        assert!((d.success - 1.0).abs() < 1e-9, "{algorithm:?}: {d:?}");
        let mean = d.mean.unwrap();
        assert!(
            (mean - model.ideal_overhead()).abs() < 2e-3,
            "{algorithm:?}: {mean} vs {}",
            model.ideal_overhead()
        );
    }
}

/// Section 3.3.3.3 on Figure 3.13: eq. (3.5) "is a very good approximation
/// of the mean obtained with our non-ideal wind sensor. While an ideal
/// wind sensor would allow us to reach the optimal performance for very
/// steep upwind angles, its performance is slightly worse for beta > 8
/// degrees. Randomness can indeed boost the performance here"; and
/// 3.3.5.3: for the surge algorithms the ideal prediction "does not
/// provide an accurate model".
#[test]
fn the_noisy_sensor_as_the_thesis_describes_it() {
    let casting = |deg: f64| {
        let model = LaminarModel::thesis(TheoryAlgorithm::Casting {
            beta_rad: f64::to_radians(deg),
        });
        let mean = model.distribution(&Grid::REPORT).unwrap().mean.unwrap();
        (mean, model.ideal_overhead())
    };
    let (mean, ideal) = casting(5.0);
    assert!(mean > ideal && mean < ideal * 1.05, "5: {mean} vs {ideal}");
    for deg in [15.0, 25.0, 35.0] {
        let (mean, ideal) = casting(deg);
        assert!(
            mean < ideal && mean > ideal * 0.95,
            "{deg}: {mean} vs {ideal}"
        );
    }
    for algorithm in [
        TheoryAlgorithm::SurgeCast { d_cast_m: 0.27 },
        TheoryAlgorithm::SurgeSpiral { d_gap_m: 0.222 },
    ] {
        let mean = LaminarModel::thesis(algorithm)
            .distribution(&Grid::REPORT)
            .unwrap()
            .mean
            .unwrap();
        eprintln!("{algorithm:?}: {mean}");
        assert!(mean > 1.02, "{algorithm:?}: {mean}");
    }
}

/// The report's lattice against the thesis's (0.02 degrees, 1 cm): the
/// same mean and success to a few thousandths.
#[test]
fn the_report_grid_agrees_with_the_thesis_grid() {
    let model = LaminarModel::thesis(TheoryAlgorithm::SurgeCast { d_cast_m: 0.27 });
    let fine = model.distribution(&Grid::THESIS).unwrap();
    let coarse = model.distribution(&Grid::REPORT).unwrap();
    assert!(
        (fine.success - coarse.success).abs() < 2e-3,
        "{} {}",
        fine.success,
        coarse.success
    );
    let (a, b) = (fine.mean.unwrap(), coarse.mean.unwrap());
    assert!((a - b).abs() < 3e-3, "{a} {b}");
    assert!(fine.unresolved < 1e-6);
}

/// N(0, sigma^2) cut off at 25 degrees (the thesis's grid's cut-off), by
/// Box-Muller and rejection.
fn angle(rng: &mut ChaCha8Rng, sigma: f64) -> f64 {
    loop {
        let (u1, u2): (f64, f64) = (rng.random(), rng.random());
        let z = (-2.0 * (1.0 - u1).ln()).sqrt() * (std::f64::consts::TAU * u2).cos() * sigma;
        if z.abs() <= 25f64.to_radians() {
            return z;
        }
    }
}

/// One run of the model, iteration after iteration until 14 m upwind,
/// an iteration beyond the 30 m lattice counted as (30 m, 30 m) as the
/// thesis's lattice does; `None`: the plume lost for good.
fn monte_carlo_run(
    rng: &mut ChaCha8Rng,
    sigma: f64,
    iteration: &dyn Fn(f64, f64) -> Option<(f64, f64)>,
) -> Option<f64> {
    let (mut t, mut u) = (0.0, 0.0);
    while u < 14.0 {
        let (a1, a2) = (angle(rng, sigma), angle(rng, sigma));
        let (mut dt, mut du) = iteration(a1, a2)?;
        if !(dt < 30.0 && du < 30.0) {
            (dt, du) = (30.0, 30.0);
        }
        t += dt;
        u += du;
    }
    Some(t / u)
}

/// Mean d_o of the successful runs and the success rate.
fn monte_carlo(
    runs: usize,
    seed: u64,
    iteration: &dyn Fn(f64, f64) -> Option<(f64, f64)>,
) -> (f64, f64) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let done: Vec<f64> = (0..runs)
        .filter_map(|_| monte_carlo_run(&mut rng, 0.1, iteration))
        .collect();
    (
        done.iter().sum::<f64>() / done.len() as f64,
        done.len() as f64 / runs as f64,
    )
}

fn check_against_monte_carlo(
    algorithm: TheoryAlgorithm,
    seed: u64,
    iteration: &dyn Fn(f64, f64) -> Option<(f64, f64)>,
) {
    let d = LaminarModel::thesis(algorithm)
        .distribution(&Grid::REPORT)
        .unwrap();
    let (mean, success) = monte_carlo(20_000, seed, iteration);
    let (theory, s) = (d.mean.unwrap(), d.success);
    eprintln!("{algorithm:?}: grid {theory:.4} / {s:.4}, Monte Carlo {mean:.4} / {success:.4}");
    assert!(
        (theory - mean).abs() < 4e-3,
        "{algorithm:?}: {theory} vs {mean}"
    );
    // Binomial sd below 0.0035 at 20 000 runs.
    assert!(
        (s - success).abs() < 0.012,
        "{algorithm:?}: {s} vs {success}"
    );
}

/// Eqs. (3.7)-(3.11), written out again.
#[test]
fn casting_distribution_mean_matches_monte_carlo() {
    let beta = 25f64.to_radians();
    check_against_monte_carlo(TheoryAlgorithm::Casting { beta_rad: beta }, 1, &|a1, a2| {
        let g = beta - a1;
        if a2 >= g {
            return None;
        }
        let l = if a1 < beta { W / g.abs().sin() } else { 0.0 } + D_LOST;
        Some((
            l + D_LOST * g.abs().sin() / a2.cos(),
            l * g.cos() + D_LOST * g.abs().sin() * a2.tan(),
        ))
    });
}

/// Eqs. (3.25)-(3.30) with the crate's two readings (no second d_lost
/// upwind, the wrong side's cast out and back).
#[test]
fn surge_cast_distribution_mean_matches_monte_carlo() {
    let d_cast = 0.27;
    check_against_monte_carlo(
        TheoryAlgorithm::SurgeCast { d_cast_m: d_cast },
        2,
        &|a1, a2| {
            let x = D_LOST * a1.abs().sin();
            if x / a2.cos() >= d_cast {
                return None;
            }
            let l = if a1 < 0.0 {
                D_LOST
            } else {
                W / a1.sin() + D_LOST
            };
            let wrong = (a2 < a1 && a1 < 0.0) || (0.0 < a1 && a1 < a2);
            Some((
                l + x / a2.cos() + if wrong { 2.0 * d_cast } else { 0.0 },
                l * a1.cos() + x * a2.tan(),
            ))
        },
    );
}

/// Eqs. (3.19)-(3.23), the spiral driven in 1 mm steps as the simulator
/// drives it, until it crosses the plume's edge.
#[test]
fn surge_spiral_distribution_mean_matches_monte_carlo() {
    let d_gap = 0.222;
    let a = d_gap / std::f64::consts::TAU;
    let spiral = move |x: f64| {
        let (mut theta, mut s) = (0.0f64, 0.0);
        loop {
            let y = a * theta * theta.sin();
            if (x >= 0.0 && y >= x) || (x < 0.0 && y <= x) {
                return (s, a * theta * theta.cos());
            }
            let ds = 1e-3;
            theta += ds / (a * (1.0 + theta * theta).sqrt());
            s += ds;
        }
    };
    check_against_monte_carlo(
        TheoryAlgorithm::SurgeSpiral { d_gap_m: d_gap },
        3,
        &|a1, a2| {
            let l = if a1 < 0.0 {
                D_LOST
            } else {
                W / a1.sin() + D_LOST
            };
            let wrong = (a2 < a1 && a1 < 0.0) || (0.0 < a1 && a1 < a2);
            let (r_l, r_y) = spiral(D_LOST * if wrong { -1.0 } else { 1.0 } * a1.abs().sin());
            Some((l + r_l, l * a1.cos() + r_y))
        },
    );
}

/// Section 3.5.1.1: "If Q_1 is exponentially distributed with mean
/// 1/lambda, then Q_N is exponentially distributed with mean 1/(N
/// lambda)", against the house's Monte Carlo of Q_N (`expected_team`, 100
/// 000 teams as in eq. 3.37) from 2000 exponential single-robot results.
#[test]
fn closed_form_q_n_matches_monte_carlo() {
    let q1 = ExponentialOverhead {
        location: 1.0,
        rate: 4.0,
    };
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let singles: Vec<Option<f64>> = (0..2000)
        .map(|_| Some(1.0 - (1.0 - rng.random::<f64>()).ln() / q1.rate))
        .collect();
    let fitted =
        ExponentialOverhead::fit(&singles.iter().map(|q| q.unwrap()).collect::<Vec<_>>(), 1.0)
            .unwrap();
    assert!((fitted.rate - q1.rate).abs() < 0.3, "{fitted:?}");
    for n in [2u32, 5] {
        let mc = analysis::expected_team(&singles, n, 100_000, 7).unwrap();
        let closed = fitted.team(n);
        let mean = mc.mean.unwrap();
        assert!(
            (mean - closed.mean()).abs() < 0.01 / n as f64,
            "N = {n}: {mean} vs {}",
            closed.mean()
        );
        for p in [0.25, 0.5, 0.9] {
            let x = closed.quantile(p);
            let below = mc.values.partition_point(|v| *v < x) as f64 / mc.values.len() as f64;
            assert!((below - p).abs() < 0.02, "N = {n}, p = {p}: {below}");
        }
    }
}

#[test]
fn out_of_range_numbers_are_refused_by_name() {
    let mut model = LaminarModel::thesis(TheoryAlgorithm::SurgeSpiral { d_gap_m: 0.0 });
    let e = model.distribution(&Grid::REPORT).unwrap_err();
    assert!(e.to_string().starts_with("d_gap_m = 0"), "{e}");
    model.algorithm = TheoryAlgorithm::SurgeSpiral { d_gap_m: 0.2 };
    model.sigma_rad = f64::NAN;
    assert!(model
        .distribution(&Grid::REPORT)
        .unwrap_err()
        .to_string()
        .starts_with("sigma_rad"));
    let grid = Grid {
        cell_m: -1.0,
        ..Grid::REPORT
    };
    model.sigma_rad = 0.1;
    assert!(model
        .distribution(&grid)
        .unwrap_err()
        .to_string()
        .starts_with("cell_m"));
}
