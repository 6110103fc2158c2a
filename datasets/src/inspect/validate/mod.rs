//! [`validate_run`] chains the families of checks (`checks.rs`, one
//! function each); the run's findings are capped per check (`collector.rs`).

mod checks;
mod collector;

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use serde::Serialize;

use self::collector::Collector;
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

/// Checks one run. `file` names it in the findings.
///
/// The families of checks run in this order, which is the order of the
/// findings: the metadata, missing streams, every stream's times, then the
/// values of the poses, odor and wind readings, and the outcome.
pub fn validate_run(run: &Run, file: &Path, limits: Limits) -> Vec<Finding> {
    let mut c = Collector::new(file, Some(&run.metadata.run_id), limits);
    checks::metadata(&mut c, &run.metadata);
    checks::missing_streams(&mut c, run);
    checks::times(&mut c, run);
    checks::poses(&mut c, run);
    checks::odor(&mut c, run);
    checks::wind(&mut c, run);
    checks::outcome(&mut c, run);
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
