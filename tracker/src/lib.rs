//! Frames to robots for plumelab: red and green LED blobs found in each
//! camera frame, paired into robot markers, mapped to the world, merged
//! across cameras and given identities.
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
//! - [`FrameSource`]: a camera's frames through OpenCV's videoio (files,
//!   image sequences, V4L2, GStreamer).
//! - [`BgrImage`], [`Roi`], [`Mask`]: the frames the detector reads.
//! - [`detect_blobs`] with [`DetectorConfig`]: [`Blob`]s by channel
//!   differences, run-length connected components, area and compactness
//!   limits, intensity-weighted centroids; [`explain_blobs`]: the same
//!   and the blobs turned away, each with its [`Rejection`] (for tuning by
//!   eye); [`camera_detector`]: a manifest camera's settings.
//! - [`pair_leds`]: [`LedPair`]s by least-total-distance assignment;
//!   [`pair_leds_known`] with what is known of a calibrated camera
//!   ([`PairingPrior`]): only pairs the LED spacing apart on the marker
//!   plane, costs from the robots' [`PredictedMarker`]s, blobs on the floor
//!   taken only where a robot is predicted.
//! - [`StaticBlobs`] with [`StaticBlobConfig`]: blobs that stay put while
//!   robots pass (floor reflections), learned over the first seconds or
//!   from a background frame.
//! - [`particles_in_world`]: a camera's pairs as world [`Particle`]s
//!   through its Tsai model (both LEDs mapped), with the accuracy expected
//!   where they were seen.
//! - [`merge_cameras`]: one [`Detection`] per robot from overlapping
//!   cameras (closest first, within 13 cm, never two of one camera).
//! - [`IdentityTracker`]: robot ids across frames (constant velocity,
//!   optimal assignment, births and ends with limits, the heading held
//!   through a one-frame jump; [`IdentityTracker::predict`] for the pairing).
//! - [`Tracker`]: a capture manifest's cameras frame by
//!   frame (decoded and detected in parallel), dropping a camera whose
//!   stream ends or fails; its frames paired by the trigger pulse they
//!   were exposed on ([`PulsePairing`], [`PulsedImage`]), so that a camera
//!   that missed a pulse has no frame of it ([`FrameOutput::missed`],
//!   [`CameraPulses`]) and its later frames meet the right ones.
//!
//!   A camera may be a running SwisTrack instance (`swistrack://HOST:PORT`):
//!   its NMEA stream's particles are that camera's, merged with the
//!   others' ([`SwisTrackError`] when it cannot be reached).
//!
//! - [`Recorder`] with [`RecordConfig`], and [`record_tracking`]: the
//!   recording loop, frames into a run file and out live, per-camera files
//!   (image-only rows, annotated video), cameras that drop out, statistics
//!   ([`RecordSummary`]); `plumelab track` and an experiment run both drive it;
//!   a [`FrameObserver`] (the live page) watches it.
//! - [`nmea_frame`], [`NmeaServer`]: SwisTrack's NMEA stream over TCP;
//!   [`udp_datagram`], [`UdpSender`]: positions to the robots
//!   (`tracker/PROTOCOL.md`).
//! - [`tracking_accuracy`], [`read_video_truth`]: tracked poses against a
//!   rendered video's truth.
//! - [`Annotator`]: annotated video (LEDs, pairs, ids, tracks) for checking
//!   by eye.
#![deny(missing_docs)]

mod accuracy;
mod annotate;
mod camera_frame;
mod decode;
mod detect;
mod expected_accuracy;
mod identity;
mod image;
mod input;
mod live;
mod merge;
mod pair;
mod pulse;
mod record;
mod reflections;
mod swistrack_camera;
mod tracking;
mod world;

pub use accuracy::{read_video_truth, tracking_accuracy, TrackingAccuracy, TruePose, TruthError};
pub use annotate::Annotator;
pub use camera_frame::CameraFrame;
pub use decode::DecodeOptions;
pub use detect::{
    detect_blobs, explain_blobs, Blob, DetectorConfig, ExplainedBlobs, LedColour, RejectedBlob,
    Rejection,
};
pub use expected_accuracy::{expected_sd_m, CENTRE_SD_M, CORNER_SD_M};
pub use identity::{IdentityConfig, IdentityTracker, TrackedRobot};
pub use image::{BgrImage, ImageSizeError, Mask, Roi};
pub use input::{FrameSource, InputError};
pub use live::{
    image_only_rows, nmea_frame, nmea_listen_address, udp_datagram, NmeaServer, UdpSender,
    IMAGE_ONLY_HEADER,
};
pub use merge::{merge_cameras, Detection};
pub use pair::{
    pair_leds, pair_leds_known, LedPair, PairingPrior, PredictedMarker, PREDICTION_REACH_M,
    SPACING_TOLERANCE_PER_M,
};
pub use pulse::{CameraPulses, MissedFrame, PairedPulse, PulseError, PulsePairing};
pub use record::{
    record_tracking, CameraFiles, DroppedCamera, FrameObserver, LiveLatency, NewRunFile, NmeaOut,
    OnDroppedCamera, PoseClock, RecordChecks, RecordConfig, RecordEnd, RecordError, RecordEvent,
    RecordSummary, Recorder, FLUSH_INTERVAL,
};
pub use reflections::{StaticBlobConfig, StaticBlobs};
pub use swistrack_camera::{SwisTrackError, SWISTRACK_WORLD_SD_M};
pub use tracking::{
    camera_detector, CameraState, FrameOutput, PulsedImage, TrackError, Tracker, TrackingOptions,
};
pub use world::{particles_in_world, Particle};
