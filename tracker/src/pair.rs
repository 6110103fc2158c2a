//! Red and green blobs paired into robots: the one-to-one assignment of
//! least total distance within the limits (SwisTrack's greedy matching let
//! one green blob serve two red ones).

use datasets::optimal_assignment;

use crate::detect::{Blob, LedColour};

/// A red and a green blob taken as one robot's marker.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LedPair {
    /// The red LED.
    pub red: Blob,
    /// The green LED.
    pub green: Blob,
}

impl LedPair {
    /// The marker's image position: the midpoint of the two LEDs, pixels.
    pub fn image_position(&self) -> (f64, f64) {
        (
            (self.red.x + self.green.x) / 2.0,
            (self.red.y + self.green.y) / 2.0,
        )
    }

    /// The image angle from the red LED to the green one, radians
    /// (atan2 with the image's y pointing down, as SwisTrack records it).
    pub fn image_angle(&self) -> f64 {
        (self.green.y - self.red.y).atan2(self.green.x - self.red.x)
    }

    /// Distance between the LEDs, pixels.
    pub fn separation_px(&self) -> f64 {
        (self.green.x - self.red.x).hypot(self.green.y - self.red.y)
    }
}

/// Pairs the red blobs of `blobs` with the green ones, no pair farther
/// apart than `max_separation_px`; blobs left without a partner (false
/// blobs, reflections, a robot whose other LED is hidden) are returned
/// apart.
pub fn pair_leds(blobs: &[Blob], max_separation_px: f64) -> (Vec<LedPair>, Vec<Blob>) {
    let red: Vec<&Blob> = blobs
        .iter()
        .filter(|b| b.colour == LedColour::Red)
        .collect();
    let green: Vec<&Blob> = blobs
        .iter()
        .filter(|b| b.colour == LedColour::Green)
        .collect();
    let distance = |r: usize, g: usize| (red[r].x - green[g].x).hypot(red[r].y - green[g].y);
    let assignment = optimal_assignment(red.len(), green.len(), &distance, max_separation_px);
    let mut pairs = Vec::new();
    let mut used = vec![false; green.len()];
    let mut alone = Vec::new();
    for (r, a) in assignment.iter().enumerate() {
        match a {
            Some(g) => {
                used[*g] = true;
                pairs.push(LedPair {
                    red: *red[r],
                    green: *green[*g],
                });
            }
            None => alone.push(*red[r]),
        }
    }
    alone.extend(
        green
            .iter()
            .zip(&used)
            .filter(|(_, u)| !**u)
            .map(|(g, _)| **g),
    );
    (pairs, alone)
}
