//! The scan file's text: parsed into a [`Scan`] and written from one.

use std::fmt::Write as _;
use std::path::Path;

use super::{check, metadata, Scan, ScanError, ScanPoint, ScanQuantity};

/// The columns, in order; the last two optional.
const COLUMNS: [&str; 7] = ["x", "y", "z", "quantity", "value", "sd", "n"];

/// Columns without `sd` and `n`.
const SHORT: usize = 5;

/// A line's text without the byte-order mark and surrounding spaces;
/// `None` for a blank line.
pub(super) fn content(raw: &str) -> Option<&str> {
    let t = raw.trim_start_matches('\u{feff}').trim();
    (!t.is_empty()).then_some(t)
}

/// A finite number, or [`ScanError::NotANumber`] naming `column`.
pub(super) fn number(
    text: &str,
    column: &str,
    line: usize,
    origin: &Path,
) -> Result<f64, ScanError> {
    text.parse::<f64>()
        .ok()
        .filter(|v| v.is_finite())
        .ok_or_else(|| ScanError::NotANumber {
            path: origin.to_path_buf(),
            line,
            column: column.to_string(),
            text: text.to_string(),
        })
}

pub(super) fn parse(text: &str, origin: &Path) -> Result<Scan, ScanError> {
    let mut comments = Vec::new();
    let mut columns: Option<usize> = None;
    let mut points = Vec::new();
    let mut lines = Vec::new();
    for (n, raw) in text.lines().enumerate() {
        let line = n + 1;
        let Some(t) = content(raw) else { continue };
        if let Some(comment) = t.strip_prefix('#') {
            comments.push((line, comment));
            continue;
        }
        let fields: Vec<&str> = t.split(',').map(str::trim).collect();
        match columns {
            None => columns = Some(header(&fields, line, origin)?),
            Some(width) => {
                points.push(point(&fields, width, line, origin)?);
                lines.push(line);
            }
        }
    }
    let metadata = metadata::read(&comments, &[], origin)?;
    if columns.is_none() {
        return Err(ScanError::Empty {
            path: origin.to_path_buf(),
            reason: format!("no header line ({})", COLUMNS.join(",")),
        });
    }
    check::check_points(&points, &lines, &metadata, origin)?;
    Ok(Scan { metadata, points })
}

/// How many columns the header names.
fn header(fields: &[&str], line: usize, origin: &Path) -> Result<usize, ScanError> {
    let names: Vec<String> = fields.iter().map(|f| f.to_ascii_lowercase()).collect();
    if names.len() == SHORT && names == COLUMNS[..SHORT] || names == COLUMNS {
        return Ok(names.len());
    }
    Err(ScanError::Line {
        path: origin.to_path_buf(),
        line,
        reason: format!(
            "the header is '{}', not {} or {}",
            fields.join(","),
            COLUMNS[..SHORT].join(","),
            COLUMNS.join(",")
        ),
    })
}

fn point(
    fields: &[&str],
    width: usize,
    line: usize,
    origin: &Path,
) -> Result<ScanPoint, ScanError> {
    let bad = |reason: String| ScanError::Line {
        path: origin.to_path_buf(),
        line,
        reason,
    };
    if fields.len() != width {
        return Err(bad(format!(
            "{} fields, the header names {width}",
            fields.len()
        )));
    }
    let num = |k: usize| number(fields[k], COLUMNS[k], line, origin);
    let (x_m, y_m, z_m) = (num(0)?, num(1)?, num(2)?);
    let quantity: ScanQuantity = fields[3].parse().map_err(bad)?;
    let value = num(4)?;
    let sd = match fields.get(5) {
        None | Some(&"") => None,
        Some(_) => {
            let sd = num(5)?;
            if sd < 0.0 {
                return Err(bad(format!("sd {sd} is negative")));
            }
            Some(sd)
        }
    };
    let n = match fields.get(6) {
        None | Some(&"") => None,
        Some(text) => Some(
            text.parse::<u32>()
                .ok()
                .filter(|&n| n > 0)
                .ok_or_else(|| bad(format!("n '{text}' is not a positive whole number")))?,
        ),
    };
    Ok(ScanPoint {
        x_m,
        y_m,
        z_m,
        quantity,
        value,
        sd,
        n,
    })
}

/// Whether the file needs the `sd,n` columns.
fn with_spread(scan: &Scan) -> bool {
    scan.points.iter().any(|p| p.sd.is_some() || p.n.is_some())
}

pub(super) fn to_csv(scan: &Scan) -> String {
    let mut out = metadata::lines(&scan.metadata);
    let spread = with_spread(scan);
    let width = if spread { COLUMNS.len() } else { SHORT };
    out += &COLUMNS[..width].join(",");
    out.push('\n');
    for p in &scan.points {
        let _ = write!(
            out,
            "{},{},{},{},{}",
            p.x_m, p.y_m, p.z_m, p.quantity, p.value
        );
        if spread {
            let sd = p.sd.map(|v| v.to_string()).unwrap_or_default();
            let n = p.n.map(|v| v.to_string()).unwrap_or_default();
            let _ = write!(out, ",{sd},{n}");
        }
        out.push('\n');
    }
    out
}

/// The line [`to_csv`] writes the first point on.
pub(super) fn first_point_line(scan: &Scan) -> usize {
    metadata::lines(&scan.metadata).lines().count() + 2
}
