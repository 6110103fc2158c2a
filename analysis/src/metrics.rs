//! Per-run metrics (thesis 1.11, 3.2.1): travelled distance d_t, upwind
//! distance d_u = |start - source| - |end - source| (the second term 0 for a
//! run that reached the source), distance overhead d_o = d_t / d_u, time to
//! target, ratio in plume, upwind and mean speed. Teams: the robot that
//! reached the source (or got closest) is the team's result.

use std::collections::BTreeMap;
use std::ops::Range;

use datasets::{OutcomeKind, ParameterValue};
use rayon::prelude::*;
use serde::Serialize;

use crate::input::{AnalysisInput, Columns, RunRecord};

/// How poses are cleaned before the path length is measured.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub enum Smoothing {
    /// The raw recorded path.
    None,
    /// Moving average over this many consecutive poses of a robot (camera
    /// jitter adds length to a raw path).
    MovingAverage(usize),
}

impl Smoothing {
    pub fn describe(&self) -> String {
        match self {
            Smoothing::None => "raw recorded path (no smoothing)".into(),
            Smoothing::MovingAverage(k) => format!("moving average over {k} poses"),
        }
    }
}

/// Where the upwind distance d_u is measured to.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub enum UpwindDistance {
    /// To the source's centre, as the thesis defines it:
    /// d_u = |start - source| - |end - source|, the second term 0 for a
    /// success. A success ends at the target's edge, so a straight run has
    /// d_o slightly below 1.
    ToSource,
    /// To the edge of the target area as a robot body meets it: both
    /// distances less the source radius plus the robot's radius (a term
    /// that ends inside counts as 0), so a straight run has d_o = 1.
    ToTargetEdge {
        /// The robot body's radius, metres.
        robot_radius_m: f64,
    },
}

impl UpwindDistance {
    pub fn describe(&self) -> String {
        match self {
            UpwindDistance::ToSource => "d_u = |start - source centre| - |end - source centre|, the second term 0 for a successful run (the thesis's definition; a straight success stops at the target's edge, so its d_o is a little below 1)".into(),
            UpwindDistance::ToTargetEdge { robot_radius_m } => format!("d_u measured to the target's edge: |start - source centre| - (source radius + {robot_radius_m} m robot radius), less the same for the end (0 for a successful run), so a straight run has d_o = 1"),
        }
    }
}

#[derive(Debug, Clone, Copy)]
pub struct MetricOptions {
    pub smoothing: Smoothing,
    /// Where d_u is measured to.
    pub upwind_distance: UpwindDistance,
    /// Odor baseline: mean of the first this many seconds of a run.
    pub baseline_s: f64,
    /// In plume: above baseline + delta, unless the run states a `threshold`.
    pub plume_delta: f64,
}

impl Default for MetricOptions {
    fn default() -> Self {
        MetricOptions {
            smoothing: Smoothing::None,
            upwind_distance: UpwindDistance::ToSource,
            baseline_s: 3.0,
            plume_delta: 100.0,
        }
    }
}

#[derive(Debug, Clone, Serialize)]
pub struct RunMetrics {
    pub run_id: String,
    pub configuration: String,
    pub group: String,
    pub success: bool,
    /// The robot whose path is the run's (team) result.
    pub robot: Option<u32>,
    pub travelled_distance_m: Option<f64>,
    pub upwind_distance_m: Option<f64>,
    pub distance_overhead: Option<f64>,
    pub time_to_target_s: Option<f64>,
    pub ratio_in_plume: Option<f64>,
    pub upwind_speed_m_s: Option<f64>,
    pub mean_speed_m_s: Option<f64>,
    /// Why a metric is missing (reported, never silently averaged).
    pub problems: Vec<String>,
}

/// Row ranges of each run in a column set (rows of a run are contiguous).
pub fn run_ranges(c: &Columns, runs: usize) -> Vec<Range<usize>> {
    let mut out = vec![0..0; runs];
    let mut start = 0;
    for i in 1..=c.run.len() {
        if i == c.run.len() || c.run[i] != c.run[start] {
            out[c.run[start] as usize] = start..i;
            start = i;
        }
    }
    out
}

#[derive(Default, Clone)]
struct Path {
    first: Option<(f64, f64, f64)>,
    last: Option<(f64, f64, f64)>,
    length: f64,
    samples: usize,
    non_finite: bool,
    window: std::collections::VecDeque<(f64, f64)>,
    sum: (f64, f64),
    smoothed_last: Option<(f64, f64)>,
}

impl Path {
    fn add(&mut self, t: f64, x: f64, y: f64, smoothing: Smoothing) {
        if !(t.is_finite() && x.is_finite() && y.is_finite()) {
            self.non_finite = true;
            return;
        }
        self.samples += 1;
        if self.first.is_none() {
            self.first = Some((t, x, y));
        }
        self.last = Some((t, x, y));
        let point = match smoothing {
            Smoothing::None => Some((x, y)),
            Smoothing::MovingAverage(k) => {
                self.window.push_back((x, y));
                self.sum.0 += x;
                self.sum.1 += y;
                if self.window.len() > k {
                    let (ox, oy) = self.window.pop_front().expect("non-empty");
                    self.sum.0 -= ox;
                    self.sum.1 -= oy;
                }
                (self.window.len() == k).then(|| (self.sum.0 / k as f64, self.sum.1 / k as f64))
            }
        };
        if let Some(p) = point {
            if let Some(q) = self.smoothed_last {
                self.length += (p.0 - q.0).hypot(p.1 - q.1);
            }
            self.smoothed_last = Some(p);
        }
    }
}

fn threshold_of(run: &RunRecord) -> Option<f64> {
    match run.parameters.get("threshold") {
        Some(ParameterValue::Number(t)) => Some(*t),
        _ => None,
    }
}

/// Metrics of every run (in parallel over runs).
pub fn compute_metrics(input: &AnalysisInput, options: &MetricOptions) -> Vec<RunMetrics> {
    let pose_ranges = run_ranges(&input.poses, input.runs.len());
    let odor_ranges = run_ranges(&input.odor, input.runs.len());
    input
        .runs
        .par_iter()
        .enumerate()
        .map(|(i, run)| {
            run_metrics(
                run,
                &input.poses,
                pose_ranges[i].clone(),
                &input.odor,
                odor_ranges[i].clone(),
                options,
            )
        })
        .collect()
}

fn run_metrics(
    run: &RunRecord,
    poses: &Columns,
    rows: Range<usize>,
    odor: &Columns,
    odor_rows: Range<usize>,
    options: &MetricOptions,
) -> RunMetrics {
    let success = run.outcome == OutcomeKind::Success;
    let mut m = RunMetrics {
        run_id: run.run_id.clone(),
        configuration: run.configuration.clone(),
        group: run.group.clone(),
        success,
        robot: None,
        travelled_distance_m: None,
        upwind_distance_m: None,
        distance_overhead: None,
        time_to_target_s: None,
        ratio_in_plume: None,
        upwind_speed_m_s: None,
        mean_speed_m_s: None,
        problems: vec![],
    };
    let mut paths: BTreeMap<u32, Path> = BTreeMap::new();
    for r in rows {
        paths.entry(poses.robot[r]).or_default().add(
            poses.t[r],
            poses.a[r],
            poses.b[r],
            options.smoothing,
        );
    }
    if paths.is_empty() {
        m.problems.push("no poses".into());
        return m;
    }
    let (sx, sy, sr) = run.source;
    let dist = |p: (f64, f64, f64)| (p.1 - sx).hypot(p.2 - sy);
    // The team's result: the robot that ended closest to the source.
    let (robot, path) = paths
        .iter()
        .filter(|(_, p)| p.last.is_some())
        .min_by(|a, b| dist(a.1.last.unwrap()).total_cmp(&dist(b.1.last.unwrap())))
        .map(|(r, p)| (*r, p.clone()))
        .unwrap_or_else(|| {
            let (r, p) = paths.iter().next().expect("non-empty");
            (*r, p.clone())
        });
    m.robot = Some(robot);
    if path.non_finite {
        m.problems
            .push(format!("robot {robot}: non-finite pose values"));
        return m;
    }
    if path.samples < 2 {
        m.problems
            .push(format!("robot {robot}: {} pose sample(s)", path.samples));
        return m;
    }
    if let Smoothing::MovingAverage(k) = options.smoothing {
        if path.samples < k + 1 {
            m.problems.push(format!(
                "robot {robot}: {} poses, fewer than the smoothing window {k} + 1",
                path.samples
            ));
            return m;
        }
    }
    let (first, last) = (path.first.expect("samples"), path.last.expect("samples"));
    let start_distance = dist(first);
    let reach = match options.upwind_distance {
        UpwindDistance::ToSource => 0.0,
        UpwindDistance::ToTargetEdge { robot_radius_m } => sr + robot_radius_m,
    };
    let end_distance = if success {
        0.0
    } else {
        (dist(last) - reach).max(0.0)
    };
    let upwind = (start_distance - reach) - end_distance;
    m.travelled_distance_m = Some(path.length);
    m.upwind_distance_m = Some(upwind);
    let time = if success {
        run.outcome_time_s.unwrap_or(last.0 - first.0)
    } else {
        last.0 - first.0
    };
    if success {
        m.time_to_target_s = Some(time);
    }
    if start_distance <= sr {
        m.problems
            .push("the robot started inside the source area".into());
    } else if upwind <= 1e-9 {
        m.problems
            .push(format!("no upwind progress (d_u = {upwind:.3} m)"));
    } else {
        m.distance_overhead = Some(path.length / upwind);
        if time > 0.0 {
            m.upwind_speed_m_s = Some(upwind / time);
        }
    }
    if time > 0.0 {
        m.mean_speed_m_s = Some(path.length / time);
    }
    // Ratio in plume: the result robot's odor samples above the threshold.
    let values: Vec<(f64, f64)> = odor_rows
        .filter(|&r| odor.robot[r] == robot)
        .map(|r| (odor.t[r], odor.a[r]))
        .collect();
    if values.is_empty() {
        m.problems.push(format!("robot {robot}: no odor readings"));
    } else if values.iter().any(|v| !v.1.is_finite()) {
        m.problems
            .push(format!("robot {robot}: non-finite odor values"));
    } else {
        let threshold = threshold_of(run).unwrap_or_else(|| {
            let t0 = values[0].0;
            let early: Vec<f64> = values
                .iter()
                .filter(|v| v.0 - t0 <= options.baseline_s)
                .map(|v| v.1)
                .collect();
            early.iter().sum::<f64>() / early.len() as f64 + options.plume_delta
        });
        let above = values.iter().filter(|v| v.1 > threshold).count();
        m.ratio_in_plume = Some(above as f64 / values.len() as f64);
    }
    m
}
