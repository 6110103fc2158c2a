//! The synthetic scan: the tunnel's traversing system (2.1.6) sampling a
//! simulated plume and wind point by point, as the lab scanned the real
//! ones for Figures 2.10 and 2.11, so that a fit has a known answer.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

use super::{Scan, ScanMetadata, ScanPoint, ScanQuantity, ScanSource};
use crate::config::{SimConfig, WindFieldConfig};
use crate::error::SimError;
use crate::odor_sensor::OdorSensor;
use crate::plume::Plume;
use crate::wind::WindField;

/// One axis of a scan grid: `from`, `from + step`, ... up to `to`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GridAxis {
    /// The first line, metres.
    pub from_m: f64,
    /// The last line at most, metres.
    pub to_m: f64,
    /// Between lines, metres.
    pub step_m: f64,
}

impl GridAxis {
    /// The lines, rounded to the micrometre (a scan's coordinates as the
    /// traversing system's controller would print them).
    pub fn lines(&self) -> Vec<f64> {
        let n = ((self.to_m - self.from_m) / self.step_m + 1e-9)
            .floor()
            .max(0.0) as usize;
        (0..=n)
            .map(|k| ((self.from_m + k as f64 * self.step_m) * 1e6).round() / 1e6)
            .collect()
    }

    fn check(&self, field: &str, config: &SimConfig) -> Result<(), SimError> {
        let ok = [self.from_m, self.to_m, self.step_m]
            .iter()
            .all(|v| v.is_finite())
            && self.step_m > 0.0
            && self.to_m >= self.from_m;
        if ok {
            Ok(())
        } else {
            Err(SimError::Config {
                configuration: config.label.clone(),
                field: format!("scan {field}"),
                reason: format!(
                    "needs from <= to and a positive step, got {}:{}:{}",
                    self.from_m, self.to_m, self.step_m
                ),
            })
        }
    }
}

/// A scan grid: x lines crossed with y lines.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScanGrid {
    /// Along the tunnel.
    pub x: GridAxis,
    /// Across it.
    pub y: GridAxis,
}

impl ScanGrid {
    /// The thesis's grid for `step_x` by `step_y` over the `span_m` metres
    /// downwind of the source (Figures 2.10, 2.11: "over 11 m"), across
    /// the whole floor, half a step in from the walls.
    pub fn thesis(config: &SimConfig, step_x: f64, step_y: f64, span_m: f64) -> Self {
        let x0 = config.source.x_m;
        let x1 = (x0 + span_m).min(config.arena.length_m - step_x / 2.0);
        ScanGrid {
            x: GridAxis {
                from_m: x0 + step_x,
                to_m: x1,
                step_m: step_x,
            },
            y: GridAxis {
                from_m: step_y / 2.0,
                to_m: config.arena.width_m - step_y / 2.0,
                step_m: step_y,
            },
        }
    }

    /// The points in the traversing system's order: x line by x line, each
    /// crossed back and forth (a serpentine, so the sensor's lag leans the
    /// profile one way on one line and the other way on the next).
    pub fn points(&self) -> Vec<(f64, f64)> {
        let ys = self.y.lines();
        let mut out = Vec::new();
        for (i, x) in self.x.lines().into_iter().enumerate() {
            let forward = ys.iter().map(move |&y| (x, y));
            if i % 2 == 0 {
                out.extend(forward);
            } else {
                out.extend(forward.rev());
            }
        }
        out
    }
}

/// How the traversing system samples (defaults: the thesis's, 2.1.7).
#[derive(Debug, Clone, PartialEq)]
pub struct ScanPlan {
    /// The odor sensor's grid (30 x 5 cm over 11 m).
    pub odor_grid: ScanGrid,
    /// Seconds of readings averaged per odor point (about 20).
    pub averaging_s: f64,
    /// Seconds the probe waits at a point before its readings count (0:
    /// none, the sensor's lag carries the last point's odor in).
    pub settle_s: f64,
    /// The hot-wire anemometer's grid (20 cm), `None`: no wind scan.
    pub wind_grid: Option<ScanGrid>,
    /// Readings averaged per wind point (25).
    pub wind_readings: u32,
    /// Seconds between two wind readings.
    pub wind_reading_interval_s: f64,
    /// The anemometer's noise per reading, m/s.
    pub anemometer_sd_m_s: f64,
    /// Also record the wind's direction at each wind point (a
    /// two-component probe; the thesis's hot wire measured speed only).
    pub wind_direction: bool,
    /// Seed of the plume, the wind and the sensors' noise.
    pub seed: u64,
}

impl ScanPlan {
    /// The thesis's sampling of `config`'s tunnel: odor on 30 x 5 cm, wind
    /// on 20 x 20 cm, over 11 m downwind of the source.
    pub fn thesis(config: &SimConfig, seed: u64) -> Self {
        ScanPlan {
            odor_grid: ScanGrid::thesis(config, 0.3, 0.05, 11.0),
            averaging_s: 20.0,
            settle_s: 0.0,
            wind_grid: Some(ScanGrid::thesis(config, 0.2, 0.2, 11.0)),
            wind_readings: 25,
            wind_reading_interval_s: 0.2,
            anemometer_sd_m_s: 0.02,
            wind_direction: false,
            seed,
        }
    }

    fn check(&self, config: &SimConfig) -> Result<(), SimError> {
        let bad = |field: &str, reason: String| SimError::Config {
            configuration: config.label.clone(),
            field: format!("scan {field}"),
            reason,
        };
        self.odor_grid.x.check("odor grid x", config)?;
        self.odor_grid.y.check("odor grid y", config)?;
        if let Some(grid) = &self.wind_grid {
            grid.x.check("wind grid x", config)?;
            grid.y.check("wind grid y", config)?;
        }
        for (field, v) in [
            ("averaging_s", self.averaging_s),
            ("wind_reading_interval_s", self.wind_reading_interval_s),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(bad(field, format!("must be positive, got {v}")));
            }
        }
        for (field, v) in [
            ("settle_s", self.settle_s),
            ("anemometer_sd_m_s", self.anemometer_sd_m_s),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(bad(field, format!("must be zero or positive, got {v}")));
            }
        }
        if self.wind_readings == 0 {
            return Err(bad("wind_readings", "must be at least 1".into()));
        }
        let grids = std::iter::once(&self.odor_grid).chain(self.wind_grid.as_ref());
        for grid in grids {
            for (x, y) in grid.points() {
                if !(0.0..=config.arena.length_m).contains(&x)
                    || !(0.0..=config.arena.width_m).contains(&y)
                {
                    return Err(bad(
                        "grid",
                        format!(
                            "point ({x}, {y}) is outside the {} x {} m arena",
                            config.arena.length_m, config.arena.width_m
                        ),
                    ));
                }
            }
        }
        Ok(())
    }
}

/// Scans `config`'s simulated tunnel as `plan` says: the wind first (the
/// anemometer on its grid, the field stepped between readings), then the
/// odor, the plume warmed up and stepped on while the probe moves from
/// point to point, each point the mean of its readings (sensor lag and
/// noise as the robots' odor board, [`OdorSensor`]), with their sd and
/// count. The scan's metadata records the source, the wind's speed, the
/// arena, the obstacles and the sampling; `other` the configuration's
/// label and plume (the known answer; the fit never reads it).
pub fn synthetic_scan(config: &SimConfig, plan: &ScanPlan) -> Result<Scan, SimError> {
    synthetic_scan_along(config, plan, &plan.odor_grid.points())
}

/// [`synthetic_scan`] with the odor probe visiting `odor_path`'s points
/// (x, y) in their order instead of `plan`'s odor grid: any spacing, such
/// as a measured scan's own points (`tunnel compare`).
pub fn synthetic_scan_along(
    config: &SimConfig,
    plan: &ScanPlan,
    odor_path: &[(f64, f64)],
) -> Result<Scan, SimError> {
    config.validate()?;
    plan.check(config)?;
    if let Some(&(x, y)) = odor_path.iter().find(|(x, y)| {
        !(0.0..=config.arena.length_m).contains(x) || !(0.0..=config.arena.width_m).contains(y)
    }) {
        return Err(SimError::Config {
            configuration: config.label.clone(),
            field: "scan odor path".into(),
            reason: format!(
                "point ({x}, {y}) is outside the {} x {} m arena",
                config.arena.length_m, config.arena.width_m
            ),
        });
    }
    let dt = config.dt_s;
    let mut rng = ChaCha8Rng::seed_from_u64(plan.seed);
    let mut points = Vec::new();
    if let Some(grid) = &plan.wind_grid {
        let mut wind = WindField::from_config(config, &mut rng)?;
        let steps = (plan.wind_reading_interval_s / dt).round().max(1.0) as u64;
        for (x, y) in grid.points() {
            let (mut speeds, mut directions) = (Vec::new(), Vec::new());
            for _ in 0..plan.wind_readings {
                for _ in 0..steps {
                    wind.step(dt, &mut rng);
                }
                let v = wind.air_at(x, y).velocity;
                let n: f64 = StandardNormal.sample(&mut rng);
                speeds.push(v[0].hypot(v[1]) + plan.anemometer_sd_m_s * n);
                directions.push(v[1].atan2(v[0]));
            }
            points.push(mean_point(x, y, ScanQuantity::WindSpeed, &speeds));
            if plan.wind_direction {
                points.push(mean_point(x, y, ScanQuantity::WindDirection, &directions));
            }
        }
    }
    let mut wind = WindField::from_config(config, &mut rng)?;
    let mut plume = Plume::from_config(config);
    let sensor = OdorSensor::new(&config.odor_sensor, plume.default_threshold(), dt);
    for _ in 0..(wind.warm_up_s(config) / dt).ceil() as u64 {
        wind.step(dt, &mut rng);
        plume.step(&wind, &mut rng);
    }
    let settle = (plan.settle_s / dt).round() as u64;
    let averaging = (plan.averaging_s / dt).round().max(1.0) as u64;
    let mut response = 0.0;
    let mut readings = Vec::with_capacity(averaging as usize);
    for &(x, y) in odor_path {
        readings.clear();
        for k in 0..settle + averaging {
            wind.step(dt, &mut rng);
            plume.step(&wind, &mut rng);
            let c = plume.concentration(x, y, &wind, &mut rng);
            sensor.respond(&mut response, c);
            if k >= settle {
                readings.push(sensor.reading(response, &mut rng));
            }
        }
        points.push(mean_point(x, y, ScanQuantity::Odor, &readings));
    }
    Ok(Scan {
        metadata: metadata(config, plan),
        points,
    })
}

/// A scan point: the mean of `readings`, their sd and count.
fn mean_point(x: f64, y: f64, quantity: ScanQuantity, readings: &[f64]) -> ScanPoint {
    let n = readings.len() as f64;
    let mean = readings.iter().sum::<f64>() / n;
    let var = readings.iter().map(|r| (r - mean).powi(2)).sum::<f64>() / (n - 1.0).max(1.0);
    ScanPoint {
        x_m: x,
        y_m: y,
        z_m: 0.0,
        quantity,
        value: mean,
        sd: Some(var.sqrt()),
        n: Some(readings.len() as u32),
    }
}

fn metadata(config: &SimConfig, plan: &ScanPlan) -> ScanMetadata {
    let source = config.source_disc();
    let mut other = std::collections::BTreeMap::new();
    other.insert("configuration".into(), config.label.clone());
    other.insert("seed".into(), plan.seed.to_string());
    other.insert("source_radius_m".into(), source.radius_m.to_string());
    other.insert("dt_s".into(), config.dt_s.to_string());
    other.insert(
        "simulated_plume".into(),
        serde_json::to_string(&config.plume).unwrap_or_default(),
    );
    other.insert(
        "simulated_wind_drift_per_m".into(),
        config.wind.drift_per_m.to_string(),
    );
    other.insert(super::SETTLE_KEY.into(), plan.settle_s.to_string());
    // The board's response, which the fit models (`ScanBoard`).
    other.insert(
        super::SENSOR_RISE_KEY.into(),
        config.odor_sensor.rise_t90_s.to_string(),
    );
    other.insert(
        super::SENSOR_RECOVERY_KEY.into(),
        config.odor_sensor.recovery_t90_s.to_string(),
    );
    if plan.wind_grid.is_some() {
        other.insert(
            "wind_readings_per_point".into(),
            plan.wind_readings.to_string(),
        );
    }
    ScanMetadata {
        date: None,
        sensor: Some("simulated odor board (MiCS-5521) and hot-wire anemometer".into()),
        averaging_s: Some(plan.averaging_s),
        samples_per_point: Some((plan.averaging_s / config.dt_s).round() as u32),
        source: Some(ScanSource {
            x_m: source.x,
            y_m: source.y,
            z_m: 0.0,
        }),
        flow: Some(match &config.wind.field {
            WindFieldConfig::Uniform => "uniform".to_string(),
            WindFieldConfig::AroundObstacles => "around-obstacles".to_string(),
            WindFieldConfig::File(file) => format!("from {}", file.from.display()),
        }),
        wind_speed_m_s: Some(config.wind.speed_m_s),
        arena: Some((config.arena.length_m, config.arena.width_m)),
        obstacles: config.obstacles.clone(),
        other,
    }
}
