//! The tracker's chain on synthetic camera video: `sim video` renders five
//! robots of a run file written here (two passing each other one body
//! apart, two handed over from one camera to the next, one along a wall
//! that reflects its LEDs) under the lab's six cameras; the frames are read
//! back through OpenCV, detected, paired, mapped, merged and given
//! identities; the result is compared with truth.csv by a plain
//! computation here.

use std::collections::BTreeMap;

use lab::CaptureManifest;
use tracker::{
    detect_blobs, merge_cameras, pair_leds, particles_in_world, DetectorConfig, FrameSource,
    IdentityConfig, IdentityTracker,
};

mod common;
use common::{fails, ok_json, s};
#[path = "common/scripted.rs"]
mod scripted;
use scripted::{scripted_run, scripted_video, truth};

#[test]
fn five_robots_under_six_cameras_are_tracked_to_centimetres_without_switches() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = scripted_video(tmp.path());
    let session_path = dir.join("session.toml");
    let session = CaptureManifest::read(&session_path).unwrap();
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
    let mut seen_by: BTreeMap<u32, std::collections::BTreeSet<usize>> = BTreeMap::new(); // true robot -> cameras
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
        particles.retain(|p| datasets::Arena::LAB.contains(p.x, p.y, 0.0));
        let detections = merge_cameras(&particles, 0.13);
        let robots_now = identities.update(frame as f64 / session.frame_rate_hz, &detections);
        for r in &robots_now {
            let cams = detections[r.detection]
                .particles
                .iter()
                .map(|&i| particles[i].camera);
            if let Some(&truth_robot) = assigned.get(&r.robot) {
                seen_by.entry(truth_robot).or_default().extend(cams);
            }
        }
        for r in robots_now {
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
    assert_eq!(frame, 80);
    // Handed over: robot 2 from cam1 to cam2, robot 4 from cam5 to cam6.
    assert_eq!(seen_by[&2], [0, 1].into_iter().collect());
    assert_eq!(seen_by[&4], [4, 5].into_iter().collect());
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

    // The same video through `plumelab track`: the run file's poses against
    // the truth, the image-only files, and the NMEA stream a plain TCP
    // client receives, read back by the SwisTrack import.
    let run = tmp.path().join("tracked.mcap");
    let image_only = tmp.path().join("image-only");
    let port = 41000 + (std::process::id() % 2000) as u16;
    let port_text = port.to_string();
    let args = [
        "track",
        "--session",
        s(&session_path),
        "--out",
        s(&run),
        "--robots",
        "3,7,12,21,30",
        "--image-only",
        s(&image_only),
        "--nmea-tcp",
        &port_text,
        "--nmea-wait-s",
        "30",
        "--json",
    ];
    let child = std::process::Command::new(env!("CARGO_BIN_EXE_plumelab"))
        .args(args)
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let mut stream = None;
    for _ in 0..300 {
        if let Ok(s) = std::net::TcpStream::connect(("127.0.0.1", port)) {
            stream = Some(s);
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(50));
    }
    let mut stream = stream.expect("the NMEA server accepts a client");
    let mut received = String::new();
    std::io::Read::read_to_string(&mut stream, &mut received).unwrap_or_default();
    let output = child.wait_with_output().unwrap();
    assert!(
        output.status.success(),
        "{}",
        String::from_utf8_lossy(&output.stderr)
    );
    let summary: serde_json::Value = serde_json::from_slice(&output.stdout).unwrap();
    for key in [
        "frames",
        "cameras",
        "robots",
        "seconds",
        "frames_per_second",
        "detect_ms_per_frame",
        "decode_ms_per_frame",
        "dropped_cameras",
    ] {
        assert!(!summary[key].is_null(), "{key}: {summary}");
    }
    assert_eq!(summary["frames"], 80);
    assert_eq!(summary["robots"], serde_json::json!([3, 7, 12, 21, 30]));
    // The live latency is measured and reported (its budget is the bench's).
    let latency = &summary["live_latency"];
    assert!(
        latency["max_ms"].as_f64().unwrap() >= latency["mean_ms"].as_f64().unwrap(),
        "{summary}"
    );
    let tracked = datasets::runlog::read_run(&run, datasets::runlog::ReadMode::Strict)
        .unwrap()
        .run;
    assert_eq!(tracked.metadata.robots, vec![3, 7, 12, 21, 30]);
    ok_json(&["datasets", "validate", s(&run), "--json"]);
    let (mut sq, mut n) = (0.0, 0);
    for p in &tracked.poses {
        let frame = (p.t * 10.0).round() as u64;
        let nearest = (0..5u32)
            .filter_map(|r| truth.get(&(frame, r)))
            .map(|t| (t.0 - p.x).hypot(t.1 - p.y))
            .fold(f64::INFINITY, f64::min);
        assert!(nearest < 0.1, "{p:?}: a false robot");
        sq += nearest * nearest;
        n += 1;
    }
    assert!((sq / n as f64).sqrt() <= 0.02);
    let mut rows = 0;
    for k in 1..=6 {
        let csv = std::fs::read_to_string(image_only.join(format!("cam{k}.csv"))).unwrap();
        assert!(csv.starts_with("t,frame,camera,particle,x_image,y_image,heading_image\n"));
        rows += csv.lines().count() - 1;
    }
    assert!(rows >= 380, "{rows} image-only rows");
    // The stream parses as NMEA, frame by frame...
    let mut decoder = nmea::Decoder::new(nmea::ChecksumPolicy::Required);
    decoder.push(received.as_bytes());
    let mut sentences = Vec::new();
    while let Some(frame) = decoder.next_frame() {
        match frame {
            nmea::Frame::Sentence(s) => sentences.push(s),
            other => panic!("not a valid sentence: {other:?}"),
        }
    }
    let frames = sentences.iter().filter(|s| s.name == "FRAMENUMBER").count();
    assert_eq!(frames, 80);
    assert!(sentences.iter().filter(|s| s.name == "PARTICLE").count() >= 380);
    // ...and SwisTrack's import reads the saved stream to the same positions.
    let saved = tmp.path().join("stream.nmea");
    std::fs::write(&saved, &received).unwrap();
    let imported = tmp.path().join("imported");
    ok_json(&[
        "datasets",
        "import",
        "swistrack",
        s(&saved),
        "--frame-rate",
        "10",
        "--out",
        s(&imported),
        "--json",
    ]);
    let back = datasets::runlog::read_run(
        imported.join("stream.mcap"),
        datasets::runlog::ReadMode::Strict,
    )
    .unwrap()
    .run;
    assert_eq!(back.poses.len(), tracked.poses.len());
    for (a, b) in back.poses.iter().zip(&tracked.poses) {
        assert_eq!(a.robot, b.robot);
        assert!((a.t - b.t).abs() < 1e-9 && (a.x - b.x).abs() < 1e-6 && (a.y - b.y).abs() < 1e-6);
    }
}

#[test]
fn bad_camera_inputs_are_named_and_a_camera_that_ends_is_dropped() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("video");
    // Two cameras for a short video: cam2 and cam3 of the lab.
    let lab = tmp.path().join("lab");
    ok_json(&[
        "sim",
        "video",
        "--robots",
        "2",
        "--seconds",
        "0.5",
        "--out",
        s(&lab),
        "--json",
    ]);
    let two = tmp.path().join("two.toml");
    std::fs::write(
        &two,
        format!(
            "format = \"plumelab.session/1\"\nframe_rate_hz = 10\nmarker_height_m = 0.1\n[[camera]]\nname = \"cam2\"\ncalibration = \"{0}/cam2.toml\"\ninput = \"{0}/cam2.mkv\"\n[[camera]]\nname = \"cam3\"\ncalibration = \"{0}/cam3.toml\"\ninput = \"{0}/cam3.mkv\"\n",
            lab.display()
        ),
    )
    .unwrap();
    // The scripted robots: three of them under cam2.
    let script = tmp.path().join("scripted.mcap");
    scripted_run(&script);
    ok_json(&[
        "sim",
        "video",
        "--cameras",
        s(&two),
        "--run",
        s(&script),
        "--seconds",
        "2",
        "--out",
        s(&dir),
        "--json",
    ]);
    let session = dir.join("session.toml");
    let text = std::fs::read_to_string(&session).unwrap();
    let out = tmp.path().join("run.mcap");
    // cam3's input a shorter recording: dropped when it ends, cam2 goes on.
    std::fs::copy(lab.join("cam3.mkv"), dir.join("short.mkv")).unwrap();
    std::fs::write(
        &session,
        text.replace("input = \"cam3.mkv\"", "input = \"short.mkv\""),
    )
    .unwrap();
    let summary = ok_json(&[
        "track",
        "--session",
        s(&session),
        "--out",
        s(&out),
        "--json",
    ]);
    assert_eq!(summary["frames"], 20);
    assert_eq!(summary["dropped_cameras"][0]["camera"], "cam3");
    assert_eq!(summary["dropped_cameras"][0]["frame"], 5);
    // Image positions only, without calibrations (what the rose pattern
    // needs before the cameras are calibrated), read by calib's track reader.
    std::fs::write(&session, &text).unwrap();
    let calibration2 = std::fs::read_to_string(dir.join("cam2.toml")).unwrap();
    std::fs::remove_file(dir.join("cam2.toml")).unwrap();
    let image_only = tmp.path().join("image-only");
    let summary = ok_json(&[
        "track",
        "--session",
        s(&session),
        "--image-only",
        s(&image_only),
        "--json",
    ]);
    assert!(summary["out"].is_null());
    let csv = std::fs::read_to_string(image_only.join("cam2.csv")).unwrap();
    let rose_camera = calib::rose::RoseCamera {
        name: "cam2".into(),
        track: "cam2.csv".into(),
        image_size: [1024, 768],
        pixel_size_mm: 0.0046,
        focal_mm: Some(1.8),
        camera_height_m: Some(1.6),
        camera_height_range_m: None,
        particle: Some(0),
    };
    let samples =
        calib::rose::parse_track(&csv, &image_only.join("cam2.csv"), &rose_camera).unwrap();
    assert!(samples.len() >= 15, "{} samples", samples.len());
    std::fs::write(dir.join("cam2.toml"), calibration2).unwrap();
    // A missing video names the camera and the file.
    std::fs::write(
        &session,
        text.replace("input = \"cam3.mkv\"", "input = \"gone.mkv\""),
    )
    .unwrap();
    let e = fails(&["track", "--session", s(&session), "--out", s(&out)]);
    assert!(e.contains("camera cam3") && e.contains("gone.mkv"), "{e}");
    // A calibration of another image size.
    let calibration = std::fs::read_to_string(dir.join("cam2.toml")).unwrap();
    std::fs::write(
        dir.join("cam2.toml"),
        calibration.replace("width_px = 1024", "width_px = 1280"),
    )
    .unwrap();
    std::fs::write(&session, &text).unwrap();
    let e = fails(&["track", "--session", s(&session), "--out", s(&out)]);
    assert!(
        e.contains("camera cam2") && e.contains("(1280, 768)") && e.contains("(1024, 768)"),
        "{e}"
    );
    // A corrupt video.
    std::fs::write(dir.join("cam2.toml"), &calibration).unwrap();
    std::fs::write(dir.join("cam3.mkv"), b"not a video").unwrap();
    let e = fails(&["track", "--session", s(&session), "--out", s(&out)]);
    assert!(e.contains("camera cam3") && e.contains("cam3.mkv"), "{e}");
}
