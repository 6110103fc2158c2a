//! SwisTrack's outputs, so a lab can bring its old recordings along.
//!
//! Two formats, told apart by their first data line:
//! - the NMEA log (what SwisTrack sends on TCP port 3000, often saved to a
//!   file): `$FRAMENUMBER,n` starts a frame, then one
//!   `$PARTICLE,id,x_img,y_img,x_world,y_world,area,orientation,compactness`
//!   per particle, or in older logs `$PARTICLE,id,x,y,alpha`. Times are
//!   frame numbers divided by the frame rate. Other sentences are counted
//!   and ignored.
//! - the particles file: tab-separated `frame, time, x_img, y_img, x_world,
//!   y_world, area, orientation, compactness`, one file per particle; the
//!   robot id comes from the last number in the file name (or the options).
//!   `%` and `#` lines are comments; a first line that is not numeric is a
//!   header.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use chrono::{DateTime, Utc};

use crate::model::*;

/// Which `$PARTICLE` field order an NMEA log uses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NmeaLayout {
    /// Decide from the first `$PARTICLE` sentence's field count (8 or 4).
    Auto,
    /// `id,x_img,y_img,x_world,y_world,area,orientation,compactness`.
    Current,
    /// `id,x,y,alpha` (world coordinates and orientation).
    Old,
}

/// How to turn a SwisTrack file into a run.
#[derive(Debug, Clone)]
pub struct SwisTrackOptions {
    pub layout: NmeaLayout,
    /// Camera frame rate, Hz, for NMEA logs (which carry frame numbers only).
    pub frame_rate_hz: f64,
    /// Metres per world unit of the file (1 for metres, 0.001 for millimetres).
    pub world_unit_m: f64,
    /// Whether orientations are in degrees (SwisTrack's default is radians).
    pub orientation_in_degrees: bool,
    /// Skip malformed lines (listing them in the report) instead of failing.
    pub skip_bad_lines: bool,
    /// Robot id for a particles file whose name carries no number.
    pub robot: Option<u32>,
    pub campaign: String,
    pub configuration: String,
    pub algorithm: String,
    pub arena: Arena,
    pub source: Source,
    pub wind: Wind,
    pub start_time: DateTime<Utc>,
    /// The outcome to record; SwisTrack logs do not say.
    pub outcome: Option<OutcomeKind>,
}

impl Default for SwisTrackOptions {
    fn default() -> Self {
        SwisTrackOptions {
            layout: NmeaLayout::Auto,
            frame_rate_hz: 15.0,
            world_unit_m: 1.0,
            orientation_in_degrees: false,
            skip_bad_lines: false,
            robot: None,
            campaign: "swistrack-import".into(),
            configuration: "imported".into(),
            algorithm: "unknown".into(),
            // The lab's usable tunnel floor and a source near the inlet
            // (reference notes); callers should pass the real values.
            arena: Arena {
                length_m: 18.0,
                width_m: 4.0,
            },
            source: Source {
                x: 1.0,
                y: 2.0,
                radius_m: 0.12,
            },
            wind: Wind {
                speed_m_s: 1.0,
                direction_rad: 0.0,
            },
            start_time: DateTime::UNIX_EPOCH,
            outcome: None,
        }
    }
}

#[derive(Debug, thiserror::Error)]
pub enum ImportError {
    #[error("cannot read {path}: {source}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{path}:{line}: {reason}")]
    Line {
        path: PathBuf,
        line: usize,
        reason: String,
    },
    #[error("{path}: no particles found ({reason})")]
    NoParticles { path: PathBuf, reason: String },
    #[error("invalid import options: {0}")]
    Options(String),
}

/// A run made from one file, with what was skipped on the way.
#[derive(Debug, Clone)]
pub struct ImportReport {
    pub run: Run,
    pub format: &'static str,
    pub lines: usize,
    pub frames: usize,
    pub particles: usize,
    /// Malformed lines skipped (only with `skip_bad_lines`): line number and reason.
    pub skipped_lines: Vec<(usize, String)>,
    /// Sentences other than FRAMENUMBER and PARTICLE, by name.
    pub ignored_sentences: BTreeMap<String, usize>,
}

/// Reads one SwisTrack file.
pub fn import_swistrack(
    path: &Path,
    options: &SwisTrackOptions,
) -> Result<ImportReport, ImportError> {
    let bytes = std::fs::read(path).map_err(|source| ImportError::Io {
        path: path.into(),
        source,
    })?;
    parse_swistrack(&bytes, path, options)
}

/// Parses a SwisTrack file's bytes; `path` names it in errors and gives the run id.
pub fn parse_swistrack(
    bytes: &[u8],
    path: &Path,
    options: &SwisTrackOptions,
) -> Result<ImportReport, ImportError> {
    if !(options.frame_rate_hz.is_finite() && options.frame_rate_hz > 0.0) {
        return Err(ImportError::Options(format!(
            "frame rate {} Hz must be positive",
            options.frame_rate_hz
        )));
    }
    if !(options.world_unit_m.is_finite() && options.world_unit_m > 0.0) {
        return Err(ImportError::Options(format!(
            "world unit {} m must be positive",
            options.world_unit_m
        )));
    }
    let text = String::from_utf8_lossy(bytes);
    let first_data = text
        .lines()
        .map(str::trim)
        .find(|l| !l.is_empty() && !l.starts_with('%') && !l.starts_with('#'));
    let mut parser = Parser::new(path, options);
    match first_data {
        None => {
            return Err(ImportError::NoParticles {
                path: path.into(),
                reason: "the file has no data lines".into(),
            })
        }
        Some(l) if l.starts_with('$') => parser.nmea(&text)?,
        Some(_) => parser.particles_file(&text)?,
    }
    parser.finish()
}

struct Parser<'a> {
    path: &'a Path,
    options: &'a SwisTrackOptions,
    format: &'static str,
    poses: Vec<Pose>,
    lines: usize,
    frames: usize,
    skipped: Vec<(usize, String)>,
    ignored: BTreeMap<String, usize>,
}

impl<'a> Parser<'a> {
    fn new(path: &'a Path, options: &'a SwisTrackOptions) -> Self {
        Parser {
            path,
            options,
            format: "",
            poses: vec![],
            lines: 0,
            frames: 0,
            skipped: vec![],
            ignored: BTreeMap::new(),
        }
    }

    /// A malformed line: fatal, or noted and skipped.
    fn bad_line(&mut self, line: usize, reason: String) -> Result<(), ImportError> {
        if self.options.skip_bad_lines {
            self.skipped.push((line, reason));
            Ok(())
        } else {
            Err(ImportError::Line {
                path: self.path.into(),
                line,
                reason,
            })
        }
    }

    fn heading(&self, orientation: f64) -> f64 {
        if self.options.orientation_in_degrees {
            orientation.to_radians()
        } else {
            orientation
        }
    }

    fn nmea(&mut self, text: &str) -> Result<(), ImportError> {
        self.format = "swistrack-nmea";
        let mut layout = self.options.layout;
        let mut frame: Option<(u64, u64)> = None; // (first, current)
        for (n, raw) in text.lines().enumerate() {
            let line_no = n + 1;
            let line = raw.trim();
            if line.is_empty() {
                continue;
            }
            self.lines += 1;
            let sentence = match nmea::Sentence::parse(line, nmea::ChecksumPolicy::Optional) {
                Ok(s) => s,
                Err(e) => {
                    self.bad_line(line_no, e.to_string())?;
                    continue;
                }
            };
            match sentence.name.as_str() {
                "FRAMENUMBER" => match sentence.field::<u64>(0, "frame number") {
                    Ok(f) => {
                        let first = frame.map_or(f, |(first, _)| first);
                        if f < first {
                            self.bad_line(
                                line_no,
                                format!("frame {f} comes before the first frame {first}"),
                            )?;
                            continue;
                        }
                        frame = Some((first, f));
                        self.frames += 1;
                    }
                    Err(e) => self.bad_line(line_no, e.to_string())?,
                },
                "PARTICLE" => {
                    let Some((first, current)) = frame else {
                        self.bad_line(line_no, "PARTICLE before any FRAMENUMBER".into())?;
                        continue;
                    };
                    if layout == NmeaLayout::Auto {
                        layout = match sentence.fields.len() {
                            8 => NmeaLayout::Current,
                            4 => NmeaLayout::Old,
                            n => {
                                self.bad_line(line_no, format!(
                                    "PARTICLE has {n} fields; expected 8 (id,x_img,y_img,x_world,y_world,area,orientation,compactness) or 4 (id,x,y,alpha)"
                                ))?;
                                continue;
                            }
                        };
                    }
                    let t = (current - first) as f64 / self.options.frame_rate_hz;
                    match self.particle(&sentence, layout, t) {
                        Ok(pose) => self.poses.push(pose),
                        Err(reason) => self.bad_line(line_no, reason)?,
                    }
                }
                other => *self.ignored.entry(other.to_string()).or_insert(0) += 1,
            }
        }
        Ok(())
    }

    fn particle(&self, s: &nmea::Sentence, layout: NmeaLayout, t: f64) -> Result<Pose, String> {
        let expected = if layout == NmeaLayout::Old { 4 } else { 8 };
        if s.fields.len() != expected {
            return Err(format!(
                "PARTICLE has {} fields; this log's layout has {expected}",
                s.fields.len()
            ));
        }
        let e = |e: nmea::NmeaError| e.to_string();
        let robot: u32 = s.field(0, "id").map_err(e)?;
        let (x, y, orientation) = match layout {
            NmeaLayout::Old => (
                s.field::<f64>(1, "x").map_err(e)?,
                s.field::<f64>(2, "y").map_err(e)?,
                s.field::<f64>(3, "alpha").map_err(e)?,
            ),
            _ => (
                s.field::<f64>(3, "x_world").map_err(e)?,
                s.field::<f64>(4, "y_world").map_err(e)?,
                s.field::<f64>(6, "orientation").map_err(e)?,
            ),
        };
        self.pose(robot, t, x, y, orientation)
    }

    fn pose(&self, robot: u32, t: f64, x: f64, y: f64, orientation: f64) -> Result<Pose, String> {
        if !(x.is_finite() && y.is_finite() && orientation.is_finite()) {
            return Err(format!(
                "position ({x}, {y}) or orientation {orientation} is not a finite number"
            ));
        }
        let unit = self.options.world_unit_m;
        Ok(Pose {
            t,
            robot,
            x: x * unit,
            y: y * unit,
            heading: self.heading(orientation),
            origin: PoseOrigin::Camera,
            quality: None,
        })
    }

    fn particles_file(&mut self, text: &str) -> Result<(), ImportError> {
        self.format = "swistrack-particles";
        const COLUMNS: &str =
            "frame, time, x_img, y_img, x_world, y_world, area, orientation, compactness";
        let robot = self
            .options
            .robot
            .or_else(|| number_in_name(self.path))
            .unwrap_or(0);
        let mut t0: Option<f64> = None;
        let mut seen_data = false;
        for (n, raw) in text.lines().enumerate() {
            let line_no = n + 1;
            let line = raw.trim_end_matches(['\r', '\n']);
            if line.trim().is_empty() || line.starts_with('%') || line.starts_with('#') {
                continue;
            }
            self.lines += 1;
            let cols: Vec<&str> = line.split('\t').map(str::trim).collect();
            let numbers: Result<Vec<f64>, _> = cols.iter().map(|c| c.parse::<f64>()).collect();
            let numbers = match numbers {
                Ok(v) => v,
                Err(_) if !seen_data => {
                    seen_data = true; // a header line
                    continue;
                }
                Err(_) => {
                    let bad = cols
                        .iter()
                        .position(|c| c.parse::<f64>().is_err())
                        .unwrap_or(0);
                    self.bad_line(
                        line_no,
                        format!(
                            "column {} ('{}') is not a number; columns are {COLUMNS}",
                            bad + 1,
                            cols[bad]
                        ),
                    )?;
                    continue;
                }
            };
            seen_data = true;
            if numbers.len() != 9 {
                self.bad_line(
                    line_no,
                    format!(
                        "expected 9 tab-separated columns ({COLUMNS}), found {}",
                        numbers.len()
                    ),
                )?;
                continue;
            }
            let time = numbers[1];
            if !time.is_finite() {
                self.bad_line(line_no, format!("time {time} is not finite"))?;
                continue;
            }
            let t = time - *t0.get_or_insert(time);
            self.frames += 1;
            match self.pose(robot, t, numbers[4], numbers[5], numbers[7]) {
                Ok(p) => self.poses.push(p),
                Err(reason) => self.bad_line(line_no, reason)?,
            }
        }
        Ok(())
    }

    fn finish(self) -> Result<ImportReport, ImportError> {
        if self.poses.is_empty() {
            return Err(ImportError::NoParticles {
                path: self.path.into(),
                reason: format!("{} data lines read, none a particle", self.lines),
            });
        }
        let o = self.options;
        let robots: BTreeSet<u32> = self.poses.iter().map(|p| p.robot).collect();
        let duration_s = self.poses.iter().map(|p| p.t).fold(0.0, f64::max);
        let run_id = self
            .path
            .file_stem()
            .map_or_else(|| "swistrack".into(), |s| s.to_string_lossy().into_owned());
        let outcome = match o.outcome {
            Some(kind) => Outcome {
                kind,
                reason: "set at import".into(),
                time_s: None,
            },
            None => Outcome {
                kind: OutcomeKind::Aborted,
                reason: "outcome not recorded in the SwisTrack file".into(),
                time_s: None,
            },
        };
        let mut run = Run::new(RunMetadata {
            run_id,
            campaign: o.campaign.clone(),
            configuration: o.configuration.clone(),
            algorithm: o.algorithm.clone(),
            parameters: BTreeMap::new(),
            arena: o.arena,
            source: o.source,
            wind: o.wind,
            robots: robots.into_iter().collect(),
            start_time: o.start_time,
            duration_s,
            outcome,
            provenance: Provenance {
                seed: None,
                hardware: Some(format!("SwisTrack ({})", self.format)),
            },
            notes: format!("imported from {}", self.path.display()),
        });
        let particles = self.poses.len();
        run.poses = self.poses;
        Ok(ImportReport {
            run,
            format: self.format,
            lines: self.lines,
            frames: self.frames,
            particles,
            skipped_lines: self.skipped,
            ignored_sentences: self.ignored,
        })
    }
}

fn number_in_name(path: &Path) -> Option<u32> {
    let stem = path.file_stem()?.to_string_lossy();
    let digits: String = stem
        .chars()
        .rev()
        .skip_while(|c| !c.is_ascii_digit())
        .take_while(char::is_ascii_digit)
        .collect();
    digits.chars().rev().collect::<String>().parse().ok()
}
