//! The current particles file (2022, `ComponentOutputParticlesToFile`):
//! one tab-separated `particles.csv`, ISO 8601 local times, no particle ids.

use chrono::NaiveDateTime;

use super::identities::assign_identities;
use super::parser::{Clock, Parser};
use super::ImportError;

impl Parser<'_> {
    /// Reads a particles file; robots by assignment frame to frame.
    pub(super) fn particles_2022(&mut self, text: &str) -> Result<(), ImportError> {
        self.read.format = "swistrack-particles-2022";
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
                self.read.frames += 1;
                last_frame = Some(frame);
            }
            let ms = time.and_utc().timestamp_millis();
            match self.sample(0, Some(frame), Clock::UnixMs(ms), v[2], v[3], v[5]) {
                Ok(s) => self.read.samples.push(s),
                Err(reason) => self.bad_line(line_no, reason)?,
            }
        }
        assign_identities(&mut self.read.samples, self.options.match_distance_m);
        Ok(())
    }
}
