//! Camera markers to the world: both LEDs through the camera's Tsai model
//! onto the marker plane (`calib`'s projection, the only one), the robot
//! at their midpoint heading from red to green, with the accuracy expected
//! where in the image it was seen.

use calib::tsai::TsaiCamera;

use crate::expected_accuracy::expected_sd_m;
use crate::pair::LedPair;

/// One robot marker seen by one camera, in world coordinates.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Particle {
    /// Index of the camera that saw it.
    pub camera: usize,
    /// World position, metres (the midpoint of the two LEDs).
    pub x: f64,
    /// World position, metres.
    pub y: f64,
    /// World heading from the red LED to the green one, radians
    /// counter-clockwise from +x.
    pub heading: f64,
    /// The marker's image position, pixels.
    pub image: (f64, f64),
    /// The image angle from red to green (SwisTrack's orientation), radians.
    pub image_angle: f64,
    /// Expected position standard deviation, metres.
    pub sd_m: f64,
    /// Pixels of both LEDs.
    pub area: u32,
    /// The less compact of the two LEDs.
    pub compactness: f64,
}

/// The world particles of one camera's LED pairs (pairs whose LEDs do not
/// map onto the plane are left out).
pub fn particles_in_world(
    camera_index: usize,
    camera: &TsaiCamera,
    marker_height_m: f64,
    pairs: &[LedPair],
) -> Vec<Particle> {
    pairs
        .iter()
        .filter_map(|p| {
            let red = camera.image_to_world(p.red.x, p.red.y, marker_height_m)?;
            let green = camera.image_to_world(p.green.x, p.green.y, marker_height_m)?;
            let image = p.image_position();
            Some(Particle {
                camera: camera_index,
                x: (red.0 + green.0) / 2.0,
                y: (red.1 + green.1) / 2.0,
                heading: (green.1 - red.1).atan2(green.0 - red.0),
                image,
                image_angle: p.image_angle(),
                sd_m: expected_sd_m(camera, image),
                area: p.red.area + p.green.area,
                compactness: p.red.compactness.min(p.green.compactness),
            })
        })
        .collect()
}
