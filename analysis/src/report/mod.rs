//! Writing an analysis: its tables (CSV, Parquet, JSON), its figures (SVG
//! and PNG, drawn by `charts`, each with the CSV of its data) and a
//! self-contained HTML page, which opens with the caller's [`Preamble`]
//! and sets a Table 3.1 sweep beside the thesis's published values
//! ([`THESIS_TABLE_3_1`]); or the figures alone, in the formats a
//! manuscript wants ([`write_figures`]).

mod categories;
mod figures;
mod html;
mod preamble;
mod sweep;
mod tables;
mod team_arrows;
mod teams;
mod text;
mod theory;
mod thesis;

use std::path::{Path, PathBuf};

pub use preamble::{Preamble, PreambleStep, PreambleSteps, PREAMBLE_FORMAT};
pub(crate) use tables::configurations_table;
pub use thesis::{ThesisRow, THESIS_CAMPAIGN, THESIS_TABLE_3_1};

use charts::FigureFormat;

use crate::{Analysis, AnalysisError};

fn write(path: &Path, text: &str) -> Result<(), AnalysisError> {
    std::fs::write(path, text).map_err(|source| AnalysisError::Write {
        path: path.to_path_buf(),
        source,
    })
}

/// Writes `OUT/{runs.csv, runs.parquet, configurations.csv,
/// configurations.parquet, comparisons.csv, teams.csv, analysis.json,
/// figures/*, report.html}` (each figure as SVG and PNG with the CSV it was
/// drawn from); returns the files.
pub fn write_report(analysis: &Analysis, out: &Path) -> Result<Vec<PathBuf>, AnalysisError> {
    let figures_dir = out.join("figures");
    std::fs::create_dir_all(&figures_dir).map_err(|source| AnalysisError::Write {
        path: figures_dir.clone(),
        source,
    })?;
    let mut files = tables::write_tables(analysis, out)?;
    let figures = figures::draw_figures(analysis, &figures_dir)?;
    let page = html::html_report(analysis, &figures, &teams::sections(analysis))?;
    let path = out.join("report.html");
    write(&path, &page)?;
    files.extend(figures);
    files.push(path);
    Ok(files)
}

/// Writes the report's figures alone into `dir`, for a manuscript: each
/// figure in every one of `formats` (PDF: vector at print size, its fonts
/// embedded; converted from the SVG), beside the CSV of the data it was
/// drawn from; no report, no tables. Returns the files, figure by figure.
pub fn write_figures(
    analysis: &Analysis,
    dir: &Path,
    formats: &[FigureFormat],
) -> Result<Vec<PathBuf>, AnalysisError> {
    std::fs::create_dir_all(dir).map_err(|source| AnalysisError::Write {
        path: dir.to_path_buf(),
        source,
    })?;
    let mut files = Vec::new();
    // Every figure family writes SVG and PNG (and the CSV); a PDF is made
    // from the SVG, and a format not asked for is removed again.
    for file in figures::draw_figures(analysis, dir)? {
        let asked = |f: FigureFormat| formats.contains(&f);
        match file.extension().and_then(|e| e.to_str()) {
            Some("svg") => {
                if asked(FigureFormat::Pdf) {
                    let pdf = file.with_extension("pdf");
                    charts::svg_to_pdf(&file, &pdf)?;
                    files.push(pdf);
                }
                keep_if(asked(FigureFormat::Svg), file, &mut files)?;
            }
            Some("png") => keep_if(asked(FigureFormat::Png), file, &mut files)?,
            _ => files.push(file),
        }
    }
    Ok(files)
}

/// Lists `file` if it is `wanted`, else removes it.
fn keep_if(wanted: bool, file: PathBuf, files: &mut Vec<PathBuf>) -> Result<(), AnalysisError> {
    if wanted {
        files.push(file);
        return Ok(());
    }
    std::fs::remove_file(&file).map_err(|source| AnalysisError::Write { path: file, source })
}
