//! World particles, the multi-camera merge and identities, on scenes with
//! known answers.

use rand::SeedableRng;
use rand_distr::{Distribution, Normal};
use tracker::{
    merge_cameras, particles_in_world, Blob, Detection, IdentityConfig, IdentityTracker, LedColour,
    LedPair, Particle, CENTRE_SD_M, CORNER_SD_M,
};

const MARKER: f64 = 0.1;

fn blob(colour: LedColour, (x, y): (f64, f64)) -> Blob {
    Blob {
        colour,
        x,
        y,
        area: 9,
        compactness: 0.9,
        intensity: 100.0,
    }
}

#[test]
fn a_pair_maps_to_the_midpoint_of_its_leds_heading_red_to_green() {
    let camera = synth::tilted_lab_camera();
    // A robot at (2.3, 1.2) heading 30 degrees, LEDs 5 cm apart.
    let (x, y, heading) = (2.3, 1.2, 30f64.to_radians());
    let (dx, dy) = (0.025 * heading.cos(), 0.025 * heading.sin());
    let red = camera.world_to_image(x - dx, y - dy, MARKER).unwrap();
    let green = camera.world_to_image(x + dx, y + dy, MARKER).unwrap();
    let pair = LedPair {
        red: blob(LedColour::Red, red),
        green: blob(LedColour::Green, green),
    };
    let p = particles_in_world(4, &camera, MARKER, &[pair])[0];
    assert_eq!(p.camera, 4);
    assert!((p.x - x).abs() < 1e-9 && (p.y - y).abs() < 1e-9, "{p:?}");
    assert!((p.heading - heading).abs() < 1e-9);
    assert!(p.sd_m > CENTRE_SD_M && p.sd_m < CORNER_SD_M);
    // At the image centre and the corner: the stated accuracies.
    let at = |u: f64, v: f64| {
        let pair = LedPair {
            red: blob(LedColour::Red, (u - 3.0, v)),
            green: blob(LedColour::Green, (u + 3.0, v)),
        };
        particles_in_world(0, &camera, MARKER, &[pair])[0].sd_m
    };
    assert!((at(512.0, 384.0) - CENTRE_SD_M).abs() < 1e-12);
    assert!((at(3.0, 0.0) - CORNER_SD_M).abs() < 1e-3);
}

fn particle(camera: usize, x: f64, y: f64, sd_m: f64) -> Particle {
    Particle {
        camera,
        x,
        y,
        heading: 0.5,
        image: (0.0, 0.0),
        image_angle: 0.0,
        sd_m,
        area: 18,
        compactness: 0.9,
    }
}

#[test]
fn overlapping_cameras_merge_one_robot_and_never_two_of_one_camera() {
    let particles = [
        particle(0, 5.000, 2.000, 0.02), // robot A near camera 0's centre
        particle(1, 5.012, 2.004, 0.08), // robot A at camera 1's border
        particle(0, 5.100, 2.000, 0.02), // robot B, 10 cm from A, camera 0
        particle(1, 7.000, 2.000, 0.05), // robot C, camera 1 only
    ];
    let mut merged = merge_cameras(&particles, 0.13);
    merged.sort_by(|a, b| a.x.total_cmp(&b.x));
    assert_eq!(merged.len(), 3, "{merged:?}");
    let a = &merged[0];
    assert_eq!(a.particles.len(), 2);
    // Weighted by 1 / sd^2: 2500 and 156.25.
    let w = (2500.0, 156.25);
    assert!((a.x - (5.0 * w.0 + 5.012 * w.1) / (w.0 + w.1)).abs() < 1e-12);
    assert!((a.sd_m - (w.0 + w.1).sqrt().recip()).abs() < 1e-12);
    assert_eq!(merged[1].particles, vec![2]);
    assert!((merged[1].heading - 0.5).abs() < 1e-12);
}

/// The frames of two robots passing each other 13 cm apart (one body),
/// in opposite directions at 20 cm/s, seen at 10 Hz with 3 mm noise, and a
/// one-frame reflection.
fn passing(seed: u64) -> Vec<Vec<(usize, Detection)>> {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let noise = Normal::new(0.0, 0.003).unwrap();
    (0..100)
        .map(|f| {
            let t = f as f64 * 0.1;
            let mut frame = vec![
                (0, 1.0 + 0.2 * t, 2.0, 0.0),
                (1, 3.0 - 0.2 * t, 2.13, std::f64::consts::PI),
            ];
            if f == 40 {
                frame.push((99, 2.05, 2.3, 0.0)); // a reflection
            }
            if (60..65).contains(&f) {
                frame.remove(0); // robot 0 unseen for 5 frames
            }
            frame
                .into_iter()
                .map(|(truth, x, y, h)| {
                    (
                        truth,
                        Detection {
                            x: x + noise.sample(&mut rng),
                            y: y + noise.sample(&mut rng),
                            heading: h,
                            sd_m: 0.02,
                            particles: vec![],
                        },
                    )
                })
                .collect()
        })
        .collect()
}

#[test]
fn identities_survive_a_pass_at_one_body_apart_and_reflections_make_no_robot() {
    for seed in 0..20 {
        let mut tracker = IdentityTracker::new(IdentityConfig {
            robot_ids: vec![3, 7],
            ..Default::default()
        });
        let mut identity: std::collections::BTreeMap<usize, u32> = Default::default();
        for (f, frame) in passing(seed).into_iter().enumerate() {
            let detections: Vec<Detection> = frame.iter().map(|(_, d)| d.clone()).collect();
            for r in tracker.update(f as f64 * 0.1, &detections) {
                let truth = frame[r.detection].0;
                assert_ne!(
                    truth, 99,
                    "seed {seed}: the reflection became robot {}",
                    r.robot
                );
                let id = *identity.entry(truth).or_insert(r.robot);
                assert_eq!(
                    id, r.robot,
                    "seed {seed} frame {f}: robot {truth} switched from {id} to {}",
                    r.robot
                );
            }
        }
        // Ids in order of first appearance, as given.
        assert_eq!(identity.get(&0), Some(&3), "seed {seed}");
        assert_eq!(identity.get(&1), Some(&7), "seed {seed}");
    }
}
