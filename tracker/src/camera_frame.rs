//! One camera's part of a frame, whatever gave it: a video camera's
//! frame detected and paired (`tracking.rs`) or a SwisTrack instance's
//! step (`swistrack_camera.rs`).

use std::time::Duration;

use crate::pair::LedPair;
use crate::world::Particle;

/// One camera's part of a frame.
#[derive(Debug, Clone, Default)]
pub struct CameraFrame {
    /// Its LED pairs on the floor (image coordinates), in the order of
    /// `particles`.
    pub pairs: Vec<LedPair>,
    /// Every LED pair, before any calibration (what `--image-only` writes).
    pub image_pairs: Vec<LedPair>,
    /// Their world particles, in the same order.
    pub particles: Vec<Particle>,
    /// Time to decode the frame.
    pub decode: Duration,
    /// Time to detect, pair and map.
    pub detect: Duration,
    /// The frame itself (packed BGR), kept when the session keeps images
    /// (for annotated video).
    pub image: Option<Vec<u8>>,
}
