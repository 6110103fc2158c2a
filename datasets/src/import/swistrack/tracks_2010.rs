//! The lab's per-track files (2009-2010, `ComponentOutputFile`): one
//! tab-separated file per track, `PREFIX_%08d.txt`, the frame's timestamp
//! in milliseconds since 1970 last (`-1` where it was invalid).

use std::path::Path;

use super::parser::{Clock, Parser};
use super::ImportError;

impl Parser<'_> {
    /// Reads a per-track file: its robot is the track id of its name (or
    /// the option's robot).
    pub(super) fn tracks_2010(&mut self, text: &str) -> Result<(), ImportError> {
        self.read.format = "swistrack-tracks-2010";
        const COLUMNS: &str = "frame number, x (image), y (image), x (world), y (world), area, orientation, compactness, timestamp (ms)";
        let robot = self
            .options
            .robot
            .or_else(|| track_number(&self.read.path))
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
            self.read.frames += 1;
            match self.sample(robot, Some(frame), clock, v[3], v[4], v[6]) {
                Ok(s) => self.read.samples.push(s),
                Err(reason) => self.bad_line(line_no, reason)?,
            }
        }
        Ok(())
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
