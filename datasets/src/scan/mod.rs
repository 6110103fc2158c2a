//! Tunnel scans: what the traversing system measured at the points of a
//! grid over the arena (thesis 2.1.6-2.1.7: wind speed with a hot-wire
//! anemometer on a 20 cm grid, 25 readings a point, Figure 2.10; odor with
//! the robots' sensor on a 30 x 5 cm grid, about 20 s a point, Figures
//! 2.11 and 3.20).
//!
//! # The file (`plumelab.scan/1`)
//! CSV, one point a line, `,` between fields, arena frame, metres:
//!
//! ```text
//! # format: plumelab.scan/1
//! # date: 2009-06-12
//! # sensor: MiCS-5521 on the odor board
//! # averaging_s: 20
//! # source: 1, 2, 0.05
//! # arena: 16, 4
//! x,y,z,quantity,value,sd,n
//! 2,1.9,0.05,odor,312.5,14.2,200
//! 2,1.95,0.05,odor,330.1,15.0,200
//! ```
//!
//! - The header is `x,y,z,quantity,value` or `x,y,z,quantity,value,sd,n`.
//!   `quantity` is `wind_speed_m_s` (m/s), `wind_direction_rad` (radians
//!   counter-clockwise from +x, the direction the air moves towards) or
//!   `odor` (the sensor's reading, counts). `value` is the point's mean,
//!   `sd` the standard deviation of the samples averaged into it (not of
//!   the mean: that is `sd / sqrt(n)`), `n` how many; `sd` and `n` may be
//!   left empty.
//! - Lines starting with `#` carry the metadata as
//!   `# key: value` ([`ScanMetadata`]): `date`, `sensor`, `averaging_s`
//!   (seconds a point), `samples_per_point`, `source` (`x, y, z` of the odor
//!   outlet), `flow` (the pump's, as text: `1.2 l/min`), `wind_speed_m_s`
//!   (the fan's nominal), `arena` (`length, width`), `obstacles` (a JSON
//!   list of [`crate::Obstacle`], as in a run file); and, kept as text in
//!   [`ScanMetadata::other`], the further keys of [`FURTHER_METADATA_KEYS`]:
//!   `settle_s` (seconds the probe waits at a point before its readings
//!   count), `sensor_rise_t90_s` and `sensor_recovery_t90_s` (the odor
//!   board's response), `source_radius_m`, and a synthetic scan's `dt_s`,
//!   `configuration`, `seed`, `simulated_plume`,
//!   `simulated_wind_drift_per_m`, `wind_readings_per_point`. Each key
//!   once. Every other `#` line (`# Note: probe cleaned` included) and
//!   blank lines are comments.
//! - The points of one quantity at one height are a regular grid: every x
//!   line of it crosses every y line (the lines need not be equally
//!   spaced), each point once. A grid point inside an obstacle may be left
//!   out (the probe cannot go there). Points lie inside the arena (the
//!   lab's 18 m x 4 m without an `arena` key) and between the floor and
//!   the ceiling ([`TUNNEL_HEIGHT_M`]).
//!
//! Errors name the file and the line ([`ScanError`]).
//!
//! The traversing system's own logs come in through [`Scan::import_log`]
//! (a point a line with its raw samples) and [`Scan::import_grid`] (a
//! matrix of values with x and y headers).
//!
//! ```
//! use std::path::Path;
//! use datasets::{Scan, ScanQuantity};
//!
//! let text = "# arena: 16, 4\nx,y,z,quantity,value\n\
//!             2,1.9,0.05,odor,310\n2,2.1,0.05,odor,330\n\
//!             3,1.9,0.05,odor,305\n3,2.1,0.05,odor,320\n";
//! let scan = Scan::parse(text, Path::new("odor.csv"))?;
//! assert_eq!(scan.metadata.arena, Some((16.0, 4.0)));
//! assert_eq!(scan.points_of(ScanQuantity::Odor).count(), 4);
//! assert_eq!(Scan::parse(&scan.to_csv(), Path::new("again.csv"))?, scan);
//!
//! let hole = "x,y,z,quantity,value\n2,1.9,0.05,odor,310\n2,2.1,0.05,odor,330\n3,1.9,0.05,odor,305\n";
//! let err = Scan::parse(hole, Path::new("odor.csv")).unwrap_err();
//! assert_eq!(
//!     err.to_string(),
//!     "odor.csv:4: the odor grid at z = 0.05 m has no point at x = 3 m, y = 2.1 m"
//! );
//! # Ok::<(), datasets::ScanError>(())
//! ```

mod check;
mod csv;
mod import;
mod metadata;

pub use metadata::FURTHER_METADATA_KEYS;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

/// The format tag written as the first metadata line.
pub const SCAN_FORMAT: &str = "plumelab.scan/1";

/// The tunnel's height, metres (2.1.6): no probe point is above it.
pub const TUNNEL_HEIGHT_M: f64 = 1.9;

/// What a scan point measured.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum ScanQuantity {
    /// The wind's speed, m/s (a hot-wire anemometer), CSV `wind_speed_m_s`.
    #[serde(rename = "wind_speed_m_s")]
    WindSpeed,
    /// The direction the air moves towards, radians counter-clockwise from
    /// +x, CSV `wind_direction_rad`.
    #[serde(rename = "wind_direction_rad")]
    WindDirection,
    /// The odor sensor's reading, counts, CSV `odor`.
    #[serde(rename = "odor")]
    Odor,
}

impl ScanQuantity {
    /// Every quantity, in file order.
    pub const ALL: [ScanQuantity; 3] = [
        ScanQuantity::WindSpeed,
        ScanQuantity::WindDirection,
        ScanQuantity::Odor,
    ];

    /// Its name in the file.
    pub fn as_str(self) -> &'static str {
        match self {
            ScanQuantity::WindSpeed => "wind_speed_m_s",
            ScanQuantity::WindDirection => "wind_direction_rad",
            ScanQuantity::Odor => "odor",
        }
    }
}

impl std::fmt::Display for ScanQuantity {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

impl std::str::FromStr for ScanQuantity {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        ScanQuantity::ALL
            .into_iter()
            .find(|q| q.as_str() == s)
            .ok_or_else(|| {
                format!("'{s}' is no scan quantity (wind_speed_m_s, wind_direction_rad or odor)")
            })
    }
}

/// One point of a scan: where the probe stood and what it measured there.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ScanPoint {
    /// Along the tunnel, metres, arena frame.
    pub x_m: f64,
    /// Across the tunnel, metres.
    pub y_m: f64,
    /// Above the floor, metres.
    pub z_m: f64,
    /// What was measured.
    pub quantity: ScanQuantity,
    /// The mean of the samples (m/s, radians or counts).
    pub value: f64,
    /// The samples' standard deviation (of the samples, not of their mean).
    pub sd: Option<f64>,
    /// How many samples were averaged.
    pub n: Option<u32>,
}

/// Where the odor outlet was during a scan, metres, arena frame.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ScanSource {
    /// Along the tunnel.
    pub x_m: f64,
    /// Across it.
    pub y_m: f64,
    /// Above the floor.
    pub z_m: f64,
}

/// What a scan's `#` lines say about it; every field optional.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct ScanMetadata {
    /// When it was measured, as written (`date`).
    pub date: Option<String>,
    /// The probe (`sensor`): `Extech 407119 hot-wire`, `MiCS-5521`.
    pub sensor: Option<String>,
    /// Seconds of samples averaged into a point (`averaging_s`).
    pub averaging_s: Option<f64>,
    /// Samples averaged into a point (`samples_per_point`).
    pub samples_per_point: Option<u32>,
    /// The odor outlet (`source: x, y, z`).
    pub source: Option<ScanSource>,
    /// The source pump's flow, as written (`flow`): `1.2 l/min`.
    pub flow: Option<String>,
    /// The fan's nominal wind speed, m/s (`wind_speed_m_s`).
    pub wind_speed_m_s: Option<f64>,
    /// The arena's length and width, metres (`arena: length, width`).
    pub arena: Option<(f64, f64)>,
    /// Obstacles on the floor during the scan (`obstacles`, JSON).
    pub obstacles: Vec<crate::Obstacle>,
    /// The further documented keys given ([`FURTHER_METADATA_KEYS`]), as text.
    pub other: BTreeMap<String, String>,
}

/// A scan: its metadata and its points, in file order.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Scan {
    /// What the `#` lines say.
    pub metadata: ScanMetadata,
    /// The points.
    pub points: Vec<ScanPoint>,
}

impl Scan {
    /// Reads and checks a scan file.
    pub fn read(path: &Path) -> Result<Scan, ScanError> {
        let text = std::fs::read_to_string(path).map_err(|source| ScanError::Read {
            path: path.to_path_buf(),
            source,
        })?;
        Scan::parse(&text, path)
    }

    /// Parses and checks the text of a scan file; `origin` names it in errors.
    pub fn parse(text: &str, origin: &Path) -> Result<Scan, ScanError> {
        csv::parse(text, origin)
    }

    /// Writes the scan as [`Scan::to_csv`] gives it, after checking that it
    /// reads back ([`Scan::check`] and one-line metadata).
    pub fn write(&self, path: &Path) -> Result<(), ScanError> {
        self.metadata.check_writable(path)?;
        self.check(path)?;
        std::fs::write(path, self.to_csv()).map_err(|source| ScanError::Write {
            path: path.to_path_buf(),
            source,
        })
    }

    /// The scan as the file's text: the metadata lines, the header (without
    /// `sd,n` when no point has either), a line per point. Numbers are
    /// written exactly (they read back to the same bits).
    pub fn to_csv(&self) -> String {
        csv::to_csv(self)
    }

    /// The points of one quantity, in file order.
    pub fn points_of(&self, q: ScanQuantity) -> impl Iterator<Item = &ScanPoint> {
        self.points.iter().filter(move |p| p.quantity == q)
    }

    /// The heights a quantity was scanned at, ascending (points within a
    /// micrometre are one height).
    pub fn heights(&self, q: ScanQuantity) -> Vec<f64> {
        check::grid_lines(self.points_of(q).map(|p| p.z_m))
    }

    /// The points of one quantity at the height nearest `z_m`.
    pub fn layer(&self, q: ScanQuantity, z_m: f64) -> Vec<&ScanPoint> {
        let key = check::micrometres(z_m);
        self.points_of(q)
            .filter(|p| check::micrometres(p.z_m) == key)
            .collect()
    }

    /// The checks a file gets when read, on a scan built in memory: values
    /// finite, points inside the arena, none twice, no hole in a grid.
    /// Errors give the line the point has in [`Scan::to_csv`]'s text.
    pub fn check(&self, origin: &Path) -> Result<(), ScanError> {
        let first = csv::first_point_line(self);
        let lines: Vec<usize> = (first..first + self.points.len()).collect();
        check::check_points(&self.points, &lines, &self.metadata, origin)
    }

    /// Imports a traversing-system log: one point a line, `x y z s1 s2 ...`
    /// (metres, then the raw samples taken there; spaces, tabs or commas
    /// between), `#` metadata lines as in a scan file. Each point becomes
    /// the samples' mean, standard deviation (none for a single sample) and
    /// count. Where the metadata give `samples_per_point`, every line must
    /// have that many samples (a shorter line is a cut log); otherwise it
    /// is set when every line has the same number. `metadata` (`key`,
    /// `value` pairs as the `#` lines take them) is applied over the file's.
    pub fn import_log(
        text: &str,
        origin: &Path,
        quantity: ScanQuantity,
        metadata: &[(String, String)],
    ) -> Result<Scan, ScanError> {
        import::log(text, origin, quantity, metadata)
    }

    /// Imports a plain grid of values at height `z_m`: a header line of x
    /// values (its first cell a label, such as `y\x`), then a line per y:
    /// the y value and a value per x (`,` between, or spaces and tabs). An
    /// empty cell or `-` is a point not measured, refused unless it lies
    /// inside an obstacle. `#` lines are metadata as in a scan file,
    /// `metadata` applied over them.
    pub fn import_grid(
        text: &str,
        origin: &Path,
        quantity: ScanQuantity,
        z_m: f64,
        metadata: &[(String, String)],
    ) -> Result<Scan, ScanError> {
        import::grid(text, origin, quantity, z_m, metadata)
    }
}

impl ScanMetadata {
    /// Sets one key as a `# key: value` line would (`arena` as `16, 4`,
    /// `obstacles` as JSON, the further keys as text); `Err(reason)` for a
    /// key that is not documented or a value the key cannot take.
    pub fn set(&mut self, key: &str, value: &str) -> Result<(), String> {
        metadata::set(self, key, value)
    }

    /// The arena's length and width the points must lie in: the `arena`
    /// key, or the lab's tunnel floor ([`crate::Arena::LAB`]).
    pub fn arena_or_lab(&self) -> (f64, f64) {
        self.arena
            .unwrap_or((crate::Arena::LAB.length_m, crate::Arena::LAB.width_m))
    }
}

/// A scan that cannot be read, imported or written.
#[derive(Debug, thiserror::Error)]
pub enum ScanError {
    /// The file cannot be read.
    #[error("cannot read {path}: {source}")]
    Read {
        /// The file.
        path: PathBuf,
        /// What the operating system said.
        source: std::io::Error,
    },
    /// The file cannot be written.
    #[error("cannot write {path}: {source}")]
    Write {
        /// The file.
        path: PathBuf,
        /// What the operating system said.
        source: std::io::Error,
    },
    /// A line that is not what its place in the file needs (the header, a
    /// point's fields, a log line's samples).
    #[error("{path}:{line}: {reason}")]
    Line {
        /// The file.
        path: PathBuf,
        /// 1-based line.
        line: usize,
        /// What is wrong.
        reason: String,
    },
    /// A field that should be a number is not one (or is not finite).
    #[error("{path}:{line}: {column} '{text}' is not a number")]
    NotANumber {
        /// The file.
        path: PathBuf,
        /// 1-based line.
        line: usize,
        /// The column: `x`, `value`, `sample 3`, ...
        column: String,
        /// What the field says.
        text: String,
    },
    /// A `# key: value` line whose value the key cannot take, or a key
    /// given twice.
    #[error("{path}:{line}: metadata '{key}': {reason}")]
    Metadata {
        /// The file.
        path: PathBuf,
        /// 1-based line (0 for a value given outside the file).
        line: usize,
        /// The key.
        key: String,
        /// What is wrong.
        reason: String,
    },
    /// A point outside the arena or below the floor or above the ceiling.
    #[error("{path}:{line}: the point x = {x_m} m, y = {y_m} m, z = {z_m} m is outside the {length_m} m x {width_m} m arena (0 <= z <= {height_m} m)")]
    OutsideArena {
        /// The file.
        path: PathBuf,
        /// 1-based line.
        line: usize,
        /// Along the tunnel.
        x_m: f64,
        /// Across.
        y_m: f64,
        /// Up.
        z_m: f64,
        /// The arena's length.
        length_m: f64,
        /// Its width.
        width_m: f64,
        /// The tunnel's height.
        height_m: f64,
    },
    /// The same quantity at the same point twice.
    #[error("{path}:{line}: {quantity} at x = {x_m} m, y = {y_m} m, z = {z_m} m again (first on line {first_line})")]
    Duplicate {
        /// The file.
        path: PathBuf,
        /// 1-based line of the second.
        line: usize,
        /// 1-based line of the first.
        first_line: usize,
        /// The quantity.
        quantity: ScanQuantity,
        /// Along the tunnel.
        x_m: f64,
        /// Across.
        y_m: f64,
        /// Up.
        z_m: f64,
    },
    /// A hole in a grid: a point its x line and y line both have others on,
    /// missing (and not inside an obstacle).
    #[error("{path}:{line}: the {quantity} grid at z = {z_m} m has no point at x = {x_m} m, y = {y_m} m")]
    MissingPoint {
        /// The file.
        path: PathBuf,
        /// 1-based line where the row of the missing point starts (a
        /// scan's x row, an imported grid's y line).
        line: usize,
        /// The quantity.
        quantity: ScanQuantity,
        /// The missing point, along the tunnel.
        x_m: f64,
        /// Across.
        y_m: f64,
        /// Up.
        z_m: f64,
    },
    /// Nothing to read: no header, or no point.
    #[error("{path}: {reason}")]
    Empty {
        /// The file.
        path: PathBuf,
        /// What is missing.
        reason: String,
    },
}

impl ScanError {
    /// The 1-based line the error names, if it names one.
    pub fn line(&self) -> Option<usize> {
        match self {
            ScanError::Line { line, .. }
            | ScanError::NotANumber { line, .. }
            | ScanError::Metadata { line, .. }
            | ScanError::OutsideArena { line, .. }
            | ScanError::Duplicate { line, .. }
            | ScanError::MissingPoint { line, .. } => Some(*line),
            ScanError::Read { .. } | ScanError::Write { .. } | ScanError::Empty { .. } => None,
        }
    }
}
