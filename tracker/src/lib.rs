//! Frames to robots for plumelab: red and green LED blobs found in each
//! camera frame and paired into robot markers.
//!
//! ```
//! use tracker::{detect_blobs, pair_leds, BgrImage, DetectorConfig};
//! // A dark 64 x 48 frame with a red LED at (20.5, 10.5) and a green one at (30.5, 10.5).
//! let (w, h) = (64, 48);
//! let mut pixels = vec![10u8; 3 * w * h];
//! for (cx, cy, bgr) in [(20, 10, [20, 30, 240]), (30, 10, [30, 230, 20])] {
//!     for y in cy - 1..=cy + 1 {
//!         for x in cx - 1..=cx + 1 {
//!             pixels[3 * (y * w + x)..3 * (y * w + x) + 3].copy_from_slice(&bgr);
//!         }
//!     }
//! }
//! let image = BgrImage::new(w, h, &pixels).unwrap();
//! let blobs = detect_blobs(&image, &DetectorConfig::default());
//! let (pairs, alone) = pair_leds(&blobs, 20.0);
//! assert_eq!((pairs.len(), alone.len()), (1, 0));
//! let (x, y) = pairs[0].image_position();
//! assert!((x - 25.5).abs() < 1e-9 && (y - 10.5).abs() < 1e-9);
//! assert!(pairs[0].image_angle().abs() < 1e-12); // red to green along +u
//! ```
//!
//! - [`BgrImage`], [`Roi`], [`Mask`]: the frames the detector reads.
//! - [`detect_blobs`] with [`DetectorConfig`]: [`Blob`]s by channel
//!   differences, run-length connected components, area and compactness
//!   limits, intensity-weighted centroids.
//! - [`pair_leds`]: [`LedPair`]s by least-total-distance assignment.
//!
//! Still to come (the tracker issue): camera input through OpenCV's
//! videoio, image-to-world through `calib`, the multi-camera merge,
//! identities, live NMEA/UDP output and the `plumelab track` command.
#![deny(missing_docs)]

mod detect;
mod image;
mod pair;

pub use detect::{detect_blobs, Blob, DetectorConfig, LedColour};
pub use image::{BgrImage, ImageSizeError, Mask, Roi};
pub use pair::{pair_leds, LedPair};
