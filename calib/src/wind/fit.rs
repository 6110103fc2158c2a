//! Fitting the calibration table from a turning recording (thesis 2.1.4):
//! every sample's wind angle is known (from the file, or from a constant
//! turn rate), its sensor values are normalised, and each table entry is a
//! kernel-weighted mean and standard deviation of the samples around its
//! angle, kernel N(angle, (360/64 deg)^2) over +-180 degrees (the
//! anti-aliasing of eq. 2.5-2.6; the table holds the square root of the
//! weighted variance). The table takes the recording's sensor count and
//! estimator options.

use super::board::DEFAULT_SENSORS;
use super::board::{TABLE_ANGLES, TABLE_STEP_DEG};
use super::recording::{normalise, wrap_deg, WindBoardRecording};
use super::table::WindTable;

/// Where the samples' wind angles come from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum AngleSource {
    /// The recording's `angle_deg` column.
    Recorded,
    /// The robot turned counter-clockwise at `rate_deg_s` (negative:
    /// clockwise), so the wind angle relative to it fell at that rate from
    /// `start_deg` at the first sample.
    TurnRate {
        /// Degrees per second, counter-clockwise positive.
        rate_deg_s: f64,
        /// The wind angle at the first sample, degrees.
        start_deg: f64,
    },
}

/// Why a recording cannot calibrate a board.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{path}: {reason}")]
pub struct FitError {
    /// The recording.
    pub path: String,
    /// What is wrong and what to do about it.
    pub reason: String,
}

/// Fewest full turns a calibration recording must cover.
pub const MIN_TURNS: f64 = 3.0;
/// A gap between samples longer than this many median intervals refuses
/// the recording (a logger hiccup breaks the constant turn rate).
const GAP_INTERVALS: f64 = 5.0;
/// Each 1/64 of the circle must hold at least this share of an even share.
const MIN_COVERAGE: f64 = 0.25;
/// A sensor at its largest value in this share of samples is saturated.
const SATURATED_SHARE: f64 = 0.05;
/// A sensor whose direction response (the range over the circle of its
/// kernel-averaged reading, relative to its mean) is below this share of
/// the median of the others' does not sense the wind.
const DEAD_RESPONSE: f64 = 0.1;

/// The smallest standard deviation a table holds (a sensor that never
/// varies at some angle would otherwise make a division by zero of the
/// estimator's cost): far below any real sensor's noise.
pub const SIGMA_FLOOR: f64 = 1e-6;

/// The wind angle of every sample, degrees (unwrapped for a turn rate).
pub fn sample_angles(rec: &WindBoardRecording, source: AngleSource) -> Result<Vec<f64>, FitError> {
    match source {
        AngleSource::Recorded => rec.angle_deg.clone().ok_or_else(|| FitError {
            path: rec.path.display().to_string(),
            reason: "the recording has no angle_deg column: state how the robot turned \
                     (--turn-rate-deg-s R [--start-angle-deg A])"
                .into(),
        }),
        AngleSource::TurnRate {
            rate_deg_s,
            start_deg,
        } => {
            let t0 = rec.t[0];
            Ok(rec
                .t
                .iter()
                .map(|t| start_deg - rate_deg_s * (t - t0))
                .collect())
        }
    }
}

/// Fits the table; refuses recordings that cannot make a good one.
pub fn fit_wind_table(
    rec: &WindBoardRecording,
    source: AngleSource,
) -> Result<WindTable, FitError> {
    let path = rec.path.display().to_string();
    let refuse = |reason: String| {
        Err(FitError {
            path: path.clone(),
            reason,
        })
    };
    let angles = sample_angles(rec, source)?;
    if rec.len() < TABLE_ANGLES * 4 {
        return refuse(format!(
            "{} samples are too few for a {TABLE_ANGLES}-angle table (record at least {})",
            rec.len(),
            TABLE_ANGLES * 4
        ));
    }
    // Gaps in time.
    let mut dts: Vec<f64> = rec.t.windows(2).map(|w| w[1] - w[0]).collect();
    dts.sort_by(f64::total_cmp);
    let median_dt = dts[dts.len() / 2];
    if let Some(k) = rec
        .t
        .windows(2)
        .position(|w| w[1] - w[0] > GAP_INTERVALS * median_dt)
    {
        return refuse(format!(
            "a gap of {:.3} s in time between lines {} and {} (samples are {:.3} s apart elsewhere): \
             record again without interruption",
            rec.t[k + 1] - rec.t[k],
            rec.lines[k],
            rec.lines[k + 1],
            median_dt
        ));
    }
    // Turns: the angle travelled, whichever way.
    let travelled: f64 = angles.windows(2).map(|w| wrap_deg(w[1] - w[0]).abs()).sum();
    let turns = travelled / 360.0;
    if turns < MIN_TURNS {
        return refuse(format!(
            "the recording covers {turns:.2} full turns; at least {MIN_TURNS} are needed \
             (the thesis records about 10)"
        ));
    }
    // Even coverage.
    let mut bins = [0usize; TABLE_ANGLES];
    for a in &angles {
        let k = ((a.rem_euclid(360.0) / TABLE_STEP_DEG) as usize).min(TABLE_ANGLES - 1);
        bins[k] += 1;
    }
    let even = rec.len() as f64 / TABLE_ANGLES as f64;
    if let Some(k) = bins.iter().position(|&n| (n as f64) < MIN_COVERAGE * even) {
        return refuse(format!(
            "angles do not cover the circle evenly: {} samples between {:.1} and {:.1} degrees \
             where an even turn gives {even:.0}; turn at a constant rate in steady wind",
            bins[k],
            k as f64 * TABLE_STEP_DEG,
            (k + 1) as f64 * TABLE_STEP_DEG
        ));
    }
    let sensors = rec.sensors;
    // Stuck and saturated sensors, from the raw values.
    for i in 0..sensors {
        let values: Vec<f64> = rec.raw.iter().map(|s| s[i]).collect();
        let max = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let mean = values.iter().sum::<f64>() / values.len() as f64;
        let sd =
            (values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / values.len() as f64).sqrt();
        if sd <= 1e-6 * mean {
            return refuse(format!(
                "sensor s{} is stuck: it reads {mean} throughout; check its thermistor and wiring",
                i + 1
            ));
        }
        let at_max = values.iter().filter(|&&v| v == max).count();
        if at_max as f64 >= SATURATED_SHARE * values.len() as f64 && at_max > 1 {
            return refuse(format!(
                "sensor s{} is saturated: {:.0} % of samples sit at its largest value {max}; \
                 lower its gain or heating",
                i + 1,
                100.0 * at_max as f64 / values.len() as f64
            ));
        }
    }
    // Dead sensors: their raw reading does not follow the wind direction
    // (their share still would, through the others' sum).
    let means: Vec<f64> = (0..sensors)
        .map(|i| rec.raw.iter().map(|s| s[i]).sum::<f64>() / rec.len() as f64)
        .collect();
    let relative: Vec<Vec<f64>> = rec
        .raw
        .iter()
        .map(|s| s.iter().zip(&means).map(|(v, m)| v / m).collect())
        .collect();
    let response: Vec<f64> = (0..sensors)
        .map(|i| {
            let curve: Vec<f64> = (0..TABLE_ANGLES)
                .map(|k| kernel_mean_sd(&angles, &relative, k as f64 * TABLE_STEP_DEG, i).0)
                .collect();
            let (lo, hi) = curve
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
                    (lo.min(v), hi.max(v))
                });
            hi - lo
        })
        .collect();
    for i in 0..sensors {
        let mut others: Vec<f64> = (0..sensors)
            .filter(|&j| j != i)
            .map(|j| response[j])
            .collect();
        others.sort_by(f64::total_cmp);
        let median = others[others.len() / 2];
        if response[i] < DEAD_RESPONSE * median {
            return refuse(format!(
                "sensor s{} does not respond to the wind direction (its reading varies by \
                 {:.1} % over the circle, the others' by {:.1} %): it is dead or its tube is blocked",
                i + 1,
                100.0 * response[i],
                100.0 * median
            ));
        }
    }
    let q: Vec<Vec<f64>> = rec.raw.iter().map(|r| normalise(r)).collect();
    let mut table = kernel_table(&angles, &q, rec.len(), turns);
    table.estimator = rec.estimator;
    Ok(table)
}

/// The kernel-weighted mean and standard deviation of column `i` of
/// `values` around `centre` degrees: weights N(centre, (360/64 deg)^2) of
/// each sample's angle, over +-180 degrees.
fn kernel_mean_sd(angles: &[f64], values: &[Vec<f64>], centre: f64, i: usize) -> (f64, f64) {
    let (mut w_sum, mut wv) = (0.0, 0.0);
    for (a, v) in angles.iter().zip(values) {
        let d = wrap_deg(a - centre) / TABLE_STEP_DEG;
        let w = (-0.5 * d * d).exp();
        w_sum += w;
        wv += w * v[i];
    }
    let mean = wv / w_sum;
    let mut wvv = 0.0;
    for (a, v) in angles.iter().zip(values) {
        let d = wrap_deg(a - centre) / TABLE_STEP_DEG;
        wvv += (-0.5 * d * d).exp() * (v[i] - mean).powi(2);
    }
    (mean, (wvv / w_sum).sqrt())
}

/// The kernel-weighted table of normalised samples `q` at `angles` (degrees).
fn kernel_table(angles: &[f64], q: &[Vec<f64>], samples: usize, turns: f64) -> WindTable {
    let sensors = q.first().map_or(DEFAULT_SENSORS, Vec::len);
    let mut mu = Vec::with_capacity(TABLE_ANGLES);
    let mut sigma = Vec::with_capacity(TABLE_ANGLES);
    for k in 0..TABLE_ANGLES {
        let centre = k as f64 * TABLE_STEP_DEG;
        let entries: Vec<(f64, f64)> = (0..sensors)
            .map(|i| kernel_mean_sd(angles, q, centre, i))
            .collect();
        mu.push(entries.iter().map(|e| e.0).collect());
        sigma.push(entries.iter().map(|e| e.1.max(SIGMA_FLOOR)).collect());
    }
    WindTable::new(mu, sigma, samples, turns)
}
