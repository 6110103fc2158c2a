//! Rose-pattern reconstruction on patterns built here from closed-form
//! geometry (true circles, wheel travels from the circles, odometry
//! integrated with known wrong wheels), and every refusal of bad input.

use std::f64::consts::{PI, TAU};
use std::fmt::Write as _;
use std::path::PathBuf;

use calib::rose::{
    circles_of, reconstruct, OdometryFactors, OdometrySample, RoseError, RoseOptions, RoseRecording,
};
use calib::tsai::{SensorConstants, TsaiCamera, TsaiParameters};
use proptest::prelude::*;

const WHEEL_BASE: f64 = 0.0884;
const MARKER: f64 = 0.1;

/// A straight-down camera 1.6 m above (x, y), with the lab's sensor and a
/// little barrel distortion.
fn camera_over(x: f64, y: f64) -> TsaiCamera {
    let mut params = TsaiParameters {
        rx: PI,
        ry: 0.0,
        rz: 0.0,
        tx: 0.0,
        ty: 0.0,
        tz: 0.0,
        f: 1.8,
        kappa1: 0.02,
        cx: 512.0,
        cy: 384.0,
        sx: 1.0,
        kappa2: 0.0,
    };
    // rx = pi: R = diag(1, -1, -1); T = -R C.
    (params.tx, params.ty, params.tz) = (-x, y, 1.6);
    TsaiCamera {
        sensor: SensorConstants::square(0.0046, 1024, 768),
        params,
    }
}

/// The truth of a pattern: true poses at 100 Hz with their circle labels.
struct Pattern {
    /// (t, circle, x, y, heading), true.
    truth: Vec<(f64, i64, f64, f64, f64)>,
    /// The odometry as a robot with wheels `factors` off would record it.
    odometry: Vec<OdometrySample>,
}

/// Drives circles (centre, radius) counter-clockwise from their bottom,
/// with straight transits (turn, drive, turn) between them. The recorded
/// wheel travels are the true ones divided by s (1 +- e).
fn drive(circles: &[((f64, f64), f64)], factors: OdometryFactors) -> Pattern {
    let ds = 0.0015; // metres per step, 0.15 m/s at 100 Hz
    let dt = 0.01;
    let mut truth = Vec::new();
    let (c0, r0) = circles[0];
    let mut pose = (c0.0, c0.1 - r0, 0.0);
    let mut t = 0.0;
    let mut odo = (0.3, -0.2, 1.0); // the odometry frame is the robot's own
    let mut odometry = Vec::new();
    let step = |pose: &mut (f64, f64, f64),
                t: &mut f64,
                odo: &mut (f64, f64, f64),
                d: f64,
                dth: f64,
                label: i64,
                truth: &mut Vec<_>,
                odometry: &mut Vec<OdometrySample>| {
        let mid = pose.2 + dth / 2.0;
        *pose = (pose.0 + d * mid.cos(), pose.1 + d * mid.sin(), pose.2 + dth);
        let (dr, dl) = (d + WHEEL_BASE * dth / 2.0, d - WHEEL_BASE * dth / 2.0);
        let (s, e) = (factors.scale, factors.imbalance);
        let (rr, rl) = (dr / (s * (1.0 + e)), dl / (s * (1.0 - e)));
        let (od, oth) = ((rr + rl) / 2.0, (rr - rl) / WHEEL_BASE);
        let omid = odo.2 + oth / 2.0;
        *odo = (
            odo.0 + od * omid.cos(),
            odo.1 + od * omid.sin(),
            odo.2 + oth,
        );
        *t += dt;
        truth.push((*t, label, pose.0, pose.1, pose.2));
        if truth.len() % 5 == 0 {
            odometry.push(OdometrySample {
                t: *t,
                circle: label,
                x: odo.0,
                y: odo.1,
                heading: odo.2,
            });
        }
    };
    for (k, &((cx, cy), r)) in circles.iter().enumerate() {
        let start = (cx, cy - r);
        if k > 0 {
            // Turn towards the start, drive there, turn to +x.
            let heading = (start.1 - pose.1).atan2(start.0 - pose.0);
            let turn = (heading - pose.2 + PI).rem_euclid(TAU) - PI;
            let n = (turn.abs() / 0.02).ceil().max(1.0) as usize;
            for _ in 0..n {
                step(
                    &mut pose,
                    &mut t,
                    &mut odo,
                    0.0,
                    turn / n as f64,
                    -1,
                    &mut truth,
                    &mut odometry,
                );
            }
            let length = (start.0 - pose.0).hypot(start.1 - pose.1);
            let n = (length / ds).ceil().max(1.0) as usize;
            for _ in 0..n {
                step(
                    &mut pose,
                    &mut t,
                    &mut odo,
                    length / n as f64,
                    0.0,
                    -1,
                    &mut truth,
                    &mut odometry,
                );
            }
            let turn = (0.0 - pose.2 + PI).rem_euclid(TAU) - PI;
            let n = (turn.abs() / 0.02).ceil().max(1.0) as usize;
            for _ in 0..n {
                step(
                    &mut pose,
                    &mut t,
                    &mut odo,
                    0.0,
                    turn / n as f64,
                    -1,
                    &mut truth,
                    &mut odometry,
                );
            }
        }
        // The circle's first sample, where the robot stands at its start.
        odometry.push(OdometrySample {
            t: t + 0.001,
            circle: k as i64,
            x: odo.0,
            y: odo.1,
            heading: odo.2,
        });
        truth.push((t + 0.001, k as i64, pose.0, pose.1, pose.2));
        let n = (TAU * r / ds).round() as usize;
        for _ in 0..n {
            step(
                &mut pose,
                &mut t,
                &mut odo,
                TAU * r / n as f64,
                TAU / n as f64,
                k as i64,
                &mut truth,
                &mut odometry,
            );
        }
    }
    odometry.dedup_by(|b, a| b.t <= a.t);
    Pattern { truth, odometry }
}

/// Circles over a 3 m x 2.2 m area seen by one camera: three reference
/// circles first, then a 3 x 2 grid.
fn small_pattern() -> Vec<((f64, f64), f64)> {
    let mut c = vec![((1.0, 1.0), 0.55), ((2.2, 1.4), 0.55), ((1.6, 0.8), 0.6)];
    for row in 0..2 {
        for col in 0..3 {
            c.push(((0.9 + 0.7 * col as f64, 0.9 + 0.6 * row as f64), 0.6));
        }
    }
    c
}

struct Files {
    dir: tempfile::TempDir,
}

impl Files {
    fn path(&self, name: &str) -> PathBuf {
        self.dir.path().join(name)
    }
    fn write(&self, name: &str, text: &str) {
        std::fs::write(self.path(name), text).unwrap();
    }
}

/// Writes the pattern's files: odometry, one camera over (1.6, 1.2), the
/// first sample of circles 0-2 as references, the manifest.
fn write_session(p: &Pattern, camera: &TsaiCamera) -> Files {
    let files = Files {
        dir: tempfile::tempdir().unwrap(),
    };
    let mut text = String::from("t,circle,x,y,heading\n");
    for s in &p.odometry {
        writeln!(text, "{},{},{},{},{}", s.t, s.circle, s.x, s.y, s.heading).unwrap();
    }
    files.write("odometry.csv", &text);
    let mut text = String::from("t,x_image,y_image,particle\n");
    for (i, &(t, _, x, y, _)) in p.truth.iter().enumerate() {
        if i % 10 == 3 {
            if let Some((u, v)) = camera.world_to_image(x, y, MARKER) {
                writeln!(text, "{t},{u},{v},0").unwrap();
            }
        }
    }
    files.write("cam1.csv", &text);
    let mut text = String::new();
    for k in 0..3 {
        let &(_, _, x, y, _) = p.truth.iter().find(|s| s.1 == k).unwrap();
        writeln!(text, "[[reference]]\ncircle = {k}\nx = {x}\ny = {y}\n").unwrap();
    }
    files.write("references.toml", &text);
    files.write("rose.toml", "format = \"plumelab.rose/1\"\nodometry = \"odometry.csv\"\nreferences = \"references.toml\"\nmarker_height_m = 0.1\n\n[[camera]]\nname = \"cam1\"\ntrack = \"cam1.csv\"\nimage_size = [1024, 768]\npixel_size_mm = 0.0046\nfocal_mm = 1.8\ncamera_height_m = 1.6\n");
    files
}

fn reconstruct_files(files: &Files) -> Result<calib::rose::Reconstruction, RoseError> {
    let session = RoseRecording::read(&files.path("rose.toml"))?;
    reconstruct(&session, &RoseOptions::new(WHEEL_BASE))
}

/// Largest distance of reconstructed odometry samples from the truth at
/// the same time (the truth has every odometry time).
fn max_error(rec: &calib::rose::Reconstruction, p: &Pattern) -> f64 {
    rec.odometry_world()
        .iter()
        .map(|&(t, _, x, y)| {
            let s = p.truth.iter().find(|s| (s.0 - t).abs() < 1e-9).unwrap();
            (x - s.2).hypot(y - s.3)
        })
        .fold(0.0, f64::max)
}

#[test]
fn a_perfect_pattern_is_placed_exactly() {
    let p = drive(&small_pattern(), OdometryFactors::IDENTITY);
    let files = write_session(&p, &camera_over(1.6, 1.2));
    let rec = reconstruct_files(&files).unwrap();
    assert_eq!(rec.circles.len(), 9);
    assert!(
        rec.crossings.len() > 30,
        "{} crossings",
        rec.crossings.len()
    );
    // Straight segments between 10 Hz frames cut the arcs by 0.1 mm.
    let e = max_error(&rec, &p);
    assert!(e < 5e-4, "max error {e} m");
    assert!((rec.factors.scale - 1.0).abs() < 1e-4, "{:?}", rec.factors);
    assert!(rec.factors.imbalance.abs() < 1e-5, "{:?}", rec.factors);
}

#[test]
fn wrong_wheels_are_found_and_corrected() {
    // The right wheel 0.1 % larger than the odometry thinks (0.04 mm on a
    // 41 mm wheel is 0.05 %), both 0.3 % larger.
    let truth = OdometryFactors {
        scale: 1.003,
        imbalance: 5e-4,
    };
    let p = drive(&small_pattern(), truth);
    let files = write_session(&p, &camera_over(1.6, 1.2));
    let session = RoseRecording::read(&files.path("rose.toml")).unwrap();
    let mut options = RoseOptions::new(WHEEL_BASE);
    options.estimate_odometry = false;
    let rigid = reconstruct(&session, &options).unwrap();
    let rec = reconstruct_files(&files).unwrap();
    assert!(
        (rec.factors.scale - truth.scale).abs() < 1e-4,
        "{:?}",
        rec.factors
    );
    assert!(
        (rec.factors.imbalance - truth.imbalance).abs() < 0.01 * truth.imbalance,
        "{:?}",
        rec.factors
    );
    let (e_rigid, e) = (max_error(&rigid, &p), max_error(&rec, &p));
    assert!(
        e < 5e-4 && e_rigid > 10.0 * e,
        "rigid {e_rigid} m, calibrated {e} m"
    );
}

fn error_of(files: &Files) -> String {
    match reconstruct_files(files) {
        Ok(_) => panic!("reconstructed"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn a_circle_nothing_crosses_is_named() {
    let mut circles = small_pattern();
    circles.push(((2.6, 2.5), 0.15)); // alone, above the others
    let p = drive(&circles, OdometryFactors::IDENTITY);
    let files = write_session(&p, &camera_over(1.6, 1.2));
    let e = error_of(&files);
    assert!(
        e.contains("too few crossings") && e.contains("circle(s) 9 (0 crossings)"),
        "{e}"
    );
}

#[test]
fn references_must_fix_the_placement_exist_and_lie_in_their_circles() {
    let p = drive(&small_pattern(), OdometryFactors::IDENTITY);
    let files = write_session(&p, &camera_over(1.6, 1.2));
    // Two of the true references are enough; they fix it exactly.
    let refs = std::fs::read_to_string(files.path("references.toml")).unwrap();
    let two: Vec<&str> = refs.split("[[reference]]").take(3).collect();
    files.write("references.toml", &two.join("[[reference]]"));
    let rec = reconstruct_files(&files).unwrap();
    let agreement = rec.reference_agreement();
    assert_eq!((agreement.references.len(), agreement.redundancy), (2, 0));
    assert!(agreement.rms_m < 1e-3, "{agreement:?}");
    assert!(max_error(&rec, &p) < 0.01, "{}", max_error(&rec, &p));
    files.write(
        "references.toml",
        "[[reference]]\ncircle = 0\nx = 1\ny = 0.45\n",
    );
    let e = error_of(&files);
    assert!(
        e.contains("references.toml")
            && e.contains(
                "1 reference(s) (circle 0 at (1, 0.45)) make fewer than two distinct points"
            ),
        "{e}"
    );
    files.write(
        "references.toml",
        "[[reference]]\ncircle = 0\nx = 1\ny = 1\n[[reference]]\ncircle = 1\nx = 1.01\ny = 1\n",
    );
    let e = error_of(&files);
    assert!(e.contains("fewer than two distinct points"), "{e}");
    // Two marks on one circle at the same time: one point of the circle.
    files.write(
        "references.toml",
        "[[reference]]\ncircle = 0\nx = 1\ny = 1\n[[reference]]\ncircle = 0\nx = 2\ny = 1\n",
    );
    let e = error_of(&files);
    assert!(
        e.contains("all lie on circle 0 and at one point of it"),
        "{e}"
    );
    files.write("references.toml", "[[reference]]\ncircle = 0\nx = 1\ny = 1\n[[reference]]\ncircle = 1\nx = 2\ny = 1\n[[reference]]\ncircle = 57\nx = 3\ny = 2\n");
    let e = error_of(&files);
    assert!(e.contains("reference 3 names circle 57, which is not in the odometry (the odometry has circles 0..8)"), "{e}");
    files.write("references.toml", "[[reference]]\ncircle = 0\nx = 1\ny = 1\n[[reference]]\ncircle = 1\nx = 2\ny = 1\n[[reference]]\ncircle = 2\nx = 3\ny = 2\nt = 0.5\n");
    let e = error_of(&files);
    assert!(
        e.contains("reference 3 (circle 2) at t = 0.5: the circle runs from"),
        "{e}"
    );
}

#[test]
fn camera_clocks_views_and_image_sizes_are_checked() {
    let p = drive(&small_pattern(), OdometryFactors::IDENTITY);
    let files = write_session(&p, &camera_over(1.6, 1.2));
    let track = std::fs::read_to_string(files.path("cam1.csv")).unwrap();
    // Another clock: the track's times an hour later.
    let mut shifted = String::from("t,x_image,y_image\n");
    for line in track.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        let t: f64 = f[0].parse().unwrap();
        writeln!(shifted, "{},{},{}", t + 3600.0, f[1], f[2]).unwrap();
    }
    files.write("cam1.csv", &shifted);
    let e = error_of(&files);
    assert!(
        e.contains("camera cam1") && e.contains("cam1.csv") && e.contains("clocks do not overlap"),
        "{e}"
    );
    // A camera that only saw the robot between circles.
    let transit = p.truth.iter().find(|s| s.1 == -1).unwrap();
    files.write(
        "cam1.csv",
        &format!("t,x_image,y_image\n{},500,400\n", transit.0),
    );
    let e = error_of(&files);
    assert!(
        e.contains("camera cam1") && e.contains("saw no circle"),
        "{e}"
    );
    // A track beyond the image size the manifest states.
    files.write(
        "cam1.csv",
        "t,x_image,y_image\n1.0,500,400\n1.1,1030.5,400\n",
    );
    let e = error_of(&files);
    assert!(
        e.contains("cam1.csv:3:") && e.contains("outside camera cam1's 1024x768 image"),
        "{e}"
    );
}

#[test]
fn files_are_refused_with_file_and_line() {
    let p = drive(&small_pattern(), OdometryFactors::IDENTITY);
    let files = write_session(&p, &camera_over(1.6, 1.2));
    let odometry = std::fs::read_to_string(files.path("odometry.csv")).unwrap();
    files.write(
        "odometry.csv",
        &odometry.replacen("t,circle,x,y,heading", "t,circle,x,y", 1),
    );
    let e = error_of(&files);
    assert!(
        e.contains("odometry.csv:1:") && e.contains("no column 'heading'"),
        "{e}"
    );
    let mut lines: Vec<String> = odometry.lines().map(String::from).collect();
    lines[4] = lines[4].replacen(',', ",x", 1);
    files.write("odometry.csv", &(lines.join("\n") + "\n"));
    let e = error_of(&files);
    assert!(
        e.contains("odometry.csv:5: circle") && e.contains("is not a number"),
        "{e}"
    );
    // Circle 0 again after circle 1.
    let mut text = String::from("t,circle,x,y,heading\n0,0,0,0,0\n1,1,0,0,0\n2,0,0,0,0\n");
    files.write("odometry.csv", &text);
    let e = error_of(&files);
    assert!(e.contains("odometry.csv:4: circle 0 comes back"), "{e}");
    text = odometry;
    files.write("odometry.csv", &text);
    files.write(
        "cam1.csv",
        "t,x_image,y_image,particle\n1,10,10,0\n1.1,10,10,4\n",
    );
    let e = error_of(&files);
    assert!(
        e.contains("particles 0, 4") && e.contains("particle = N"),
        "{e}"
    );
    files.write("rose.toml", "format = \"plumelab.rose/2\"\nodometry = \"o.csv\"\nreferences = \"r.toml\"\nmarker_height_m = 0.1\ncamera = []\n");
    let e = error_of(&files);
    assert!(
        e.contains("rose.toml") && e.contains("is not plumelab.rose/1"),
        "{e}"
    );
}

/// Recorded poses along a random smooth path.
fn random_path(turns: Vec<f64>) -> Vec<OdometrySample> {
    let mut pose = (0.0, 0.0, 0.3);
    let mut out = vec![OdometrySample {
        t: 0.0,
        circle: 0,
        x: 0.0,
        y: 0.0,
        heading: 0.3,
    }];
    for (k, turn) in turns.into_iter().enumerate() {
        let d = 0.01;
        let mid = pose.2 + turn / 2.0;
        pose = (
            pose.0 + d * mid.cos(),
            pose.1 + d * mid.sin(),
            pose.2 + turn,
        );
        out.push(OdometrySample {
            t: (k + 1) as f64 * 0.05,
            circle: 0,
            x: pose.0,
            y: pose.1,
            heading: pose.2,
        });
    }
    out
}

proptest! {
    #[test]
    fn integration_reproduces_the_recording_and_its_derivatives_are_right(
        turns in prop::collection::vec(-0.05f64..0.05, 5..200),
        scale in 0.99f64..1.01,
        imbalance in -0.002f64..0.002,
    ) {
        let samples = random_path(turns);
        let circle = &circles_of(&samples)[0];
        let plain = circle.integrate(OdometryFactors::IDENTITY, WHEEL_BASE);
        let (c, s) = ((-0.3f64).cos(), (-0.3f64).sin());
        for (q, r) in plain.q.iter().zip(&samples) {
            // Local frame: the first pose at the origin heading along +x.
            let (x, y) = (c * r.x - s * r.y, s * r.x + c * r.y);
            prop_assert!((q[0] - x).abs() < 1e-12 && (q[1] - y).abs() < 1e-12);
        }
        let f = OdometryFactors { scale, imbalance };
        let at = circle.integrate(f, WHEEL_BASE);
        let h = 1e-7;
        let ds = circle.integrate(OdometryFactors { scale: scale + h, imbalance }, WHEEL_BASE);
        let de = circle.integrate(OdometryFactors { scale, imbalance: imbalance + h }, WHEEL_BASE);
        for i in 0..at.q.len() {
            for a in 0..2 {
                let fd_s = (ds.q[i][a] - at.q[i][a]) / h;
                let fd_e = (de.q[i][a] - at.q[i][a]) / h;
                prop_assert!((fd_s - at.dq_scale[i][a]).abs() < 1e-5 * (1.0 + fd_s.abs()));
                prop_assert!((fd_e - at.dq_imbalance[i][a]).abs() < 1e-4 * (1.0 + fd_e.abs()));
            }
        }
    }
}
