//! A wind field on a regular grid, read from a CSV file as a CFD program
//! (or a measured wind map) exports it, and interpolated bilinearly.

use std::path::{Path, PathBuf};

/// Coordinates closer than this (metres) are the same grid line: exports
/// print coordinates with a few digits, and a mesh's nodes jitter in the last.
const SAME_LINE_M: f64 = 1e-6;

/// How far beyond the arena's walls a point may lie and still count as on
/// the wall (an export's rounding), metres.
const WALL_TOLERANCE_M: f64 = 1e-3;

/// A wind field on a regular grid: the mean wind and its turbulence at
/// each node, bilinear in between, and outside the grid the value at its
/// nearest edge.
///
/// # The file
/// CSV, one point a line, `,` between fields; blank lines and lines
/// starting with `#` are comments. The first other line is the header
/// naming the columns, in any order (case and surrounding quotes ignored):
///
/// | column | means | also read as |
/// |---|---|---|
/// | `x`, `y` | the point, arena frame, metres (x along the tunnel from the inlet) | `x_m`, `y_m`, ParaView's `Points:0`, `Points:1` |
/// | `u`, `v` | the mean wind there, m/s (u along +x) | `u_m_s`, `v_m_s`, `U:0`, `U:1` |
/// | `z` (optional) | the point's height, metres: a file of several heights is cut at the configuration's `height_m` (the layer nearest it) | `z_m`, `Points:2` |
/// | `turbulence` (optional) | turbulence intensity, the turbulent velocity's standard deviation over the local mean speed (0.1 is 10 %) | `turbulence_intensity`, `ti` |
/// | `k` (optional, instead of `turbulence`) | turbulent kinetic energy, m^2/s^2, as k-epsilon and k-omega models export it: the standard deviation is sqrt(2k/3) | `tke` |
///
/// Other columns (`w`, pressure, ...) are ignored. A file without a
/// header is read as `x,y,u,v` or `x,y,u,v,turbulence`. Without a
/// turbulence column the flow is laminar. The points must be the nodes of
/// a regular grid, each once: every x line crossing every y line (the lines
/// need not be equally spaced), inside the arena. Errors name the file and
/// the line.
///
/// ```
/// use std::path::Path;
/// use sim::WindGrid;
///
/// let text = "# a 2 x 2 grid\nx,y,u,v\n0,0,1,0\n16,0,1,0\n0,4,1,0.2\n16,4,1,0.2\n";
/// let grid = WindGrid::parse(text, Path::new("flow.csv"), None).unwrap();
/// let s = grid.sample(8.0, 3.0);
/// assert!((s.velocity[0] - 1.0).abs() < 1e-12 && (s.velocity[1] - 0.15).abs() < 1e-12);
/// let bad = WindGrid::parse("x,y,u,v\n0,0,1,zero\n", Path::new("flow.csv"), None).unwrap_err();
/// assert_eq!(bad.to_string(), "flow.csv:2: v 'zero' is not a number");
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct WindGrid {
    path: PathBuf,
    /// The grid's x lines, ascending.
    xs: Vec<f64>,
    /// Its y lines, ascending.
    ys: Vec<f64>,
    /// Node (i, j) at `j * xs.len() + i`.
    nodes: Vec<Node>,
    /// The file line each node came from.
    lines: Vec<usize>,
}

#[derive(Debug, Clone, Copy, PartialEq)]
struct Node {
    u: f64,
    v: f64,
    /// Turbulent velocity's standard deviation per component, m/s.
    sd: f64,
}

/// The field at one point: the mean wind and its turbulence.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GridSample {
    /// The mean wind, m/s.
    pub velocity: [f64; 2],
    /// The turbulent velocity's standard deviation per component, m/s.
    pub turbulence_sd: f64,
}

/// A wind field file that cannot be used, naming the file and the line.
#[derive(Debug, thiserror::Error)]
pub enum GridError {
    /// The file cannot be read.
    #[error("{}: {source}", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// The operating system's error.
        source: std::io::Error,
    },
    /// A line cannot be read: its header or a field.
    #[error("{}:{line}: {reason}", path.display())]
    Line {
        /// The file.
        path: PathBuf,
        /// The line, from 1.
        line: usize,
        /// What is wrong with it.
        reason: String,
    },
    /// A point comes twice.
    #[error("{}:{line}: the point ({x}, {y}) is already on line {first_line}", path.display())]
    Duplicate {
        /// The file.
        path: PathBuf,
        /// The second line with it.
        line: usize,
        /// The first.
        first_line: usize,
        /// The point.
        x: f64,
        /// The point.
        y: f64,
    },
    /// A point off the grid's lines: the points are not a regular grid.
    #[error(
        "{}:{line}: {axis} = {value} is on no line of a regular grid: {count} point(s) have it, \
         a grid line has {expected} (the points must be a regular grid; resample an unstructured \
         mesh onto one first)",
        path.display()
    )]
    Irregular {
        /// The file.
        path: PathBuf,
        /// The line of the point.
        line: usize,
        /// `x` or `y`.
        axis: char,
        /// Its coordinate.
        value: f64,
        /// Points with that coordinate.
        count: usize,
        /// Points a line of the grid has.
        expected: usize,
    },
    /// A node of the grid has no line.
    #[error(
        "{}:{near_line}: the grid has no point ({x}, {y}), next to this line's",
        path.display()
    )]
    Missing {
        /// The file.
        path: PathBuf,
        /// The node missing.
        x: f64,
        /// The node missing.
        y: f64,
        /// The line of a neighbouring node.
        near_line: usize,
    },
    /// A point outside the arena.
    #[error(
        "{}:{line}: the point ({x}, {y}) is outside the arena (x 0..{length_m} m, y 0..{width_m} m)",
        path.display()
    )]
    OutsideArena {
        /// The file.
        path: PathBuf,
        /// The line of the point.
        line: usize,
        /// The point.
        x: f64,
        /// The point.
        y: f64,
        /// The arena's length.
        length_m: f64,
        /// The arena's width.
        width_m: f64,
    },
    /// The file as a whole is not a grid (no points, one line, several
    /// heights and none chosen).
    #[error("{}: {reason}", path.display())]
    Grid {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
}

/// What a column holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Quantity {
    X,
    Y,
    Z,
    U,
    V,
    Intensity,
    KineticEnergy,
}

impl Quantity {
    fn of(name: &str) -> Option<Quantity> {
        Some(match name {
            "x" | "x_m" | "points:0" => Quantity::X,
            "y" | "y_m" | "points:1" => Quantity::Y,
            "z" | "z_m" | "points:2" => Quantity::Z,
            "u" | "u_m_s" | "u:0" => Quantity::U,
            "v" | "v_m_s" | "u:1" => Quantity::V,
            "turbulence" | "turbulence_intensity" | "ti" => Quantity::Intensity,
            "k" | "tke" => Quantity::KineticEnergy,
            _ => return None,
        })
    }

    fn name(self) -> &'static str {
        match self {
            Quantity::X => "x",
            Quantity::Y => "y",
            Quantity::Z => "z",
            Quantity::U => "u",
            Quantity::V => "v",
            Quantity::Intensity => "turbulence",
            Quantity::KineticEnergy => "k",
        }
    }
}

/// Where each quantity is in a line.
#[derive(Debug)]
struct Columns {
    width: usize,
    /// (quantity, column), the columns read.
    read: Vec<(Quantity, usize)>,
}

impl Columns {
    /// The columns a header names.
    fn from_header(fields: &[&str]) -> Result<Columns, String> {
        let mut read: Vec<(Quantity, usize)> = Vec::new();
        for (i, f) in fields.iter().enumerate() {
            let name = f
                .trim_matches(|c| c == '"' || c == '\'')
                .to_ascii_lowercase();
            let Some(q) = Quantity::of(&name) else {
                continue;
            };
            if read.iter().any(|(r, _)| *r == q) {
                return Err(format!("the header names {} twice", q.name()));
            }
            read.push((q, i));
        }
        for q in [Quantity::X, Quantity::Y, Quantity::U, Quantity::V] {
            if !read.iter().any(|(r, _)| *r == q) {
                return Err(format!(
                    "the header '{}' has no column {} (it needs x, y, u, v; optional z and turbulence or k)",
                    fields.join(","),
                    q.name()
                ));
            }
        }
        if read.iter().any(|(q, _)| *q == Quantity::Intensity)
            && read.iter().any(|(q, _)| *q == Quantity::KineticEnergy)
        {
            return Err("the header names both turbulence and k: give one".into());
        }
        Ok(Columns {
            width: fields.len(),
            read,
        })
    }

    /// The columns of a file without a header.
    fn headerless(width: usize) -> Result<Columns, String> {
        let mut read = vec![
            (Quantity::X, 0),
            (Quantity::Y, 1),
            (Quantity::U, 2),
            (Quantity::V, 3),
        ];
        match width {
            4 => {}
            5 => read.push((Quantity::Intensity, 4)),
            n => {
                return Err(format!(
                    "{n} numbers and no header: a file without a header has x,y,u,v or x,y,u,v,turbulence"
                ))
            }
        }
        Ok(Columns { width, read })
    }

    fn has(&self, q: Quantity) -> bool {
        self.read.iter().any(|(r, _)| *r == q)
    }
}

/// One point as read.
#[derive(Debug, Clone, Copy)]
struct Row {
    x: f64,
    y: f64,
    z: f64,
    node: Node,
    line: usize,
}

impl Row {
    fn parse(fields: &[&str], columns: &Columns, line: usize) -> Result<Row, String> {
        if fields.len() != columns.width {
            return Err(format!(
                "{} fields, the header has {}",
                fields.len(),
                columns.width
            ));
        }
        let mut row = Row {
            x: 0.0,
            y: 0.0,
            z: 0.0,
            node: Node {
                u: 0.0,
                v: 0.0,
                sd: 0.0,
            },
            line,
        };
        let mut turbulence = None;
        for &(q, i) in &columns.read {
            let f = fields[i];
            let value: f64 = f
                .parse()
                .map_err(|_| format!("{} '{f}' is not a number", q.name()))?;
            if !value.is_finite() {
                return Err(format!("{} is {f}, not a finite number", q.name()));
            }
            match q {
                Quantity::X => row.x = value,
                Quantity::Y => row.y = value,
                Quantity::Z => row.z = value,
                Quantity::U => row.node.u = value,
                Quantity::V => row.node.v = value,
                Quantity::Intensity | Quantity::KineticEnergy => {
                    if value < 0.0 {
                        return Err(format!("{} is {value}: it cannot be negative", q.name()));
                    }
                    turbulence = Some((q, value));
                }
            }
        }
        row.node.sd = match turbulence {
            Some((Quantity::Intensity, i)) => i * row.node.u.hypot(row.node.v),
            Some((_, k)) => (2.0 * k / 3.0).sqrt(),
            None => 0.0,
        };
        Ok(row)
    }
}

/// The distinct values of `values` (ascending), those closer than
/// [`SAME_LINE_M`] to their neighbour taken as one, the first standing for it.
fn grid_lines(mut values: Vec<f64>) -> Vec<f64> {
    values.sort_by(f64::total_cmp);
    let mut lines: Vec<f64> = Vec::new();
    let mut last = f64::NEG_INFINITY;
    for v in values {
        if v - last > SAME_LINE_M {
            lines.push(v);
        }
        last = v;
    }
    lines
}

/// The index of the grid line `v` is on.
fn line_of(lines: &[f64], v: f64) -> usize {
    lines.partition_point(|&l| l <= v + SAME_LINE_M) - 1
}

/// The cell of `lines` holding `v` and the fraction across it, `v`
/// clamped to the lines' span.
fn cell(lines: &[f64], v: f64) -> (usize, f64) {
    let last = lines.len() - 1;
    // Not beyond the first line (or not a number): the first.
    if v.is_nan() || v <= lines[0] {
        return (0, 0.0);
    }
    if v >= lines[last] {
        return (last - 1, 1.0);
    }
    let k = lines.partition_point(|&l| l <= v) - 1;
    (k, (v - lines[k]) / (lines[k + 1] - lines[k]))
}

impl WindGrid {
    /// Reads a grid file; `height_m` picks the layer of a file with several heights.
    pub fn read(path: &Path, height_m: Option<f64>) -> Result<Self, GridError> {
        let text = std::fs::read_to_string(path).map_err(|source| GridError::Read {
            path: path.to_path_buf(),
            source,
        })?;
        Self::parse(&text, path, height_m)
    }

    /// Parses grid text; `path` names it in errors.
    pub fn parse(text: &str, path: &Path, height_m: Option<f64>) -> Result<Self, GridError> {
        let (columns, rows) = read_rows(text, path)?;
        let rows = layer(rows, columns.as_ref(), height_m, path)?;
        Self::assemble(rows, path)
    }

    /// The rows as a grid: each node once, none missing.
    fn assemble(rows: Vec<Row>, path: &Path) -> Result<Self, GridError> {
        let whole = |reason: String| GridError::Grid {
            path: path.to_path_buf(),
            reason,
        };
        if rows.is_empty() {
            return Err(whole("no points".into()));
        }
        let xs = grid_lines(rows.iter().map(|r| r.x).collect());
        let ys = grid_lines(rows.iter().map(|r| r.y).collect());
        let (nx, ny) = (xs.len(), ys.len());
        let cells: Vec<(usize, usize)> = rows
            .iter()
            .map(|r| (line_of(&xs, r.x), line_of(&ys, r.y)))
            .collect();
        let mut per_x = vec![0usize; nx];
        let mut per_y = vec![0usize; ny];
        for &(i, j) in &cells {
            per_x[i] += 1;
            per_y[j] += 1;
        }
        // A line with fewer than half the points of a grid line is no grid
        // line: the point is off the grid (a missing node leaves its lines
        // nearly full).
        for (r, &(i, j)) in rows.iter().zip(&cells) {
            for (axis, value, count, expected) in
                [('x', r.x, per_x[i], ny), ('y', r.y, per_y[j], nx)]
            {
                if 2 * count < expected {
                    return Err(GridError::Irregular {
                        path: path.to_path_buf(),
                        line: r.line,
                        axis,
                        value,
                        count,
                        expected,
                    });
                }
            }
        }
        if nx < 2 || ny < 2 {
            return Err(whole(format!(
                "{nx} x line(s) and {ny} y line(s): a grid needs at least two of each"
            )));
        }
        let mut at: Vec<Option<usize>> = vec![None; nx * ny];
        for (k, (r, &(i, j))) in rows.iter().zip(&cells).enumerate() {
            let slot = &mut at[j * nx + i];
            if let Some(first) = *slot {
                return Err(GridError::Duplicate {
                    path: path.to_path_buf(),
                    line: r.line,
                    first_line: rows[first].line,
                    x: r.x,
                    y: r.y,
                });
            }
            *slot = Some(k);
        }
        if let Some(hole) = at.iter().position(Option::is_none) {
            let (i, j) = (hole % nx, hole / nx);
            let neighbour = [
                (i.wrapping_sub(1), j),
                (i + 1, j),
                (i, j.wrapping_sub(1)),
                (i, j + 1),
            ]
            .into_iter()
            .filter(|&(a, b)| a < nx && b < ny)
            .find_map(|(a, b)| at[b * nx + a]);
            // Every line holds at least one point, so some neighbour along
            // a line does; the first row is a fallback that never shows.
            let near = neighbour.unwrap_or(0);
            return Err(GridError::Missing {
                path: path.to_path_buf(),
                x: xs[i],
                y: ys[j],
                near_line: rows[near].line,
            });
        }
        let order: Vec<usize> = at.into_iter().map(|k| k.unwrap_or_default()).collect();
        Ok(WindGrid {
            path: path.to_path_buf(),
            nodes: order.iter().map(|&k| rows[k].node).collect(),
            lines: order.iter().map(|&k| rows[k].line).collect(),
            xs,
            ys,
        })
    }

    /// The text of a grid file of nodes `(x, y, u, v)` (laminar), each
    /// line of `comment` a `#` line before the header: how a measured wind
    /// map is written for the simulator (`plumelab tunnel fit`).
    pub fn csv_of(comment: &str, nodes: &[[f64; 4]]) -> String {
        let mut text: String = comment.lines().map(|l| format!("# {l}\n")).collect();
        text.push_str("x,y,u,v\n");
        for [x, y, u, v] in nodes {
            text.push_str(&format!("{x},{y},{u},{v}\n"));
        }
        text
    }

    /// The file it was read from.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The grid's x lines and y lines.
    pub fn lines(&self) -> (&[f64], &[f64]) {
        (&self.xs, &self.ys)
    }

    /// Refuses a grid with a point outside an arena `length_m` x `width_m`.
    pub fn check_inside(&self, length_m: f64, width_m: f64) -> Result<(), GridError> {
        let nx = self.xs.len();
        let outside = |v: f64, hi: f64| v < -WALL_TOLERANCE_M || v > hi + WALL_TOLERANCE_M;
        for (k, &line) in self.lines.iter().enumerate() {
            let (x, y) = (self.xs[k % nx], self.ys[k / nx]);
            if outside(x, length_m) || outside(y, width_m) {
                return Err(GridError::OutsideArena {
                    path: self.path.clone(),
                    line,
                    x,
                    y,
                    length_m,
                    width_m,
                });
            }
        }
        Ok(())
    }

    /// The field at (x, y): bilinear between the nodes around it; beyond
    /// the grid, at the nearest point of its edge.
    pub fn sample(&self, x: f64, y: f64) -> GridSample {
        let nx = self.xs.len();
        let (i, fx) = cell(&self.xs, x);
        let (j, fy) = cell(&self.ys, y);
        let n = |a: usize, b: usize| self.nodes[b * nx + a];
        let corners = [
            (n(i, j), (1.0 - fx) * (1.0 - fy)),
            (n(i + 1, j), fx * (1.0 - fy)),
            (n(i, j + 1), (1.0 - fx) * fy),
            (n(i + 1, j + 1), fx * fy),
        ];
        let mut s = GridSample {
            velocity: [0.0; 2],
            turbulence_sd: 0.0,
        };
        for (node, weight) in corners {
            s.velocity[0] += weight * node.u;
            s.velocity[1] += weight * node.v;
            s.turbulence_sd += weight * node.sd;
        }
        s
    }
}

/// The header's columns (`None` for a file with no line to read) and the
/// points, in file order.
fn read_rows(text: &str, path: &Path) -> Result<(Option<Columns>, Vec<Row>), GridError> {
    let mut columns: Option<Columns> = None;
    let mut rows = Vec::new();
    for (n, raw) in text.lines().enumerate() {
        let line = n + 1;
        let bad = |reason: String| GridError::Line {
            path: path.to_path_buf(),
            line,
            reason,
        };
        let trimmed = raw.trim_start_matches('\u{feff}').trim();
        if trimmed.is_empty() || trimmed.starts_with('#') {
            continue;
        }
        let fields: Vec<&str> = trimmed.split(',').map(str::trim).collect();
        let Some(cols) = &columns else {
            if fields.iter().all(|f| f.parse::<f64>().is_ok()) {
                let cols = Columns::headerless(fields.len()).map_err(bad)?;
                rows.push(Row::parse(&fields, &cols, line).map_err(bad)?);
                columns = Some(cols);
            } else {
                columns = Some(Columns::from_header(&fields).map_err(bad)?);
            }
            continue;
        };
        rows.push(Row::parse(&fields, cols, line).map_err(bad)?);
    }
    Ok((columns, rows))
}

/// The rows of one height: all of a file without heights or with one, the
/// layer nearest `height_m` of a file with several.
fn layer(
    rows: Vec<Row>,
    columns: Option<&Columns>,
    height_m: Option<f64>,
    path: &Path,
) -> Result<Vec<Row>, GridError> {
    if !columns.is_some_and(|c| c.has(Quantity::Z)) {
        return Ok(rows);
    }
    let heights = grid_lines(rows.iter().map(|r| r.z).collect());
    if heights.len() <= 1 {
        return Ok(rows);
    }
    let Some(h) = height_m else {
        let listed: Vec<String> = heights.iter().map(|z| z.to_string()).collect();
        return Err(GridError::Grid {
            path: path.to_path_buf(),
            reason: format!(
                "the points are at {} heights ({} m): choose one with height_m",
                heights.len(),
                listed.join(", ")
            ),
        });
    };
    let nearest = heights
        .iter()
        .copied()
        .min_by(|a, b| (a - h).abs().total_cmp(&(b - h).abs()))
        .unwrap_or(h);
    let chosen = line_of(&heights, nearest);
    Ok(rows
        .into_iter()
        .filter(|r| line_of(&heights, r.z) == chosen)
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<WindGrid, GridError> {
        WindGrid::parse(text, Path::new("wind.csv"), None)
    }

    /// A 3 x 2 grid over the thesis's arena, one line per point.
    const GRID: &str = "x,y,u,v,turbulence\n\
                        0,0,1,0,0\n\
                        8,0,1,0,0.1\n\
                        16,0,1,0,0\n\
                        0,4,2,0,0\n\
                        8,4,2,0,0.1\n\
                        16,4,2,0.5,0\n";

    #[test]
    fn bilinear_between_nodes_and_the_edge_beyond() {
        let g = parse(GRID).unwrap();
        // Half-way across in y between u = 1 and u = 2, a quarter along x
        // towards the v = 0.5 corner: only (16, 4) carries v.
        let s = g.sample(12.0, 2.0);
        assert!((s.velocity[0] - 1.5).abs() < 1e-12);
        assert!((s.velocity[1] - 0.5 * 0.5 * 0.5).abs() < 1e-12);
        // Intensity 0.1 of 1 m/s below, of 2 m/s above; half of it at x = 12.
        assert!((s.turbulence_sd - 0.5 * (0.5 * 0.1 + 0.5 * 0.2)).abs() < 1e-12);
        // Beyond the grid: its edge.
        assert_eq!(g.sample(-3.0, 9.0), g.sample(0.0, 4.0));
        assert_eq!(g.sample(0.0, 4.0).velocity, [2.0, 0.0]);
        assert_eq!(g.sample(f64::NAN, 4.0), g.sample(0.0, 4.0));
    }

    #[test]
    fn columns_in_any_order_with_comments_aliases_and_k() {
        // ParaView's names, a pressure column ignored, k converted.
        let text = "# exported\n\"Points:1\",\"Points:0\",p,\"U:0\",\"U:1\",k\n\
                    0,0,3,1,0,0.06\n0,1,3,1,0,0.06\n1,0,3,1,0,0.06\n\n1,1,3,1,0,0.06\n";
        let g = parse(text).unwrap();
        assert_eq!(g.lines(), (&[0.0, 1.0][..], &[0.0, 1.0][..]));
        let s = g.sample(0.5, 0.5);
        assert!((s.velocity[0] - 1.0).abs() < 1e-12 && s.velocity[1] == 0.0);
        assert!((s.turbulence_sd - 0.2).abs() < 1e-12); // sqrt(2 * 0.06 / 3)
                                                        // No header: x, y, u, v.
        let g = parse("0,0,1,0\n1,0,2,0\n0,1,1,0\n1,1,2,0\n").unwrap();
        assert!((g.sample(0.25, 0.5).velocity[0] - 1.25).abs() < 1e-12);
    }

    #[test]
    fn errors_name_the_line() {
        let line = |text: &str| match parse(text).unwrap_err() {
            GridError::Line { line, reason, .. } => (line, reason),
            other => panic!("{other}"),
        };
        assert_eq!(
            line("x,y,u,v\n0,0,1,0\n# c\n1,0,1,0\n0,1,1,x\n"),
            (5, "v 'x' is not a number".into())
        );
        assert_eq!(
            line("x,y,u,v\n0,0,1\n"),
            (2, "3 fields, the header has 4".into())
        );
        assert_eq!(line("\n# c\nx,y,u\n").0, 3);
        assert!(line("x,y,u,v\n0,0,1,inf\n")
            .1
            .contains("not a finite number"));
        assert!(line("x,y,u,v,ti\n0,0,1,0,-0.1\n")
            .1
            .contains("cannot be negative"));
        assert!(line("x,y,u,v,turbulence,k\n").1.contains("both"));
        // A missing node names its neighbour's line.
        let text = "x,y,u,v\n0,0,1,0\n1,0,1,0\n2,0,1,0\n0,1,1,0\n2,1,1,0\n";
        match parse(text).unwrap_err() {
            GridError::Missing {
                x, y, near_line, ..
            } => {
                assert_eq!((x, y, near_line), (1.0, 1.0, 5));
            }
            other => panic!("{other}"),
        }
        // A point twice.
        let text = "x,y,u,v\n0,0,1,0\n1,0,1,0\n0,1,1,0\n1,1,1,0\n1,0,2,0\n";
        match parse(text).unwrap_err() {
            GridError::Duplicate {
                line, first_line, ..
            } => assert_eq!((line, first_line), (6, 3)),
            other => panic!("{other}"),
        }
        // A point off the grid's lines (x = 0.5 on a 3 x 3 grid).
        let mut text = String::from("x,y,u,v\n");
        for y in 0..3 {
            for x in 0..3 {
                text.push_str(&format!("{x},{y},1,0\n"));
            }
        }
        text.push_str("0.5,1,1,0\n");
        match parse(&text).unwrap_err() {
            GridError::Irregular {
                line, axis, value, ..
            } => assert_eq!((line, axis, value), (11, 'x', 0.5)),
            other => panic!("{other}"),
        }
        // Scattered points, as an unstructured mesh exports them.
        let text = "x,y,u,v\n0,0,1,0\n1,0.3,1,0\n2.2,1,1,0\n0.7,2,1,0\n";
        assert!(matches!(
            parse(text).unwrap_err(),
            GridError::Irregular { line: 2, .. }
        ));
        // Outside the arena.
        let g = parse(GRID).unwrap();
        g.check_inside(16.0, 4.0).unwrap();
        match g.check_inside(12.0, 4.0).unwrap_err() {
            e @ GridError::OutsideArena { line: 4, .. } => assert_eq!(
                e.to_string(),
                "wind.csv:4: the point (16, 0) is outside the arena (x 0..12 m, y 0..4 m)"
            ),
            other => panic!("{other}"),
        }
    }

    #[test]
    fn heights_are_cut_at_the_chosen_one() {
        let mut text = String::from("x,y,z,u,v\n");
        for z in [0.0, 0.1] {
            for (x, y) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
                text.push_str(&format!("{x},{y},{z},{},0\n", 1.0 + 10.0 * z));
            }
        }
        let err = parse(&text).unwrap_err().to_string();
        assert!(err.contains("2 heights (0, 0.1 m)"), "{err}");
        let low = WindGrid::parse(&text, Path::new("w.csv"), Some(0.03)).unwrap();
        let high = WindGrid::parse(&text, Path::new("w.csv"), Some(0.5)).unwrap();
        assert_eq!(low.sample(0.5, 0.5).velocity, [1.0, 0.0]);
        assert_eq!(high.sample(0.5, 0.5).velocity, [2.0, 0.0]);
    }
}
