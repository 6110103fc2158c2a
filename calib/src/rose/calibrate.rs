//! Every camera's Tsai fit from the reconstructed pattern.

use super::error::RoseError;
use super::files::RoseSession;
use super::reconstruct::Reconstruction;
use crate::points::PointPair;
use crate::tsai::fit::{fit_tsai, FitOptions, Height, TsaiFit};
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
pub fn camera_fit_options(session: &RoseSession, index: usize, seed: u64) -> FitOptions {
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
    options.seed = seed;
    options
}

/// Fits each camera to its points, in parallel. The fit runs in a frame
/// whose origin lies under the camera's points and is then moved back:
/// there Tz is the camera's height for a camera looking nearly straight
/// down, as the stated height means, while in the pattern's frame a tilt of
/// a degree moves Tz of a camera 16 m from the origin by 28 cm.
pub fn calibrate_cameras(
    session: &RoseSession,
    reconstruction: &Reconstruction,
    seed: u64,
) -> Result<Vec<CameraCalibration>, RoseError> {
    let results: Vec<Result<CameraCalibration, RoseError>> = std::thread::scope(|scope| {
        let handles: Vec<_> = (0..session.cameras.len())
            .map(|i| {
                scope.spawn(move || {
                    let name = session.cameras[i].camera.name.clone();
                    let points = reconstruction.point_pairs(i);
                    let options = camera_fit_options(session, i, seed);
                    let fit =
                        fit_in_local_frame(&points, &options).map_err(|source| RoseError::Fit {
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

/// `fit_tsai` with the world origin moved under the points' centroid for
/// the fit (see [`calibrate_cameras`]); the camera and the reported
/// translation are given back in the points' own frame (the standard
/// deviations of tx, ty, tz stay those of the centred frame).
pub fn fit_in_local_frame(
    points: &[PointPair],
    options: &FitOptions,
) -> Result<TsaiFit, crate::tsai::fit::FitError> {
    let n = points.len().max(1) as f64;
    let origin = points.iter().fold((0.0, 0.0), |(a, b), p| {
        (a + p.world.0 / n, b + p.world.1 / n)
    });
    let local: Vec<PointPair> = points
        .iter()
        .map(|p| PointPair {
            image: p.image,
            world: (p.world.0 - origin.0, p.world.1 - origin.1),
        })
        .collect();
    let mut fit = fit_tsai(&local, options)?;
    fit.camera = fit.camera.with_world_origin_at(-origin.0, -origin.1);
    for (name, value) in [
        ("tx", fit.camera.params.tx),
        ("ty", fit.camera.params.ty),
        ("tz", fit.camera.params.tz),
    ] {
        if let Some(p) = fit.report.parameters.get_mut(name) {
            p.value = value;
        }
    }
    Ok(fit)
}
