//! Any bytes as a points file (text and point-list XML), a SwisTrack
//! calibration XML and a calibration TOML; what parses is used.
#![no_main]

use std::path::Path;

use calib::points::{parse_point_list_xml, parse_points_text};
use calib::tsai::{from_swistrack_xml, CalibrationFile};
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let path = Path::new("fuzz");
    let _ = parse_points_text(text, path);
    let _ = parse_point_list_xml(text, path);
    if let Ok(camera) = from_swistrack_xml(text, path, 1024, 768) {
        let _ = camera.image_to_world(512.0, 384.0, 0.0);
        let _ = camera.world_to_image(0.5, 0.5, 0.0);
    }
    if let Ok(file) = CalibrationFile::parse(text, path) {
        let camera = file.camera();
        if let Some((x, y)) = camera.image_to_world(10.0, 10.0, file.marker_height_m) {
            let _ = camera.world_to_image(x, y, file.marker_height_m);
        }
    }
});
