//! A SwisTrack instance as one of the session's cameras: a TCP server here
//! replays a SwisTrack NMEA log (written here from known paths, world
//! coordinates in the arena frame, SwisTrack's 8-field `$PARTICLE`s framed
//! by `$STEP_START` ... `$STEP_STOP`) while a rendered video camera (cam2
//! of the lab, `sim video` as in tests/tracking.rs) sees other robots and
//! one of the same; `plumelab track` merges them into one run file. A
//! stream that stops mid-run is dropped and reported like a camera whose
//! video ended; an instance that refuses the connection is a named error.

use std::io::{Read, Write};
use std::net::TcpListener;
use std::path::{Path, PathBuf};

mod common;
use common::{fails, ok_json, s};
#[path = "common/scripted.rs"]
mod scripted;
use scripted::{scripted_run, truth};

const FRAMES: u64 = 20;

/// The replayed robot only SwisTrack sees: far from cam2, diagonally.
fn lone_robot(frame: u64) -> (f64, f64) {
    (12.0 + 0.02 * frame as f64, 1.0 + 0.01 * frame as f64)
}

/// Scripted robot 0 (tests/common/scripted.rs: (4.2, 2.0) to (5.8, 2.0) in
/// 8 s) as SwisTrack would see it, 2 cm off across its path.
fn shared_robot(frame: u64) -> (f64, f64) {
    (4.2 + 1.6 * (frame as f64 / 10.0) / 8.0, 2.02)
}

fn sentence(name: &str, fields: &[String]) -> String {
    nmea::Sentence::new(name, fields.iter().map(String::as_str)).encode()
}

/// SwisTrack's stream for `frames` steps (its core's framing, its output
/// component's sentences, `%f` numbers), each step's particles
/// `(id, [x_img, y_img, x_world, y_world, area, orientation, compactness])`.
fn swistrack_log(
    frames: std::ops::Range<u64>,
    particles: impl Fn(u64) -> Vec<(u32, [f64; 7])>,
) -> String {
    let mut log = sentence("START", &["Thu Dec 17 14:26:18 2026".into()]);
    log += &sentence("TRIGGER_START", &[]);
    for n in frames {
        log += &sentence("STEP_START", &[]);
        log += &sentence("FRAMENUMBER", &[n.to_string()]);
        for (id, values) in particles(n) {
            let mut fields = vec![id.to_string()];
            fields.extend(values.iter().map(|v| format!("{v:.6}")));
            log += &sentence("PARTICLE", &fields);
        }
        log += &sentence("STEP_STOP", &[]);
    }
    log
}

/// The lone robot's heading, radians.
fn lone_heading() -> f64 {
    0.01f64.atan2(0.02)
}

/// The lone robot and robot 0 in world coordinates (the orientation the
/// image angle, y down, of a camera whose image runs along +x and -y).
fn world_particles(n: u64) -> Vec<(u32, [f64; 7])> {
    let ((x, y), (sx, sy)) = (lone_robot(n), shared_robot(n));
    vec![
        (7, [300.0, 200.0, x, y, 40.0, -lone_heading(), 0.9]),
        (8, [300.0, 200.0, sx, sy, 40.0, 0.0, 0.9]),
    ]
}

/// A SwisTrack instance: on the first connection, `log` at once, then
/// (`close`) the stream's end, or the connection held open without a
/// word until the client goes.
fn serve(log: String, close: bool) -> (u16, std::thread::JoinHandle<()>) {
    let listener = TcpListener::bind("127.0.0.1:0").unwrap();
    let port = listener.local_addr().unwrap().port();
    let server = std::thread::spawn(move || {
        let (mut client, _) = listener.accept().unwrap();
        client.write_all(log.as_bytes()).unwrap();
        if !close {
            // Until the tracker drops the camera: its read ends.
            let _ = client.read(&mut [0u8; 64]);
        }
    });
    (port, server)
}

/// `tmp/lab`: the lab's six cameras' calibrations (and a short video),
/// rendered once.
fn lab_cameras(tmp: &Path) -> PathBuf {
    let lab = tmp.join("lab");
    if !lab.exists() {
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
    }
    lab
}

/// The lab's cam2 rendering the scripted robots for 2 s, and a session of
/// it and a SwisTrack camera at `port` (with `extra` lines in its table).
fn session(tmp: &Path, port: u16, swistrack_table: &str) -> PathBuf {
    let lab = lab_cameras(tmp);
    let dir = tmp.join("video");
    if !dir.exists() {
        let one = tmp.join("one.toml");
        std::fs::write(
            &one,
            format!(
                "format = \"plumelab.session/1\"\nframe_rate_hz = 10\nmarker_height_m = 0.1\n[[camera]]\nname = \"cam2\"\ncalibration = \"{0}/cam2.toml\"\ninput = \"{0}/cam2.mkv\"\n",
                lab.display()
            ),
        )
        .unwrap();
        let script = tmp.join("scripted.mcap");
        scripted_run(&script);
        ok_json(&[
            "sim",
            "video",
            "--cameras",
            s(&one),
            "--run",
            s(&script),
            "--seconds",
            "2",
            "--out",
            s(&dir),
            "--json",
        ]);
    }
    let video = std::fs::read_to_string(dir.join("session.toml")).unwrap();
    let path = dir.join("with-swistrack.toml");
    std::fs::write(
        &path,
        format!(
            "{video}\n[[camera]]\nname = \"swistrack1\"\ninput = \"swistrack://127.0.0.1:{port}\"\n{swistrack_table}"
        ),
    )
    .unwrap();
    path
}

fn track(session: &Path, out: &Path) -> serde_json::Value {
    ok_json(&["track", "--session", s(session), "--out", s(out), "--json"])
}

fn poses(run: &Path) -> Vec<datasets::Pose> {
    datasets::runlog::read_run(run, datasets::runlog::ReadMode::Strict)
        .unwrap()
        .run
        .poses
}

#[test]
fn a_swistrack_instance_is_merged_with_the_video_cameras() {
    let tmp = tempfile::tempdir().unwrap();
    let (port, server) = serve(swistrack_log(0..FRAMES, world_particles), true);
    let session = session(tmp.path(), port, "");
    let out = tmp.path().join("run.mcap");
    let summary = track(&session, &out);
    server.join().unwrap();
    assert_eq!(summary["frames"], FRAMES, "{summary}");
    let truth = truth(&tmp.path().join("video/truth.csv"));
    let poses = poses(&out);
    let (mut lone, mut shared, mut video_only) = (0, 0, 0);
    for p in &poses {
        let frame = (p.t * 10.0).round() as u64;
        let (lx, ly) = lone_robot(frame);
        if (p.x - lx).hypot(p.y - ly) < 0.5 {
            // SwisTrack's own robot, as it sent it (%f: 1e-6).
            assert!((p.x - lx).abs() < 2e-6 && (p.y - ly).abs() < 2e-6, "{p:?}");
            assert!((p.heading - lone_heading()).abs() < 2e-6, "{p:?}: heading");
            lone += 1;
            continue;
        }
        // Every other pose is a rendered robot, seen by cam2.
        let (robot, (x, y, _)) = (0..5u32)
            .filter_map(|r| truth.get(&(frame, r)).map(|t| (r, *t)))
            .min_by(|a, b| {
                let d = |t: &(f64, f64, f64)| (t.0 - p.x).hypot(t.1 - p.y);
                d(&a.1).total_cmp(&d(&b.1))
            })
            .unwrap();
        let error = (x - p.x).hypot(y - p.y);
        assert!(error < 0.05, "{p:?}: {error} m from true robot {robot}");
        if robot == 0 {
            // Seen by both, merged: between cam2's and SwisTrack's, not
            // SwisTrack's alone.
            let (sx, sy) = shared_robot(frame);
            assert!(
                (p.x - sx).hypot(p.y - sy) > 1e-4,
                "{p:?}: SwisTrack's alone"
            );
            assert!(p.y > y - 0.02 && p.y < sy + 0.02, "{p:?}");
            shared += 1;
        } else {
            video_only += 1;
        }
    }
    // Robots are born after 3 frames in a row: frames 2..20 of each.
    let born = FRAMES as usize - 2;
    assert_eq!(lone, born, "SwisTrack's lone robot in every frame");
    assert_eq!(shared, born, "robot 0, one robot of both cameras");
    assert_eq!(video_only, born, "robot 1, cam2's alone");
    // Three robots: the shared one is not two.
    assert_eq!(summary["robots"].as_array().unwrap().len(), 3, "{summary}");
    let dropped = summary["dropped_cameras"].as_array().unwrap();
    assert!(
        dropped.iter().all(
            |d| d["camera"] != "swistrack1" || d["reason"].as_str().unwrap().contains("closed")
        ),
        "{summary}"
    );
}

#[test]
fn a_stalled_instance_is_dropped_and_the_video_goes_on() {
    let tmp = tempfile::tempdir().unwrap();
    let (port, server) = serve(swistrack_log(0..8, world_particles), false);
    let session = session(tmp.path(), port, "[camera.swistrack]\nstall_frames = 10\n");
    let out = tmp.path().join("run.mcap");
    let summary = track(&session, &out);
    server.join().unwrap();
    assert_eq!(summary["frames"], FRAMES, "the video went on: {summary}");
    let dropped = &summary["dropped_cameras"][0];
    assert_eq!(dropped["camera"], "swistrack1", "{summary}");
    assert_eq!(dropped["frame"], 8, "{summary}");
    let reason = dropped["reason"].as_str().unwrap();
    assert!(
        reason.contains("stalled") && reason.contains("10 frame periods"),
        "{reason}"
    );
    // Its robot up to the stall, the video's throughout.
    let poses = poses(&out);
    let last_lone = poses
        .iter()
        .filter(|p| {
            let (x, y) = lone_robot((p.t * 10.0).round() as u64);
            (p.x - x).hypot(p.y - y) < 0.5
        })
        .map(|p| (p.t * 10.0).round() as u64)
        .max();
    assert_eq!(last_lone, Some(7));
    assert!(poses
        .iter()
        .any(|p| (p.t * 10.0).round() as u64 == FRAMES - 1));
}

#[test]
fn an_instance_that_refuses_the_connection_is_named() {
    let tmp = tempfile::tempdir().unwrap();
    // A port nothing listens on: bound, then let go.
    let port = TcpListener::bind("127.0.0.1:0")
        .unwrap()
        .local_addr()
        .unwrap()
        .port();
    let session = session(tmp.path(), port, "");
    let e = fails(&[
        "track",
        "--session",
        s(&session),
        "--out",
        s(&tmp.path().join("r.mcap")),
    ]);
    assert!(
        e.contains("camera swistrack1") && e.contains(&format!("127.0.0.1:{port}")),
        "{e}"
    );
}

#[test]
fn image_positions_are_mapped_through_the_cameras_calibration() {
    let tmp = tempfile::tempdir().unwrap();
    // The instance's camera is the lab's cam3 (its calibration the one
    // `sim video` wrote); its robot drives under it, and the instance
    // sends image positions and angles only (world fields zero).
    let lab = lab_cameras(tmp.path());
    let path = lab.join("cam3.toml");
    let cam3 = calib::tsai::CalibrationFile::read(&path).unwrap().camera();
    let marker = 0.1;
    let under_cam3 = |n: u64| (7.0 + 0.02 * n as f64, 1.5 + 0.01 * n as f64);
    let (port, server) = serve(
        swistrack_log(0..FRAMES, |n| {
            let (x, y) = under_cam3(n);
            let h = lone_heading();
            // The image angle: towards a point ahead along the heading.
            let (u, v) = cam3.world_to_image(x, y, marker).unwrap();
            let (ua, va) = cam3
                .world_to_image(x + 0.01 * h.cos(), y + 0.01 * h.sin(), marker)
                .unwrap();
            vec![(3, [u, v, 0.0, 0.0, 40.0, (va - v).atan2(ua - u), 0.9])]
        }),
        true,
    );
    let table = format!(
        "calibration = \"{}\"\n[camera.swistrack]\npositions = \"image\"\n",
        path.display()
    );
    let session = session(tmp.path(), port, &table);
    let out = tmp.path().join("run.mcap");
    track(&session, &out);
    server.join().unwrap();
    let mut seen = 0;
    for p in poses(&out) {
        let (x, y) = under_cam3((p.t * 10.0).round() as u64);
        if (p.x - x).hypot(p.y - y) < 0.5 {
            // Through the model and back (%f pixels: a micrometre).
            assert!((p.x - x).hypot(p.y - y) < 1e-3, "{p:?} against ({x}, {y})");
            assert!((p.heading - lone_heading()).abs() < 0.01, "{p:?}: heading");
            seen += 1;
        }
    }
    assert_eq!(seen, FRAMES as usize - 2);
}
