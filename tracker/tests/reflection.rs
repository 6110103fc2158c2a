//! A static red reflection on the floor that two robots pass at 2.5 and
//! 4 cm (their LEDs' line from the spot), rendered by the synthetic lab
//! under the lab's first camera and tracked through the real pipeline
//! (`Tracker` on the FFV1 video): no frame has a robot's heading off by
//! more than 10 degrees or its position by more than 1 cm near the spot,
//! with the floor spots learned and without them (the LED spacing and the
//! robots' predictions alone). The least-distance pairing of old, on the
//! same video, takes the reflection for a robot's red LED: the video holds
//! the trap the tracker must not fall into.

use std::collections::BTreeMap;
use std::f64::consts::PI;
use std::path::Path;

use tracker::{
    detect_blobs, merge_cameras, pair_leds, particles_in_world, DetectorConfig, FrameSource,
    IdentityConfig, IdentityTracker, StaticBlobConfig, Tracker, TrackingOptions,
};

const SPOT: (f64, f64) = (1.9, 2.3);
const SPEED_M_S: f64 = 0.2;
const SECONDS: f64 = 8.0;

/// The robots' paths: robot 0 heading +x with its LEDs' line 2.5 cm beside
/// the spot, past it at t = 2.5 s; robot 1 heading -x 4 cm on the other
/// side, past it at t = 5.5 s.
fn paths() -> Vec<synth::RobotPath> {
    let line = |robot, y: f64, heading: f64, passes_at: f64| {
        let direction = heading.cos();
        let x = |t: f64| SPOT.0 + direction * SPEED_M_S * (t - passes_at);
        synth::RobotPath {
            robot,
            poses: vec![(0.0, x(0.0), y, heading), (SECONDS, x(SECONDS), y, heading)],
        }
    };
    vec![
        line(0, SPOT.1 + 0.025, 0.0, 2.5),
        line(1, SPOT.1 - 0.04, PI, 5.5),
    ]
}

/// Renders the video into `dir`: the lab's first camera, the reflection
/// placed on the floor where the camera sees it at the LEDs' height at
/// [`SPOT`].
fn render(dir: &Path) {
    let cameras: Vec<_> = synth::lab_cameras().into_iter().take(1).collect();
    let camera = cameras[0].camera;
    let plan = synth::VideoPlan::lab(SECONDS, 26);
    let (u, v) = camera
        .world_to_image(SPOT.0, SPOT.1, plan.marker_height_m)
        .unwrap();
    let (x, y) = camera.image_to_world(u, v, 0.0).unwrap();
    let plan = synth::VideoPlan {
        floor_reflections: vec![synth::FloorReflection {
            x,
            y,
            red: true,
            strength: 0.45,
        }],
        ..plan
    };
    synth::write_videos(dir, &cameras, &paths(), &plan, |_, _| {}).unwrap();
}

/// Per (frame, robot) the true (x, y, heading) of `truth.csv`.
fn truth(dir: &Path) -> BTreeMap<(u64, u32), (f64, f64, f64)> {
    std::fs::read_to_string(dir.join("truth.csv"))
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| {
            let f: Vec<f64> = l.split(',').map(|v| v.parse().unwrap()).collect();
            ((f[0] as u64, f[2] as u32), (f[3], f[4], f[5]))
        })
        .collect()
}

/// What went wrong near the spot, of one tracking of the video.
#[derive(Debug, Default)]
struct NearSpot {
    /// Tracked robots within 15 cm of the spot.
    seen: usize,
    /// (frame, heading error in degrees, position error in metres) of those
    /// off by more than 10 degrees or 1 cm.
    wrong: Vec<(u64, f64, f64)>,
    /// The largest position error anywhere, metres.
    worst_m: f64,
}

impl NearSpot {
    /// Scores a tracked robot of `frame` against the nearest true one.
    fn score(
        &mut self,
        truth: &BTreeMap<(u64, u32), (f64, f64, f64)>,
        frame: u64,
        (x, y, heading): (f64, f64, f64),
    ) {
        let (tx, ty, th) = (0..2)
            .filter_map(|r| truth.get(&(frame, r)))
            .min_by(|a, b| {
                let d = |t: &&(f64, f64, f64)| (t.0 - x).hypot(t.1 - y);
                d(a).total_cmp(&d(b))
            })
            .copied()
            .unwrap();
        let error = (tx - x).hypot(ty - y);
        let turn = ((heading - th + PI).rem_euclid(2.0 * PI) - PI).abs().to_degrees();
        self.worst_m = self.worst_m.max(error);
        if (tx - SPOT.0).hypot(ty - SPOT.1) < 0.15 {
            self.seen += 1;
            if turn > 10.0 || error > 0.01 {
                self.wrong.push((frame, turn, error));
            }
        }
    }
}

fn tracked(dir: &Path, static_blobs: StaticBlobConfig) -> NearSpot {
    let truth = truth(dir);
    let options = TrackingOptions {
        floor_m: Some((datasets::Arena::LAB.length_m, datasets::Arena::LAB.width_m)),
        static_blobs,
        ..TrackingOptions::default()
    };
    let mut tracker = Tracker::open(&dir.join("session.toml"), options).unwrap();
    let mut near = NearSpot::default();
    let mut frames = 0;
    while let Some(frame) = tracker.next_frame() {
        for r in &frame.robots {
            near.score(&truth, frame.frame, (r.x, r.y, r.heading));
        }
        // Both robots, from their birth to the end.
        if frame.frame >= 3 {
            assert_eq!(frame.robots.len(), 2, "frame {}: {:?}", frame.frame, frame.robots);
        }
        frames += 1;
    }
    assert_eq!(frames, 80);
    near
}

/// The pipeline before the pairing knew anything but the image: least
/// pixel distance within 25 px (the tracker's limit was twice the LEDs'
/// distance at the image centre, 26 px here), identities without holding
/// the heading.
fn tracked_by_least_distance(dir: &Path) -> NearSpot {
    let truth = truth(dir);
    let session_path = dir.join("session.toml");
    let session = lab::CaptureManifest::read(&session_path).unwrap();
    let c = &session.camera[0];
    let camera = session.load_calibration(&session_path, c, None).unwrap();
    let mut source = FrameSource::open(&c.name, &c.input, dir).unwrap();
    let mut identities = IdentityTracker::new(IdentityConfig {
        max_heading_jump_rad: f64::INFINITY,
        ..IdentityConfig::default()
    });
    let mut near = NearSpot::default();
    let mut frame = 0;
    while let Some(image) = source.next_frame().unwrap() {
        let blobs = detect_blobs(&image, &DetectorConfig::default());
        let (pairs, _) = pair_leds(&blobs, 25.0);
        let particles = particles_in_world(0, &camera, session.marker_height_m, &pairs);
        let detections = merge_cameras(&particles, 0.13);
        for r in identities.update(frame as f64 / session.frame_rate_hz, &detections) {
            near.score(&truth, frame, (r.x, r.y, r.heading));
        }
        frame += 1;
    }
    near
}

#[test]
fn a_static_reflection_that_two_robots_pass_steals_no_pair() {
    let tmp = tempfile::tempdir().unwrap();
    render(tmp.path());

    let old = tracked_by_least_distance(tmp.path());
    eprintln!("least distance: {old:?}");
    assert!(
        old.wrong.iter().filter(|w| w.1 > 40.0).count() >= 2,
        "the video should hold the trap: {old:?}"
    );

    for (what, static_blobs) in [
        ("floor spots learned", StaticBlobConfig::default()),
        (
            "no floor spots",
            StaticBlobConfig {
                learn_s: 0.0,
                ..StaticBlobConfig::default()
            },
        ),
    ] {
        let near = tracked(tmp.path(), static_blobs);
        eprintln!("{what}: {near:?}");
        assert!(near.seen >= 20, "{what}: {near:?}");
        assert!(near.wrong.is_empty(), "{what}: {near:?}");
        assert!(near.worst_m < 0.01, "{what}: {near:?}");
    }
}
