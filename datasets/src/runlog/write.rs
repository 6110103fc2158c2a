//! Writing a run while it is recorded, or all at once.

use std::collections::BTreeMap;
use std::fs::File;
use std::io::{BufWriter, Seek, Write};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use mcap::records::{MessageHeader, Metadata};
use serde::Serialize;

use super::{schema, FORMAT, METADATA_NAME};
use crate::model::{
    BehaviourChange, DeviceEvent, OdorBaseline, OdorReading, Outcome, Pose, Run, RunMetadata,
    Stream, WindReading,
};

/// A run file could not be written.
#[derive(Debug, thiserror::Error)]
pub enum RunWriteError {
    /// The file could not be created (missing folder, permissions).
    #[error("cannot create run file {path}: {source}")]
    Create {
        /// The file.
        path: PathBuf,
        /// What the operating system said.
        source: std::io::Error,
    },
    /// The MCAP writer failed, usually on a write to disk (disk full).
    #[error("writing run file {path}: {source}")]
    Mcap {
        /// The file.
        path: PathBuf,
        /// What the mcap crate said.
        source: mcap::McapError,
    },
    /// A sample or the metadata could not be encoded as JSON.
    #[error("writing run file {path}: cannot encode {what} as JSON: {source}")]
    Encode {
        /// The file.
        path: PathBuf,
        /// The stream of the sample, or `run metadata`.
        what: &'static str,
        /// What serde_json said.
        source: serde_json::Error,
    },
    /// Flushing the file to disk failed.
    #[error("writing run file {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// What the operating system said.
        source: std::io::Error,
    },
}

/// Settings of a [`RunWriter`].
#[derive(Debug, Clone)]
pub struct WriterOptions {
    /// Longest time a written sample may stay in memory before its chunk is
    /// closed and handed to the operating system. A crash loses at most this.
    pub flush_interval: Duration,
    /// Target uncompressed chunk size in bytes.
    pub chunk_size: u64,
    /// zstd level (1 is fast and still compresses JSON samples about tenfold).
    pub compression_level: u32,
}

impl Default for WriterOptions {
    fn default() -> Self {
        WriterOptions {
            flush_interval: Duration::from_secs(1),
            chunk_size: 4 << 20,
            compression_level: 1,
        }
    }
}

/// Records one run into an MCAP file.
///
/// ```no_run
/// # use datasets::runlog::RunWriter;
/// # fn demo(metadata: datasets::RunMetadata, pose: datasets::Pose, outcome: datasets::Outcome) -> Result<(), datasets::runlog::RunWriteError> {
/// let mut writer = RunWriter::create("run-0001.mcap", metadata)?;
/// writer.write_pose(&pose)?;          // as samples arrive
/// writer.finish(outcome, 42.0)?;       // outcome and duration known at the end
/// # Ok(()) }
/// ```
pub struct RunWriter<W: Write + Seek> {
    mcap: Option<mcap::Writer<W>>,
    label: PathBuf,
    metadata: RunMetadata,
    channels: [u16; Stream::ALL.len()],
    sequence: u32,
    start_ns: u64,
    last_flush: Instant,
    options: WriterOptions,
    buf: Vec<u8>,
}

impl RunWriter<BufWriter<File>> {
    /// Creates (or replaces) the file at `path` and writes the header, the
    /// channels and the initial metadata.
    pub fn create(path: impl AsRef<Path>, metadata: RunMetadata) -> Result<Self, RunWriteError> {
        Self::create_with(path, metadata, WriterOptions::default())
    }

    /// As [`RunWriter::create`], with other chunking and compression settings.
    pub fn create_with(
        path: impl AsRef<Path>,
        metadata: RunMetadata,
        options: WriterOptions,
    ) -> Result<Self, RunWriteError> {
        let path = path.as_ref();
        let file = File::create(path).map_err(|source| RunWriteError::Create {
            path: path.into(),
            source,
        })?;
        RunWriter::new(
            BufWriter::with_capacity(1 << 20, file),
            path,
            metadata,
            options,
        )
    }
}

impl<W: Write + Seek> RunWriter<W> {
    /// Starts a run file on any seekable writer; `label` names it in errors.
    pub fn new(
        writer: W,
        label: impl Into<PathBuf>,
        metadata: RunMetadata,
        options: WriterOptions,
    ) -> Result<Self, RunWriteError> {
        let label = label.into();
        let mcap_err = |source| RunWriteError::Mcap {
            path: label.clone(),
            source,
        };
        let mut mcap = mcap::WriteOptions::new()
            .compression(Some(mcap::Compression::Zstd))
            .compression_level(options.compression_level)
            .chunk_size(Some(options.chunk_size))
            .profile("")
            .library(concat!("plumelab ", env!("CARGO_PKG_VERSION")))
            .create(writer)
            .map_err(mcap_err)?;
        let mut channels = [0u16; Stream::ALL.len()];
        for (slot, stream) in channels.iter_mut().zip(Stream::ALL) {
            let schema_json =
                serde_json::to_vec(&schema::json_schema(stream)).expect("schema is valid JSON");
            let schema_id = mcap
                .add_schema(schema::schema_name(stream), "jsonschema", &schema_json)
                .map_err(mcap_err)?;
            *slot = mcap
                .add_channel(schema_id, stream.topic(), "json", &BTreeMap::new())
                .map_err(mcap_err)?;
        }
        let start_ns =
            u64::try_from(metadata.start_time.timestamp_nanos_opt().unwrap_or(0)).unwrap_or(0);
        let mut writer = RunWriter {
            mcap: Some(mcap),
            label,
            metadata,
            channels,
            sequence: 0,
            start_ns,
            last_flush: Instant::now(),
            options,
            buf: Vec::with_capacity(256),
        };
        let mut initial = writer.metadata.clone();
        initial.outcome = Outcome::unfinished();
        writer.write_metadata_record(&initial)?;
        writer.flush()?;
        Ok(writer)
    }

    /// The metadata as given to the writer (robots updated by [`RunWriter::set_robots`]).
    pub fn metadata(&self) -> &RunMetadata {
        &self.metadata
    }

    /// Appends a pose to `/poses`; its log time is the run's start plus `t`.
    pub fn write_pose(&mut self, pose: &Pose) -> Result<(), RunWriteError> {
        self.write_sample(Stream::Poses, pose.t, pose)
    }

    /// Appends an odor reading to `/odor`.
    pub fn write_odor(&mut self, reading: &OdorReading) -> Result<(), RunWriteError> {
        self.write_sample(Stream::Odor, reading.t, reading)
    }

    /// Appends a wind reading to `/wind`.
    pub fn write_wind(&mut self, reading: &WindReading) -> Result<(), RunWriteError> {
        self.write_sample(Stream::Wind, reading.t, reading)
    }

    /// Appends a device sentence to `/device_events`.
    pub fn write_device_event(&mut self, event: &DeviceEvent) -> Result<(), RunWriteError> {
        self.write_sample(Stream::DeviceEvents, event.t, event)
    }

    /// Appends a behaviour switch to `/behaviour`.
    pub fn write_behaviour(&mut self, change: &BehaviourChange) -> Result<(), RunWriteError> {
        self.write_sample(Stream::Behaviour, change.t, change)
    }

    fn write_sample<T: Serialize>(
        &mut self,
        stream: Stream,
        t: f64,
        sample: &T,
    ) -> Result<(), RunWriteError> {
        self.buf.clear();
        serde_json::to_writer(&mut self.buf, sample).map_err(|source| RunWriteError::Encode {
            path: self.label.clone(),
            what: stream.name(),
            source,
        })?;
        let time = self.log_time(t);
        let header = MessageHeader {
            channel_id: self.channels[stream as usize],
            sequence: self.sequence,
            log_time: time,
            publish_time: time,
        };
        self.sequence = self.sequence.wrapping_add(1);
        let label = &self.label;
        self.mcap
            .as_mut()
            .expect("writer is open until finish")
            .write_to_known_channel(&header, &self.buf)
            .map_err(|source| RunWriteError::Mcap {
                path: label.clone(),
                source,
            })?;
        if self.last_flush.elapsed() >= self.options.flush_interval {
            self.flush()?;
        }
        Ok(())
    }

    fn log_time(&self, t: f64) -> u64 {
        // Negative or non-finite times (which validate reports) still get a
        // timestamp: the run's start.
        let offset = if t.is_finite() && t > 0.0 {
            (t * 1e9).round() as u64
        } else {
            0
        };
        self.start_ns.saturating_add(offset)
    }

    /// Closes the current chunk and hands everything written so far to the
    /// operating system. Called automatically every `flush_interval`.
    pub fn flush(&mut self) -> Result<(), RunWriteError> {
        let label = &self.label;
        self.mcap
            .as_mut()
            .expect("writer is open until finish")
            .flush()
            .map_err(|source| RunWriteError::Mcap {
                path: label.clone(),
                source,
            })?;
        self.last_flush = Instant::now();
        Ok(())
    }

    fn write_metadata_record(&mut self, metadata: &RunMetadata) -> Result<(), RunWriteError> {
        let json = serde_json::to_string(metadata).map_err(|source| RunWriteError::Encode {
            path: self.label.clone(),
            what: "run metadata",
            source,
        })?;
        let mut map = BTreeMap::new();
        map.insert("format".to_string(), FORMAT.to_string());
        map.insert("json".to_string(), json);
        map.insert("run_id".to_string(), metadata.run_id.clone());
        map.insert("configuration".to_string(), metadata.configuration.clone());
        map.insert("algorithm".to_string(), metadata.algorithm.clone());
        map.insert(
            "outcome".to_string(),
            metadata.outcome.kind.as_str().to_string(),
        );
        let label = &self.label;
        self.mcap
            .as_mut()
            .expect("writer is open until finish")
            .write_metadata(&Metadata {
                name: METADATA_NAME.to_string(),
                metadata: map,
            })
            .map_err(|source| RunWriteError::Mcap {
                path: label.clone(),
                source,
            })
    }

    /// Records each robot's fresh-air baseline (measured once the run file
    /// exists, before the robots start) and writes the metadata again at
    /// once, still unfinished, so that a recording cut later keeps them.
    pub fn set_odor_baselines(
        &mut self,
        baselines: Vec<OdorBaseline>,
    ) -> Result<(), RunWriteError> {
        self.metadata.odor_baselines = baselines;
        let mut interim = self.metadata.clone();
        interim.outcome = Outcome::unfinished();
        self.write_metadata_record(&interim)?;
        self.flush()
    }

    /// The robots the run turned out to have (a tracker learns them while
    /// recording); written with the final metadata by [`RunWriter::finish`].
    pub fn set_robots(&mut self, robots: Vec<u32>) {
        self.metadata.robots = robots;
    }

    /// Writes the final metadata (with the run's outcome and duration), the
    /// summary and the footer, and returns the underlying writer, flushed.
    pub fn finish(mut self, outcome: Outcome, duration_s: f64) -> Result<W, RunWriteError> {
        self.metadata.outcome = outcome;
        self.metadata.duration_s = duration_s;
        let metadata = self.metadata.clone();
        self.write_metadata_record(&metadata)?;
        let mut mcap = self.mcap.take().expect("writer is open until finish");
        let label = self.label.clone();
        mcap.finish().map_err(|source| RunWriteError::Mcap {
            path: label.clone(),
            source,
        })?;
        tracing::debug!(path = %label.display(), samples = self.sequence, "finished run file");
        let mut inner = mcap.into_inner();
        inner.flush().map_err(|source| RunWriteError::Io {
            path: label,
            source,
        })?;
        Ok(inner)
    }
}

impl<W: Write + Seek> Drop for RunWriter<W> {
    fn drop(&mut self) {
        // Dropped without finish (an error or a panic upstream): leave a file
        // that reads as an unfinished run rather than one missing its last
        // chunk. The mcap writer's own drop would write a summary; closing
        // the chunk is what matters for the data.
        if let Some(mcap) = self.mcap.as_mut() {
            let _ = mcap.flush();
        }
    }
}

/// Writes a whole run at once (simulation, import, export back to MCAP),
/// merging the streams in time order so the file's log times increase.
pub fn write_run(
    path: impl AsRef<Path>,
    run: &Run,
    options: WriterOptions,
) -> Result<(), RunWriteError> {
    let path = path.as_ref();
    let mut writer = RunWriter::create_with(path, run.metadata.clone(), options)?;
    write_samples(&mut writer, run)?;
    writer.finish(run.metadata.outcome.clone(), run.metadata.duration_s)?;
    Ok(())
}

/// Writes every sample of `run` into `writer`, merged by time (stable: equal
/// times keep stream order, and each stream keeps its own order).
pub fn write_samples<W: Write + Seek>(
    writer: &mut RunWriter<W>,
    run: &Run,
) -> Result<(), RunWriteError> {
    let mut next = [0usize; Stream::ALL.len()];
    let lens = [
        run.poses.len(),
        run.odor.len(),
        run.wind.len(),
        run.device_events.len(),
        run.behaviour.len(),
    ];
    loop {
        let time_of = |s: usize, i: usize| match s {
            0 => run.poses[i].t,
            1 => run.odor[i].t,
            2 => run.wind[i].t,
            3 => run.device_events[i].t,
            _ => run.behaviour[i].t,
        };
        let mut best: Option<(usize, f64)> = None;
        for s in 0..lens.len() {
            if next[s] < lens[s] {
                let t = time_of(s, next[s]);
                if best.is_none_or(|(_, bt)| t.total_cmp(&bt).is_lt()) {
                    best = Some((s, t));
                }
            }
        }
        let Some((s, _)) = best else { break };
        let i = next[s];
        next[s] += 1;
        match s {
            0 => writer.write_pose(&run.poses[i])?,
            1 => writer.write_odor(&run.odor[i])?,
            2 => writer.write_wind(&run.wind[i])?,
            3 => writer.write_device_event(&run.device_events[i])?,
            _ => writer.write_behaviour(&run.behaviour[i])?,
        }
    }
    Ok(())
}
