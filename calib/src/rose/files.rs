//! The rose pattern's files, read and written here only: the manifest
//! `plumelab.rose/1`, the odometry (`t,circle,x,y,heading`), one image
//! track per camera (`t,x_image,y_image`, extra columns ignored, so the
//! tracker's `--image-only` files are read directly), the references (TOML
//! `[[reference]]`), for checking the true positions (`t,x,y`); and what a
//! calibration from the pattern writes: the reconstruction
//! (`t,circle,x,y`) and each camera's point pairs, calibration and
//! SwisTrack XML.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use serde::Deserialize;

use super::error::RoseError;

/// Format tag of the manifest.
pub const ROSE_FORMAT: &str = "plumelab.rose/1";

/// The Khepera III's wheel base (distance between the wheels' contact
/// points), metres: the default when the manifest states none.
pub const KHEPERA_III_WHEEL_BASE_M: f64 = 0.0884;

/// Odometry positions beyond this are refused (metres): no lab is that big,
/// and such numbers would overflow the solve's sums.
pub const MAX_COORDINATE_M: f64 = 1e5;
/// Headings beyond this are refused (radians; unwrapped headings grow by
/// 2 pi per turn, so this allows about 160 000 turns).
const MAX_HEADING_RAD: f64 = 1e6;

/// The manifest `rose.toml`, as written.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RoseManifest {
    /// Must be [`ROSE_FORMAT`].
    pub format: String,
    /// The odometry CSV, relative to the manifest.
    pub odometry: PathBuf,
    /// The references TOML, relative to the manifest.
    pub references: PathBuf,
    /// LED height above the floor: the plane the cameras are calibrated for.
    pub marker_height_m: f64,
    /// The robot's wheel base, metres (default: Khepera III, 8.84 cm); it
    /// turns recorded steps into wheel travels for the odometry calibration.
    #[serde(default)]
    pub wheel_base_m: Option<f64>,
    /// The cameras.
    pub camera: Vec<RoseCamera>,
}

/// One camera of the manifest.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RoseCamera {
    /// Its name: the output files are `DIR/NAME.points`, `.toml`, `.xml`.
    pub name: String,
    /// Its image track CSV, relative to the manifest.
    pub track: PathBuf,
    /// Image width and height, pixels.
    pub image_size: [u32; 2],
    /// Sensor element size, mm (square pixels).
    pub pixel_size_mm: f64,
    /// The lens's focal length, mm (the fit stays within 20 % of it).
    #[serde(default)]
    pub focal_mm: Option<f64>,
    /// The lens's height above the floor, metres (fixed there).
    #[serde(default)]
    pub camera_height_m: Option<f64>,
    /// Or a range for it, searched within.
    #[serde(default)]
    pub camera_height_range_m: Option<[f64; 2]>,
    /// Which particle of a multi-particle track is the robot (tracks with a
    /// `particle` column holding more than one id need it).
    #[serde(default)]
    pub particle: Option<i64>,
}

/// One odometry sample: the robot's pose in its own odometry frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OdometrySample {
    /// Seconds.
    pub t: f64,
    /// The circle being driven, or -1 between circles.
    pub circle: i64,
    /// Metres.
    pub x: f64,
    /// Metres.
    pub y: f64,
    /// Radians, counter-clockwise from the odometry frame's x axis.
    pub heading: f64,
}

/// One image position of the robot's marker.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackSample {
    /// Seconds, on the odometry's clock.
    pub t: f64,
    /// Pixels, to the right.
    pub x_image: f64,
    /// Pixels, down.
    pub y_image: f64,
    /// The file line, for messages.
    pub line: usize,
}

/// A known world position of the robot during one circle.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Reference {
    /// The circle.
    pub circle: i64,
    /// World x, metres.
    pub x: f64,
    /// World y, metres.
    pub y: f64,
    /// Odometry time of the position; by default the circle's first sample.
    #[serde(default)]
    pub t: Option<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ReferencesFile {
    #[serde(default)]
    reference: Vec<Reference>,
}

/// A camera of the rose recording with its track read.
#[derive(Debug, Clone)]
pub struct CameraInput {
    /// As in the manifest.
    pub camera: RoseCamera,
    /// The track file, resolved.
    pub path: PathBuf,
    /// Its samples, in time order.
    pub samples: Vec<TrackSample>,
}

/// Everything a reconstruction reads, loaded and checked line by line.
#[derive(Debug, Clone)]
pub struct RoseRecording {
    /// The manifest file.
    pub manifest_path: PathBuf,
    /// The manifest.
    pub manifest: RoseManifest,
    /// The odometry file, resolved.
    pub odometry_path: PathBuf,
    /// Its samples, in time order.
    pub odometry: Vec<OdometrySample>,
    /// The references file, resolved.
    pub references_path: PathBuf,
    /// The references.
    pub references: Vec<Reference>,
    /// The cameras with their tracks.
    pub cameras: Vec<CameraInput>,
}

impl RoseRecording {
    /// Reads a manifest and every file it names.
    pub fn read(manifest_path: &Path) -> Result<Self, RoseError> {
        let text =
            std::fs::read_to_string(manifest_path).map_err(RoseError::read(manifest_path))?;
        let manifest = parse_manifest(&text, manifest_path)?;
        let base = manifest_path.parent().unwrap_or(Path::new(""));
        let odometry_path = base.join(&manifest.odometry);
        let odometry = read_odometry(&odometry_path)?;
        let references_path = base.join(&manifest.references);
        let text =
            std::fs::read_to_string(&references_path).map_err(RoseError::read(&references_path))?;
        let references = parse_references(&text, &references_path)?;
        let mut cameras = Vec::new();
        for camera in &manifest.camera {
            let path = base.join(&camera.track);
            let text = std::fs::read_to_string(&path).map_err(RoseError::read(&path))?;
            let samples = parse_track(&text, &path, camera)?;
            cameras.push(CameraInput {
                camera: camera.clone(),
                path,
                samples,
            });
        }
        Ok(RoseRecording {
            manifest_path: manifest_path.to_path_buf(),
            manifest,
            odometry_path,
            odometry,
            references_path,
            references,
            cameras,
        })
    }

    /// The wheel base in use.
    pub fn wheel_base_m(&self) -> f64 {
        self.manifest
            .wheel_base_m
            .unwrap_or(KHEPERA_III_WHEEL_BASE_M)
    }
}

/// Parses and checks a manifest; `path` names it in errors.
pub fn parse_manifest(text: &str, path: &Path) -> Result<RoseManifest, RoseError> {
    let invalid = |reason: String| RoseError::Invalid {
        path: path.to_path_buf(),
        reason,
    };
    let m: RoseManifest = toml::from_str(text).map_err(|e| invalid(e.to_string()))?;
    if m.format != ROSE_FORMAT {
        return Err(invalid(format!(
            "format '{}' is not {ROSE_FORMAT} (a newer plumelab, or not a rose-pattern manifest)",
            m.format
        )));
    }
    if !(m.marker_height_m.is_finite() && m.marker_height_m >= 0.0) {
        return Err(invalid(format!(
            "marker_height_m = {} must be zero or positive",
            m.marker_height_m
        )));
    }
    if let Some(b) = m.wheel_base_m {
        if !(b.is_finite() && b > 0.0) {
            return Err(invalid(format!("wheel_base_m = {b} must be positive")));
        }
    }
    if m.camera.is_empty() {
        return Err(invalid(
            "no [[camera]]: name at least one camera and its track".into(),
        ));
    }
    let mut names = std::collections::BTreeSet::new();
    for c in &m.camera {
        let bad = |what: String| invalid(format!("camera {}: {what}", c.name));
        if c.name.is_empty() || c.name.contains(['/', '\\']) || c.name.starts_with('.') {
            return Err(invalid(format!(
                "camera name '{}' must be non-empty, without '/' or a leading '.': it names the output files",
                c.name
            )));
        }
        if !names.insert(c.name.clone()) {
            return Err(invalid(format!("camera {} is named twice", c.name)));
        }
        if c.image_size[0] == 0 || c.image_size[1] == 0 {
            return Err(bad("image_size must be positive".into()));
        }
        if !(c.pixel_size_mm.is_finite() && c.pixel_size_mm > 0.0) {
            return Err(bad(format!(
                "pixel_size_mm = {} must be positive",
                c.pixel_size_mm
            )));
        }
        if let Some(f) = c.focal_mm {
            if !(f.is_finite() && f > 0.0) {
                return Err(bad(format!("focal_mm = {f} must be positive")));
            }
        }
        match (c.camera_height_m, c.camera_height_range_m) {
            (Some(_), Some(_)) => {
                return Err(bad(
                    "give camera_height_m or camera_height_range_m, not both".into(),
                ))
            }
            (Some(h), None) if !(h.is_finite() && h > m.marker_height_m) => {
                return Err(bad(format!(
                    "camera_height_m = {h} must lie above the markers ({} m)",
                    m.marker_height_m
                )))
            }
            (None, Some([lo, hi]))
                if !(lo.is_finite() && hi.is_finite() && lo < hi && lo > m.marker_height_m) =>
            {
                return Err(bad(format!(
                    "camera_height_range_m = [{lo}, {hi}] must be increasing and above the markers"
                )))
            }
            (None, None) if c.focal_mm.is_none() => {
                return Err(bad(
                    "state camera_height_m (or camera_height_range_m) or focal_mm: looking almost straight down, height and focal length cannot be told apart".into(),
                ))
            }
            _ => {}
        }
    }
    Ok(m)
}

/// A CSV data row: its line, the required columns' values, the optional ones'.
type CsvRow = (usize, Vec<f64>, Vec<Option<f64>>);

/// Reads the named numeric columns of a CSV file with a header; `optional`
/// columns may be missing (then `None`). Returns the rows and their lines.
fn read_csv_columns(
    text: &str,
    path: &Path,
    required: &[&str],
    optional: &[&str],
    expected: &str,
) -> Result<Vec<CsvRow>, RoseError> {
    let mut rows = Vec::new();
    let mut columns: Option<(Vec<usize>, Vec<Option<usize>>, usize)> = None;
    for (n, raw) in text.lines().enumerate() {
        let line_no = n + 1;
        let line = raw.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let Some((req, opt, width)) = &columns else {
            let names: Vec<String> = line
                .split(',')
                .map(|f| f.trim().to_ascii_lowercase())
                .collect();
            let req = required
                .iter()
                .map(|want| {
                    names
                        .iter()
                        .position(|n| n == want)
                        .ok_or_else(|| RoseError::Line {
                            path: path.to_path_buf(),
                            line: line_no,
                            reason: format!(
                                "the header '{line}' has no column '{want}' (expected {expected})"
                            ),
                        })
                })
                .collect::<Result<Vec<_>, _>>()?;
            let opt = optional
                .iter()
                .map(|o| names.iter().position(|n| n == o))
                .collect();
            columns = Some((req, opt, names.len()));
            continue;
        };
        let bad = |reason: String| RoseError::Line {
            path: path.to_path_buf(),
            line: line_no,
            reason,
        };
        let fields: Vec<&str> = line.split(',').map(str::trim).collect();
        if fields.len() != *width {
            return Err(bad(format!(
                "{} fields, the header has {width}",
                fields.len()
            )));
        }
        let number = |i: usize, name: &str| -> Result<f64, RoseError> {
            let f = fields[i];
            match f.parse::<f64>() {
                Ok(v) if v.is_finite() => Ok(v),
                Ok(_) => Err(bad(format!("{name} is {f}, not a finite number"))),
                Err(_) => Err(bad(format!("{name} '{f}' is not a number"))),
            }
        };
        let values = req
            .iter()
            .zip(required)
            .map(|(&i, name)| number(i, name))
            .collect::<Result<Vec<_>, _>>()?;
        let extra = opt
            .iter()
            .zip(optional)
            .map(|(i, name)| i.map(|i| number(i, name)).transpose())
            .collect::<Result<Vec<_>, _>>()?;
        rows.push((line_no, values, extra));
    }
    if columns.is_none() {
        return Err(RoseError::Invalid {
            path: path.to_path_buf(),
            reason: format!("empty: expected a header {expected} and data lines"),
        });
    }
    Ok(rows)
}

fn check_time_order(
    path: &Path,
    line: usize,
    t: f64,
    previous: Option<f64>,
) -> Result<(), RoseError> {
    match previous {
        Some(p) if t <= p => Err(RoseError::Line {
            path: path.to_path_buf(),
            line,
            reason: format!("t = {t} does not come after the previous sample's {p}"),
        }),
        _ => Ok(()),
    }
}

/// Reads an odometry file.
pub fn read_odometry(path: &Path) -> Result<Vec<OdometrySample>, RoseError> {
    let text = std::fs::read_to_string(path).map_err(RoseError::read(path))?;
    parse_odometry(&text, path)
}

/// Parses odometry text (`t,circle,x,y,heading`); `path` names it in errors.
/// A circle's samples must be contiguous: a circle index that comes back
/// after another circle is refused (two circles under one index would be
/// placed as one).
pub fn parse_odometry(text: &str, path: &Path) -> Result<Vec<OdometrySample>, RoseError> {
    let expected = "'t,circle,x,y,heading'";
    let rows = read_csv_columns(
        text,
        path,
        &["t", "circle", "x", "y", "heading"],
        &[],
        expected,
    )?;
    let mut out: Vec<OdometrySample> = Vec::with_capacity(rows.len());
    let mut finished = std::collections::BTreeSet::new();
    for (line, v, _) in rows {
        let bad = |reason: String| RoseError::Line {
            path: path.to_path_buf(),
            line,
            reason,
        };
        check_time_order(path, line, v[0], out.last().map(|s| s.t))?;
        if v[1].fract() != 0.0 || v[1] < -1.0 || v[1] > 1e9 {
            return Err(bad(format!(
                "circle '{}' is not an index (0, 1, ... or -1 between circles)",
                v[1]
            )));
        }
        if v[2].abs() > MAX_COORDINATE_M || v[3].abs() > MAX_COORDINATE_M {
            return Err(bad(format!(
                "position ({}, {}) is beyond {MAX_COORDINATE_M} m: not odometry in metres",
                v[2], v[3]
            )));
        }
        if v[4].abs() > MAX_HEADING_RAD {
            return Err(bad(format!("heading {} is not an angle in radians", v[4])));
        }
        let circle = v[1] as i64;
        if let Some(prev) = out.last() {
            if prev.circle != circle && prev.circle >= 0 {
                finished.insert(prev.circle);
            }
        }
        if circle >= 0 && finished.contains(&circle) {
            return Err(bad(format!(
                "circle {circle} comes back after other samples: each circle's samples must be contiguous"
            )));
        }
        out.push(OdometrySample {
            t: v[0],
            circle,
            x: v[2],
            y: v[3],
            heading: v[4],
        });
    }
    if out.is_empty() {
        return Err(RoseError::Invalid {
            path: path.to_path_buf(),
            reason: format!("no samples (expected a header {expected} and data lines)"),
        });
    }
    Ok(out)
}

/// Parses a camera track (`t,x_image,y_image`, extra columns ignored);
/// samples outside the camera's image are refused, and a `particle`
/// column with several ids needs the camera's `particle` choice.
pub fn parse_track(
    text: &str,
    path: &Path,
    camera: &RoseCamera,
) -> Result<Vec<TrackSample>, RoseError> {
    let expected = "'t,x_image,y_image' (more columns are ignored)";
    let rows = read_csv_columns(
        text,
        path,
        &["t", "x_image", "y_image"],
        &["particle"],
        expected,
    )?;
    let ids: std::collections::BTreeSet<i64> = rows
        .iter()
        .filter_map(|(_, _, o)| o[0].map(|p| p as i64))
        .collect();
    let wanted = match (camera.particle, ids.len()) {
        (Some(p), _) => Some(p),
        (None, n) if n > 1 => {
            let list: Vec<String> = ids.iter().map(|i| i.to_string()).collect();
            return Err(RoseError::Invalid {
                path: path.to_path_buf(),
                reason: format!(
                    "the track holds particles {}: say which one is the robot with `particle = N` in camera {}'s table of the manifest",
                    list.join(", "),
                    camera.name
                ),
            });
        }
        _ => None,
    };
    let [w, h] = camera.image_size.map(f64::from);
    let mut out: Vec<TrackSample> = Vec::with_capacity(rows.len());
    for (line, v, o) in rows {
        if let (Some(want), Some(p)) = (wanted, o[0]) {
            if p as i64 != want {
                continue;
            }
        }
        let (u, y) = (v[1], v[2]);
        if !(0.0..=w).contains(&u) || !(0.0..=h).contains(&y) {
            return Err(RoseError::Line {
                path: path.to_path_buf(),
                line,
                reason: format!(
                    "image position ({u}, {y}) lies outside camera {}'s {}x{} image (wrong camera, or wrong image_size in the manifest?)",
                    camera.name, camera.image_size[0], camera.image_size[1]
                ),
            });
        }
        check_time_order(path, line, v[0], out.last().map(|s| s.t))?;
        out.push(TrackSample {
            t: v[0],
            x_image: u,
            y_image: y,
            line,
        });
    }
    if out.is_empty() {
        return Err(RoseError::Invalid {
            path: path.to_path_buf(),
            reason: format!("no samples (expected a header {expected} and data lines)"),
        });
    }
    Ok(out)
}

/// Parses a references file (`[[reference]]` tables).
pub fn parse_references(text: &str, path: &Path) -> Result<Vec<Reference>, RoseError> {
    let file: ReferencesFile = toml::from_str(text).map_err(|e| RoseError::Invalid {
        path: path.to_path_buf(),
        reason: e.to_string(),
    })?;
    for (i, r) in file.reference.iter().enumerate() {
        let finite = r.x.is_finite() && r.y.is_finite() && r.t.is_none_or(f64::is_finite);
        if !finite || r.circle < 0 {
            return Err(RoseError::Invalid {
                path: path.to_path_buf(),
                reason: format!(
                    "reference {} (circle {}): circle must be 0 or more and x, y, t finite",
                    i + 1,
                    r.circle
                ),
            });
        }
    }
    Ok(file.reference)
}

/// True positions for checking a reconstruction: `t,x,y` (extra columns
/// ignored), in time order.
pub fn read_truth(path: &Path) -> Result<Vec<(f64, f64, f64)>, RoseError> {
    let text = std::fs::read_to_string(path).map_err(RoseError::read(path))?;
    let rows = read_csv_columns(&text, path, &["t", "x", "y"], &[], "'t,x,y'")?;
    let mut out: Vec<(f64, f64, f64)> = Vec::with_capacity(rows.len());
    for (line, v, _) in rows {
        check_time_order(path, line, v[0], out.last().map(|s| s.0))?;
        out.push((v[0], v[1], v[2]));
    }
    Ok(out)
}

pub(super) fn write_text(path: &Path, text: String) -> Result<(), RoseError> {
    std::fs::write(path, text).map_err(RoseError::write(path))
}

/// A TOML basic string.
fn quoted(text: &str) -> String {
    format!("\"{}\"", text.replace('\\', "\\\\").replace('"', "\\\""))
}

impl RoseManifest {
    /// Writes the manifest to `path`: the fields in the order above, a
    /// camera's optional fields only where given.
    pub fn write(&self, path: &Path) -> Result<(), RoseError> {
        let mut text = format!(
            "format = {}\nodometry = {}\nreferences = {}\nmarker_height_m = {}\n",
            quoted(&self.format),
            quoted(&self.odometry.to_string_lossy()),
            quoted(&self.references.to_string_lossy()),
            self.marker_height_m
        );
        if let Some(b) = self.wheel_base_m {
            let _ = writeln!(text, "wheel_base_m = {b}");
        }
        for c in &self.camera {
            let _ = write!(
                text,
                "\n[[camera]]\nname = {}\ntrack = {}\nimage_size = [{}, {}]\npixel_size_mm = {}\n",
                quoted(&c.name),
                quoted(&c.track.to_string_lossy()),
                c.image_size[0],
                c.image_size[1],
                c.pixel_size_mm
            );
            if let Some(f) = c.focal_mm {
                let _ = writeln!(text, "focal_mm = {f}");
            }
            if let Some(h) = c.camera_height_m {
                let _ = writeln!(text, "camera_height_m = {h}");
            }
            if let Some([a, b]) = c.camera_height_range_m {
                let _ = writeln!(text, "camera_height_range_m = [{a}, {b}]");
            }
            if let Some(p) = c.particle {
                let _ = writeln!(text, "particle = {p}");
            }
        }
        write_text(path, text)
    }
}

/// Writes the odometry CSV (`t,circle,x,y,heading`; milliseconds and
/// micrometres).
pub fn write_odometry(path: &Path, samples: &[OdometrySample]) -> Result<(), RoseError> {
    let mut text = String::from("t,circle,x,y,heading\n");
    for s in samples {
        let _ = writeln!(
            text,
            "{:.3},{},{:.6},{:.6},{:.6}",
            s.t, s.circle, s.x, s.y, s.heading
        );
    }
    write_text(path, text)
}

/// Writes the references TOML (`[[reference]]` circle, x, y; their times
/// are the circles' first samples).
pub fn write_references(path: &Path, references: &[Reference]) -> Result<(), RoseError> {
    let mut text = String::from(
        "# The robot stood on these marked points when each reference circle started.\n",
    );
    for r in references {
        let _ = writeln!(
            text,
            "[[reference]]\ncircle = {}\nx = {}\ny = {}\n",
            r.circle, r.x, r.y
        );
    }
    write_text(path, text)
}

/// Writes a camera's image track CSV (`t,x_image,y_image`).
pub fn write_track(path: &Path, samples: &[TrackSample]) -> Result<(), RoseError> {
    let mut text = String::from("t,x_image,y_image\n");
    for s in samples {
        let _ = writeln!(text, "{:.4},{:.3},{:.3}", s.t, s.x_image, s.y_image);
    }
    write_text(path, text)
}

/// Writes true positions (`t,x,y`), as [`read_truth`] reads them.
pub fn write_truth(path: &Path, truth: &[(f64, f64, f64)]) -> Result<(), RoseError> {
    let mut text = String::from("t,x,y\n");
    for (t, x, y) in truth {
        let _ = writeln!(text, "{t:.3},{x:.6},{y:.6}");
    }
    write_text(path, text)
}
