//! The lab's capture set-up, described once: the six overhead cameras as
//! built ([`CameraLayout`], [`LAB_CAMERAS`]) and the capture
//! manifest ([`CaptureManifest`], `plumelab.session/1`) that names each
//! camera's calibration and input for the tracker.
//!
//! ```
//! use lab::{CaptureCamera, CaptureManifest, LAB_CAMERAS, CAPTURE_MANIFEST_FORMAT};
//!
//! assert_eq!(LAB_CAMERAS.cameras, 6);
//! assert_eq!(LAB_CAMERAS.centre(5), (16.5, 2.0)); // cam6, at the downwind end
//! let manifest = CaptureManifest {
//!     format: CAPTURE_MANIFEST_FORMAT.into(),
//!     frame_rate_hz: 10.0,
//!     marker_height_m: LAB_CAMERAS.marker_height_m,
//!     led_spacing_m: None,
//!     camera: (0..LAB_CAMERAS.cameras)
//!         .map(|k| CaptureCamera {
//!             name: LAB_CAMERAS.name(k),
//!             calibration: format!("{}.toml", LAB_CAMERAS.name(k)).into(),
//!             input: format!("{}.mkv", LAB_CAMERAS.name(k)),
//!             ..CaptureCamera::default() // detector settings: the tracker's defaults
//!         })
//!         .collect(),
//! };
//! let dir = tempfile::tempdir().unwrap();
//! let path = dir.path().join("session.toml");
//! manifest.write(&path).unwrap();
//! assert_eq!(CaptureManifest::read(&path).unwrap(), manifest);
//! ```
//!
//! Why a crate of its own: the manifest is capture configuration (which
//! camera, which calibration file, which video or device, at what frame
//! rate), not calibration, and it is read by the tracker and the experiment
//! session and written by the synthetic lab and the demo. The tracker
//! cannot hold it (the synthetic lab, which the tracker's tests use,
//! writes it), nor the synthetic lab (the tracker would depend on OpenCV
//! video generation), so it sits below both, above `calib` whose
//! calibration files it loads.
//!
//! The lab's floor (18 m x 4 m), the thesis's simulated arena (16 m x 4 m),
//! the source and the tunnel's wind are values of the run model's own
//! types and live with them in `datasets` (`Arena::LAB`, `Arena::THESIS`,
//! `Source::THESIS`, `Wind::TUNNEL`), where the simulator, the importer and
//! the tracker all reach them without depending on this crate.
#![deny(missing_docs)]

mod capture;
mod layout;

pub use capture::{
    back_up, swistrack_address, CaptureCamera, CaptureManifest, CaptureManifestError,
    SwisTrackFrames, SwisTrackInput, SwisTrackPositions, CAPTURE_MANIFEST_FORMAT,
    DEFAULT_STALL_FRAMES, SWISTRACK_SCHEME,
};
pub use layout::{CameraLayout, LAB_CAMERAS};
