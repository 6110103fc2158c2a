//! The tracker pairs the cameras' frames by the trigger pulse they were
//! exposed on: rendered frames of two of the lab's cameras, the first of
//! which loses one pulse, handed over as they would arrive (each camera's
//! next frame together), come out with the robot where it was at each
//! pulse, not one pulse off after the loss.
//!
//! And the pairing of one frame's blobs with what is known: a red
//! reflection 3 cm from a robot's green LED, which the plain least-distance
//! pairing takes for the robot's red LED, is refused by the LED spacing; one
//! that lies the spacing away, by the robot's predicted heading or because
//! it is known to be floor.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use tracker::{
    pair_leds, pair_leds_known, BgrImage, Blob, LedColour, PairingPrior, PredictedMarker,
    PulsedImage, Tracker, TrackingOptions,
};

/// The robot's true place at `pulse`: along the tunnel under cam1
/// (x = 1.5 m), 2 cm a pulse.
fn robot_x(pulse: u64) -> f64 {
    1.1 + 0.02 * pulse as f64
}

#[test]
fn frames_after_a_lost_one_meet_the_frames_of_their_own_pulse() {
    let dir = tempfile::tempdir().unwrap();
    let cameras: Vec<_> = synth::lab_cameras().into_iter().take(2).collect();
    synth::write_capture_manifest(dir.path(), &cameras, 10.0, 0.1, |n| format!("{n}.mkv")).unwrap();
    let mut tracker =
        Tracker::for_images(&dir.path().join("session.toml"), TrackingOptions::default()).unwrap();
    let plan = synth::VideoPlan::lab(0.0, 3);
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let lost = 5;
    // Each camera's frames, in its own order; cam1 has none of pulse 5.
    let streams: Vec<Vec<(u64, Vec<u8>)>> = cameras
        .iter()
        .enumerate()
        .map(|(k, c)| {
            (0..12)
                .filter(|&pulse| (k, pulse) != (0, lost))
                .map(|pulse| {
                    let poses = [(1, robot_x(pulse), 2.0, 0.0)];
                    (
                        pulse,
                        synth::render_live_frame(&c.camera, &poses, &plan, &mut rng),
                    )
                })
                .collect()
        })
        .collect();
    // By arrival: the n-th frame of each camera together.
    let mut paired = Vec::new();
    for n in 0..11 {
        let images: Vec<PulsedImage> = streams
            .iter()
            .enumerate()
            .map(|(camera, s)| {
                let (pulse, pixels) = &s[n];
                let sensor = &cameras[camera].camera.sensor;
                let (w, h) = (sensor.width_px, sensor.height_px);
                PulsedImage {
                    camera,
                    pulse: *pulse,
                    image: BgrImage::new(w as usize, h as usize, pixels).unwrap(),
                }
            })
            .collect();
        tracker.receive_images(&images).unwrap();
        paired.extend(std::iter::from_fn(|| tracker.paired_frame()));
    }
    let pulses: Vec<u64> = paired.iter().map(|f| f.frame).collect();
    assert_eq!(pulses, (0..11).collect::<Vec<_>>());
    for frame in &paired {
        if frame.frame == lost {
            assert_eq!(frame.missed, ["cam1"]);
            assert!(frame.detections.is_empty(), "cam2 does not see the robot");
            continue;
        }
        assert!(frame.missed.is_empty(), "pulse {}", frame.frame);
        let [seen] = frame.detections.as_slice() else {
            panic!("pulse {}: {:?}", frame.frame, frame.detections);
        };
        // A pulse off would be 2 cm off.
        assert!(
            (seen.x - robot_x(frame.frame)).abs() < 0.003 && (seen.y - 2.0).abs() < 0.003,
            "pulse {}: {seen:?}",
            frame.frame
        );
    }
    let counts = tracker.camera_pulses();
    assert_eq!(
        (counts[0].frames, counts[0].missed.as_slice()),
        (11, &[lost][..])
    );
    assert_eq!((counts[1].frames, counts[1].missed.len()), (11, 0));
}

const MARKER_M: f64 = 0.1;
const SPACING_M: f64 = 0.05;

/// A blob of `colour` where `camera` sees world point (x, y) at the
/// marker height.
fn seen(camera: &calib::tsai::TsaiCamera, colour: LedColour, x: f64, y: f64) -> Blob {
    let (u, v) = camera.world_to_image(x, y, MARKER_M).unwrap();
    Blob {
        colour,
        x: u,
        y: v,
        area: 9,
        compactness: 0.9,
        intensity: 500.0,
    }
}

/// A robot at (x, y) heading `heading`: its red and green LED blobs.
fn robot(camera: &calib::tsai::TsaiCamera, x: f64, y: f64, heading: f64) -> [Blob; 2] {
    let (dx, dy) = (
        SPACING_M / 2.0 * heading.cos(),
        SPACING_M / 2.0 * heading.sin(),
    );
    [
        seen(camera, LedColour::Red, x - dx, y - dy),
        seen(camera, LedColour::Green, x + dx, y + dy),
    ]
}

#[test]
fn a_reflection_beside_the_green_led_does_not_steal_the_robots_pair() {
    let camera = synth::lab_cameras()[0].camera;
    // Robot heading +x at (1.8, 2.3): green LED at (1.825, 2.3).
    let [red, green] = robot(&camera, 1.8, 2.3, 0.0);
    // A red reflection 3 cm from the green LED, across the robot's path.
    let reflection = seen(&camera, LedColour::Red, 1.825, 2.33);
    let blobs = [reflection, green, red];
    // The plain pairing takes the nearer red blob: the reflection.
    let (plain, _) = pair_leds(&blobs, 26.0);
    assert_eq!(plain.len(), 1);
    assert_eq!(
        plain[0].red, reflection,
        "the trap: least distance takes the reflection"
    );
    let prior = PairingPrior {
        camera: &camera,
        marker_height_m: MARKER_M,
        led_spacing_m: SPACING_M,
        predictions: &[],
    };
    let (pairs, alone) = pair_leds_known(&blobs, &[false; 3], &prior);
    assert_eq!(pairs.len(), 1);
    assert_eq!((pairs[0].red, pairs[0].green), (red, green));
    assert_eq!(alone, [reflection]);

    // A reflection the spacing away (5 cm from the green LED, 45 degrees
    // off the robot's axis): the spacing cannot tell...
    let (gx, gy) = (1.825, 2.3);
    let (c, s) = (135f64.to_radians().cos(), 135f64.to_radians().sin());
    let spaced = seen(
        &camera,
        LedColour::Red,
        gx + SPACING_M * c,
        gy + SPACING_M * s,
    );
    let blobs = [spaced, green, red];
    // ...the robot's predicted marker can: it is heading +x.
    let predictions = [PredictedMarker {
        x: 1.8 - 0.002,
        y: 2.3,
        heading: 0.02,
    }];
    let prior = PairingPrior {
        predictions: &predictions,
        ..prior
    };
    let (pairs, alone) = pair_leds_known(&blobs, &[false; 3], &prior);
    assert_eq!((pairs[0].red, alone.as_slice()), (red, &[spaced][..]));
    // Ordered the other way round, the same.
    let blobs = [red, green, spaced];
    let (pairs, _) = pair_leds_known(&blobs, &[false; 3], &prior);
    assert_eq!(pairs[0].red, red);
    // Without a prediction (a robot just come into view) a blob known to be
    // floor is not taken either...
    let unpredicted = PairingPrior {
        predictions: &[],
        ..prior
    };
    let (pairs, _) = pair_leds_known(&blobs, &[false, false, true], &unpredicted);
    assert_eq!(pairs[0].red, red);
    // ...nor alone: a robot whose red LED is hidden has no pair rather
    // than one with the floor.
    let (pairs, alone) = pair_leds_known(&[green, spaced], &[false, true], &unpredicted);
    assert!(pairs.is_empty() && alone.len() == 2, "{pairs:?}");
    // Where the prediction says a robot is, a blob on the floor spot is its
    // LED (a robot driving over the spot).
    let (pairs, _) = pair_leds_known(&[red, green], &[true, false], &prior);
    assert_eq!(pairs.len(), 1);
    // Two floor blobs the spacing apart: a robot that stood still from the
    // start, not floor.
    let (pairs, _) = pair_leds_known(&[red, green], &[true, true], &unpredicted);
    assert_eq!(pairs.len(), 1);
}

#[test]
fn the_led_spacing_holds_at_the_image_border_through_the_calibration() {
    let camera = synth::lab_cameras()[0].camera;
    let prior = PairingPrior {
        camera: &camera,
        marker_height_m: MARKER_M,
        led_spacing_m: SPACING_M,
        predictions: &[],
    };
    // A robot near the image corner: its LEDs fewer pixels apart than at
    // the centre (the lens), still 5 cm on the plane.
    let (x, y) = camera.image_to_world(30.0, 30.0, MARKER_M).unwrap();
    let corner = robot(&camera, x, y, 0.7);
    let centre = robot(&camera, 1.5, 2.0, 0.7);
    let px = |[r, g]: [Blob; 2]| (r.x - g.x).hypot(r.y - g.y);
    assert!(
        px(corner) < 0.9 * px(centre),
        "{} {}",
        px(corner),
        px(centre)
    );
    let (pairs, _) = pair_leds_known(&corner, &[false; 2], &prior);
    assert_eq!(pairs.len(), 1);
    // LEDs 8 cm or 2 cm apart are no robot, at the centre and the border.
    for (x, y) in [(1.5, 2.0), (x, y)] {
        for d in [0.08, 0.02] {
            let far = [
                seen(&camera, LedColour::Red, x, y),
                seen(&camera, LedColour::Green, x + d, y),
            ];
            let (pairs, alone) = pair_leds_known(&far, &[false; 2], &prior);
            assert!(pairs.is_empty() && alone.len() == 2, "{d} m at ({x}, {y})");
        }
    }
}
