//! The calibration table: for 64 equally spaced wind angles, the mean and
//! standard deviation of each normalised sensor value, linearly
//! interpolated in between, with the board's sensor count and estimator
//! options. Stored as versioned TOML (`plumelab.wind/1`); `sensors` and
//! `[estimator]` are written only when they differ from the second board's
//! (6, 0.7 degrees with the prior), so its tables read and write as before.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::board::{
    check_sensors, EstimatorOptions, DEFAULT_SENSORS, TABLE_ANGLES, TABLE_STEP_DEG,
};

/// Format tag of the table file.
pub const FORMAT: &str = "plumelab.wind/1";

/// One board's calibration table.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WindTable {
    /// `plumelab.wind/1`.
    pub format: String,
    /// The board's sensors, n (6 where the file does not say).
    #[serde(skip_serializing_if = "is_default_sensors")]
    pub sensors: usize,
    /// The table angles, degrees: 0, 5.625, ..., 354.375.
    pub angles_deg: Vec<f64>,
    /// Kernel-weighted mean of q_1..q_n at each table angle (n values a row).
    pub mu: Vec<Vec<f64>>,
    /// Kernel-weighted standard deviation of q_1..q_n at each table angle.
    pub sigma: Vec<Vec<f64>>,
    /// Samples the table was fitted from.
    pub samples: usize,
    /// Full turns the recording covered.
    pub turns: f64,
    /// What made it (program and version), for the record.
    pub created_by: String,
    /// How the board's estimator runs (the second board's where the file
    /// does not say).
    #[serde(skip_serializing_if = "EstimatorOptions::is_default")]
    pub estimator: EstimatorOptions,
}

fn is_default_sensors(n: &usize) -> bool {
    *n == DEFAULT_SENSORS
}

fn default_sensors() -> usize {
    DEFAULT_SENSORS
}

/// The file as written, its rows with their place in the text (for errors
/// naming the line).
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct TableFile {
    format: String,
    #[serde(default = "default_sensors")]
    sensors: usize,
    angles_deg: Vec<f64>,
    mu: Vec<toml::Spanned<Vec<f64>>>,
    sigma: Vec<toml::Spanned<Vec<f64>>>,
    samples: usize,
    turns: f64,
    created_by: String,
    #[serde(default)]
    estimator: EstimatorOptions,
}

/// A table file that cannot be read or is not a table.
#[derive(Debug, thiserror::Error)]
pub enum TableError {
    /// The file cannot be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The operating system's error.
        source: std::io::Error,
    },
    /// The file is not a valid table.
    #[error("{path}: {reason}")]
    Invalid {
        /// The file.
        path: PathBuf,
        /// What is wrong with it.
        reason: String,
    },
    /// A row of `mu` or `sigma` does not hold one value per sensor.
    #[error("{path}:{line}: {field}[{row}] has {values} values, the table's board has {sensors} sensors")]
    Row {
        /// The file.
        path: PathBuf,
        /// 1-based line where the row starts.
        line: usize,
        /// `mu` or `sigma`.
        field: &'static str,
        /// 0-based row (table angle) index.
        row: usize,
        /// Values in the row.
        values: usize,
        /// The table's `sensors`.
        sensors: usize,
    },
}

impl WindTable {
    /// A table of the 64 angles from its rows (one value per sensor each),
    /// written by this program, with the second board's estimator.
    pub fn new(mu: Vec<Vec<f64>>, sigma: Vec<Vec<f64>>, samples: usize, turns: f64) -> Self {
        WindTable {
            format: FORMAT.into(),
            sensors: mu.first().map_or(DEFAULT_SENSORS, Vec::len),
            angles_deg: (0..TABLE_ANGLES)
                .map(|k| k as f64 * TABLE_STEP_DEG)
                .collect(),
            mu,
            sigma,
            samples,
            turns,
            created_by: format!("plumelab {}", env!("CARGO_PKG_VERSION")),
            estimator: EstimatorOptions::default(),
        }
    }

    /// The mean and standard deviation of every sensor at `angle_deg`,
    /// linearly interpolated between the two neighbouring table angles.
    pub fn at(&self, angle_deg: f64) -> (Vec<f64>, Vec<f64>) {
        let (k, n, f) = Self::neighbours(angle_deg);
        let lerp = |a: &[f64], b: &[f64]| -> Vec<f64> {
            a.iter().zip(b).map(|(a, b)| a + f * (b - a)).collect()
        };
        (
            lerp(&self.mu[k], &self.mu[n]),
            lerp(&self.sigma[k], &self.sigma[n]),
        )
    }

    /// Sensor `i`'s (0-based) mean and standard deviation at `angle_deg`,
    /// interpolated as [`WindTable::at`] does.
    pub fn at_sensor(&self, angle_deg: f64, i: usize) -> (f64, f64) {
        let (k, n, f) = Self::neighbours(angle_deg);
        let lerp = |rows: &[Vec<f64>]| rows[k][i] + f * (rows[n][i] - rows[k][i]);
        (lerp(&self.mu), lerp(&self.sigma))
    }

    /// The table angles either side of `angle_deg` and the fraction of the
    /// way from the first to the second.
    fn neighbours(angle_deg: f64) -> (usize, usize, f64) {
        let x = angle_deg.rem_euclid(360.0) / TABLE_STEP_DEG;
        let k = (x.floor() as usize).min(TABLE_ANGLES - 1);
        (k, (k + 1) % TABLE_ANGLES, x - k as f64)
    }

    /// Sensor `sensor`'s (0-based) mean share plus `sds` standard
    /// deviations at every table angle, (angle_deg, share), once round the
    /// circle: the first angle is repeated at +360 so that a line through
    /// the points closes.
    pub fn share_curve(&self, sensor: usize, sds: f64) -> Vec<(f64, f64)> {
        (0..=TABLE_ANGLES)
            .map(|k| {
                let j = k % TABLE_ANGLES;
                let turn = if k == TABLE_ANGLES { 360.0 } else { 0.0 };
                (
                    self.angles_deg[j] + turn,
                    self.mu[j][sensor] + sds * self.sigma[j][sensor],
                )
            })
            .collect()
    }

    /// Checks the table's shape and values; `path` names it in errors.
    pub fn validate(&self, path: &Path) -> Result<(), TableError> {
        let bad = |reason: String| {
            Err(TableError::Invalid {
                path: path.to_path_buf(),
                reason,
            })
        };
        if self.format != FORMAT {
            return bad(format!("format is '{}', expected '{FORMAT}'", self.format));
        }
        if let Err(reason) = check_sensors(self.sensors) {
            return bad(format!("sensors: {reason}"));
        }
        if let Err(reason) = self.estimator.validate() {
            return bad(format!("estimator: {reason}"));
        }
        for (name, n) in [
            ("angles_deg", self.angles_deg.len()),
            ("mu", self.mu.len()),
            ("sigma", self.sigma.len()),
        ] {
            if n != TABLE_ANGLES {
                return bad(format!("{name} has {n} entries, expected {TABLE_ANGLES}"));
            }
        }
        for (k, a) in self.angles_deg.iter().enumerate() {
            if (a - k as f64 * TABLE_STEP_DEG).abs() > 1e-9 {
                return bad(format!(
                    "angles_deg[{k}] is {a}, expected {} (64 equally spaced angles from 0)",
                    k as f64 * TABLE_STEP_DEG
                ));
            }
        }
        for (field, rows) in [("mu", &self.mu), ("sigma", &self.sigma)] {
            if let Some(k) = rows.iter().position(|r| r.len() != self.sensors) {
                return bad(format!(
                    "{field}[{k}] has {} values, the table's board has {} sensors",
                    rows[k].len(),
                    self.sensors
                ));
            }
        }
        for k in 0..TABLE_ANGLES {
            for i in 0..self.sensors {
                let (m, s) = (self.mu[k][i], self.sigma[k][i]);
                if !(m.is_finite() && m > 0.0 && m < 1.0) {
                    return bad(format!(
                        "mu[{k}] sensor {}: {m} is not a share in (0, 1)",
                        i + 1
                    ));
                }
                if !(s.is_finite() && s > 0.0) {
                    return bad(format!("sigma[{k}] sensor {}: {s} is not positive", i + 1));
                }
            }
        }
        Ok(())
    }

    /// Reads and checks a table file.
    pub fn read(path: &Path) -> Result<Self, TableError> {
        let text = std::fs::read_to_string(path).map_err(|source| TableError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Self::parse(&text, path)
    }

    /// Parses and checks table text; `path` names it in errors.
    pub fn parse(text: &str, path: &Path) -> Result<Self, TableError> {
        let file: TableFile = toml::from_str(text).map_err(|e| TableError::Invalid {
            path: path.to_path_buf(),
            reason: e.to_string(),
        })?;
        for (field, rows) in [("mu", &file.mu), ("sigma", &file.sigma)] {
            for (row, r) in rows.iter().enumerate() {
                if r.get_ref().len() != file.sensors {
                    return Err(TableError::Row {
                        path: path.to_path_buf(),
                        line: text[..r.span().start.min(text.len())].matches('\n').count() + 1,
                        field,
                        row,
                        values: r.get_ref().len(),
                        sensors: file.sensors,
                    });
                }
            }
        }
        let rows = |rows: Vec<toml::Spanned<Vec<f64>>>| -> Vec<Vec<f64>> {
            rows.into_iter().map(toml::Spanned::into_inner).collect()
        };
        let table = WindTable {
            format: file.format,
            sensors: file.sensors,
            angles_deg: file.angles_deg,
            mu: rows(file.mu),
            sigma: rows(file.sigma),
            samples: file.samples,
            turns: file.turns,
            created_by: file.created_by,
            estimator: file.estimator,
        };
        table.validate(path)?;
        Ok(table)
    }

    /// Writes the table as TOML.
    pub fn write(&self, path: &Path) -> Result<(), TableError> {
        let text = toml::to_string(self).expect("a table is TOML");
        std::fs::write(path, text).map_err(|source| TableError::Io {
            path: path.to_path_buf(),
            source,
        })
    }
}
