//! The filament plume's cross-wind profile: how wide the simulated plume is
//! and how often a point beside its centre line is in it (to check the
//! model against the thesis's Table 3.2); and the concentration a robot
//! meets in it over a run.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use crate::config::SimConfig;
use crate::engine::simulate_run;
use crate::error::SimError;
use crate::odor_sensor::OdorSensor;
use crate::plume::Plume;
use crate::sweep::Sweep;
use crate::wind::WindField;

const PROFILE_SPACING_M: f64 = 0.02;

/// The filament plume's cross-wind profile at one distance downwind.
#[derive(Debug, Clone, serde::Serialize)]
pub struct PlumeProfile {
    /// Where the cross-section is, metres downwind of the source.
    pub downwind_m: f64,
    /// Filament centres sampled in the cross-section.
    pub samples: usize,
    /// Mean lateral offset from the source's y (the drift).
    pub mean_offset_m: f64,
    /// Standard deviation of the lateral positions.
    pub lateral_sd_m: f64,
    /// The width the thesis quotes, read as 4 standard deviations (the band
    /// holding ~95 % of the odor).
    pub width_m: f64,
    /// The concentration the robots' threshold stands for: where a
    /// settled, noise-free odor sensor reads its baseline plus the
    /// threshold rule's margin (the rule's delta, or k noise sds, over the
    /// sensor's gain; [`crate::OdorSensor::concentration_threshold`]).
    /// `time_in_plume` counts the time the concentration is above it.
    pub threshold: f64,
    /// Cross-wind offsets from the centre line the time in plume is sampled at, metres.
    pub offsets_m: Vec<f64>,
    /// Width of the binary plume: the time in plume integrated across the
    /// section (a band this wide, always in plume, holds as much).
    pub binary_width_m: f64,
    /// The fraction of time in plume at each of `offsets_m`.
    pub time_in_plume: Vec<f64>,
}

/// Runs the plume of `config` (filament model) alone for `duration_s`
/// after it has filled the arena, sampling the cross-section `downwind_m`
/// from the source every 0.5 s.
pub fn plume_profile(
    config: &SimConfig,
    seed: u64,
    downwind_m: f64,
    duration_s: f64,
) -> Result<PlumeProfile, SimError> {
    config.validate()?;
    for (field, value) in [("downwind_m", downwind_m), ("duration_s", duration_s)] {
        if !(value.is_finite() && value > 0.0) {
            return Err(SimError::Config {
                configuration: config.label.clone(),
                field: format!("plume profile {field}"),
                reason: format!("must be positive, got {value}"),
            });
        }
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let dt = config.dt_s;
    let source = config.source_disc();
    let mut wind = WindField::from_config(config, &mut rng)?;
    let mut plume = Plume::from_config(config);
    let threshold = OdorSensor::new(&config.odor_sensor, plume.default_threshold(), dt)
        .concentration_threshold();
    let (Plume::Filament(_) | Plume::Carried(_)) = &plume else {
        return Err(SimError::Config {
            configuration: config.label.clone(),
            field: "plume.model".into(),
            reason: "the profile is measured on the filament plume".into(),
        });
    };
    let x = source.x + downwind_m;
    let centre_y = source.y + downwind_m * config.drift_per_m();
    let offsets_m: Vec<f64> = (-40..=40).map(|k| k as f64 * PROFILE_SPACING_M).collect();
    let mut hits = vec![0usize; offsets_m.len()];
    let mut queries = 0usize;
    let warm_up = wind.warm_up_s(config) / dt;
    let total = warm_up + duration_s / dt;
    let every = (0.5 / dt).round().max(1.0) as u64;
    let mut ys = Vec::new();
    for step in 0..total.ceil() as u64 {
        wind.step(dt, &mut rng);
        plume.step(&wind, &mut rng);
        if (step as f64) < warm_up || step % every != 0 {
            continue;
        }
        match &mut plume {
            Plume::Filament(f) => f.lateral_positions_at(x, 0.05, &wind, &mut rng, &mut ys),
            Plume::Carried(c) => c.lateral_positions_at(x, 0.05, &mut ys),
            Plume::Straight(_) => {}
        }
        for (k, dy) in offsets_m.iter().enumerate() {
            if plume.concentration(x, centre_y + dy, &wind, &mut rng) > threshold {
                hits[k] += 1;
            }
        }
        queries += 1;
    }
    let n = ys.len().max(1) as f64;
    let mean = ys.iter().sum::<f64>() / n;
    let var = ys.iter().map(|y| (y - mean).powi(2)).sum::<f64>() / (n - 1.0).max(1.0);
    Ok(PlumeProfile {
        downwind_m,
        samples: ys.len(),
        mean_offset_m: mean - source.y,
        lateral_sd_m: var.sqrt(),
        width_m: 4.0 * var.sqrt(),
        threshold,
        binary_width_m: hits
            .iter()
            .map(|&h| h as f64 / queries.max(1) as f64)
            .sum::<f64>()
            * PROFILE_SPACING_M,
        offsets_m,
        time_in_plume: hits
            .iter()
            .map(|&h| h as f64 / queries.max(1) as f64)
            .collect(),
    })
}

/// One robot's odor concentration over a simulated run (the thesis's
/// Figure 1.1: how intermittent the plume is where a robot goes).
#[derive(Debug, Clone)]
pub struct ConcentrationTrace {
    /// The run it was simulated as.
    pub metadata: datasets::RunMetadata,
    /// The robot's readings, (t [s], sensor counts).
    pub readings: Vec<(f64, f64)>,
    /// The configuration's threshold (sensor counts, as the readings; each
    /// robot's own is in the run's baselines), where the run records one.
    pub threshold: Option<f64>,
}

/// Simulates the first run of the sweep's configuration `label` again
/// (the same run `sim runs` writes first) and keeps robot `robot`'s odor
/// readings.
pub fn concentration_trace(
    sweep: &Sweep,
    label: &str,
    robot: u32,
) -> Result<ConcentrationTrace, SimError> {
    let no_runs = || SimError::Config {
        configuration: label.into(),
        field: "runs".into(),
        reason: "the configuration has no runs".into(),
    };
    let first = sweep
        .plan()
        .into_iter()
        .find(|p| sweep.configurations[p.configuration].label == label)
        .ok_or_else(no_runs)?;
    let run = simulate_run(
        &sweep.configurations[first.configuration],
        &sweep.context(&first),
    )?;
    let threshold = match run.metadata.parameters.get("threshold") {
        Some(datasets::ParameterValue::Number(x)) => Some(*x),
        _ => None,
    };
    Ok(ConcentrationTrace {
        readings: run
            .odor
            .iter()
            .filter(|o| o.robot == robot)
            .map(|o| (o.t, o.value))
            .collect(),
        threshold,
        metadata: run.metadata,
    })
}
