//! The scan's odor probe as the fit models it: the odor board that took
//! the scan, point after point along the traversing system's path, each
//! point's readings averaged over its dwell, so that the fit compares the
//! scan with what that board would have averaged in the model's plume.
//!
//! # Why the mean plume does not suffice, and what is added to it
//! The board's response rises ten times faster than it recovers
//! ([`crate::OdorSensor`]: t90 0.1 s up, 1 s down). A first-order lag that
//! rises and recovers alike is linear: its time average is the average of
//! its input, so the mean plume predicts its mean reading exactly. One that
//! rises faster than it recovers is not: it climbs onto each passing
//! filament and falls off it slowly, so its average over a fluctuating
//! concentration sits above the average concentration (with a constant
//! response level it would be the concentration's a/(a+b)-expectile, a and
//! b the rise and recovery rates: a quantile-like statistic, not the mean).
//! How far above depends on how the concentration fluctuates at the point
//! (intermittent at the plume's edges, nearly steady on its centre line),
//! which the mean plume does not carry: the fluctuating concentration is
//! needed. It is the filament model's own, so it follows from the same
//! parameters: the board's excess over the mean, its rectification, is
//! taken from a simulation of the filament plume at the scan's points with
//! a fixed seed (deterministic), the mean itself from the closed form
//! ([`super::MeanPlume`]). Taking only the excess from the simulation (the
//! board's average less the average of the very concentration it read, a
//! control variate) leaves the simulation's sampling noise out of the mean,
//! where it would be as large as the scan's own.
//!
//! The excess is homogeneous of degree one in the concentration's scale
//! (the lag is piecewise linear), so it scales with `particles` exactly;
//! its shape is recomputed at the fit's optimum and the fit repeated until
//! it no longer moves ([`super::fit_plume`]).
//!
//! The board's counts: a reading is rounded to a whole count, but under
//! the board's noise (2 counts) the rounding's mean effect is below 1e-30
//! counts (a normal's characteristic function at 2 pi), so the model leaves
//! it out.
//!
//! # The path
//! The probe moves from point to point in the scan's order (the file's),
//! the board's response carried from the last point into the next; of its
//! readings at a point the first `settle_s` are dropped and the rest
//! averaged. The carried response relaxes to the new point's level at the
//! rise's rate going up and the recovery's going down, so a point read
//! after a higher one reads high by the difference times the mean of that
//! relaxation over the averaged readings.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use super::mean_field::MeanPlume;
use super::ScanMetadata;
use crate::config::{PlumeConfig, SimConfig};
use crate::plume::Plume;
use crate::wind::WindField;

/// Scan metadata keys of the board's response (seconds to 90 % of a step
/// rising and falling; `plumelab sim scan` writes them).
pub const SENSOR_RISE_KEY: &str = "sensor_rise_t90_s";
/// See [`SENSOR_RISE_KEY`].
pub const SENSOR_RECOVERY_KEY: &str = "sensor_recovery_t90_s";
/// Seconds the probe waits at a point before its readings count.
pub const SETTLE_KEY: &str = "settle_s";

/// The name a scan's `sensor` gives the robots' odor board (2.1.3).
const BOARD_NAME: &str = "MiCS-5521";

/// The simulation of the rectification runs this many times a point's
/// dwell (its sampling noise falls as the root).
const RECTIFICATION_DWELLS: f64 = 4.0;

/// Seed of the rectification's simulation.
const RECTIFICATION_SEED: u64 = 0x0b0a_7d5c_a11;

/// The probe of a scan as the fit models it.
#[derive(Debug, Clone, PartialEq)]
pub struct ScanBoard {
    /// Seconds to 90 % of a step up.
    pub rise_t90_s: f64,
    /// Seconds to 90 % of a step down.
    pub recovery_t90_s: f64,
    /// Seconds between two readings.
    pub reading_interval_s: f64,
    /// Readings dropped at a point before the averaged ones.
    pub settle_readings: u64,
    /// Readings averaged at a point.
    pub averaged_readings: u64,
}

impl ScanBoard {
    /// The board `metadata` names (`sensor` naming the odor board,
    /// MiCS-5521, with its response from the `sensor_*_t90_s` keys, the
    /// shipped board's where absent) sampling as it says (`averaging_s`,
    /// `samples_per_point`, `settle_s`); `Err` says why there is none (the
    /// fit then takes the reading as linear and instantaneous).
    pub fn of_scan(metadata: &ScanMetadata) -> Result<Self, String> {
        let sensor = metadata.sensor.as_deref().unwrap_or("");
        if !sensor
            .to_ascii_lowercase()
            .contains(&BOARD_NAME.to_ascii_lowercase())
        {
            return Err(format!(
                "the scan's sensor ({}) is not the odor board ({BOARD_NAME}): its response is \
                 unknown, so the fit takes the reading as linear and instantaneous in the \
                 concentration (a board slower to recover than to rise reads high in an \
                 intermittent plume, and the fitted particles with it)",
                if sensor.is_empty() {
                    "not given"
                } else {
                    sensor
                }
            ));
        }
        let number = |key: &str| -> Result<Option<f64>, String> {
            match metadata.other.get(key) {
                None => Ok(None),
                Some(v) => v
                    .parse::<f64>()
                    .ok()
                    .filter(|v| v.is_finite() && *v >= 0.0)
                    .map(Some)
                    .ok_or_else(|| format!("{key}: '{v}' is not a time in seconds")),
            }
        };
        let shipped = crate::config::OdorSensorConfig::default();
        let averaging_s = metadata.averaging_s.ok_or_else(|| {
            "the scan's metadata gives no averaging_s: the board's dwell at a point is unknown, \
             so the fit takes the reading as linear and instantaneous"
                .to_string()
        })?;
        let samples = metadata.samples_per_point.map_or(1.0, f64::from).max(1.0);
        let interval = averaging_s / samples;
        let settle = number(SETTLE_KEY)?.unwrap_or(0.0);
        Ok(ScanBoard {
            rise_t90_s: number(SENSOR_RISE_KEY)?.unwrap_or(shipped.rise_t90_s),
            recovery_t90_s: number(SENSOR_RECOVERY_KEY)?.unwrap_or(shipped.recovery_t90_s),
            reading_interval_s: interval,
            settle_readings: (settle / interval).round() as u64,
            averaged_readings: samples as u64,
        })
    }

    /// Its words for a report.
    pub fn describe(&self) -> String {
        format!(
            "the odor board ({BOARD_NAME}: t90 {} s rising, {} s recovering), {} readings {} s \
             apart averaged a point after {} dropped, along the scan's path",
            self.rise_t90_s,
            self.recovery_t90_s,
            self.averaged_readings,
            self.reading_interval_s,
            self.settle_readings
        )
    }

    /// The response's first-order step towards its target per `dt`.
    fn per_step(t90: f64, dt: f64) -> f64 {
        if t90 > 0.0 {
            1.0 - (-dt * std::f64::consts::LN_10 / t90).exp()
        } else {
            1.0
        }
    }

    /// The mean, over a point's averaged readings, of what is left of the
    /// response's distance to the point's level (1 at arrival).
    fn carried_fraction(&self, t90: f64) -> f64 {
        let keep = 1.0 - Self::per_step(t90, self.reading_interval_s);
        let n = self.averaged_readings as f64;
        // sum over k = s+1 ..= s+n of keep^k, over n.
        let first = keep.powf(self.settle_readings as f64 + 1.0);
        if keep >= 1.0 - 1e-15 {
            return first;
        }
        first * (1.0 - keep.powf(n)) / (1.0 - keep) / n
    }

    /// The board's mean reading above its baseline at each point of the
    /// path, given each point's settled mean level above the baseline: the
    /// level, plus the difference the last point's level carries in (the
    /// probe starts in fresh air).
    pub fn along_path(&self, levels: &[f64]) -> Vec<f64> {
        let (up, down) = (
            self.carried_fraction(self.rise_t90_s),
            self.carried_fraction(self.recovery_t90_s),
        );
        let mut before = 0.0;
        levels
            .iter()
            .map(|&level| {
                let f = if level > before { up } else { down };
                let reading = level + (before - level) * f;
                before = level;
                reading
            })
            .collect()
    }

    /// The board's rectification at each of `points` (x, y) in the plume
    /// `plume` read with `gain` counts per unit: its settled mean response
    /// less `gain` times the mean concentration it answered, from the
    /// filament plume simulated at all points at once for a few dwells
    /// (see the module's docs).
    pub fn rectification(&self, plume: &MeanPlume, gain: f64, points: &[[f64; 2]]) -> Vec<f64> {
        let config = simulated_tunnel(plume, points);
        let dt = config.dt_s;
        let mut rng = ChaCha8Rng::seed_from_u64(RECTIFICATION_SEED);
        let mut wind = match WindField::from_config(&config, &mut rng) {
            Ok(w) => w,
            Err(_) => return vec![0.0; points.len()],
        };
        let mut filaments = Plume::from_config(&config);
        for _ in 0..(wind.warm_up_s(&config) / dt).ceil() as u64 {
            wind.step(dt, &mut rng);
            filaments.step(&wind, &mut rng);
        }
        let (rise, recovery) = (
            Self::per_step(self.rise_t90_s, dt),
            Self::per_step(self.recovery_t90_s, dt),
        );
        let dwell = self.averaged_readings as f64 * self.reading_interval_s;
        let steps = ((RECTIFICATION_DWELLS * dwell).max(20.0) / dt).round() as u64;
        // Each point's response starts settled at its mean level.
        let mut response: Vec<f64> = points
            .iter()
            .map(|p| gain * plume.concentration(p[0], p[1]))
            .collect();
        let mut excess = vec![0.0; points.len()];
        for _ in 0..steps {
            wind.step(dt, &mut rng);
            filaments.step(&wind, &mut rng);
            for (k, p) in points.iter().enumerate() {
                let target = gain * filaments.concentration(p[0], p[1], &wind, &mut rng);
                let r = &mut response[k];
                let rate = if target > *r { rise } else { recovery };
                *r += rate * (target - *r);
                excess[k] += *r - target;
            }
        }
        excess.iter().map(|e| e / steps as f64).collect()
    }
}

/// A tunnel whose filament plume is `plume`'s, in its uniform wind along x,
/// long and wide enough for `points`.
fn simulated_tunnel(plume: &MeanPlume, points: &[[f64; 2]]) -> SimConfig {
    let mut config: SimConfig = toml::from_str(
        "label = \"scan fit\"\nalgorithm = { kind = \"casting\", beta_deg = 10.0, d_lost_m = 0.5 }",
    )
    .expect("the fit's tunnel is a configuration");
    let far = points.iter().fold(plume.source_xy[0], |m, p| m.max(p[0]));
    let wide = points.iter().fold(plume.source_xy[1], |m, p| m.max(p[1]));
    config.arena.length_m = far + 1.0;
    config.arena.width_m = wide + 1.0;
    config.source.x_m = plume.source_xy[0];
    config.source.y_m = Some(plume.source_xy[1]);
    config.source.radius_m = plume.source_radius_m;
    config.wind.speed_m_s = plume.wind_speed_m_s;
    config.dt_s = plume.dt_s;
    config.plume = PlumeConfig::Filament {
        rate_hz: plume.rate_hz,
        initial_width_m: plume.initial_width_m,
        sigma_p_m_s: plume.sigma_p_m_s.abs(),
        gamma_m2_s: plume.gamma_m2_s.max(0.0),
        particles: plume.particles,
        drift_per_m: plume.drift_per_m,
    };
    config
}
