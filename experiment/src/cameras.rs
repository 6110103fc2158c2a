//! The cameras of an experiment run, behind one interface: the lab's (the camera
//! capture manifest's inputs through OpenCV) or rendered ones
//! ([`crate::simulate`]). Either way the frames go through the tracker.

use std::path::PathBuf;
use std::time::Duration;

use tracker::{FrameOutput, Tracker, TrackingOptions};

/// A run's cameras and tracker.
pub trait CameraRig: Send {
    /// Starts every camera (the trigger box is disabled meanwhile) and
    /// returns once each is ready to expose on the next pulse, or says why
    /// not within `timeout`.
    fn start(&mut self, timeout: Duration) -> Result<(), String>;
    /// The trigger box now pulses every `interval`.
    fn triggered(&mut self, interval: Duration);
    /// The next frame of every camera, tracked; `None` when no camera is
    /// left running.
    fn next_frame(&mut self) -> Option<FrameOutput>;
    /// The cameras' names, in the manifest's order.
    fn names(&self) -> Vec<String>;
}

/// The lab's cameras: the manifest's inputs (V4L2 devices, GStreamer
/// pipelines, or files) read through OpenCV, frame by frame.
pub struct LabCameras {
    manifest: PathBuf,
    options: TrackingOptions,
    tracking: Option<Tracker>,
}

impl LabCameras {
    /// The cameras of the manifest at `manifest` (not opened yet).
    pub fn new(manifest: PathBuf, options: TrackingOptions) -> Self {
        LabCameras {
            manifest,
            options,
            tracking: None,
        }
    }
}

impl CameraRig for LabCameras {
    fn start(&mut self, _timeout: Duration) -> Result<(), String> {
        // Opening an input starts its capture; OpenCV's open returns when
        // the device streams (or fails).
        let tracking =
            Tracker::open(&self.manifest, self.options.clone()).map_err(|e| e.to_string())?;
        self.tracking = Some(tracking);
        Ok(())
    }

    fn triggered(&mut self, _interval: Duration) {}

    fn next_frame(&mut self) -> Option<FrameOutput> {
        self.tracking.as_mut()?.next_frame()
    }

    fn names(&self) -> Vec<String> {
        match &self.tracking {
            Some(t) => t.cameras.iter().map(|c| c.name.clone()).collect(),
            None => lab::CaptureManifest::read(&self.manifest)
                .map(|m| m.camera.iter().map(|c| c.name.clone()).collect())
                .unwrap_or_default(),
        }
    }
}
