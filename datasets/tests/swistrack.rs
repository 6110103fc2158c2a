//! SwisTrack import: both NMEA layouts and the particles file, and the errors.

use std::path::Path;

use datasets::import::{parse_swistrack, ImportError, NmeaLayout, SwisTrackOptions};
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
    assert_eq!(r.skipped_lines[0].0, 3);
}

#[test]
fn particles_file() {
    let text = "% SwisTrack particles\nframe\ttime\tx_img\ty_img\tx_world\ty_world\tarea\torientation\tcompactness\n\
                10\t1000.5\t1\t2\t14.0\t2.0\t30\t3.1\t0.9\n11\t1000.6\t1\t2\t13.99\t2.0\t30\t3.1\t0.9\n";
    let r = parse_swistrack(
        text.as_bytes(),
        Path::new("track_0004.txt"),
        &SwisTrackOptions::default(),
    )
    .unwrap();
    assert_eq!(r.format, "swistrack-particles");
    assert_eq!(r.run.metadata.robots, vec![4]);
    assert_eq!(r.run.poses.len(), 2);
    assert!((r.run.poses[1].t - 0.1).abs() < 1e-9);
    let bad = "10\t1000.5\t1\t2\t14.0\t2.0\t30\t3.1\n";
    let err = parse_swistrack(
        bad.as_bytes(),
        Path::new("p.txt"),
        &SwisTrackOptions::default(),
    )
    .unwrap_err();
    assert!(
        err.to_string()
            .contains("p.txt:1: expected 9 tab-separated columns"),
        "{err}"
    );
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
