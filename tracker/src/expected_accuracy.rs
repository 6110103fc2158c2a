//! How well a marker's position is known where a camera saw it: the
//! particles' sd (`world.rs`) and the pairing's spacing tolerance
//! (`pair.rs`) both read it.

use calib::tsai::TsaiCamera;

/// Expected accuracy at the image centre and the image corner, metres (the
/// thesis: 2 cm to 8 cm); between them it grows with the square of the
/// distance from the centre, as the lens distortion does.
pub const CENTRE_SD_M: f64 = 0.02;
/// See [`CENTRE_SD_M`].
pub const CORNER_SD_M: f64 = 0.08;

/// The position accuracy expected of a marker seen at image point (u, v)
/// of `camera`, metres: [`CENTRE_SD_M`] at the image centre growing with
/// the squared radius to [`CORNER_SD_M`] at the corner.
pub fn expected_sd_m(camera: &TsaiCamera, (u, v): (f64, f64)) -> f64 {
    let (w, h) = (
        camera.sensor.width_px as f64,
        camera.sensor.height_px as f64,
    );
    let corner2 = (w / 2.0).powi(2) + (h / 2.0).powi(2);
    let r2 = ((u - w / 2.0).powi(2) + (v - h / 2.0).powi(2)) / corner2;
    CENTRE_SD_M + (CORNER_SD_M - CENTRE_SD_M) * r2.min(1.0)
}
