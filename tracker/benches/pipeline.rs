//! The whole tracking pipeline after decoding, on the lab's six 1024x768
//! cameras with 5 robots (frames rendered by `synth`, as `sim video` does,
//! and held in memory, as live cameras deliver them): detection, pairing,
//! projection, merge, identities and the live outputs' sentences. The
//! budget: six cameras at 20 Hz (120 camera frames per second) on 2 cores,
//! and under 10 ms from a frame's arrival to its output. Decoding a
//! lossless FFV1 file is measured apart (offline tracking is bound by it).
//!
//! `cargo bench -p tracker --bench pipeline [-- FRAMES]`

use std::time::Instant;

use rand::SeedableRng;
use tracker::{nmea_frame, udp_datagram, BgrImage, FrameSource, Tracker, TrackingOptions};

fn main() {
    let frames: usize = std::env::args()
        .skip(1)
        .find_map(|a| a.parse().ok())
        .unwrap_or(100);
    let dir = tempfile::tempdir().expect("temporary folder");
    let cameras = synth::lab_cameras();
    let floor_m = (datasets::Arena::LAB.length_m, datasets::Arena::LAB.width_m);
    let robots = synth::random_walks(5, 30.0, 2, floor_m).expect("walks");
    // A short video for a real session on disk (and the decoding figure).
    let plan = synth::VideoPlan::lab(2.0, 1);
    synth::write_videos(dir.path(), &cameras, &robots, &plan, |_, _| {}).expect("video");
    let session_path = dir.path().join("session.toml");

    let mut source = FrameSource::open("cam3", "cam3.mkv", dir.path()).expect("video");
    let started = Instant::now();
    let mut decoded = 0;
    while source.next_frame().expect("frame").is_some() {
        decoded += 1;
    }
    let decode_ms = started.elapsed().as_secs_f64() * 1e3 / decoded as f64;

    // 40 time steps of all six cameras in memory.
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
    let steps: Vec<Vec<Vec<u8>>> = (0..40)
        .map(|n| {
            cameras
                .iter()
                .map(|c| synth::render_frame(&c.camera, &robots, n as f64 * 0.05, &plan, &mut rng))
                .collect()
        })
        .collect();
    let mut session = Tracker::open(
        &session_path,
        TrackingOptions {
            floor_m: Some(floor_m),
            ..Default::default()
        },
    )
    .expect("session");
    let (mut worst, mut found) = (0.0f64, 0usize);
    let started = Instant::now();
    for k in 0..frames {
        let step = &steps[k % steps.len()];
        let images: Vec<Option<BgrImage>> = step
            .iter()
            .map(|f| Some(BgrImage::new(1024, 768, f).expect("frame")))
            .collect();
        let arrived = Instant::now();
        let out = session.process_images(&images);
        let sentences = nmea_frame(&out);
        let datagram = udp_datagram(&out);
        worst = worst.max(arrived.elapsed().as_secs_f64() * 1e3);
        found += out.robots.len();
        std::hint::black_box((sentences, datagram));
    }
    let seconds = started.elapsed().as_secs_f64();
    let camera_fps = (frames * cameras.len()) as f64 / seconds;
    println!(
        "pipeline after decoding, 6 x 1024x768, 5 robots: {:.0} camera frames/s ({:.1} six-camera frames/s; budget 120 camera frames/s), worst frame-to-output {:.2} ms (budget 10 ms), {:.1} robots per frame",
        camera_fps,
        frames as f64 / seconds,
        worst,
        found as f64 / frames as f64
    );
    println!("decoding a lossless FFV1 1024x768 file: {decode_ms:.1} ms per frame (one camera, one thread)");
}
