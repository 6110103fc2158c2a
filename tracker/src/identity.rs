//! Robot identities over frames: a constant-velocity track per robot and
//! the optimal assignment of each frame's detections to the tracks'
//! predictions (`datasets::optimal_assignment`). A track is born after it has
//! been seen in a few consecutive frames (a one-frame reflection makes no
//! robot) and ends after a few frames unseen; an ended robot's id is not
//! given to another.

use datasets::optimal_assignment;

use crate::merge::Detection;

/// Limits of the identity tracking.
#[derive(Debug, Clone)]
pub struct IdentityConfig {
    /// A detection farther than this from every prediction is not that
    /// robot, metres (a robot moves 1-3 cm per frame).
    pub gate_m: f64,
    /// Frames a new track must be seen in a row before it is a robot.
    pub birth_frames: u32,
    /// Frames a robot may go unseen before its track ends.
    pub lost_frames: u32,
    /// Robot ids in order of first appearance (`--robots 3,7,12`); after
    /// them, or without, robots are numbered from the next free id.
    pub robot_ids: Vec<u32>,
}

impl Default for IdentityConfig {
    fn default() -> Self {
        IdentityConfig {
            gate_m: 0.15,
            birth_frames: 3,
            lost_frames: 10,
            robot_ids: Vec::new(),
        }
    }
}

/// A robot in one frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackedRobot {
    /// Its id.
    pub robot: u32,
    /// World position, metres.
    pub x: f64,
    /// World position, metres.
    pub y: f64,
    /// World heading, radians.
    pub heading: f64,
    /// Index of its detection in this frame's list.
    pub detection: usize,
}

impl TrackedRobot {
    /// The run file's pose of this robot seen by the cameras at `t`.
    pub fn pose(&self, t: f64) -> datasets::Pose {
        datasets::Pose {
            t,
            robot: self.robot,
            x: self.x,
            y: self.y,
            heading: self.heading,
            origin: datasets::PoseOrigin::Camera,
            quality: None,
        }
    }
}

#[derive(Debug, Clone)]
struct Track {
    robot: Option<u32>,
    x: f64,
    y: f64,
    vx: f64,
    vy: f64,
    t: f64,
    seen_in_a_row: u32,
    unseen: u32,
}

/// Identities across frames.
#[derive(Debug, Clone)]
pub struct IdentityTracker {
    config: IdentityConfig,
    tracks: Vec<Track>,
    born: usize,
    next_free: u32,
}

impl IdentityTracker {
    /// A tracker with no robots yet.
    pub fn new(config: IdentityConfig) -> Self {
        let next_free = config.robot_ids.iter().max().map_or(0, |m| m + 1);
        IdentityTracker {
            config,
            tracks: Vec::new(),
            born: 0,
            next_free,
        }
    }

    fn new_id(&mut self) -> u32 {
        let id = match self.config.robot_ids.get(self.born) {
            Some(&id) => id,
            None => {
                self.next_free += 1;
                self.next_free - 1
            }
        };
        self.born += 1;
        id
    }

    /// The robots of the frame at time `t` (seconds) with these detections.
    pub fn update(&mut self, t: f64, detections: &[Detection]) -> Vec<TrackedRobot> {
        let predicted: Vec<(f64, f64)> = self
            .tracks
            .iter()
            .map(|k| {
                let dt = t - k.t;
                (k.x + k.vx * dt, k.y + k.vy * dt)
            })
            .collect();
        let cost = |d: usize, k: usize| {
            (detections[d].x - predicted[k].0).hypot(detections[d].y - predicted[k].1)
        };
        let assignment = optimal_assignment(
            detections.len(),
            self.tracks.len(),
            &cost,
            self.config.gate_m,
        );
        let mut matched = vec![false; self.tracks.len()];
        let mut out = Vec::new();
        for (d, a) in assignment.iter().enumerate() {
            let det = &detections[d];
            let k = match *a {
                Some(k) => {
                    matched[k] = true;
                    let track = &mut self.tracks[k];
                    let dt = t - track.t;
                    if dt > 0.0 {
                        track.vx = (det.x - track.x) / dt;
                        track.vy = (det.y - track.y) / dt;
                    }
                    (track.x, track.y, track.t) = (det.x, det.y, t);
                    track.seen_in_a_row += 1;
                    track.unseen = 0;
                    k
                }
                None => {
                    self.tracks.push(Track {
                        robot: None,
                        x: det.x,
                        y: det.y,
                        vx: 0.0,
                        vy: 0.0,
                        t,
                        seen_in_a_row: 1,
                        unseen: 0,
                    });
                    matched.push(true);
                    self.tracks.len() - 1
                }
            };
            if self.tracks[k].robot.is_none()
                && self.tracks[k].seen_in_a_row >= self.config.birth_frames
            {
                let id = self.new_id();
                self.tracks[k].robot = Some(id);
            }
            if let Some(robot) = self.tracks[k].robot {
                out.push(TrackedRobot {
                    robot,
                    x: det.x,
                    y: det.y,
                    heading: det.heading,
                    detection: d,
                });
            }
        }
        for (k, track) in self.tracks.iter_mut().enumerate() {
            if !matched.get(k).copied().unwrap_or(false) {
                track.unseen += 1;
                track.seen_in_a_row = 0;
            }
        }
        let (lost, birth) = (self.config.lost_frames, self.config.birth_frames);
        // Unconfirmed tracks end at their first miss; robots after `lost` frames.
        self.tracks.retain(|k| match k.robot {
            Some(_) => k.unseen <= lost,
            None => k.unseen == 0 || birth <= 1,
        });
        out.sort_by_key(|r| r.robot);
        out
    }
}
