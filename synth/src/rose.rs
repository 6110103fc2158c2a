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

use crate::cameras::{write_capture_manifest, NamedCamera};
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

    /// Checks that the plan can be driven and recorded: the error names
    /// the field and the values allowed. [`simulate_rose`] calls it.
    pub fn validate(&self) -> Result<(), SynthError> {
        const PLAN: &str = "rose plan";
        let m = self.diameter_mismatch_mm;
        SynthError::check(
            m.is_finite() && m.abs() <= 1.0,
            PLAN,
            "diameter_mismatch_mm",
            "within -1..1 mm",
            m,
        )?;
        let px = self.pixel_noise_px;
        SynthError::check(
            px.is_finite() && (0.0..=10.0).contains(&px),
            PLAN,
            "pixel_noise_px",
            "within 0..10",
            px,
        )?;
        SynthError::check(
            (4..=400).contains(&self.circles),
            PLAN,
            "circles",
            "within 4..400",
            self.circles,
        )?;
        let positive = [
            ("radius_m", self.radius_m),
            ("speed_m_s", self.speed_m_s),
            ("wheel_diameter_m", self.wheel_diameter_m),
            ("wheel_base_m", self.wheel_base_m),
            ("ticks_per_turn", self.ticks_per_turn),
            ("odometry_hz", self.odometry_hz),
            ("camera_hz", self.camera_hz),
            ("floor_m.0", self.floor_m.0),
            ("floor_m.1", self.floor_m.1),
        ];
        for (field, value) in positive {
            SynthError::check(
                value.is_finite() && value > 0.0,
                PLAN,
                field,
                "positive",
                value,
            )?;
        }
        SynthError::check(
            self.scale_error.is_finite() && self.scale_error.abs() < 0.5,
            PLAN,
            "scale_error",
            "within -0.5..0.5",
            self.scale_error,
        )?;
        // A first frame far before or after the drive would make the
        // cameras count frames through empty time.
        SynthError::check(
            self.camera_phase_s.is_finite() && (0.0..=60.0).contains(&self.camera_phase_s),
            PLAN,
            "camera_phase_s",
            "within 0..60 s",
            self.camera_phase_s,
        )?;
        SynthError::check(
            self.marker_height_m.is_finite() && (0.0..1.0).contains(&self.marker_height_m),
            PLAN,
            "marker_height_m",
            "within 0..1 m",
            self.marker_height_m,
        )?;
        let fractions = [("slip_sd", self.slip_sd), ("dropout", self.dropout)];
        for (field, value) in fractions {
            SynthError::check(
                (0.0..=1.0).contains(&value),
                PLAN,
                field,
                "within 0..1",
                value,
            )?;
        }
        Ok(())
    }

    /// The legs to drive (a transit to each circle after the first, then
    /// the circle) and the pose the robot starts from.
    fn legs(&self) -> (Vec<Leg>, Pose) {
        let r = self.radius_m;
        let start =
            |(c, a): ((f64, f64), f64)| (c.0 + r * a.cos(), c.1 + r * a.sin(), a + PI / 2.0);
        let circles = self.circle_plan();
        let mut legs = Vec::new();
        for (id, &circle) in circles.iter().enumerate() {
            let (x, y, heading) = start(circle);
            if id > 0 {
                legs.push(Leg::GoTo {
                    target: (x, y),
                    heading,
                });
            }
            legs.push(Leg::Circle {
                centre: circle.0,
                id: id as i64,
            });
        }
        (legs, start(circles[0]))
    }
}

/// A synthetic rose-pattern recording.
#[derive(Debug, Clone)]
pub struct SimulatedRose {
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

/// Time step of the drive, seconds.
const DT: f64 = 0.01;
/// True positions are recorded every this many steps (50 per second).
const TRUTH_EVERY: u64 = 2;
/// A leg that takes this many steps is a plan that cannot be driven (a
/// degenerate radius or target): it is ended rather than hang.
const LEG_BUDGET: u64 = 2_000_000;

/// A pose: x, y (metres), heading (radians).
type Pose = (f64, f64, f64);

/// One leg of the drive plan.
enum Leg {
    /// Turn towards `target`, drive there, turn to `heading`.
    GoTo { target: (f64, f64), heading: f64 },
    /// Once around the circle of the plan's radius about `centre`.
    Circle { centre: (f64, f64), id: i64 },
}

impl Leg {
    /// The circle its odometry samples belong to; -1 for a transit.
    fn label(&self) -> i64 {
        match self {
            Leg::Circle { id, .. } => *id,
            Leg::GoTo { .. } => -1,
        }
    }
}

/// The controller of one leg, steering by the true pose (as an operator or
/// the camera system would).
struct Steering<'a> {
    leg: &'a Leg,
    /// On a circle: the angle swept about its centre so far.
    swept: f64,
    previous_angle: f64,
    /// On a transit: 0 turning towards the target, 1 driving, 2 turning
    /// to the circle's heading.
    phase: u8,
}

impl<'a> Steering<'a> {
    fn new(leg: &'a Leg) -> Self {
        Steering {
            leg,
            swept: 0.0,
            previous_angle: f64::NAN,
            phase: 0,
        }
    }

    /// Forward speed (m/s), turn rate (rad/s), and whether the leg is done.
    fn command(&mut self, pose: Pose, plan: &RosePlan) -> (f64, f64, bool) {
        let (x, y, theta) = pose;
        match *self.leg {
            Leg::Circle { centre, .. } => {
                let r = plan.radius_m;
                let (dx, dy) = (x - centre.0, y - centre.1);
                let angle = dy.atan2(dx);
                if self.previous_angle.is_finite() {
                    self.swept += wrap_angle(angle - self.previous_angle);
                }
                self.previous_angle = angle;
                let radial = dx.hypot(dy) - r;
                let wanted = angle + PI / 2.0 + (radial / 0.2).atan();
                let v = plan.speed_m_s;
                (
                    v,
                    v / r + 3.0 * wrap_angle(wanted - theta),
                    self.swept >= TAU,
                )
            }
            Leg::GoTo { target, heading } => {
                let (dx, dy) = (target.0 - x, target.1 - y);
                let distance = dx.hypot(dy);
                let toward = wrap_angle(dy.atan2(dx) - theta);
                if self.phase == 0 && (distance < 0.002 || toward.abs() < 0.03) {
                    self.phase = 1;
                }
                if self.phase == 1 && distance < 0.002 {
                    self.phase = 2;
                }
                match self.phase {
                    0 => (0.0, toward.signum() * toward.abs().min(0.3) * 3.0, false),
                    1 => (
                        plan.speed_m_s.min(0.8 * distance + 0.005) * toward.cos().max(0.0),
                        3.0 * toward,
                        false,
                    ),
                    _ => {
                        let turn = wrap_angle(heading - theta);
                        (
                            0.0,
                            3.0 * turn.signum() * turn.abs().min(0.3),
                            turn.abs() < 0.002,
                        )
                    }
                }
            }
        }
    }
}

/// The robot: its true pose, its odometry's pose, its encoders.
struct Robot {
    pose: Pose,
    odometry: Pose,
    wheel_angle: [f64; 2],
    ticks: [i64; 2],
}

/// A differential drive's midpoint step: `pose` moved by the left and
/// right wheels' travels (metres) over wheel base `base`.
fn advance((x, y, theta): Pose, travel: [f64; 2], base: f64) -> Pose {
    let ds = (travel[0] + travel[1]) / 2.0;
    let dth = (travel[1] - travel[0]) / base;
    let mid = theta + dth / 2.0;
    (
        x + ds * mid.cos(),
        y + ds * mid.sin(),
        wrap_angle(theta + dth),
    )
}

/// The true wheels (left, right) against the nominal ones the odometry
/// assumes, and the encoders between them.
struct Wheels {
    nominal_r: f64,
    true_r: [f64; 2],
    base: f64,
    ticks_per_turn: f64,
    tick_m: f64,
    slip: Normal<f64>,
}

impl Wheels {
    fn of(plan: &RosePlan) -> Self {
        let nominal_r = plan.wheel_diameter_m / 2.0;
        let half_mismatch = plan.diameter_mismatch_mm * 1e-3 / 4.0;
        Wheels {
            nominal_r,
            true_r: [
                nominal_r * (1.0 + plan.scale_error) - half_mismatch,
                nominal_r * (1.0 + plan.scale_error) + half_mismatch,
            ],
            base: plan.wheel_base_m,
            ticks_per_turn: plan.ticks_per_turn,
            tick_m: TAU * nominal_r / plan.ticks_per_turn,
            slip: Normal::new(0.0, plan.slip_sd).expect("a validated sd"),
        }
    }

    /// One step at forward speed `v` and turn rate `omega`, commanded
    /// through the nominal geometry: the true pose moves by the true
    /// wheels' travel (with slip), the odometry by the encoders' ticks.
    fn drive(&self, robot: &mut Robot, v: f64, omega: f64, rng: &mut ChaCha8Rng) {
        let commanded = [
            (v - omega * self.base / 2.0) / self.nominal_r,
            (v + omega * self.base / 2.0) / self.nominal_r,
        ];
        let mut travel = [0.0; 2];
        let mut measured = [0.0; 2];
        for w in 0..2 {
            let turn = commanded[w] * DT;
            travel[w] = turn * self.true_r[w] * (1.0 + self.slip.sample(rng));
            robot.wheel_angle[w] += turn;
            let ticks = (robot.wheel_angle[w] / TAU * self.ticks_per_turn).floor() as i64;
            measured[w] = (ticks - robot.ticks[w]) as f64 * self.tick_m;
            robot.ticks[w] = ticks;
        }
        robot.pose = advance(robot.pose, travel, self.base);
        robot.odometry = advance(robot.odometry, measured, self.base);
    }

    /// (scale, right/left imbalance): recorded travel d times
    /// scale (1 +- imbalance) is the true travel.
    fn true_factors(&self) -> (f64, f64) {
        let (left, right) = (
            self.true_r[0] / self.nominal_r,
            self.true_r[1] / self.nominal_r,
        );
        ((left + right) / 2.0, (right - left) / (right + left))
    }
}

/// The cameras watching the marker: frames on their own clock, detection
/// noise, lost frames, only what falls inside an image.
struct CameraView<'a> {
    cameras: &'a [NamedCamera],
    pixel: Normal<f64>,
    marker_height_m: f64,
    dropout: f64,
    camera_hz: f64,
    camera_phase_s: f64,
    frame: usize,
    next_frame: f64,
}

impl<'a> CameraView<'a> {
    fn new(cameras: &'a [NamedCamera], plan: &RosePlan) -> Self {
        CameraView {
            cameras,
            pixel: Normal::new(0.0, plan.pixel_noise_px).expect("a validated sd"),
            marker_height_m: plan.marker_height_m,
            dropout: plan.dropout,
            camera_hz: plan.camera_hz,
            camera_phase_s: plan.camera_phase_s,
            frame: 0,
            next_frame: plan.camera_phase_s,
        }
    }

    /// Every camera frame after the step that moved the marker from
    /// `before` to `after` and ended at `t`, the marker between the two;
    /// each camera's detections appended to its track in `tracks`.
    fn observe(
        &mut self,
        before: (f64, f64),
        after: (f64, f64),
        t: f64,
        rng: &mut ChaCha8Rng,
        tracks: &mut [Vec<TrackSample>],
    ) {
        while self.next_frame <= t {
            let w = 1.0 - (t - self.next_frame) / DT;
            let (x, y) = (
                before.0 + w * (after.0 - before.0),
                before.1 + w * (after.1 - before.1),
            );
            for (cam, track) in self.cameras.iter().zip(tracks.iter_mut()) {
                if rng.random::<f64>() < self.dropout {
                    continue;
                }
                let Some((u, v)) = cam.camera.world_to_image(x, y, self.marker_height_m) else {
                    continue;
                };
                let (u, v) = (
                    u + self.pixel.sample(&mut *rng),
                    v + self.pixel.sample(&mut *rng),
                );
                let (width, height) = (
                    cam.camera.sensor.width_px as f64,
                    cam.camera.sensor.height_px as f64,
                );
                if (0.0..width - 1.0).contains(&u) && (0.0..height - 1.0).contains(&v) {
                    track.push(TrackSample {
                        t: self.next_frame,
                        x_image: u,
                        y_image: v,
                        line: 0,
                    });
                }
            }
            self.frame += 1;
            self.next_frame = self.camera_phase_s + self.frame as f64 / self.camera_hz;
        }
    }
}

/// A drive in progress: the robot, the clock, what has been recorded.
struct Drive<'a> {
    plan: &'a RosePlan,
    wheels: Wheels,
    view: CameraView<'a>,
    rng: ChaCha8Rng,
    robot: Robot,
    steps: u64,
    odometry_every: u64,
    rec: SimulatedRose,
}

impl Drive<'_> {
    fn t(&self) -> f64 {
        self.steps as f64 * DT
    }

    fn odometry_sample(&self, circle: i64) -> OdometrySample {
        let (x, y, heading) = self.robot.odometry;
        OdometrySample {
            t: self.t(),
            circle,
            x,
            y,
            heading,
        }
    }

    /// Drives one leg to its end, recording.
    fn leg(&mut self, leg: &Leg) {
        let label = leg.label();
        if let Leg::Circle { id, .. } = *leg {
            if let Some(&(x, y)) = self.plan.references.get(id as usize) {
                self.rec.references.push(Reference {
                    circle: id,
                    x,
                    y,
                    t: None,
                });
            }
            // The robot records the pose it starts a circle from (for a
            // reference circle: the marked point).
            let sample = self.odometry_sample(label);
            match self.rec.odometry.last_mut() {
                Some(last) if last.t == sample.t => *last = sample,
                _ => self.rec.odometry.push(sample),
            }
        }
        let mut steering = Steering::new(leg);
        let mut first_step = true;
        for _ in 1..LEG_BUDGET {
            let (v, omega, done) = steering.command(self.robot.pose, self.plan);
            if done && !first_step {
                break;
            }
            first_step = false;
            self.drive_step(v, omega, label);
        }
    }

    /// One step of the robot, the cameras' frames during it, and the
    /// samples due at its end.
    fn drive_step(&mut self, v: f64, omega: f64, label: i64) {
        let (x_before, y_before, _) = self.robot.pose;
        self.wheels.drive(&mut self.robot, v, omega, &mut self.rng);
        self.steps += 1;
        let t = self.t();
        let (x, y, _) = self.robot.pose;
        self.view.observe(
            (x_before, y_before),
            (x, y),
            t,
            &mut self.rng,
            &mut self.rec.tracks,
        );
        if self.steps.is_multiple_of(TRUTH_EVERY) {
            self.rec.truth.push((t, x, y));
        }
        if self.steps.is_multiple_of(self.odometry_every) {
            let sample = self.odometry_sample(label);
            self.rec.odometry.push(sample);
        }
    }

    /// The recording, its truth covering every odometry and camera time.
    fn finish(mut self) -> SimulatedRose {
        let t = self.t();
        if self.rec.truth.last().is_some_and(|s| s.0 < t) {
            self.rec
                .truth
                .push((t, self.robot.pose.0, self.robot.pose.1));
        }
        self.rec.true_factors = self.wheels.true_factors();
        self.rec
    }
}

/// Drives the plan's pattern under `cameras`, after checking the plan
/// ([`RosePlan::validate`]).
pub fn simulate_rose(
    cameras: &[NamedCamera],
    plan: &RosePlan,
) -> Result<SimulatedRose, SynthError> {
    plan.validate()?;
    let (legs, start) = plan.legs();
    let mut drive = Drive {
        plan,
        wheels: Wheels::of(plan),
        view: CameraView::new(cameras, plan),
        rng: ChaCha8Rng::seed_from_u64(plan.seed),
        robot: Robot {
            pose: start,
            odometry: (0.0, 0.0, 0.0),
            wheel_angle: [0.0; 2],
            ticks: [0; 2],
        },
        steps: 0,
        odometry_every: (1.0 / (plan.odometry_hz * DT)).round().max(1.0) as u64,
        rec: SimulatedRose {
            odometry: Vec::new(),
            tracks: vec![Vec::new(); cameras.len()],
            truth: Vec::new(),
            references: Vec::new(),
            true_factors: (0.0, 0.0),
        },
    };
    for leg in &legs {
        drive.leg(leg);
    }
    Ok(drive.finish())
}

/// Writes a recording as a rose-pattern session in `dir`: `rose.toml`,
/// `odometry.csv`, `references.toml`, one `CAMERA.csv` track per camera,
/// `truth.csv` (`t,x,y`) and the true calibrations with their session
/// manifest under `dir/truth/`. Returns the files written.
pub fn write_rose(
    dir: &Path,
    cameras: &[NamedCamera],
    plan: &RosePlan,
    rec: &SimulatedRose,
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
    files.extend(write_capture_manifest(
        &dir.join("truth"),
        cameras,
        plan.camera_hz,
        plan.marker_height_m,
        |name| format!("../{name}.mkv"),
    )?);
    Ok(files)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_plan_that_cannot_be_driven_is_refused_naming_the_field() {
        assert!(RosePlan::lab(1).validate().is_ok());
        let bad: [(fn(&mut RosePlan), &str); 8] = [
            (|p| p.diameter_mismatch_mm = 1.5, "diameter_mismatch_mm"),
            (
                |p| p.diameter_mismatch_mm = f64::NAN,
                "diameter_mismatch_mm",
            ),
            (|p| p.pixel_noise_px = -0.1, "pixel_noise_px"),
            (|p| p.circles = 3, "circles"),
            (|p| p.circles = 401, "circles"),
            (|p| p.radius_m = 0.0, "radius_m"),
            (|p| p.camera_hz = f64::INFINITY, "camera_hz"),
            (|p| p.dropout = 1.5, "dropout"),
        ];
        for (spoil, field) in bad {
            let mut plan = RosePlan::lab(1);
            spoil(&mut plan);
            match simulate_rose(&[], &plan) {
                Err(SynthError::OutOfRange { field: f, .. }) => assert_eq!(f, field),
                other => panic!("{field}: {other:?}"),
            }
        }
        let mut plan = RosePlan::lab(1);
        plan.circles = 2;
        assert_eq!(
            plan.validate().unwrap_err().to_string(),
            "rose plan: circles must be within 4..400, got 2"
        );
    }

    #[test]
    fn the_midpoint_step_of_a_differential_drive() {
        // Both wheels alike: straight ahead.
        assert_eq!(advance((1.0, 2.0, 0.0), [0.5, 0.5], 0.1), (1.5, 2.0, 0.0));
        // Opposite: a turn on the spot by (right - left) / base.
        let (x, y, theta) = advance((0.0, 0.0, 0.0), [-0.05, 0.05], 0.1);
        assert_eq!((x, y), (0.0, 0.0));
        assert!((theta - 1.0).abs() < 1e-15);
        // Turning while driving: the travel along the heading halfway
        // through the turn (45 degrees of a quarter turn).
        let quarter = std::f64::consts::FRAC_PI_2;
        let (x, y, theta) = advance((0.0, 0.0, 0.0), [quarter * 0.95, quarter * 1.05], 0.1);
        let chord = quarter / std::f64::consts::SQRT_2;
        assert!((x - chord).abs() < 1e-12 && (y - chord).abs() < 1e-12);
        assert!((theta - quarter).abs() < 1e-12);
    }
}
