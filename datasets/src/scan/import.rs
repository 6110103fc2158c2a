//! The traversing system's files into scans: its point-per-line log and a
//! plain grid of values.

use std::path::Path;

use super::csv::{content, number};
use super::{check, metadata, Scan, ScanError, ScanPoint, ScanQuantity};

/// A line's fields: split at commas when it has any, else at spaces and tabs.
fn fields(t: &str) -> Vec<&str> {
    if t.contains(',') {
        t.split(',').map(str::trim).collect()
    } else {
        t.split_whitespace().collect()
    }
}

/// The `#` lines of `text` and its other lines, each with its 1-based number.
fn split(text: &str) -> (Vec<(usize, &str)>, Vec<(usize, &str)>) {
    let (mut comments, mut data) = (Vec::new(), Vec::new());
    for (n, raw) in text.lines().enumerate() {
        let Some(t) = content(raw) else { continue };
        match t.strip_prefix('#') {
            Some(c) => comments.push((n + 1, c)),
            None => data.push((n + 1, t)),
        }
    }
    (comments, data)
}

pub(super) fn log(
    text: &str,
    origin: &Path,
    quantity: ScanQuantity,
    overrides: &[(String, String)],
) -> Result<Scan, ScanError> {
    let (comments, data) = split(text);
    let mut metadata = metadata::read(&comments, overrides, origin)?;
    let (mut points, mut lines) = (Vec::new(), Vec::new());
    for &(line, t) in &data {
        let f = fields(t);
        if f.len() < 4 {
            return Err(ScanError::Line {
                path: origin.to_path_buf(),
                line,
                reason: format!(
                    "{} fields: a log line is x y z and at least one sample",
                    f.len()
                ),
            });
        }
        let coordinate = |k: usize| number(f[k], ["x", "y", "z"][k], line, origin);
        let (x_m, y_m, z_m) = (coordinate(0)?, coordinate(1)?, coordinate(2)?);
        let samples = f[3..]
            .iter()
            .enumerate()
            .map(|(k, s)| number(s, &format!("sample {}", k + 1), line, origin))
            .collect::<Result<Vec<f64>, _>>()?;
        if let Some(expected) = metadata.samples_per_point {
            if samples.len() != expected as usize {
                return Err(ScanError::Line {
                    path: origin.to_path_buf(),
                    line,
                    reason: format!(
                        "{} samples, samples_per_point says {expected} (a cut line?)",
                        samples.len()
                    ),
                });
            }
        }
        let (value, sd) = mean_sd(&samples);
        points.push(ScanPoint {
            x_m,
            y_m,
            z_m,
            quantity,
            value,
            sd,
            n: Some(samples.len() as u32),
        });
        lines.push(line);
    }
    if metadata.samples_per_point.is_none() {
        let counts = check::grid_lines(points.iter().filter_map(|p| p.n).map(f64::from));
        if let [n] = counts[..] {
            metadata.samples_per_point = Some(n as u32);
        }
    }
    check::check_points(&points, &lines, &metadata, origin)?;
    Ok(Scan { metadata, points })
}

/// The samples' mean and standard deviation (n - 1; none for one sample).
fn mean_sd(samples: &[f64]) -> (f64, Option<f64>) {
    let n = samples.len() as f64;
    let mean = samples.iter().sum::<f64>() / n;
    let sd = (samples.len() > 1)
        .then(|| (samples.iter().map(|s| (s - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt());
    (mean, sd)
}

pub(super) fn grid(
    text: &str,
    origin: &Path,
    quantity: ScanQuantity,
    z_m: f64,
    overrides: &[(String, String)],
) -> Result<Scan, ScanError> {
    let (comments, data) = split(text);
    let metadata = metadata::read(&comments, overrides, origin)?;
    let Some((&(header_line, header), rows)) = data.split_first() else {
        return Err(ScanError::Empty {
            path: origin.to_path_buf(),
            reason: "no header line of x values".into(),
        });
    };
    let xs = fields(header)
        .iter()
        .skip(1)
        .enumerate()
        .map(|(k, s)| number(s, &format!("x of column {}", k + 2), header_line, origin))
        .collect::<Result<Vec<f64>, _>>()?;
    if !z_m.is_finite() {
        return Err(ScanError::NotANumber {
            path: origin.to_path_buf(),
            line: 0,
            column: "z".into(),
            text: z_m.to_string(),
        });
    }
    let (mut points, mut lines) = (Vec::new(), Vec::new());
    for &(line, t) in rows {
        let f = fields(t);
        if f.len() != xs.len() + 1 {
            return Err(ScanError::Line {
                path: origin.to_path_buf(),
                line,
                reason: format!(
                    "{} fields: the header has a y column and {} x values",
                    f.len(),
                    xs.len()
                ),
            });
        }
        let y_m = number(f[0], "y", line, origin)?;
        for (k, (&x_m, cell)) in xs.iter().zip(&f[1..]).enumerate() {
            if matches!(*cell, "" | "-") {
                if metadata.obstacles.iter().any(|o| o.contains(x_m, y_m)) {
                    continue;
                }
                return Err(ScanError::MissingPoint {
                    path: origin.to_path_buf(),
                    line,
                    quantity,
                    x_m,
                    y_m,
                    z_m,
                });
            }
            let value = number(cell, &format!("value of column {}", k + 2), line, origin)?;
            points.push(ScanPoint {
                x_m,
                y_m,
                z_m,
                quantity,
                value,
                sd: None,
                n: None,
            });
            lines.push(line);
        }
    }
    check::check_points(&points, &lines, &metadata, origin)?;
    Ok(Scan { metadata, points })
}
