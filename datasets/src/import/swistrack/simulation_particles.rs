//! SwisTrack's simulation particle files: what its `SimulationParticles`
//! input component replays instead of a camera (`SimulationParticles.cpp`
//! reads them). NMEA sentences, one frame from `$STEP_START` to
//! `$STEP_STOP` with its `$FRAMENUMBER,n`, and per particle
//! `$PARTICLE,id,x_image,y_image,orientation,x_world,y_world`: six fields,
//! the orientation before the world position (the output log's eight have
//! it after the area). The example SwisTrack ships
//! (`Examples/ParticleSimulation/Particles.txt`) is of the reader's earlier
//! version: four fields `id,x,y,orientation` (the simulated positions, in
//! the file's world unit), frames closed by `$ENDFRAME`; both are read.
//! Times are frame numbers divided by the frame rate, from the first frame.

use super::parser::{Clock, Parser};
use super::ImportError;

/// The six fields of the current layout, as errors name them.
const FIELDS: &str = "id,x_image,y_image,orientation,x_world,y_world";
/// The four of the earlier one.
const OLD_FIELDS: &str = "id,x,y,orientation";

/// Whether an NMEA file is a simulation particle file rather than an
/// output log: its first `$PARTICLE` has six fields, or its first frame
/// ends with `$ENDFRAME` (which SwisTrack's output never sends). Decided
/// by the first frame.
pub(super) fn is_simulation_particles(text: &str) -> bool {
    let mut frame_numbers = 0;
    for line in text.lines().map(str::trim) {
        let Ok(s) = nmea::Sentence::parse(line, nmea::ChecksumPolicy::Optional) else {
            continue;
        };
        match s.name.as_str() {
            "ENDFRAME" => return true,
            "PARTICLE" if s.fields.len() == 6 => return true,
            "STEP_STOP" => return false,
            "FRAMENUMBER" if frame_numbers > 0 => return false,
            "FRAMENUMBER" => frame_numbers += 1,
            _ => {}
        }
    }
    false
}

/// A frame being read: from its `$STEP_START` on.
struct Frame {
    /// The line of its `$STEP_START`.
    line: usize,
    /// Its number, once its `$FRAMENUMBER` is read.
    number: Option<u64>,
    /// Its particles, kept when it ends: a frame is whole only then.
    particles: Vec<Particle>,
}

/// A particle read, in the file's units.
struct Particle {
    line: usize,
    robot: u32,
    x: f64,
    y: f64,
    orientation: f64,
}

impl Parser<'_> {
    /// Reads a simulation particle file: frame by frame, each particle's
    /// world position and orientation.
    pub(super) fn simulation_particles(&mut self, text: &str) -> Result<(), ImportError> {
        self.read.format = "swistrack-simulation-particles";
        let mut frame: Option<Frame> = None;
        // Field count of the file's first particle: 6 or 4.
        let mut width: Option<usize> = None;
        // The particles of ended frames, with their frame numbers.
        let mut kept: Vec<(u64, Particle)> = Vec::new();
        for (line_no, parsed) in self.sentences(text) {
            let Some(sentence) = self.sentence(line_no, parsed)? else {
                continue;
            };
            match sentence.name.as_str() {
                "STEP_START" => {
                    if let Some(open) = frame.take() {
                        self.unended_frame(&open, &format!("line {line_no}'s $STEP_START"))?;
                    }
                    frame = Some(Frame {
                        line: line_no,
                        number: None,
                        particles: Vec::new(),
                    });
                }
                "STEP_STOP" | "ENDFRAME" => match frame.take() {
                    Some(done) => {
                        if let Some(number) = done.number {
                            self.read.frames += 1;
                            kept.extend(done.particles.into_iter().map(|p| (number, p)));
                        } else if !done.particles.is_empty() {
                            self.bad_line(
                                done.line,
                                format!(
                                    "this frame has no $FRAMENUMBER before its ${}: its {} particle(s) are not imported",
                                    sentence.name,
                                    done.particles.len()
                                ),
                            )?;
                        }
                    }
                    None => self.bad_line(
                        line_no,
                        format!("${} without a $STEP_START before it", sentence.name),
                    )?,
                },
                "FRAMENUMBER" => {
                    let number = match sentence.field::<u64>(0, "frame number") {
                        Ok(f) => f,
                        Err(e) => {
                            self.bad_line(line_no, e.to_string())?;
                            continue;
                        }
                    };
                    match frame.as_mut() {
                        Some(open) => open.number = Some(number),
                        None => self.bad_line(
                            line_no,
                            "FRAMENUMBER outside a frame ($STEP_START ... $STEP_STOP)".into(),
                        )?,
                    }
                }
                "PARTICLE" => {
                    let Some(open) = frame.as_mut() else {
                        self.bad_line(
                            line_no,
                            "PARTICLE outside a frame ($STEP_START ... $STEP_STOP)".into(),
                        )?;
                        continue;
                    };
                    let n = sentence.fields.len();
                    let expected = *width.get_or_insert(if n == 4 { 4 } else { 6 });
                    match particle(&sentence, expected) {
                        Ok((robot, x, y, orientation)) => open.particles.push(Particle {
                            line: line_no,
                            robot,
                            x,
                            y,
                            orientation,
                        }),
                        Err(reason) => self.bad_line(line_no, reason)?,
                    }
                }
                other => *self.read.ignored.entry(other.to_string()).or_insert(0) += 1,
            }
        }
        if let Some(open) = frame {
            self.unended_frame(&open, "the end of the file")?;
        }
        // SwisTrack replays frames by number: the first is at time 0.
        let first = kept.iter().map(|(number, _)| *number).min().unwrap_or(0);
        for (number, p) in kept {
            let t = (number - first) as f64 / self.options.frame_rate_hz;
            match self.sample(
                p.robot,
                Some(number),
                Clock::Seconds(t),
                p.x,
                p.y,
                p.orientation,
            ) {
                Ok(s) => self.read.samples.push(s),
                Err(reason) => self.bad_line(p.line, reason)?,
            }
        }
        Ok(())
    }

    /// A frame that never ended, cut off by `by`: it may be incomplete, so
    /// none of its particles are kept.
    fn unended_frame(&mut self, open: &Frame, by: &str) -> Result<(), ImportError> {
        let number = open
            .number
            .map_or_else(|| "no frame number".to_string(), |f| format!("frame {f}"));
        self.bad_line(
            open.line,
            format!(
                "this frame ({number}) has no $STEP_STOP before {by}, so it may be incomplete: its {} particle(s) are not imported",
                open.particles.len()
            ),
        )
    }
}

/// One `$PARTICLE` of a file whose particles have `width` fields: robot,
/// world x, y (file units) and orientation.
fn particle(s: &nmea::Sentence, width: usize) -> Result<(u32, f64, f64, f64), String> {
    let fields = if width == 4 { OLD_FIELDS } else { FIELDS };
    if s.fields.len() != width {
        return Err(format!(
            "PARTICLE has {} fields; this file's particles have {width} ({fields})",
            s.fields.len()
        ));
    }
    let e = |e: nmea::NmeaError| e.to_string();
    let robot: u32 = s.field(0, "id").map_err(e)?;
    if width == 4 {
        Ok((
            robot,
            s.field(1, "x").map_err(e)?,
            s.field(2, "y").map_err(e)?,
            s.field(3, "orientation").map_err(e)?,
        ))
    } else {
        // The image position is checked as a number, not used: the world
        // position is the run's.
        s.field::<f64>(1, "x_image").map_err(e)?;
        s.field::<f64>(2, "y_image").map_err(e)?;
        Ok((
            robot,
            s.field(4, "x_world").map_err(e)?,
            s.field(5, "y_world").map_err(e)?,
            s.field(3, "orientation").map_err(e)?,
        ))
    }
}
