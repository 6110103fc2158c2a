//! Per-run metrics (thesis 1.11, 3.2.1) as polars queries: travelled
//! distance d_t, upwind distance d_u = |start - source| - |end - source|
//! (the second term 0 for a run that reached the source), distance overhead
//! d_o = d_t / d_u, time to target, ratio in plume, upwind and mean speed.
//! Teams: the robot that reached the source (or got closest) is the team's
//! result.
//!
//! Three queries, each a `LazyFrame` to `LazyFrame` function so that a user
//! can add a metric as one more expression:
//! - [`robot_paths`]: poses to one row per (run, robot): samples, first and
//!   last pose, path length (raw or smoothed), plus any extra aggregation;
//! - [`robot_odor`]: odor readings to one row per (run, robot): readings and
//!   the share above the robot's plume threshold ([`crate::thresholds_frame`]);
//! - [`run_metrics`]: the runs table with those to one row per run;
//! - [`robot_metrics`]: the same per robot of a team (Figure 5.4), with
//!   [`robot_behaviour_frame`]'s collisions and wall-following time.
//!
//! A moving source's d_u is measured to where the source was when the
//! robot's path ended (thesis 5.3 leaves d_o undefined for one): the
//! straight line from the start to where a successful robot met the
//! source is the shortest path that catches it, so d_o = 1 stays the
//! straight path.
//!
//! The first two only aggregate, so they run batch by batch over data
//! larger than memory ([`crate::pipeline`]) and their outputs are
//! concatenated before the third.

use polars::prelude::*;
use serde::Serialize;

/// How poses are cleaned before the path length is measured.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize)]
pub enum Smoothing {
    /// The raw recorded path.
    #[default]
    None,
    /// Moving average over this many consecutive poses of a robot (camera
    /// jitter adds length to a raw path).
    MovingAverage(usize),
}

/// `none` or `moving-average:K` (K at least 2), as `analyze --smoothing` takes it.
impl std::str::FromStr for Smoothing {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        if s == "none" {
            return Ok(Smoothing::None);
        }
        match s
            .strip_prefix("moving-average:")
            .map(|k| k.parse::<usize>())
        {
            Some(Ok(k)) if k >= 2 => Ok(Smoothing::MovingAverage(k)),
            _ => Err(format!("'{s}': use none or moving-average:K with K >= 2")),
        }
    }
}

impl Smoothing {
    /// The smoothing in words, for reports.
    pub fn describe(&self) -> String {
        match self {
            Smoothing::None => "raw recorded path (no smoothing)".into(),
            Smoothing::MovingAverage(k) => format!("moving average over {k} poses"),
        }
    }
}

/// Where the upwind distance d_u is measured to.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize)]
pub enum UpwindDistance {
    /// To the source's centre, as the thesis defines it:
    /// d_u = |start - source| - |end - source|, the second term 0 for a
    /// success. A success ends at the target's edge, so a straight run has
    /// d_o slightly below 1.
    #[default]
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
    /// How d_u is measured, in words, for reports.
    pub fn describe(&self) -> String {
        match self {
            UpwindDistance::ToSource => "d_u = |start - source centre| - |end - source centre|, the second term 0 for a successful run (the thesis's definition; a straight success stops at the target's edge, so its d_o is a little below 1)".into(),
            UpwindDistance::ToTargetEdge { robot_radius_m } => format!("d_u measured to the target's edge: |start - source centre| - (source radius + {robot_radius_m} m robot radius), less the same for the end (0 for a successful run), so a straight run has d_o = 1"),
        }
    }
}

/// How the per-run metrics are measured.
#[derive(Debug, Clone, Copy, Default)]
pub struct MetricOptions {
    /// How poses are cleaned before the path length d_t is measured.
    pub smoothing: Smoothing,
    /// Where d_u is measured to.
    pub upwind_distance: UpwindDistance,
    /// The plume threshold of robots whose run records none and states no
    /// `threshold` parameter ([`crate::stated_thresholds`]).
    pub threshold: crate::ThresholdFallback,
    /// Which poses the paths are measured on.
    pub poses: crate::PoseSource,
}

/// One row of the per-run metrics frame ([`run_metrics`]), for code that
/// wants structs (the report, the JSON output).
#[derive(Debug, Clone, Serialize)]
pub struct RunMetrics {
    /// The run's id.
    pub run_id: String,
    /// The run's configuration.
    pub configuration: String,
    /// The run's `--group-by` value (its configuration by default).
    pub group: String,
    /// The run reached the source.
    pub success: bool,
    /// The robot whose path is the run's (team) result.
    pub robot: Option<u32>,
    /// Path length d_t of the result robot, metres.
    pub travelled_distance_m: Option<f64>,
    /// Upwind distance d_u (progress towards the source), metres.
    pub upwind_distance_m: Option<f64>,
    /// d_o = d_t / d_u (dimensionless; 1 is the straight path).
    pub distance_overhead: Option<f64>,
    /// Time from the start to the source, seconds (successful runs).
    pub time_to_target_s: Option<f64>,
    /// Share of the odor readings above the in-plume threshold, 0 to 1.
    pub ratio_in_plume: Option<f64>,
    /// The result robot's plume threshold (sensor units).
    pub plume_threshold: Option<f64>,
    /// Where it came from ([`crate::ThresholdSource::as_str`]), `none` if
    /// there is none.
    pub threshold_source: String,
    /// Which poses the path was measured on (`camera`, `simulation`,
    /// `odometry`, ...; see [`crate::PoseSource`]).
    pub poses: String,
    /// How the run ended, in words (its outcome's reason).
    pub outcome_reason: String,
    /// Why a failed run failed: `time limit`, `touched wall`, `gave up` or
    /// `other` ([`datasets::FailureCause`]); empty for a success.
    pub failure: String,
    /// d_u over the run's time, metres per second.
    pub upwind_speed_m_s: Option<f64>,
    /// d_t over the run's time, metres per second.
    pub mean_speed_m_s: Option<f64>,
    /// Why a metric is missing (reported, never silently averaged).
    pub problems: Vec<String>,
    /// The run's obstacle configuration ([`crate::obstacles_text`]; `none`).
    pub obstacles: String,
    /// The result robot's collisions with obstacles (its `collision`
    /// behaviour events); `None` if it recorded no behaviour at all.
    pub collisions: Option<u32>,
    /// Seconds the result robot spent wall following (from each
    /// `wall-following` behaviour to its next behaviour, or the run's
    /// end); `None` if it recorded no behaviour at all.
    pub wall_following_s: Option<f64>,
    /// A moving source's centre across the wind (y) when the result
    /// robot's path ended, metres: where d_u is measured to (see
    /// [`UpwindDistance`]); `None` for a still source.
    pub source_y_at_end_m: Option<f64>,
}

/// The per-run metrics frame's columns, in order.
pub const RUN_METRIC_COLUMNS: [&str; 22] = [
    "run_id",
    "configuration",
    "group",
    "success",
    "robot",
    "travelled_distance_m",
    "upwind_distance_m",
    "distance_overhead",
    "time_to_target_s",
    "ratio_in_plume",
    "upwind_speed_m_s",
    "mean_speed_m_s",
    "plume_threshold",
    "threshold_source",
    "poses",
    "outcome_reason",
    "failure",
    "problems",
    "obstacles",
    "collisions",
    "wall_following_s",
    "source_y_at_end_m",
];

/// Poses (`run_id`, `robot`, `t`, `x`, `y`; rows of a robot in time order)
/// to one row per run and robot: `samples` (finite poses), `non_finite`
/// (a pose with a NaN or infinite value), `t_first`, `x_first`, `y_first`,
/// `t_last`, `x_last`, `y_last`, `path_length_m` (over the finite poses,
/// after `smoothing`), and one column per `extra` aggregation (for example
/// `col("x").min().alias("x_min")`).
pub fn robot_paths(poses: LazyFrame, smoothing: Smoothing, extra: &[Expr]) -> LazyFrame {
    let finite = col("t")
        .is_finite()
        .and(col("x").is_finite())
        .and(col("y").is_finite());
    let ok = |c: &str| col(c).filter(col("finite"));
    let (x, y) = match smoothing {
        Smoothing::None => (ok("x"), ok("y")),
        Smoothing::MovingAverage(k) => {
            let window = |e: Expr| {
                e.rolling_mean(RollingOptionsFixedWindow {
                    window_size: k,
                    min_periods: k,
                    ..Default::default()
                })
            };
            (window(ok("x")), window(ok("y")))
        }
    };
    let step = |e: Expr| e.diff(lit(1), Default::default());
    let length = (step(x.clone()).pow(2) + step(y.clone()).pow(2))
        .sqrt()
        .sum()
        .alias("path_length_m");
    let mut aggregations = vec![
        col("finite").sum().cast(DataType::UInt32).alias("samples"),
        col("finite").not().any(true).alias("non_finite"),
        ok("t").first().alias("t_first"),
        ok("x").first().alias("x_first"),
        ok("y").first().alias("y_first"),
        ok("t").last().alias("t_last"),
        ok("x").last().alias("x_last"),
        ok("y").last().alias("y_last"),
        length,
    ];
    aggregations.extend_from_slice(extra);
    poses
        .with_column(finite.alias("finite"))
        .group_by([col("run_id"), col("robot")])
        .agg(aggregations)
}

/// [`robot_paths`] of a frame in memory. Without `extra` aggregations it
/// runs as one pass over the columns instead of a polars group-by: the
/// path length is a difference of consecutive poses within a group, which
/// polars evaluates group by group, and the pass is several times faster
/// (figures in analysis/README.md). The two agree to rounding (a test
/// checks it). Rows of a run must be contiguous, as in our files.
pub fn robot_paths_frame(
    poses: &DataFrame,
    smoothing: Smoothing,
    extra: &[Expr],
) -> PolarsResult<DataFrame> {
    if !extra.is_empty() {
        return robot_paths(poses.clone().lazy(), smoothing, extra).collect();
    }
    let ids = poses.column("run_id")?.str()?;
    let robots = poses.column("robot")?.u32()?;
    let floats = |name: &str| -> PolarsResult<Vec<f64>> {
        let c = poses.column(name)?.f64()?;
        Ok(c.iter().map(|v| v.unwrap_or(f64::NAN)).collect())
    };
    let (t, x, y) = (floats("t")?, floats("x")?, floats("y")?);
    let mut out = PathColumns::default();
    // The current run's robots, in order of appearance.
    let mut open: Vec<(u32, PathState)> = Vec::new();
    let mut current: Option<&str> = None;
    for (i, id) in ids.iter().enumerate() {
        let id = id.unwrap_or("");
        if current != Some(id) {
            if let Some(run) = current {
                for (robot, state) in open.drain(..) {
                    out.push(run, robot, state);
                }
            }
            current = Some(id);
        }
        let robot = robots.get(i).unwrap_or(u32::MAX);
        let k = match open.iter().position(|(r, _)| *r == robot) {
            Some(k) => k,
            None => {
                open.push((robot, PathState::default()));
                open.len() - 1
            }
        };
        open[k].1.add(t[i], x[i], y[i], smoothing);
    }
    if let Some(run) = current {
        for (robot, state) in open.drain(..) {
            out.push(run, robot, state);
        }
    }
    out.frame()
}

/// One robot's path so far, for [`robot_paths_frame`].
#[derive(Default)]
struct PathState {
    samples: u32,
    non_finite: bool,
    first: Option<(f64, f64, f64)>,
    last: Option<(f64, f64, f64)>,
    length: f64,
    window: std::collections::VecDeque<(f64, f64)>,
    sum: (f64, f64),
    previous: Option<(f64, f64)>,
}

impl PathState {
    fn add(&mut self, t: f64, x: f64, y: f64, smoothing: Smoothing) {
        if !(t.is_finite() && x.is_finite() && y.is_finite()) {
            self.non_finite = true;
            return;
        }
        self.samples += 1;
        self.first.get_or_insert((t, x, y));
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
            if let Some(q) = self.previous {
                let (dx, dy) = (p.0 - q.0, p.1 - q.1);
                self.length += (dx * dx + dy * dy).sqrt();
            }
            self.previous = Some(p);
        }
    }
}

/// [`robot_paths`]'s output columns, filled row by row.
#[derive(Default)]
struct PathColumns {
    run_id: Vec<String>,
    robot: Vec<u32>,
    samples: Vec<u32>,
    non_finite: Vec<bool>,
    first: [Vec<Option<f64>>; 3],
    last: [Vec<Option<f64>>; 3],
    length: Vec<f64>,
}

impl PathColumns {
    fn push(&mut self, run: &str, robot: u32, s: PathState) {
        self.run_id.push(run.to_string());
        self.robot.push(robot);
        self.samples.push(s.samples);
        self.non_finite.push(s.non_finite);
        for k in 0..3 {
            let pick = |p: Option<(f64, f64, f64)>| p.map(|p| [p.0, p.1, p.2][k]);
            self.first[k].push(pick(s.first));
            self.last[k].push(pick(s.last));
        }
        self.length.push(s.length);
    }

    fn frame(self) -> PolarsResult<DataFrame> {
        let n = self.run_id.len();
        let [tf, xf, yf] = self.first;
        let [tl, xl, yl] = self.last;
        DataFrame::new(
            n,
            vec![
                Column::new("run_id".into(), self.run_id),
                Column::new("robot".into(), self.robot),
                Column::new("samples".into(), self.samples),
                Column::new("non_finite".into(), self.non_finite),
                Column::new("t_first".into(), tf),
                Column::new("x_first".into(), xf),
                Column::new("y_first".into(), yf),
                Column::new("t_last".into(), tl),
                Column::new("x_last".into(), xl),
                Column::new("y_last".into(), yl),
                Column::new("path_length_m".into(), self.length),
            ],
        )
    }
}

/// Odor readings (`run_id`, `robot`, `t`, `value`) from each robot's
/// release on: those before its first pose (`poses`: `run_id`, `robot`,
/// `t`) are dropped, because a session takes its fresh-air baseline there,
/// before the robots start, and fresh air is no part of the search; a
/// robot without poses keeps all its readings.
pub fn odor_after_release(odor: LazyFrame, poses: LazyFrame) -> LazyFrame {
    let released = poses
        .group_by([col("run_id"), col("robot")])
        .agg([col("t").min().alias("released_t")]);
    odor.join(
        released,
        [col("run_id"), col("robot")],
        [col("run_id"), col("robot")],
        JoinArgs::new(JoinType::Left),
    )
    .filter(
        col("released_t")
            .is_null()
            .or(col("t").gt_eq(col("released_t"))),
    )
    .drop(by_name(["released_t"], true, false))
}

/// Odor readings (`run_id`, `robot`, `t`, `value`) with the robots'
/// thresholds ([`crate::thresholds_frame`]: `run_id`, `robot`,
/// `plume_threshold`, `threshold_source`, `threshold_missing`) to one row
/// per run and robot: `odor_readings`, `odor_non_finite`,
/// `ratio_in_plume` (the share of readings above the robot's threshold;
/// null without one) and the threshold's three columns.
pub fn robot_odor(odor: LazyFrame, thresholds: LazyFrame) -> LazyFrame {
    let threshold = col("plume_threshold").first();
    odor.join(
        thresholds.select([
            col("run_id"),
            col("robot"),
            col("plume_threshold"),
            col("threshold_source"),
            col("threshold_missing"),
        ]),
        [col("run_id"), col("robot")],
        [col("run_id"), col("robot")],
        JoinArgs::new(JoinType::Left),
    )
    .group_by([col("run_id"), col("robot")])
    .agg([
        len().cast(DataType::UInt32).alias("odor_readings"),
        col("value")
            .is_finite()
            .not()
            .any(true)
            .alias("odor_non_finite"),
        when(threshold.clone().is_null())
            .then(lit(NULL).cast(DataType::Float64))
            .otherwise(
                col("value")
                    .gt(threshold.clone())
                    .sum()
                    .cast(DataType::Float64)
                    / len().cast(DataType::Float64),
            )
            .alias("ratio_in_plume"),
        threshold.alias("plume_threshold"),
        col("threshold_source").first().alias("threshold_source"),
        col("threshold_missing").first().alias("threshold_missing"),
    ])
}

/// [`robot_odor`] of [`odor_after_release`] over frames in memory, as one
/// pass over the readings instead of a join and a group-by on run ids per
/// reading (at the odor board's rate a campaign has as many readings as
/// poses): `odor` (`run_id`, `robot`, `t`, `value`; rows of a run
/// contiguous), the `poses` the release times come from (`run_id`,
/// `robot`, `t`; empty: every reading is kept) and the robots' thresholds.
/// The same rows and values as the two queries (a test checks it),
/// comparisons in polars' total order (NaN above every number).
pub fn robot_odor_frame(
    odor: &DataFrame,
    poses: &DataFrame,
    thresholds: &[crate::RobotThreshold],
) -> PolarsResult<DataFrame> {
    let released = release_times(poses)?;
    let by_robot: std::collections::HashMap<(&str, u32), &crate::RobotThreshold> = thresholds
        .iter()
        .map(|t| ((t.run_id.as_str(), t.robot), t))
        .collect();
    let ids = odor.column("run_id")?.str()?;
    let robots = odor.column("robot")?.u32()?;
    let t = odor.column("t")?.f64()?;
    let value = odor.column("value")?.f64()?;
    let mut out = OdorColumns::default();
    // The current run's robots, in order of appearance.
    let mut open: Vec<OdorState> = Vec::new();
    let mut current: Option<&str> = None;
    let rows = ids
        .iter()
        .zip(robots.iter())
        .zip(t.iter().zip(value.iter()));
    for ((id, robot), (t, value)) in rows {
        let id = id.unwrap_or("");
        if current != Some(id) {
            if let Some(run) = current {
                out.push_all(run, &mut open);
            }
            current = Some(id);
        }
        // Null robots are grouped together (as polars does), under a number
        // no robot has.
        let robot = robot.unwrap_or(u32::MAX);
        let k = match open.iter().position(|s| s.robot == robot) {
            Some(k) => k,
            None => {
                let threshold = by_robot.get(&(id, robot)).copied();
                open.push(OdorState {
                    robot,
                    released: released.get(&(id, robot)).copied(),
                    threshold: threshold.and_then(|t| t.threshold),
                    source: threshold.map(|t| (t.source_text(), t.missing.clone())),
                    readings: 0,
                    non_finite: false,
                    above: 0,
                });
                open.len() - 1
            }
        };
        let state = &mut open[k];
        let kept = match (state.released, t) {
            (None, _) => true,
            (Some(r), Some(t)) => t.is_nan() || t >= r,
            (Some(_), None) => false,
        };
        if !kept {
            continue;
        }
        state.readings += 1;
        if let Some(v) = value {
            state.non_finite |= !v.is_finite();
            if let Some(th) = state.threshold {
                state.above += u32::from(!th.is_nan() && (v.is_nan() || v > th));
            }
        }
    }
    if let Some(run) = current {
        out.push_all(run, &mut open);
    }
    out.frame()
}

/// Each (run, robot)'s first pose time (the smallest `t`, NaN only if all
/// are; a robot whose times are all null has none), for [`robot_odor_frame`].
pub(crate) fn release_times(
    poses: &DataFrame,
) -> PolarsResult<std::collections::HashMap<(&str, u32), f64>> {
    let mut out: std::collections::HashMap<(&str, u32), f64> = Default::default();
    if poses.height() == 0 {
        return Ok(out);
    }
    let ids = poses.column("run_id")?.str()?;
    let robots = poses.column("robot")?.u32()?;
    let t = poses.column("t")?.f64()?;
    let mut open: Vec<(u32, f64)> = Vec::new();
    let mut current: Option<&str> = None;
    for ((id, robot), t) in ids.iter().zip(robots.iter()).zip(t.iter()) {
        let id = id.unwrap_or("");
        if current != Some(id) {
            if let Some(run) = current {
                out.extend(open.drain(..).map(|(robot, t)| ((run, robot), t)));
            }
            current = Some(id);
        }
        let Some(t) = t else { continue };
        let robot = robot.unwrap_or(u32::MAX);
        match open.iter_mut().find(|(r, _)| *r == robot) {
            // NaN loses to any number, as in polars' minimum.
            Some((_, m)) => {
                if m.is_nan() || t < *m {
                    *m = t;
                }
            }
            None => open.push((robot, t)),
        }
    }
    if let Some(run) = current {
        out.extend(open.drain(..).map(|(robot, t)| ((run, robot), t)));
    }
    Ok(out)
}

/// One robot's odor readings so far, for [`robot_odor_frame`].
struct OdorState {
    robot: u32,
    released: Option<f64>,
    threshold: Option<f64>,
    /// The threshold's source and why it is missing; `None`: the robot has
    /// no threshold entry at all.
    source: Option<(&'static str, Option<String>)>,
    readings: u32,
    non_finite: bool,
    above: u32,
}

/// [`robot_odor`]'s output columns, filled row by row.
#[derive(Default)]
struct OdorColumns {
    run_id: Vec<String>,
    robot: Vec<Option<u32>>,
    readings: Vec<u32>,
    non_finite: Vec<bool>,
    ratio: Vec<Option<f64>>,
    threshold: Vec<Option<f64>>,
    source: Vec<Option<&'static str>>,
    missing: Vec<Option<String>>,
}

impl OdorColumns {
    fn push_all(&mut self, run: &str, open: &mut Vec<OdorState>) {
        for s in open.drain(..) {
            // A robot whose readings all came before its release has no row.
            if s.readings == 0 {
                continue;
            }
            self.run_id.push(run.to_string());
            self.robot.push((s.robot != u32::MAX).then_some(s.robot));
            self.readings.push(s.readings);
            self.non_finite.push(s.non_finite);
            self.ratio
                .push(s.threshold.map(|_| s.above as f64 / s.readings as f64));
            self.threshold.push(s.threshold);
            let (source, missing) = match s.source {
                Some((source, missing)) => (Some(source), missing),
                None => (None, None),
            };
            self.source.push(source);
            self.missing.push(missing);
        }
    }

    fn frame(self) -> PolarsResult<DataFrame> {
        DataFrame::new(
            self.run_id.len(),
            vec![
                Column::new("run_id".into(), self.run_id),
                Column::new("robot".into(), self.robot),
                Column::new("odor_readings".into(), self.readings),
                Column::new("odor_non_finite".into(), self.non_finite),
                Column::new("ratio_in_plume".into(), self.ratio),
                Column::new("plume_threshold".into(), self.threshold),
                Column::new("threshold_source".into(), self.source),
                Column::new("threshold_missing".into(), self.missing),
            ],
        )
    }
}

/// The runs table ([`runs_frame`](crate::runs_frame)) with the outputs of
/// [`robot_paths`] and [`robot_odor`] to one row per run, in the runs
/// table's order: [`RUN_METRIC_COLUMNS`], the runs table's columns, the
/// result robot's path and odor columns (with any extra aggregation) and
/// the intermediate `start_distance`, `end_distance`, `upwind` and `time`. The result robot is the one that ended
/// closest to the source (the lowest id on a tie); a metric that cannot be
/// computed is null and `problems` says why ("; " between two).
pub fn run_metrics(
    runs: LazyFrame,
    paths: LazyFrame,
    odor: LazyFrame,
    options: &MetricOptions,
) -> LazyFrame {
    let sources = runs.clone().select([
        col("run_id"),
        col("source_x"),
        col("source_y"),
        col("source_crosswind_m"),
        col("source_speed_m_s"),
    ]);
    let end_distance = hypot(
        col("x_last") - col("source_x"),
        col("y_last") - col("source_y_end"),
    );
    // The team's result: the robot that ended closest to the source; a
    // robot with no finite pose only if no robot has one.
    let result_robot = paths
        .join(
            sources,
            [col("run_id")],
            [col("run_id")],
            JoinArgs::new(JoinType::Inner),
        )
        .with_column(source_y_at(col("t_last")).alias("source_y_end"))
        .with_column(end_distance.alias("end_distance"))
        .sort_by_exprs(
            [col("run_id"), col("end_distance"), col("robot")],
            SortMultipleOptions::new().with_nulls_last(true),
        )
        .group_by([col("run_id")])
        .agg([all().exclude_cols(["run_id"]).as_expr().first()])
        .drop(by_name(
            [
                "source_x",
                "source_y",
                "source_crosswind_m",
                "source_speed_m_s",
            ],
            true,
            false,
        ));
    let success = col("success");
    let robot_text = || col("robot").cast(DataType::String);
    let path_problem = {
        let mut p = when(col("robot").is_null())
            .then(lit("no poses"))
            .when(col("non_finite"))
            .then(concat_str(
                [lit("robot "), robot_text(), lit(": non-finite pose values")],
                "",
                false,
            ))
            .when(col("samples").lt(lit(2u32)))
            .then(concat_str(
                [
                    lit("robot "),
                    robot_text(),
                    lit(": "),
                    col("samples").cast(DataType::String),
                    lit(" pose sample(s)"),
                ],
                "",
                false,
            ));
        if let Smoothing::MovingAverage(k) = options.smoothing {
            p = p
                .when(col("samples").lt(lit(k as u32 + 1)))
                .then(concat_str(
                    [
                        lit("robot "),
                        robot_text(),
                        lit(": "),
                        col("samples").cast(DataType::String),
                        lit(format!(" poses, fewer than the smoothing window {k} + 1")),
                    ],
                    "",
                    false,
                ));
        }
        p.otherwise(lit(NULL).cast(DataType::String))
    };
    let valid_path = col("path_problem").is_null();
    let time = when(success.clone())
        .then(coalesce(&[
            col("outcome_time_s"),
            col("t_last") - col("t_first"),
        ]))
        .otherwise(col("t_last") - col("t_first"));
    let progress_problem = when(col("start_distance").lt_eq(col("source_radius")))
        .then(lit("the robot started inside the source area"))
        .when(col("upwind").lt_eq(lit(1e-9)))
        .then(concat_str(
            [
                lit("no upwind progress (d_u = "),
                col("upwind")
                    .round(3, RoundMode::HalfAwayFromZero)
                    .cast(DataType::String),
                lit(" m)"),
            ],
            "",
            false,
        ))
        .otherwise(lit(NULL).cast(DataType::String));
    let odor_problem = when(col("odor_readings").fill_null(lit(0u32)).eq(lit(0u32)))
        .then(concat_str(
            [lit("robot "), robot_text(), lit(": no odor readings")],
            "",
            false,
        ))
        .when(col("odor_non_finite"))
        .then(concat_str(
            [lit("robot "), robot_text(), lit(": non-finite odor values")],
            "",
            false,
        ))
        .when(col("plume_threshold").is_null())
        .then(concat_str(
            [
                lit("robot "),
                robot_text(),
                lit(": no odor threshold, no ratio in plume: "),
                col("threshold_missing").fill_null(lit("none stated")),
            ],
            "",
            false,
        ))
        .otherwise(lit(NULL).cast(DataType::String));
    let only = |condition: Expr, value: Expr| when(condition).then(value).otherwise(lit(NULL));
    let has_overhead = valid_path.clone().and(col("progress_problem").is_null());
    let positive_time = col("time").gt(lit(0.0));
    runs.join(
        result_robot,
        [col("run_id")],
        [col("run_id")],
        JoinArgs::new(JoinType::Left),
    )
    .join(
        odor,
        [col("run_id"), col("robot")],
        [col("run_id"), col("robot")],
        JoinArgs::new(JoinType::Left),
    )
    .with_columns([
        path_problem.alias("path_problem"),
        start_distance().alias("start_distance"),
        time.alias("time"),
    ])
    .with_column(upwind(success.clone(), options).alias("upwind"))
    .with_columns([
        only(valid_path.clone(), progress_problem).alias("progress_problem"),
        only(valid_path.clone(), odor_problem).alias("odor_problem"),
    ])
    .with_columns([
        only(valid_path.clone(), col("path_length_m")).alias("travelled_distance_m"),
        only(valid_path.clone(), col("upwind")).alias("upwind_distance_m"),
        only(has_overhead.clone(), col("path_length_m") / col("upwind")).alias("distance_overhead"),
        only(valid_path.clone().and(success), col("time")).alias("time_to_target_s"),
        only(
            valid_path.clone().and(col("odor_problem").is_null()),
            col("ratio_in_plume"),
        )
        .alias("ratio_in_plume"),
        only(
            has_overhead.and(positive_time.clone()),
            col("upwind") / col("time"),
        )
        .alias("upwind_speed_m_s"),
        only(
            valid_path.and(positive_time),
            col("path_length_m") / col("time"),
        )
        .alias("mean_speed_m_s"),
        concat_str(
            [
                col("path_problem"),
                col("progress_problem"),
                col("odor_problem"),
            ],
            "; ",
            true,
        )
        .alias("problems"),
        only(col("source_crosswind_m").is_not_null(), col("source_y_end"))
            .alias("source_y_at_end_m"),
    ])
    .sort(["run_index"], Default::default())
}

/// Where a moving source's centre was across the wind at time `t` (a
/// column of seconds): [`datasets::SourceMotion::offset_at`] on the runs
/// table's `source_crosswind_m` and `source_speed_m_s` added to
/// `source_y`; `source_y` itself for a still source (those null).
fn source_y_at(t: Expr) -> Expr {
    let (stroke, speed) = (col("source_crosswind_m"), col("source_speed_m_s"));
    // Distance along the stroke from its -y end, folded at the ends.
    let elapsed = when(t.clone().gt(lit(0.0))).then(t).otherwise(lit(0.0));
    let s = (speed.clone() * elapsed + stroke.clone() / lit(2.0)) % (lit(2.0) * stroke.clone());
    let along = when(s.clone().lt_eq(stroke.clone()))
        .then(s.clone())
        .otherwise(lit(2.0) * stroke.clone() - s);
    let moving = stroke.clone().gt(lit(0.0)).and(speed.gt(lit(0.0)));
    when(moving.fill_null(lit(false)))
        .then(col("source_y") + along - stroke / lit(2.0))
        .otherwise(col("source_y"))
}

/// |first pose - source| over `x_first`, `y_first`, `source_x` and
/// `source_y_end` (the source where it was when the robot's path ended).
fn start_distance() -> Expr {
    hypot(
        col("x_first") - col("source_x"),
        col("y_first") - col("source_y_end"),
    )
}

/// The upwind distance d_u over `start_distance` and `end_distance`: the
/// start's distance less the end's, the end's 0 where `reached` (the
/// robot reached the source), both measured to where
/// [`MetricOptions::upwind_distance`] says.
fn upwind(reached: Expr, options: &MetricOptions) -> Expr {
    let reach = match options.upwind_distance {
        UpwindDistance::ToSource => lit(0.0),
        UpwindDistance::ToTargetEdge { robot_radius_m } => {
            col("source_radius") + lit(robot_radius_m)
        }
    };
    let end = when(reached).then(lit(0.0)).otherwise({
        let beyond = col("end_distance") - reach.clone();
        when(beyond.clone().gt(lit(0.0)))
            .then(beyond)
            .otherwise(lit(0.0))
    });
    (col("start_distance") - reach) - end
}

/// sqrt(a^2 + b^2) (polars has no hypot).
fn hypot(a: Expr, b: Expr) -> Expr {
    (a.pow(2) + b.pow(2)).sqrt()
}

/// The per-run metrics frame's rows as structs.
pub fn run_metrics_rows(frame: &DataFrame) -> PolarsResult<Vec<RunMetrics>> {
    let reader = ColumnReader(frame);
    let text = |name: &str| reader.text(name);
    let number = |name: &str| reader.numbers(name);
    let (run_id, configuration, group, problems) = (
        text("run_id")?,
        text("configuration")?,
        text("group")?,
        text("problems")?,
    );
    let (threshold_source, poses, outcome_reason, failure) = (
        text("threshold_source")?,
        text("poses")?,
        text("outcome_reason")?,
        text("failure")?,
    );
    let plume_threshold = number("plume_threshold")?;
    let (wall_following_s, source_y_at_end_m) =
        (number("wall_following_s")?, number("source_y_at_end_m")?);
    let obstacles = text("obstacles")?;
    let collisions = reader.counts("collisions")?;
    let success = reader.flags("success")?;
    let robot: Vec<Option<u32>> = frame.column("robot")?.u32()?.iter().collect();
    let columns: Vec<Vec<Option<f64>>> = RUN_METRIC_COLUMNS[5..12]
        .iter()
        .map(|c| number(c))
        .collect::<PolarsResult<_>>()?;
    Ok((0..frame.height())
        .map(|i| RunMetrics {
            run_id: run_id[i].clone(),
            configuration: configuration[i].clone(),
            group: group[i].clone(),
            success: success[i],
            robot: robot[i],
            travelled_distance_m: columns[0][i],
            upwind_distance_m: columns[1][i],
            distance_overhead: columns[2][i],
            time_to_target_s: columns[3][i],
            ratio_in_plume: columns[4][i],
            upwind_speed_m_s: columns[5][i],
            mean_speed_m_s: columns[6][i],
            plume_threshold: plume_threshold[i],
            threshold_source: match threshold_source[i].as_str() {
                "" => "none".into(),
                s => s.into(),
            },
            poses: poses[i].clone(),
            outcome_reason: outcome_reason[i].clone(),
            failure: failure[i].clone(),
            problems: problems[i]
                .split("; ")
                .filter(|p| !p.is_empty())
                .map(str::to_string)
                .collect(),
            obstacles: obstacles[i].clone(),
            collisions: collisions[i],
            wall_following_s: wall_following_s[i],
            source_y_at_end_m: source_y_at_end_m[i],
        })
        .collect())
}

/// The behaviour a collision with an obstacle is recorded as: an event
/// (the algorithm goes on as it was), so counted, never a mode (the
/// simulator's `sim::engine` records it so).
pub const COLLISION_BEHAVIOUR: &str = "collision";
/// The behaviour a robot is in while it follows an obstacle's edge
/// (3.4.2; the simulator's `sim::obstacle_handling`), until its next
/// behaviour change.
pub const WALL_FOLLOWING_BEHAVIOUR: &str = "wall-following";

/// Behaviour changes (`run_id`, `robot`, `t`, `behaviour`; rows of a run
/// contiguous and in time order, as in our files) of the runs `runs` to
/// one row per run and robot with any: `collisions` (its
/// [`COLLISION_BEHAVIOUR`] events) and `wall_following_s` (the time from
/// each [`WALL_FOLLOWING_BEHAVIOUR`] change to the robot's next change
/// that is not a collision, or to the run's end: its outcome's time, else
/// its duration).
pub fn robot_behaviour_frame(
    behaviour: &DataFrame,
    runs: &[crate::RunRecord],
) -> PolarsResult<DataFrame> {
    let ends: std::collections::HashMap<&str, f64> = runs
        .iter()
        .map(|r| (r.run_id.as_str(), r.outcome_time_s.unwrap_or(r.duration_s)))
        .collect();
    let robots = behaviour.column("robot")?.u32()?;
    let t = behaviour.column("t")?.f64()?;
    let names = behaviour.column("behaviour")?.str()?;
    let (mut ids, mut robot_ids, mut collisions, mut following) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for (run, start, end) in crate::input::run_spans(behaviour)? {
        // Per robot in order of appearance: collisions, seconds so far,
        // and since when it follows an edge.
        let mut open: Vec<(u32, u32, f64, Option<f64>)> = Vec::new();
        for i in start..end {
            let (Some(robot), Some(t)) = (robots.get(i), t.get(i)) else {
                continue;
            };
            let k = match open.iter().position(|o| o.0 == robot) {
                Some(k) => k,
                None => {
                    open.push((robot, 0, 0.0, None));
                    open.len() - 1
                }
            };
            let state = &mut open[k];
            match names.get(i) {
                Some(COLLISION_BEHAVIOUR) => state.1 += 1,
                Some(WALL_FOLLOWING_BEHAVIOUR) => {
                    state.3.get_or_insert(t);
                }
                _ => {
                    if let Some(since) = state.3.take() {
                        state.2 += t - since;
                    }
                }
            }
        }
        let run_end = ends.get(run).copied();
        for (robot, n, mut seconds, since) in open {
            if let (Some(since), Some(end)) = (since, run_end) {
                seconds += (end - since).max(0.0);
            }
            ids.push(run.to_string());
            robot_ids.push(robot);
            collisions.push(n);
            following.push(seconds);
        }
    }
    DataFrame::new(
        ids.len(),
        vec![
            Column::new("run_id".into(), ids),
            Column::new("robot".into(), robot_ids),
            Column::new("collisions".into(), collisions),
            Column::new("wall_following_s".into(), following),
        ],
    )
}

/// The per-robot metrics frame's columns, in order (`robots.csv`): each
/// robot of each run, the team's result robot marked, with its place in
/// the team ([`crate::robot_places`]).
pub const ROBOT_METRIC_COLUMNS: [&str; 15] = [
    "run_id",
    "configuration",
    "group",
    "success",
    "robot",
    "result",
    "formation_start",
    "place_index",
    "place",
    "travelled_distance_m",
    "upwind_distance_m",
    "distance_overhead",
    "collisions",
    "wall_following_s",
    "start_left_m",
];

/// One robot's path in a run against the source, for every robot of a
/// team (thesis Figure 5.4: each robot's distance overhead by its place in
/// the formation): the runs table, the paths of [`robot_paths`] (with the
/// behaviour columns of [`robot_behaviour_frame`] joined on) and the
/// per-run frame of [`run_metrics`] (its `robot`, the result robot) to one
/// row per run and robot with `result` (the team's result robot),
/// `travelled_distance_m`, `upwind_distance_m` and `distance_overhead`.
/// d_u is the run's definition: the end term is 0 for the result robot of
/// a successful run only (the others stopped where the run stopped); a
/// path too short or not finite, or without upwind progress, has no d_o.
pub fn robot_metrics(
    runs: LazyFrame,
    paths: LazyFrame,
    results: LazyFrame,
    options: &MetricOptions,
) -> LazyFrame {
    let shortest = match options.smoothing {
        Smoothing::None => 2u32,
        Smoothing::MovingAverage(k) => (k as u32 + 1).max(2),
    };
    let valid = col("non_finite")
        .not()
        .and(col("samples").gt_eq(lit(shortest)));
    let only = |condition: Expr, value: Expr| when(condition).then(value).otherwise(lit(NULL));
    paths
        .join(
            runs.select([
                col("run_id"),
                col("run_index"),
                col("configuration"),
                col("group"),
                col("success"),
                col("source_x"),
                col("source_y"),
                col("source_radius"),
                col("source_crosswind_m"),
                col("source_speed_m_s"),
            ]),
            [col("run_id")],
            [col("run_id")],
            JoinArgs::new(JoinType::Inner),
        )
        .join(
            results.select([col("run_id"), col("robot").alias("result_robot")]),
            [col("run_id")],
            [col("run_id")],
            JoinArgs::new(JoinType::Left),
        )
        .with_columns([
            col("robot")
                .eq(col("result_robot"))
                .fill_null(lit(false))
                .alias("result"),
            source_y_at(col("t_last")).alias("source_y_end"),
        ])
        .with_columns([
            start_distance().alias("start_distance"),
            hypot(
                col("x_last") - col("source_x"),
                col("y_last") - col("source_y_end"),
            )
            .alias("end_distance"),
        ])
        .with_column(upwind(col("success").and(col("result")), options).alias("upwind"))
        .with_columns([
            only(valid.clone(), col("path_length_m")).alias("travelled_distance_m"),
            only(valid.clone(), col("upwind")).alias("upwind_distance_m"),
            only(
                valid.and(col("upwind").gt(lit(1e-9))),
                col("path_length_m") / col("upwind"),
            )
            .alias("distance_overhead"),
        ])
        .sort(["run_index", "robot"], Default::default())
}

/// One row of the per-robot metrics frame ([`robot_metrics`] with
/// [`crate::robot_places`]): one robot of one run.
#[derive(Debug, Clone, Serialize)]
pub struct RobotMetrics {
    /// The run's id.
    pub run_id: String,
    /// The run's configuration.
    pub configuration: String,
    /// The run's `--group-by` value.
    pub group: String,
    /// The run (the team) reached the source.
    pub success: bool,
    /// The robot's id.
    pub robot: u32,
    /// It is the team's result robot (the run's row in `runs.csv`).
    pub result: bool,
    /// The run's `formation_start` (`left`, `middle`, `right`), if it
    /// released a crosswind line.
    pub formation_start: Option<String>,
    /// Its place in the team from where it started, 0 first
    /// ([`crate::robot_places`]).
    pub place_index: Option<u32>,
    /// That place in words (`left`, `middle`, `right`, ...).
    pub place: String,
    /// Its path length d_t, metres.
    pub travelled_distance_m: Option<f64>,
    /// Its upwind distance d_u, metres.
    pub upwind_distance_m: Option<f64>,
    /// Its d_t / d_u.
    pub distance_overhead: Option<f64>,
    /// Its collisions with obstacles.
    pub collisions: Option<u32>,
    /// Its seconds of wall following.
    pub wall_following_s: Option<f64>,
    /// How far left of the source (facing upwind) it started, metres.
    pub start_left_m: Option<f64>,
}

/// The per-robot metrics frame's rows as structs.
pub fn robot_metrics_rows(frame: &DataFrame) -> PolarsResult<Vec<RobotMetrics>> {
    let reader = ColumnReader(frame);
    let text = |name: &str| reader.text(name);
    let (run_id, configuration, group, place) = (
        text("run_id")?,
        text("configuration")?,
        text("group")?,
        text("place")?,
    );
    let formation_start: Vec<Option<String>> = frame
        .column("formation_start")?
        .str()?
        .iter()
        .map(|v| v.map(str::to_string))
        .collect();
    let (success, result) = (reader.flags("success")?, reader.flags("result")?);
    let count = |name: &str| reader.counts(name);
    let (robot, place_index, collisions) =
        (count("robot")?, count("place_index")?, count("collisions")?);
    let numbers: Vec<Vec<Option<f64>>> = [
        "travelled_distance_m",
        "upwind_distance_m",
        "distance_overhead",
        "wall_following_s",
        "start_left_m",
    ]
    .iter()
    .map(|c| reader.numbers(c))
    .collect::<PolarsResult<_>>()?;
    Ok((0..frame.height())
        .map(|i| RobotMetrics {
            run_id: run_id[i].clone(),
            configuration: configuration[i].clone(),
            group: group[i].clone(),
            success: success[i],
            robot: robot[i].unwrap_or(u32::MAX),
            result: result[i],
            formation_start: formation_start[i].clone(),
            place_index: place_index[i],
            place: place[i].clone(),
            travelled_distance_m: numbers[0][i],
            upwind_distance_m: numbers[1][i],
            distance_overhead: numbers[2][i],
            collisions: collisions[i],
            wall_following_s: numbers[3][i],
            start_left_m: numbers[4][i],
        })
        .collect())
}

/// A frame's columns as vectors, for the rows-as-structs functions.
struct ColumnReader<'a>(&'a DataFrame);

impl ColumnReader<'_> {
    /// A text column, empty where null.
    fn text(&self, name: &str) -> PolarsResult<Vec<String>> {
        Ok(self
            .0
            .column(name)?
            .str()?
            .iter()
            .map(|v| v.unwrap_or("").to_string())
            .collect())
    }

    /// A numeric column as f64.
    fn numbers(&self, name: &str) -> PolarsResult<Vec<Option<f64>>> {
        Ok(self
            .0
            .column(name)?
            .cast(&DataType::Float64)?
            .f64()?
            .iter()
            .collect())
    }

    /// An integer column as u32.
    fn counts(&self, name: &str) -> PolarsResult<Vec<Option<u32>>> {
        Ok(self
            .0
            .column(name)?
            .cast(&DataType::UInt32)?
            .u32()?
            .iter()
            .collect())
    }

    /// A boolean column, false where null.
    fn flags(&self, name: &str) -> PolarsResult<Vec<bool>> {
        Ok(self
            .0
            .column(name)?
            .bool()?
            .iter()
            .map(|v| v.unwrap_or(false))
            .collect())
    }
}
