//! SwisTrack import: both NMEA layouts and the particles file, and the errors.

use std::path::Path;

use datasets::import::{
    import_swistrack_files, parse_swistrack, FileLayout, HeadingSource, ImportError, NmeaLayout,
    SwisTrackOptions,
};
use proptest::prelude::*;

fn nmea(name: &str, fields: &[&str]) -> String {
    nmea::Sentence::new(name, fields.iter().copied()).encode()
}

fn current_log() -> String {
    let mut log = String::new();
    for frame in 100..110u32 {
        log += &nmea("FRAMENUMBER", &[&frame.to_string()]);
        let x = format!("{}", 14.0 - 0.01 * (frame - 100) as f64);
        log += &nmea(
            "PARTICLE",
            &["1", "512.5", "384.25", &x, "2.0", "40", "3.14159", "0.8"],
        );
        log += &nmea(
            "PARTICLE",
            &["2", "100", "200", "10.0", "1.5", "38", "0", "0.7"],
        );
        log += &nmea("STEP_STOP", &[]);
    }
    log
}

#[test]
fn current_layout_nmea_log() {
    let options = SwisTrackOptions {
        frame_rate_hz: 10.0,
        heading: HeadingSource::ImageAngle,
        ..Default::default()
    };
    let r = parse_swistrack(
        current_log().as_bytes(),
        Path::new("old/run-7.nmea"),
        &options,
    )
    .unwrap();
    assert_eq!(r.format, "swistrack-nmea");
    assert_eq!(r.frames, 10);
    assert_eq!(r.particles, 20);
    assert_eq!(r.run.metadata.run_id, "run-7");
    assert_eq!(r.run.metadata.robots, vec![1, 2]);
    assert_eq!(r.ignored_sentences["STEP_STOP"], 10);
    let p = r.run.poses[2];
    assert_eq!(
        (p.robot, p.t, p.x, p.y, p.heading),
        (1, 0.1, 13.99, 2.0, 3.14159)
    );
    assert_eq!(r.run.metadata.duration_s, 0.9);
}

#[test]
fn old_layout_is_detected_and_units_apply() {
    let log = nmea("FRAMENUMBER", &["0"])
        + &nmea("PARTICLE", &["3", "1500", "2000", "90"])
        + "$FRAMENUMBER,1\n$PARTICLE,3,1510,2000,90\n";
    let options = SwisTrackOptions {
        world_unit_m: 0.001,
        orientation_in_degrees: true,
        heading: HeadingSource::ImageAngle,
        ..Default::default()
    };
    let r = parse_swistrack(log.as_bytes(), Path::new("a.txt"), &options).unwrap();
    assert_eq!(r.run.poses.len(), 2);
    assert_eq!((r.run.poses[0].x, r.run.poses[0].y), (1.5, 2.0));
    assert!((r.run.poses[0].heading - std::f64::consts::FRAC_PI_2).abs() < 1e-15);
    // Forcing the other layout is an error naming the line.
    let forced = SwisTrackOptions {
        layout: NmeaLayout::Current,
        ..Default::default()
    };
    let err = parse_swistrack(log.as_bytes(), Path::new("a.txt"), &forced).unwrap_err();
    assert!(matches!(err, ImportError::Line { line: 2, .. }), "{err}");
}

#[test]
fn bad_checksums_and_missing_fields_name_the_line() {
    let mut log = current_log();
    log = log.replacen("*", "*00\r\n$X*", 1); // break the first checksum
    let err = parse_swistrack(
        log.as_bytes(),
        Path::new("b.nmea"),
        &SwisTrackOptions::default(),
    )
    .unwrap_err();
    assert!(
        err.to_string().starts_with("b.nmea:1: checksum mismatch"),
        "{err}"
    );

    let log = "$FRAMENUMBER,1\n$PARTICLE,1,2,3\n";
    let err = parse_swistrack(
        log.as_bytes(),
        Path::new("c.nmea"),
        &SwisTrackOptions::default(),
    )
    .unwrap_err();
    assert!(matches!(err, ImportError::Line { line: 2, .. }), "{err}");
    let log = "$FRAMENUMBER,1\n$PARTICLE,x,1,2,0\n";
    let err = parse_swistrack(
        log.as_bytes(),
        Path::new("c.nmea"),
        &SwisTrackOptions::default(),
    )
    .unwrap_err();
    assert!(
        err.to_string().contains("c.nmea:2") && err.to_string().contains("(id)"),
        "{err}"
    );
    let log = "$PARTICLE,1,1,2,0\n";
    let err = parse_swistrack(
        log.as_bytes(),
        Path::new("d.nmea"),
        &SwisTrackOptions::default(),
    )
    .unwrap_err();
    assert!(err.to_string().contains("before any FRAMENUMBER"), "{err}");
}

#[test]
fn skip_bad_lines_keeps_the_rest_and_lists_what_was_skipped() {
    let log = "$FRAMENUMBER,1\n$PARTICLE,1,1,2,0\n$PARTICLE,1,oops,2,0\n$FRAMENUMBER,2\n$PARTICLE,1,1.1,2,0\n";
    let options = SwisTrackOptions {
        skip_bad_lines: true,
        ..Default::default()
    };
    let r = parse_swistrack(log.as_bytes(), Path::new("e.nmea"), &options).unwrap();
    assert_eq!(r.run.poses.len(), 2);
    assert_eq!(r.skipped_lines.len(), 1);
    assert_eq!(r.skipped_lines[0].1, 3);
}

#[test]
fn empty_input_is_an_error() {
    assert!(matches!(
        parse_swistrack(b"", Path::new("z"), &SwisTrackOptions::default()),
        Err(ImportError::NoParticles { .. })
    ));
    assert!(matches!(
        parse_swistrack(
            b"$FRAMENUMBER,1\n",
            Path::new("z"),
            &SwisTrackOptions::default()
        ),
        Err(ImportError::NoParticles { .. })
    ));
}

proptest! {
    #[test]
    fn arbitrary_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..400), skip in any::<bool>()) {
        let options = SwisTrackOptions { skip_bad_lines: skip, ..Default::default() };
        let _ = parse_swistrack(&bytes, Path::new("fuzz"), &options);
        let mut with_start = b"$FRAMENUMBER,1\n$PARTICLE,".to_vec();
        with_start.extend(&bytes);
        let _ = parse_swistrack(&with_start, Path::new("fuzz"), &options);
    }
}

/// A double as C++'s `std::ostream << double` writes it by default: six
/// significant digits, `%g` style (fixed, or scientific outside
/// 1e-5..1e6), trailing zeros dropped.
fn cpp(v: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    let exponent = v.abs().log10().floor() as i32;
    let trim = |s: String| {
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    };
    if !(-5..6).contains(&exponent) {
        let s = format!("{:.5e}", v);
        let (mantissa, e) = s.split_once('e').unwrap();
        let e: i32 = e.parse().unwrap();
        format!(
            "{}e{}{:02}",
            trim(mantissa.to_string()),
            if e < 0 { '-' } else { '+' },
            e.abs()
        )
    } else {
        trim(format!("{:.*}", (5 - exponent).max(0) as usize, v))
    }
}

#[test]
fn the_cpp_writer_of_these_tests_writes_as_cpp_does() {
    assert_eq!(cpp(512.5), "512.5");
    assert_eq!(cpp(13.987654321), "13.9877");
    assert_eq!(cpp(0.000123456789), "0.000123457");
    assert_eq!(cpp(1234567.0), "1.23457e+06");
    assert_eq!(cpp(2.0), "2");
    assert_eq!(cpp(-3.14159265), "-3.14159");
}

/// A robot's true track: frame, world x, y, image angle.
fn truth(robot: u32, frames: std::ops::Range<u64>) -> Vec<(u64, f64, f64, f64)> {
    frames
        .map(|f| {
            let s = f as f64 * 0.1;
            (
                f,
                14.0 - 0.15 * s + 0.001 * robot as f64,
                1.0 + 0.5 * robot as f64 + 0.2 * (0.3 * s).sin(),
                0.4 * robot as f64 + 0.01 * s,
            )
        })
        .collect()
}

/// A per-track file as SwisTrack 2009-2010 (ComponentOutputFile) writes
/// it: the header, then per frame `<<` of each value with a tab, the
/// timestamp in milliseconds since 1970 last (-1 when invalid).
fn write_track_2010(rows: &[(u64, f64, f64, f64)], timestamp: impl Fn(u64) -> i64) -> String {
    let mut out = String::from("%Frame Number\tx (image)\ty (image)\tx (world)\ty (world)\tArea\tOrientation\tCompactness\tTimeStamp (ms)\n");
    for &(frame, x, y, a) in rows {
        out += &format!(
            "{}\t{}\t{}\t{}\t{}\t{}\t{}\t{}\t{}\n",
            frame,
            cpp(512.0 + 100.0 * x),
            cpp(384.0 - 100.0 * y),
            cpp(x),
            cpp(y),
            cpp(42.0),
            cpp(a),
            cpp(0.8125),
            timestamp(frame)
        );
    }
    out
}

/// SwisTrack 2022's particles file (ComponentOutputParticlesToFile): the
/// header with its trailing tab, every value followed by a tab, ISO 8601
/// local time with milliseconds, no particle id.
fn write_particles_2022(frames: &[(u64, Vec<(f64, f64, f64)>)]) -> String {
    let mut out = String::from("% Frame number\tTime\tX (image)\tY (image)\tX (world)\tY (world)\tArea\tOrientation\tCompactness\t\n");
    for (frame, particles) in frames {
        let ms = 1_647_641_159_123i64 + 100 * *frame as i64;
        let time = chrono::DateTime::from_timestamp_millis(ms)
            .unwrap()
            .naive_utc()
            .format("%Y-%m-%dT%H:%M:%S%.3f");
        for &(x, y, a) in particles {
            out += &format!(
                "{frame}\t{time}\t{}\t{}\t{}\t{}\t{}\t{}\t{}\t\n",
                cpp(512.0 + 100.0 * x),
                cpp(384.0 - 100.0 * y),
                cpp(x),
                cpp(y),
                cpp(40.0),
                cpp(a),
                cpp(0.75)
            );
        }
    }
    out
}

#[test]
fn the_labs_per_track_files_of_one_recording_are_one_run_on_a_common_clock() {
    let dir = tempfile::tempdir().unwrap();
    // Robot 3 from frame 1000, robot 7 from frame 1020 (2 s later at
    // 10 Hz); robot 7's first five rows have no valid timestamp.
    let t0 = 1_263_562_512_345i64; // 2010-01-15, ms since 1970
    let stamp = |f: u64| t0 + 100 * (f as i64 - 1000);
    let (a, b) = (truth(3, 1000..1100), truth(7, 1020..1100));
    std::fs::write(
        dir.path().join("run12_00000003.txt"),
        write_track_2010(&a, stamp),
    )
    .unwrap();
    std::fs::write(
        dir.path().join("run12_00000007.txt"),
        write_track_2010(&b, |f| if f < 1025 { -1 } else { stamp(f) }),
    )
    .unwrap();
    let options = SwisTrackOptions {
        frame_rate_hz: 10.0,
        heading: HeadingSource::ImageAngle,
        ..Default::default()
    };
    let reports = import_swistrack_files(&[dir.path().to_path_buf()], &options).unwrap();
    assert_eq!(reports.len(), 1);
    let r = &reports[0];
    assert_eq!(r.format, "swistrack-tracks-2010");
    assert_eq!(r.run.metadata.run_id, "run12");
    assert_eq!(r.run.metadata.robots, vec![3, 7]);
    assert_eq!(r.run.metadata.start_time.timestamp_millis(), t0);
    assert_eq!(r.particles, 180);
    for (robot, rows) in [(3, &a), (7, &b)] {
        let poses: Vec<_> = r.run.poses.iter().filter(|p| p.robot == robot).collect();
        assert_eq!(poses.len(), rows.len());
        for (p, &(frame, x, y, angle)) in poses.iter().zip(rows.iter()) {
            assert!(
                (p.t - (frame - 1000) as f64 * 0.1).abs() < 1e-9,
                "robot {robot} frame {frame}: t {}",
                p.t
            );
            // Six significant digits: 1e-5 relative.
            assert!(
                (p.x - x).abs() <= 1e-5 * x.abs() && (p.y - y).abs() <= 1e-5 * y.abs().max(1.0)
            );
            assert!((p.heading - angle).abs() <= 1e-5 * angle.abs().max(1e-3));
        }
    }
    // --run-per-file keeps one run per file.
    let per_file = SwisTrackOptions {
        run_per_file: true,
        ..options.clone()
    };
    let reports = import_swistrack_files(&[dir.path().to_path_buf()], &per_file).unwrap();
    assert_eq!(reports.len(), 2);
    assert_eq!(reports[1].run.metadata.robots, vec![7]);
}

#[test]
fn the_2022_particles_file_gets_its_robots_by_assignment() {
    let dir = tempfile::tempdir().unwrap();
    // Two robots 0.5 m apart across the tunnel, listed in a shuffled order
    // in each frame; from frame 30 a third appears.
    let mut frames = Vec::new();
    for f in 0..60u64 {
        let s = f as f64 * 0.1;
        let mut p = vec![
            (14.0 - 0.15 * s, 1.5, 3.1),
            (13.0 - 0.1 * s, 2.0 + 0.05 * s, 3.0),
        ];
        if f % 3 == 1 {
            p.reverse();
        }
        if f >= 30 {
            p.push((5.0, 3.0, 0.0));
        }
        frames.push((f, p));
    }
    let file = dir.path().join("particles.csv");
    std::fs::write(&file, write_particles_2022(&frames)).unwrap();
    let options = SwisTrackOptions {
        frame_rate_hz: 10.0,
        ..Default::default()
    };
    let r = &import_swistrack_files(std::slice::from_ref(&file), &options).unwrap()[0];
    assert_eq!(r.format, "swistrack-particles-2022");
    assert_eq!(r.run.metadata.robots, vec![0, 1, 2]);
    // Each robot keeps its identity: robot 0 is the one at y = 1.5.
    for p in &r.run.poses {
        let expected = if (p.y - 1.5).abs() < 1e-6 {
            0
        } else if p.x == 5.0 {
            2
        } else {
            1
        };
        assert_eq!(p.robot, expected, "{p:?}");
    }
    let first = r
        .run
        .poses
        .iter()
        .find(|p| p.robot == 1 && p.t > 0.95)
        .unwrap();
    assert!((first.t - 1.0).abs() < 1e-9 && (first.x - 12.9).abs() < 1e-5);
    // Headings from the world track: robot 0 drives towards -x.
    let h = r.run.poses.iter().find(|p| p.robot == 0).unwrap().heading;
    assert!((h.abs() - std::f64::consts::PI).abs() < 1e-6, "{h}");
    assert!(r.run.metadata.notes.contains("local time"));
    // One particle per frame: one robot, whatever the distances.
    let single: Vec<(u64, Vec<(f64, f64, f64)>)> = (0..20)
        .map(|f| (f, vec![(10.0 + if f == 10 { 2.0 } else { 0.0 }, 2.0, 0.0)]))
        .collect();
    std::fs::write(&file, write_particles_2022(&single)).unwrap();
    let r = &import_swistrack_files(std::slice::from_ref(&file), &options).unwrap()[0];
    assert_eq!(r.run.metadata.robots, vec![0]);
}

#[test]
fn a_file_of_no_layout_names_the_line_and_what_was_expected() {
    let options = SwisTrackOptions::default();
    let err =
        parse_swistrack(b"frame\ttime\tx\n1\t2\t3\n", Path::new("odd.txt"), &options).unwrap_err();
    let text = err.to_string();
    assert!(
        text.starts_with("odd.txt:1: 'frame\ttime\tx' matches no SwisTrack layout"),
        "{text}"
    );
    assert!(
        text.contains("TimeStamp (ms)")
            && text.contains("% Frame number")
            && text.contains("--layout")
    );
    // Forced, a header-less file is read as that layout, line by line.
    let forced = SwisTrackOptions {
        file_layout: FileLayout::Tracks2010,
        ..Default::default()
    };
    let r = parse_swistrack(
        b"5\t1\t2\t3.5\t2\t40\t0.1\t0.9\t-1\n6\t1\t2\t3.4\t2\t40\t0.1\t0.9\t-1\n",
        Path::new("x_00000002.txt"),
        &forced,
    )
    .unwrap();
    assert_eq!(r.run.metadata.robots, vec![2]);
    assert!((r.run.poses[1].t - 1.0 / 15.0).abs() < 1e-12);
    let err = parse_swistrack(b"5\t1\t2\t3.5\n", Path::new("x.txt"), &forced).unwrap_err();
    assert!(
        err.to_string()
            .contains("x.txt:1: expected 9 tab-separated columns"),
        "{err}"
    );
}

/// A log as SwisTrack's core and its output component send it
/// (`tracker/PROTOCOL.md`): the run started, one step per frame (frame 102
/// without particles), a last step without an input frame (as at the end
/// of a video: no FRAMENUMBER), the run stopped.
fn framed_log() -> String {
    let mut log = nmea("START", &["Thu Dec 17 14:26:18 2026"]) + &nmea("TRIGGER_START", &[]);
    for frame in 100..105u32 {
        log += &nmea("STEP_START", &[]);
        log += &nmea("FRAMENUMBER", &[&frame.to_string()]);
        if frame != 102 {
            let x = format!("{}", 1.0 + 0.5 * (frame - 100) as f64);
            log += &nmea("PARTICLE", &["4", "10", "20", &x, "2", "40", "0", "0.8"]);
        }
        log += &nmea("STEP_STOP", &[]);
    }
    log + &nmea("STEP_START", &[])
        + &nmea("TRIGGER_STOP", &[])
        + &nmea("STEP_STOP", &[])
        + &nmea("STOP", &["Thu Dec 17 14:26:19 2026"])
}

/// `$PARTICLE` of robot 1 at (x, 2) in the current layout, no checksum.
fn particle(x: f64) -> String {
    format!("$PARTICLE,1,10,20,{x},2,40,0,0.8\n")
}

#[test]
fn a_framed_log_is_read_step_by_step() {
    let options = SwisTrackOptions {
        frame_rate_hz: 10.0,
        heading: HeadingSource::ImageAngle,
        ..Default::default()
    };
    let r = parse_swistrack(framed_log().as_bytes(), Path::new("framed.nmea"), &options).unwrap();
    assert_eq!((r.frames, r.particles), (5, 4));
    let poses: Vec<(f64, f64)> = r.run.poses.iter().map(|p| (p.t, p.x)).collect();
    assert_eq!(poses, [(0.0, 1.0), (0.1, 1.5), (0.3, 2.5), (0.4, 3.0)]);
    // The steps frame the particles; the run's own sentences are ignored.
    let ignored: Vec<(&str, usize)> = r
        .ignored_sentences
        .iter()
        .map(|(name, n)| (name.as_str(), *n))
        .collect();
    assert_eq!(
        ignored,
        [
            ("START", 1),
            ("STOP", 1),
            ("TRIGGER_START", 1),
            ("TRIGGER_STOP", 1)
        ]
    );
}

#[test]
fn a_step_that_never_stops_is_a_bad_line_and_its_particles_are_dropped() {
    let strict = SwisTrackOptions::default();
    let skip = SwisTrackOptions {
        skip_bad_lines: true,
        ..Default::default()
    };
    // Cut off inside frame 2's step (line 5).
    let log = "$STEP_START\n$FRAMENUMBER,1\n".to_string()
        + &particle(1.0)
        + "$STEP_STOP\n$STEP_START\n$FRAMENUMBER,2\n"
        + &particle(1.1);
    let err = parse_swistrack(log.as_bytes(), Path::new("cut.nmea"), &strict).unwrap_err();
    assert!(matches!(err, ImportError::Line { line: 5, .. }), "{err}");
    assert!(
        err.to_string().contains("frame 2") && err.to_string().contains("end of the log"),
        "{err}"
    );
    let r = parse_swistrack(log.as_bytes(), Path::new("cut.nmea"), &skip).unwrap();
    assert_eq!((r.frames, r.particles), (1, 1));
    assert_eq!(r.run.poses[0].x, 1.0);
    assert_eq!(r.skipped_lines.len(), 1);
    assert_eq!(r.skipped_lines[0].1, 5);

    // A step cut off by the next one (line 1).
    let log = "$STEP_START\n$FRAMENUMBER,1\n".to_string()
        + &particle(1.0)
        + "$STEP_START\n$FRAMENUMBER,2\n"
        + &particle(1.1)
        + "$STEP_STOP\n";
    let err = parse_swistrack(log.as_bytes(), Path::new("cut.nmea"), &strict).unwrap_err();
    assert!(matches!(err, ImportError::Line { line: 1, .. }), "{err}");
    let r = parse_swistrack(log.as_bytes(), Path::new("cut.nmea"), &skip).unwrap();
    assert_eq!(r.run.poses.len(), 1);
    assert_eq!(r.run.poses[0].x, 1.1);
}

#[test]
fn once_framed_a_particle_or_frame_outside_a_step_is_a_bad_line() {
    let framed = "$STEP_START\n$FRAMENUMBER,1\n".to_string() + &particle(1.0) + "$STEP_STOP\n";
    for (extra, line, what) in [
        (particle(1.1), 5, "PARTICLE outside a step"),
        (
            "$FRAMENUMBER,2\n".to_string(),
            5,
            "FRAMENUMBER outside a step",
        ),
        ("$STEP_STOP\n".to_string(), 5, "without a $STEP_START"),
        (
            "$STEP_START\n".to_string() + &particle(1.1) + "$STEP_STOP\n",
            6,
            "without a valid FRAMENUMBER",
        ),
    ] {
        let log = framed.clone() + &extra;
        let err = parse_swistrack(
            log.as_bytes(),
            Path::new("f.nmea"),
            &SwisTrackOptions::default(),
        )
        .unwrap_err();
        assert!(
            matches!(err, ImportError::Line { line: l, .. } if l == line),
            "{err}"
        );
        assert!(err.to_string().contains(what), "{err}");
    }
}

/// A simulation particle file as SwisTrack's NMEA writer prints one
/// (`%f` numbers, ", " between fields, like its shipped example): per frame
/// its number and `(id, x_image, y_image, orientation, x_world, y_world)`.
fn write_simulation(frames: &[(u64, Vec<(u32, f64, f64, f64, f64, f64)>)]) -> String {
    let mut text = String::new();
    for (number, particles) in frames {
        text += &format!("$STEP_START\n$FRAMENUMBER, {number}\n");
        for (id, u, v, a, x, y) in particles {
            text += &format!("$PARTICLE, {id}, {u:.6}, {v:.6}, {a:.6}, {x:.6}, {y:.6}\n");
        }
        text += "$STEP_STOP\n";
    }
    text
}

#[test]
fn a_simulation_particle_file_is_read_with_its_world_positions_and_the_frame_it_assumes() {
    let frames: Vec<_> = (1..=20u64)
        .map(|f| {
            let x = 14_500.0 - 10.6 * f as f64;
            (
                f,
                vec![
                    (4, 320.0, 240.5, 3.1, x, 2_000.0),
                    (9, 10.0, 20.0, -1.5, 3_000.0, 1_000.0 + f as f64),
                ],
            )
        })
        .collect();
    let options = SwisTrackOptions {
        frame_rate_hz: 10.0,
        world_unit_m: 0.001,
        heading: HeadingSource::ImageAngle,
        ..Default::default()
    };
    let r = parse_swistrack(
        write_simulation(&frames).as_bytes(),
        Path::new("sim/Particles.txt"),
        &options,
    )
    .unwrap();
    assert_eq!(r.format, "swistrack-simulation-particles");
    assert_eq!((r.frames, r.particles), (20, 40));
    assert_eq!(r.run.metadata.robots, vec![4, 9]);
    let p = r.run.poses[0];
    assert_eq!((p.robot, p.t, p.heading), (4, 0.0, 3.1));
    assert!(
        (p.x - 14.4894).abs() < 1e-12 && (p.y - 2.0).abs() < 1e-12,
        "{p:?}"
    );
    let last = r.run.poses.last().unwrap();
    assert_eq!((last.robot, last.t), (9, 1.9));
    assert!((last.y - 1.02).abs() < 1e-12);
    // The frame the coordinates are taken in, in the run's own notes.
    let notes = &r.run.metadata.notes;
    assert!(
        notes.contains("Arena frame assumed") && notes.contains("towards +x"),
        "{notes}"
    );
    assert_eq!(r.run.metadata.wind.direction_rad, 0.0);
}

#[test]
fn swistracks_shipped_example_layout_four_fields_and_endframe_is_read() {
    // The shape of Examples/ParticleSimulation/Particles.txt.
    let mut text = String::new();
    for f in 1..=5u64 {
        text += &format!("$STEP_START\n$FRAMENUMBER, {f}\n");
        text += &format!(
            "$PARTICLE, 0, {:.6}, 4521.748170, 0.031240\n",
            189.941449 + 60.0 * f as f64
        );
        text += "$PARTICLE, 7, 9595.000000, 195.177516, 1.570796\n$ENDFRAME\n";
    }
    let options = SwisTrackOptions {
        world_unit_m: 0.001,
        frame_rate_hz: 10.0,
        heading: HeadingSource::ImageAngle,
        ..Default::default()
    };
    let r = parse_swistrack(text.as_bytes(), Path::new("Particles.txt"), &options).unwrap();
    assert_eq!(r.format, "swistrack-simulation-particles");
    assert_eq!((r.frames, r.particles), (5, 10));
    assert_eq!(r.run.metadata.robots, vec![0, 7]);
    let p = r.run.poses[1];
    assert_eq!(p.robot, 7);
    assert!((p.x - 9.595).abs() < 1e-12 && (p.y - 0.195177516).abs() < 1e-12);
}

#[test]
fn bad_simulation_particle_lines_name_the_file_and_line() {
    let good = "$STEP_START\n$FRAMENUMBER, 1\n$PARTICLE, 1, 1.0, 2.0, 0.5, 3.0, 4.0\n$STEP_STOP\n";
    let cases = [
        // A particle with five fields after six-field ones.
        (format!("{good}$STEP_START\n$FRAMENUMBER, 2\n$PARTICLE, 1, 1.0, 2.0, 0.5, 3.0\n$STEP_STOP\n"), 7, "has 5 fields"),
        // Not a number.
        (format!("{good}$STEP_START\n$FRAMENUMBER, 2\n$PARTICLE, 1, 1.0, 2.0, 0.5, x, 4.0\n$STEP_STOP\n"), 7, "x_world"),
        // A particle outside a frame.
        (format!("{good}$PARTICLE, 1, 1.0, 2.0, 0.5, 3.0, 4.0\n"), 5, "outside a frame"),
        // A frame that never ends.
        (format!("{good}$STEP_START\n$FRAMENUMBER, 2\n$PARTICLE, 1, 1.0, 2.0, 0.5, 3.0, 4.0\n"), 5, "no $STEP_STOP"),
        // An end without a start.
        (format!("{good}$STEP_STOP\n"), 5, "without a $STEP_START"),
    ];
    for (text, line, what) in cases {
        let options = SwisTrackOptions::default();
        let err =
            parse_swistrack(text.as_bytes(), Path::new("runs/sim.txt"), &options).unwrap_err();
        match &err {
            ImportError::Line {
                path,
                line: l,
                reason,
            } => {
                assert_eq!(
                    (path.as_path(), *l),
                    (Path::new("runs/sim.txt"), line),
                    "{err}"
                );
                assert!(reason.contains(what), "{err}");
            }
            other => panic!("{other}"),
        }
        assert!(
            err.to_string()
                .starts_with(&format!("runs/sim.txt:{line}: ")),
            "{err}"
        );
        // Skipping bad lines keeps the good frame.
        let skip = SwisTrackOptions {
            skip_bad_lines: true,
            ..Default::default()
        };
        let r = parse_swistrack(text.as_bytes(), Path::new("runs/sim.txt"), &skip).unwrap();
        assert_eq!((r.particles, r.skipped_lines.len()), (1, 1), "{what}");
    }
    // Forced, a file of another layout is refused naming its line.
    let forced = SwisTrackOptions {
        file_layout: FileLayout::SimulationParticles,
        ..Default::default()
    };
    let err = parse_swistrack(b"$FRAMENUMBER,1\n", Path::new("log.nmea"), &forced).unwrap_err();
    assert!(
        err.to_string()
            .starts_with("log.nmea:1: FRAMENUMBER outside a frame"),
        "{err}"
    );
}

proptest! {
    /// Written as SwisTrack writes it and read back: the same robots, frames
    /// and world positions (to the six decimals `%f` keeps).
    #[test]
    fn simulation_particle_files_round_trip(
        frames in proptest::collection::vec(
            proptest::collection::btree_map(0u32..50, (-1e4f64..1e4, -1e4f64..1e4, -3.2f64..3.2), 1..5),
            1..15,
        ),
        first in 0u64..1000,
    ) {
        let frames: Vec<(u64, Vec<_>)> = frames
            .iter()
            .enumerate()
            .map(|(k, particles)| {
                let particles = particles
                    .iter()
                    .map(|(&id, &(x, y, a))| (id, 512.0, 384.0, a, x, y))
                    .collect();
                (first + k as u64, particles)
            })
            .collect();
        let options = SwisTrackOptions {
            frame_rate_hz: 4.0,
            heading: HeadingSource::ImageAngle,
            ..Default::default()
        };
        let r = parse_swistrack(write_simulation(&frames).as_bytes(), Path::new("p.txt"), &options).unwrap();
        let mut expected: Vec<(u32, f64, f64, f64, f64)> = frames
            .iter()
            .flat_map(|(n, ps)| {
                let t = (n - first) as f64 / 4.0;
                ps.iter().map(move |&(id, _, _, a, x, y)| {
                    let six = |v: f64| format!("{v:.6}").parse::<f64>().unwrap();
                    (id, t, six(x), six(y), six(a))
                })
            })
            .collect();
        expected.sort_by(|a, b| a.1.total_cmp(&b.1).then(a.0.cmp(&b.0)));
        let got: Vec<_> = r.run.poses.iter().map(|p| (p.robot, p.t, p.x, p.y, p.heading)).collect();
        prop_assert_eq!(got, expected);
        prop_assert_eq!(r.frames, frames.len());
    }
}
