//! Synthetic camera video: robots' red and green LEDs rendered through each
//! camera's Tsai model, written as lossless FFV1-in-MKV video that OpenCV
//! reads, with each camera's calibration, the camera session manifest and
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
//!   borders.

use std::f64::consts::TAU;
use std::io::Write as _;
use std::path::{Path, PathBuf};

use calib::tsai::TsaiCamera;
use datasets::Arena;
use lab::LAB_CAMERAS;
use opencv::core::{Mat, Size};
use opencv::prelude::*;
use opencv::videoio;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use sim::wrap_angle;

use crate::cameras::{write_camera_session, NamedCamera};
use crate::error::SynthError;

/// One robot's true path: (t, x, y, heading) in time order.
#[derive(Debug, Clone, PartialEq)]
pub struct RobotPath {
    /// The robot's id.
    pub robot: u32,
    /// Its poses.
    pub poses: Vec<(f64, f64, f64, f64)>,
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
        }
    }
}

/// Robots on random walks over the floor that cross each other: each
/// drives at 10-20 cm/s, turning smoothly at random, and turns back from
/// 30 cm before a wall.
pub fn random_walks(robots: u32, seconds: f64, seed: u64, floor_m: (f64, f64)) -> Vec<RobotPath> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let dt = 0.02;
    (0..robots)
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
        .collect()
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
/// on the floor). Returns the files written.
pub fn write_videos(
    dir: &Path,
    cameras: &[NamedCamera],
    robots: &[RobotPath],
    plan: &VideoPlan,
    mut progress: impl FnMut(usize, usize),
) -> Result<Vec<PathBuf>, SynthError> {
    std::fs::create_dir_all(dir).map_err(SynthError::io(dir))?;
    let frames = (plan.seconds * plan.fps).round() as usize;
    let mut files = write_camera_session(dir, cameras, plan.fps, plan.marker_height_m, |name| {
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
    let seen = poses.iter().any(|&(_, x, y, _)| {
        camera
            .world_to_image(x, y, plan.marker_height_m)
            .is_some_and(|(u, v)| u > -20.0 && v > -20.0 && u < w + 20.0 && v < h + 20.0)
    });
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
