//! SwisTrack's outputs, so a lab can bring its old recordings along.
//!
//! Three layouts, told apart by their first line (or forced):
//! - the NMEA log (what SwisTrack sends on TCP port 3000, often saved to a
//!   file): `$FRAMENUMBER,n` starts a frame, then one
//!   `$PARTICLE,id,x_img,y_img,x_world,y_world,area,orientation,compactness`
//!   per particle, or in older logs `$PARTICLE,id,x,y,alpha`. Times are
//!   frame numbers divided by the frame rate. Other sentences are counted
//!   and ignored.
//! - the lab's per-track files (2009-2010, `ComponentOutputFile`): one file
//!   per track, `PREFIX_%08d.txt` (the track id is the number), header
//!   `%Frame Number\tx (image)\ty (image)\tx (world)\ty (world)\tArea\t`
//!   `Orientation\tCompactness\tTimeStamp (ms)`, tab-separated, the frame's
//!   timestamp in milliseconds since 1970 last (`-1` where it was invalid:
//!   then time comes from the frame number and the frame rate). The files
//!   of one recording (one prefix) are one run, its tracks the robots, on
//!   the common clock.
//! - the current particles file (2022, `ComponentOutputParticlesToFile`):
//!   one `particles.csv`, header `% Frame number\tTime\tX (image)\t`
//!   `Y (image)\tX (world)\tY (world)\tArea\tOrientation\tCompactness\t`,
//!   the time in ISO 8601 local time with milliseconds, and no particle id:
//!   identities come from optimal assignment frame to frame (one robot when
//!   there is never more than one particle in a frame).
//!
//! Orientation is SwisTrack's image-frame angle (for a red/green pair the
//! atan2 of the image vector between the blobs, y pointing down), not a
//! world heading: by default the heading is recomputed from the world
//! track (the direction of travel, [`HeadingSource::FromTrack`]);
//! [`HeadingSource::ImageAngle`] keeps the recorded angle as it is.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use chrono::{DateTime, NaiveDateTime, Utc};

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

/// Which of SwisTrack's file layouts a file is in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FileLayout {
    /// Decide from the file's first line.
    Auto,
    /// The NMEA log.
    Nmea,
    /// The lab's per-track files (2009-2010).
    Tracks2010,
    /// The current particles file (2022).
    Particles2022,
}

/// Where a pose's heading comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum HeadingSource {
    /// The direction of travel of the robot's world track (looking ahead to
    /// the first pose at least 1 cm away; the last heading is kept while it
    /// stands). Right for a robot driving forwards; turning on the spot or
    /// backing up it is not.
    FromTrack,
    /// SwisTrack's orientation field as recorded: an angle in the image
    /// (y down), off the world heading by the camera's rotation.
    ImageAngle,
}

/// How to turn SwisTrack files into runs.
#[derive(Debug, Clone)]
pub struct SwisTrackOptions {
    /// Which file layout; [`FileLayout::Auto`] tells it from the first line.
    pub file_layout: FileLayout,
    /// Which `$PARTICLE` field order, for NMEA logs.
    pub layout: NmeaLayout,
    /// Camera frame rate, Hz: the clock of NMEA logs (which carry frame
    /// numbers only) and of per-track rows without a valid timestamp.
    pub frame_rate_hz: f64,
    /// Metres per world unit of the file (1 for metres, 0.001 for millimetres).
    pub world_unit_m: f64,
    /// Whether orientations are in degrees (SwisTrack's default is radians).
    pub orientation_in_degrees: bool,
    /// Where the poses' headings come from.
    pub heading: HeadingSource,
    /// Particles files without ids: a particle farther than this from every
    /// track's predicted position starts a new robot (world units after
    /// `world_unit_m`, metres).
    pub match_distance_m: f64,
    /// Skip malformed lines (listing them in the report) instead of failing.
    pub skip_bad_lines: bool,
    /// Robot id for a single-robot file whose name carries no number.
    pub robot: Option<u32>,
    /// One run per file, even for per-track files of one recording.
    pub run_per_file: bool,
    /// The imported runs' campaign (SwisTrack files do not say).
    pub campaign: String,
    /// The imported runs' configuration label.
    pub configuration: String,
    /// The algorithm the robots ran.
    pub algorithm: String,
    /// The arena of the recording; the default is the lab's 18 m x 4 m floor.
    pub arena: Arena,
    /// The odor source of the recording.
    pub source: Source,
    /// The tunnel's wind during the recording.
    pub wind: Wind,
    /// The start time when the files carry none (NMEA logs).
    pub start_time: DateTime<Utc>,
    /// The outcome to record; SwisTrack logs do not say.
    pub outcome: Option<OutcomeKind>,
}

impl Default for SwisTrackOptions {
    fn default() -> Self {
        SwisTrackOptions {
            file_layout: FileLayout::Auto,
            layout: NmeaLayout::Auto,
            frame_rate_hz: 15.0,
            world_unit_m: 1.0,
            orientation_in_degrees: false,
            heading: HeadingSource::FromTrack,
            match_distance_m: 0.3,
            skip_bad_lines: false,
            robot: None,
            run_per_file: false,
            campaign: "swistrack-import".into(),
            configuration: "imported".into(),
            algorithm: "unknown".into(),
            // The lab's usable tunnel floor and a source near the inlet
            // (reference notes); callers should pass the real values.
            arena: Arena::LAB,
            source: Source::THESIS,
            wind: Wind::TUNNEL,
            start_time: DateTime::UNIX_EPOCH,
            outcome: None,
        }
    }
}

/// A SwisTrack file could not be imported.
#[derive(Debug, thiserror::Error)]
pub enum ImportError {
    /// A file or folder could not be read from disk.
    #[error("cannot read {path}: {source}")]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// What the operating system said.
        source: std::io::Error,
    },
    /// A line is malformed (a bad number, a missing field, an unknown header)
    /// and `skip_bad_lines` is off.
    #[error("{path}:{line}: {reason}")]
    Line {
        /// The file.
        path: PathBuf,
        /// Line number, 1-based.
        line: usize,
        /// What is wrong with it.
        reason: String,
    },
    /// The file parsed but holds no particle (empty, or only other sentences).
    #[error("{path}: no particles found ({reason})")]
    NoParticles {
        /// The file.
        path: PathBuf,
        /// Why nothing was found.
        reason: String,
    },
    /// The options make no sense (a frame rate, world unit or match distance
    /// that is not positive).
    #[error("invalid import options: {0}")]
    Options(String),
}

/// A run made from one file (or one recording's per-track files), with
/// what was skipped on the way.
#[derive(Debug, Clone)]
pub struct ImportReport {
    /// The run built: poses only; robots and times from the files, the rest
    /// of its metadata from the options.
    pub run: Run,
    /// The layout read: `swistrack-nmea`, `swistrack-tracks-2010` or `swistrack-particles-2022`.
    pub format: &'static str,
    /// The files the run was made from.
    pub inputs: Vec<PathBuf>,
    /// Non-blank lines read, over all inputs.
    pub lines: usize,
    /// Camera frames read (for one recording's per-track files, the most of any file).
    pub frames: usize,
    /// Particles read, which became the run's poses.
    pub particles: usize,
    /// Malformed lines skipped (only with `skip_bad_lines`): file, line
    /// number and reason.
    pub skipped_lines: Vec<(PathBuf, usize, String)>,
    /// Sentences other than FRAMENUMBER and PARTICLE, by name.
    pub ignored_sentences: BTreeMap<String, usize>,
}

/// When a sample was taken, as its file says.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Clock {
    /// Seconds from the file's start.
    Seconds(f64),
    /// Milliseconds since 1970 (the per-track files; the particles file's
    /// local time read as if it were UTC).
    UnixMs(i64),
    /// Only the frame number is known.
    Frame,
}

#[derive(Debug, Clone, Copy)]
struct Sample {
    robot: u32,
    frame: Option<u64>,
    clock: Clock,
    x: f64,
    y: f64,
    orientation: f64,
}

/// One file parsed into samples.
struct Parsed {
    path: PathBuf,
    format: &'static str,
    samples: Vec<Sample>,
    lines: usize,
    frames: usize,
    skipped: Vec<(PathBuf, usize, String)>,
    ignored: BTreeMap<String, usize>,
}

fn check_options(options: &SwisTrackOptions) -> Result<(), ImportError> {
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
    if !(options.match_distance_m.is_finite() && options.match_distance_m > 0.0) {
        return Err(ImportError::Options(format!(
            "match distance {} m must be positive",
            options.match_distance_m
        )));
    }
    Ok(())
}

fn read(path: &Path) -> Result<Vec<u8>, ImportError> {
    std::fs::read(path).map_err(|source| ImportError::Io {
        path: path.into(),
        source,
    })
}

/// Parses a SwisTrack file's bytes as one run; `path` names it in errors
/// and gives the run id.
pub fn parse_swistrack(
    bytes: &[u8],
    path: &Path,
    options: &SwisTrackOptions,
) -> Result<ImportReport, ImportError> {
    check_options(options)?;
    let parsed = parse_file(bytes, path, options)?;
    build_run(vec![parsed], run_id_of(path, false), options)
}

/// Imports SwisTrack files and folders (every file in a folder, in name
/// order): the per-track files of one recording (same `PREFIX_` before
/// the 8-digit track id) become one run with those robots on a common
/// clock, every other file one run (`run_per_file`: every file one run).
pub fn import_swistrack_files(
    inputs: &[PathBuf],
    options: &SwisTrackOptions,
) -> Result<Vec<ImportReport>, ImportError> {
    check_options(options)?;
    let mut files = Vec::new();
    for input in inputs {
        if input.is_dir() {
            let mut entries: Vec<PathBuf> = std::fs::read_dir(input)
                .map_err(|source| ImportError::Io {
                    path: input.clone(),
                    source,
                })?
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|p| {
                    p.is_file()
                        && !p
                            .file_name()
                            .is_some_and(|n| n.to_string_lossy().starts_with('.'))
                })
                .collect();
            entries.sort();
            files.extend(entries);
        } else {
            files.push(input.clone());
        }
    }
    // Group per-track files by recording; the rest one run each.
    let mut groups: BTreeMap<String, Vec<Parsed>> = BTreeMap::new();
    let mut order: Vec<String> = Vec::new();
    for file in &files {
        let parsed = parse_file(&read(file)?, file, options)?;
        let key = if parsed.format == "swistrack-tracks-2010" && !options.run_per_file {
            run_id_of(file, true)
        } else {
            format!("\u{0}{}", file.display())
        };
        if !groups.contains_key(&key) {
            order.push(key.clone());
        }
        groups.entry(key).or_default().push(parsed);
    }
    order
        .into_iter()
        .map(|key| {
            let parts = groups.remove(&key).expect("grouped");
            let id = if key.starts_with('\u{0}') {
                run_id_of(&parts[0].path, false)
            } else {
                key
            };
            build_run(parts, id, options)
        })
        .collect()
}

/// The run id a file gives: its stem, or for a per-track file of a
/// recording (`grouped`) the stem without its `_%08d` track number.
fn run_id_of(path: &Path, grouped: bool) -> String {
    let stem = path
        .file_stem()
        .map_or_else(|| "swistrack".into(), |s| s.to_string_lossy().into_owned());
    if grouped {
        if let Some((prefix, id)) = stem.rsplit_once('_') {
            if id.len() == 8 && id.chars().all(|c| c.is_ascii_digit()) {
                let prefix = if prefix.is_empty() { "track" } else { prefix };
                return prefix.to_string();
            }
        }
    }
    stem
}

/// The first line of a file that is not blank.
fn first_line(text: &str) -> Option<(usize, &str)> {
    text.lines()
        .enumerate()
        .map(|(n, l)| (n + 1, l.trim_end_matches(['\r', '\n'])))
        .find(|(_, l)| !l.trim().is_empty())
}

/// The layout a header line names, if any.
fn layout_of_header(line: &str) -> Option<FileLayout> {
    let l = line.trim_start();
    if l.starts_with('$') {
        return Some(FileLayout::Nmea);
    }
    let rest = l.strip_prefix('%')?.trim_start().to_ascii_lowercase();
    let columns: Vec<&str> = rest.split('\t').map(str::trim).collect();
    match columns.as_slice() {
        ["frame number", "x (image)", ..] | ["frame number", "image center x", ..] => {
            Some(FileLayout::Tracks2010)
        }
        ["frame number", "time", "x (image)", ..] => Some(FileLayout::Particles2022),
        _ => None,
    }
}

const EXPECTED_LAYOUTS: &str = "NMEA sentences ($FRAMENUMBER, $PARTICLE, ...), the 2010 per-track header '%Frame Number<TAB>x (image)<TAB>y (image)<TAB>x (world)<TAB>y (world)<TAB>Area<TAB>Orientation<TAB>Compactness<TAB>TimeStamp (ms)' or the 2022 particles header '% Frame number<TAB>Time<TAB>X (image)<TAB>Y (image)<TAB>X (world)<TAB>Y (world)<TAB>Area<TAB>Orientation<TAB>Compactness<TAB>' (force a layout with --layout)";

fn parse_file(
    bytes: &[u8],
    path: &Path,
    options: &SwisTrackOptions,
) -> Result<Parsed, ImportError> {
    let text = String::from_utf8_lossy(bytes);
    let Some((line_no, line)) = first_line(&text) else {
        return Err(ImportError::NoParticles {
            path: path.into(),
            reason: "the file has no data lines".into(),
        });
    };
    let layout = match options.file_layout {
        FileLayout::Auto => layout_of_header(line).ok_or_else(|| ImportError::Line {
            path: path.into(),
            line: line_no,
            reason: format!(
                "'{}' matches no SwisTrack layout: expected {EXPECTED_LAYOUTS}",
                line.chars().take(80).collect::<String>()
            ),
        })?,
        forced => forced,
    };
    let mut parser = Parser::new(path, options);
    match layout {
        FileLayout::Nmea => parser.nmea(&text)?,
        FileLayout::Tracks2010 => parser.tracks_2010(&text)?,
        FileLayout::Particles2022 => parser.particles_2022(&text)?,
        FileLayout::Auto => unreachable!("decided above"),
    }
    Ok(Parsed {
        path: path.into(),
        format: parser.format,
        samples: parser.samples,
        lines: parser.lines,
        frames: parser.frames,
        skipped: parser.skipped,
        ignored: parser.ignored,
    })
}

struct Parser<'a> {
    path: &'a Path,
    options: &'a SwisTrackOptions,
    format: &'static str,
    samples: Vec<Sample>,
    lines: usize,
    frames: usize,
    skipped: Vec<(PathBuf, usize, String)>,
    ignored: BTreeMap<String, usize>,
}

impl<'a> Parser<'a> {
    fn new(path: &'a Path, options: &'a SwisTrackOptions) -> Self {
        Parser {
            path,
            options,
            format: "",
            samples: vec![],
            lines: 0,
            frames: 0,
            skipped: vec![],
            ignored: BTreeMap::new(),
        }
    }

    /// A malformed line: fatal, or noted and skipped.
    /// Columns `from..` of a row as numbers; a column that is not one is a
    /// bad line (named by its place in `columns`), and `None`.
    fn numbers(
        &mut self,
        line: usize,
        cols: &[&str],
        from: usize,
        columns: &str,
    ) -> Result<Option<Vec<f64>>, ImportError> {
        let parsed: Result<Vec<f64>, usize> = cols[from..]
            .iter()
            .enumerate()
            .map(|(i, c)| c.parse::<f64>().map_err(|_| from + i))
            .collect();
        match parsed {
            Ok(v) => Ok(Some(v)),
            Err(i) => {
                self.bad_line(
                    line,
                    format!(
                        "column {} ('{}') is not a number; columns are {columns}",
                        i + 1,
                        cols[i]
                    ),
                )?;
                Ok(None)
            }
        }
    }

    fn bad_line(&mut self, line: usize, reason: String) -> Result<(), ImportError> {
        if self.options.skip_bad_lines {
            self.skipped.push((self.path.into(), line, reason));
            Ok(())
        } else {
            Err(ImportError::Line {
                path: self.path.into(),
                line,
                reason,
            })
        }
    }

    /// A world position and orientation as a sample (units applied).
    fn sample(
        &self,
        robot: u32,
        frame: Option<u64>,
        clock: Clock,
        x: f64,
        y: f64,
        orientation: f64,
    ) -> Result<Sample, String> {
        if !(x.is_finite() && y.is_finite() && orientation.is_finite()) {
            return Err(format!(
                "position ({x}, {y}) or orientation {orientation} is not a finite number"
            ));
        }
        let unit = self.options.world_unit_m;
        let orientation = if self.options.orientation_in_degrees {
            orientation.to_radians()
        } else {
            orientation
        };
        Ok(Sample {
            robot,
            frame,
            clock,
            x: x * unit,
            y: y * unit,
            orientation,
        })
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
                    match self.particle(&sentence, layout, current, t) {
                        Ok(sample) => self.samples.push(sample),
                        Err(reason) => self.bad_line(line_no, reason)?,
                    }
                }
                other => *self.ignored.entry(other.to_string()).or_insert(0) += 1,
            }
        }
        Ok(())
    }

    fn particle(
        &self,
        s: &nmea::Sentence,
        layout: NmeaLayout,
        frame: u64,
        t: f64,
    ) -> Result<Sample, String> {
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
        self.sample(robot, Some(frame), Clock::Seconds(t), x, y, orientation)
    }

    /// Tab-separated fields of a data line (a trailing tab ends no field).
    fn fields(line: &str) -> Vec<&str> {
        let mut f: Vec<&str> = line.split('\t').map(str::trim).collect();
        while f.last().is_some_and(|v| v.is_empty()) && f.len() > 1 {
            f.pop();
        }
        f
    }

    /// The tab-separated data lines of a file (`%` lines are headers and
    /// comments) with one of the `widths` of columns, counted; other widths
    /// are bad lines naming the expected `columns`.
    fn tab_rows<'t>(
        &mut self,
        text: &'t str,
        widths: &[usize],
        columns: &str,
    ) -> Result<Vec<(usize, Vec<&'t str>)>, ImportError> {
        let mut rows = Vec::new();
        for (n, raw) in text.lines().enumerate() {
            let line_no = n + 1;
            let line = raw.trim_end_matches(['\r', '\n']);
            if line.trim().is_empty() || line.trim_start().starts_with('%') {
                continue;
            }
            self.lines += 1;
            let cols = Self::fields(line);
            if !widths.contains(&cols.len()) {
                self.bad_line(
                    line_no,
                    format!(
                        "expected {} tab-separated columns ({columns}), found {}",
                        widths[0],
                        cols.len()
                    ),
                )?;
                continue;
            }
            rows.push((line_no, cols));
        }
        Ok(rows)
    }

    fn tracks_2010(&mut self, text: &str) -> Result<(), ImportError> {
        self.format = "swistrack-tracks-2010";
        const COLUMNS: &str = "frame number, x (image), y (image), x (world), y (world), area, orientation, compactness, timestamp (ms)";
        let robot = self
            .options
            .robot
            .or_else(|| track_number(self.path))
            .unwrap_or(0);
        for (line_no, cols) in self.tab_rows(text, &[9, 8], COLUMNS)? {
            let Some(v) = self.numbers(line_no, &cols, 0, COLUMNS)? else {
                continue;
            };
            if !(v[0] >= 0.0 && v[0].fract() == 0.0 && v[0] < 1e15) {
                self.bad_line(
                    line_no,
                    format!("frame number '{}' is not a frame number", cols[0]),
                )?;
                continue;
            }
            let frame = v[0] as u64;
            let clock = match v.get(8) {
                Some(&ms) if ms >= 0.0 && ms.fract() == 0.0 && ms < 1e15 => {
                    Clock::UnixMs(ms as i64)
                }
                Some(&ms) if ms == -1.0 => Clock::Frame,
                Some(_) => {
                    self.bad_line(
                        line_no,
                        format!(
                            "timestamp '{}' is neither milliseconds since 1970 nor -1",
                            cols[8]
                        ),
                    )?;
                    continue;
                }
                None => Clock::Frame,
            };
            self.frames += 1;
            match self.sample(robot, Some(frame), clock, v[3], v[4], v[6]) {
                Ok(s) => self.samples.push(s),
                Err(reason) => self.bad_line(line_no, reason)?,
            }
        }
        Ok(())
    }

    fn particles_2022(&mut self, text: &str) -> Result<(), ImportError> {
        self.format = "swistrack-particles-2022";
        const COLUMNS: &str = "frame number, time (ISO 8601), x (image), y (image), x (world), y (world), area, orientation, compactness";
        // Robots are assigned after reading (no ids in the file).
        let mut last_frame: Option<u64> = None;
        for (line_no, cols) in self.tab_rows(text, &[9], COLUMNS)? {
            let Ok(frame) = cols[0].parse::<u64>() else {
                self.bad_line(
                    line_no,
                    format!("frame number '{}' is not a frame number", cols[0]),
                )?;
                continue;
            };
            let Ok(time) = NaiveDateTime::parse_from_str(cols[1], "%Y-%m-%dT%H:%M:%S%.f") else {
                self.bad_line(
                    line_no,
                    format!(
                        "time '{}' is not ISO 8601 local time (2022-03-18T22:05:59.123)",
                        cols[1]
                    ),
                )?;
                continue;
            };
            let Some(v) = self.numbers(line_no, &cols, 2, COLUMNS)? else {
                continue;
            };
            if last_frame != Some(frame) {
                self.frames += 1;
                last_frame = Some(frame);
            }
            let ms = time.and_utc().timestamp_millis();
            match self.sample(0, Some(frame), Clock::UnixMs(ms), v[2], v[3], v[5]) {
                Ok(s) => self.samples.push(s),
                Err(reason) => self.bad_line(line_no, reason)?,
            }
        }
        assign_identities(&mut self.samples, self.options.match_distance_m);
        Ok(())
    }
}

/// Robot ids for samples without them (the 2022 particles file), by
/// optimal assignment frame to frame: each track predicts its next position
/// at constant velocity, and detections go to tracks so that the summed
/// distance is least (Kuhn-Munkres), none farther than `gate`; a detection
/// left over starts a new robot, a track unseen for 10 frames ends. With
/// never more than one particle in a frame, it is all one robot.
fn assign_identities(samples: &mut [Sample], gate: f64) {
    struct Track {
        id: u32,
        position: (f64, f64),
        velocity: (f64, f64),
        frame: u64,
    }
    const LOST_AFTER_FRAMES: u64 = 10;
    let mut by_frame: BTreeMap<u64, Vec<usize>> = BTreeMap::new();
    for (i, s) in samples.iter().enumerate() {
        by_frame.entry(s.frame.unwrap_or(0)).or_default().push(i);
    }
    if by_frame.values().all(|v| v.len() <= 1) {
        samples.iter_mut().for_each(|s| s.robot = 0);
        return;
    }
    let mut tracks: Vec<Track> = Vec::new();
    let mut next_id = 0;
    for (frame, members) in by_frame {
        tracks.retain(|t| frame - t.frame <= LOST_AFTER_FRAMES);
        let predicted: Vec<(f64, f64)> = tracks
            .iter()
            .map(|t| {
                let dt = (frame - t.frame) as f64;
                (
                    t.position.0 + t.velocity.0 * dt,
                    t.position.1 + t.velocity.1 * dt,
                )
            })
            .collect();
        let distance = |i: usize, k: usize| {
            let s = &samples[members[i]];
            (s.x - predicted[k].0).hypot(s.y - predicted[k].1)
        };
        let matched =
            crate::assignment::optimal_assignment(members.len(), tracks.len(), &distance, gate);
        for (i, &sample) in members.iter().enumerate() {
            let (x, y) = (samples[sample].x, samples[sample].y);
            let id = match matched[i] {
                Some(k) => {
                    let t = &mut tracks[k];
                    let dt = (frame - t.frame).max(1) as f64;
                    t.velocity = ((x - t.position.0) / dt, (y - t.position.1) / dt);
                    t.position = (x, y);
                    t.frame = frame;
                    t.id
                }
                None => {
                    tracks.push(Track {
                        id: next_id,
                        position: (x, y),
                        velocity: (0.0, 0.0),
                        frame,
                    });
                    next_id += 1;
                    next_id - 1
                }
            };
            samples[sample].robot = id;
        }
    }
}

/// Times on one clock, headings, metadata: the run of `parts`.
fn build_run(
    parts: Vec<Parsed>,
    run_id: String,
    options: &SwisTrackOptions,
) -> Result<ImportReport, ImportError> {
    let first_path = parts[0].path.clone();
    let samples: Vec<Sample> = parts
        .iter()
        .flat_map(|p| p.samples.iter().copied())
        .collect();
    if samples.is_empty() {
        let lines: usize = parts.iter().map(|p| p.lines).sum();
        return Err(ImportError::NoParticles {
            path: first_path,
            reason: format!("{lines} data lines read, none a particle"),
        });
    }
    // The common clock: the earliest timestamp; rows with only a frame
    // number are placed from a timestamped row by the frame rate (frame
    // numbers are common to the files of one recording).
    let rate = options.frame_rate_hz;
    let reference = samples
        .iter()
        .filter_map(|s| match (s.clock, s.frame) {
            (Clock::UnixMs(ms), Some(f)) => Some((ms, f)),
            _ => None,
        })
        .min();
    let t0_ms = samples
        .iter()
        .filter_map(|s| match s.clock {
            Clock::UnixMs(ms) => Some(ms),
            _ => None,
        })
        .min();
    let first_frame = samples.iter().filter_map(|s| s.frame).min().unwrap_or(0);
    let time_of = |s: &Sample| -> f64 {
        match (s.clock, t0_ms, reference) {
            (Clock::Seconds(t), ..) => t,
            (Clock::UnixMs(ms), Some(t0), _) => (ms - t0) as f64 / 1000.0,
            (Clock::Frame, Some(t0), Some((ms, f))) => {
                (ms - t0) as f64 / 1000.0 + (s.frame.unwrap_or(f) as f64 - f as f64) / rate
            }
            _ => (s.frame.unwrap_or(first_frame) - first_frame) as f64 / rate,
        }
    };
    let mut poses: Vec<Pose> = samples
        .iter()
        .map(|s| Pose {
            t: time_of(s),
            robot: s.robot,
            x: s.x,
            y: s.y,
            heading: s.orientation,
            origin: PoseOrigin::Camera,
            quality: None,
        })
        .collect();
    poses.sort_by(|a, b| a.t.total_cmp(&b.t).then(a.robot.cmp(&b.robot)));
    if options.heading == HeadingSource::FromTrack {
        headings_from_track(&mut poses);
    }
    let robots: BTreeSet<u32> = poses.iter().map(|p| p.robot).collect();
    let duration_s = poses.iter().map(|p| p.t).fold(0.0, f64::max);
    let start_time = t0_ms
        .and_then(DateTime::<Utc>::from_timestamp_millis)
        .unwrap_or(options.start_time);
    let outcome = match options.outcome {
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
    let format = parts[0].format;
    let inputs: Vec<PathBuf> = parts.iter().map(|p| p.path.clone()).collect();
    let heading = match options.heading {
        HeadingSource::FromTrack => "headings from the world track's direction of travel",
        HeadingSource::ImageAngle => {
            "headings are SwisTrack's image-frame orientation, as recorded"
        }
    };
    let clock = if format == "swistrack-particles-2022" {
        "; times are SwisTrack's local time (its zone is not recorded)"
    } else {
        ""
    };
    let mut run = Run::new(RunMetadata {
        run_id,
        campaign: options.campaign.clone(),
        configuration: options.configuration.clone(),
        algorithm: options.algorithm.clone(),
        parameters: BTreeMap::new(),
        arena: options.arena,
        source: options.source,
        wind: options.wind,
        robots: robots.into_iter().collect(),
        start_time,
        duration_s,
        outcome,
        provenance: Provenance {
            seed: None,
            hardware: Some(format!("SwisTrack ({format})")),
        },
        notes: format!(
            "imported from {}; {heading}{clock}",
            inputs
                .iter()
                .map(|p| p.display().to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ),
    });
    let particles = poses.len();
    run.poses = poses;
    let mut ignored = BTreeMap::new();
    for p in &parts {
        for (k, v) in &p.ignored {
            *ignored.entry(k.clone()).or_insert(0) += v;
        }
    }
    Ok(ImportReport {
        run,
        format,
        inputs,
        lines: parts.iter().map(|p| p.lines).sum(),
        frames: parts.iter().map(|p| p.frames).max().unwrap_or(0),
        particles,
        skipped_lines: parts.into_iter().flat_map(|p| p.skipped).collect(),
        ignored_sentences: ignored,
    })
}

/// Each pose's heading: towards the robot's first later pose at least
/// 1 cm away; the last one found while the robot stands or at the end.
fn headings_from_track(poses: &mut [Pose]) {
    const MIN_STEP_M: f64 = 0.01;
    let mut by_robot: BTreeMap<u32, Vec<usize>> = BTreeMap::new();
    for (i, p) in poses.iter().enumerate() {
        by_robot.entry(p.robot).or_default().push(i);
    }
    for indices in by_robot.values() {
        let mut heading = None;
        let mut ahead = 0;
        let mut found = vec![None; indices.len()];
        for (k, &i) in indices.iter().enumerate() {
            ahead = ahead.max(k + 1);
            while ahead < indices.len() {
                let q = &poses[indices[ahead]];
                if (q.x - poses[i].x).hypot(q.y - poses[i].y) >= MIN_STEP_M {
                    break;
                }
                ahead += 1;
            }
            if ahead < indices.len() {
                let q = &poses[indices[ahead]];
                heading = Some((q.y - poses[i].y).atan2(q.x - poses[i].x));
            }
            found[k] = heading;
        }
        // Before the robot first moves: the first heading found.
        let first = found.iter().flatten().next().copied().unwrap_or(0.0);
        for (k, &i) in indices.iter().enumerate() {
            poses[i].heading = found[k].unwrap_or(first);
        }
    }
}

/// The track id of a per-track file: the number after the last `_` (the
/// 8-digit `%08d`), else the last number in the name.
fn track_number(path: &Path) -> Option<u32> {
    let stem = path.file_stem()?.to_string_lossy();
    let digits: String = stem
        .chars()
        .rev()
        .skip_while(|c| !c.is_ascii_digit())
        .take_while(char::is_ascii_digit)
        .collect();
    digits.chars().rev().collect::<String>().parse().ok()
}
