//! Robot identities over frames: a constant-velocity track per robot and
//! the optimal assignment of each frame's detections to the tracks'
//! predictions (`datasets::optimal_assignment`). A track is born after it has
//! been seen in a few consecutive frames (a one-frame reflection makes no
//! robot) and ends after a few frames unseen; an ended robot's id is not
//! given to another. A robot's heading is kept continuous: a detection
//! whose heading jumps against the prediction by more than a robot turns
//! in a frame (a reflection taken for one of its LEDs) keeps the
//! predicted heading for that frame; a jump that lasts two frames is
//! taken.

use std::f64::consts::PI;

use datasets::optimal_assignment;

use crate::merge::Detection;
use crate::pair::PredictedMarker;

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
    /// A heading that jumps by more than this against a track's prediction
    /// in one frame is held at the prediction for that frame, radians;
    /// infinite: never held.
    pub max_heading_jump_rad: f64,
}

impl Default for IdentityConfig {
    fn default() -> Self {
        IdentityConfig {
            gate_m: 0.15,
            birth_frames: 3,
            lost_frames: 10,
            robot_ids: Vec::new(),
            // A robot turning on the spot at 3 rad/s turns 17 degrees in a
            // 10 Hz frame; a reflection taken for an LED, 47-177.
            max_heading_jump_rad: 40f64.to_radians(),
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
    heading: f64,
    /// Radians per second.
    turn_rate: f64,
    /// The last frame's heading was held at the prediction.
    heading_held: bool,
    t: f64,
    seen_in_a_row: u32,
    unseen: u32,
}

/// The signed angle from `b` to `a`, in [-pi, pi).
fn angle_between(a: f64, b: f64) -> f64 {
    (a - b + PI).rem_euclid(2.0 * PI) - PI
}

impl Track {
    fn predict(&self, t: f64) -> PredictedMarker {
        let dt = t - self.t;
        PredictedMarker {
            x: self.x + self.vx * dt,
            y: self.y + self.vy * dt,
            heading: angle_between(self.heading + self.turn_rate * dt, 0.0),
        }
    }

    /// Takes the detection `det` at `t`; returns the heading to report.
    fn follow(&mut self, t: f64, det: &Detection, max_jump: f64) -> f64 {
        let dt = t - self.t;
        let predicted = self.predict(t).heading;
        let jump = angle_between(det.heading, predicted);
        // Held only for a track that has a heading of its own to hold (seen
        // twice in a row), and never twice in a row.
        let hold = jump.abs() > max_jump && self.seen_in_a_row >= 2 && !self.heading_held;
        let heading = if hold { predicted } else { det.heading };
        if dt > 0.0 {
            self.vx = (det.x - self.x) / dt;
            self.vy = (det.y - self.y) / dt;
            self.turn_rate = if hold || self.heading_held {
                0.0
            } else {
                angle_between(heading, self.heading) / dt
            };
        }
        (self.x, self.y, self.t, self.heading) = (det.x, det.y, t, heading);
        self.heading_held = hold;
        self.seen_in_a_row += 1;
        self.unseen = 0;
        heading
    }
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

    /// Every track's marker predicted at time `t` (seconds), robots and
    /// tracks not yet confirmed alike (constant velocity and turn rate):
    /// what the pairing expects (`pair_leds_known`).
    pub fn predict(&self, t: f64) -> Vec<PredictedMarker> {
        self.tracks.iter().map(|k| k.predict(t)).collect()
    }

    /// The robots of the frame at time `t` (seconds) with these detections.
    pub fn update(&mut self, t: f64, detections: &[Detection]) -> Vec<TrackedRobot> {
        let predicted = self.predict(t);
        let cost = |d: usize, k: usize| {
            (detections[d].x - predicted[k].x).hypot(detections[d].y - predicted[k].y)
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
            let (k, heading) = match *a {
                Some(k) => {
                    matched[k] = true;
                    let max_jump = self.config.max_heading_jump_rad;
                    (k, self.tracks[k].follow(t, det, max_jump))
                }
                None => {
                    self.tracks.push(Track {
                        robot: None,
                        x: det.x,
                        y: det.y,
                        vx: 0.0,
                        vy: 0.0,
                        heading: det.heading,
                        turn_rate: 0.0,
                        heading_held: false,
                        t,
                        seen_in_a_row: 1,
                        unseen: 0,
                    });
                    matched.push(true);
                    (self.tracks.len() - 1, det.heading)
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
                    heading,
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
