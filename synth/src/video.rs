//! Synthetic camera video: robots' red and green LEDs rendered through each
//! camera's Tsai model, written as lossless FFV1-in-MKV video that OpenCV
//! reads, with each camera's calibration, the capture manifest and
//! the truth.
//!
//! What makes a frame realistic here:
//! - a dark floor (level 8 of 255) with sensor noise (sd 2.5 levels per
//!   channel, per pixel, per frame);
//! - each LED a bright core (its colour, saturating: the core clips at 255
//!   as a real sensor's does) with a wider, dimmer bloom around it;
//! - the LEDs 5 cm apart at the marker height, red behind and green ahead
//!   of the robot's centre;
//! - the metal walls (y = 0 and y = 4 m) reflecting LEDs within 40 cm of
//!   them: a dimmer, smeared false blob at the LED's mirror image, to be
//!   rejected by the tracker;
//! - the cameras overlapping, so that robots are seen twice near the
//!   borders;
//! - optionally, static reflections on the floor ([`FloorReflection`]): a
//!   red or green spot that does not move, as a lamp or a lit wall leaves
//!   on a glossy floor, for the tracker to tell from a robot's LED.

use std::collections::BTreeMap;
use std::f64::consts::TAU;
use std::io::Write as _;
use std::path::{Path, PathBuf};

use calib::tsai::TsaiCamera;
use datasets::{Arena, Run};
use lab::LAB_CAMERAS;
use opencv::core::{Mat, Size};
use opencv::prelude::*;
use opencv::videoio;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use sim::wrap_angle;

use crate::cameras::{write_capture_manifest, NamedCamera};
use crate::error::SynthError;

/// One robot's true path: (t, x, y, heading) in time order.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotPath {
    /// The robot's id.
    pub robot: u32,
    /// Its poses.
    pub poses: Vec<(f64, f64, f64, f64)>,
}

/// Each robot's path in `run`: its poses in the file's order, the robots
/// by id.
pub fn robot_paths(run: &Run) -> Vec<RobotPath> {
    let mut paths: BTreeMap<u32, Vec<(f64, f64, f64, f64)>> = BTreeMap::new();
    for p in &run.poses {
        paths
            .entry(p.robot)
            .or_default()
            .push((p.t, p.x, p.y, p.heading));
    }
    paths
        .into_iter()
        .map(|(robot, poses)| RobotPath { robot, poses })
        .collect()
}

impl RobotPath {
    /// The pose at `t` (linear between poses, heading the nearer pose's);
    /// `None` outside the path.
    pub fn at(&self, t: f64) -> Option<(f64, f64, f64)> {
        let i = self.poses.partition_point(|p| p.0 <= t);
        if i == 0 || (i == self.poses.len() && self.poses[i - 1].0 < t) {
            return (self.poses.first()?.0 == t)
                .then(|| (self.poses[0].1, self.poses[0].2, self.poses[0].3));
        }
        let a = self.poses[i - 1];
        let Some(&b) = self.poses.get(i) else {
            return Some((a.1, a.2, a.3));
        };
        let w = (t - a.0) / (b.0 - a.0);
        let heading = if w < 0.5 { a.3 } else { b.3 };
        Some((a.1 + w * (b.1 - a.1), a.2 + w * (b.2 - a.2), heading))
    }
}

/// How the video is rendered.
#[derive(Debug, Clone, PartialEq)]
pub struct VideoPlan {
    /// Frames per second; frame n is at t = n / fps.
    pub fps: f64,
    /// Seconds of video.
    pub seconds: f64,
    /// Noise and reflections.
    pub seed: u64,
    /// LED height above the floor, metres.
    pub marker_height_m: f64,
    /// Red-green LED distance, metres.
    pub led_spacing_m: f64,
    /// Detection noise of the floor: sensor noise sd, grey levels.
    pub noise_sd: f64,
    /// Render wall reflections.
    pub reflections: bool,
    /// The floor (walls at y = 0 and y = floor.1).
    pub floor_m: (f64, f64),
    /// Static reflections on the floor (none in the lab's plan).
    pub floor_reflections: Vec<FloorReflection>,
}

/// A static reflection on the floor: a round spot of one LED colour that
/// stays where it is.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FloorReflection {
    /// World position on the floor (z = 0), metres.
    pub x: f64,
    /// World position on the floor, metres.
    pub y: f64,
    /// Red (else green).
    pub red: bool,
    /// Brightness as a share of an LED's core, (0, 1].
    pub strength: f64,
}

impl VideoPlan {
    /// The lab's settings: 10 Hz, LEDs 10 cm up ([`lab::LAB_CAMERAS`]) and
    /// 5 cm apart, the lab's floor ([`Arena::LAB`]).
    pub fn lab(seconds: f64, seed: u64) -> Self {
        VideoPlan {
            fps: 10.0,
            seconds,
            seed,
            marker_height_m: LAB_CAMERAS.marker_height_m,
            led_spacing_m: 0.05,
            noise_sd: 2.5,
            reflections: true,
            floor_m: (Arena::LAB.length_m, Arena::LAB.width_m),
            floor_reflections: Vec::new(),
        }
    }

    /// Frames of each camera's video: frame n is at n / fps, up to `seconds`.
    pub fn frames(&self) -> u64 {
        (self.seconds * self.fps).round() as u64
    }

    /// Checks that the plan can be rendered: the error names the field and
    /// the values allowed. [`write_videos`] calls it.
    pub fn validate(&self) -> Result<(), SynthError> {
        const PLAN: &str = "video plan";
        SynthError::check_up_to(PLAN, "fps", self.fps, 200.0)?;
        SynthError::check_up_to(PLAN, "seconds", self.seconds, 3600.0)?;
        for r in &self.floor_reflections {
            SynthError::check(
                r.strength > 0.0 && r.strength <= 1.0,
                PLAN,
                "floor_reflections.strength",
                "in (0, 1]",
                r.strength,
            )?;
            SynthError::check(
                r.x.is_finite() && r.y.is_finite(),
                PLAN,
                "floor_reflections.x, y",
                "finite",
                format!("({}, {})", r.x, r.y),
            )?;
        }
        SynthError::check(
            self.noise_sd.is_finite() && self.noise_sd >= 0.0,
            PLAN,
            "noise_sd",
            "finite and not negative",
            self.noise_sd,
        )
    }
}

/// The most robots [`random_walks`] sends over the floor.
pub const MAX_RANDOM_WALKS: u32 = 50;

/// Robots on random walks over the floor that cross each other: each
/// drives at 10-20 cm/s, turning smoothly at random, and turns back from
/// 30 cm before a wall. `robots` is 1 to [`MAX_RANDOM_WALKS`].
pub fn random_walks(
    robots: u32,
    seconds: f64,
    seed: u64,
    floor_m: (f64, f64),
) -> Result<Vec<RobotPath>, SynthError> {
    SynthError::check(
        (1..=MAX_RANDOM_WALKS).contains(&robots),
        "random walks",
        "robots",
        format!("within 1..{MAX_RANDOM_WALKS}"),
        robots,
    )?;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let dt = 0.02;
    Ok((0..robots)
        .map(|robot| {
            let (mut x, mut y) = (
                1.0 + rng.random::<f64>() * (floor_m.0 - 2.0),
                0.8 + rng.random::<f64>() * (floor_m.1 - 1.6),
            );
            let mut heading = rng.random::<f64>() * TAU;
            let speed = 0.1 + 0.1 * rng.random::<f64>();
            let mut turn = 0.0;
            let mut poses = Vec::new();
            let steps = (seconds / dt).ceil() as usize;
            for k in 0..=steps {
                poses.push((k as f64 * dt, x, y, heading));
                turn = 0.98 * turn + 0.05 * (rng.random::<f64>() - 0.5);
                let (nx, ny) = (
                    x + speed * dt * heading.cos(),
                    y + speed * dt * heading.sin(),
                );
                let margin = 0.3;
                if nx < margin || nx > floor_m.0 - margin || ny < margin || ny > floor_m.1 - margin
                {
                    // Turn towards the floor's middle.
                    let to_centre = (floor_m.1 / 2.0 - y).atan2(floor_m.0 / 2.0 - x);
                    heading += 0.2 * wrap_angle(to_centre - heading).signum();
                } else {
                    heading += turn;
                    (x, y) = (nx, ny);
                }
                heading = wrap_angle(heading);
            }
            RobotPath { robot, poses }
        })
        .collect())
}

/// Adds a Gaussian spot of `amplitude` (per channel, BGR) and `sigma`
/// pixels at image point (u, v) to a float frame.
fn add_spot(
    frame: &mut [f32],
    w: usize,
    h: usize,
    (u, v): (f64, f64),
    sigma: (f64, f64, f64),
    amplitude: [f64; 3],
) {
    // sigma: along the image x, along y, and their correlation's rotation.
    let (sx, sy, angle) = sigma;
    let reach = (3.5 * sx.max(sy)).ceil() as i64;
    let (ca, sa) = (angle.cos(), angle.sin());
    for y in (v as i64 - reach).max(0)..=(v as i64 + reach).min(h as i64 - 1) {
        for x in (u as i64 - reach).max(0)..=(u as i64 + reach).min(w as i64 - 1) {
            let (dx, dy) = (x as f64 + 0.5 - u, y as f64 + 0.5 - v);
            let (a, b) = (ca * dx + sa * dy, -sa * dx + ca * dy);
            let g = (-(a * a) / (2.0 * sx * sx) - (b * b) / (2.0 * sy * sy)).exp();
            if g < 1e-3 {
                continue;
            }
            let i = 3 * (y as usize * w + x as usize);
            for c in 0..3 {
                frame[i + c] += (amplitude[c] * g) as f32;
            }
        }
    }
}

const RED: [f64; 3] = [30.0, 45.0, 330.0];
const GREEN: [f64; 3] = [45.0, 320.0, 35.0];

/// One camera's frame at time `t`, BGR bytes.
pub fn render_frame(
    camera: &TsaiCamera,
    robots: &[RobotPath],
    t: f64,
    plan: &VideoPlan,
    rng: &mut ChaCha8Rng,
) -> Vec<u8> {
    let (w, h) = (
        camera.sensor.width_px as usize,
        camera.sensor.height_px as usize,
    );
    let noise = Normal::new(8.0, plan.noise_sd.max(0.0)).expect("finite noise");
    let mut frame: Vec<f32> = (0..3 * w * h).map(|_| noise.sample(rng) as f32).collect();
    for r in &plan.floor_reflections {
        if let Some(p) = camera.world_to_image(r.x, r.y, 0.0) {
            let colour = if r.red { RED } else { GREEN };
            add_spot(
                &mut frame,
                w,
                h,
                p,
                (1.3, 1.3, 0.0),
                colour.map(|c| r.strength * c),
            );
        }
    }
    let z = plan.marker_height_m;
    for path in robots {
        let Some((x, y, heading)) = path.at(t) else {
            continue;
        };
        let (dx, dy) = (
            plan.led_spacing_m / 2.0 * heading.cos(),
            plan.led_spacing_m / 2.0 * heading.sin(),
        );
        for (lx, ly, colour) in [(x - dx, y - dy, RED), (x + dx, y + dy, GREEN)] {
            if let Some(p) = camera.world_to_image(lx, ly, z) {
                // The core saturates; the bloom spreads dimmer around it.
                add_spot(&mut frame, w, h, p, (1.3, 1.3, 0.0), colour);
                add_spot(
                    &mut frame,
                    w,
                    h,
                    p,
                    (3.0, 3.0, 0.0),
                    colour.map(|c| 0.18 * c),
                );
            }
            if plan.reflections {
                for (wall, mirrored) in [(0.0, -ly), (plan.floor_m.1, 2.0 * plan.floor_m.1 - ly)] {
                    if (ly - wall).abs() < 0.4 {
                        if let Some(p) = camera.world_to_image(lx, mirrored, z) {
                            // Smeared along the image direction of the wall.
                            let along = camera
                                .world_to_image(lx + 0.1, mirrored, z)
                                .map_or(0.0, |q| (q.1 - p.1).atan2(q.0 - p.0));
                            add_spot(
                                &mut frame,
                                w,
                                h,
                                p,
                                (6.0, 1.2, along),
                                colour.map(|c| 0.45 * c),
                            );
                        }
                    }
                }
            }
        }
    }
    frame
        .iter()
        .map(|v| v.round().clamp(0.0, 255.0) as u8)
        .collect()
}

/// Renders every camera's video of `robots` into `dir`: `CAMERA.mkv`
/// (FFV1, lossless), `CAMERA.toml` (its true calibration), `session.toml`
/// and `truth.csv` (`frame,t,robot,x,y,heading` for every frame and robot
/// on the floor). Returns the files written. The plan is checked first
/// ([`VideoPlan::validate`]).
pub fn write_videos(
    dir: &Path,
    cameras: &[NamedCamera],
    robots: &[RobotPath],
    plan: &VideoPlan,
    mut progress: impl FnMut(usize, usize),
) -> Result<Vec<PathBuf>, SynthError> {
    plan.validate()?;
    std::fs::create_dir_all(dir).map_err(SynthError::io(dir))?;
    let frames = plan.frames() as usize;
    let mut files = write_capture_manifest(dir, cameras, plan.fps, plan.marker_height_m, |name| {
        format!("{name}.mkv")
    })?;
    let failed = |path: &Path, e: opencv::Error| SynthError::Io {
        path: path.to_path_buf(),
        source: std::io::Error::other(e.to_string()),
    };
    for (k, cam) in cameras.iter().enumerate() {
        let path = dir.join(format!("{}.mkv", cam.name));
        let (w, h) = (
            cam.camera.sensor.width_px as usize,
            cam.camera.sensor.height_px as usize,
        );
        let fourcc =
            videoio::VideoWriter::fourcc('F', 'F', 'V', '1').map_err(|e| failed(&path, e))?;
        let mut writer = videoio::VideoWriter::new(
            path.to_str().unwrap_or_default(),
            fourcc,
            plan.fps,
            Size::new(w as i32, h as i32),
            true,
        )
        .map_err(|e| failed(&path, e))?;
        if !writer.is_opened().map_err(|e| failed(&path, e))? {
            return Err(SynthError::Io {
                path,
                source: std::io::Error::other(
                    "OpenCV cannot write FFV1 video here (no ffmpeg backend?)",
                ),
            });
        }
        let mut rng = ChaCha8Rng::seed_from_u64(plan.seed ^ (0x5eed_0000 + k as u64));
        for n in 0..frames {
            let bgr = render_frame(&cam.camera, robots, n as f64 / plan.fps, plan, &mut rng);
            let flat = Mat::new_rows_cols_with_data(h as i32, 3 * w as i32, &bgr)
                .map_err(|e| failed(&path, e))?;
            let image = flat.reshape(3, h as i32).map_err(|e| failed(&path, e))?;
            writer.write(&image).map_err(|e| failed(&path, e))?;
            progress(k * frames + n + 1, cameras.len() * frames);
        }
        writer.release().map_err(|e| failed(&path, e))?;
        files.push(path);
    }
    let path = dir.join("truth.csv");
    let mut out =
        std::io::BufWriter::new(std::fs::File::create(&path).map_err(SynthError::io(&path))?);
    let io = |e| SynthError::Io {
        path: path.clone(),
        source: e,
    };
    writeln!(out, "frame,t,robot,x,y,heading").map_err(io)?;
    for n in 0..frames {
        let t = n as f64 / plan.fps;
        for r in robots {
            if let Some((x, y, heading)) = r.at(t) {
                writeln!(out, "{n},{t},{},{x:.6},{y:.6},{heading:.6}", r.robot).map_err(io)?;
            }
        }
    }
    out.flush().map_err(io)?;
    files.push(path);
    Ok(files)
}

/// A camera's frame of the robots at `poses` (id, x, y, heading), rendered
/// as [`render_frame`] does; a camera that sees none of their LEDs gets the
/// plain dark floor without noise (nothing to find there, and rendering the
/// noise of six cameras would cost more than the tracking).
pub fn render_live_frame(
    camera: &TsaiCamera,
    poses: &[(u32, f64, f64, f64)],
    plan: &VideoPlan,
    rng: &mut ChaCha8Rng,
) -> Vec<u8> {
    let (w, h) = (
        camera.sensor.width_px as f64,
        camera.sensor.height_px as f64,
    );
    let in_view = |x: f64, y: f64, z: f64| {
        camera
            .world_to_image(x, y, z)
            .is_some_and(|(u, v)| u > -20.0 && v > -20.0 && u < w + 20.0 && v < h + 20.0)
    };
    let seen = poses
        .iter()
        .any(|&(_, x, y, _)| in_view(x, y, plan.marker_height_m))
        || plan
            .floor_reflections
            .iter()
            .any(|r| in_view(r.x, r.y, 0.0));
    if !seen {
        return vec![8; 3 * w as usize * h as usize];
    }
    let paths: Vec<RobotPath> = poses
        .iter()
        .map(|&(robot, x, y, heading)| RobotPath {
            robot,
            poses: vec![(0.0, x, y, heading)],
        })
        .collect();
    render_frame(camera, &paths, 0.0, plan, rng)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_run_gives_each_robot_its_own_poses_in_order() {
        let sweep = sim::Sweep::parse(
            r#"
            name = "paths"
            seed = 5
            [[configuration]]
            label = "team"
            algorithm = { kind = "surge-spiral", d_gap_m = 0.3, d_lost_m = 0.4 }
            plume = { model = "straight" }
            team = { size = 3, start_x_m = [14.8, 15.4] }
            "#,
        )
        .unwrap();
        let planned = &sweep.plan()[0];
        let run = sim::simulate_run(&sweep.configurations[0], &sweep.context(planned)).unwrap();
        let paths = robot_paths(&run);
        let mut robots: Vec<u32> = run.poses.iter().map(|p| p.robot).collect();
        robots.sort();
        robots.dedup();
        assert_eq!(robots.len(), 3);
        assert_eq!(paths.iter().map(|p| p.robot).collect::<Vec<_>>(), robots);
        for path in &paths {
            let own: Vec<(f64, f64, f64, f64)> = run
                .poses
                .iter()
                .filter(|p| p.robot == path.robot)
                .map(|p| (p.t, p.x, p.y, p.heading))
                .collect();
            assert_eq!(path.poses, own);
        }
    }

    #[test]
    fn a_plan_that_cannot_be_rendered_is_refused_before_anything_is_written() {
        assert!(VideoPlan::lab(20.0, 1).validate().is_ok());
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("video");
        for (plan, field) in [
            (VideoPlan::lab(0.0, 1), "seconds"),
            (VideoPlan::lab(3601.0, 1), "seconds"),
            (
                VideoPlan {
                    fps: 0.0,
                    ..VideoPlan::lab(1.0, 1)
                },
                "fps",
            ),
            (
                VideoPlan {
                    fps: 201.0,
                    ..VideoPlan::lab(1.0, 1)
                },
                "fps",
            ),
            (
                VideoPlan {
                    noise_sd: f64::NAN,
                    ..VideoPlan::lab(1.0, 1)
                },
                "noise_sd",
            ),
        ] {
            match write_videos(&out, &[], &[], &plan, |_, _| {}) {
                Err(SynthError::OutOfRange { field: f, .. }) => assert_eq!(f, field),
                other => panic!("{field}: {other:?}"),
            }
        }
        assert!(!out.exists());
        assert_eq!(VideoPlan::lab(2.5, 1).frames(), 25);
    }

    #[test]
    fn random_walks_are_one_to_fifty_robots() {
        let floor = (18.0, 4.0);
        assert_eq!(random_walks(50, 0.1, 1, floor).unwrap().len(), 50);
        for robots in [0, 51] {
            let err = random_walks(robots, 0.1, 1, floor).unwrap_err();
            assert_eq!(
                err.to_string(),
                format!("random walks: robots must be within 1..50, got {robots}")
            );
        }
    }
}
