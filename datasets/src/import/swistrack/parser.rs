//! A file's lines into samples: what every layout's reader shares (the
//! counts, bad lines fatal or skipped, units applied, tab-separated rows).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use super::{ImportError, SwisTrackOptions};

/// When a sample was taken, as its file says.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Clock {
    /// Seconds from the file's start.
    Seconds(f64),
    /// Milliseconds since 1970 (the per-track files; the particles file's
    /// local time read as if it were UTC).
    UnixMs(i64),
    /// Only the frame number is known.
    Frame,
}

/// One particle read: world position (metres) and orientation (radians)
/// of a robot at a time.
#[derive(Debug, Clone, Copy)]
pub(super) struct Sample {
    pub(super) robot: u32,
    pub(super) frame: Option<u64>,
    pub(super) clock: Clock,
    pub(super) x: f64,
    pub(super) y: f64,
    pub(super) orientation: f64,
}

/// One file parsed into samples.
pub(super) struct Parsed {
    pub(super) path: PathBuf,
    pub(super) format: &'static str,
    pub(super) samples: Vec<Sample>,
    pub(super) lines: usize,
    pub(super) frames: usize,
    pub(super) skipped: Vec<(PathBuf, usize, String)>,
    pub(super) ignored: BTreeMap<String, usize>,
}

/// One file being read: its layout's reader (`nmea`, `tracks_2010`,
/// `particles_2022`) fills in what it reads.
pub(super) struct Parser<'a> {
    pub(super) options: &'a SwisTrackOptions,
    pub(super) read: Parsed,
}

impl<'a> Parser<'a> {
    pub(super) fn new(path: &Path, options: &'a SwisTrackOptions) -> Self {
        Parser {
            options,
            read: Parsed {
                path: path.into(),
                format: "",
                samples: vec![],
                lines: 0,
                frames: 0,
                skipped: vec![],
                ignored: BTreeMap::new(),
            },
        }
    }

    /// Columns `from..` of a row as numbers; a column that is not one is a
    /// bad line (named by its place in `columns`), and `None`.
    pub(super) fn numbers(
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

    /// A malformed line: fatal, or noted and skipped.
    pub(super) fn bad_line(&mut self, line: usize, reason: String) -> Result<(), ImportError> {
        if self.options.skip_bad_lines {
            self.read
                .skipped
                .push((self.read.path.clone(), line, reason));
            Ok(())
        } else {
            Err(ImportError::Line {
                path: self.read.path.clone(),
                line,
                reason,
            })
        }
    }

    /// A world position and orientation as a sample (units applied).
    pub(super) fn sample(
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

    /// The NMEA sentences of a file, as parsed, with their line numbers;
    /// its lines counted. Take each through [`Parser::sentence`], in order.
    pub(super) fn sentences(
        &mut self,
        text: &str,
    ) -> Vec<(usize, Result<nmea::Sentence, nmea::NmeaError>)> {
        let parsed: Vec<_> = text
            .lines()
            .enumerate()
            .map(|(n, raw)| (n + 1, raw.trim()))
            .filter(|(_, line)| !line.is_empty())
            .map(|(line_no, line)| {
                (
                    line_no,
                    nmea::Sentence::parse(line, nmea::ChecksumPolicy::Optional),
                )
            })
            .collect();
        self.read.lines += parsed.len();
        parsed
    }

    /// A line of [`Parser::sentences`]: its sentence, or (not one) a bad line.
    pub(super) fn sentence(
        &mut self,
        line_no: usize,
        parsed: Result<nmea::Sentence, nmea::NmeaError>,
    ) -> Result<Option<nmea::Sentence>, ImportError> {
        match parsed {
            Ok(s) => Ok(Some(s)),
            Err(e) => self.bad_line(line_no, e.to_string()).map(|()| None),
        }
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
    pub(super) fn tab_rows<'t>(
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
            self.read.lines += 1;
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
}
