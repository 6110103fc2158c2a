use std::collections::{BTreeMap, HashMap, HashSet};
use std::path::{Path, PathBuf};

use serde::Serialize;

use crate::dataset::LoadedRun;
use crate::model::{Run, Stream};

/// How bad a finding is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Severity {
    /// The data is wrong or unusable for analysis (time going backwards, a
    /// run without poses, a damaged file); `validate` fails.
    Error,
    /// Suspicious or incomplete but usable (no odor or wind stream).
    Warning,
}

/// One problem found, located as precisely as possible.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Finding {
    /// Error or warning.
    pub severity: Severity,
    /// The run file (or export folder) the finding is in.
    pub file: PathBuf,
    /// The run, when the finding is about one.
    pub run_id: Option<String>,
    /// The stream, when the finding is about one.
    pub stream: Option<Stream>,
    /// Index of the sample within its stream (file order).
    pub index: Option<usize>,
    /// Short machine-readable name of the check (`non_monotonic_time`, ...).
    pub check: &'static str,
    /// What is wrong, in words, with the values involved.
    pub message: String,
}

impl std::fmt::Display for Finding {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let sev = match self.severity {
            Severity::Error => "error",
            Severity::Warning => "warning",
        };
        write!(f, "{sev}: {}", self.file.display())?;
        if let Some(r) = &self.run_id {
            write!(f, ": run {r}")?;
        }
        if let Some(s) = self.stream {
            write!(f, ": {s}")?;
        }
        if let Some(i) = self.index {
            write!(f, "[{i}]")?;
        }
        write!(f, ": {} ({})", self.message, self.check)
    }
}

/// Physical limits the checks use.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Limits {
    /// Fastest a robot can move (the Khepera III tops out near 30 cm/s).
    pub max_speed_m_s: f64,
    /// Position noise allowed on top of `max_speed * dt` (camera jitter).
    pub jump_tolerance_m: f64,
    /// How far outside the arena a pose may lie (tracking of a robot at the wall).
    pub arena_margin_m: f64,
    /// How far from the source disc a successful robot's centre may stay: a
    /// run succeeds when the robot's body touches the source area, so its
    /// radius (6 cm for a Khepera III) plus tracking error.
    pub source_margin_m: f64,
    /// At most this many findings of one check per run are listed; the rest are counted.
    pub max_findings_per_check: usize,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            max_speed_m_s: 0.30,
            jump_tolerance_m: 0.05,
            arena_margin_m: 0.10,
            source_margin_m: 0.10,
            max_findings_per_check: 10,
        }
    }
}

/// The checks of a whole dataset.
#[derive(Debug, Clone, Serialize)]
pub struct ValidationReport {
    /// Runs checked.
    pub runs: usize,
    /// Number of `findings` of severity error.
    pub errors: usize,
    /// Number of `findings` of severity warning.
    pub warnings: usize,
    /// Every finding: per run, check and stream at most
    /// [`Limits::max_findings_per_check`], then one that counts the rest.
    pub findings: Vec<Finding>,
}

impl ValidationReport {
    /// Whether the dataset passed: no errors (warnings allowed).
    pub fn ok(&self) -> bool {
        self.errors == 0
    }
}

struct Collector<'a> {
    file: &'a Path,
    run_id: Option<&'a str>,
    limits: Limits,
    per_check: HashMap<(&'static str, Option<Stream>), usize>,
    findings: Vec<Finding>,
}

impl Collector<'_> {
    fn add(
        &mut self,
        severity: Severity,
        check: &'static str,
        stream: Option<Stream>,
        index: Option<usize>,
        message: String,
    ) {
        let n = self.per_check.entry((check, stream)).or_insert(0);
        *n += 1;
        if *n <= self.limits.max_findings_per_check {
            self.findings.push(Finding {
                severity,
                file: self.file.to_path_buf(),
                run_id: self.run_id.map(str::to_string),
                stream,
                index,
                check,
                message,
            });
        }
    }

    fn finish(mut self) -> Vec<Finding> {
        let mut extra: Vec<_> = self
            .per_check
            .iter()
            .filter(|(_, &n)| n > self.limits.max_findings_per_check)
            .map(|(&(check, stream), &n)| (check, stream, n))
            .collect();
        extra.sort();
        for (check, stream, n) in extra {
            let severity = self
                .findings
                .iter()
                .find(|f| f.check == check && f.stream == stream)
                .map_or(Severity::Error, |f| f.severity);
            self.findings.push(Finding {
                severity,
                file: self.file.to_path_buf(),
                run_id: self.run_id.map(str::to_string),
                stream,
                index: None,
                check,
                message: format!(
                    "{} more like the above not listed",
                    n - self.limits.max_findings_per_check
                ),
            });
        }
        self.findings
    }
}

/// Checks one run. `file` names it in the findings.
pub fn validate_run(run: &Run, file: &Path, limits: Limits) -> Vec<Finding> {
    use Severity::*;
    let m = &run.metadata;
    let mut c = Collector {
        file,
        run_id: Some(&m.run_id),
        limits,
        per_check: HashMap::new(),
        findings: vec![],
    };

    let finite = |v: f64| v.is_finite();
    if !(finite(m.arena.length_m)
        && finite(m.arena.width_m)
        && m.arena.length_m > 0.0
        && m.arena.width_m > 0.0)
    {
        c.add(
            Error,
            "bad_arena",
            None,
            None,
            format!(
                "arena {} m x {} m is not a positive size",
                m.arena.length_m, m.arena.width_m
            ),
        );
    }
    if !(finite(m.source.radius_m) && m.source.radius_m > 0.0) {
        c.add(
            Error,
            "bad_source",
            None,
            None,
            format!("source radius {} m is not positive", m.source.radius_m),
        );
    }
    if !m.arena.contains(m.source.x, m.source.y, 0.0) {
        c.add(
            Error,
            "bad_source",
            None,
            None,
            format!(
                "source ({}, {}) lies outside the arena",
                m.source.x, m.source.y
            ),
        );
    }
    if !(finite(m.duration_s) && m.duration_s >= 0.0) {
        c.add(
            Error,
            "bad_duration",
            None,
            None,
            format!("duration {} s is not a non-negative number", m.duration_s),
        );
    }
    if m.robots.is_empty() {
        c.add(
            Error,
            "no_robots",
            None,
            None,
            "the run lists no robots".into(),
        );
    }
    if run.poses.is_empty() {
        c.add(
            Error,
            "missing_stream",
            Some(Stream::Poses),
            None,
            "the run has no poses".into(),
        );
    }
    for (stream, n) in [
        (Stream::Odor, run.odor.len()),
        (Stream::Wind, run.wind.len()),
    ] {
        if n == 0 {
            c.add(
                Warning,
                "missing_stream",
                Some(stream),
                None,
                format!("the run has no {stream} readings"),
            );
        }
    }
    let listed: HashSet<u32> = m.robots.iter().copied().collect();
    for robot in &m.robots {
        if !run.poses.is_empty() && !run.poses.iter().any(|p| p.robot == *robot) {
            c.add(
                Error,
                "missing_stream",
                Some(Stream::Poses),
                None,
                format!("robot {robot} has no poses"),
            );
        }
    }

    // Time checks shared by all streams.
    let check_times =
        |c: &mut Collector, stream: Stream, samples: &mut dyn Iterator<Item = (u32, f64)>| {
            let mut last: BTreeMap<u32, f64> = BTreeMap::new();
            for (i, (robot, t)) in samples.enumerate() {
                if stream != Stream::DeviceEvents && !listed.contains(&robot) {
                    c.add(
                        Error,
                        "unknown_robot",
                        Some(stream),
                        Some(i),
                        format!("robot {robot} is not in the run's robot list"),
                    );
                }
                if !t.is_finite() {
                    c.add(
                        Error,
                        "not_finite",
                        Some(stream),
                        Some(i),
                        format!("t is {t}"),
                    );
                    continue;
                }
                if t < 0.0 {
                    c.add(
                        Error,
                        "negative_time",
                        Some(stream),
                        Some(i),
                        format!("t = {t} s is before the run's start"),
                    );
                }
                if m.duration_s.is_finite() && t > m.duration_s + 1.0 {
                    c.add(
                        Warning,
                        "after_end",
                        Some(stream),
                        Some(i),
                        format!("t = {t} s is after the run's end ({} s)", m.duration_s),
                    );
                }
                if let Some(prev) = last.insert(robot, t) {
                    if t < prev {
                        c.add(
                            Error,
                            "non_monotonic_time",
                            Some(stream),
                            Some(i),
                            format!("t = {t} s comes after t = {prev} s (robot {robot})"),
                        );
                    }
                }
            }
        };
    check_times(
        &mut c,
        Stream::Poses,
        &mut run.poses.iter().map(|s| (s.robot, s.t)),
    );
    check_times(
        &mut c,
        Stream::Odor,
        &mut run.odor.iter().map(|s| (s.robot, s.t)),
    );
    check_times(
        &mut c,
        Stream::Wind,
        &mut run.wind.iter().map(|s| (s.robot, s.t)),
    );
    check_times(
        &mut c,
        Stream::DeviceEvents,
        &mut run.device_events.iter().map(|s| (0, s.t)),
    );
    check_times(
        &mut c,
        Stream::Behaviour,
        &mut run.behaviour.iter().map(|s| (s.robot, s.t)),
    );

    let mut previous: HashMap<u32, (f64, f64, f64)> = HashMap::new();
    for (i, p) in run.poses.iter().enumerate() {
        for (name, v) in [("x", p.x), ("y", p.y), ("heading", p.heading)] {
            if !v.is_finite() {
                c.add(
                    Error,
                    "not_finite",
                    Some(Stream::Poses),
                    Some(i),
                    format!("{name} is {v}"),
                );
            }
        }
        if let Some(q) = p.quality {
            if !q.is_finite() {
                c.add(
                    Error,
                    "not_finite",
                    Some(Stream::Poses),
                    Some(i),
                    format!("quality is {q}"),
                );
            }
        }
        if !(p.t.is_finite() && p.x.is_finite() && p.y.is_finite()) {
            continue;
        }
        if !m.arena.contains(p.x, p.y, limits.arena_margin_m) {
            c.add(
                Error,
                "outside_arena",
                Some(Stream::Poses),
                Some(i),
                format!(
                    "robot {} at ({:.3}, {:.3}) m is outside the {} m x {} m arena",
                    p.robot, p.x, p.y, m.arena.length_m, m.arena.width_m
                ),
            );
        }
        if let Some((t0, x0, y0)) = previous.insert(p.robot, (p.t, p.x, p.y)) {
            let dt = (p.t - t0).max(0.0);
            let d = (p.x - x0).hypot(p.y - y0);
            if d > limits.max_speed_m_s * dt + limits.jump_tolerance_m {
                c.add(
                    Error,
                    "impossible_jump",
                    Some(Stream::Poses),
                    Some(i),
                    format!(
                        "robot {} moved {:.3} m in {:.3} s ({:.2} m/s; the limit is {} m/s)",
                        p.robot,
                        d,
                        dt,
                        if dt > 0.0 { d / dt } else { f64::INFINITY },
                        limits.max_speed_m_s
                    ),
                );
            }
        }
    }
    for (i, o) in run.odor.iter().enumerate() {
        if !o.value.is_finite() {
            c.add(
                Error,
                "not_finite",
                Some(Stream::Odor),
                Some(i),
                format!("value is {}", o.value),
            );
        }
    }
    for (i, w) in run.wind.iter().enumerate() {
        let raw = w.raw.into_iter().flatten();
        for (name, v) in [("angle", w.angle), ("confidence", w.confidence)]
            .into_iter()
            .chain(raw.map(|v| ("raw", v)))
        {
            if !v.is_finite() {
                c.add(
                    Error,
                    "not_finite",
                    Some(Stream::Wind),
                    Some(i),
                    format!("{name} is {v}"),
                );
            }
        }
    }
    if m.outcome.kind == crate::OutcomeKind::Success {
        let reach = m.source.radius_m + limits.source_margin_m;
        let reached = run
            .poses
            .iter()
            .any(|p| (p.x - m.source.x).hypot(p.y - m.source.y) <= reach);
        if !run.poses.is_empty() && !reached {
            c.add(
                Warning,
                "success_not_reached",
                Some(Stream::Poses),
                None,
                "the outcome is success but no pose is within the source radius".into(),
            );
        }
    }
    c.finish()
}

/// Checks every run of a dataset: each file's own findings, damage reports,
/// and run ids used twice.
pub fn validate_dataset(
    runs: impl IntoIterator<Item = Result<LoadedRun, crate::DatasetError>>,
    limits: Limits,
    mut progress: impl FnMut(),
) -> ValidationReport {
    let mut findings = vec![];
    let mut seen: HashMap<String, PathBuf> = HashMap::new();
    let mut count = 0;
    for loaded in runs {
        progress();
        let loaded = match loaded {
            Ok(l) => l,
            Err(e) => {
                let file = match &e {
                    crate::DatasetError::Run(r) => error_path(r),
                    _ => PathBuf::new(),
                };
                findings.push(Finding {
                    severity: Severity::Error,
                    file,
                    run_id: None,
                    stream: None,
                    index: None,
                    check: "unreadable",
                    message: e.to_string(),
                });
                continue;
            }
        };
        count += 1;
        let run_id = &loaded.run.metadata.run_id;
        let finding = |check, message| Finding {
            severity: Severity::Error,
            file: loaded.source.clone(),
            run_id: Some(run_id.clone()),
            stream: None,
            index: None,
            check,
            message,
        };
        if let Some(d) = &loaded.damage {
            findings.push(finding("damaged_file", d.to_string()));
        } else if !loaded.finished {
            findings.push(finding("unfinished", "the recording did not finish".into()));
        }
        if let Some(first) = seen.insert(run_id.clone(), loaded.source.clone()) {
            findings.push(finding(
                "duplicate_run_id",
                format!("run id also used by {}", first.display()),
            ));
        }
        findings.extend(validate_run(&loaded.run, &loaded.source, limits));
    }
    let errors = findings
        .iter()
        .filter(|f| f.severity == Severity::Error)
        .count();
    ValidationReport {
        runs: count,
        errors,
        warnings: findings.len() - errors,
        findings,
    }
}

fn error_path(e: &crate::runlog::RunReadError) -> PathBuf {
    use crate::runlog::RunReadError::*;
    match e {
        Io { path, .. }
        | Empty { path }
        | NotMcap { path }
        | NoRunMetadata { path, .. }
        | BadMetadata { path, .. }
        | Corrupt { path, .. } => path.clone(),
    }
}
