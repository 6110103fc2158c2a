//! A dataset: a folder of run files (searched recursively), a single run
//! file, or a folder of exported Parquet tables. Every command that takes a
//! DATASET accepts any of these.

use std::path::{Path, PathBuf};

use crate::model::Run;
use crate::runlog::{self, Damage, ReadMode, RunReadError};
#[cfg(feature = "tables")]
use crate::tables::{self, TablesError};

/// What a dataset's path turned out to hold.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum DatasetKind {
    /// MCAP run files, sorted by path.
    RunFiles(Vec<PathBuf>),
    /// An export folder of Parquet tables.
    #[cfg(feature = "tables")]
    Tables(PathBuf),
}

/// A dataset found on disk; its runs are read by [`Dataset::load`].
#[derive(Debug, Clone)]
pub struct Dataset {
    /// The path it was opened with.
    pub root: PathBuf,
    /// Run files or an export folder.
    pub kind: DatasetKind,
}

/// A dataset could not be opened, or one of its runs not read.
#[derive(Debug, thiserror::Error)]
pub enum DatasetError {
    /// The path given does not exist.
    #[error("{path} does not exist")]
    NotFound {
        /// The path given.
        path: PathBuf,
    },
    /// A folder with no run file anywhere below it and no table export.
    #[error(
        "{path} holds no run files (*.{}) and no exported tables",
        runlog::EXTENSION
    )]
    Empty {
        /// The folder.
        path: PathBuf,
    },
    /// A folder could not be listed (permissions, a vanished mount).
    #[error("cannot list {path}: {source}")]
    List {
        /// The folder.
        path: PathBuf,
        /// What the operating system said.
        source: std::io::Error,
    },
    /// A run file could not be read.
    #[error(transparent)]
    Run(#[from] RunReadError),
    /// The table export could not be read.
    #[cfg(feature = "tables")]
    #[error(transparent)]
    Tables(#[from] TablesError),
}

/// A run with where it came from and what could not be read.
#[derive(Debug, Clone)]
pub struct LoadedRun {
    /// The run file, or the export folder for runs read from tables.
    pub source: PathBuf,
    /// The run as read.
    pub run: Run,
    /// Where a damaged run file stopped being readable; always `None` for tables.
    pub damage: Option<Damage>,
    /// Whether the recording was finished (see [`RunFile::finished`](crate::runlog::RunFile::finished)).
    pub finished: bool,
}

impl Dataset {
    /// Finds out what `path` holds: one run file, an export folder (its
    /// manifest or a `runs` table), or a folder searched recursively for
    /// `*.mcap` files (sorted by path). Reads no run yet.
    pub fn open(path: impl AsRef<Path>) -> Result<Self, DatasetError> {
        let path = path.as_ref();
        if !path.exists() {
            return Err(DatasetError::NotFound { path: path.into() });
        }
        let kind = if path.is_file() {
            DatasetKind::RunFiles(vec![path.to_path_buf()])
        } else if let Some(kind) = tables_kind(path) {
            kind
        } else {
            let mut files = vec![];
            collect_run_files(path, &mut files)?;
            files.sort();
            if files.is_empty() {
                return Err(DatasetError::Empty { path: path.into() });
            }
            DatasetKind::RunFiles(files)
        };
        Ok(Dataset {
            root: path.to_path_buf(),
            kind,
        })
    }

    /// Number of run files, or `None` for tables (known once read).
    pub fn file_count(&self) -> Option<usize> {
        match &self.kind {
            DatasetKind::RunFiles(files) => Some(files.len()),
            #[cfg(feature = "tables")]
            DatasetKind::Tables(_) => None,
        }
    }

    /// Loads every run, one at a time for run files. A damaged run file
    /// yields its readable part with a damage report (in `Strict` mode a
    /// corrupt one yields an error and the next files still load).
    pub fn load(
        &self,
        mode: ReadMode,
    ) -> Box<dyn Iterator<Item = Result<LoadedRun, DatasetError>> + '_> {
        match &self.kind {
            DatasetKind::RunFiles(files) => Box::new(files.iter().map(move |path| {
                let file = runlog::read_run(path, mode)?;
                Ok(LoadedRun {
                    source: file.path,
                    run: file.run,
                    damage: file.damage,
                    finished: file.finished,
                })
            })),
            #[cfg(feature = "tables")]
            DatasetKind::Tables(root) => match tables::read_parquet_tables(root) {
                Ok(runs) => Box::new(runs.into_iter().map(move |run| {
                    Ok(LoadedRun {
                        source: root.clone(),
                        run,
                        damage: None,
                        finished: true,
                    })
                })),
                Err(e) => Box::new(std::iter::once(Err(e.into()))),
            },
        }
    }

    /// Every run, stopping at nothing: errors are items of the iterator.
    pub fn runs(
        &self,
    ) -> Result<impl Iterator<Item = Result<Run, DatasetError>> + '_, DatasetError> {
        Ok(self.load(ReadMode::Strict).map(|r| r.map(|l| l.run)))
    }
}

#[cfg(feature = "tables")]
fn tables_kind(dir: &Path) -> Option<DatasetKind> {
    tables::looks_like_tables(dir).then(|| DatasetKind::Tables(dir.to_path_buf()))
}

#[cfg(not(feature = "tables"))]
fn tables_kind(_: &Path) -> Option<DatasetKind> {
    None
}

fn collect_run_files(dir: &Path, out: &mut Vec<PathBuf>) -> Result<(), DatasetError> {
    let list_err = |source| DatasetError::List {
        path: dir.into(),
        source,
    };
    for entry in std::fs::read_dir(dir).map_err(list_err)? {
        let path = entry.map_err(list_err)?.path();
        if path.is_dir() {
            collect_run_files(&path, out)?;
        } else if path.extension().is_some_and(|e| e == runlog::EXTENSION) {
            out.push(path);
        }
    }
    Ok(())
}
