//! The calibration table: for 64 equally spaced wind angles, the mean and
//! standard deviation of each normalised sensor value, linearly
//! interpolated in between. Stored as versioned TOML (`plumelab.wind/1`).

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

/// Format tag of the table file.
pub const FORMAT: &str = "plumelab.wind/1";
/// Table angles over the circle (the thesis's 64).
pub const TABLE_ANGLES: usize = 64;
/// Spacing of the table angles, degrees.
pub const TABLE_STEP_DEG: f64 = 360.0 / TABLE_ANGLES as f64;

/// One board's calibration table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WindTable {
    /// `plumelab.wind/1`.
    pub format: String,
    /// The table angles, degrees: 0, 5.625, ..., 354.375.
    pub angles_deg: Vec<f64>,
    /// Kernel-weighted mean of q_1..q_6 at each table angle.
    pub mu: Vec<[f64; 6]>,
    /// Kernel-weighted standard deviation of q_1..q_6 at each table angle.
    pub sigma: Vec<[f64; 6]>,
    /// Samples the table was fitted from.
    pub samples: usize,
    /// Full turns the recording covered.
    pub turns: f64,
    /// What made it (program and version), for the record.
    pub created_by: String,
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
}

impl WindTable {
    /// The mean and standard deviation of every sensor at `angle_deg`,
    /// linearly interpolated between the two neighbouring table angles.
    pub fn at(&self, angle_deg: f64) -> ([f64; 6], [f64; 6]) {
        let x = angle_deg.rem_euclid(360.0) / TABLE_STEP_DEG;
        let k = (x.floor() as usize).min(TABLE_ANGLES - 1);
        let f = x - k as f64;
        let n = (k + 1) % TABLE_ANGLES;
        let lerp = |a: &[f64; 6], b: &[f64; 6]| std::array::from_fn(|i| a[i] + f * (b[i] - a[i]));
        (
            lerp(&self.mu[k], &self.mu[n]),
            lerp(&self.sigma[k], &self.sigma[n]),
        )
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
        for k in 0..TABLE_ANGLES {
            for i in 0..6 {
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
        let table: WindTable = toml::from_str(text).map_err(|e| TableError::Invalid {
            path: path.to_path_buf(),
            reason: e.to_string(),
        })?;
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
