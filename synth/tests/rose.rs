//! The lab's cameras and the synthetic rose pattern: coverage, the
//! physics of the odometry errors (checked against calib's independent
//! re-integration), determinism.

use calib::rose::{circles_of, OdometryFactors, RoseRecording};
use datasets::Arena;
use lab::LAB_CAMERAS;
use synth::{lab_cameras, simulate_rose, write_rose, RosePlan};

#[test]
fn the_six_cameras_cover_the_floor_with_overlaps() {
    let cameras = lab_cameras();
    assert_eq!(cameras.len(), 6);
    let seen_by = |x: f64, y: f64| {
        cameras
            .iter()
            .filter(|c| {
                c.camera
                    .world_to_image(x, y, LAB_CAMERAS.marker_height_m)
                    .is_some_and(|(u, v)| (0.0..1024.0).contains(&u) && (0.0..768.0).contains(&v))
            })
            .count()
    };
    let (w, h) = (Arena::LAB.length_m, Arena::LAB.width_m);
    for i in 0..=90 {
        for j in 0..=20 {
            let (x, y) = (
                0.1 + (w - 0.2) * i as f64 / 90.0,
                0.1 + (h - 0.2) * j as f64 / 20.0,
            );
            assert!(seen_by(x, y) >= 1, "({x}, {y}) is seen by no camera");
        }
    }
    // Neighbours share at least 10 cm along the tunnel's centre line.
    for k in 1..6 {
        let border = 3.0 * k as f64;
        assert_eq!(seen_by(border - 0.05, 2.0), 2, "x = {border}");
        assert_eq!(seen_by(border + 0.05, 2.0), 2, "x = {border}");
    }
}

#[test]
fn the_recorded_odometry_is_the_true_path_seen_through_the_wrong_wheels() {
    let plan = RosePlan::lab(2);
    let rec = simulate_rose(&lab_cameras(), &plan).unwrap();
    // Right minus left diameter over their sum, and their mean over the nominal.
    let (scale, imbalance) = rec.true_factors;
    let d = plan.wheel_diameter_m * 1e3 * (1.0 + plan.scale_error);
    assert!((imbalance - plan.diameter_mismatch_mm / (2.0 * d)).abs() < 1e-9);
    assert!((scale - (1.0 + plan.scale_error)).abs() < 1e-12);
    let truth_at = |t: f64| {
        let i = rec.truth.partition_point(|s| s.0 < t);
        let (a, b) = (
            rec.truth[i.saturating_sub(1)],
            rec.truth[i.min(rec.truth.len() - 1)],
        );
        let w = if b.0 > a.0 {
            (t - a.0) / (b.0 - a.0)
        } else {
            0.0
        };
        (a.1 + w * (b.1 - a.1), a.2 + w * (b.2 - a.2))
    };
    let circles = circles_of(&rec.odometry);
    assert_eq!(circles.len(), 52);
    let (mut worst_true, mut worst_plain) = (0.0f64, 0.0f64);
    for c in &circles {
        // Each circle's shape under the true factors against the truth,
        // aligned on the first sample and the direction to the middle one.
        let truth: Vec<(f64, f64)> = c.t.iter().map(|&t| truth_at(t)).collect();
        let shape_error = |f: OdometryFactors| {
            let q = c.integrate(f, plan.wheel_base_m).q;
            let m = q.len() / 2;
            let a =
                (truth[m].1 - truth[0].1).atan2(truth[m].0 - truth[0].0) - q[m][1].atan2(q[m][0]);
            let (s, co) = a.sin_cos();
            q.iter()
                .zip(&truth)
                .map(|(q, t)| {
                    let (x, y) = (
                        truth[0].0 + co * q[0] - s * q[1],
                        truth[0].1 + s * q[0] + co * q[1],
                    );
                    (x - t.0).hypot(y - t.1)
                })
                .fold(0.0, f64::max)
        };
        worst_true = worst_true.max(shape_error(OdometryFactors { scale, imbalance }));
        worst_plain = worst_plain.max(shape_error(OdometryFactors::IDENTITY));
    }
    eprintln!("shape error: true factors {worst_true} m, recorded {worst_plain} m");
    // What is left under the true factors is slip and encoder steps.
    assert!(worst_true < 0.02, "{worst_true} m");
    assert!(
        worst_plain > 2.0 * worst_true,
        "plain {worst_plain} m, true factors {worst_true} m"
    );
}

#[test]
fn a_pattern_is_written_as_calib_reads_it_and_the_same_seed_gives_the_same_files() {
    let cameras = lab_cameras();
    let plan = RosePlan::lab(4);
    let (a, b) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    write_rose(
        a.path(),
        &cameras,
        &plan,
        &simulate_rose(&cameras, &plan).unwrap(),
    )
    .unwrap();
    write_rose(
        b.path(),
        &cameras,
        &plan,
        &simulate_rose(&cameras, &plan).unwrap(),
    )
    .unwrap();
    for f in [
        "odometry.csv",
        "cam3.csv",
        "truth.csv",
        "rose.toml",
        "references.toml",
        "truth/cam2.toml",
    ] {
        assert_eq!(
            std::fs::read(a.path().join(f)).unwrap(),
            std::fs::read(b.path().join(f)).unwrap(),
            "{f}"
        );
    }
    let session = RoseRecording::read(&a.path().join("rose.toml")).unwrap();
    assert_eq!(session.cameras.len(), 6);
    assert_eq!(session.references.len(), 3);
    for cam in &session.cameras {
        assert!(
            cam.samples.len() > 2000,
            "{}: {}",
            cam.camera.name,
            cam.samples.len()
        );
    }
    let other = simulate_rose(&cameras, &RosePlan::lab(5)).unwrap();
    let first = simulate_rose(&cameras, &plan).unwrap();
    assert_ne!(first.tracks[2][10], other.tracks[2][10]);
    // The true cameras round-trip through the capture manifest.
    let (read, marker) =
        synth::read_capture_manifest(&a.path().join("truth/session.toml")).unwrap();
    assert_eq!(marker, plan.marker_height_m);
    assert_eq!(
        read.iter().map(|c| c.camera).collect::<Vec<_>>(),
        cameras.iter().map(|c| c.camera).collect::<Vec<_>>()
    );
}
