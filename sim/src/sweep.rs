//! Sweeps: many configurations, many runs each, written as run files.
//!
//! A sweep file (TOML):
//!
//! ```toml
//! name = "table-3-1"
//! seed = 2010                  # every run's seed derives from this
//! runs_per_configuration = 20
//!
//! [defaults]                   # merged under every configuration
//! odor_sensor = { threshold_rule = { delta = 100.0 } }
//!
//! [[configuration]]
//! label = "A"
//! algorithm = { kind = "casting", beta_deg = 10.0, d_lost_m = 0.4 }
//!
//! [[configuration]]            # one configuration per value
//! label = "beta-{}"
//! algorithm = { kind = "casting", beta_deg = 25.0, d_lost_m = 0.614 }
//! vary = { field = "algorithm.beta_deg", values = [5.0, 10.0, 15.0] }
//! ```
//!
//! Run `i` of the whole sweep (configurations in file order, runs in
//! order) has the seed `run_seed(sweep seed, i)`, so any run can be
//! replayed alone and the sweep's files are identical whatever the number
//! of threads, however the sweep is split into shards ([`Shard`]), and
//! whether or not it was interrupted and resumed ([`SweepOptions::resume`]).
//!
//! A run file appears under its final name only when it is complete: it is
//! written as `RUN_ID.mcap.partial`, synced to disk and renamed. A crash,
//! SIGKILL or full disk leaves at most partial files behind, which a resume
//! removes and redoes.

use std::path::{Path, PathBuf};
use std::str::FromStr;

use chrono::{DateTime, Duration, TimeZone, Utc};
use rayon::prelude::*;
use serde::Deserialize;

use crate::config::SimConfig;
use crate::engine::{run_notes, simulate_run, RunContext};
use crate::error::SimError;
use datasets::runlog;
use datasets::{FailureCounts, Outcome, OutcomeKind};

/// A parsed sweep: its configurations expanded.
#[derive(Debug, Clone)]
pub struct Sweep {
    /// The sweep's name (`name` in the file).
    pub name: String,
    /// The seed every run's seed derives from.
    pub seed: u64,
    /// The campaign its runs belong to (default: the name).
    pub campaign: String,
    /// Every configuration, `vary` expanded, in file order.
    pub configurations: Vec<SimConfig>,
    /// Runs of a configuration that does not state its own `runs`.
    pub runs_per_configuration: usize,
    /// Start time of the first run; run i starts i hours later (runs are
    /// simulated, the times only keep them apart and ordered).
    pub start_time: DateTime<Utc>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SweepFile {
    name: String,
    seed: u64,
    #[serde(default = "default_runs")]
    runs_per_configuration: usize,
    campaign: Option<String>,
    start_time: Option<DateTime<Utc>>,
    #[serde(default)]
    defaults: toml::Table,
    #[serde(default)]
    configuration: Vec<toml::Table>,
}

fn default_runs() -> usize {
    20
}

/// One planned run of a sweep.
#[derive(Debug, Clone)]
pub struct PlannedRun {
    /// Index in the whole sweep (its seed derives from it).
    pub index: usize,
    /// Index of its configuration in [`Sweep::configurations`].
    pub configuration: usize,
    /// `LABEL-NNN`, numbered from 1 within the configuration.
    pub run_id: String,
    /// Its seed, `run_seed(sweep seed, index)`.
    pub seed: u64,
}

/// The seed of run `index` of a sweep seeded `sweep_seed`: SplitMix64 of
/// the pair, so neighbouring runs get unrelated streams.
pub fn run_seed(sweep_seed: u64, index: usize) -> u64 {
    fn splitmix(mut z: u64) -> u64 {
        z = z.wrapping_add(0x9e37_79b9_7f4a_7c15);
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    splitmix(splitmix(sweep_seed) ^ index as u64)
}

impl Sweep {
    /// Reads a sweep file, and the wind field files its configurations
    /// name (relative to its folder).
    pub fn from_file(path: &Path) -> Result<Self, SimError> {
        let text = std::fs::read_to_string(path).map_err(SimError::io(path))?;
        let folder = path.parent().unwrap_or(Path::new(""));
        let mut sweep = Self::parse_in(&text, folder).map_err(|e| e.in_file(path))?;
        crate::config::load_wind_files(&mut sweep.configurations, folder)?;
        Ok(sweep)
    }

    /// Parses sweep text (errors name the configuration and field); plume
    /// files (`plume = { from = ... }`) are read from the working directory.
    pub fn parse(text: &str) -> Result<Self, SimError> {
        Self::parse_in(text, Path::new(""))
    }

    /// [`Sweep::parse`], plume files read relative to `base`.
    fn parse_in(text: &str, base: &Path) -> Result<Self, SimError> {
        let file: SweepFile = toml::from_str(text).map_err(|e| SimError::Sweep {
            path: None,
            reason: e.to_string(),
        })?;
        let mut configurations = Vec::new();
        for (i, table) in file.configuration.iter().enumerate() {
            let mut table = table.clone();
            let vary = table.remove("vary");
            let mut merged = file.defaults.clone();
            merge(&mut merged, table);
            let describe = |reason: String| SimError::Sweep {
                path: None,
                reason: format!("configuration {} ({}): {reason}", i + 1, label_of(&merged)),
            };
            match vary {
                None => configurations.push(to_config(merged.clone(), base).map_err(describe)?),
                Some(vary) => {
                    let vary: Vary = vary
                        .try_into()
                        .map_err(|e: toml::de::Error| describe(format!("vary: {}", e.message())))?;
                    if let Some(labels) = &vary.labels {
                        if labels.len() != vary.values.len() {
                            return Err(describe(format!(
                                "vary: {} labels for {} values",
                                labels.len(),
                                vary.values.len()
                            )));
                        }
                    }
                    for (k, value) in vary.values.iter().enumerate() {
                        let mut one = merged.clone();
                        set_path(&mut one, &vary.field, value.clone()).map_err(describe)?;
                        let label = match &vary.labels {
                            Some(labels) => labels[k].clone(),
                            None => label_of(&merged).replace("{}", &value_text(value)),
                        };
                        one.insert("label".into(), toml::Value::String(label));
                        configurations.push(to_config(one, base).map_err(describe)?);
                    }
                }
            }
        }
        if configurations.is_empty() {
            return Err(SimError::Sweep {
                path: None,
                reason: "no [[configuration]]".into(),
            });
        }
        for c in &configurations {
            c.validate()?;
        }
        if file.runs_per_configuration > crate::config::MAX_RUNS_PER_CONFIGURATION {
            return Err(SimError::Sweep {
                path: None,
                reason: format!(
                    "runs_per_configuration: at most {}, got {}",
                    crate::config::MAX_RUNS_PER_CONFIGURATION,
                    file.runs_per_configuration
                ),
            });
        }
        let mut seen = std::collections::BTreeSet::new();
        for c in &configurations {
            if !seen.insert(c.label.clone()) {
                return Err(SimError::Sweep {
                    path: None,
                    reason: format!("two configurations are labelled '{}'", c.label),
                });
            }
        }
        Ok(Sweep {
            campaign: file.campaign.unwrap_or_else(|| file.name.clone()),
            name: file.name,
            seed: file.seed,
            configurations,
            runs_per_configuration: file.runs_per_configuration,
            start_time: file
                .start_time
                .unwrap_or_else(|| Utc.with_ymd_and_hms(2010, 1, 1, 0, 0, 0).unwrap()),
        })
    }

    /// Every run of the sweep, in seed order.
    pub fn plan(&self) -> Vec<PlannedRun> {
        let mut out = Vec::new();
        for (c, config) in self.configurations.iter().enumerate() {
            let runs = config.runs.unwrap_or(self.runs_per_configuration);
            for k in 0..runs {
                let index = out.len();
                out.push(PlannedRun {
                    index,
                    configuration: c,
                    run_id: format!("{}-{:03}", config.label, k + 1),
                    seed: run_seed(self.seed, index),
                });
            }
        }
        out
    }

    /// The planned runs to simulate: those named in `only` (every run if
    /// it is empty), of them those in `shard` (if given), in seed order.
    /// A name in `only` that the sweep has no run of is an error.
    pub fn select(
        &self,
        only: &[String],
        shard: Option<Shard>,
    ) -> Result<Vec<PlannedRun>, UnknownRun> {
        let mut planned = self.plan();
        if let Some(missing) = only
            .iter()
            .find(|id| !planned.iter().any(|p| &p.run_id == *id))
        {
            return Err(UnknownRun {
                run_id: missing.clone(),
                example: planned.first().map_or("?".into(), |p| p.run_id.clone()),
            });
        }
        if !only.is_empty() {
            planned.retain(|p| only.contains(&p.run_id));
        }
        if let Some(shard) = shard {
            planned.retain(|p| shard.contains(p));
        }
        Ok(planned)
    }

    /// The configuration labelled `label`, or the first when `label` is
    /// `None`. An unknown label is an error listing the labels there are.
    pub fn configuration(&self, label: Option<&str>) -> Result<&SimConfig, UnknownConfiguration> {
        let found = match label {
            None => self.configurations.first(),
            Some(label) => self.configurations.iter().find(|c| c.label == label),
        };
        found.ok_or_else(|| UnknownConfiguration {
            label: label.unwrap_or_default().to_string(),
            labels: self
                .configurations
                .iter()
                .map(|c| c.label.clone())
                .collect(),
        })
    }

    /// The context a planned run is simulated in.
    pub fn context(&self, run: &PlannedRun) -> RunContext {
        RunContext {
            run_id: run.run_id.clone(),
            campaign: self.campaign.clone(),
            seed: run.seed,
            start_time: self.start_time + Duration::hours(run.index as i64),
        }
    }
}

/// A configuration label ([`Sweep::configuration`]) the sweep does not have.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("no configuration '{label}' (it has: {})", labels.join(", "))]
pub struct UnknownConfiguration {
    /// The label asked for.
    pub label: String,
    /// The sweep's configuration labels, in file order.
    pub labels: Vec<String>,
}

/// A run selection ([`Sweep::select`]) that names a run the sweep does not
/// have.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("no run '{run_id}' in this sweep (run ids look like '{example}')")]
pub struct UnknownRun {
    /// The id asked for.
    pub run_id: String,
    /// The sweep's first run id, to show what ids look like.
    pub example: String,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Vary {
    field: String,
    values: Vec<toml::Value>,
    labels: Option<Vec<String>>,
}

fn label_of(table: &toml::Table) -> String {
    table
        .get("label")
        .and_then(|v| v.as_str())
        .unwrap_or("unlabelled")
        .to_string()
}

fn value_text(v: &toml::Value) -> String {
    match v {
        toml::Value::String(s) => s.clone(),
        toml::Value::Float(f) if f.fract() == 0.0 => format!("{f:.0}"),
        other => other.to_string(),
    }
}

fn to_config(mut table: toml::Table, base: &Path) -> Result<SimConfig, String> {
    crate::scan::resolve_plume_from(&mut table, base).map_err(|e| format!("plume: {e}"))?;
    toml::Value::Table(table)
        .try_into()
        .map_err(|e: toml::de::Error| e.message().to_string())
}

/// Deep merge: tables merge key by key, anything else in `over` replaces.
/// A tagged table (`kind` of an algorithm, `model` of a plume) whose tag
/// differs replaces the default whole: a casting configuration must not
/// inherit a default surge-cast's `d_cast_m`.
fn merge(base: &mut toml::Table, over: toml::Table) {
    let retagged = |b: &toml::Table, o: &toml::Table| {
        ["kind", "model"]
            .iter()
            .any(|tag| o.get(*tag).is_some_and(|t| b.get(*tag) != Some(t)))
    };
    for (k, v) in over {
        match (base.get_mut(&k), v) {
            (Some(toml::Value::Table(b)), toml::Value::Table(o)) if retagged(b, &o) => {
                *b = o;
            }
            (Some(toml::Value::Table(b)), toml::Value::Table(o)) => merge(b, o),
            (_, v) => {
                base.insert(k, v);
            }
        }
    }
}

fn set_path(table: &mut toml::Table, path: &str, value: toml::Value) -> Result<(), String> {
    let mut parts: Vec<&str> = path.split('.').collect();
    let last = parts
        .pop()
        .filter(|s| !s.is_empty())
        .ok_or("vary: empty field")?;
    let mut t = table;
    for p in parts {
        t = t
            .entry(p.to_string())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()))
            .as_table_mut()
            .ok_or_else(|| format!("vary: field '{path}': '{p}' is not a table"))?;
    }
    t.insert(last.to_string(), value);
    Ok(())
}

/// Which part of a sweep one machine runs: every `count`-th run of the
/// whole plan, starting at run `index` (1-based), as `--shard K/N` says it.
/// A run's file depends only on its place in the plan, so the union of the
/// `count` shards is the whole sweep, file for file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// 1 to `count`.
    pub index: usize,
    /// How many shards the sweep is split into.
    pub count: usize,
}

impl Shard {
    /// True if planned run `run` belongs to this shard.
    pub fn contains(&self, run: &PlannedRun) -> bool {
        run.index % self.count == self.index - 1
    }
}

impl FromStr for Shard {
    type Err = String;

    /// `K/N` with 1 <= K <= N (a Slurm array's task id and count).
    fn from_str(text: &str) -> Result<Self, String> {
        let bad = || format!("'{text}' is not a shard: write K/N with 1 <= K <= N, e.g. 2/8");
        let (k, n) = text.split_once('/').ok_or_else(bad)?;
        let index: usize = k.trim().parse().map_err(|_| bad())?;
        let count: usize = n.trim().parse().map_err(|_| bad())?;
        if count == 0 || index == 0 || index > count {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }
}

/// How [`run_sweep`] treats the output folder.
#[derive(Debug, Clone, Copy, Default)]
pub struct SweepOptions {
    /// Keep every run file already complete and valid in the output folder
    /// (read back strictly: every chunk sound, the run finished, its id,
    /// seed and configuration those of the plan) and simulate only the
    /// missing, cut or damaged ones. A file of this run id simulated from a
    /// different configuration or seed is an error, not silently replaced.
    pub resume: bool,
}

/// What a finished sweep produced (`plumelab sim runs --json` prints it
/// as it is).
#[derive(Debug, Clone, serde::Serialize, Deserialize)]
pub struct SweepSummary {
    /// The sweep's name.
    pub sweep: String,
    /// Where the run files are.
    pub out_dir: PathBuf,
    /// Runs in the output (simulated now or kept).
    pub runs: usize,
    /// Runs simulated by this call.
    pub simulated: usize,
    /// Complete run files of an earlier, interrupted call that were kept.
    pub kept: usize,
    /// Cut or damaged run files (and leftover partial files) that were redone.
    pub redone: usize,
    /// Wall-clock seconds of this call.
    pub seconds: f64,
    /// Success rate and mean duration per configuration, over `runs`.
    pub configurations: Vec<ConfigurationSummary>,
}

/// One configuration's share of a [`SweepSummary`].
#[derive(Debug, Clone, serde::Serialize, Deserialize)]
pub struct ConfigurationSummary {
    /// The configuration's label.
    pub configuration: String,
    /// Its runs in the output.
    pub runs: usize,
    /// Those that reached the source.
    pub successes: usize,
    /// `successes / runs`.
    pub success_rate: f64,
    /// Mean run duration (successes and failures), seconds.
    pub mean_duration_s: f64,
    /// Its failed runs by why they failed.
    pub failures: FailureCounts,
}

/// Where planned run `run` of `sweep` is written below `out_dir`.
pub fn run_path(sweep: &Sweep, run: &PlannedRun, out_dir: &Path) -> PathBuf {
    out_dir
        .join(&sweep.configurations[run.configuration].label)
        .join(runlog::run_file_name(&run.run_id))
}

/// What one planned run contributed: its outcome and how it got there.
struct Done {
    configuration: usize,
    outcome: Outcome,
    duration_s: f64,
    how: How,
}

#[derive(PartialEq)]
enum How {
    Simulated,
    Kept,
    Redone,
}

/// Simulates the planned runs (all, or those selected) in parallel and
/// writes `OUT/CONFIGURATION/RUN_ID.mcap`. `progress` is called once per
/// finished (or kept) run, from worker threads.
pub fn run_sweep(
    sweep: &Sweep,
    runs: &[PlannedRun],
    out_dir: &Path,
    options: &SweepOptions,
    progress: &(dyn Fn(&PlannedRun) + Sync),
) -> Result<SweepSummary, SimError> {
    let started = std::time::Instant::now();
    let results: Vec<Result<Done, SimError>> = runs
        .par_iter()
        .map(|planned| {
            let done = one_run(sweep, planned, out_dir, options)?;
            progress(planned);
            Ok(done)
        })
        .collect();
    let mut per_config: Vec<(usize, usize, f64, FailureCounts)> =
        vec![(0, 0, 0.0, FailureCounts::default()); sweep.configurations.len()];
    let (mut simulated, mut kept, mut redone) = (0, 0, 0);
    for r in results {
        let done = r?;
        let e = &mut per_config[done.configuration];
        e.0 += 1;
        e.1 += (done.outcome.kind == OutcomeKind::Success) as usize;
        e.2 += done.duration_s;
        e.3.add(&done.outcome);
        match done.how {
            How::Simulated => simulated += 1,
            How::Kept => kept += 1,
            How::Redone => redone += 1,
        }
    }
    Ok(SweepSummary {
        sweep: sweep.name.clone(),
        out_dir: out_dir.to_path_buf(),
        runs: runs.len(),
        simulated: simulated + redone,
        kept,
        redone,
        seconds: started.elapsed().as_secs_f64(),
        configurations: sweep
            .configurations
            .iter()
            .zip(per_config)
            .filter(|(_, (n, _, _, _))| *n > 0)
            .map(|(c, (n, s, d, failures))| ConfigurationSummary {
                configuration: c.label.clone(),
                runs: n,
                successes: s,
                success_rate: s as f64 / n as f64,
                mean_duration_s: d / n as f64,
                failures,
            })
            .collect(),
    })
}

fn one_run(
    sweep: &Sweep,
    planned: &PlannedRun,
    out_dir: &Path,
    options: &SweepOptions,
) -> Result<Done, SimError> {
    let config = &sweep.configurations[planned.configuration];
    let path = run_path(sweep, planned, out_dir);
    let partial = path.with_extension(format!("{}.partial", runlog::EXTENSION));
    let mut how = How::Simulated;
    if options.resume {
        if partial.exists() {
            std::fs::remove_file(&partial).map_err(SimError::io(&partial))?;
            how = How::Redone;
        }
        if path.exists() {
            match kept_run(sweep, planned, &path)? {
                Some((outcome, duration_s)) => {
                    return Ok(Done {
                        configuration: planned.configuration,
                        outcome,
                        duration_s,
                        how: How::Kept,
                    })
                }
                None => how = How::Redone,
            }
        }
    }
    let run = simulate_run(config, &sweep.context(planned))?;
    let dir = path.parent().expect("a run path has a folder");
    std::fs::create_dir_all(dir).map_err(SimError::io(dir))?;
    runlog::write_run(&partial, &run, runlog::WriterOptions::default())?;
    // On disk before it has its final name: a crash after the rename can
    // not leave a final name on a file the disk never got whole.
    std::fs::File::open(&partial)
        .and_then(|f| f.sync_all())
        .map_err(SimError::io(&partial))?;
    std::fs::rename(&partial, &path).map_err(SimError::io(&path))?;
    Ok(Done {
        configuration: planned.configuration,
        outcome: run.metadata.outcome.clone(),
        duration_s: run.metadata.duration_s,
        how,
    })
}

/// The outcome and duration of the run file at `path` if it is complete and is the
/// planned run; `None` if it is cut or damaged (to be redone); an error if
/// it is a sound file of another configuration or seed.
fn kept_run(
    sweep: &Sweep,
    planned: &PlannedRun,
    path: &Path,
) -> Result<Option<(Outcome, f64)>, SimError> {
    let file = match runlog::read_run(path, runlog::ReadMode::Strict) {
        Ok(file) if file.finished && file.damage.is_none() => file,
        _ => return Ok(None),
    };
    let m = &file.run.metadata;
    let config = &sweep.configurations[planned.configuration];
    if m.run_id != planned.run_id
        || m.provenance.seed != Some(planned.seed)
        || m.notes != run_notes(config)
    {
        return Err(SimError::Sweep {
            path: Some(path.to_path_buf()),
            reason: format!(
                "cannot resume: this file holds run '{}' (seed {}) of another sweep or configuration \
                 than planned run '{}' (seed {}); resume into the folder the sweep was started in, \
                 or start afresh in an empty folder",
                m.run_id,
                m.provenance.seed.map_or("none".into(), |s| s.to_string()),
                planned.run_id,
                planned.seed
            ),
        });
    }
    Ok(Some((m.outcome.clone(), m.duration_s)))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Configurations A to G, 20 runs each.
    fn table_3_1() -> Sweep {
        Sweep::parse(include_str!("../sweeps/table-3-1.toml")).unwrap()
    }

    fn ids(runs: Vec<PlannedRun>) -> Vec<String> {
        runs.into_iter().map(|r| r.run_id).collect()
    }

    #[test]
    fn select_keeps_the_named_runs_of_the_shard_in_seed_order() {
        let sweep = table_3_1();
        let all = ids(sweep.select(&[], None).unwrap());
        assert_eq!(all.len(), 140);
        assert_eq!((all[0].as_str(), all[139].as_str()), ("A-001", "G-020"));
        let named = ["B-002".to_string(), "A-003".to_string()];
        assert_eq!(ids(sweep.select(&named, None).unwrap()), ["A-003", "B-002"]);
        // Shard 2 of 3: plan indices 1, 4, 7, ..., 139.
        let shard = Some(Shard { index: 2, count: 3 });
        let second = ids(sweep.select(&[], shard).unwrap());
        assert_eq!(second.len(), 47);
        assert_eq!(&second[..3], ["A-002", "A-005", "A-008"]);
        assert_eq!(second[7], "B-003"); // index 22
        let named = ["A-001".to_string(), "B-003".to_string()];
        assert_eq!(ids(sweep.select(&named, shard).unwrap()), ["B-003"]);
        // The selected runs keep their place in the plan (and their seed).
        let one = sweep.select(&["C-001".to_string()], None).unwrap();
        assert_eq!((one[0].index, one[0].seed), (40, run_seed(31, 40)));
    }

    #[test]
    fn select_names_a_run_the_sweep_does_not_have() {
        let err = table_3_1()
            .select(&["A-001".to_string(), "H-001".to_string()], None)
            .unwrap_err();
        assert_eq!(
            err,
            UnknownRun {
                run_id: "H-001".into(),
                example: "A-001".into()
            }
        );
        assert_eq!(
            err.to_string(),
            "no run 'H-001' in this sweep (run ids look like 'A-001')"
        );
    }
}
