//! Static-blob suppression: a blob that stays put while robots pass is
//! floor (a reflection of a lamp or of the metal walls on the floor, a
//! spot of paint), not a robot's LED.
//!
//! Learned per camera over the first seconds of a session: a blob seen
//! within a pixel or two of one place in nearly every frame for at least a
//! second becomes a floor spot; after the learning time the spots are
//! fixed. A background frame (the floor without robots), when one is
//! given, makes every blob in it a floor spot from the start. The pairing
//! (`pair::pair_leds_known`) takes a blob on a floor spot only where a
//! robot is predicted, or with a partner that is floor too (a robot that
//! stood still from the start).

use crate::detect::{Blob, LedColour};

/// How floor spots are learned.
#[derive(Debug, Clone, PartialEq)]
pub struct StaticBlobConfig {
    /// Seconds from the session's first frame in which spots are learned;
    /// 0: none are (only a background frame's).
    pub learn_s: f64,
    /// A blob within this of a spot is on it, pixels.
    pub still_px: f64,
    /// A spot seen this long is floor, seconds...
    pub min_still_s: f64,
    /// ...if it was seen in at least this share of the frames since it
    /// first was.
    pub min_presence: f64,
}

impl Default for StaticBlobConfig {
    fn default() -> Self {
        StaticBlobConfig {
            learn_s: 5.0,
            still_px: 2.0,
            min_still_s: 1.0,
            min_presence: 0.9,
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
struct Spot {
    colour: LedColour,
    x: f64,
    y: f64,
    first_t: f64,
    /// Frames seen, and frames since it first was (both counting the first).
    seen: u32,
    frames: u32,
    floor: bool,
}

/// One camera's floor spots.
#[derive(Debug, Clone, PartialEq)]
pub struct StaticBlobs {
    config: StaticBlobConfig,
    spots: Vec<Spot>,
    /// The time of the first frame observed.
    start_t: Option<f64>,
}

impl StaticBlobs {
    /// No spots yet; they are learned from the frames observed.
    pub fn new(config: StaticBlobConfig) -> Self {
        StaticBlobs {
            config,
            spots: Vec::new(),
            start_t: None,
        }
    }

    /// Every blob of a background frame (the floor without robots) is a
    /// floor spot; more are learned from the frames observed.
    pub fn with_background(config: StaticBlobConfig, background: &[Blob]) -> Self {
        let mut blobs = StaticBlobs::new(config);
        blobs.spots = background
            .iter()
            .map(|b| Spot {
                colour: b.colour,
                x: b.x,
                y: b.y,
                first_t: f64::NEG_INFINITY,
                seen: 1,
                frames: 1,
                floor: true,
            })
            .collect();
        blobs
    }

    /// The floor spots' image positions and colours.
    pub fn floor_spots(&self) -> Vec<(LedColour, f64, f64)> {
        self.spots
            .iter()
            .filter(|s| s.floor)
            .map(|s| (s.colour, s.x, s.y))
            .collect()
    }

    fn on_spot(&self, spot: &Spot, blob: &Blob) -> bool {
        spot.colour == blob.colour
            && (spot.x - blob.x).hypot(spot.y - blob.y) <= self.config.still_px
    }

    /// The frame at `t` (seconds) with these blobs: which of them lie on a
    /// floor spot (one flag per blob). While learning, the frame's blobs
    /// teach the spots first.
    pub fn observe(&mut self, t: f64, blobs: &[Blob]) -> Vec<bool> {
        let start = *self.start_t.get_or_insert(t);
        if t - start < self.config.learn_s {
            self.learn(t, blobs);
        } else if self.spots.iter().any(|s| !s.floor) {
            // Learning is over: only the floor is kept.
            self.spots.retain(|s| s.floor);
        }
        blobs
            .iter()
            .map(|b| self.spots.iter().any(|s| s.floor && self.on_spot(s, b)))
            .collect()
    }

    fn learn(&mut self, t: f64, blobs: &[Blob]) {
        let mut seen = vec![false; self.spots.len()];
        for b in blobs {
            match (0..self.spots.len()).find(|&k| self.on_spot(&self.spots[k], b)) {
                Some(k) => seen[k] = true,
                None => {
                    self.spots.push(Spot {
                        colour: b.colour,
                        x: b.x,
                        y: b.y,
                        first_t: t,
                        seen: 0,
                        frames: 0,
                        floor: false,
                    });
                    seen.push(true);
                }
            }
        }
        let config = &self.config;
        for (spot, seen) in self.spots.iter_mut().zip(seen) {
            if spot.first_t == f64::NEG_INFINITY {
                continue; // the background's
            }
            spot.frames += 1;
            spot.seen += u32::from(seen);
            let presence = f64::from(spot.seen) / f64::from(spot.frames);
            spot.floor = presence >= config.min_presence && t - spot.first_t >= config.min_still_s;
        }
        // A spot that a moving LED made is not seen again.
        let min_presence = config.min_presence;
        self.spots
            .retain(|s| f64::from(s.seen) / f64::from(s.frames.max(1)) >= min_presence || s.floor);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn blob(colour: LedColour, x: f64, y: f64) -> Blob {
        Blob {
            colour,
            x,
            y,
            area: 9,
            compactness: 1.0,
            intensity: 500.0,
        }
    }

    #[test]
    fn a_blob_that_stays_put_is_floor_and_one_that_moves_is_not() {
        let mut spots = StaticBlobs::new(StaticBlobConfig::default());
        let mut last = Vec::new();
        for f in 0..60 {
            let t = f as f64 * 0.1;
            // A spot jittering by a few tenths of a pixel; an LED moving 5 px a frame.
            let jitter = 0.3 * ((f % 3) as f64 - 1.0);
            let blobs = [
                blob(LedColour::Red, 100.0 + jitter, 50.0),
                blob(LedColour::Red, 20.0 + 5.0 * f as f64, 60.0),
            ];
            last = spots.observe(t, &blobs);
            if f < 10 {
                assert_eq!(last, [false, false], "frame {f}: not yet a second");
            }
        }
        assert_eq!(last, [true, false]);
        assert_eq!(spots.floor_spots().len(), 1);
        // After learning, a green blob on the red spot is not floor.
        assert_eq!(
            spots.observe(7.0, &[blob(LedColour::Green, 100.0, 50.0)]),
            [false]
        );
    }

    #[test]
    fn nothing_is_learned_without_a_learning_time_but_a_background_counts() {
        let config = StaticBlobConfig {
            learn_s: 0.0,
            ..Default::default()
        };
        let mut spots = StaticBlobs::with_background(config, &[blob(LedColour::Red, 10.0, 10.0)]);
        for f in 0..30 {
            let blobs = [
                blob(LedColour::Red, 10.5, 10.0),
                blob(LedColour::Green, 40.0, 40.0),
            ];
            assert_eq!(spots.observe(f as f64 * 0.1, &blobs), [true, false]);
        }
    }
}
