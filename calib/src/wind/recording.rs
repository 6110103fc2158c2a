//! Wind-board recordings: CSV `t,s1,s2,s3,s4,s5,s6[,angle_deg]`, read
//! ([`WindBoardRecording`]) and written ([`write_wind_board_recording`]) here only;
//! and a recording's estimates, CSV `t,angle_deg,confidence`
//! ([`write_estimates`]).
//!
//! Time in seconds, the six raw sensor values (any positive unit), and the
//! wind angle relative to the robot where it is known (degrees, the
//! direction the wind comes from, counter-clockwise from the robot's
//! forward axis, any range). Lines starting with `#` are comments; blank
//! lines are skipped; the header names the columns in this order.

use std::io::Write as _;
use std::path::{Path, PathBuf};

/// A recording as read from its file.
#[derive(Debug, Clone, PartialEq)]
pub struct WindBoardRecording {
    /// Where it came from (named in errors).
    pub path: PathBuf,
    /// Sample times, seconds.
    pub t: Vec<f64>,
    /// The six raw sensor values of each sample.
    pub raw: Vec<[f64; 6]>,
    /// The known wind angle of each sample (degrees), if the file has it.
    pub angle_deg: Option<Vec<f64>>,
    /// The file line of each sample (1-based), for messages.
    pub lines: Vec<usize>,
}

/// One sample of a recording with its known wind angle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoardSample {
    /// Seconds from the start.
    pub t: f64,
    /// The six raw readings (any positive unit).
    pub raw: [f64; 6],
    /// The wind angle relative to the robot, degrees.
    pub angle_deg: f64,
}

/// Writes samples as a recording with its angles (`t,s1..s6,angle_deg`;
/// milliseconds, three decimals of the readings, four of the angle),
/// `comment` as its first line (after `# `).
pub fn write_wind_board_recording(
    path: &Path,
    comment: &str,
    samples: &[BoardSample],
) -> Result<(), RecordingError> {
    let failed = |source| RecordingError::Write {
        path: path.to_path_buf(),
        source,
    };
    let file = std::fs::File::create(path).map_err(failed)?;
    let mut w = std::io::BufWriter::new(file);
    let mut write = || -> std::io::Result<()> {
        writeln!(w, "# {comment}")?;
        writeln!(w, "t,s1,s2,s3,s4,s5,s6,angle_deg")?;
        for s in samples {
            write!(w, "{:.3}", s.t)?;
            for v in s.raw {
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
        "{path}: no samples (expected a header `t,s1,s2,s3,s4,s5,s6[,angle_deg]` and data lines)"
    )]
    Empty {
        /// The file.
        path: PathBuf,
    },
}

const SENSOR_COLUMNS: [&str; 7] = ["t", "s1", "s2", "s3", "s4", "s5", "s6"];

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
            if line.is_empty() || line.starts_with('#') {
                continue;
            }
            let fields: Vec<&str> = line.split(',').map(str::trim).collect();
            let Some(width) = columns else {
                let names: Vec<String> = fields.iter().map(|f| f.to_ascii_lowercase()).collect();
                let with_angle = names.len() == 8 && names[7] == "angle_deg";
                if names.len() < 7
                    || names[..7] != SENSOR_COLUMNS
                    || !(names.len() == 7 || with_angle)
                {
                    return Err(bad(format!(
                        "the header is '{line}', expected 't,s1,s2,s3,s4,s5,s6' or 't,s1,s2,s3,s4,s5,s6,angle_deg'"
                    )));
                }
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
            let mut values = [0.0; 8];
            for (i, f) in fields.iter().enumerate() {
                let name = SENSOR_COLUMNS.get(i).copied().unwrap_or("angle_deg");
                let v: f64 = f
                    .parse()
                    .map_err(|_| bad(format!("{name} '{f}' is not a number")))?;
                if !v.is_finite() {
                    return Err(bad(format!("{name} is {f}, not a finite number")));
                }
                if (1..7).contains(&i) && v <= 0.0 {
                    return Err(bad(format!(
                        "{name} is {v}: sensor values must be positive (a dead or disconnected sensor?)"
                    )));
                }
                values[i] = v;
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
            rec.raw.push(std::array::from_fn(|i| values[i + 1]));
            if let Some(a) = rec.angle_deg.as_mut() {
                a.push(values[7]);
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

/// The normalised sensor values q_i = s_i / (s_1 + ... + s_6): the sum
/// carries the wind speed, the ratios its direction.
pub fn normalise(raw: &[f64; 6]) -> [f64; 6] {
    let sum: f64 = raw.iter().sum();
    raw.map(|s| s / sum)
}

/// An angle in degrees wrapped into [-180, 180).
pub fn wrap_deg(a: f64) -> f64 {
    (a + 180.0).rem_euclid(360.0) - 180.0
}
