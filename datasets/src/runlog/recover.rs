//! A clean run file from one cut short by a crash (`datasets recover`).

use std::path::Path;

use super::read::{read_run, ReadMode, RunFile, RunReadError};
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

/// Reads `input` as far as it is intact, writes what it holds to `output`
/// as a finished run file, and returns what was read. A recording that did
/// not finish keeps its outcome `aborted`; its reason then says where the
/// recording was cut and that the file was recovered, so the analysis and a
/// reader of the file both see why the run is short.
pub fn recover_run(input: &Path, output: &Path) -> Result<RunFile, RecoverError> {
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
    Ok(file)
}
