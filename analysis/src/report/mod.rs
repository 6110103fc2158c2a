//! Writing an analysis: its tables (CSV, Parquet, JSON), its figures (SVG
//! and PNG, drawn by `charts`) and a self-contained HTML page, which opens
//! with the caller's [`Preamble`] and sets a Table 3.1 sweep beside the
//! thesis's published values ([`THESIS_TABLE_3_1`]).

mod figures;
mod html;
mod preamble;
mod sweep;
mod tables;
mod team_arrows;
mod thesis;
mod theory;

use std::path::{Path, PathBuf};

pub use preamble::{Preamble, PreambleStep, PreambleSteps, PREAMBLE_FORMAT};
pub(crate) use tables::configurations_table;
pub use thesis::{ThesisRow, THESIS_CAMPAIGN, THESIS_TABLE_3_1};

use crate::{Analysis, AnalysisError};

fn write(path: &Path, text: &str) -> Result<(), AnalysisError> {
    std::fs::write(path, text).map_err(|source| AnalysisError::Write {
        path: path.to_path_buf(),
        source,
    })
}

/// Writes `OUT/{runs.csv, runs.parquet, configurations.csv,
/// configurations.parquet, comparisons.csv, teams.csv, analysis.json,
/// figures/*, report.html}`; returns the files.
pub fn write_report(analysis: &Analysis, out: &Path) -> Result<Vec<PathBuf>, AnalysisError> {
    let figures_dir = out.join("figures");
    std::fs::create_dir_all(&figures_dir).map_err(|source| AnalysisError::Write {
        path: figures_dir.clone(),
        source,
    })?;
    let mut files = tables::write_tables(analysis, out)?;
    let figures = figures::draw_figures(analysis, &figures_dir)?;
    let page = html::html_report(analysis, &figures)?;
    let path = out.join("report.html");
    write(&path, &page)?;
    files.extend(figures);
    files.push(path);
    Ok(files)
}
