//! Wind-board recordings: CSV `t,s1,...,sN[,angle_deg]`, read
//! ([`WindBoardRecording`]) and written ([`write_wind_board_recording`]) here only;
//! and a recording's estimates, CSV `t,angle_deg,confidence`
//! ([`write_estimates`]).
//!
//! Time in seconds, the board's N raw sensor values (any positive unit;
//! N from 3 to 8, the header says how many: 6 on the thesis's second
//! board, 4 on its first), and the wind angle relative to the robot where
//! it is known (degrees, the direction the wind comes from,
//! counter-clockwise from the robot's forward axis, any range). Lines
//! starting with `#` are comments, but for one `# board: resolution_deg=R
//! prior=on|off` before the header that states how the board's estimator
//! runs (without it, the second board's: 0.7 degrees, with the prior);
//! blank lines are skipped; the header names the columns in this order.

use std::io::Write as _;
use std::path::{Path, PathBuf};

use super::board::{check_sensors, EstimatorOptions, MAX_SENSORS, MIN_SENSORS};

/// The comment that states a recording's estimator options.
const BOARD_LINE: &str = "# board:";

/// A recording as read from its file.
#[derive(Debug, Clone, PartialEq)]
pub struct WindBoardRecording {
    /// Where it came from (named in errors).
    pub path: PathBuf,
    /// Sample times, seconds.
    pub t: Vec<f64>,
    /// The board's sensors (the header's `s1..sN`).
    pub sensors: usize,
    /// How the board's estimator runs (its `# board:` line, or the second board's).
    pub estimator: EstimatorOptions,
    /// The raw sensor values of each sample, `sensors` of them.
    pub raw: Vec<Vec<f64>>,
    /// The known wind angle of each sample (degrees), if the file has it.
    pub angle_deg: Option<Vec<f64>>,
    /// The file line of each sample (1-based), for messages.
    pub lines: Vec<usize>,
}

/// One sample of a recording with its known wind angle.
#[derive(Debug, Clone, PartialEq)]
pub struct BoardSample {
    /// Seconds from the start.
    pub t: f64,
    /// The raw readings, one per sensor (any positive unit).
    pub raw: Vec<f64>,
    /// The wind angle relative to the robot, degrees.
    pub angle_deg: f64,
}

/// Writes samples as a recording with its angles (`t,s1..sN,angle_deg`;
/// milliseconds, three decimals of the readings, four of the angle),
/// `comment` as its first line (after `# `), then the `# board:` line
/// when `estimator` is not the second board's. Refuses samples whose
/// sensor counts differ or lie outside 3..=8.
pub fn write_wind_board_recording(
    path: &Path,
    comment: &str,
    estimator: EstimatorOptions,
    samples: &[BoardSample],
) -> Result<(), RecordingError> {
    let refuse = |reason: String| RecordingError::Board {
        path: path.to_path_buf(),
        reason,
    };
    let sensors = samples
        .first()
        .map_or(super::board::DEFAULT_SENSORS, |s| s.raw.len());
    check_sensors(sensors).map_err(refuse)?;
    if let Some(k) = samples.iter().position(|s| s.raw.len() != sensors) {
        return Err(refuse(format!(
            "sample {} has {} sensor values, the first {sensors}",
            k + 1,
            samples[k].raw.len()
        )));
    }
    estimator.validate().map_err(refuse)?;
    let failed = |source| RecordingError::Write {
        path: path.to_path_buf(),
        source,
    };
    let file = std::fs::File::create(path).map_err(failed)?;
    let mut w = std::io::BufWriter::new(file);
    let mut write = || -> std::io::Result<()> {
        writeln!(w, "# {comment}")?;
        if !estimator.is_default() {
            writeln!(w, "{}", board_line(&estimator))?;
        }
        write!(w, "t")?;
        for i in 1..=sensors {
            write!(w, ",s{i}")?;
        }
        writeln!(w, ",angle_deg")?;
        for s in samples {
            write!(w, "{:.3}", s.t)?;
            for v in &s.raw {
                write!(w, ",{v:.3}")?;
            }
            writeln!(w, ",{:.4}", s.angle_deg)?;
        }
        w.flush()
    };
    write().map_err(failed)
}

/// A recording that cannot be read or written, located in its file.
#[derive(Debug, thiserror::Error)]
pub enum RecordingError {
    /// The file cannot be read.
    #[error("cannot read {path}: {source}")]
    Read {
        /// The file.
        path: PathBuf,
        /// The operating system's error.
        source: std::io::Error,
    },
    /// The file cannot be written.
    #[error("cannot write {path}: {source}")]
    Write {
        /// The file.
        path: PathBuf,
        /// The operating system's error.
        source: std::io::Error,
    },
    /// A line is not what the format says.
    #[error("{path}:{line}: {reason}")]
    Line {
        /// The file.
        path: PathBuf,
        /// 1-based line number.
        line: usize,
        /// What is wrong there.
        reason: String,
    },
    /// The file holds no sample.
    #[error(
        "{path}: no samples (expected a header `t,s1,...,sN[,angle_deg]`, N from 3 to 8, and data lines)"
    )]
    Empty {
        /// The file.
        path: PathBuf,
    },
    /// Samples that do not make one board's recording (sensor counts, options).
    #[error("{path}: {reason}")]
    Board {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
}

/// The `# board:` line of `estimator`.
fn board_line(estimator: &EstimatorOptions) -> String {
    format!(
        "{BOARD_LINE} resolution_deg={} prior={}",
        estimator.resolution_deg,
        if estimator.prior { "on" } else { "off" }
    )
}

/// Parses the rest of a `# board:` line (`key=value` pairs).
fn parse_board_line(rest: &str) -> Result<EstimatorOptions, String> {
    let mut options = EstimatorOptions::default();
    for pair in rest.split([' ', ',']).filter(|p| !p.is_empty()) {
        let Some((key, value)) = pair.split_once('=') else {
            return Err(format!("'{pair}' is not key=value"));
        };
        match key {
            "resolution_deg" => {
                options.resolution_deg = value
                    .parse()
                    .map_err(|_| format!("resolution_deg '{value}' is not a number"))?;
            }
            "prior" => {
                options.prior = match value {
                    "on" | "true" => true,
                    "off" | "false" => false,
                    _ => return Err(format!("prior '{value}' is not on or off")),
                };
            }
            _ => {
                return Err(format!(
                    "unknown key '{key}' (the board line holds resolution_deg and prior)"
                ))
            }
        }
    }
    options.validate()?;
    Ok(options)
}

/// The sensors a header names (`t,s1,...,sN[,angle_deg]`) and whether it
/// has the angle column; `None` if it is not such a header.
fn header_sensors(names: &[String]) -> Option<(usize, bool)> {
    let with_angle = names.last().is_some_and(|n| n == "angle_deg");
    let sensors = names.len().checked_sub(1 + usize::from(with_angle))?;
    let named = names.first().is_some_and(|n| n == "t")
        && (1..=sensors).all(|i| names[i] == format!("s{i}"));
    named.then_some((sensors, with_angle))
}

impl WindBoardRecording {
    /// Reads a recording file.
    pub fn read(path: &Path) -> Result<Self, RecordingError> {
        let text = std::fs::read_to_string(path).map_err(|source| RecordingError::Read {
            path: path.to_path_buf(),
            source,
        })?;
        Self::parse(&text, path)
    }

    /// Parses recording text; `path` names it in errors.
    pub fn parse(text: &str, path: &Path) -> Result<Self, RecordingError> {
        let mut rec = WindBoardRecording {
            path: path.to_path_buf(),
            sensors: 0,
            estimator: EstimatorOptions::default(),
            t: Vec::new(),
            raw: Vec::new(),
            angle_deg: None,
            lines: Vec::new(),
        };
        let mut columns: Option<usize> = None;
        for (n, line) in text.lines().enumerate() {
            let line_no = n + 1;
            let bad = |reason: String| RecordingError::Line {
                path: path.to_path_buf(),
                line: line_no,
                reason,
            };
            let line = line.trim();
            if let Some(rest) = line.strip_prefix(BOARD_LINE) {
                if columns.is_some() {
                    return Err(bad("the board line must come before the header".into()));
                }
                rec.estimator = parse_board_line(rest).map_err(bad)?;
                continue;
            }
            if line.is_empty() || line.starts_with('#') {
                continue;
            }
            let fields: Vec<&str> = line.split(',').map(str::trim).collect();
            let Some(width) = columns else {
                let names: Vec<String> = fields.iter().map(|f| f.to_ascii_lowercase()).collect();
                let Some((sensors, with_angle)) = header_sensors(&names) else {
                    return Err(bad(format!(
                        "the header is '{line}', expected 't,s1,...,sN' or 't,s1,...,sN,angle_deg' \
                         (e.g. 't,s1,s2,s3,s4,s5,s6,angle_deg')"
                    )));
                };
                if !(MIN_SENSORS..=MAX_SENSORS).contains(&sensors) {
                    return Err(bad(format!(
                        "the header names {sensors} sensors; a board has {MIN_SENSORS}..{MAX_SENSORS}"
                    )));
                }
                rec.sensors = sensors;
                columns = Some(names.len());
                if with_angle {
                    rec.angle_deg = Some(Vec::new());
                }
                continue;
            };
            if fields.len() != width {
                return Err(bad(format!(
                    "{} fields, the header has {width}",
                    fields.len()
                )));
            }
            let sensors = rec.sensors;
            let mut values = Vec::with_capacity(width);
            for (i, f) in fields.iter().enumerate() {
                let name = match i {
                    0 => "t".to_string(),
                    i if i <= sensors => format!("s{i}"),
                    _ => "angle_deg".to_string(),
                };
                let v: f64 = f
                    .parse()
                    .map_err(|_| bad(format!("{name} '{f}' is not a number")))?;
                if !v.is_finite() {
                    return Err(bad(format!("{name} is {f}, not a finite number")));
                }
                if (1..=sensors).contains(&i) && v <= 0.0 {
                    return Err(bad(format!(
                        "{name} is {v}: sensor values must be positive (a dead or disconnected sensor?)"
                    )));
                }
                values.push(v);
            }
            if let Some(&last) = rec.t.last() {
                if values[0] <= last {
                    return Err(bad(format!(
                        "t = {} does not come after the previous sample's {last}",
                        values[0]
                    )));
                }
            }
            rec.t.push(values[0]);
            rec.raw.push(values[1..=sensors].to_vec());
            if let Some(a) = rec.angle_deg.as_mut() {
                a.push(values[sensors + 1]);
            }
            rec.lines.push(line_no);
        }
        if rec.t.is_empty() {
            return Err(RecordingError::Empty {
                path: path.to_path_buf(),
            });
        }
        Ok(rec)
    }

    /// Samples in the recording.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// True if it has no sample (never, once read).
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }
}

/// The normalised sensor values q_i = s_i / (s_1 + ... + s_n): the sum
/// carries the wind speed, the ratios its direction.
pub fn normalise(raw: &[f64]) -> Vec<f64> {
    let sum: f64 = raw.iter().sum();
    raw.iter().map(|s| s / sum).collect()
}

/// An angle in degrees wrapped into [-180, 180).
pub fn wrap_deg(a: f64) -> f64 {
    (a + 180.0).rem_euclid(360.0) - 180.0
}
