//! Any bytes as the rose pattern's files (manifest, odometry, camera track,
//! references) and a capture manifest; small odometry that parses
//! is reconstructed with the same text as its camera track.
#![no_main]

use std::path::{Path, PathBuf};

use calib::rose::{
    circles_of, parse_manifest, parse_odometry, parse_references, parse_track, reconstruct,
    CameraInput, OdometryFactors, Reference, RoseCamera, RoseManifest, RoseOptions, RoseRecording,
};
use lab::CaptureManifest;
use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else { return };
    let path = Path::new("fuzz");
    let _ = parse_manifest(text, path);
    let _ = parse_references(text, path);
    let _ = CaptureManifest::parse(text, path);
    let camera = RoseCamera {
        name: "cam".into(),
        track: "cam.csv".into(),
        image_size: [1024, 768],
        pixel_size_mm: 0.0046,
        focal_mm: Some(1.8),
        camera_height_m: Some(1.6),
        camera_height_range_m: None,
        particle: None,
    };
    let track = parse_track(text, path, &camera);
    let Ok(odometry) = parse_odometry(text, path) else { return };
    if odometry.len() > 2_000 {
        return;
    }
    for c in circles_of(&odometry) {
        let _ = c.integrate(OdometryFactors { scale: 1.01, imbalance: 1e-3 }, 0.0884);
    }
    let Ok(samples) = track else { return };
    let first = odometry.iter().find(|s| s.circle >= 0).map_or(0, |s| s.circle);
    let references = (0..3)
        .map(|k| Reference { circle: first, x: k as f64, y: (k * k) as f64, t: None })
        .collect();
    let session = RoseRecording {
        manifest_path: PathBuf::from("rose.toml"),
        manifest: RoseManifest {
            format: calib::rose::ROSE_FORMAT.into(),
            odometry: "fuzz".into(),
            references: "fuzz".into(),
            marker_height_m: 0.1,
            wheel_base_m: None,
            camera: vec![camera.clone()],
        },
        odometry_path: path.into(),
        odometry,
        references_path: path.into(),
        references,
        cameras: vec![CameraInput { camera, path: path.into(), samples }],
    };
    let _ = reconstruct(&session, &RoseOptions::new(session.wheel_base_m()));
});
