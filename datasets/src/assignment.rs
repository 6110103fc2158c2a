//! Optimal one-to-one assignment with a gate: detections to tracks (the
//! SwisTrack import's identities), red to green LEDs and detections to
//! robots (the tracker). One place, so that every pairing in the suite is
//! the same least-total-cost matching.

/// For each of `rows` items, the column it is assigned to: the one-to-one
/// assignment of least total `cost` (Kuhn-Munkres, through the pathfinding
/// crate, on integer costs of a millionth of the gate), with no pair costing
/// more than `gate` (those rows get `None`). Unlike a greedy nearest-first
/// matching, a column never serves two rows and one close pair never
/// steals the partner of two others.
pub fn optimal_assignment(
    rows: usize,
    columns: usize,
    cost: &dyn Fn(usize, usize) -> f64,
    gate: f64,
) -> Vec<Option<usize>> {
    use pathfinding::kuhn_munkres::kuhn_munkres_min;
    use pathfinding::matrix::Matrix;
    if rows == 0 || columns == 0 || !(gate > 0.0) {
        return vec![None; rows];
    }
    // Pairs beyond the gate cost more than any set of allowed ones, so the
    // solver takes them only where nothing else is left.
    // Integer costs for the solver: the gate is a million units.
    let scale = 1e6 / gate;
    let forbidden = 1_000_000i64 * (rows.max(columns) as i64 + 1);
    let weight = |r: usize, c: usize| {
        let d = cost(r, c);
        if d.is_finite() && d <= gate {
            (d.max(0.0) * scale) as i64
        } else {
            forbidden
        }
    };
    let mut out = vec![None; rows];
    if rows <= columns {
        let m = Matrix::from_fn(rows, columns, |(r, c)| weight(r, c));
        let (_, assignment) = kuhn_munkres_min(&m);
        for (r, c) in assignment.into_iter().enumerate() {
            if weight(r, c) < forbidden {
                out[r] = Some(c);
            }
        }
    } else {
        let m = Matrix::from_fn(columns, rows, |(c, r)| weight(r, c));
        let (_, assignment) = kuhn_munkres_min(&m);
        for (c, r) in assignment.into_iter().enumerate() {
            if weight(r, c) < forbidden {
                out[r] = Some(c);
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::optimal_assignment;

    #[test]
    fn one_column_never_serves_two_rows() {
        // Two rows at 0 and 2, one column at 1.1: greedy would give the
        // column to row 1 after row 0 took it, or to both.
        let (rows, cols) = ([0.0, 2.0], [1.1]);
        let cost = |r: usize, c: usize| (rows[r] - cols[c] as f64).abs();
        assert_eq!(optimal_assignment(2, 1, &cost, 5.0), vec![None, Some(0)]);
        // Least total cost, not nearest first: rows 0, 1; columns 0.9, 2.0.
        let (rows, cols) = ([0.0, 1.0], [0.9, 2.0]);
        let cost = |r: usize, c: usize| (rows[r] - cols[c] as f64).abs();
        assert_eq!(optimal_assignment(2, 2, &cost, 5.0), vec![Some(0), Some(1)]);
        // Beyond the gate: unassigned (only row 1 and column 0 are close).
        assert_eq!(optimal_assignment(2, 2, &cost, 0.5), vec![None, Some(0)]);
    }
}
