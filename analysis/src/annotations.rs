//! The experimenter's annotations of runs to leave out of an analysis
//! (`analyze --annotations FILE`): runs whose wind readings were
//! detrimental, for example the turbulence in front of the source that
//! the thesis removed "in the most detrimental cases" (3.3.3.3). The file
//! is read and written here only.
//!
//! The format, a CSV file of two columns:
//!
//! ```text
//! # Runs left out of the analysis (comment lines start with '#').
//! run_id,reason
//! casting-30-007,wind sensor misread in the turbulence before the source
//! casting-30-012,"robot 2's board reset, readings frozen for 4 s"
//! ```
//!
//! - the first line that is neither blank nor a comment is the header,
//!   exactly `run_id,reason`;
//! - then one run per line: its id (as in the run's metadata), a comma,
//!   and why it is left out (everything after the first comma, trimmed;
//!   it may hold commas, and may be quoted in double quotes, `""` for a
//!   quote, as a spreadsheet writes it);
//! - blank lines and lines starting with `#` are skipped;
//! - a run id may be listed once, and every run needs a reason.
//!
//! A bad file is refused with its path and line. This module depends on
//! nothing else of the analysis (the fuzz target builds it alone).
//!
//! ```
//! use analysis::Annotations;
//! let text = "run_id,reason\n# a comment\nr-1,wind misread\nr-2,\"frozen, reset\"\n";
//! let a = Annotations::parse(text, "notes.csv".as_ref()).unwrap();
//! assert_eq!(a.reason("r-2"), Some("frozen, reset"));
//! assert_eq!(a.runs.len(), 2);
//! assert_eq!(Annotations::parse(&a.to_csv(), "notes.csv".as_ref()).unwrap(), a);
//! let bad = Annotations::parse("run_id,reason\nr-1\n", "notes.csv".as_ref()).unwrap_err();
//! assert_eq!(bad.to_string(), "notes.csv:2: 'r-1': no reason (write run_id,reason)");
//! ```

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::Serialize;

/// The header line of an annotations file.
pub const ANNOTATIONS_HEADER: &str = "run_id,reason";

/// One run the experimenter leaves out, and why.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct LeftOutRun {
    /// The run's id.
    pub run_id: String,
    /// Why, in the experimenter's words.
    pub reason: String,
}

/// The runs an annotations file lists, in the file's order.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Annotations {
    /// Where the list was read from (for the report).
    pub origin: PathBuf,
    /// The listed runs, in the file's order.
    pub runs: Vec<LeftOutRun>,
}

/// An annotations file that cannot be read or is not one.
#[derive(Debug, thiserror::Error)]
pub enum AnnotationsError {
    /// The file cannot be read.
    #[error("cannot read {path}: {source}")]
    Read {
        /// The file.
        path: PathBuf,
        /// The operating system's error.
        source: std::io::Error,
    },
    /// A line that is not what the format asks for.
    #[error("{path}:{line}: {reason}")]
    Line {
        /// The file.
        path: PathBuf,
        /// The line, counted from 1.
        line: usize,
        /// What is wrong.
        reason: String,
    },
}

impl Annotations {
    /// Reads an annotations file (the format is in this module's docs).
    pub fn read(path: &Path) -> Result<Annotations, AnnotationsError> {
        let text = std::fs::read_to_string(path).map_err(|source| AnnotationsError::Read {
            path: path.to_path_buf(),
            source,
        })?;
        Annotations::parse(&text, path)
    }

    /// Parses the text of an annotations file read from `origin`.
    pub fn parse(text: &str, origin: &Path) -> Result<Annotations, AnnotationsError> {
        let bad = |line: usize, reason: String| AnnotationsError::Line {
            path: origin.to_path_buf(),
            line,
            reason,
        };
        let mut runs: Vec<LeftOutRun> = Vec::new();
        let mut listed: BTreeMap<String, usize> = BTreeMap::new();
        let mut header = false;
        // A spreadsheet's "CSV UTF-8" starts with a byte-order mark.
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        for (i, raw) in text.lines().enumerate() {
            let number = i + 1;
            let line = raw.trim();
            if line.is_empty() || line.starts_with('#') {
                continue;
            }
            if !header {
                let names: Vec<&str> = line.split(',').map(str::trim).collect();
                if names != ["run_id", "reason"] {
                    return Err(bad(
                        number,
                        format!("the header must be '{ANNOTATIONS_HEADER}', got '{line}'"),
                    ));
                }
                header = true;
                continue;
            }
            let Some((id, reason)) = line.split_once(',') else {
                return Err(bad(
                    number,
                    format!("'{line}': no reason (write {ANNOTATIONS_HEADER})"),
                ));
            };
            let id = id.trim();
            if id.is_empty() {
                return Err(bad(number, "no run id before the comma".into()));
            }
            let reason = unquote(reason.trim()).map_err(|why| bad(number, why))?;
            if reason.trim().is_empty() {
                return Err(bad(number, format!("'{id}': the reason is empty")));
            }
            if let Some(first) = listed.insert(id.to_string(), number) {
                return Err(bad(
                    number,
                    format!("run '{id}' is listed twice (first on line {first})"),
                ));
            }
            runs.push(LeftOutRun {
                run_id: id.to_string(),
                reason,
            });
        }
        if !header {
            return Err(bad(
                text.lines().count().max(1),
                format!("no header: the file starts with '{ANNOTATIONS_HEADER}'"),
            ));
        }
        Ok(Annotations {
            origin: origin.to_path_buf(),
            runs,
        })
    }

    /// Why run `run_id` is left out, if it is listed.
    pub fn reason(&self, run_id: &str) -> Option<&str> {
        self.runs
            .iter()
            .find(|r| r.run_id == run_id)
            .map(|r| r.reason.as_str())
    }

    /// The file's text: the header and one line per run, a reason quoted
    /// where it must be (what [`Annotations::parse`] reads back).
    pub fn to_csv(&self) -> String {
        let mut out = format!("{ANNOTATIONS_HEADER}\n");
        for r in &self.runs {
            let reason = if r.reason.starts_with('"') || r.reason != r.reason.trim() {
                format!("\"{}\"", r.reason.replace('"', "\"\""))
            } else {
                r.reason.clone()
            };
            out.push_str(&format!("{},{reason}\n", r.run_id));
        }
        out
    }
}

/// A reason as written: bare, or in double quotes with `""` for a quote.
fn unquote(field: &str) -> Result<String, String> {
    let Some(inner) = field.strip_prefix('"') else {
        return Ok(field.to_string());
    };
    let Some(inner) = inner.strip_suffix('"') else {
        return Err(format!("the quoted reason {field} has no closing quote"));
    };
    let mut out = String::new();
    let mut chars = inner.chars().peekable();
    while let Some(c) = chars.next() {
        if c == '"' {
            if chars.next() != Some('"') {
                return Err(format!(
                    "a quote inside the quoted reason {field} is not doubled (\"\")"
                ));
            }
        }
        out.push(c);
    }
    Ok(out)
}
