//! The NMEA log: SwisTrack's TCP stream saved to a file. Its core frames
//! every step (`SwisTrackCore.cpp`: `$STEP_START` before the step's
//! components run, `$STEP_STOP` after them), in which its output component
//! (`ComponentOutputParticles.cpp`) sends `$FRAMENUMBER,n` and the
//! `$PARTICLE`s; `tracker/PROTOCOL.md` has the stream and the source lines.
//! Older logs, and those holding only the output component's sentences,
//! have no `$STEP_START`: their frames are told by `$FRAMENUMBER` alone.

use super::parser::{Clock, Parser, Sample};
use super::stream::NmeaParticle;
use super::{ImportError, NmeaLayout};

/// A step of SwisTrack's core under way: its `$STEP_START` read, its
/// `$STEP_STOP` not yet.
struct Step {
    /// The line of its `$STEP_START`.
    line: usize,
    /// Its frame, once its `$FRAMENUMBER` is read.
    frame: Option<u64>,
    /// Its particles, kept when the step stops: a frame is whole only then.
    samples: Vec<Sample>,
}

impl Parser<'_> {
    /// Reads an NMEA log: framed by steps from its first `$STEP_START` on
    /// (a particle outside a step, or in one that never stops, is a bad
    /// line), by `$FRAMENUMBER` before that.
    pub(super) fn nmea(&mut self, text: &str) -> Result<(), ImportError> {
        self.read.format = "swistrack-nmea";
        let mut layout = self.options.layout;
        // The log's first frame, at time 0.
        let mut first: Option<u64> = None;
        // Unframed: the frame of the last $FRAMENUMBER.
        let mut current: Option<u64> = None;
        // Framed: the step under way.
        let mut framed = false;
        let mut step: Option<Step> = None;
        for (line_no, parsed) in self.sentences(text) {
            let Some(sentence) = self.sentence(line_no, parsed)? else {
                continue;
            };
            match sentence.name.as_str() {
                "STEP_START" => {
                    if let Some(unfinished) = step.take() {
                        self.unfinished_step(unfinished, &format!("line {line_no}'s $STEP_START"))?;
                    }
                    framed = true;
                    step = Some(Step {
                        line: line_no,
                        frame: None,
                        samples: Vec::new(),
                    });
                }
                "STEP_STOP" if framed => match step.take() {
                    Some(done) => {
                        if done.frame.is_some() {
                            self.read.frames += 1;
                        }
                        self.read.samples.extend(done.samples);
                    }
                    None => {
                        self.bad_line(line_no, "$STEP_STOP without a $STEP_START before it".into())?
                    }
                },
                "FRAMENUMBER" => {
                    let f = match sentence.field::<u64>(0, "frame number") {
                        Ok(f) => f,
                        Err(e) => {
                            self.bad_line(line_no, e.to_string())?;
                            continue;
                        }
                    };
                    let first = *first.get_or_insert(f);
                    if f < first {
                        self.bad_line(
                            line_no,
                            format!("frame {f} comes before the first frame {first}"),
                        )?;
                        continue;
                    }
                    if !framed {
                        current = Some(f);
                        self.read.frames += 1;
                    } else if let Some(step) = step.as_mut() {
                        step.frame = Some(f);
                    } else {
                        self.bad_line(
                            line_no,
                            "FRAMENUMBER outside a step ($STEP_START ... $STEP_STOP)".into(),
                        )?;
                    }
                }
                "PARTICLE" => {
                    let frame = match (framed, &step) {
                        (false, _) => current.ok_or("PARTICLE before any FRAMENUMBER"),
                        (true, None) => Err("PARTICLE outside a step ($STEP_START ... $STEP_STOP)"),
                        (true, Some(step)) => step
                            .frame
                            .ok_or("PARTICLE in a step without a valid FRAMENUMBER before it"),
                    };
                    let frame = match frame {
                        Ok(frame) => frame,
                        Err(reason) => {
                            self.bad_line(line_no, reason.into())?;
                            continue;
                        }
                    };
                    if layout == NmeaLayout::Auto {
                        layout = match NmeaLayout::of_particle(&sentence) {
                            Ok(layout) => layout,
                            Err(reason) => {
                                self.bad_line(line_no, reason)?;
                                continue;
                            }
                        };
                    }
                    // A frame was read, so the first one was.
                    let t = (frame - first.unwrap_or(frame)) as f64 / self.options.frame_rate_hz;
                    match self.particle(&sentence, layout, frame, t) {
                        Ok(sample) => match step.as_mut() {
                            Some(step) => step.samples.push(sample),
                            None => self.read.samples.push(sample),
                        },
                        Err(reason) => self.bad_line(line_no, reason)?,
                    }
                }
                other => *self.read.ignored.entry(other.to_string()).or_insert(0) += 1,
            }
        }
        if let Some(unfinished) = step {
            self.unfinished_step(unfinished, "the end of the log")?;
        }
        Ok(())
    }

    /// A step that never stopped, cut off by `by`: its frame may be
    /// incomplete, so none of its particles are kept.
    fn unfinished_step(&mut self, step: Step, by: &str) -> Result<(), ImportError> {
        let frame = step
            .frame
            .map_or_else(|| "no frame".to_string(), |f| format!("frame {f}"));
        self.bad_line(
            step.line,
            format!(
                "this step ({frame}) has no $STEP_STOP before {by}, so its frame may be incomplete: its {} particle(s) are not imported",
                step.samples.len()
            ),
        )
    }

    /// One `$PARTICLE` of `frame` (at `t` seconds) in `layout`.
    fn particle(
        &self,
        s: &nmea::Sentence,
        layout: NmeaLayout,
        frame: u64,
        t: f64,
    ) -> Result<Sample, String> {
        let p = NmeaParticle::parse(s, layout)?;
        self.sample(
            p.id,
            Some(frame),
            Clock::Seconds(t),
            p.world.0,
            p.world.1,
            p.orientation,
        )
    }
}
