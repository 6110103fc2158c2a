//! Synthetic rose patterns (thesis 2.1.8.3): a Khepera III drives about 49
//! overlapping circles over the floor and three reference circles from
//! marked points, its odometry recording each circle with the errors of a
//! calibrated robot, the cameras recording its image track.
//!
//! What makes a pattern realistic here:
//! - the robot is steered along the planned circles by its true pose (as an
//!   operator or the camera system would), so the true paths cover the
//!   floor as planned, while its odometry integrates encoder ticks with
//!   the nominal wheel radii;
//! - the true wheels differ from the nominal ones: a right/left diameter
//!   mismatch (0.03 mm by default: what remains after calibrating a
//!   robot; an uncalibrated one has about 0.08 mm) and a common scale
//!   error (0.15 %), so odometry circles are bent and of the wrong length;
//! - encoders quantise to 2764 ticks per wheel turn, wheels slip a little
//!   (0.1 % of each step, random);
//! - the cameras see the marker through their true Tsai models with 0.5 px
//!   of detection noise and 1 % of frames lost, and only inside their
//!   images; camera frames and odometry samples are not simultaneous.

use std::f64::consts::{PI, TAU};
use std::path::{Path, PathBuf};

use calib::rose::{
    write_odometry, write_references, write_track, write_truth, OdometrySample, Reference,
    RoseCamera, RoseManifest, TrackSample, ROSE_FORMAT,
};
use datasets::Arena;
use lab::LAB_CAMERAS;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use sim::{wrap_angle, KHEPERA3_WHEEL_BASE_M};

use crate::cameras::{write_camera_session, NamedCamera};
use crate::error::SynthError;

/// How a synthetic rose pattern is driven and recorded.
#[derive(Debug, Clone, PartialEq)]
pub struct RosePlan {
    /// Seeds the slip, encoder phase, detection noise and dropouts.
    pub seed: u64,
    /// The floor, metres.
    pub floor_m: (f64, f64),
    /// Circles of the pattern (besides the three reference circles).
    pub circles: usize,
    /// Their radius, metres.
    pub radius_m: f64,
    /// The reference circles' marked start points, metres; each is driven
    /// counter-clockwise from there.
    pub references: Vec<(f64, f64)>,
    /// Forward speed, m/s.
    pub speed_m_s: f64,
    /// Nominal wheel diameter, metres.
    pub wheel_diameter_m: f64,
    /// Wheel base, metres.
    pub wheel_base_m: f64,
    /// True right minus left wheel diameter, mm.
    pub diameter_mismatch_mm: f64,
    /// True common wheel scale minus 1.
    pub scale_error: f64,
    /// Encoder ticks per wheel turn.
    pub ticks_per_turn: f64,
    /// Random slip, relative standard deviation of each wheel's step.
    pub slip_sd: f64,
    /// Odometry samples per second.
    pub odometry_hz: f64,
    /// Camera frames per second.
    pub camera_hz: f64,
    /// Time of the first camera frame, seconds.
    pub camera_phase_s: f64,
    /// Detection noise, pixels (standard deviation per coordinate).
    pub pixel_noise_px: f64,
    /// Fraction of camera frames lost.
    pub dropout: f64,
    /// LED height above the floor, metres.
    pub marker_height_m: f64,
}

impl RosePlan {
    /// The lab's pattern: 49 circles of 1.15 m radius in two staggered rows
    /// over the 18 m x 4 m floor ([`Arena::LAB`]), references at (2, 1),
    /// (9, 3), (16, 1).
    pub fn lab(seed: u64) -> Self {
        RosePlan {
            seed,
            floor_m: (Arena::LAB.length_m, Arena::LAB.width_m),
            circles: 49,
            radius_m: 1.15,
            references: vec![(2.0, 1.0), (9.0, 3.0), (16.0, 1.0)],
            speed_m_s: 0.15,
            wheel_diameter_m: 0.041,
            wheel_base_m: KHEPERA3_WHEEL_BASE_M,
            diameter_mismatch_mm: 0.03,
            scale_error: 0.0015,
            ticks_per_turn: 2764.0,
            slip_sd: 0.001,
            odometry_hz: 20.0,
            camera_hz: 10.0,
            camera_phase_s: 0.037,
            pixel_noise_px: 0.5,
            dropout: 0.01,
            marker_height_m: LAB_CAMERAS.marker_height_m,
        }
    }

    /// The circles to drive: (centre, start angle on the circle), the
    /// reference circles first.
    fn circle_plan(&self) -> Vec<((f64, f64), f64)> {
        let r = self.radius_m;
        let (w, h) = self.floor_m;
        let mut out = Vec::new();
        for &(x, y) in &self.references {
            // Start at the circle's bottom, or its top near the far wall.
            if y + 2.0 * r <= h - 0.1 {
                out.push(((x, y + r), -PI / 2.0));
            } else {
                out.push(((x, y - r), PI / 2.0));
            }
        }
        // Two staggered rows, driven as a serpentine so transits are short.
        let margin = 0.15;
        let rows = [margin + r, h - margin - r];
        let (x0, x1) = (margin + r, w - margin - r);
        let first_row = self.circles.div_ceil(2);
        let second_row = self.circles - first_row;
        let spacing = (x1 - x0) / (first_row.max(2) - 1) as f64;
        for k in 0..first_row {
            out.push(((x0 + k as f64 * spacing, rows[0]), -PI / 2.0));
        }
        for k in (0..second_row).rev() {
            out.push(((x0 + (k as f64 + 0.5) * spacing, rows[1]), PI / 2.0));
        }
        out
    }
}

/// A synthetic rose-pattern recording.
#[derive(Debug, Clone)]
pub struct RoseRecording {
    /// The robot's odometry.
    pub odometry: Vec<OdometrySample>,
    /// Each camera's image track.
    pub tracks: Vec<Vec<TrackSample>>,
    /// True marker positions (t, x, y), 50 per second.
    pub truth: Vec<(f64, f64, f64)>,
    /// The references: the reference circles' marked points.
    pub references: Vec<Reference>,
    /// The true odometry factors: (scale, right/left imbalance) that turn
    /// recorded wheel travels into true ones.
    pub true_factors: (f64, f64),
}

enum Leg {
    GoTo { target: (f64, f64), heading: f64 },
    Circle { centre: (f64, f64), id: i64 },
}

/// Robot state: true pose, odometry pose, encoder angles.
struct Robot {
    x: f64,
    y: f64,
    theta: f64,
    odo: (f64, f64, f64),
    wheel_angle: [f64; 2],
    ticks: [i64; 2],
}

/// Drives the plan's pattern under `cameras`.
pub fn simulate_rose(cameras: &[NamedCamera], plan: &RosePlan) -> RoseRecording {
    const DT: f64 = 0.01;
    let mut rng = ChaCha8Rng::seed_from_u64(plan.seed);
    let slip = Normal::new(0.0, plan.slip_sd.max(0.0)).expect("finite sd");
    let pixel = Normal::new(0.0, plan.pixel_noise_px.max(0.0)).expect("finite sd");
    let nominal_r = plan.wheel_diameter_m / 2.0;
    let half_mismatch = plan.diameter_mismatch_mm * 1e-3 / 4.0;
    let true_r = [
        nominal_r * (1.0 + plan.scale_error) - half_mismatch, // left
        nominal_r * (1.0 + plan.scale_error) + half_mismatch, // right
    ];
    let b = plan.wheel_base_m;
    let circles = plan.circle_plan();
    let r = plan.radius_m;
    let start = |(c, a): ((f64, f64), f64)| ((c.0 + r * a.cos(), c.1 + r * a.sin()), a + PI / 2.0);
    let mut legs = Vec::new();
    for (id, &circle) in circles.iter().enumerate() {
        let (p, heading) = start(circle);
        if id > 0 {
            legs.push(Leg::GoTo { target: p, heading });
        }
        legs.push(Leg::Circle {
            centre: circle.0,
            id: id as i64,
        });
    }
    let (p0, h0) = start(circles[0]);
    let mut robot = Robot {
        x: p0.0,
        y: p0.1,
        theta: h0,
        odo: (0.0, 0.0, 0.0),
        wheel_angle: [0.0; 2],
        ticks: [0; 2],
    };
    let mut rec = RoseRecording {
        odometry: Vec::new(),
        tracks: vec![Vec::new(); cameras.len()],
        truth: Vec::new(),
        references: Vec::new(),
        true_factors: (0.0, 0.0),
    };
    let tick_m = TAU * nominal_r / plan.ticks_per_turn;
    let mut step: u64 = 0;
    let odometry_every = (1.0 / (plan.odometry_hz * DT)).round().max(1.0) as u64;
    let truth_every = 2;
    let mut next_frame = plan.camera_phase_s;
    let mut frame: usize = 0;
    for leg in &legs {
        let mut swept = 0.0;
        let mut previous_angle = f64::NAN;
        let mut phase = 0;
        let label = match leg {
            Leg::Circle { id, .. } => *id,
            Leg::GoTo { .. } => -1,
        };
        if let Leg::Circle { id, .. } = leg {
            if (*id as usize) < plan.references.len() {
                let (x, y) = plan.references[*id as usize];
                rec.references.push(Reference {
                    circle: *id,
                    x,
                    y,
                    t: None,
                });
            }
        }
        if label >= 0 {
            // The robot records the pose it starts a circle from (for a
            // reference circle: the marked point).
            let t = step as f64 * DT;
            let sample = OdometrySample {
                t,
                circle: label,
                x: robot.odo.0,
                y: robot.odo.1,
                heading: robot.odo.2,
            };
            match rec.odometry.last_mut() {
                Some(last) if last.t == t => *last = sample,
                _ => rec.odometry.push(sample),
            }
        }
        let mut first_sample = true;
        // A leg longer than this many steps is a plan that cannot be driven
        // (a degenerate radius or target); end it rather than hang.
        let mut budget: u64 = 2_000_000;
        loop {
            budget -= 1;
            if budget == 0 {
                break;
            }
            // The controller, on the true pose.
            let (v, omega, done) = match *leg {
                Leg::Circle { centre, .. } => {
                    let (dx, dy) = (robot.x - centre.0, robot.y - centre.1);
                    let angle = dy.atan2(dx);
                    if previous_angle.is_finite() {
                        swept += wrap_angle(angle - previous_angle);
                    }
                    previous_angle = angle;
                    let radial = dx.hypot(dy) - r;
                    let wanted = angle + PI / 2.0 + (radial / 0.2).atan();
                    let v = plan.speed_m_s;
                    (
                        v,
                        v / r + 3.0 * wrap_angle(wanted - robot.theta),
                        swept >= TAU,
                    )
                }
                Leg::GoTo { target, heading } => {
                    let (dx, dy) = (target.0 - robot.x, target.1 - robot.y);
                    let distance = dx.hypot(dy);
                    let toward = wrap_angle(dy.atan2(dx) - robot.theta);
                    if phase == 0 && (distance < 0.002 || toward.abs() < 0.03) {
                        phase = 1;
                    }
                    if phase == 1 && distance < 0.002 {
                        phase = 2;
                    }
                    match phase {
                        0 => (0.0, toward.signum() * toward.abs().min(0.3) * 3.0, false),
                        1 => (
                            plan.speed_m_s.min(0.8 * distance + 0.005) * toward.cos().max(0.0),
                            3.0 * toward,
                            false,
                        ),
                        _ => {
                            let turn = wrap_angle(heading - robot.theta);
                            (
                                0.0,
                                3.0 * turn.signum() * turn.abs().min(0.3),
                                turn.abs() < 0.002,
                            )
                        }
                    }
                }
            };
            if done && !first_sample {
                break;
            }
            first_sample = false;
            // Wheels: commanded angular speeds from the nominal geometry.
            let commanded = [
                (v - omega * b / 2.0) / nominal_r,
                (v + omega * b / 2.0) / nominal_r,
            ];
            let mut travel = [0.0; 2];
            let mut measured = [0.0; 2];
            for w in 0..2 {
                let turn = commanded[w] * DT;
                travel[w] = turn * true_r[w] * (1.0 + slip.sample(&mut rng));
                robot.wheel_angle[w] += turn;
                let ticks = (robot.wheel_angle[w] / TAU * plan.ticks_per_turn).floor() as i64;
                measured[w] = (ticks - robot.ticks[w]) as f64 * tick_m;
                robot.ticks[w] = ticks;
            }
            let (x_before, y_before) = (robot.x, robot.y);
            let ds = (travel[0] + travel[1]) / 2.0;
            let dth = (travel[1] - travel[0]) / b;
            let mid = robot.theta + dth / 2.0;
            robot.x += ds * mid.cos();
            robot.y += ds * mid.sin();
            robot.theta = wrap_angle(robot.theta + dth);
            let (ox, oy, oth) = robot.odo;
            let ds = (measured[0] + measured[1]) / 2.0;
            let dth = (measured[1] - measured[0]) / b;
            let mid = oth + dth / 2.0;
            robot.odo = (
                ox + ds * mid.cos(),
                oy + ds * mid.sin(),
                wrap_angle(oth + dth),
            );
            step += 1;
            let t = step as f64 * DT;
            // Camera frames between the last step and this one.
            while next_frame <= t {
                let w = 1.0 - (t - next_frame) / DT;
                let (x, y) = (
                    x_before + w * (robot.x - x_before),
                    y_before + w * (robot.y - y_before),
                );
                for (k, cam) in cameras.iter().enumerate() {
                    if rng.random::<f64>() < plan.dropout {
                        continue;
                    }
                    let Some((u, v)) = cam.camera.world_to_image(x, y, plan.marker_height_m) else {
                        continue;
                    };
                    let (u, v) = (u + pixel.sample(&mut rng), v + pixel.sample(&mut rng));
                    let (width, height) = (
                        cam.camera.sensor.width_px as f64,
                        cam.camera.sensor.height_px as f64,
                    );
                    if (0.0..width - 1.0).contains(&u) && (0.0..height - 1.0).contains(&v) {
                        rec.tracks[k].push(TrackSample {
                            t: next_frame,
                            x_image: u,
                            y_image: v,
                            line: 0,
                        });
                    }
                }
                frame += 1;
                next_frame = plan.camera_phase_s + frame as f64 / plan.camera_hz;
            }
            if step.is_multiple_of(truth_every) {
                rec.truth.push((t, robot.x, robot.y));
            }
            if step.is_multiple_of(odometry_every) {
                rec.odometry.push(OdometrySample {
                    t,
                    circle: label,
                    x: robot.odo.0,
                    y: robot.odo.1,
                    heading: robot.odo.2,
                });
            }
        }
    }
    // The truth covers every odometry and camera time.
    let t = step as f64 * DT;
    if rec.truth.last().is_some_and(|s| s.0 < t) {
        rec.truth.push((t, robot.x, robot.y));
    }
    // Recorded travel d times scale (1 +- e) is the true travel.
    let (left, right) = (true_r[0] / nominal_r, true_r[1] / nominal_r);
    rec.true_factors = ((left + right) / 2.0, (right - left) / (right + left));
    rec
}

/// Writes a recording as a rose-pattern session in `dir`: `rose.toml`,
/// `odometry.csv`, `references.toml`, one `CAMERA.csv` track per camera,
/// `truth.csv` (`t,x,y`) and the true calibrations with their session
/// manifest under `dir/truth/`. Returns the files written.
pub fn write_rose(
    dir: &Path,
    cameras: &[NamedCamera],
    plan: &RosePlan,
    rec: &RoseRecording,
) -> Result<Vec<PathBuf>, SynthError> {
    std::fs::create_dir_all(dir).map_err(SynthError::io(dir))?;
    let odometry = dir.join("odometry.csv");
    write_odometry(&odometry, &rec.odometry)?;
    let references = dir.join("references.toml");
    write_references(&references, &rec.references)?;
    let mut files = vec![odometry, references];
    let mut manifest = RoseManifest {
        format: ROSE_FORMAT.into(),
        odometry: "odometry.csv".into(),
        references: "references.toml".into(),
        marker_height_m: plan.marker_height_m,
        wheel_base_m: Some(plan.wheel_base_m),
        camera: Vec::new(),
    };
    for (cam, track) in cameras.iter().zip(&rec.tracks) {
        let name = format!("{}.csv", cam.name);
        let path = dir.join(&name);
        write_track(&path, track)?;
        files.push(path);
        // What a lab states: the lens's nominal focal length (to 0.1 mm)
        // and the height measured with a tape (to 1 cm).
        let s = cam.camera.sensor;
        manifest.camera.push(RoseCamera {
            name: cam.name.clone(),
            track: name.into(),
            image_size: [s.width_px, s.height_px],
            pixel_size_mm: s.dx_mm,
            focal_mm: Some((cam.camera.params.f * 10.0).round() / 10.0),
            camera_height_m: Some((cam.camera.params.lens_height() * 100.0).round() / 100.0),
            camera_height_range_m: None,
            particle: None,
        });
    }
    let path = dir.join("rose.toml");
    manifest.write(&path)?;
    files.push(path);
    let path = dir.join("truth.csv");
    write_truth(&path, &rec.truth)?;
    files.push(path);
    files.extend(write_camera_session(
        &dir.join("truth"),
        cameras,
        plan.camera_hz,
        plan.marker_height_m,
        |name| format!("../{name}.mkv"),
    )?);
    Ok(files)
}
