//! The analysis's output tables, built once and written both as CSV and as
//! Parquet (for polars, pandas, DuckDB), so the two cannot disagree.

use std::path::Path;

use polars::prelude::*;

use crate::AnalysisError;

/// One value of a table.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Cell {
    Text(String),
    Number(Option<f64>),
    Count(Option<u64>),
    Flag(bool),
}

/// Named columns and rows of cells (every row as long as the names).
#[derive(Debug, Clone, Default)]
pub(crate) struct Table {
    pub names: Vec<&'static str>,
    pub rows: Vec<Vec<Cell>>,
}

fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

impl Table {
    pub fn new(names: &[&'static str]) -> Self {
        Table {
            names: names.to_vec(),
            rows: Vec::new(),
        }
    }

    pub fn push(&mut self, row: Vec<Cell>) {
        debug_assert_eq!(row.len(), self.names.len());
        self.rows.push(row);
    }

    /// CSV: a header, numbers as Rust prints them (shortest round trip),
    /// empty where missing, text quoted where it must be.
    pub fn csv(&self) -> String {
        let mut out = self.names.join(",");
        out.push('\n');
        for row in &self.rows {
            let fields: Vec<String> = row
                .iter()
                .map(|c| match c {
                    Cell::Text(s) => csv_field(s),
                    Cell::Number(v) => v.map(|x| format!("{x}")).unwrap_or_default(),
                    Cell::Count(v) => v.map(|x| x.to_string()).unwrap_or_default(),
                    Cell::Flag(b) => b.to_string(),
                })
                .collect();
            out += &fields.join(",");
            out.push('\n');
        }
        out
    }

    /// The same table as a DataFrame: a column's type is its cells' kind.
    pub fn frame(&self) -> PolarsResult<DataFrame> {
        let columns: Vec<Column> = self
            .names
            .iter()
            .enumerate()
            .map(|(i, name)| {
                let cells = self.rows.iter().map(|r| &r[i]);
                let kind = self.rows.iter().map(|r| &r[i]).next();
                match kind {
                    Some(Cell::Number(_)) | None => Column::new(
                        (*name).into(),
                        cells
                            .map(|c| if let Cell::Number(v) = c { *v } else { None })
                            .collect::<Vec<Option<f64>>>(),
                    ),
                    Some(Cell::Count(_)) => Column::new(
                        (*name).into(),
                        cells
                            .map(|c| if let Cell::Count(v) = c { *v } else { None })
                            .collect::<Vec<Option<u64>>>(),
                    ),
                    Some(Cell::Flag(_)) => Column::new(
                        (*name).into(),
                        cells
                            .map(|c| matches!(c, Cell::Flag(true)))
                            .collect::<Vec<bool>>(),
                    ),
                    Some(Cell::Text(_)) => Column::new(
                        (*name).into(),
                        cells
                            .map(|c| {
                                if let Cell::Text(s) = c {
                                    s.as_str()
                                } else {
                                    ""
                                }
                            })
                            .collect::<Vec<&str>>(),
                    ),
                }
            })
            .collect();
        DataFrame::new(self.rows.len(), columns)
    }

    /// Writes `STEM.csv`; returns its path.
    pub fn write_csv(&self, dir: &Path, stem: &str) -> Result<std::path::PathBuf, AnalysisError> {
        let csv = dir.join(format!("{stem}.csv"));
        std::fs::write(&csv, self.csv()).map_err(|source| AnalysisError::Write {
            path: csv.clone(),
            source,
        })?;
        Ok(csv)
    }

    /// Writes `STEM.csv` and `STEM.parquet`; returns both paths.
    pub fn write(&self, dir: &Path, stem: &str) -> Result<Vec<std::path::PathBuf>, AnalysisError> {
        let csv = self.write_csv(dir, stem)?;
        let parquet = dir.join(format!("{stem}.parquet"));
        let failed = |e: PolarsError| AnalysisError::Write {
            path: parquet.clone(),
            source: std::io::Error::other(e.to_string()),
        };
        let mut frame = self.frame().map_err(failed)?;
        let file = std::fs::File::create(&parquet).map_err(|source| AnalysisError::Write {
            path: parquet.clone(),
            source,
        })?;
        ParquetWriter::new(file)
            .with_compression(ParquetCompression::Zstd(None))
            .finish(&mut frame)
            .map_err(failed)?;
        Ok(vec![csv, parquet])
    }
}
