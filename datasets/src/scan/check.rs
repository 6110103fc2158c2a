//! What every scan must be, however it was made: finite numbers, points
//! inside the arena, each point once, no hole in a grid.

use std::collections::{BTreeMap, BTreeSet, HashMap};
use std::path::Path;

use super::{ScanError, ScanMetadata, ScanPoint, ScanQuantity, TUNNEL_HEIGHT_M};

/// How far beyond a wall a point may lie and still count as on it
/// (coordinates printed with a few digits), metres.
const WALL_TOLERANCE_M: f64 = 1e-6;

/// A coordinate in whole micrometres: coordinates that close are one grid
/// line (a log prints a few digits, a sum of steps jitters in the last).
pub(super) fn micrometres(v: f64) -> i64 {
    (v * 1e6).round() as i64
}

/// The distinct values (to the micrometre), ascending.
pub(super) fn grid_lines(values: impl Iterator<Item = f64>) -> Vec<f64> {
    let mut lines: BTreeMap<i64, f64> = BTreeMap::new();
    for v in values {
        lines.entry(micrometres(v)).or_insert(v);
    }
    lines.into_values().collect()
}

/// Checks `points`, the k-th read from line `lines[k]` of `origin`.
pub(super) fn check_points(
    points: &[ScanPoint],
    lines: &[usize],
    metadata: &ScanMetadata,
    origin: &Path,
) -> Result<(), ScanError> {
    if points.is_empty() {
        return Err(ScanError::Empty {
            path: origin.to_path_buf(),
            reason: "no points".into(),
        });
    }
    let (length_m, width_m) = metadata.arena_or_lab();
    let inside = |v: f64, extent: f64| (-WALL_TOLERANCE_M..=extent + WALL_TOLERANCE_M).contains(&v);
    type Key = (ScanQuantity, i64, i64, i64);
    let mut first: HashMap<Key, usize> = HashMap::with_capacity(points.len());
    for (p, &line) in points.iter().zip(lines) {
        finite(p, line, origin)?;
        if !(inside(p.x_m, length_m) && inside(p.y_m, width_m) && inside(p.z_m, TUNNEL_HEIGHT_M)) {
            return Err(ScanError::OutsideArena {
                path: origin.to_path_buf(),
                line,
                x_m: p.x_m,
                y_m: p.y_m,
                z_m: p.z_m,
                length_m,
                width_m,
                height_m: TUNNEL_HEIGHT_M,
            });
        }
        let key = (
            p.quantity,
            micrometres(p.x_m),
            micrometres(p.y_m),
            micrometres(p.z_m),
        );
        if let Some(&first_line) = first.get(&key) {
            return Err(ScanError::Duplicate {
                path: origin.to_path_buf(),
                line,
                first_line,
                quantity: p.quantity,
                x_m: p.x_m,
                y_m: p.y_m,
                z_m: p.z_m,
            });
        }
        first.insert(key, line);
    }
    holes(points, lines, metadata, origin)
}

/// A point built in memory with a non-finite number, or a negative sd.
fn finite(p: &ScanPoint, line: usize, origin: &Path) -> Result<(), ScanError> {
    let fields = [("x", p.x_m), ("y", p.y_m), ("z", p.z_m), ("value", p.value)];
    let sd = p.sd.map(|sd| ("sd", sd));
    for (column, v) in fields.into_iter().chain(sd) {
        if !v.is_finite() {
            return Err(ScanError::NotANumber {
                path: origin.to_path_buf(),
                line,
                column: column.into(),
                text: v.to_string(),
            });
        }
    }
    if p.sd.is_some_and(|sd| sd < 0.0) || p.n == Some(0) {
        return Err(ScanError::Line {
            path: origin.to_path_buf(),
            line,
            reason: "sd must not be negative and n must be positive".into(),
        });
    }
    Ok(())
}

/// The grid of each quantity at each height: every x line crosses every
/// y line, but where the crossing lies inside an obstacle.
fn holes(
    points: &[ScanPoint],
    lines: &[usize],
    metadata: &ScanMetadata,
    origin: &Path,
) -> Result<(), ScanError> {
    // (quantity, z) -> x -> the row's points and their lines.
    type Rows<'p> = BTreeMap<i64, Vec<(&'p ScanPoint, usize)>>;
    let mut layers: BTreeMap<(ScanQuantity, i64), Rows> = BTreeMap::new();
    for (p, &line) in points.iter().zip(lines) {
        layers
            .entry((p.quantity, micrometres(p.z_m)))
            .or_default()
            .entry(micrometres(p.x_m))
            .or_default()
            .push((p, line));
    }
    for ((quantity, _), rows) in &layers {
        let mut ys: BTreeMap<i64, f64> = BTreeMap::new();
        for row in rows.values() {
            for (p, _) in row {
                ys.entry(micrometres(p.y_m)).or_insert(p.y_m);
            }
        }
        for row in rows.values() {
            let here: BTreeSet<i64> = row.iter().map(|(p, _)| micrometres(p.y_m)).collect();
            let (x_m, z_m) = (row[0].0.x_m, row[0].0.z_m);
            let start = row.iter().map(|&(_, line)| line).min().unwrap_or(0);
            for (key, &y_m) in &ys {
                if here.contains(key) || metadata.obstacles.iter().any(|o| o.contains(x_m, y_m)) {
                    continue;
                }
                return Err(ScanError::MissingPoint {
                    path: origin.to_path_buf(),
                    line: start,
                    quantity: *quantity,
                    x_m,
                    y_m,
                    z_m,
                });
            }
        }
    }
    Ok(())
}
