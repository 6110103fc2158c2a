//! `plumelab track`'s frame rate on the lab's six 1024x768 cameras from
//! lossless FFV1 files (rendered by `synth` at bench time, 5 robots,
//! seeded): the tracker decoding each camera when it asks for a frame (the
//! old way, `frames_ahead = 0`) against each camera decoded ahead on its
//! own thread (the default), same files, same run; the two must give the
//! same robots in every frame. Then where the time goes, one camera frame
//! at a time in one thread: decode, detect, pair + world, and per
//! six-camera frame merge + identity; and the decoder's own limit, all six
//! files decoded at once and nothing else done.
//!
//! `cargo bench -p tracker --bench frame_rate [-- SECONDS]` (default 5 s
//! of video at the lab's 10 Hz).

use std::path::Path;
use std::time::{Duration, Instant};

use tracker::{
    detect_blobs, merge_cameras, pair_leds, particles_in_world, DecodeOptions, DetectorConfig,
    FrameSource, IdentityConfig, IdentityTracker, TrackedRobot, Tracker, TrackingOptions,
};

/// The red-green pairing limit for the stage timing, pixels (twice the
/// LEDs' distance in the lab's cameras; the tracker's own is the same
/// within a pixel or two).
const MAX_SEPARATION_PX: f64 = 26.0;

fn main() {
    let seconds: f64 = std::env::args()
        .skip(1)
        .find_map(|a| a.parse().ok())
        .unwrap_or(5.0);
    let dir = tempfile::tempdir().expect("temporary folder");
    let cameras = synth::lab_cameras();
    let floor_m = (datasets::Arena::LAB.length_m, datasets::Arena::LAB.width_m);
    let robots = synth::random_walks(5, seconds + 1.0, 7, floor_m).expect("walks");
    let plan = synth::VideoPlan::lab(seconds, 11);
    let started = Instant::now();
    synth::write_videos(dir.path(), &cameras, &robots, &plan, |_, _| {}).expect("video");
    eprintln!(
        "rendered {} cameras x {} frames in {:.0} s",
        cameras.len(),
        plan.frames(),
        started.elapsed().as_secs_f64()
    );
    let session = dir.path().join("session.toml");
    let names: Vec<String> = cameras.iter().map(|c| c.name.clone()).collect();

    // Old and new, twice each in turn (the machine is shared: the better
    // of two).
    let (mut old, mut new) = (f64::INFINITY, f64::INFINITY);
    let mut reference = None;
    for _ in 0..2 {
        for frames_ahead in [0, DecodeOptions::default().frames_ahead] {
            let (took, robots) = track(&session, floor_m, frames_ahead);
            let best = if frames_ahead == 0 {
                &mut old
            } else {
                &mut new
            };
            *best = best.min(took.as_secs_f64());
            match &reference {
                None => reference = Some(robots),
                Some(r) => assert!(*r == robots, "decoding ahead changed the tracked robots"),
            }
        }
    }
    let frames = plan.frames() as f64;
    println!(
        "plumelab track, six 1024x768 FFV1 cameras, 5 robots, {} cores: decoded when asked {:.1} frames/s, each camera decoded ahead on its own thread {:.1} frames/s (target 10; same robots in every frame)",
        std::thread::available_parallelism().map_or(1, |n| n.get()),
        frames / old,
        frames / new
    );

    // Stages, one thread.
    let mut sources: Vec<FrameSource> = names
        .iter()
        .map(|n| FrameSource::open(n, &format!("{n}.mkv"), dir.path()).expect("video"))
        .collect();
    let calibrations: Vec<calib::tsai::TsaiCamera> = cameras.iter().map(|c| c.camera).collect();
    let detector = DetectorConfig::default();
    let mut identity = IdentityTracker::new(IdentityConfig::default());
    let mut stage = [Duration::ZERO; 4];
    let mut steps = 0u32;
    'frames: loop {
        let mut particles = Vec::new();
        for (k, source) in sources.iter_mut().enumerate() {
            let t0 = Instant::now();
            let Some(image) = source.next_frame().expect("frame") else {
                break 'frames;
            };
            let t1 = Instant::now();
            let blobs = detect_blobs(&image, &detector);
            let t2 = Instant::now();
            let (pairs, _) = pair_leds(&blobs, MAX_SEPARATION_PX);
            particles.extend(particles_in_world(
                k,
                &calibrations[k],
                plan.marker_height_m,
                &pairs,
            ));
            let t3 = Instant::now();
            stage[0] += t1 - t0;
            stage[1] += t2 - t1;
            stage[2] += t3 - t2;
        }
        let t0 = Instant::now();
        let detections = merge_cameras(&particles, 0.13);
        std::hint::black_box(identity.update(steps as f64 / plan.fps, &detections));
        stage[3] += t0.elapsed();
        steps += 1;
    }
    let per = |d: Duration, n: u32| d.as_secs_f64() * 1e3 / n as f64;
    let camera_frames = steps * cameras.len() as u32;
    println!(
        "per stage, one thread: decode {:.1} ms, detect {:.2} ms, pair + world {:.3} ms per camera frame; merge + identity {:.3} ms per six-camera frame",
        per(stage[0], camera_frames),
        per(stage[1], camera_frames),
        per(stage[2], camera_frames),
        per(stage[3], steps)
    );

    // The decoder's own limit: the six files decoded at once, nothing else.
    let started = Instant::now();
    std::thread::scope(|scope| {
        for n in &names {
            let dir = dir.path();
            scope.spawn(move || {
                let mut source = FrameSource::open(n, &format!("{n}.mkv"), dir).expect("video");
                while source.next_frame().expect("frame").is_some() {}
            });
        }
    });
    println!(
        "the decoder alone, six files at once: {:.1} six-camera frames/s",
        frames / started.elapsed().as_secs_f64()
    );
}

/// Tracks the session to its end: the time, and every frame's robots.
fn track(
    session: &Path,
    floor_m: (f64, f64),
    frames_ahead: usize,
) -> (Duration, Vec<(u64, Vec<TrackedRobot>)>) {
    let mut tracker = Tracker::open(
        session,
        TrackingOptions {
            floor_m: Some(floor_m),
            decode: DecodeOptions { frames_ahead },
            ..Default::default()
        },
    )
    .expect("session");
    let started = Instant::now();
    let mut robots = Vec::new();
    while let Some(out) = tracker.next_frame() {
        robots.push((out.frame, out.robots));
    }
    (started.elapsed(), robots)
}
