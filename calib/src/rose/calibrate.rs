//! Every camera's Tsai fit from the reconstructed pattern.

use std::path::{Path, PathBuf};

use super::error::RoseError;
use super::files::{write_text, RoseRecording};
use super::reconstruct::Reconstruction;
use crate::points::{write_points, PointPair};
use crate::tsai::SensorConstants;
use crate::tsai::{fit_tsai, Distortion, FitOptions, Height, TsaiFit};
use crate::tsai::{to_swistrack_xml, CalibrationFile};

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

/// The fit options of camera `index` of the rose recording, from its manifest entry.
pub fn camera_fit_options(
    session: &RoseRecording,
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
    session: &RoseRecording,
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

/// Writes one camera's calibration from the pattern into `dir`:
/// `CAMERA.points` (its point pairs), `CAMERA.toml` (`plumelab.tsai/1`) and
/// `CAMERA.xml` (SwisTrack), the last not for a two-term lens, which
/// SwisTrack cannot read: then why, as the second value.
pub fn write_camera_calibration(
    dir: &Path,
    cal: &CameraCalibration,
    marker_height_m: f64,
    seed: u64,
    created_by: &str,
) -> Result<(Vec<PathBuf>, Option<String>), RoseError> {
    let points = dir.join(format!("{}.points", cal.name));
    write_points(
        &points,
        "rose-pattern reconstruction (plumelab calib rose)",
        &cal.points,
    )?;
    let toml = dir.join(format!("{}.toml", cal.name));
    CalibrationFile::of_fit(&cal.fit, marker_height_m, seed, created_by).write(&toml)?;
    let xml = dir.join(format!("{}.xml", cal.name));
    match to_swistrack_xml(&cal.fit.camera) {
        Ok(text) => {
            write_text(&xml, text)?;
            Ok((vec![points, toml, xml], None))
        }
        Err(e) => Ok((
            vec![points, toml],
            Some(format!("{} not written: {e}", xml.display())),
        )),
    }
}
