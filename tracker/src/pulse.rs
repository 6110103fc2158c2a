//! Camera frames paired by the trigger pulse they were exposed on, not by
//! the order they arrived in.
//!
//! Every camera exposes on the trigger box's pulses, so a frame's pulse
//! number says which frames of the other cameras show the same instant. A
//! camera that missed a pulse delivers its next frame for the pulse after:
//! paired by arrival, each of its later frames would meet the others'
//! frames of one pulse earlier; paired by pulse, the missed pulse simply
//! has no frame of that camera (the robots it would have seen come from
//! the other cameras, or are missing for that pulse) and the later frames
//! meet the right ones.

use std::collections::VecDeque;

use serde::{Deserialize, Serialize};

/// One camera's frames against the pulses, so far.
#[derive(Debug, Clone, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct CameraPulses {
    /// Frames it delivered.
    pub frames: u64,
    /// The newest pulse it delivered a frame of.
    pub newest: Option<u64>,
    /// The pulses, up to the newest paired one, it has no frame of.
    pub missed: Vec<u64>,
}

/// A camera without a frame of a pulse the others had.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct MissedFrame {
    /// The camera's name.
    pub camera: String,
    /// The pulse (frame number) it has no frame of.
    pub frame: u64,
}

/// The frames of one pulse, one slot per camera.
#[derive(Debug, Clone, PartialEq)]
pub struct PairedPulse<T> {
    /// The pulse, counted from the trigger's enable (the frame number).
    pub pulse: u64,
    /// Each camera's frame of it; `None` for a camera without one.
    pub frames: Vec<Option<T>>,
    /// The running cameras without a frame of it (indices).
    pub missed: Vec<usize>,
}

/// A frame the pairing cannot take.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum PulseError {
    /// A frame given for a pulse already paired or given before.
    #[error("camera {camera}: a frame of pulse {pulse} after pulse {after} was paired")]
    Stale {
        /// The camera (index).
        camera: usize,
        /// The frame's pulse.
        pulse: u64,
        /// The pulse already paired or given.
        after: u64,
    },
    /// A frame of a camera the pairing does not have.
    #[error("camera index {camera} is not one of the {cameras} cameras")]
    UnknownCamera {
        /// The camera (index) given.
        camera: usize,
        /// How many cameras there are.
        cameras: usize,
    },
}

/// Cameras' frames, each with its pulse, paired pulse by pulse.
///
/// ```
/// use tracker::PulsePairing;
/// let mut pairing = PulsePairing::new(2);
/// // Camera 1 missed pulse 1: its next frame is of pulse 2.
/// for (camera, pulse) in [(0, 0), (1, 0), (0, 1), (1, 2), (0, 2)] {
///     pairing.push(camera, pulse, format!("{camera}@{pulse}")).unwrap();
/// }
/// let pulses: Vec<_> = std::iter::from_fn(|| pairing.next_paired()).collect();
/// assert_eq!(pulses[1].pulse, 1);
/// assert_eq!(pulses[1].frames, [Some("0@1".to_string()), None]);
/// assert_eq!(pulses[1].missed, [1]);
/// assert_eq!(pulses[2].frames, [Some("0@2".to_string()), Some("1@2".to_string())]);
/// assert_eq!(pairing.cameras()[1].missed, [1]);
/// ```
#[derive(Debug, Clone)]
pub struct PulsePairing<T> {
    pending: Vec<VecDeque<(u64, T)>>,
    running: Vec<bool>,
    /// The pulse after the newest paired one.
    next: u64,
    cameras: Vec<CameraPulses>,
}

impl<T> PulsePairing<T> {
    /// Pairing for `cameras` cameras, from pulse 0.
    pub fn new(cameras: usize) -> Self {
        PulsePairing {
            pending: (0..cameras).map(|_| VecDeque::new()).collect(),
            running: vec![true; cameras],
            next: 0,
            cameras: vec![CameraPulses::default(); cameras],
        }
    }

    /// Camera `camera`'s frame of `pulse`. Its frames come in the order of
    /// their pulses (a camera's own order); one for a pulse already paired,
    /// or not after its previous frame's, is refused.
    pub fn push(&mut self, camera: usize, pulse: u64, frame: T) -> Result<(), PulseError> {
        let cameras = self.cameras.len();
        let newest = self
            .cameras
            .get(camera)
            .ok_or(PulseError::UnknownCamera { camera, cameras })?
            .newest;
        let after = match newest {
            Some(n) if pulse <= n => Some(n),
            _ if pulse < self.next => Some(self.next - 1),
            _ => None,
        };
        if let Some(after) = after {
            return Err(PulseError::Stale {
                camera,
                pulse,
                after,
            });
        }
        let count = &mut self.cameras[camera];
        count.frames += 1;
        count.newest = Some(pulse);
        self.pending[camera].push_back((pulse, frame));
        Ok(())
    }

    /// Camera `camera` delivers no more frames: the pairing no longer waits
    /// for it (what it delivered is still paired).
    pub fn end(&mut self, camera: usize) {
        self.running[camera] = false;
    }

    /// Whether camera `camera` still delivers frames.
    pub fn is_running(&self, camera: usize) -> bool {
        self.running[camera]
    }

    /// Whether camera `camera` has a frame waiting to be paired.
    pub fn has_pending(&self, camera: usize) -> bool {
        !self.pending[camera].is_empty()
    }

    /// The oldest pulse of which every running camera has answered (a
    /// frame of it, or of a later pulse: it missed this one); `None` while
    /// a running camera has not.
    pub fn next_paired(&mut self) -> Option<PairedPulse<T>> {
        let waiting =
            (0..self.pending.len()).any(|k| self.running[k] && self.pending[k].is_empty());
        if waiting {
            return None;
        }
        self.pair_oldest()
    }

    /// The oldest pulse any camera has a frame of, without waiting for the
    /// running cameras that have none yet (they count as missing it).
    pub fn flush(&mut self) -> Option<PairedPulse<T>> {
        self.pair_oldest()
    }

    /// Each camera's frames against the pulses, in the cameras' order.
    pub fn cameras(&self) -> &[CameraPulses] {
        &self.cameras
    }

    fn pair_oldest(&mut self) -> Option<PairedPulse<T>> {
        let pulse = self
            .pending
            .iter()
            .filter_map(|q| q.front().map(|(p, _)| *p))
            .min()?;
        let mut frames = Vec::with_capacity(self.pending.len());
        let mut missed = Vec::new();
        for k in 0..self.pending.len() {
            let here = self.pending[k].front().is_some_and(|(p, _)| *p == pulse);
            if here {
                frames.push(self.pending[k].pop_front().map(|(_, f)| f));
            } else {
                frames.push(None);
            }
            // A pulse no camera delivered is missed by every running one;
            // this one by those without a frame of it.
            let count = &mut self.cameras[k];
            let skipped = self.next..pulse;
            if self.running[k] || self.pending[k].front().is_some() {
                count.missed.extend(skipped);
                if !here {
                    count.missed.push(pulse);
                    missed.push(k);
                }
            }
        }
        self.next = pulse + 1;
        Some(PairedPulse {
            pulse,
            frames,
            missed,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Frames of three cameras over pulses 0..6, camera 2 missing pulse 3,
    /// given in the order a live rig delivers them: a camera's frames in
    /// order, the cameras interleaved by arrival.
    fn delivered() -> Vec<(usize, u64)> {
        let mut frames = Vec::new();
        for pulse in 0..6 {
            for camera in 0..3 {
                if (camera, pulse) != (2, 3) {
                    frames.push((camera, pulse));
                }
            }
        }
        frames
    }

    #[test]
    fn frames_after_a_missed_pulse_meet_the_frames_of_their_own_pulse() {
        let mut pairing = PulsePairing::new(3);
        let mut paired = Vec::new();
        for (camera, pulse) in delivered() {
            pairing.push(camera, pulse, (camera, pulse)).unwrap();
            while let Some(p) = pairing.next_paired() {
                paired.push(p);
            }
        }
        // Pulse 5 waits for nothing more, but its frames are all there.
        assert_eq!(paired.len(), 6);
        for p in &paired {
            for (k, f) in p.frames.iter().enumerate() {
                match f {
                    Some(frame) => assert_eq!(*frame, (k, p.pulse), "pulse {}", p.pulse),
                    None => assert_eq!((k, p.pulse), (2, 3)),
                }
            }
        }
        assert_eq!(paired[3].missed, [2]);
        assert!(paired
            .iter()
            .filter(|p| p.pulse != 3)
            .all(|p| p.missed.is_empty()));
        let cameras = pairing.cameras();
        assert_eq!(cameras[2].missed, [3]);
        assert_eq!((cameras[2].frames, cameras[2].newest), (5, Some(5)));
        assert_eq!((cameras[0].frames, cameras[0].missed.len()), (6, 0));
    }

    #[test]
    fn a_pulse_waits_for_a_camera_that_has_not_answered_until_it_ends() {
        let mut pairing = PulsePairing::new(2);
        pairing.push(0, 0, 'a').unwrap();
        assert!(
            pairing.next_paired().is_none(),
            "camera 1 may still deliver pulse 0"
        );
        pairing.end(1);
        let p = pairing.next_paired().unwrap();
        assert_eq!((p.pulse, p.frames.as_slice()), (0, &[Some('a'), None][..]));
        // A camera that ended is not missing frames, it is gone.
        assert!(p.missed.is_empty());
        assert!(pairing.cameras()[1].missed.is_empty());
        assert!(pairing.next_paired().is_none());
    }

    #[test]
    fn a_pulse_no_camera_delivered_is_missed_by_all_and_stale_frames_are_refused() {
        let mut pairing = PulsePairing::new(2);
        for camera in 0..2 {
            pairing.push(camera, 0, ()).unwrap();
            pairing.push(camera, 2, ()).unwrap();
        }
        let pulses: Vec<u64> = std::iter::from_fn(|| pairing.flush())
            .map(|p| p.pulse)
            .collect();
        assert_eq!(pulses, [0, 2]);
        assert_eq!(pairing.cameras()[0].missed, [1]);
        assert_eq!(pairing.cameras()[1].missed, [1]);
        assert_eq!(
            pairing.push(0, 1, ()),
            Err(PulseError::Stale {
                camera: 0,
                pulse: 1,
                after: 2
            })
        );
        assert!(pairing.push(1, 2, ()).is_err(), "pulse 2 given twice");
        pairing.push(1, 3, ()).unwrap();
        assert_eq!(
            pairing.push(2, 4, ()),
            Err(PulseError::UnknownCamera {
                camera: 2,
                cameras: 2
            })
        );
    }
}
