//! Tracked poses against the truth of a rendered video (`truth.csv` of
//! `plumelab sim video`: `frame,t,robot,x,y,heading`): how far the tracker
//! placed each true robot, frame by frame.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

/// One true robot position of one frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TruePose {
    /// Seconds (frame / frame rate).
    pub t: f64,
    /// The robot's id in the truth (the tracker numbers robots its own way).
    pub robot: u32,
    /// Metres.
    pub x: f64,
    /// Metres.
    pub y: f64,
}

/// A truth file that cannot be read.
#[derive(Debug, thiserror::Error)]
pub enum TruthError {
    /// The file cannot be read.
    #[error("cannot read {path}: {source}")]
    Read {
        /// The file.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// A line that is not `frame,t,robot,x,y,heading`.
    #[error("{path}:{line}: {reason} (rows are frame,t,robot,x,y,heading)")]
    Line {
        /// The file.
        path: PathBuf,
        /// 1-based.
        line: usize,
        /// What is wrong.
        reason: String,
    },
}

/// Reads a rendered video's `truth.csv` (header, then
/// `frame,t,robot,x,y,heading`).
pub fn read_video_truth(path: &Path) -> Result<Vec<TruePose>, TruthError> {
    let text = std::fs::read_to_string(path).map_err(|source| TruthError::Read {
        path: path.into(),
        source,
    })?;
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate().skip(1) {
        if line.trim().is_empty() {
            continue;
        }
        let bad = |reason: String| TruthError::Line {
            path: path.into(),
            line: i + 1,
            reason,
        };
        let cols: Vec<&str> = line.split(',').map(str::trim).collect();
        if cols.len() != 6 {
            return Err(bad(format!("{} columns", cols.len())));
        }
        let number = |k: usize, what: &str| {
            cols[k]
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| bad(format!("{what} '{}' is not a number", cols[k])))
        };
        let robot = cols[2]
            .parse::<u32>()
            .map_err(|_| bad(format!("robot '{}' is not a robot id", cols[2])))?;
        out.push(TruePose {
            t: number(1, "t")?,
            robot,
            x: number(3, "x")?,
            y: number(4, "y")?,
        });
    }
    Ok(out)
}

/// How well tracked poses follow the truth.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct TrackingAccuracy {
    /// True poses (robots x frames).
    pub true_poses: usize,
    /// Those with a tracked pose of the same frame within the gate.
    pub tracked: usize,
    /// Mean distance of those to their tracked pose, metres.
    pub mean_error_m: f64,
    /// The largest, metres.
    pub max_error_m: f64,
}

/// Each true pose against the nearest tracked pose `(t, x, y)` of the same
/// frame (times within a microsecond); one farther than `gate_m` counts as
/// not tracked. `None` if nothing was tracked.
pub fn tracking_accuracy(
    tracked: &[(f64, f64, f64)],
    truth: &[TruePose],
    gate_m: f64,
) -> Option<TrackingAccuracy> {
    let mut sorted = tracked.to_vec();
    sorted.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut errors = Vec::new();
    for p in truth {
        let from = sorted.partition_point(|q| q.0 < p.t - 1e-6);
        let nearest = sorted[from..]
            .iter()
            .take_while(|q| q.0 <= p.t + 1e-6)
            .map(|q| (q.1 - p.x).hypot(q.2 - p.y))
            .fold(f64::INFINITY, f64::min);
        if nearest <= gate_m {
            errors.push(nearest);
        }
    }
    if errors.is_empty() {
        return None;
    }
    Some(TrackingAccuracy {
        true_poses: truth.len(),
        tracked: errors.len(),
        mean_error_m: errors.iter().sum::<f64>() / errors.len() as f64,
        max_error_m: errors.iter().copied().fold(0.0, f64::max),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nearest_pose_of_the_same_frame_within_the_gate() {
        let truth = [
            TruePose {
                t: 0.0,
                robot: 1,
                x: 1.0,
                y: 1.0,
            },
            TruePose {
                t: 0.1,
                robot: 1,
                x: 1.1,
                y: 1.0,
            },
            TruePose {
                t: 0.1,
                robot: 2,
                x: 3.0,
                y: 2.0,
            },
            TruePose {
                t: 0.2,
                robot: 2,
                x: 3.0,
                y: 2.1,
            },
        ];
        // Robot 2 at 0.2 s is not tracked; a pose of another frame nearby
        // does not count for it.
        let tracked = [
            (0.0, 1.003, 1.004),
            (0.1, 1.1, 1.0),
            (0.1, 3.0, 2.02),
            (0.3, 3.0, 2.1),
        ];
        let a = tracking_accuracy(&tracked, &truth, 0.2).unwrap();
        assert_eq!((a.true_poses, a.tracked), (4, 3));
        assert!((a.mean_error_m - (0.005 + 0.0 + 0.02) / 3.0).abs() < 1e-12);
        assert!((a.max_error_m - 0.02).abs() < 1e-12);
        assert!(tracking_accuracy(&[], &truth, 0.2).is_none());
    }

    #[test]
    fn a_bad_truth_line_is_named() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("truth.csv");
        std::fs::write(
            &path,
            "frame,t,robot,x,y,heading\n0,0.0,1,1.0,2.0,0.0\n1,0.1,one,1.0,2.0,0.0\n",
        )
        .unwrap();
        let err = read_video_truth(&path).unwrap_err().to_string();
        assert!(
            err.contains("truth.csv:3") && err.contains("'one'"),
            "{err}"
        );
    }
}
