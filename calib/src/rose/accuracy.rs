//! How close a reconstruction and its calibrations come to the truth, for
//! synthetic patterns and checked recordings.

use serde::{Deserialize, Serialize};

use super::calibrate::CameraCalibration;
use super::error::RoseError;
use super::files::RoseRecording;
use super::reconstruct::Reconstruction;

/// Pairs closer than this (true distance) measure the local error.
pub const LOCAL_DISTANCE_M: f64 = 0.5;
/// The local error uses at most this many samples (evenly spread in
/// time), so that its pairs stay a few million.
const LOCAL_SAMPLES: usize = 4000;

/// The reconstruction against the true positions.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct TruthComparison {
    /// Odometry samples compared.
    pub samples: usize,
    /// Mean distance of reconstructed from true positions, metres.
    pub global_error_mean_m: f64,
    /// Largest such distance, metres.
    pub global_error_max_m: f64,
    /// Mean error of distances between samples less than 50 cm apart, metres.
    pub local_error_mean_m: f64,
    /// Pairs behind the local error.
    pub local_pairs: usize,
}

/// One camera's calibration against the true positions of its samples.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct CameraTruth {
    /// The camera.
    pub name: String,
    /// Track samples compared (all the camera saw, inside circles or not).
    pub samples: usize,
    /// Mean distance of the mapped track from the true positions, metres.
    pub mean_world_error_m: f64,
    /// Largest such distance, metres.
    pub max_world_error_m: f64,
}

/// The true position at `t`, linear between truth samples.
pub fn truth_at(truth: &[(f64, f64, f64)], t: f64) -> Option<(f64, f64)> {
    let i = truth.partition_point(|s| s.0 <= t);
    if i == 0 || (i == truth.len() && truth[i - 1].0 < t) {
        return None;
    }
    let a = truth[i - 1];
    if a.0 == t || i == truth.len() {
        return Some((a.1, a.2));
    }
    let b = truth[i];
    let w = (t - a.0) / (b.0 - a.0);
    Some((a.1 + w * (b.1 - a.1), a.2 + w * (b.2 - a.2)))
}

fn no_overlap(path: &std::path::Path) -> RoseError {
    RoseError::Invalid {
        path: path.to_path_buf(),
        reason: "the true positions cover none of the odometry's times".into(),
    }
}

/// Global and local errors of the reconstructed odometry samples.
pub fn compare_with_truth(
    reconstruction: &Reconstruction,
    truth: &[(f64, f64, f64)],
    truth_path: &std::path::Path,
) -> Result<TruthComparison, RoseError> {
    let pairs: Vec<((f64, f64), (f64, f64))> = reconstruction
        .odometry_world()
        .into_iter()
        .filter_map(|(t, _, x, y)| Some(((x, y), truth_at(truth, t)?)))
        .collect();
    if pairs.is_empty() {
        return Err(no_overlap(truth_path));
    }
    let errors: Vec<f64> = pairs
        .iter()
        .map(|(w, t)| (w.0 - t.0).hypot(w.1 - t.1))
        .collect();
    let stride = pairs.len().div_ceil(LOCAL_SAMPLES);
    let sub: Vec<_> = pairs.iter().step_by(stride).collect();
    let mut grid: std::collections::HashMap<(i64, i64), Vec<usize>> = Default::default();
    let cell = |p: (f64, f64)| {
        (
            (p.0 / LOCAL_DISTANCE_M).floor() as i64,
            (p.1 / LOCAL_DISTANCE_M).floor() as i64,
        )
    };
    for (i, (_, t)) in sub.iter().enumerate() {
        grid.entry(cell(*t)).or_default().push(i);
    }
    let (mut sum, mut count) = (0.0, 0usize);
    for (i, (wi, ti)) in sub.iter().enumerate() {
        let (cx, cy) = cell(*ti);
        for dx in -1..=1 {
            for dy in -1..=1 {
                for &j in grid.get(&(cx + dx, cy + dy)).into_iter().flatten() {
                    if j <= i {
                        continue;
                    }
                    let (wj, tj) = sub[j];
                    let true_d = (ti.0 - tj.0).hypot(ti.1 - tj.1);
                    if true_d < LOCAL_DISTANCE_M {
                        sum += ((wi.0 - wj.0).hypot(wi.1 - wj.1) - true_d).abs();
                        count += 1;
                    }
                }
            }
        }
    }
    Ok(TruthComparison {
        samples: pairs.len(),
        global_error_mean_m: errors.iter().sum::<f64>() / errors.len() as f64,
        global_error_max_m: errors.iter().copied().fold(0.0, f64::max),
        local_error_mean_m: if count > 0 { sum / count as f64 } else { 0.0 },
        local_pairs: count,
    })
}

/// Each camera's fitted calibration applied to its whole track, against the
/// true positions at the track's times.
pub fn cameras_against_truth(
    session: &RoseRecording,
    calibrations: &[CameraCalibration],
    truth: &[(f64, f64, f64)],
) -> Vec<CameraTruth> {
    let h = session.manifest.marker_height_m;
    session
        .cameras
        .iter()
        .zip(calibrations)
        .map(|(cam, cal)| {
            let errors: Vec<f64> = cam
                .samples
                .iter()
                .filter_map(|s| {
                    let t = truth_at(truth, s.t)?;
                    let w = cal.fit.camera.image_to_world(s.x_image, s.y_image, h)?;
                    Some((w.0 - t.0).hypot(w.1 - t.1))
                })
                .collect();
            CameraTruth {
                name: cal.name.clone(),
                samples: errors.len(),
                mean_world_error_m: errors.iter().sum::<f64>() / errors.len().max(1) as f64,
                max_world_error_m: errors.iter().copied().fold(0.0, f64::max),
            }
        })
        .collect()
}
