use std::collections::{BTreeMap, BTreeSet};
use std::path::PathBuf;

use serde::Serialize;

use crate::dataset::LoadedRun;
use crate::model::{Run, Stream};

/// One stream of one run, summarised.
#[derive(Debug, Clone, Serialize)]
pub struct StreamInfo {
    /// Which stream.
    pub stream: Stream,
    /// Number of samples, all robots together.
    pub samples: usize,
    /// Mean sample rate per robot (samples per second), when there are at
    /// least two samples spanning a positive time.
    pub rate_hz: Option<f64>,
}

/// One run, summarised (what `plumelab datasets info` lists per run).
#[derive(Debug, Clone, Serialize)]
pub struct RunInfo {
    /// The run file, or the export folder.
    pub source: PathBuf,
    /// [`RunMetadata::run_id`](crate::RunMetadata::run_id).
    pub run_id: String,
    /// [`RunMetadata::campaign`](crate::RunMetadata::campaign).
    pub campaign: String,
    /// [`RunMetadata::configuration`](crate::RunMetadata::configuration).
    pub configuration: String,
    /// [`RunMetadata::algorithm`](crate::RunMetadata::algorithm).
    pub algorithm: String,
    /// `success`, `failure` or `aborted`.
    pub outcome: String,
    /// The robot ids of the metadata.
    pub robots: Vec<u32>,
    /// Length of the run, seconds.
    pub duration_s: f64,
    /// Every stream, in [`Stream::ALL`] order.
    pub streams: Vec<StreamInfo>,
    /// Set when the file was damaged or unfinished.
    pub damage: Option<String>,
}

/// A whole dataset, summarised (`plumelab datasets info`).
#[derive(Debug, Clone, Serialize)]
pub struct DatasetInfo {
    /// The dataset's path.
    pub root: PathBuf,
    /// Number of runs.
    pub runs: usize,
    /// Every robot id that appears in any run, sorted.
    pub robots: Vec<u32>,
    /// Runs per configuration.
    pub configurations: BTreeMap<String, usize>,
    /// Runs that reached the source, per configuration.
    pub successes: BTreeMap<String, usize>,
    /// Sum of the runs' finite durations, seconds.
    pub total_duration_s: f64,
    /// Samples per stream over all runs.
    pub samples: BTreeMap<Stream, usize>,
    /// Runs whose file was damaged or unfinished.
    pub damaged_runs: usize,
    /// Every run's summary, in load order.
    pub run_info: Vec<RunInfo>,
}

fn rate_per_robot(run: &Run, stream: Stream) -> Option<f64> {
    let mut spans: BTreeMap<u32, (f64, f64, usize)> = BTreeMap::new();
    let mut add = |robot: u32, t: f64| {
        if t.is_finite() {
            let e = spans.entry(robot).or_insert((t, t, 0));
            e.0 = e.0.min(t);
            e.1 = e.1.max(t);
            e.2 += 1;
        }
    };
    match stream {
        Stream::Poses => run.poses.iter().for_each(|s| add(s.robot, s.t)),
        Stream::Odor => run.odor.iter().for_each(|s| add(s.robot, s.t)),
        Stream::Wind => run.wind.iter().for_each(|s| add(s.robot, s.t)),
        Stream::DeviceEvents => run.device_events.iter().for_each(|s| add(0, s.t)),
        Stream::Behaviour => run.behaviour.iter().for_each(|s| add(s.robot, s.t)),
    }
    let rates: Vec<f64> = spans
        .values()
        .filter(|(a, b, n)| *n >= 2 && b > a)
        .map(|(a, b, n)| (*n - 1) as f64 / (b - a))
        .collect();
    (!rates.is_empty()).then(|| rates.iter().sum::<f64>() / rates.len() as f64)
}

/// Summarises one loaded run: its metadata, sample counts and rates, damage.
pub fn run_info(loaded: &LoadedRun) -> RunInfo {
    let run = &loaded.run;
    let m = &run.metadata;
    RunInfo {
        source: loaded.source.clone(),
        run_id: m.run_id.clone(),
        campaign: m.campaign.clone(),
        configuration: m.configuration.clone(),
        algorithm: m.algorithm.clone(),
        outcome: m.outcome.kind.as_str().to_string(),
        robots: m.robots.clone(),
        duration_s: m.duration_s,
        streams: run
            .sample_counts()
            .into_iter()
            .map(|(stream, samples)| StreamInfo {
                stream,
                samples,
                rate_hz: rate_per_robot(run, stream),
            })
            .collect(),
        damage: match (&loaded.damage, loaded.finished) {
            (Some(d), _) => Some(d.to_string()),
            (None, false) => Some("recording did not finish".to_string()),
            (None, true) => None,
        },
    }
}

/// Adds up run summaries into the dataset's; `root` is the dataset's path.
pub fn dataset_info(root: PathBuf, runs: impl IntoIterator<Item = RunInfo>) -> DatasetInfo {
    let run_info: Vec<RunInfo> = runs.into_iter().collect();
    let mut robots = BTreeSet::new();
    let mut configurations = BTreeMap::new();
    let mut successes = BTreeMap::new();
    let mut samples = BTreeMap::new();
    for r in &run_info {
        robots.extend(r.robots.iter().copied());
        *configurations.entry(r.configuration.clone()).or_insert(0) += 1;
        *successes.entry(r.configuration.clone()).or_insert(0) +=
            usize::from(r.outcome == crate::OutcomeKind::Success.as_str());
        for s in &r.streams {
            *samples.entry(s.stream).or_insert(0) += s.samples;
        }
    }
    DatasetInfo {
        root,
        runs: run_info.len(),
        robots: robots.into_iter().collect(),
        configurations,
        successes,
        total_duration_s: run_info
            .iter()
            .map(|r| r.duration_s)
            .filter(|d| d.is_finite())
            .sum(),
        samples,
        damaged_runs: run_info.iter().filter(|r| r.damage.is_some()).count(),
        run_info,
    }
}
