//! A clean run file from one cut short by a crash (`datasets recover`).

use std::path::{Path, PathBuf};

use serde::Serialize;

use super::read::{read_run, Damage, ReadMode, RunReadError};
use super::write::{write_run, RunWriteError, WriterOptions};
use crate::model::Outcome;

/// Why a run file could not be recovered.
#[derive(Debug, thiserror::Error)]
pub enum RecoverError {
    /// The output would overwrite the damaged original, which recovery
    /// never does: it is the only copy of what the salvage may have missed.
    #[error("the output must differ from the input ({0}): recovery never overwrites the damaged original")]
    SameFile(std::path::PathBuf),
    /// The damaged file could not be read at all.
    #[error(transparent)]
    Read(#[from] RunReadError),
    /// The clean file could not be written.
    #[error(transparent)]
    Write(#[from] RunWriteError),
}

/// What [`recover_run`] found and wrote; its `Display` says it in words
/// (what was wrong with the input, then what was written).
#[derive(Debug, Clone, Serialize)]
pub struct Recovery {
    /// The damaged (or unfinished) run file read.
    pub input: PathBuf,
    /// The clean run file written.
    pub output: PathBuf,
    /// Where reading the input stopped before the end of its data, and why.
    pub damage: Option<Damage>,
    /// Whether the input's recording had finished.
    pub finished: bool,
    /// Samples written, all streams together.
    pub samples: usize,
    /// The recovered run's duration, seconds.
    pub duration_s: f64,
    /// The recovered run's outcome.
    pub outcome: Outcome,
}

impl std::fmt::Display for Recovery {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let input = self.input.display();
        match &self.damage {
            Some(d) => writeln!(f, "{input}: {d}")?,
            None if !self.finished => writeln!(f, "{input}: the recording did not finish")?,
            None => writeln!(f, "{input}: no damage found")?,
        }
        write!(
            f,
            "wrote {} ({} samples, {:.3} s)",
            self.output.display(),
            self.samples,
            self.duration_s
        )
    }
}

/// Reads `input` as far as it is intact, writes what it holds to `output`
/// as a finished run file, and returns what it found and wrote. A recording
/// that did not finish keeps its outcome `aborted`; its reason then says
/// where the recording was cut and that the file was recovered, so the
/// analysis and a reader of the file both see why the run is short.
pub fn recover_run(input: &Path, output: &Path) -> Result<Recovery, RecoverError> {
    if input == output {
        return Err(RecoverError::SameFile(input.to_path_buf()));
    }
    let mut file = read_run(input, ReadMode::Salvage)?;
    if !file.finished {
        let m = &mut file.run.metadata;
        if m.outcome == Outcome::unfinished() {
            m.outcome.reason = format!(
                "recording cut at t = {:.3} s; recovered by plumelab datasets recover",
                m.duration_s
            );
        }
    }
    write_run(output, &file.run, WriterOptions::default())?;
    Ok(Recovery {
        input: input.to_path_buf(),
        output: output.to_path_buf(),
        samples: file.run.sample_counts().iter().map(|(_, n)| n).sum(),
        duration_s: file.run.metadata.duration_s,
        outcome: file.run.metadata.outcome,
        damage: file.damage,
        finished: file.finished,
    })
}
