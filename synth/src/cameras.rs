//! The lab's six overhead cameras (thesis 2.1.8, [`lab::LAB_CAMERAS`]) as
//! true Tsai models, and their calibrations with the capture manifest that
//! names them written and read.
//!
//! The layout is the lab's; what makes the models true to a real lab here
//! is that each camera is mounted by hand: a few tenths of a degree of
//! tilt, its own lens (focal length, distortion, principal point) within
//! the spread of one production batch, its own height within 1.5 cm.

use std::path::{Path, PathBuf};

use calib::tsai::{CalibrationFile, CALIBRATION_FORMAT as TSAI_FORMAT};
use calib::tsai::{SensorConstants, TsaiCamera, TsaiParameters};
use lab::{CaptureCamera, CaptureManifest, CAPTURE_MANIFEST_FORMAT, LAB_CAMERAS};

use crate::error::SynthError;

/// A named camera with its true model.
#[derive(Debug, Clone, PartialEq)]
pub struct NamedCamera {
    /// `cam1` ... `cam6` for the lab layout.
    pub name: String,
    /// The true calibration.
    pub camera: TsaiCamera,
}

/// A camera looking down from world position `centre` (metres) with its
/// image's u axis along world heading `yaw` (radians), tilted by
/// `tilt_x`, `tilt_y` (radians) from straight down.
pub fn camera_above(
    centre: (f64, f64, f64),
    yaw: f64,
    tilt_x: f64,
    tilt_y: f64,
    lens: TsaiParameters,
    sensor: SensorConstants,
) -> TsaiCamera {
    let mut params = TsaiParameters {
        rx: std::f64::consts::PI + tilt_x,
        ry: tilt_y,
        rz: yaw,
        tx: 0.0,
        ty: 0.0,
        tz: 0.0,
        ..lens
    };
    let r = params.rotation();
    // p_c = R p_w + T vanishes at the camera centre.
    let t = |i: usize| -(r[(i, 0)] * centre.0 + r[(i, 1)] * centre.1 + r[(i, 2)] * centre.2);
    (params.tx, params.ty, params.tz) = (t(0), t(1), t(2));
    TsaiCamera { sensor, params }
}

/// The second radial term (1/mm^4) of a lab lens whose first is `kappa1`
/// (1/mm^2).
///
/// Why kappa1 squared: Tsai's model expands the undistorted radius in
/// powers of the distorted one, ru = rd (1 + kappa1 rd^2 + kappa2 rd^4 +
/// ...). For the wide-angle projections a 1.8 mm lens on a 1/3" sensor
/// follows, that series is known in closed form: stereographic, rd = 2 f
/// tan(theta / 2), gives ru = f tan(theta) = rd / (1 - rd^2 / (4 f^2)), so
/// kappa2 = kappa1^2 exactly; equidistant, rd = f theta, gives ru = f
/// tan(rd / f), so kappa1 = 1 / (3 f^2), kappa2 = 2 / (15 f^4) = 1.2
/// kappa1^2. The lab lenses' kappa1 (about 0.03 /mm^2) is milder than
/// either; keeping the stereographic ratio gives kappa2 about 9e-4 /mm^4:
/// at the corners of the 4.7 x 3.5 mm sensor (rd = 2.94 mm) the second
/// term adds 0.07 to the first's 0.26, and a one-term fit is left with
/// centimetres of error at the image border, as the real lab camera was
/// (2.22 cm mean error with one term, 1.11 cm with two).
pub fn lens_kappa2(kappa1: f64) -> f64 {
    kappa1 * kappa1
}

/// The lab cameras' sensor ([`lab::LAB_CAMERAS`]).
fn lab_sensor() -> SensorConstants {
    let (width, height) = LAB_CAMERAS.image_size_px;
    SensorConstants::square(LAB_CAMERAS.pixel_size_mm, width, height)
}

/// One camera of the lab's make ([`lab::LAB_CAMERAS`]: its sensor, lens and
/// height; its lens's second radial term, [`lens_kappa2`]) hung with a few
/// degrees of tilt ([`calib::synthetic::tilted_camera`]), off the layout:
/// the single camera of the point-pair tests and of `plumelab calib
/// synthetic-points`.
pub fn tilted_lab_camera() -> TsaiCamera {
    let mut camera =
        calib::synthetic::tilted_camera(lab_sensor(), LAB_CAMERAS.focal_mm, LAB_CAMERAS.height_m);
    camera.params.kappa2 = lens_kappa2(camera.params.kappa1);
    camera
}

/// The lab's six cameras ([`lab::LAB_CAMERAS`]), `cam1` at the upwind end
/// (x = 1.5 m) to `cam6` (x = 16.5 m), each as mounted by hand.
/// Deterministic: the tests' and the demo's cameras.
pub fn lab_cameras() -> Vec<NamedCamera> {
    let layout = LAB_CAMERAS;
    let (width, height) = layout.image_size_px;
    let sensor = lab_sensor();
    // Per camera: tilt x, tilt y, yaw offset (rad), focal length (mm, about
    // the nominal 1.8), kappa1 (1/mm^2), principal point offset u, v (px),
    // sx, height offset (m). Each lens's second radial term is
    // `lens_kappa2(kappa1)`.
    #[rustfmt::skip]
    let mounting: [[f64; 9]; LAB_CAMERAS.cameras] = [
        [ 0.004, -0.003,  0.006, 1.812, 0.0305,  6.0, -4.0, 1.0010,  0.012],
        [-0.003,  0.005, -0.004, 1.795, 0.0290, -5.0,  3.0, 0.9995, -0.008],
        [ 0.006,  0.002,  0.003, 1.803, 0.0318,  3.0,  7.0, 1.0004,  0.004],
        [-0.002, -0.006, -0.007, 1.790, 0.0296, -8.0, -2.0, 0.9990, -0.015],
        [ 0.003,  0.004,  0.005, 1.808, 0.0310,  4.0, -6.0, 1.0007,  0.009],
        [-0.005, -0.002, -0.002, 1.799, 0.0301, -2.0,  5.0, 0.9998, -0.004],
    ];
    mounting
        .iter()
        .enumerate()
        .map(
            |(k, &[tilt_x, tilt_y, yaw, f, kappa1, du, dv, sx, dz])| NamedCamera {
                name: layout.name(k),
                camera: camera_above(
                    {
                        let (x, y) = layout.centre(k);
                        (x, y, layout.height_m + dz)
                    },
                    std::f64::consts::FRAC_PI_2 + yaw,
                    tilt_x,
                    tilt_y,
                    TsaiParameters {
                        rx: 0.0,
                        ry: 0.0,
                        rz: 0.0,
                        tx: 0.0,
                        ty: 0.0,
                        tz: 0.0,
                        f,
                        kappa1,
                        cx: width as f64 / 2.0 + du,
                        cy: height as f64 / 2.0 + dv,
                        sx,
                        kappa2: lens_kappa2(kappa1),
                    },
                    sensor,
                ),
            },
        )
        .collect()
}

/// The same camera with an image of `width x height` pixels over the same
/// sensor (pixels and principal point scaled): the same view, sampled more
/// or less finely.
pub fn resampled(camera: &TsaiCamera, width: u32, height: u32) -> TsaiCamera {
    let s = camera.sensor;
    let (kx, ky) = (
        s.width_px as f64 / width as f64,
        s.height_px as f64 / height as f64,
    );
    let mut sensor = SensorConstants::square(s.dx_mm * kx, width, height);
    sensor.dy_mm = s.dy_mm * ky;
    TsaiCamera {
        sensor,
        params: TsaiParameters {
            cx: camera.params.cx / kx,
            cy: camera.params.cy / ky,
            ..camera.params
        },
    }
}

/// Writes each camera's calibration (`DIR/NAME.toml`) and a capture manifest
/// `DIR/session.toml` naming them, with `input(name)` as each
/// camera's input; returns the files written.
pub fn write_capture_manifest(
    dir: &Path,
    cameras: &[NamedCamera],
    frame_rate_hz: f64,
    marker_height_m: f64,
    input: impl Fn(&str) -> String,
) -> Result<Vec<PathBuf>, SynthError> {
    std::fs::create_dir_all(dir).map_err(SynthError::io(dir))?;
    let mut files = Vec::new();
    let mut manifest = CaptureManifest {
        format: CAPTURE_MANIFEST_FORMAT.into(),
        frame_rate_hz,
        marker_height_m,
        led_spacing_m: None,
        camera: Vec::new(),
    };
    for c in cameras {
        let path = dir.join(format!("{}.toml", c.name));
        CalibrationFile {
            format: TSAI_FORMAT.into(),
            marker_height_m,
            sensor: c.camera.sensor,
            parameters: c.camera.params,
            fit: None,
        }
        .write(&path)?;
        files.push(path);
        manifest.camera.push(CaptureCamera {
            name: c.name.clone(),
            calibration: format!("{}.toml", c.name).into(),
            input: input(&c.name),
            threshold: None,
            roi: None,
            mask: None,
            swistrack: None,
        });
    }
    let path = dir.join("session.toml");
    manifest.write(&path)?;
    files.push(path);
    Ok(files)
}

/// The cameras of a capture manifest (their calibrations as the truth) and
/// its marker height.
pub fn read_capture_manifest(path: &Path) -> Result<(Vec<NamedCamera>, f64), SynthError> {
    let manifest = CaptureManifest::read(path)?;
    let cameras = manifest
        .camera
        .iter()
        .map(|c| {
            Ok(NamedCamera {
                name: c.name.clone(),
                camera: manifest.load_calibration(path, c, None)?,
            })
        })
        .collect::<Result<Vec<_>, SynthError>>()?;
    Ok((cameras, manifest.marker_height_m))
}
