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

/// Per (frame, robot) the true (x, y, heading): the rendered paths at
/// each frame's time (10 Hz).
fn truth() -> BTreeMap<(u64, u32), (f64, f64, f64)> {
    let paths = paths();
    (0..(SECONDS * 10.0) as u64)
        .flat_map(|frame| {
            paths.iter().filter_map(move |p| {
                p.at(frame as f64 / 10.0)
                    .map(|pose| ((frame, p.robot), pose))
            })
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
        let turn = ((heading - th + PI).rem_euclid(2.0 * PI) - PI)
            .abs()
            .to_degrees();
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
    let truth = truth();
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
            assert_eq!(
                frame.robots.len(),
                2,
                "frame {}: {:?}",
                frame.frame,
                frame.robots
            );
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
    let truth = truth();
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

/// A 1024 x 768 dark frame with 3 x 3 pixel spots (BGR) where `camera`
/// sees these world points at the LEDs' height.
fn spots_frame(camera: &calib::tsai::TsaiCamera, spots: &[((f64, f64), [u8; 3])]) -> Vec<u8> {
    let (w, h) = (1024, 768);
    let mut pixels = vec![8u8; 3 * w * h];
    for &((x, y), bgr) in spots {
        let (u, v) = camera.world_to_image(x, y, 0.1).unwrap();
        for y in v as usize - 1..=v as usize + 1 {
            for x in u as usize - 1..=u as usize + 1 {
                pixels[3 * (y * w + x)..3 * (y * w + x) + 3].copy_from_slice(&bgr);
            }
        }
    }
    pixels
}

#[test]
fn a_background_frame_makes_its_blobs_floor_from_the_first_frame() {
    let dir = tempfile::tempdir().unwrap();
    let cameras: Vec<_> = synth::lab_cameras().into_iter().take(1).collect();
    let camera = cameras[0].camera;
    synth::write_capture_manifest(dir.path(), &cameras, 10.0, 0.1, |n| format!("{n}.mkv")).unwrap();
    let (red, green) = ([20, 30, 240], [30, 230, 20]);
    // The floor: a red spot. A robot whose red LED is hidden stands with its
    // green one the LED spacing from the spot: a false robot, unless the
    // spot is known to be floor.
    let spot = ((1.7, 2.2), red);
    let background = spots_frame(&camera, &[spot]);
    // The background as a binary PPM (RGB), which OpenCV reads.
    let mut ppm = b"P6\n1024 768\n255\n".to_vec();
    ppm.extend(background.chunks(3).flat_map(|p| [p[2], p[1], p[0]]));
    std::fs::write(dir.path().join("background.ppm"), ppm).unwrap();
    let frame = spots_frame(&camera, &[spot, ((1.75, 2.2), green)]);
    let image = tracker::BgrImage::new(1024, 768, &frame).unwrap();
    let robots_with = |backgrounds: &[(&str, &str)]| {
        let options = TrackingOptions {
            static_blobs: StaticBlobConfig {
                learn_s: 0.0,
                ..StaticBlobConfig::default()
            },
            background_frames: backgrounds
                .iter()
                .map(|(c, f)| (c.to_string(), f.into()))
                .collect(),
            ..TrackingOptions::default()
        };
        let mut tracker = Tracker::for_images(&dir.path().join("session.toml"), options)?;
        let robots: usize = (0..10)
            .map(|_| tracker.process_images(&[Some(image.clone())]).robots.len())
            .sum();
        Ok::<usize, tracker::TrackError>(robots)
    };
    assert_eq!(
        robots_with(&[]).unwrap(),
        8,
        "without the background: a false robot from frame 3"
    );
    assert_eq!(robots_with(&[("cam1", "background.ppm")]).unwrap(), 0);
    let e = robots_with(&[("cam1", "gone.ppm")])
        .unwrap_err()
        .to_string();
    assert!(e.contains("camera cam1") && e.contains("gone.ppm"), "{e}");
}
