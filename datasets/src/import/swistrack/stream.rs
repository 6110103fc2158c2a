//! SwisTrack's NMEA stream as it arrives (its TCP server's output, read
//! live): bytes cut into sentences by `nmea`'s decoder, sentences into the
//! steps of SwisTrack's core, each step a frame. The `$PARTICLE` fields
//! are read here for the NMEA log's importer too (`nmea_log.rs`), so both
//! layouts are told apart and read in one place.

use std::collections::VecDeque;

use super::NmeaLayout;

/// One `$PARTICLE` sentence as SwisTrack sent it, in its own units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NmeaParticle {
    /// The particle's id (a robot's, when SwisTrack identified them).
    pub id: u32,
    /// Image position, pixels (`None` in the 4-field layout, which has none,
    /// or where the sentence's are not numbers).
    pub image: Option<(f64, f64)>,
    /// World position, in SwisTrack's world units (its calibration's).
    pub world: (f64, f64),
    /// Area, pixels (`None` in the 4-field layout).
    pub area: Option<f64>,
    /// SwisTrack's orientation: the image angle (y down), radians unless
    /// the instance was set up for degrees.
    pub orientation: f64,
    /// Compactness (`None` in the 4-field layout).
    pub compactness: Option<f64>,
}

impl NmeaLayout {
    /// The layout a `$PARTICLE` sentence is in, from its field count: 8
    /// ([`NmeaLayout::Current`]) or 4 ([`NmeaLayout::Old`]).
    pub fn of_particle(sentence: &nmea::Sentence) -> Result<NmeaLayout, String> {
        match sentence.fields.len() {
            8 => Ok(NmeaLayout::Current),
            4 => Ok(NmeaLayout::Old),
            n => Err(format!(
                "PARTICLE has {n} fields; expected 8 (id,x_img,y_img,x_world,y_world,area,orientation,compactness) or 4 (id,x,y,alpha)"
            )),
        }
    }
}

impl NmeaParticle {
    /// Reads a `$PARTICLE` sentence in `layout` ([`NmeaLayout::Auto`]: the
    /// one its field count says); the error names the field. The id, the
    /// world position and the orientation must be numbers; the image
    /// values are `None` where they are not.
    pub fn parse(sentence: &nmea::Sentence, layout: NmeaLayout) -> Result<Self, String> {
        let layout = match layout {
            NmeaLayout::Auto => NmeaLayout::of_particle(sentence)?,
            known => known,
        };
        let expected = if layout == NmeaLayout::Old { 4 } else { 8 };
        if sentence.fields.len() != expected {
            return Err(format!(
                "PARTICLE has {} fields; this log's layout has {expected}",
                sentence.fields.len()
            ));
        }
        let number =
            |i: usize, what: &str| sentence.field::<f64>(i, what).map_err(|e| e.to_string());
        let id: u32 = sentence.field(0, "id").map_err(|e| e.to_string())?;
        Ok(match layout {
            NmeaLayout::Old => NmeaParticle {
                id,
                image: None,
                world: (number(1, "x")?, number(2, "y")?),
                area: None,
                orientation: number(3, "alpha")?,
                compactness: None,
            },
            _ => {
                // The image values are read where they are numbers (a
                // Windows SwisTrack prints a NaN as `-1.#IND00`); what a
                // pose needs, strictly.
                let lenient = |i: usize| number(i, "").ok();
                NmeaParticle {
                    id,
                    image: lenient(1).zip(lenient(2)),
                    world: (number(3, "x_world")?, number(4, "y_world")?),
                    area: lenient(5),
                    orientation: number(6, "orientation")?,
                    compactness: lenient(7),
                }
            }
        })
    }
}

/// One step of SwisTrack's core: a frame's number and its particles.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct NmeaStep {
    /// Its `$FRAMENUMBER` (`None`: the step had none).
    pub frame: Option<u64>,
    /// Its `$PARTICLE`s, in the order sent.
    pub particles: Vec<NmeaParticle>,
}

/// SwisTrack's NMEA stream read as it arrives, step by step.
///
/// Feed it bytes with [`NmeaStepReader::push`] (they need not end on a
/// line) and take whole steps with [`NmeaStepReader::next_step`]. A step
/// is whole at its `$STEP_STOP` (as SwisTrack's own clients frame it). A
/// stream without `$STEP_START` (an older SwisTrack, or only the output
/// component's sentences) is framed by `$FRAMENUMBER`: a frame is whole
/// when the next one starts. The first `$PARTICLE` fixes the layout when
/// it is [`NmeaLayout::Auto`]. What cannot be read (a corrupted sentence,
/// a particle with a bad field or outside a step) is counted, its last
/// reason kept, and left out: the step goes on without it. Other
/// sentences (`$START`, `$TRIGGER_START`, ...) are ignored.
///
/// ```
/// use datasets::import::{NmeaLayout, NmeaStepReader};
/// let mut reader = NmeaStepReader::new(NmeaLayout::Auto);
/// reader.push(b"$STEP_START\r\n$FRAMENUMBER,7\r\n");
/// assert!(reader.next_step().is_none()); // not whole yet
/// reader.push(b"$PARTICLE,3,1.0,2.0,0.5\r\n$STEP_STOP\r\n");
/// let step = reader.next_step().unwrap();
/// assert_eq!(step.frame, Some(7));
/// assert_eq!(step.particles[0].world, (1.0, 2.0));
/// assert_eq!(reader.layout(), NmeaLayout::Old);
/// ```
#[derive(Debug)]
pub struct NmeaStepReader {
    decoder: nmea::Decoder,
    layout: NmeaLayout,
    /// A `$STEP_START` was seen: steps frame the stream from then on.
    framed: bool,
    /// The step under way.
    step: Option<NmeaStep>,
    ready: VecDeque<NmeaStep>,
    bad: usize,
    last_bad: Option<String>,
}

impl NmeaStepReader {
    /// A reader of `layout`'s particles.
    pub fn new(layout: NmeaLayout) -> Self {
        NmeaStepReader {
            decoder: nmea::Decoder::new(nmea::ChecksumPolicy::Optional),
            layout,
            framed: false,
            step: None,
            ready: VecDeque::new(),
            bad: 0,
            last_bad: None,
        }
    }

    /// Bytes as they arrived.
    pub fn push(&mut self, bytes: &[u8]) {
        self.decoder.push(bytes);
        while let Some(frame) = self.decoder.next_frame() {
            match frame {
                nmea::Frame::Sentence(s) => self.sentence(s),
                nmea::Frame::Invalid { line, error } => self.bad(format!("'{line}': {error}")),
                nmea::Frame::Skipped { .. } => {}
            }
        }
    }

    /// The oldest whole step not yet taken.
    pub fn next_step(&mut self) -> Option<NmeaStep> {
        self.ready.pop_front()
    }

    /// The particles' layout: as given, or as the first particle fixed it.
    pub fn layout(&self) -> NmeaLayout {
        self.layout
    }

    /// Sentences and particles left out so far.
    pub fn bad_sentences(&self) -> usize {
        self.bad
    }

    /// Why the last one was left out.
    pub fn last_bad(&self) -> Option<&str> {
        self.last_bad.as_deref()
    }

    fn bad(&mut self, reason: String) {
        self.bad += 1;
        self.last_bad = Some(reason);
    }

    fn sentence(&mut self, s: nmea::Sentence) {
        match s.name.as_str() {
            "STEP_START" => {
                if let Some(cut) = self.step.take() {
                    if self.framed {
                        // Cut off by a new step, it may be incomplete: not sent on.
                        self.bad("a step without $STEP_STOP before the next $STEP_START".into());
                    } else {
                        // An unframed frame is whole when the next one starts.
                        self.ready.push_back(cut);
                    }
                }
                self.framed = true;
                self.step = Some(NmeaStep::default());
            }
            "STEP_STOP" if self.framed => match self.step.take() {
                Some(step) => self.ready.push_back(step),
                None => self.bad("$STEP_STOP without a $STEP_START before it".into()),
            },
            "FRAMENUMBER" => {
                let frame = match s.field::<u64>(0, "frame number") {
                    Ok(f) => f,
                    Err(e) => return self.bad(e.to_string()),
                };
                if self.framed {
                    match self.step.as_mut() {
                        Some(step) => step.frame = Some(frame),
                        None => self
                            .bad("FRAMENUMBER outside a step ($STEP_START ... $STEP_STOP)".into()),
                    }
                } else {
                    if let Some(done) = self.step.take() {
                        self.ready.push_back(done);
                    }
                    self.step = Some(NmeaStep {
                        frame: Some(frame),
                        particles: Vec::new(),
                    });
                }
            }
            "PARTICLE" => {
                if self.step.is_none() {
                    return self.bad(if self.framed {
                        "PARTICLE outside a step ($STEP_START ... $STEP_STOP)".into()
                    } else {
                        "PARTICLE before any FRAMENUMBER".into()
                    });
                }
                if self.layout == NmeaLayout::Auto {
                    match NmeaLayout::of_particle(&s) {
                        Ok(layout) => self.layout = layout,
                        Err(reason) => return self.bad(reason),
                    }
                }
                match NmeaParticle::parse(&s, self.layout) {
                    Ok(p) => self.step.as_mut().expect("checked above").particles.push(p),
                    Err(reason) => self.bad(reason),
                }
            }
            _ => {}
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn line(name: &str, fields: &[&str]) -> String {
        nmea::Sentence::new(name, fields.iter().copied()).encode()
    }

    #[test]
    fn steps_come_whole_and_in_order_whatever_the_chunks() {
        let mut text = line("START", &["Thu Dec 17 14:26:18 2026"]);
        for f in 0..3u64 {
            text += &line("STEP_START", &[]);
            text += &line("FRAMENUMBER", &[&f.to_string()]);
            let x = format!("{}.5", f);
            text += &line(
                "PARTICLE",
                &["4", "10", "20", &x, "1.25", "30", "0.1", "0.9"],
            );
            text += &line("STEP_STOP", &[]);
        }
        // Byte by byte: the same steps as all at once.
        let mut reader = NmeaStepReader::new(NmeaLayout::Auto);
        for b in text.as_bytes() {
            reader.push(std::slice::from_ref(b));
        }
        let steps: Vec<NmeaStep> = std::iter::from_fn(|| reader.next_step()).collect();
        assert_eq!(steps.len(), 3);
        for (f, step) in steps.iter().enumerate() {
            assert_eq!(step.frame, Some(f as u64));
            assert_eq!(step.particles.len(), 1);
            let p = step.particles[0];
            assert_eq!(
                (p.id, p.image, p.world),
                (4, Some((10.0, 20.0)), (f as f64 + 0.5, 1.25))
            );
            assert_eq!(
                (p.area, p.orientation, p.compactness),
                (Some(30.0), 0.1, Some(0.9))
            );
        }
        assert_eq!(reader.layout(), NmeaLayout::Current);
        assert_eq!(reader.bad_sentences(), 0);
    }

    #[test]
    fn an_unframed_stream_is_framed_by_its_frame_numbers() {
        let mut text = String::new();
        for f in 5..8u64 {
            text += &line("FRAMENUMBER", &[&f.to_string()]);
            text += &line("PARTICLE", &["1", "2.0", "3.0", "0.0"]);
        }
        let mut reader = NmeaStepReader::new(NmeaLayout::Auto);
        reader.push(text.as_bytes());
        let frames: Vec<Option<u64>> = std::iter::from_fn(|| reader.next_step())
            .map(|s| s.frame)
            .collect();
        // The last frame is whole only when the next one starts.
        assert_eq!(frames, [Some(5), Some(6)]);
    }

    #[test]
    fn what_cannot_be_read_is_counted_and_left_out() {
        let mut text = line("STEP_START", &[]);
        text += &line("FRAMENUMBER", &["1"]);
        text += "$PARTICLE,1,2,3,4*00\r\n"; // a wrong checksum
        text += &line("PARTICLE", &["1", "x", "3", "4"]);
        text += &line("PARTICLE", &["2", "5", "6", "0"]);
        text += &line("STEP_STOP", &[]);
        let mut reader = NmeaStepReader::new(NmeaLayout::Auto);
        reader.push(text.as_bytes());
        let step = reader.next_step().unwrap();
        assert_eq!(step.particles.len(), 1);
        assert_eq!(step.particles[0].id, 2);
        assert_eq!(reader.bad_sentences(), 2);
        assert!(
            reader.last_bad().unwrap().contains("'x'"),
            "{:?}",
            reader.last_bad()
        );
    }
}
