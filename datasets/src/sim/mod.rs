//! The wind-tunnel simulator: filament or straight plumes, Khepera III or
//! point robots, and the thesis's plume-tracking algorithms, writing runs in
//! the run-log format.
//!
//! ```
//! use datasets::sim::{simulate_run, RunContext, SimConfig};
//! use datasets::OutcomeKind;
//!
//! let config: SimConfig = toml::from_str(r#"
//!     label = "surge-spiral"
//!     algorithm = { kind = "surge-spiral", d_gap_m = 0.222, d_lost_m = 0.614 }
//!     plume = { model = "straight" }
//! "#).unwrap();
//! let ctx = RunContext {
//!     run_id: "example-001".into(),
//!     campaign: "docs".into(),
//!     seed: 7,
//!     start_time: chrono::DateTime::UNIX_EPOCH,
//! };
//! let run = simulate_run(&config, &ctx).unwrap();
//! assert_eq!(run.metadata.outcome.kind, OutcomeKind::Success);
//! assert_eq!(run, simulate_run(&config, &ctx).unwrap()); // seeded: same run
//! ```
//!
//! - [`config`]: what a configuration is made of (TOML), with the thesis's defaults.
//! - [`plume`]: the filament plume (and why its queries are fast) and the straight plume.
//! - [`wind`]: the wind field and the wind-direction sensor.
//! - [`robot`]: Khepera III and point kinematics.
//! - [`algorithms`]: casting, surge-spiral, surge-cast.
//! - [`simulate_run`]: one run; [`sweep`]: many, in parallel, to run files.
//! - [`plume_profile`]: the filament plume's cross-wind profile, to check its width.

pub mod algorithms;
pub mod config;
mod engine;
pub mod plume;
pub mod robot;
pub mod sweep;
pub mod wind;

use std::path::{Path, PathBuf};

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

pub use config::SimConfig;
pub use engine::{simulate_run, RunContext};
pub use sweep::{run_seed, run_sweep, PlannedRun, Sweep, SweepSummary};

use crate::runlog::RunWriteError;

#[derive(Debug, thiserror::Error)]
pub enum SimError {
    #[error("configuration '{configuration}': {field}: {reason}")]
    Config {
        configuration: String,
        field: String,
        reason: String,
    },
    #[error("{}{reason}", path.as_ref().map(|p| format!("{}: ", p.display())).unwrap_or_default())]
    Sweep {
        path: Option<PathBuf>,
        reason: String,
    },
    #[error("{path}: {source}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error(transparent)]
    Write(#[from] RunWriteError),
}

impl SimError {
    fn in_file(self, file: &Path) -> Self {
        match self {
            SimError::Sweep { path: None, reason } => SimError::Sweep {
                path: Some(file.to_path_buf()),
                reason,
            },
            SimError::Config {
                configuration,
                field,
                reason,
            } => SimError::Sweep {
                path: Some(file.to_path_buf()),
                reason: format!("configuration '{configuration}': {field}: {reason}"),
            },
            other => other,
        }
    }
}

const PROFILE_SPACING_M: f64 = 0.02;

/// The filament plume's cross-wind profile at one distance downwind.
#[derive(Debug, Clone, serde::Serialize)]
pub struct PlumeProfile {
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
    /// Fraction of time the concentration is above `threshold`, at lateral
    /// offsets `offsets_m` from the plume's centre line.
    pub threshold: f64,
    pub offsets_m: Vec<f64>,
    /// Width of the binary plume: the time in plume integrated across the
    /// section (a band this wide, always in plume, holds as much).
    pub binary_width_m: f64,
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
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let dt = config.dt_s;
    let source = config.plume_source();
    let mut wind = wind::WindField::new(&config.wind, &mut rng);
    let mut plume = plume::Plume::new(&config.plume, source, dt, config.arena.length_m);
    let threshold = plume.threshold(config.odor_sensor.threshold);
    let plume::Plume::Filament(_) = &plume else {
        return Err(SimError::Config {
            configuration: config.label.clone(),
            field: "plume.model".into(),
            reason: "the profile is measured on the filament plume".into(),
        });
    };
    let x = source.x + downwind_m;
    let centre_y = source.y + downwind_m * config.wind.drift_per_m;
    let offsets_m: Vec<f64> = (-40..=40).map(|k| k as f64 * PROFILE_SPACING_M).collect();
    let mut hits = vec![0usize; offsets_m.len()];
    let mut queries = 0usize;
    let warm_up = config.warm_up_s() / dt;
    let total = warm_up + duration_s / dt;
    let every = (0.5 / dt).round().max(1.0) as u64;
    let mut ys = Vec::new();
    for step in 0..total.ceil() as u64 {
        wind.step(dt, &mut rng);
        plume.step(&wind, &mut rng);
        if (step as f64) < warm_up || step % every != 0 {
            continue;
        }
        if let plume::Plume::Filament(f) = &mut plume {
            f.lateral_positions_at(x, 0.05, &wind, &mut rng, &mut ys);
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
