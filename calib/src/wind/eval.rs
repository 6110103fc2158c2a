//! Running the estimators over a whole recording, and judging them against
//! a recording whose angles are known.

use std::path::Path;
use std::time::Instant;

use serde::{Deserialize, Serialize};

use super::board::{TABLE_ANGLES, TABLE_STEP_DEG};
use super::estimate::WindEstimator;
use super::fixed::{quantise_shares, FixedEstimator, FixedTable};
use super::recording::{normalise, wrap_deg, RecordingError, WindBoardRecording};
use super::table::WindTable;

/// One estimated sample.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct EstimatedSample {
    /// The sample's time, seconds.
    pub t: f64,
    /// The estimated wind angle, degrees in [0, 360).
    pub angle_deg: f64,
    /// The estimator's best cost (small is confident).
    pub confidence: f64,
}

/// Which arithmetic estimates.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Arithmetic {
    /// `f64`, [`WindEstimator`].
    Float,
    /// The board's integers, [`FixedEstimator`] (shares rounded to Q24).
    Fixed,
}

/// Refuses a recording of another board than the table's (another number
/// of sensors), naming the recording.
fn check_same_board(table: &WindTable, rec: &WindBoardRecording) -> Result<(), RecordingError> {
    if rec.sensors == table.sensors {
        return Ok(());
    }
    Err(RecordingError::Board {
        path: rec.path.clone(),
        reason: format!(
            "the recording has {} sensors, the table's board {}: it is another board's recording",
            rec.sensors, table.sensors
        ),
    })
}

/// Every sample of `rec` estimated in order, as the board would (with the
/// table's estimator options); refuses a recording with another number of
/// sensors than the table's.
pub fn estimate_recording(
    table: &WindTable,
    rec: &WindBoardRecording,
    arithmetic: Arithmetic,
) -> Result<Vec<EstimatedSample>, RecordingError> {
    check_same_board(table, rec)?;
    Ok(match arithmetic {
        Arithmetic::Float => {
            let mut est = WindEstimator::new(table);
            rec.t
                .iter()
                .zip(&rec.raw)
                .map(|(&t, raw)| {
                    let e = est.estimate(&normalise(raw));
                    EstimatedSample {
                        t,
                        angle_deg: e.angle_deg,
                        confidence: e.confidence,
                    }
                })
                .collect()
        }
        Arithmetic::Fixed => {
            let fixed = FixedTable::from_table(table);
            let mut est = FixedEstimator::new(&fixed);
            rec.t
                .iter()
                .zip(&rec.raw)
                .map(|(&t, raw)| {
                    let e = est.estimate(&quantise_shares(&normalise(raw)));
                    EstimatedSample {
                        t,
                        angle_deg: e.angle_deg(),
                        confidence: e.confidence(),
                    }
                })
                .collect()
        }
    })
}

/// Estimation speed of the two arithmetics.
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
pub struct EstimatesPerSecond {
    /// Floating point.
    pub float: f64,
    /// The board's fixed point.
    pub fixed: f64,
}

/// How well a table estimates a recording of known angles.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct WindEvaluation {
    /// Samples judged.
    pub samples: usize,
    /// RMS of the wrapped error (floating point), degrees.
    pub standard_error_deg: f64,
    /// Mean of the wrapped error, degrees.
    pub mean_error_deg: f64,
    /// Share of samples within 4 degrees.
    pub within_4_deg: f64,
    /// Share of samples within 8 degrees.
    pub within_8_deg: f64,
    /// Mean error of the samples nearest each table angle (`None` where
    /// the recording has none), degrees.
    pub bias_deg: Vec<Option<f64>>,
    /// Estimates per second on this machine (one core), each arithmetic.
    pub estimates_per_second: EstimatesPerSecond,
    /// Largest difference between the two estimators' angles, degrees.
    pub fixed_point_max_difference_deg: f64,
    /// Samples where the two estimators' angles differ by more than 0.7
    /// degrees (each one where the cost has two minima of nearly equal
    /// value, and the arithmetics' last digits chose differently).
    pub fixed_point_beyond_0_7_deg: usize,
    /// Fixed-point error, RMS, degrees.
    pub fixed_point_standard_error_deg: f64,
    /// Each sample's true angle and floating-point error, degrees (for plots).
    #[serde(skip)]
    pub errors: Vec<(f64, f64)>,
}

/// Judges `table` on `rec`, whose true angles are `truth` (degrees);
/// refuses a recording with another number of sensors than the table's.
pub fn evaluate(
    table: &WindTable,
    rec: &WindBoardRecording,
    truth: &[f64],
) -> Result<WindEvaluation, RecordingError> {
    let started = Instant::now();
    let float = estimate_recording(table, rec, Arithmetic::Float)?;
    let float_s = started.elapsed().as_secs_f64();
    let started = Instant::now();
    let fixed = estimate_recording(table, rec, Arithmetic::Fixed)?;
    let fixed_s = started.elapsed().as_secs_f64();
    let n = rec.len();
    let errors: Vec<(f64, f64)> = truth
        .iter()
        .zip(&float)
        .map(|(&a, e)| (a.rem_euclid(360.0), wrap_deg(e.angle_deg - a)))
        .collect();
    let rms = |e: &mut dyn Iterator<Item = f64>| {
        let (s, k) = e.fold((0.0, 0usize), |(s, k), v| (s + v * v, k + 1));
        (s / k.max(1) as f64).sqrt()
    };
    let share =
        |limit: f64| errors.iter().filter(|(_, e)| e.abs() <= limit).count() as f64 / n as f64;
    let mut bias_sum = vec![(0.0, 0usize); TABLE_ANGLES];
    for (a, e) in &errors {
        let k = ((a / TABLE_STEP_DEG).round() as usize) % TABLE_ANGLES;
        bias_sum[k].0 += e;
        bias_sum[k].1 += 1;
    }
    Ok(WindEvaluation {
        samples: n,
        standard_error_deg: rms(&mut errors.iter().map(|e| e.1)),
        mean_error_deg: errors.iter().map(|e| e.1).sum::<f64>() / n as f64,
        within_4_deg: share(4.0),
        within_8_deg: share(8.0),
        bias_deg: bias_sum
            .iter()
            .map(|&(s, k)| (k > 0).then(|| s / k as f64))
            .collect(),
        estimates_per_second: EstimatesPerSecond {
            float: n as f64 / float_s.max(1e-9),
            fixed: n as f64 / fixed_s.max(1e-9),
        },
        fixed_point_max_difference_deg: float
            .iter()
            .zip(&fixed)
            .map(|(a, b)| wrap_deg(a.angle_deg - b.angle_deg).abs())
            .fold(0.0, f64::max),
        fixed_point_beyond_0_7_deg: float
            .iter()
            .zip(&fixed)
            .filter(|(a, b)| wrap_deg(a.angle_deg - b.angle_deg).abs() > 0.7)
            .count(),
        fixed_point_standard_error_deg: rms(&mut truth
            .iter()
            .zip(&fixed)
            .map(|(&a, e)| wrap_deg(e.angle_deg - a))),
        errors,
    })
}

/// Writes a recording's estimates (`t,angle_deg,confidence`; the time as
/// recorded, four decimals of the angle, six of the confidence).
pub fn write_estimates(path: &Path, estimates: &[EstimatedSample]) -> Result<(), RecordingError> {
    let mut text = String::from("t,angle_deg,confidence\n");
    for e in estimates {
        text.push_str(&format!("{},{:.4},{:.6}\n", e.t, e.angle_deg, e.confidence));
    }
    std::fs::write(path, text).map_err(|source| RecordingError::Write {
        path: path.to_path_buf(),
        source,
    })
}
