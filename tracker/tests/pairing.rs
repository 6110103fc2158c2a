//! The tracker pairs the cameras' frames by the trigger pulse they were
//! exposed on: rendered frames of two of the lab's cameras, the first of
//! which loses one pulse, handed over as they would arrive (each camera's
//! next frame together), come out with the robot where it was at each
//! pulse, not one pulse off after the loss.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use tracker::{BgrImage, PulsedImage, Tracker, TrackingOptions};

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
