//! Red and green blobs paired into robots: the one-to-one assignment of
//! least total cost within the limits (SwisTrack's greedy matching let
//! one green blob serve two red ones).
//!
//! [`pair_leds`] knows only the image: the cost is the pixel distance.
//! [`pair_leds_known`] uses what else is known of a calibrated camera
//! ([`PairingPrior`]): only pairs whose LEDs lie the LED spacing apart on
//! the marker plane (through the calibration, so that it holds at the
//! image border), costs that grow with the distance from the robots'
//! predicted markers ([`PredictedMarker`]) and most with a heading that
//! jumps against the prediction, and blobs known to be floor (a static
//! reflection, `reflections.rs`) taken only where a robot is predicted.

use std::f64::consts::PI;

use calib::tsai::TsaiCamera;
use datasets::optimal_assignment;

use crate::detect::{Blob, LedColour};
use crate::expected_accuracy::expected_sd_m;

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
    let (red, green) = by_colour(blobs);
    let distance = |r: usize, g: usize| {
        let (r, g) = (blobs[red[r]], blobs[green[g]]);
        (r.x - g.x).hypot(r.y - g.y)
    };
    let assignment = optimal_assignment(red.len(), green.len(), &distance, max_separation_px);
    assigned_pairs(blobs, &red, &green, &assignment)
}

/// The indices of the red blobs and of the green ones.
fn by_colour(blobs: &[Blob]) -> (Vec<usize>, Vec<usize>) {
    let of = |colour| {
        (0..blobs.len())
            .filter(|&i| blobs[i].colour == colour)
            .collect()
    };
    (of(LedColour::Red), of(LedColour::Green))
}

/// The pairs of an assignment of red (rows) to green (columns), and the
/// blobs left alone: red ones first, then green ones, each in their order.
fn assigned_pairs(
    blobs: &[Blob],
    red: &[usize],
    green: &[usize],
    assignment: &[Option<usize>],
) -> (Vec<LedPair>, Vec<Blob>) {
    let mut pairs = Vec::new();
    let mut used = vec![false; green.len()];
    let mut alone = Vec::new();
    for (r, a) in assignment.iter().enumerate() {
        match a {
            Some(g) => {
                used[*g] = true;
                pairs.push(LedPair {
                    red: blobs[red[r]],
                    green: blobs[green[*g]],
                });
            }
            None => alone.push(blobs[red[r]]),
        }
    }
    alone.extend(
        green
            .iter()
            .zip(&used)
            .filter(|(_, u)| !**u)
            .map(|(&g, _)| blobs[g]),
    );
    (pairs, alone)
}

/// Where a robot's marker is expected in this frame: its track's
/// constant-velocity prediction (`IdentityTracker::predict`), in world
/// coordinates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PredictedMarker {
    /// World position, metres.
    pub x: f64,
    /// World position, metres.
    pub y: f64,
    /// World heading, radians.
    pub heading: f64,
}

/// What is known of a calibrated camera's markers beyond its blobs.
#[derive(Debug, Clone, Copy)]
pub struct PairingPrior<'a> {
    /// The camera's calibration.
    pub camera: &'a TsaiCamera,
    /// The LEDs' height above the floor, metres.
    pub marker_height_m: f64,
    /// The red-green LED distance, metres (`led_spacing_m`).
    pub led_spacing_m: f64,
    /// The robots' markers expected in this frame.
    pub predictions: &'a [PredictedMarker],
}

/// A pair's length on the marker plane may differ from the LED spacing by
/// the spacing times this, per metre of the position error expected there
/// ([`expected_sd_m`]): a radial error `e` at radius `r` stretches short
/// lengths by about `3 e / r`, 20 % at the lab's corners (8 cm at 1.2 m);
/// twice that at the corner is 5 per metre of error. One pixel's footprint
/// more covers the centroids' noise.
pub const SPACING_TOLERANCE_PER_M: f64 = 5.0;

/// A prediction farther than this from a pair's midpoint says nothing of
/// it, metres (the identity tracker's gate: a robot moves 1-3 cm a frame).
pub const PREDICTION_REACH_M: f64 = 0.15;

/// The scales of the prediction's cost: a pair this far from the predicted
/// marker, metres, or turned this far from its heading, radians, costs one
/// spacing tolerance more. A robot turns a few degrees a frame; a
/// reflection taken for one LED turns the marker by tens of degrees.
const PREDICTION_POSITION_SCALE_M: f64 = 0.02;
const PREDICTION_HEADING_SCALE_RAD: f64 = 20.0 * PI / 180.0;

/// The cost of a pair no robot is predicted near (a robot entering the
/// view, or the first frames).
const UNPREDICTED_COST: f64 = 1.0;

/// A blob known to be floor is taken only for a pair that lies this close
/// to a predicted marker in the prediction's costs (within 2 cm and 20
/// degrees of a robot: one and one).
const FLOOR_BLOB_CONFIRMATION: f64 = 2.0;

/// The costs are bounded well below this (it is the assignment's gate).
const COST_GATE: f64 = 1000.0;

/// The world distance (metres) that the LED spacing may be off by for a
/// pair seen at image point `at`, and the pair's length on the plane (or
/// `None` if an LED does not map onto it).
fn spacing_tolerance_m(prior: &PairingPrior, at: (f64, f64)) -> Option<f64> {
    let camera = prior.camera;
    let z = prior.marker_height_m;
    let a = camera.image_to_world(at.0, at.1, z)?;
    let b = camera.image_to_world(at.0 + 1.0, at.1, z)?;
    let pixel_m = (a.0 - b.0).hypot(a.1 - b.1);
    Some(SPACING_TOLERANCE_PER_M * expected_sd_m(camera, at) * prior.led_spacing_m + pixel_m)
}

/// The prediction's cost of a marker at (x, y) heading `heading`: the
/// best of the predictions within reach, `None` if none is.
fn prediction_cost(predictions: &[PredictedMarker], x: f64, y: f64, heading: f64) -> Option<f64> {
    predictions
        .iter()
        .filter_map(|p| {
            let d = (p.x - x).hypot(p.y - y);
            (d <= PREDICTION_REACH_M).then(|| {
                let turn = (heading - p.heading + PI).rem_euclid(2.0 * PI) - PI;
                (d / PREDICTION_POSITION_SCALE_M).powi(2)
                    + (turn / PREDICTION_HEADING_SCALE_RAD).powi(2)
            })
        })
        .min_by(f64::total_cmp)
}

/// Pairs the red blobs of a calibrated camera's `blobs` with the green
/// ones using what is known (`prior`): only pairs whose LEDs lie the LED
/// spacing apart on the marker plane within the tolerance there
/// ([`SPACING_TOLERANCE_PER_M`]); of those the assignment of least total
/// cost, a pair's cost its spacing's error (in tolerances, squared) and its
/// distance and turn from the nearest predicted marker. A blob marked in
/// `floor` (one flag per blob; static reflections) pairs only with a blob
/// that is floor too (a robot standing still) or where a robot is
/// predicted. Blobs left without a partner are returned apart.
pub fn pair_leds_known(
    blobs: &[Blob],
    floor: &[bool],
    prior: &PairingPrior,
) -> (Vec<LedPair>, Vec<Blob>) {
    let (red, green) = by_colour(blobs);
    let z = prior.marker_height_m;
    let world: Vec<Option<(f64, f64)>> = blobs
        .iter()
        .map(|b| prior.camera.image_to_world(b.x, b.y, z))
        .collect();
    let is_floor = |i: usize| floor.get(i).copied().unwrap_or(false);
    let cost = |r: usize, g: usize| {
        let (r, g) = (red[r], green[g]);
        let (Some(wr), Some(wg)) = (world[r], world[g]) else {
            return f64::INFINITY;
        };
        let at = (
            (blobs[r].x + blobs[g].x) / 2.0,
            (blobs[r].y + blobs[g].y) / 2.0,
        );
        let Some(tolerance) = spacing_tolerance_m(prior, at) else {
            return f64::INFINITY;
        };
        let length = (wg.0 - wr.0).hypot(wg.1 - wr.1);
        let spacing_error = (length - prior.led_spacing_m).abs() / tolerance;
        if spacing_error > 1.0 {
            return f64::INFINITY;
        }
        let (x, y) = ((wr.0 + wg.0) / 2.0, (wr.1 + wg.1) / 2.0);
        let heading = (wg.1 - wr.1).atan2(wg.0 - wr.0);
        let predicted = prediction_cost(prior.predictions, x, y, heading);
        if is_floor(r) != is_floor(g) && predicted.is_none_or(|c| c > FLOOR_BLOB_CONFIRMATION) {
            return f64::INFINITY;
        }
        spacing_error.powi(2) + predicted.unwrap_or(UNPREDICTED_COST).min(COST_GATE / 2.0)
    };
    let assignment = optimal_assignment(red.len(), green.len(), &cost, COST_GATE);
    assigned_pairs(blobs, &red, &green, &assignment)
}
