//! The cameras of an experiment run, behind one interface: the lab's (the camera
//! capture manifest's inputs through OpenCV) or rendered ones
//! ([`crate::simulate`]). Either way the frames go through the tracker,
//! which pairs them by the trigger pulse they were exposed on, and every
//! second the run checks them against the trigger box's pulse counter
//! ([`FrameCheck`]).
//!
//! Where a frame's pulse comes from: a rendered frame carries the pulse it
//! was rendered for, so a camera that missed one is found at that pulse.
//! The lab's inputs through OpenCV carry no pulse: a frame's index in its
//! input is taken as its pulse (right for recorded files, whose frames are
//! the pulses). A live camera that misses a trigger pulse does not show in
//! its own numbering (it counts its exposures, not the pulses), so the
//! pairing cannot place the miss: what remains is the count, the trigger
//! box's pulses against the frames read from each camera (the summary's
//! `trigger_pulses` and `camera_frames`), and the camera's later frames
//! are paired one pulse early. Placing such a miss needs each frame's
//! exposure time from the camera (a timestamp turned into a pulse), which
//! the OpenCV inputs do not give yet.

use std::path::PathBuf;
use std::time::Duration;

use datasets::{DeviceEvent, Direction};
use tracker::{FrameOutput, MissedFrame, Tracker, TrackingAccuracy, TrackingOptions};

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
    /// Rendered cameras: the tracked robots against where the simulated
    /// robots were at each pulse; `None` for real cameras.
    fn accuracy(&self) -> Option<TrackingAccuracy> {
        None
    }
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

/// The cameras' frames against the trigger box's pulses, checked every
/// second of a run.
///
/// The tracker pairs the cameras' frames by the pulse they were exposed
/// on, so a camera without a frame of a pulse the others had is known at
/// once ([`FrameOutput::missed`]); the check confirms it against the
/// trigger box's counter (pulses since its `ENABLE`, `devices/PROTOCOL.md`):
/// a miss of a pulse the trigger has sent is reported once, with its
/// pulse (the frame number), and each camera's frames are counted against
/// the pulses.
#[derive(Debug, Clone, Default)]
pub(crate) struct FrameCheck {
    cameras: Vec<String>,
    /// Frames each camera delivered.
    frames: Vec<u64>,
    /// Cameras that dropped out (no longer expected to deliver).
    ended: Vec<bool>,
    /// Misses the pairing found, not yet checked against the trigger.
    unconfirmed: Vec<MissedFrame>,
    /// Misses reported.
    missed: Vec<MissedFrame>,
    /// The trigger's count at the last check.
    trigger_pulses: Option<u64>,
}

impl FrameCheck {
    /// The check of cameras `cameras` (the session's order).
    pub(crate) fn new(cameras: Vec<String>) -> Self {
        FrameCheck {
            frames: vec![0; cameras.len()],
            ended: vec![false; cameras.len()],
            cameras,
            ..FrameCheck::default()
        }
    }

    /// A frame of the tracker: which cameras delivered its pulse, which
    /// missed it.
    pub(crate) fn saw(&mut self, frame: &FrameOutput) {
        for (k, name) in self.cameras.iter().enumerate() {
            if frame.dropped.iter().any(|(c, _)| c == name) {
                self.ended[k] = true;
            }
            if frame.missed.contains(name) {
                self.unconfirmed.push(MissedFrame {
                    camera: name.clone(),
                    frame: frame.frame,
                });
            } else if !self.ended[k] {
                self.frames[k] += 1;
            }
        }
    }

    /// The trigger box's count of pulses since its `ENABLE` against the
    /// frames: the misses of pulses it has sent, not reported before.
    pub(crate) fn check(&mut self, trigger_pulses: u64) -> Vec<MissedFrame> {
        self.trigger_pulses = Some(trigger_pulses);
        let (sent, later): (Vec<_>, Vec<_>) = std::mem::take(&mut self.unconfirmed)
            .into_iter()
            .partition(|m| m.frame < trigger_pulses);
        self.unconfirmed = later;
        self.missed.extend(sent.iter().cloned());
        sent
    }

    /// Every miss the run found: those reported, then those the trigger's
    /// last count did not reach yet (found by the pairing all the same).
    pub(crate) fn missed(&self) -> Vec<MissedFrame> {
        self.missed
            .iter()
            .chain(&self.unconfirmed)
            .cloned()
            .collect()
    }

    /// Each camera's frames delivered, by name.
    pub(crate) fn frames(&self) -> Vec<(String, u64)> {
        self.cameras
            .iter()
            .cloned()
            .zip(self.frames.iter().copied())
            .collect()
    }

    /// The trigger's count at the last check.
    pub(crate) fn trigger_pulses(&self) -> Option<u64> {
        self.trigger_pulses
    }
}

/// A miss as the run file records it: a device event of the camera,
/// `$FRAME_MISSED,<frame>,<trigger pulses>` (the pulse it has no frame of,
/// and the trigger's count when the check found it).
pub(crate) fn missed_frame_event(miss: &MissedFrame, trigger_pulses: u64, t: f64) -> DeviceEvent {
    let sentence = nmea::Sentence::new(
        "FRAME_MISSED",
        [miss.frame.to_string(), trigger_pulses.to_string()],
    )
    .encode();
    DeviceEvent {
        t,
        device: miss.camera.clone(),
        direction: Direction::In,
        sentence: sentence.trim_end().to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame(pulse: u64, missed: &[&str], dropped: &[&str]) -> FrameOutput {
        FrameOutput {
            frame: pulse,
            t: pulse as f64 / 10.0,
            cameras: vec![Default::default(); 3],
            detections: vec![],
            robots: vec![],
            dropped: dropped
                .iter()
                .map(|c| (c.to_string(), "unplugged".to_string()))
                .collect(),
            missed: missed.iter().map(|c| c.to_string()).collect(),
            arrived: std::time::Instant::now(),
        }
    }

    #[test]
    fn a_miss_is_reported_once_when_the_trigger_has_sent_its_pulse() {
        let names = ["cam1", "cam2", "cam3"].map(String::from).to_vec();
        let mut check = FrameCheck::new(names);
        for pulse in 0..10 {
            let missed: &[&str] = if pulse == 7 { &["cam2"] } else { &[] };
            let dropped: &[&str] = if pulse == 8 { &["cam3"] } else { &[] };
            check.saw(&frame(pulse, missed, dropped));
        }
        // The trigger's count lags the frames here: pulse 7 not yet sent.
        assert!(check.check(7).is_empty());
        let found = check.check(12);
        assert_eq!(
            found,
            [MissedFrame {
                camera: "cam2".into(),
                frame: 7
            }]
        );
        assert!(check.check(22).is_empty(), "reported once");
        assert_eq!(check.missed(), found);
        assert_eq!(
            check.frames(),
            [("cam1".into(), 10), ("cam2".into(), 9), ("cam3".into(), 8)]
        );
        let event = missed_frame_event(&found[0], 12, 1.5);
        assert_eq!(event.device, "cam2");
        let parsed =
            nmea::Sentence::parse(&event.sentence, nmea::ChecksumPolicy::Required).unwrap();
        assert_eq!(
            (parsed.name.as_str(), parsed.fields.as_slice()),
            ("FRAME_MISSED", &["7".to_string(), "12".to_string()][..])
        );
    }
}
