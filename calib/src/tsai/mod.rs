//! Tsai's camera model (R. Tsai 1987) with R. Willson's conventions
//! (libtsai), for a camera looking at a plane.
//!
//! # Conventions
//! - World frame: metres, x and y on the floor, z up. A world point
//!   p_w maps to the camera frame as p_c = R p_w + T (T in metres).
//! - R = Rz(rz) Ry(ry) Rx(rx) (radians), libtsai's order:
//!   r1 = cb cg, r2 = cg sa sb - ca sg, r3 = sa sg + ca cg sb,
//!   r4 = cb sg, r5 = sa sb sg + ca cg, r6 = ca sb sg - cg sa,
//!   r7 = -sb, r8 = cb sa, r9 = ca cb (a = rx, b = ry, g = rz).
//!   A camera looking straight down has rx = pi (its z axis points at the
//!   floor) and tz = its height above the floor.
//! - Sensor plane in millimetres: undistorted Xu = f xc / zc, Yu = f yc / zc,
//!   f in mm. Radial distortion: Xu = Xd (1 + kappa1 r^2 + kappa2 r^4),
//!   r^2 = Xd^2 + Yd^2 (mm^2, kappa1 in 1/mm^2, kappa2 in 1/mm^4; kappa1 > 0
//!   is barrel distortion). kappa2 = 0 is Tsai's (and SwisTrack's) model.
//! - Image in pixels, u to the right, v down (rows):
//!   Xd = dx' (u - cx) / sx, Yd = dy (cy - v), with dx' = dx Ncx / Nfx.
//!   The v axis is flipped as in SwisTrack (so an exported calibration maps
//!   exactly as SwisTrack's CalibrationFileTSAI component reads it).
//!
//! Distorted to undistorted is closed form; undistorted to distorted needs
//! the root of r (1 + kappa1 r^2 + kappa2 r^4) - ru = 0, found by Newton's
//! method to 1e-9 px.

mod files;
mod fit;

pub use files::{
    from_swistrack_xml, to_swistrack_xml, CalibrationFile, CalibrationFileError, FitRecord,
    SwistrackExportError, FORMAT as CALIBRATION_FORMAT,
};
pub use fit::{
    fit_tsai, single_term_approximation, Distortion, FitError, FitOptions, FitReport, Height,
    Objective, ParameterEstimate, RejectedPoint, Residual, TsaiFit,
};

/// The fit's problem and its solvers one by one (argmin's split: the
/// problem apart from the solvers), for benchmarks and for fits of one's
/// own; [`fit_tsai`] drives them all.
pub mod solvers {
    pub use super::fit::init::{homography, initial_parameters, ScaleHint};
    pub use super::fit::lm::{refine, refine_within};
    pub use super::fit::minimax::{minimise_max_error, minimise_max_error_with, MinimaxSettings};
    pub use super::fit::problem::{rms, Parameterization, WorldPlaneProblem, UNMAPPED_ERROR_M};
    pub use super::fit::pso::{search, ObjectiveCost};
}

use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

/// The camera's fixed constants, from its datasheet.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SensorConstants {
    /// Centre-to-centre distance of sensor elements along x, mm.
    pub dx_mm: f64,
    /// Centre-to-centre distance of sensor elements along y, mm.
    pub dy_mm: f64,
    /// Sensor elements along x.
    pub ncx: f64,
    /// Pixels along x in a frame (as sampled).
    pub nfx: f64,
    /// Image size in pixels.
    pub width_px: u32,
    pub height_px: u32,
}

impl SensorConstants {
    /// Square pixels of `pixel_mm` on a `width x height` sensor sampled 1:1.
    pub fn square(pixel_mm: f64, width_px: u32, height_px: u32) -> Self {
        SensorConstants {
            dx_mm: pixel_mm,
            dy_mm: pixel_mm,
            ncx: width_px as f64,
            nfx: width_px as f64,
            width_px,
            height_px,
        }
    }

    /// libtsai's dpx: the effective x spacing of frame pixels.
    pub fn dpx(&self) -> f64 {
        self.dx_mm * self.ncx / self.nfx
    }
}

/// The fitted parameters: Tsai's 11, and a second radial term.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TsaiParameters {
    pub rx: f64,
    pub ry: f64,
    pub rz: f64,
    pub tx: f64,
    pub ty: f64,
    pub tz: f64,
    /// Focal length, mm.
    pub f: f64,
    /// Radial distortion, 1/mm^2.
    pub kappa1: f64,
    /// Principal point, pixels.
    pub cx: f64,
    pub cy: f64,
    /// Horizontal scale factor (uncertainty of dx).
    pub sx: f64,
    /// Second radial distortion term, 1/mm^4 (0: Tsai's single-term model,
    /// and then not written to calibration files).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub kappa2: f64,
}

fn is_zero(v: &f64) -> bool {
    *v == 0.0
}

impl TsaiParameters {
    /// How many there are.
    pub const COUNT: usize = 12;
    /// Their names, in array order.
    pub const NAMES: [&'static str; Self::COUNT] = [
        "rx", "ry", "rz", "tx", "ty", "tz", "f", "kappa1", "cx", "cy", "sx", "kappa2",
    ];
    /// Index of kappa2 in the array.
    pub const KAPPA2: usize = 11;

    pub fn to_array(&self) -> [f64; Self::COUNT] {
        [
            self.rx,
            self.ry,
            self.rz,
            self.tx,
            self.ty,
            self.tz,
            self.f,
            self.kappa1,
            self.cx,
            self.cy,
            self.sx,
            self.kappa2,
        ]
    }

    pub fn from_array(p: &[f64]) -> Self {
        TsaiParameters {
            rx: p[0],
            ry: p[1],
            rz: p[2],
            tx: p[3],
            ty: p[4],
            tz: p[5],
            f: p[6],
            kappa1: p[7],
            cx: p[8],
            cy: p[9],
            sx: p[10],
            kappa2: p[11],
        }
    }

    /// The rotation matrix R = Rz Ry Rx.
    pub fn rotation(&self) -> Matrix3<f64> {
        let (sa, ca) = self.rx.sin_cos();
        let (sb, cb) = self.ry.sin_cos();
        let (sg, cg) = self.rz.sin_cos();
        Matrix3::new(
            cb * cg,
            cg * sa * sb - ca * sg,
            sa * sg + ca * cg * sb,
            cb * sg,
            sa * sb * sg + ca * cg,
            ca * sb * sg - cg * sa,
            -sb,
            cb * sa,
            ca * cb,
        )
    }

    /// The lens centre's height above the floor, metres: the z of the
    /// camera centre C = -R^T T. For a camera looking straight down it is
    /// Tz; tilted, Tz also depends on where the world origin lies.
    pub fn lens_height(&self) -> f64 {
        let r = self.rotation();
        -(r[(0, 2)] * self.tx + r[(1, 2)] * self.ty + r[(2, 2)] * self.tz)
    }

    /// The Tz that puts the lens centre at height `h` (the other parameters
    /// kept).
    pub fn tz_for_lens_height(&self, h: f64) -> f64 {
        let r = self.rotation();
        -(h + r[(0, 2)] * self.tx + r[(1, 2)] * self.ty) / r[(2, 2)]
    }

    /// Euler angles (rx, ry, rz) of a rotation matrix in this convention.
    pub fn angles_of(r: &Matrix3<f64>) -> (f64, f64, f64) {
        let ry = (-r[(2, 0)]).clamp(-1.0, 1.0).asin();
        let rx = r[(2, 1)].atan2(r[(2, 2)]);
        let rz = r[(1, 0)].atan2(r[(0, 0)]);
        (rx, ry, rz)
    }
}

/// A calibrated camera: constants and parameters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TsaiCamera {
    pub sensor: SensorConstants,
    pub params: TsaiParameters,
}

/// Newton iterations stop when the distorted radius changes by less than
/// this (mm); 1e-12 mm is ~2e-10 px for 4.6 um pixels, inside 1e-9 px.
const DISTORTION_TOLERANCE_MM: f64 = 1e-12;

impl TsaiCamera {
    /// Distorted sensor coordinates (mm) of an image point (pixels).
    pub fn image_to_sensor(&self, u: f64, v: f64) -> (f64, f64) {
        let p = &self.params;
        (
            self.sensor.dpx() * (u - p.cx) / p.sx,
            self.sensor.dy_mm * (p.cy - v),
        )
    }

    /// Image point (pixels) of distorted sensor coordinates (mm).
    pub fn sensor_to_image(&self, xd: f64, yd: f64) -> (f64, f64) {
        let p = &self.params;
        (
            xd * p.sx / self.sensor.dpx() + p.cx,
            p.cy - yd / self.sensor.dy_mm,
        )
    }

    /// Undistorts sensor coordinates (closed form).
    pub fn undistort(&self, xd: f64, yd: f64) -> (f64, f64) {
        let r2 = xd * xd + yd * yd;
        let k = 1.0 + r2 * (self.params.kappa1 + self.params.kappa2 * r2);
        (xd * k, yd * k)
    }

    /// Distorts sensor coordinates: solves
    /// rd (1 + kappa1 rd^2 + kappa2 rd^4) = ru for rd by Newton's method
    /// from rd = ru. `None` where no distorted point maps there (strong
    /// barrel distortion folds the outer image).
    pub fn distort(&self, xu: f64, yu: f64) -> Option<(f64, f64)> {
        let ru = xu.hypot(yu);
        let (k1, k2) = (self.params.kappa1, self.params.kappa2);
        if ru == 0.0 || (k1 == 0.0 && k2 == 0.0) {
            return Some((xu, yu));
        }
        // d ru / d rd: the map only inverts where it is increasing.
        let slope = |rd: f64| 1.0 + rd * rd * (3.0 * k1 + 5.0 * k2 * rd * rd);
        let mut rd = ru;
        for _ in 0..100 {
            let r2 = rd * rd;
            let g = rd * (1.0 + r2 * (k1 + k2 * r2)) - ru;
            let dg = slope(rd);
            if dg <= 0.0 {
                return None;
            }
            let step = g / dg;
            rd -= step;
            if step.abs() < DISTORTION_TOLERANCE_MM {
                if rd < 0.0 || slope(rd) <= 0.0 {
                    return None;
                }
                let s = rd / ru;
                return Some((xu * s, yu * s));
            }
        }
        None
    }

    /// The image point (pixels) of world point (x, y, z) (metres); `None`
    /// behind the camera or outside the distortion's invertible range.
    pub fn world_to_image(&self, x: f64, y: f64, z: f64) -> Option<(f64, f64)> {
        let pc = self.params.rotation() * Vector3::new(x, y, z) + self.translation();
        if pc.z <= 0.0 {
            return None;
        }
        let (xu, yu) = (self.params.f * pc.x / pc.z, self.params.f * pc.y / pc.z);
        let (xd, yd) = self.distort(xu, yu)?;
        Some(self.sensor_to_image(xd, yd))
    }

    /// The world point (x, y) on the plane z = `plane_z_m` seen at image
    /// point (u, v); `None` if the viewing ray does not meet the plane in
    /// front of the camera.
    pub fn image_to_world(&self, u: f64, v: f64, plane_z_m: f64) -> Option<(f64, f64)> {
        let (xd, yd) = self.image_to_sensor(u, v);
        let (xu, yu) = self.undistort(xd, yd);
        self.ray_to_plane(&self.params.rotation(), xu, yu, plane_z_m)
    }

    /// The camera's field of view on the plane z = `plane_z_m`: its image
    /// border, 40 points along each long side and 30 along each short one
    /// (enough to follow the distortion's curve), mapped onto the plane
    /// clockwise from the image's top left corner. Border points whose rays
    /// miss the plane are left out.
    pub fn footprint(&self, plane_z_m: f64) -> Vec<(f64, f64)> {
        let (w, h) = (self.sensor.width_px as f64, self.sensor.height_px as f64);
        (0..40)
            .map(|i| (w * i as f64 / 40.0, 0.0))
            .chain((0..30).map(|i| (w, h * i as f64 / 30.0)))
            .chain((0..40).map(|i| (w - w * i as f64 / 40.0, h)))
            .chain((0..30).map(|i| (0.0, h - h * i as f64 / 30.0)))
            .filter_map(|(u, v)| self.image_to_world(u, v, plane_z_m))
            .collect()
    }

    /// Intersects the ray through undistorted sensor point (xu, yu) with
    /// the plane z = h: p_w = R^T (s d - T), d = (xu, yu, f).
    pub(crate) fn ray_to_plane(
        &self,
        r: &Matrix3<f64>,
        xu: f64,
        yu: f64,
        h: f64,
    ) -> Option<(f64, f64)> {
        let d = Vector3::new(xu, yu, self.params.f);
        let t = self.translation();
        let rt = r.transpose();
        let rd = rt * d;
        let rt_t = rt * t;
        if rd.z.abs() < 1e-300 {
            return None;
        }
        let s = (h + rt_t.z) / rd.z;
        if !(s > 0.0) {
            return None;
        }
        Some((s * rd.x - rt_t.x, s * rd.y - rt_t.y))
    }

    /// The same camera with world coordinates measured from (x0, y0, 0) of
    /// this camera's frame: a world point p here is p - (x0, y0, 0) there.
    pub fn with_world_origin_at(&self, x0: f64, y0: f64) -> TsaiCamera {
        // p_c = R p + T = R (p' + o) + T, so T' = T + R o.
        let t = self.translation() + self.params.rotation() * Vector3::new(x0, y0, 0.0);
        TsaiCamera {
            sensor: self.sensor,
            params: TsaiParameters {
                tx: t.x,
                ty: t.y,
                tz: t.z,
                ..self.params
            },
        }
    }

    fn translation(&self) -> Vector3<f64> {
        Vector3::new(self.params.tx, self.params.ty, self.params.tz)
    }
}
