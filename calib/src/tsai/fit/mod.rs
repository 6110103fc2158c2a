//! Fitting a [`TsaiCamera`] to image/world point pairs.
//!
//! The problem ([`problem`]) is separate from the solvers: an initial
//! estimate from a plane homography ([`init`]), a seeded particle swarm
//! within the stated bounds ([`pso`]), and Levenberg-Marquardt on the
//! world-plane residuals ([`lm`]); for the maximum-error objective the
//! minimax refinement follows ([`minimax`]: L_p continuation, Lawson's
//! algorithm, a Nelder-Mead polish). The fit that drives them (prepare,
//! rounds of search, refinement and outlier rejection, report) is in
//! `centred.rs`. Same points, options and seed give the same parameters to
//! the last bit.

mod centred;
pub mod init;
pub mod lm;
pub mod minimax;
pub mod problem;
pub mod pso;

use serde::Serialize;

use self::centred::fit_centred;
use crate::points::PointPair;
use crate::tsai::{SensorConstants, TsaiCamera};

/// What the fit minimises.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Objective {
    /// Root-mean-square world-plane error (least squares).
    Rms,
    /// Maximum world-plane error over all points (the lab's 2009 PSO).
    Max,
}

/// The lens distortion model to fit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Distortion {
    /// Tsai's single radial term (kappa1), as SwisTrack reads it.
    K1,
    /// Two radial terms: undistorted = distorted (1 + kappa1 r^2 + kappa2 r^4).
    K1k2,
}

/// The camera's mounting height above the floor.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Height {
    /// Known: Tz is fixed at it (the lab's convention: for a camera looking
    /// nearly straight down, Tz is its height above the floor).
    Fixed(f64),
    /// Bounded: Tz is searched within [lo, hi] and kept there.
    Range(f64, f64),
    Unknown,
}

#[derive(Debug, Clone)]
pub struct FitOptions {
    pub sensor: SensorConstants,
    /// Height of the calibrated markers above the floor (the plane z = h).
    pub plane_z_m: f64,
    pub height: Height,
    /// Focal length from the lens's datasheet; the search stays within 20 % of it.
    pub focal_mm: Option<f64>,
    pub objective: Objective,
    /// The lens model (default: Tsai's single radial term).
    pub distortion: Distortion,
    /// Huber loss with this scale (metres) instead of squares.
    pub huber_m: Option<f64>,
    /// Reject points whose error exceeds this many RMS errors (repeatedly).
    pub reject_beyond_rms: Option<f64>,
    pub seed: u64,
    pub particles: usize,
    pub iterations: u64,
    /// Folds of the cross-validation (0 or 1: none).
    pub folds: usize,
}

impl FitOptions {
    pub fn new(sensor: SensorConstants) -> Self {
        FitOptions {
            sensor,
            plane_z_m: 0.0,
            height: Height::Unknown,
            focal_mm: None,
            objective: Objective::Rms,
            distortion: Distortion::K1,
            huber_m: None,
            reject_beyond_rms: None,
            seed: 0,
            particles: 40,
            iterations: 150,
            folds: 5,
        }
    }
}

#[derive(Debug, thiserror::Error)]
pub enum FitError {
    #[error("{0} point pairs; the fit needs at least {1}")]
    TooFewPoints(usize, usize),
    #[error("the world points lie on a line; a plane's calibration needs points spread in two directions")]
    Collinear,
    #[error("point {index}: {what} is not a finite number")]
    NotFinite { index: usize, what: &'static str },
    #[error("state the camera height (--camera-height-m or a range) or the focal length (--focal-mm): looking almost straight down, the two cannot be told apart")]
    NeedScale,
    #[error("bad option: {0}")]
    Option(String),
    #[error("no initial estimate: the points do not fit a plane seen by a camera ({0})")]
    NoInitialEstimate(&'static str),
    #[error("the particle swarm failed: {0}")]
    Search(String),
}

/// One parameter with its standard deviation.
#[derive(Debug, Clone, Serialize)]
pub struct ParameterEstimate {
    pub value: f64,
    /// From the Jacobian at the optimum; 0 for a fixed parameter.
    pub sd: f64,
    pub fixed: bool,
}

/// A point left out of the fit.
#[derive(Debug, Clone, Serialize)]
pub struct RejectedPoint {
    pub index: usize,
    pub error_m: f64,
}

/// The honest figures of a fit.
#[derive(Debug, Clone, Serialize)]
pub struct FitReport {
    pub points: usize,
    pub points_used: usize,
    pub objective: Objective,
    /// The lens model fitted.
    pub distortion: Distortion,
    pub mean_world_error_m: f64,
    pub rms_world_error_m: f64,
    pub max_world_error_m: f64,
    pub rms_reprojection_px: f64,
    /// Mean RMS world error on held-out points over the folds.
    pub cross_validation_rms_m: Option<f64>,
    pub folds: usize,
    pub parameters: std::collections::BTreeMap<String, ParameterEstimate>,
    pub rejected: Vec<RejectedPoint>,
    pub warnings: Vec<String>,
    /// World error of every used point, in input order (for plots).
    #[serde(skip)]
    pub errors_m: Vec<(usize, f64)>,
    pub seconds: f64,
}

#[derive(Debug, Clone)]
pub struct TsaiFit {
    pub camera: TsaiCamera,
    pub report: FitReport,
}

/// One used point's world-plane residual.
#[derive(Debug, Clone, Copy)]
pub struct Residual {
    pub index: usize,
    pub image: (f64, f64),
    /// Mapped minus true world position, metres (`None` if it did not map).
    pub world_error: Option<(f64, f64)>,
    pub error_m: f64,
}

impl TsaiFit {
    /// The residual of every point the fit used, in input order.
    pub fn residuals(&self, points: &[PointPair], plane_z_m: f64) -> Vec<Residual> {
        self.report
            .errors_m
            .iter()
            .map(|&(index, error_m)| {
                let p = points[index];
                let world_error = self
                    .camera
                    .image_to_world(p.image.0, p.image.1, plane_z_m)
                    .map(|(x, y)| (x - p.world.0, y - p.world.1));
                Residual {
                    index,
                    image: p.image,
                    world_error,
                    error_m,
                }
            })
            .collect()
    }
}

/// Fits Tsai's model to `points`.
///
/// The fit runs in a frame whose origin lies under the points' centroid and
/// the camera is then moved back to the points' frame. There Tz is the
/// camera's height above the floor for a camera looking nearly straight
/// down at its points, which is what a stated height (`Height`) means; in
/// the points' own frame a tilt of a degree moves Tz of a camera 16 m from
/// the origin by 28 cm. The standard deviations of tx, ty, tz are those of
/// the centred frame.
pub fn fit_tsai(points: &[PointPair], options: &FitOptions) -> Result<TsaiFit, FitError> {
    let n = points.len().max(1) as f64;
    let origin = points.iter().fold((0.0, 0.0), |(a, b), p| {
        (a + p.world.0 / n, b + p.world.1 / n)
    });
    let origin = if origin.0.is_finite() && origin.1.is_finite() {
        origin
    } else {
        (0.0, 0.0) // the check of the points names the bad one
    };
    let centred: Vec<PointPair> = points
        .iter()
        .map(|p| PointPair {
            image: p.image,
            world: (p.world.0 - origin.0, p.world.1 - origin.1),
        })
        .collect();
    let mut fit = fit_centred(&centred, options)?;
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

/// The closest single-term (Tsai, SwisTrack) camera to `camera` on the
/// plane z = `plane_z_m`: fitted to a 48 x 36 grid of its image mapped
/// through it, lens height and focal length kept. Returns it with the
/// largest world distance between the two mappings over a finer grid,
/// metres: what a SwisTrack export of a two-term calibration costs.
pub fn single_term_approximation(
    camera: &TsaiCamera,
    plane_z_m: f64,
) -> Result<(TsaiCamera, f64), FitError> {
    let (w, h) = (
        camera.sensor.width_px as f64,
        camera.sensor.height_px as f64,
    );
    let grid = |nu: usize, nv: usize| -> Vec<(f64, f64)> {
        (0..=nu)
            .flat_map(|i| {
                (0..=nv).map(move |j| (w * i as f64 / nu as f64, h * j as f64 / nv as f64))
            })
            .collect()
    };
    let points: Vec<PointPair> = grid(48, 36)
        .into_iter()
        .filter_map(|image| {
            let world = camera.image_to_world(image.0, image.1, plane_z_m)?;
            Some(PointPair { image, world })
        })
        .collect();
    let mut options = FitOptions::new(camera.sensor);
    options.plane_z_m = plane_z_m;
    options.height = Height::Fixed(camera.params.lens_height());
    options.focal_mm = Some(camera.params.f);
    options.folds = 0;
    let fit = fit_tsai(&points, &options)?;
    let worst = grid(96, 72)
        .into_iter()
        .filter_map(|(u, v)| {
            let a = camera.image_to_world(u, v, plane_z_m)?;
            let b = fit.camera.image_to_world(u, v, plane_z_m)?;
            Some((a.0 - b.0).hypot(a.1 - b.1))
        })
        .fold(0.0, f64::max);
    Ok((fit.camera, worst))
}
