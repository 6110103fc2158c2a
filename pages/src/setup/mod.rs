//! The cameras' setup page (`plumelab track setup`): per camera of a
//! capture manifest its image (a recording frame by frame, a device live)
//! with the red and green LEDs and the blobs turned away drawn, and why
//! each was turned away; the detector's threshold, area and compactness
//! limits and ROI edited with the effect shown at once; masks painted on
//! the image; "save" writes the manifest (with a backup of the old one)
//! and the mask images. What SwisTrack's GUI gave an operator setting up
//! the lab's cameras.
//!
//! [`SetupSession`] holds the cameras; [`setup_router`] serves it (the
//! page, its script, and the JSON and JPEG routes the script calls, listed
//! in `routes.rs`).

mod camera;
mod draw;
mod routes;

use std::path::{Path, PathBuf};

use lab::{back_up, CaptureManifest, CaptureManifestError};
use serde::Serialize;
use tracker::{ExplainedBlobs, InputError, TrackError};

pub use camera::DetectorSettings;
pub use draw::MaskShape;
pub use routes::setup_router;

use camera::SetupCamera;

/// Why the setup page cannot show or save something.
#[derive(Debug, thiserror::Error)]
pub enum SetupError {
    /// The manifest cannot be read or written.
    #[error(transparent)]
    Manifest(#[from] CaptureManifestError),
    /// A camera's input cannot be opened or read.
    #[error(transparent)]
    Input(#[from] InputError),
    /// A camera's mask cannot be loaded.
    #[error(transparent)]
    Track(#[from] TrackError),
    /// No camera of that number.
    #[error("no camera {index}: the manifest has {cameras}")]
    NoCamera {
        /// The number asked for.
        index: usize,
        /// Cameras in the manifest.
        cameras: usize,
    },
    /// A recording asked for a frame after its last.
    #[error("camera {camera}: no frame {frame}, the input has {frames}")]
    PastTheEnd {
        /// The camera.
        camera: String,
        /// The frame asked for.
        frame: u64,
        /// Frames it has.
        frames: u64,
    },
    /// An input that delivers no frame.
    #[error("camera {camera}: its input delivers no frame")]
    NoFrames {
        /// The camera.
        camera: String,
    },
    /// Settings the detector cannot take.
    #[error("camera {camera}: {reason}")]
    Settings {
        /// The camera.
        camera: String,
        /// What is wrong.
        reason: String,
    },
    /// An image that cannot be drawn, encoded or written.
    #[error("camera {camera}: {reason}")]
    Image {
        /// The camera.
        camera: String,
        /// Why.
        reason: String,
    },
}

/// A camera as the page lists it.
#[derive(Debug, Clone, Serialize)]
pub struct CameraSummary {
    /// Its number in the manifest, from 0.
    pub index: usize,
    /// Its name.
    pub name: String,
    /// Its input as the manifest gives it.
    pub input: String,
    /// A device: its newest frame at every look.
    pub live: bool,
    /// Image width, pixels.
    pub width: u32,
    /// Image height, pixels.
    pub height: u32,
    /// Frames of a recording, as its container says (`None`: unknown, or
    /// a device).
    pub frames: Option<u64>,
    /// Its detector settings now.
    pub settings: DetectorSettings,
    /// Whether a mask hides part of its image now.
    pub masked: bool,
}

/// One blob as the page shows it.
#[derive(Debug, Clone, Serialize)]
pub struct BlobView {
    /// `red` or `green`.
    pub colour: &'static str,
    /// Centroid, pixels.
    pub x: f64,
    /// Centroid, pixels, down.
    pub y: f64,
    /// Pixels.
    pub area: u32,
    /// 1 for round, towards 0 for a streak.
    pub compactness: f64,
    /// Why it was turned away (`too_small`, `too_large`, `not_compact`,
    /// `outside_roi`, `masked`); `None` for an LED.
    pub reason: Option<&'static str>,
    /// The same in words.
    pub why: Option<String>,
}

/// A camera frame's blobs as the page shows them.
#[derive(Debug, Clone, Serialize)]
pub struct FrameBlobs {
    /// The camera's number.
    pub camera: usize,
    /// The frame shown (a device: the frame read now).
    pub frame: u64,
    /// Red LEDs found.
    pub red: usize,
    /// Green LEDs found.
    pub green: usize,
    /// The LEDs.
    pub accepted: Vec<BlobView>,
    /// The blobs turned away.
    pub rejected: Vec<BlobView>,
    /// The settings they were found with.
    pub settings: DetectorSettings,
}

impl FrameBlobs {
    fn of(camera: usize, frame: u64, blobs: &ExplainedBlobs, settings: DetectorSettings) -> Self {
        let view = |b: &tracker::Blob, reason: Option<tracker::Rejection>| BlobView {
            colour: match b.colour {
                tracker::LedColour::Red => "red",
                tracker::LedColour::Green => "green",
            },
            x: b.x,
            y: b.y,
            area: b.area,
            compactness: b.compactness,
            reason: reason.map(|r| r.name()),
            why: reason.map(|r| r.to_string()),
        };
        let count = |c| blobs.accepted.iter().filter(|b| b.colour == c).count();
        FrameBlobs {
            camera,
            frame,
            red: count(tracker::LedColour::Red),
            green: count(tracker::LedColour::Green),
            accepted: blobs.accepted.iter().map(|b| view(b, None)).collect(),
            rejected: blobs
                .rejected
                .iter()
                .map(|r| view(&r.blob, Some(r.reason)))
                .collect(),
            settings,
        }
    }
}

/// What a save wrote.
#[derive(Debug, Clone, Serialize)]
pub struct Saved {
    /// The manifest written.
    pub manifest: PathBuf,
    /// The old manifest's copy.
    pub backup: Option<PathBuf>,
    /// The mask images written.
    pub masks: Vec<PathBuf>,
    /// The old mask images' copies.
    pub mask_backups: Vec<PathBuf>,
}

/// The cameras of a capture manifest opened for setting up.
pub struct SetupSession {
    manifest_path: PathBuf,
    manifest: CaptureManifest,
    cameras: Vec<SetupCamera>,
}

impl SetupSession {
    /// Reads the manifest at `path` and opens every camera's input (no
    /// calibration is needed: the page works in image pixels). A SwisTrack
    /// instance (`swistrack://`) is left off the page and its entry left
    /// as it is: it detects its own LEDs, set up in SwisTrack.
    pub fn open(path: &Path) -> Result<Self, SetupError> {
        let manifest = CaptureManifest::read(path)?;
        let base = path.parent().unwrap_or(Path::new(""));
        let cameras = manifest
            .camera
            .iter()
            .filter(|c| lab::swistrack_address(&c.input).is_none())
            .map(|c| SetupCamera::open(c, base))
            .collect::<Result<Vec<_>, _>>()?;
        Ok(SetupSession {
            manifest_path: path.to_path_buf(),
            manifest,
            cameras,
        })
    }

    /// The manifest's path.
    pub fn manifest_path(&self) -> &Path {
        &self.manifest_path
    }

    /// Every camera, as the page lists them.
    pub fn cameras(&self) -> Vec<CameraSummary> {
        self.cameras
            .iter()
            .enumerate()
            .map(|(index, c)| CameraSummary {
                index,
                name: c.name.clone(),
                input: c.input.clone(),
                live: c.live,
                width: c.size.0,
                height: c.size.1,
                frames: c.frames,
                settings: c.settings(),
                masked: c.detector.mask.is_some(),
            })
            .collect()
    }

    fn camera(&mut self, index: usize) -> Result<&mut SetupCamera, SetupError> {
        let cameras = self.cameras.len();
        self.cameras
            .get_mut(index)
            .ok_or(SetupError::NoCamera { index, cameras })
    }

    /// Camera `index`'s blobs in frame `frame` with its settings now.
    pub fn blobs(&mut self, index: usize, frame: u64) -> Result<FrameBlobs, SetupError> {
        let camera = self.camera(index)?;
        let (shown, explained) = camera.explain(frame)?;
        Ok(FrameBlobs::of(index, shown, &explained, camera.settings()))
    }

    /// Camera `index`'s frame `frame` with its blobs, ROI and mask drawn,
    /// as JPEG.
    pub fn annotated_jpeg(&mut self, index: usize, frame: u64) -> Result<Vec<u8>, SetupError> {
        let camera = self.camera(index)?;
        let (_, explained) = camera.explain(frame)?;
        draw::annotated_jpeg(&camera.image()?, &camera.detector, &explained).map_err(|reason| {
            SetupError::Image {
                camera: camera.name.clone(),
                reason,
            }
        })
    }

    /// Sets camera `index`'s detector settings (not saved until
    /// [`SetupSession::save`]).
    pub fn set_settings(
        &mut self,
        index: usize,
        settings: DetectorSettings,
    ) -> Result<(), SetupError> {
        self.camera(index)?.set_settings(settings)
    }

    /// Paints `shapes` on camera `index`'s mask as ignored pixels;
    /// `clear` first looks at every pixel again.
    pub fn paint_mask(
        &mut self,
        index: usize,
        clear: bool,
        shapes: &[MaskShape],
    ) -> Result<(), SetupError> {
        self.camera(index)?.paint_mask(clear, shapes)
    }

    /// Writes every camera's settings into the manifest and a painted
    /// mask as a PNG (the camera's mask file, or `NAME.mask.png` beside
    /// the manifest when it had none), each file replaced kept as a backup
    /// ([`lab::back_up`]: `FILE.bak`, then `FILE.1.bak`, ...; never
    /// overwritten). The manifest is written from its fields: its comments
    /// are lost.
    pub fn save(&mut self) -> Result<Saved, SetupError> {
        let base = self
            .manifest_path
            .parent()
            .unwrap_or(Path::new(""))
            .to_path_buf();
        let mut manifest = self.manifest.clone();
        let mut masks = Vec::new();
        let mut mask_backups = Vec::new();
        for entry in manifest.camera.iter_mut() {
            let Some(camera) = self.cameras.iter_mut().find(|c| c.name == entry.name) else {
                continue; // a SwisTrack instance: not the page's
            };
            let d = &camera.detector;
            entry.threshold = Some(d.threshold as f64);
            entry.min_area_px = Some(d.min_area);
            entry.max_area_px = Some(d.max_area);
            entry.min_compactness = Some(d.min_compactness);
            entry.roi = d
                .roi
                .map(|r| [r.x as u32, r.y as u32, r.width as u32, r.height as u32]);
            if camera.mask_edited {
                match &d.mask {
                    None => entry.mask = None,
                    Some(mask) => {
                        let relative = entry
                            .mask
                            .clone()
                            .unwrap_or_else(|| format!("{}.mask.png", entry.name).into());
                        let path = base.join(&relative);
                        mask_backups.extend(back_up(&path)?);
                        draw::write_mask_png(mask, &path).map_err(|reason| SetupError::Image {
                            camera: camera.name.clone(),
                            reason: format!("{}: {reason}", path.display()),
                        })?;
                        entry.mask = Some(relative);
                        masks.push(path);
                    }
                }
            }
        }
        let backup = manifest.save(&self.manifest_path)?;
        for camera in &mut self.cameras {
            camera.mask_edited = false;
        }
        self.manifest = manifest;
        Ok(Saved {
            manifest: self.manifest_path.clone(),
            backup,
            masks,
            mask_backups,
        })
    }
}
