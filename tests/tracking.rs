//! The tracker's chain on synthetic camera video: `sim video` renders five
//! robots crossing under the lab's six cameras (with reflections on the
//! walls); the frames are read back through OpenCV, detected, paired,
//! mapped, merged and given identities; the result is compared with
//! truth.csv by a plain computation here.

use std::collections::BTreeMap;
use std::path::Path;

use calib::session::SessionManifest;
use tracker::{
    detect_blobs, merge_cameras, pair_leds, particles_in_world, DetectorConfig, FrameSource,
    IdentityConfig, IdentityTracker,
};

mod common;
use common::{ok_json, s};

fn truth(path: &Path) -> BTreeMap<(u64, u32), (f64, f64, f64)> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| {
            let f: Vec<f64> = l.split(',').map(|v| v.parse().unwrap()).collect();
            ((f[0] as u64, f[2] as u32), (f[3], f[4], f[5]))
        })
        .collect()
}

#[test]
fn five_robots_under_six_cameras_are_tracked_to_centimetres_without_switches() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("video");
    ok_json(&[
        "sim",
        "video",
        "--robots",
        "5",
        "--seconds",
        "6",
        "--seed",
        "4",
        "--out",
        s(&dir),
        "--json",
    ]);
    let session_path = dir.join("session.toml");
    let session = SessionManifest::read(&session_path).unwrap();
    let cameras: Vec<_> = session
        .camera
        .iter()
        .map(|c| session.load_calibration(&session_path, c, None).unwrap())
        .collect();
    let mut sources: Vec<FrameSource> = session
        .camera
        .iter()
        .map(|c| FrameSource::open(&c.name, &c.input, &dir).unwrap())
        .collect();
    let config = DetectorConfig::default();
    let mut identities = IdentityTracker::new(IdentityConfig::default());
    let truth = truth(&dir.join("truth.csv"));
    let mut assigned: BTreeMap<u32, u32> = BTreeMap::new(); // tracker id -> true robot
    let (mut sq, mut n, mut heading_sq) = (0.0, 0usize, 0.0);
    let mut frame = 0u64;
    'frames: loop {
        let mut particles = Vec::new();
        for (k, source) in sources.iter_mut().enumerate() {
            let Some(image) = source.next_frame().unwrap() else {
                break 'frames;
            };
            let blobs = detect_blobs(&image, &config);
            let (pairs, _) = pair_leds(&blobs, 25.0);
            particles.extend(particles_in_world(
                k,
                &cameras[k],
                session.marker_height_m,
                &pairs,
            ));
        }
        // Only the floor: wall reflections map beyond it.
        particles.retain(|p| (0.0..=18.0).contains(&p.x) && (0.0..=4.0).contains(&p.y));
        let detections = merge_cameras(&particles, 0.13);
        for r in identities.update(frame as f64 / session.frame_rate_hz, &detections) {
            // The true robot nearest to the tracked one.
            let (robot, (x, y, h)) = (0..5u32)
                .filter_map(|robot| truth.get(&(frame, robot)).map(|t| (robot, *t)))
                .min_by(|a, b| {
                    let d = |t: &(f64, f64, f64)| (t.0 - r.x).hypot(t.1 - r.y);
                    d(&a.1).total_cmp(&d(&b.1))
                })
                .unwrap();
            let error = (x - r.x).hypot(y - r.y);
            assert!(
                error < 0.1,
                "frame {frame}: robot {} is {error} m from any true robot (a false robot)",
                r.robot
            );
            let first = *assigned.entry(r.robot).or_insert(robot);
            assert_eq!(
                first, robot,
                "frame {frame}: tracked robot {} switched from true robot {first} to {robot}",
                r.robot
            );
            sq += error * error;
            let dh = (r.heading - h + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU)
                - std::f64::consts::PI;
            heading_sq += dh * dh;
            n += 1;
        }
        frame += 1;
    }
    assert_eq!(frame, 60);
    let rmse = (sq / n as f64).sqrt();
    let heading_rmse = (heading_sq / n as f64).sqrt().to_degrees();
    eprintln!("{n} robot positions: RMSE {:.2} cm, heading RMSE {heading_rmse:.2} degrees, {} tracked robots", rmse * 100.0, assigned.len());
    assert!(rmse <= 0.02, "position RMSE {rmse} m");
    assert!(heading_rmse <= 3.0, "heading RMSE {heading_rmse} degrees");
    assert_eq!(assigned.len(), 5, "{assigned:?}");
    // Every true robot is someone's.
    let mut robots: Vec<u32> = assigned.values().copied().collect();
    robots.sort_unstable();
    assert_eq!(robots, vec![0, 1, 2, 3, 4]);
}
