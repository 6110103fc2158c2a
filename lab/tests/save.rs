//! Saving a capture manifest: written back in the format it is read in,
//! every field kept, the old file kept as a backup that is never
//! overwritten.

use lab::CaptureManifest;

/// A manifest with every field, as a lab writes one by hand (comments,
/// its own order and spacing).
const HANDWRITTEN: &str = r#"# the lab's two downwind cameras
format = "plumelab.session/1"
frame_rate_hz = 15
marker_height_m = 0.1
led_spacing_m = 0.05

[[camera]]
name = "cam5"
calibration = "calibrations/cam5.toml"
input = "cam5.mkv"
threshold = 45.0
min_area_px = 6
max_area_px = 900
min_compactness = 0.5
roi = [10, 20, 1000, 700]   # off the wall
mask = "cam5.mask.png"

[[camera]]
name = "cam6"
calibration = "cam6.xml"
input = "v4l2:/dev/video2"
"#;

#[test]
fn a_saved_manifest_reads_back_equal_and_the_old_file_is_kept_byte_for_byte() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("session.toml");
    std::fs::write(&path, HANDWRITTEN).unwrap();
    let read = CaptureManifest::read(&path).unwrap();
    // What was read, by field, against the text above.
    assert_eq!(read.frame_rate_hz, 15.0);
    let cam5 = &read.camera[0];
    assert_eq!(
        (
            cam5.threshold,
            cam5.min_area_px,
            cam5.max_area_px,
            cam5.min_compactness,
            cam5.roi
        ),
        (
            Some(45.0),
            Some(6),
            Some(900),
            Some(0.5),
            Some([10, 20, 1000, 700])
        )
    );
    assert_eq!(read.camera[1].min_area_px, None);

    let mut changed = read.clone();
    changed.camera[0].threshold = Some(70.0);
    changed.camera[1].max_area_px = Some(400);
    let backup = changed.save(&path).unwrap().expect("a backup");
    assert_eq!(backup, dir.path().join("session.toml.bak"));
    assert_eq!(std::fs::read_to_string(&backup).unwrap(), HANDWRITTEN);
    let saved = CaptureManifest::read(&path).unwrap();
    assert_eq!(saved, changed);
    // The same format: the saved text parses as the hand-written one did
    // and says the new values in TOML's own words.
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(
        text.contains("threshold = 70.0") && text.contains("max_area_px = 400"),
        "{text}"
    );
    assert!(!text.contains('#'), "comments are not kept: {text}");

    // A second save keeps the first backup and adds another.
    read.save(&path).unwrap();
    assert_eq!(std::fs::read_to_string(&backup).unwrap(), HANDWRITTEN);
    let second = dir.path().join("session.toml.1.bak");
    assert_eq!(CaptureManifest::read(&second).unwrap(), changed);
    assert_eq!(CaptureManifest::read(&path).unwrap(), read);
}

#[test]
fn a_manifest_that_would_not_read_back_is_not_saved() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("session.toml");
    std::fs::write(&path, HANDWRITTEN).unwrap();
    let mut bad = CaptureManifest::read(&path).unwrap();
    bad.camera[0].min_area_px = Some(1000); // above max_area_px = 900
    let error = bad.save(&path).unwrap_err().to_string();
    assert!(
        error.contains("cam5") && error.contains("min_area_px"),
        "{error}"
    );
    assert_eq!(std::fs::read_to_string(&path).unwrap(), HANDWRITTEN);
    assert!(!dir.path().join("session.toml.bak").exists());
}

#[test]
fn saving_where_no_manifest_was_makes_no_backup() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("session.toml");
    std::fs::write(dir.path().join("x.toml"), HANDWRITTEN).unwrap();
    let m = CaptureManifest::read(&dir.path().join("x.toml")).unwrap();
    assert_eq!(m.save(&path).unwrap(), None);
    assert_eq!(CaptureManifest::read(&path).unwrap(), m);
}
