//! SwisTrack's outputs, so a lab can bring its old recordings along.
//!
//! Four layouts, told apart by their first lines (or forced), each read in
//! its own file:
//! - the NMEA log (`nmea_log.rs`: what SwisTrack sends on TCP port 3000,
//!   often saved to a file): SwisTrack's core frames each step with
//!   `$STEP_START` and `$STEP_STOP`, in which `$FRAMENUMBER,n` gives the
//!   frame and one
//!   `$PARTICLE,id,x_img,y_img,x_world,y_world,area,orientation,compactness`
//!   per particle follows, or in older logs `$PARTICLE,id,x,y,alpha`. A
//!   log without `$STEP_START` (older ones, or only the output component's
//!   sentences) is framed by `$FRAMENUMBER` alone. Times are frame numbers
//!   divided by the frame rate. Other sentences (`$START`, `$STOP`,
//!   `$TRIGGER_START`, ...) are counted and ignored.
//! - the lab's per-track files (`tracks_2010.rs`: 2009-2010,
//!   `ComponentOutputFile`): one file per track, `PREFIX_%08d.txt` (the
//!   track id is the number), header
//!   `%Frame Number\tx (image)\ty (image)\tx (world)\ty (world)\tArea\t`
//!   `Orientation\tCompactness\tTimeStamp (ms)`, tab-separated, the frame's
//!   timestamp in milliseconds since 1970 last (`-1` where it was invalid:
//!   then time comes from the frame number and the frame rate). The files
//!   of one recording (one prefix) are one run, its tracks the robots, on
//!   the common clock.
//! - the current particles file (`particles_2022.rs`: 2022,
//!   `ComponentOutputParticlesToFile`): one `particles.csv`, header
//!   `% Frame number\tTime\tX (image)\t`
//!   `Y (image)\tX (world)\tY (world)\tArea\tOrientation\tCompactness\t`,
//!   the time in ISO 8601 local time with milliseconds, and no particle id:
//!   identities come from optimal assignment frame to frame
//!   (`identities.rs`; one robot when there is never more than one particle
//!   in a frame).
//! - the simulation particle files (`simulation_particles.rs`: what
//!   SwisTrack's `SimulationParticles` component replays): NMEA, framed by
//!   `$STEP_START` ... `$STEP_STOP`, six fields
//!   `$PARTICLE,id,x_image,y_image,orientation,x_world,y_world` (or, as its
//!   shipped example, four `id,x,y,orientation` and `$ENDFRAME`); told from
//!   an NMEA log by its first particle's six fields or an `$ENDFRAME`.
//!
//! The arena frame: SwisTrack's world coordinates are taken as they are,
//! in the house's one arena frame ([`ASSUMED_FRAME`], also in every
//! imported run's notes); a recording in another frame must be
//! transformed before it is imported.
//!
//! Each file is read line by line into samples (`parser.rs`), and one
//! file's (or one recording's) samples become one run (`run.rs`).
//!
//! Orientation is SwisTrack's image-frame angle (for a red/green pair the
//! atan2 of the image vector between the blobs, y pointing down), not a
//! world heading: by default the heading is recomputed from the world
//! track (the direction of travel, [`HeadingSource::FromTrack`]);
//! [`HeadingSource::ImageAngle`] keeps the recorded angle as it is.

mod identities;
mod nmea_log;
mod parser;
mod particles_2022;
mod run;
mod simulation_particles;
mod stream;
mod tracks_2010;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use chrono::{DateTime, Utc};

use crate::model::*;
use parser::{Parsed, Parser};
use run::build_run;
pub use stream::{NmeaParticle, NmeaStep, NmeaStepReader};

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
    /// A simulation particle file (`SimulationParticles`' input).
    SimulationParticles,
}

/// The arena frame an import assumes, stated in the imported runs' notes
/// and the import command's help: SwisTrack's files carry world
/// coordinates but not the frame they are in.
pub const ASSUMED_FRAME: &str = "Arena frame assumed: the files' world coordinates are taken as they are in the one arena frame: origin at the tunnel's inlet (upwind) end, left corner seen from above; x along the tunnel, y across it, angles counter-clockwise from +x; the wind blowing towards +x (direction 0 rad) and the source near the inlet, robots released downwind of it (larger x). A recording in another frame must be transformed before import.";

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
    /// The layout read: `swistrack-nmea`, `swistrack-tracks-2010`,
    /// `swistrack-particles-2022` or `swistrack-simulation-particles`.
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

const EXPECTED_LAYOUTS: &str = "NMEA sentences ($FRAMENUMBER, $PARTICLE, ...: a log or a simulation particle file), the 2010 per-track header '%Frame Number<TAB>x (image)<TAB>y (image)<TAB>x (world)<TAB>y (world)<TAB>Area<TAB>Orientation<TAB>Compactness<TAB>TimeStamp (ms)' or the 2022 particles header '% Frame number<TAB>Time<TAB>X (image)<TAB>Y (image)<TAB>X (world)<TAB>Y (world)<TAB>Area<TAB>Orientation<TAB>Compactness<TAB>' (force a layout with --layout)";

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
        FileLayout::Auto => match layout_of_header(line) {
            Some(FileLayout::Nmea) if simulation_particles::is_simulation_particles(&text) => {
                FileLayout::SimulationParticles
            }
            Some(layout) => layout,
            None => {
                return Err(ImportError::Line {
                    path: path.into(),
                    line: line_no,
                    reason: format!(
                        "'{}' matches no SwisTrack layout: expected {EXPECTED_LAYOUTS}",
                        line.chars().take(80).collect::<String>()
                    ),
                })
            }
        },
        forced => forced,
    };
    let mut parser = Parser::new(path, options);
    match layout {
        FileLayout::Nmea => parser.nmea(&text)?,
        FileLayout::Tracks2010 => parser.tracks_2010(&text)?,
        FileLayout::Particles2022 => parser.particles_2022(&text)?,
        FileLayout::SimulationParticles => parser.simulation_particles(&text)?,
        FileLayout::Auto => unreachable!("decided above"),
    }
    Ok(parser.read)
}
