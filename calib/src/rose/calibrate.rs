//! Every camera's Tsai fit from the reconstructed pattern.

use super::error::RoseError;
use super::files::RoseSession;
use super::reconstruct::Reconstruction;
use crate::points::PointPair;
use crate::tsai::fit::{fit_tsai, Distortion, FitOptions, Height, TsaiFit};
use crate::tsai::SensorConstants;

/// One camera calibrated from the pattern.
#[derive(Debug, Clone)]
pub struct CameraCalibration {
    /// The camera's name.
    pub name: String,
    /// Its image/world pairs (every sample inside a circle).
    pub points: Vec<PointPair>,
    /// The fit.
    pub fit: TsaiFit,
}

/// The fit options of camera `index` of the session, from its manifest entry.
pub fn camera_fit_options(
    session: &RoseSession,
    index: usize,
    distortion: Distortion,
    seed: u64,
) -> FitOptions {
    let cam = &session.cameras[index].camera;
    let mut options = FitOptions::new(SensorConstants::square(
        cam.pixel_size_mm,
        cam.image_size[0],
        cam.image_size[1],
    ));
    options.plane_z_m = session.manifest.marker_height_m;
    options.focal_mm = cam.focal_mm;
    options.height = match (cam.camera_height_m, cam.camera_height_range_m) {
        (Some(h), _) => Height::Fixed(h),
        (None, Some([lo, hi])) => Height::Range(lo, hi),
        (None, None) => Height::Unknown,
    };
    options.distortion = distortion;
    options.seed = seed;
    options
}

/// Fits each camera to its points, in parallel (`fit_tsai`: a stated
/// camera height is the height above the floor wherever the camera hangs).
pub fn calibrate_cameras(
    session: &RoseSession,
    reconstruction: &Reconstruction,
    distortion: Distortion,
    seed: u64,
) -> Result<Vec<CameraCalibration>, RoseError> {
    let results: Vec<Result<CameraCalibration, RoseError>> = std::thread::scope(|scope| {
        let handles: Vec<_> = (0..session.cameras.len())
            .map(|i| {
                scope.spawn(move || {
                    let name = session.cameras[i].camera.name.clone();
                    let points = reconstruction.point_pairs(i);
                    let options = camera_fit_options(session, i, distortion, seed);
                    let fit = fit_tsai(&points, &options).map_err(|source| RoseError::Fit {
                        camera: name.clone(),
                        source,
                    })?;
                    Ok(CameraCalibration { name, points, fit })
                })
            })
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().expect("a camera fit does not panic"))
            .collect()
    });
    results.into_iter().collect()
}
