//! The plume file (`PLUME.toml`, `plumelab.plume/1`): a plume section as
//! `plumelab tunnel fit` writes it, and `plume = { from = "PLUME.toml" }`
//! in a sweep configuration or a rehearsal's world, resolved where that
//! file is read into the concrete filament parameters (so a run's metadata
//! records numbers, never a file name).
//!
//! ```toml
//! format = "plumelab.plume/1"
//!
//! [plume]            # a sweep configuration's plume, as is
//! model = "filament"
//! sigma_p_m_s = 0.1
//! drift_per_m = 0.05
//! # ...
//!
//! [fit]              # how it was found (free-form, not read back)
//! scan = "scan.csv"
//! ```
//!
//! Keys written beside `from` override the file's:
//! `plume = { from = "PLUME.toml", particles = 1e10 }`.

use std::path::{Path, PathBuf};

/// The plume file's format marker.
pub const PLUME_FORMAT: &str = "plumelab.plume/1";

/// A plume file that cannot be used, naming the file.
#[derive(Debug, thiserror::Error)]
pub enum PlumeFileError {
    /// Reading or writing it failed.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The operating system's error.
        source: std::io::Error,
    },
    /// It is not TOML, or not a plume file.
    #[error("{path}: {reason}")]
    Invalid {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// `plume = { from = ... }` whose `from` is not a path.
    #[error("plume.from must be a file name, got {0}")]
    From(String),
}

/// The text of a plume file: `plume` (a filament model) and `fit`, the
/// fit's account, each a TOML table; `comment` opens it, one `#` line each.
pub fn plume_file_text(
    comment: &str,
    plume: &crate::config::PlumeConfig,
    fit: toml::Table,
) -> String {
    let mut root = toml::Table::new();
    root.insert("format".into(), PLUME_FORMAT.into());
    root.insert(
        "plume".into(),
        toml::Value::try_from(plume).expect("a plume configuration is a TOML table"),
    );
    root.insert("fit".into(), toml::Value::Table(fit));
    let mut text: String = comment.lines().map(|l| format!("# {l}\n")).collect();
    text.push_str(&toml::to_string(&root).expect("tables of numbers and words are TOML"));
    text
}

/// The `plume` table of the plume file at `path`.
pub fn read_plume_table(path: &Path) -> Result<toml::Table, PlumeFileError> {
    let text = std::fs::read_to_string(path).map_err(|source| PlumeFileError::Io {
        path: path.into(),
        source,
    })?;
    let invalid = |reason: String| PlumeFileError::Invalid {
        path: path.into(),
        reason,
    };
    let mut root: toml::Table = toml::from_str(&text).map_err(|e| invalid(e.to_string()))?;
    match root.get("format").and_then(|f| f.as_str()) {
        Some(PLUME_FORMAT) => {}
        other => {
            return Err(invalid(format!(
                "format is {}, expected '{PLUME_FORMAT}'",
                other.map_or("missing".into(), |f| format!("'{f}'"))
            )))
        }
    }
    match root.remove("plume") {
        Some(toml::Value::Table(plume)) => Ok(plume),
        _ => Err(invalid("no [plume] table".into())),
    }
}

/// Replaces `plume = { from = "FILE" }` in a configuration's table by the
/// file's plume (`FILE` relative to `base`), the table's other keys over
/// it; true if it did. A configuration without `from` is left as it is.
pub fn resolve_plume_from(table: &mut toml::Table, base: &Path) -> Result<bool, PlumeFileError> {
    let Some(toml::Value::Table(plume)) = table.get_mut("plume") else {
        return Ok(false);
    };
    let Some(from) = plume.remove("from") else {
        return Ok(false);
    };
    let toml::Value::String(from) = from else {
        return Err(PlumeFileError::From(from.to_string()));
    };
    let mut resolved = read_plume_table(&base.join(from))?;
    for (key, value) in std::mem::take(plume) {
        resolved.insert(key, value);
    }
    *plume = resolved;
    Ok(true)
}

/// For a file holding a configuration at `at` (the rehearsal's
/// `["simulate", "world"]`): its table with the plume file resolved, or
/// `None` when the text names no plume file there (or is not TOML: its
/// own reader reports that).
pub fn resolve_plume_from_at(
    text: &str,
    at: &[&str],
    base: &Path,
) -> Result<Option<toml::Table>, PlumeFileError> {
    let Ok(mut root) = toml::from_str::<toml::Table>(text) else {
        return Ok(None);
    };
    let mut table = &mut root;
    for key in at {
        match table.get_mut(*key) {
            Some(toml::Value::Table(inner)) => table = inner,
            _ => return Ok(None),
        }
    }
    Ok(resolve_plume_from(table, base)?.then_some(root))
}
