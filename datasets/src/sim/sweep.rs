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
//! odor_sensor = { threshold = 100.0 }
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
//! of threads.

use std::path::{Path, PathBuf};

use chrono::{DateTime, Duration, TimeZone, Utc};
use rayon::prelude::*;
use serde::Deserialize;

use super::config::SimConfig;
use super::engine::{simulate_run, RunContext};
use super::SimError;
use crate::model::OutcomeKind;
use crate::runlog;

/// A parsed sweep: its configurations expanded.
#[derive(Debug, Clone)]
pub struct Sweep {
    pub name: String,
    pub seed: u64,
    pub campaign: String,
    pub configurations: Vec<SimConfig>,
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
    pub configuration: usize,
    pub run_id: String,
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
    /// Reads a sweep file.
    pub fn from_file(path: &Path) -> Result<Self, SimError> {
        let text = std::fs::read_to_string(path).map_err(|source| SimError::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Self::parse(&text).map_err(|e| e.in_file(path))
    }

    /// Parses sweep text (errors name the configuration and field).
    pub fn parse(text: &str) -> Result<Self, SimError> {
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
                None => configurations.push(to_config(merged.clone()).map_err(describe)?),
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
                        configurations.push(to_config(one).map_err(describe)?);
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
        if file.runs_per_configuration > super::config::MAX_RUNS_PER_CONFIGURATION {
            return Err(SimError::Sweep {
                path: None,
                reason: format!(
                    "runs_per_configuration: at most {}, got {}",
                    super::config::MAX_RUNS_PER_CONFIGURATION,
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

fn to_config(table: toml::Table) -> Result<SimConfig, String> {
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

/// What a finished sweep produced.
#[derive(Debug, Clone, serde::Serialize)]
pub struct SweepSummary {
    pub sweep: String,
    pub out_dir: PathBuf,
    pub runs: usize,
    pub seconds: f64,
    pub configurations: Vec<ConfigurationSummary>,
}

#[derive(Debug, Clone, serde::Serialize)]
pub struct ConfigurationSummary {
    pub configuration: String,
    pub runs: usize,
    pub successes: usize,
    pub success_rate: f64,
    pub mean_duration_s: f64,
}

/// Simulates the planned runs (all, or those selected) in parallel and
/// writes `OUT/CONFIGURATION/RUN_ID.mcap`. `progress` is called once per
/// finished run (from worker threads).
pub fn run_sweep(
    sweep: &Sweep,
    runs: &[PlannedRun],
    out_dir: &Path,
    progress: &(dyn Fn(&PlannedRun) + Sync),
) -> Result<SweepSummary, SimError> {
    let started = std::time::Instant::now();
    let results: Vec<Result<(usize, OutcomeKind, f64), SimError>> = runs
        .par_iter()
        .map(|planned| {
            let config = &sweep.configurations[planned.configuration];
            let run = simulate_run(config, &sweep.context(planned))?;
            let dir = out_dir.join(&config.label);
            std::fs::create_dir_all(&dir).map_err(|source| SimError::Io {
                path: dir.clone(),
                source,
            })?;
            let path = dir.join(format!("{}.mcap", planned.run_id));
            runlog::write_run(&path, &run, runlog::WriterOptions::default())?;
            progress(planned);
            Ok((
                planned.configuration,
                run.metadata.outcome.kind,
                run.metadata.duration_s,
            ))
        })
        .collect();
    let mut per_config: Vec<(usize, usize, f64)> = vec![(0, 0, 0.0); sweep.configurations.len()];
    for r in results {
        let (c, kind, duration) = r?;
        let e = &mut per_config[c];
        e.0 += 1;
        e.1 += (kind == OutcomeKind::Success) as usize;
        e.2 += duration;
    }
    Ok(SweepSummary {
        sweep: sweep.name.clone(),
        out_dir: out_dir.to_path_buf(),
        runs: runs.len(),
        seconds: started.elapsed().as_secs_f64(),
        configurations: sweep
            .configurations
            .iter()
            .zip(per_config)
            .filter(|(_, (n, _, _))| *n > 0)
            .map(|(c, (n, s, d))| ConfigurationSummary {
                configuration: c.label.clone(),
                runs: n,
                successes: s,
                success_rate: s as f64 / n as f64,
                mean_duration_s: d / n as f64,
            })
            .collect(),
    })
}
