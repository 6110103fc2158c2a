//! The filament plume fitted to an odor scan: the problem (residuals over
//! the grid, their Jacobian, what the scan can and cannot tell), apart
//! from the solver ([`super::fit_lm`]).
//!
//! The model of a scan point's mean reading is the odor board's baseline
//! plus what the board that took the scan would average there
//! ([`ScanBoard`]): its gain times the plume's time-averaged concentration
//! ([`MeanPlume`]), plus the board's rectification of the concentration's
//! fluctuations (a board slower to recover than to rise reads above the
//! mean), carried along the traversing system's path point after point.
//! A scan whose `sensor` is not the odor board is taken as linear and
//! instantaneous in the concentration, with a warning in the fit. The gain
//! is the simulator's default (the thesis's 100 counts at
//! [`FilamentPlume::DEFAULT_THRESHOLD`]), so the fitted `particles` put the
//! measured readings on the simulator's scale: a robot in the fitted plume
//! reads what the probe read. Least squares, every point weighted alike;
//! each parameter's sd from the Jacobian J at the optimum and the
//! residuals r, point by point (the sandwich
//! (J^T J)^-1 J^T diag(r^2) J (J^T J)^-1 m / (m - n): the residual
//! variance where each point has its own, as a scan's do).

use datasets::ThresholdRule;

use super::board::ScanBoard;
use super::mean_field::MeanPlume;
use super::wind_map::wind_layer_height;
use super::{Scan, ScanQuantity};
use crate::config::{PlumeConfig, SourceConfig};
use crate::plume::FilamentPlume;

/// A parameter of the fit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum FitParameter {
    /// The filaments' random-walk velocity (`sigma_p_m_s`): the spread's
    /// growth downwind.
    SigmaP,
    /// The growth of a filament's squared width (`gamma_m2_s`).
    Gamma,
    /// A new filament's width (`initial_width_m`): the spread at the source.
    InitialWidth,
    /// The centre line's sideways drift per metre (`drift_per_m`).
    Drift,
    /// Particles per filament (`particles`): the concentration's scale,
    /// which sets where the robots' threshold cuts the plume.
    Particles,
    /// The probe's fresh-air reading (`baseline`, counts).
    Baseline,
}

impl FitParameter {
    /// Every parameter, in the order results list them.
    pub const ALL: [FitParameter; 6] = [
        FitParameter::SigmaP,
        FitParameter::Gamma,
        FitParameter::InitialWidth,
        FitParameter::Drift,
        FitParameter::Particles,
        FitParameter::Baseline,
    ];

    /// Freed by default: the spread, the drift, the scale and the
    /// baseline. The growth gamma widens the mean plume exactly as sigma_p
    /// does (see [`MeanPlume`]), and the initial width only near the source.
    pub const DEFAULT_FREE: [FitParameter; 4] = [
        FitParameter::SigmaP,
        FitParameter::Drift,
        FitParameter::Particles,
        FitParameter::Baseline,
    ];

    /// Its name as the plume section and the command line write it.
    pub fn name(self) -> &'static str {
        match self {
            FitParameter::SigmaP => "sigma_p_m_s",
            FitParameter::Gamma => "gamma_m2_s",
            FitParameter::InitialWidth => "initial_width_m",
            FitParameter::Drift => "drift_per_m",
            FitParameter::Particles => "particles",
            FitParameter::Baseline => "baseline",
        }
    }

    /// The parameter of a name.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|p| p.name() == name)
    }

    /// A size the parameter typically has (the thesis's value; the drift
    /// the tunnel's 5 cm/m; the board's 200 counts): what the solver's
    /// unknowns are scaled by, and below which an sd still identifies it.
    fn typical(self) -> f64 {
        match self {
            FitParameter::SigmaP => 0.1,
            FitParameter::Gamma => 4e-7,
            FitParameter::InitialWidth => 0.1,
            FitParameter::Drift => 0.05,
            FitParameter::Particles => 8.3e9,
            FitParameter::Baseline => 200.0,
        }
    }
}

/// What a fit starts from and holds fixed.
#[derive(Debug, Clone, PartialEq)]
pub struct FitOptions {
    /// The parameters fitted; the others keep `start`'s values.
    pub free: Vec<FitParameter>,
    /// The filament model the fit starts from (the shipped one).
    pub start: PlumeConfig,
    /// The simulation step the walk is drawn at (the scan's `dt_s` if it
    /// says, else 32 ms): sigma_p is a velocity per step of it.
    pub dt_s: Option<f64>,
    /// The height whose wind the fit takes (the layer nearest it); `None`:
    /// the odor layer's it fits, the plume's and the robots' sensors'.
    pub wind_height_m: Option<f64>,
}

impl Default for FitOptions {
    fn default() -> Self {
        FitOptions {
            free: FitParameter::DEFAULT_FREE.to_vec(),
            start: PlumeConfig::default(),
            dt_s: None,
            wind_height_m: None,
        }
    }
}

/// Why a scan cannot be fitted, in words a user can act on.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FitError {
    /// Nothing to fit.
    #[error("the scan has no odor points: nothing to fit the plume to")]
    NoOdor,
    /// The plume's origin is not a fitted quantity.
    #[error(
        "the scan's metadata names no source (`# source: x,y,z`): the fit places the plume at it"
    )]
    NoSource,
    /// The wind's speed is needed and not known.
    #[error(
        "wind speed: the scan has no wind points and its metadata no wind speed, and the odor \
         alone cannot tell it (it scales the concentration as `particles` does and the spread \
         per metre as `sigma_p_m_s` does): add the anemometer's points or `# wind_speed_m_s`"
    )]
    NoWindSpeed,
    /// A wind that carries no plume downwind.
    #[error(
        "wind speed: {speed_m_s} m/s (the mean of the scan's wind points, or its `# wind_speed_m_s`): \
         the plume model needs a wind above 0 to carry the odor downwind"
    )]
    StillWind {
        /// The speed found.
        speed_m_s: f64,
    },
    /// Fewer points than parameters (and one to spare for the residual variance).
    #[error(
        "{points} odor points cannot fit {parameters} parameters (and their sds): scan more points"
    )]
    TooFewPoints {
        /// Odor points in the scan.
        points: usize,
        /// Parameters freed.
        parameters: usize,
    },
    /// The scan does not determine a parameter.
    #[error("{parameter}: not identifiable from this scan: {reason}")]
    NotIdentifiable {
        /// The parameter's name.
        parameter: String,
        /// Why, with numbers.
        reason: String,
    },
    /// A start value cannot be used.
    #[error("{parameter}: cannot start the fit from {value}: {reason}")]
    BadStart {
        /// The parameter's name.
        parameter: String,
        /// Its start value.
        value: f64,
        /// Why.
        reason: String,
    },
}

/// The fit's problem: the scan's odor points and the model's parameters,
/// the free ones as unknowns scaled to about 1.
#[derive(Debug, Clone)]
pub struct PlumeFitProblem {
    /// (x, y, mean reading) of every odor point.
    points: Vec<[f64; 3]>,
    /// The model at the start (fixed parameters' values).
    start: MeanPlume,
    start_baseline: f64,
    /// Counts per unit of concentration.
    gain: f64,
    free: Vec<FitParameter>,
    /// Unknown k is parameter free[k] over scale[k].
    scale: Vec<f64>,
    wind_speed: (f64, Option<f64>),
    /// The measured wind's own drift (the mean tangent of its direction
    /// points), where the scan has them: the plume's own is the rest.
    wind_drift_per_m: Option<f64>,
    odor_height_m: f64,
    wind_height_m: Option<f64>,
    /// The scan's board, `None`: the reading taken as linear and instantaneous.
    board: Option<ScanBoard>,
    /// The board's rectification at each point, counts, computed for
    /// `rectified_particles` particles (it scales with them).
    rectification: Vec<f64>,
    rectified_particles: f64,
    /// What the fit says about its model of the probe.
    probe: String,
    warnings: Vec<String>,
}

/// A value the fit reports: fitted (with its sd) or held fixed.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct FittedValue {
    /// Its name.
    pub name: &'static str,
    /// Its value.
    pub value: f64,
    /// Its standard deviation; `None`: held fixed.
    pub sd: Option<f64>,
}

/// One odor point's fit.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct FitResidual {
    /// Where, metres.
    pub x_m: f64,
    /// Where, metres.
    pub y_m: f64,
    /// The scan's mean reading, counts.
    pub measured: f64,
    /// The fitted plume's, counts.
    pub fitted: f64,
}

/// The plume fitted to a scan.
#[derive(Debug, Clone)]
pub struct PlumeFit {
    /// The fitted filament model, as a sweep configuration's `plume`.
    pub plume: PlumeConfig,
    /// Its time-averaged concentration (the centre line's drift in it is
    /// the whole: the wind's and the plume's own).
    pub mean: MeanPlume,
    /// The measured wind's drift per metre (its direction points' mean
    /// tangent), `None` without direction points: the plume's
    /// `drift_per_m` is the centre line's drift less this.
    pub wind_drift_per_m: Option<f64>,
    /// Every parameter: fitted ones with their sd, fixed ones without.
    pub parameters: Vec<FittedValue>,
    /// The wind's speed the fit used: the anemometer points' mean (with
    /// the sd of that mean) or the metadata's (no sd).
    pub wind_speed: FittedValue,
    /// The residuals' standard deviation, counts (s, with the degrees of
    /// freedom the free parameters took).
    pub residual_sd: f64,
    /// Every odor point's measured and fitted reading.
    pub residuals: Vec<FitResidual>,
    /// The height of the odor layer fitted, metres.
    pub odor_height_m: f64,
    /// The height of the wind layer whose speed (and directions) the fit
    /// took, `None` without wind points.
    pub wind_height_m: Option<f64>,
    /// How the fit modelled the scan's probe.
    pub probe: String,
    /// What the fit could not model as the scan says (an unknown sensor).
    pub warnings: Vec<String>,
    free: Vec<FitParameter>,
    /// Covariance of the free parameters (in their units), row-major.
    covariance: Vec<f64>,
}

impl PlumeFitProblem {
    /// The problem of `scan` under `options`; refuses a scan without odor
    /// points, without a source or a wind speed, or with too few points.
    pub fn new(scan: &Scan, options: &FitOptions) -> Result<Self, FitError> {
        let source = scan.metadata.source.ok_or(FitError::NoSource)?;
        // The plume is fitted in the source's plane: of a scan at several
        // heights, the layer nearest the outlet.
        let odor_height_m = nearest(&scan.heights(ScanQuantity::Odor), source.z_m);
        let points: Vec<[f64; 3]> = scan
            .layer(ScanQuantity::Odor, odor_height_m)
            .into_iter()
            .map(|p| [p.x_m, p.y_m, p.value])
            .collect();
        if points.is_empty() {
            return Err(FitError::NoOdor);
        }
        let mut free = options.free.clone();
        free.sort();
        free.dedup();
        if points.len() <= free.len() {
            return Err(FitError::TooFewPoints {
                points: points.len(),
                parameters: free.len(),
            });
        }
        let wind_heights = scan.heights(ScanQuantity::WindSpeed);
        let wind_height_m = wind_layer_height(scan, options.wind_height_m.unwrap_or(odor_height_m));
        let wind_speed = wind_speed(scan, wind_height_m).ok_or(FitError::NoWindSpeed)?;
        if !(wind_speed.0 > 0.0 && wind_speed.0.is_finite()) {
            return Err(FitError::StillWind {
                speed_m_s: wind_speed.0,
            });
        }
        let other = |key: &str| {
            scan.metadata
                .other
                .get(key)
                .and_then(|v| v.parse::<f64>().ok())
        };
        let dt_s = options.dt_s.or_else(|| other("dt_s")).unwrap_or(0.032);
        let start = MeanPlume::of_model(
            &options.start,
            [source.x_m, source.y_m],
            other("source_radius_m").unwrap_or(SourceConfig::default().radius_m),
            wind_speed.0,
            dt_s,
        )
        .ok_or_else(|| FitError::BadStart {
            parameter: "model".into(),
            value: f64::NAN,
            reason: "the fit is of the filament model".into(),
        })?;
        let (board, probe, mut warnings) = match ScanBoard::of_scan(&scan.metadata) {
            Ok(board) => (Some(board.clone()), board.describe(), Vec::new()),
            Err(why) => (
                None,
                "a linear, instantaneous probe (the mean concentration times the board's gain)"
                    .to_string(),
                vec![why],
            ),
        };
        if let (Some(z), true) = (wind_height_m, wind_heights.len() > 1) {
            let all: Vec<String> = wind_heights.iter().map(|h| format!("{h}")).collect();
            warnings.push(format!(
                "the scan has wind at heights {} m: the fit takes the layer at {z} m (nearest {} m, \
                 {}); the others are not used",
                all.join(", "),
                options.wind_height_m.unwrap_or(odor_height_m),
                if options.wind_height_m.is_some() {
                    "the height asked for"
                } else {
                    "the odor layer fitted, the robots' sensors' height"
                }
            ));
        }
        let rectification = vec![0.0; points.len()];
        let mut problem = PlumeFitProblem {
            points,
            start,
            start_baseline: 0.0,
            gain: ThresholdRule::THESIS_DELTA / FilamentPlume::DEFAULT_THRESHOLD,
            scale: Vec::new(),
            free,
            wind_speed,
            wind_drift_per_m: wind_drift(scan, wind_height_m),
            odor_height_m,
            wind_height_m,
            board,
            rectification,
            rectified_particles: 1.0,
            probe,
            warnings,
        };
        problem.guess_start();
        problem.scale = problem
            .free
            .iter()
            .map(|&p| {
                problem
                    .value_of(&problem.start, problem.start_baseline, p)
                    .abs()
                    .max(p.typical())
            })
            .collect();
        Ok(problem)
    }

    /// Starts the baseline, scale and drift where the data put them: the
    /// baseline at the readings' lower decile, the scale so the model's
    /// peak is the scan's, the drift from the columns' centroids.
    fn guess_start(&mut self) {
        let mut values: Vec<f64> = self.points.iter().map(|p| p[2]).collect();
        values.sort_by(f64::total_cmp);
        let baseline = values[values.len() / 10];
        if self.free.contains(&FitParameter::Baseline) {
            self.start_baseline = baseline;
        }
        if self.free.contains(&FitParameter::Drift) {
            // Centroid of the excess per x line, regressed through the source.
            let mut columns: std::collections::BTreeMap<i64, (f64, f64, f64)> = Default::default();
            for p in &self.points {
                let excess = (p[2] - baseline).max(0.0);
                let e = columns.entry((p[0] * 1e4).round() as i64).or_default();
                e.0 += excess;
                e.1 += excess * p[1];
                e.2 = p[0];
            }
            let [xs, ys] = self.start.source_xy;
            let (mut sxy, mut sxx) = (0.0, 0.0);
            for (mass, moment, x) in columns.values() {
                if *mass > 0.0 && *x > xs {
                    let (dx, dy) = (x - xs, moment / mass - ys);
                    sxy += mass * dx * dy;
                    sxx += mass * dx * dx;
                }
            }
            if sxx > 0.0 {
                self.start.drift_per_m = (sxy / sxx).clamp(-0.3, 0.3);
            }
        }
        if self.free.contains(&FitParameter::Particles) {
            let peak_model = self
                .points
                .iter()
                .map(|p| self.gain * self.start.concentration(p[0], p[1]))
                .fold(0.0, f64::max);
            let peak = values[values.len() - 1] - self.start_baseline;
            if peak_model > 0.0 && peak > 0.0 {
                self.start.particles *= peak / peak_model;
            }
        }
    }

    fn value_of(&self, plume: &MeanPlume, baseline: f64, p: FitParameter) -> f64 {
        match p {
            FitParameter::SigmaP => plume.sigma_p_m_s,
            FitParameter::Gamma => plume.gamma_m2_s,
            FitParameter::InitialWidth => plume.initial_width_m,
            FitParameter::Drift => plume.drift_per_m,
            FitParameter::Particles => plume.particles,
            FitParameter::Baseline => baseline,
        }
    }

    /// The free parameters at the start, scaled (the solver's unknowns).
    pub fn start(&self) -> Vec<f64> {
        self.free
            .iter()
            .zip(&self.scale)
            .map(|(&p, s)| self.value_of(&self.start, self.start_baseline, p) / s)
            .collect()
    }

    /// The free parameters.
    pub fn free(&self) -> &[FitParameter] {
        &self.free
    }

    /// The model at unknowns `theta`: the mean plume and the baseline.
    pub fn model(&self, theta: &[f64]) -> (MeanPlume, f64) {
        let (mut plume, mut baseline) = (self.start, self.start_baseline);
        for ((&p, s), t) in self.free.iter().zip(&self.scale).zip(theta) {
            let v = t * s;
            match p {
                FitParameter::SigmaP => plume.sigma_p_m_s = v,
                FitParameter::Gamma => plume.gamma_m2_s = v,
                FitParameter::InitialWidth => plume.initial_width_m = v,
                FitParameter::Drift => plume.drift_per_m = v,
                FitParameter::Particles => plume.particles = v,
                FitParameter::Baseline => baseline = v,
            }
        }
        (plume, baseline)
    }

    /// Model minus measured reading at every odor point, counts.
    pub fn residuals(&self, theta: &[f64]) -> Vec<f64> {
        let (plume, baseline) = self.model(theta);
        let scale = plume.particles / self.rectified_particles;
        let levels: Vec<f64> = self
            .points
            .iter()
            .zip(&self.rectification)
            .map(|(p, e)| self.gain * plume.concentration(p[0], p[1]) + e * scale)
            .collect();
        let readings = match &self.board {
            Some(board) => board.along_path(&levels),
            None => levels,
        };
        self.points
            .iter()
            .zip(readings)
            .map(|(p, reading)| baseline + reading - p[2])
            .collect()
    }

    /// Takes the board's rectification at unknowns `theta` (see
    /// [`ScanBoard`]); false without a board (nothing to take).
    pub fn rectify_at(&mut self, theta: &[f64]) -> bool {
        let Some(board) = &self.board else {
            return false;
        };
        let (plume, _) = self.model(theta);
        let xy: Vec<[f64; 2]> = self.points.iter().map(|p| [p[0], p[1]]).collect();
        self.rectification = board.rectification(&plume, self.gain, &xy);
        self.rectified_particles = plume.particles;
        true
    }

    /// The residuals' Jacobian (central differences), row-major, one row
    /// per point.
    pub fn jacobian(&self, theta: &[f64]) -> Vec<f64> {
        let (m, n) = (self.points.len(), theta.len());
        let mut jac = vec![0.0; m * n];
        let mut t = theta.to_vec();
        for k in 0..n {
            let h = 1e-5 * theta[k].abs().max(1.0);
            t[k] = theta[k] + h;
            let up = self.residuals(&t);
            t[k] = theta[k] - h;
            let down = self.residuals(&t);
            t[k] = theta[k];
            for i in 0..m {
                jac[i * n + k] = (up[i] - down[i]) / (2.0 * h);
            }
        }
        jac
    }

    /// Refuses a free parameter the scan cannot determine at `theta`: one
    /// whose change by its own size (or its typical size) moves no reading
    /// by a tenth of a count, or whose effect on the readings is the same as
    /// another's (their Jacobian columns parallel).
    pub fn check_identifiable(&self, theta: &[f64]) -> Result<(), FitError> {
        let n = theta.len();
        let jac = self.jacobian(theta);
        let m = self.points.len();
        let jac = &jac;
        let column = |k: usize| (0..m).map(move |i| jac[i * n + k]);
        for (k, &p) in self.free.iter().enumerate() {
            let size = (theta[k].abs()).max(p.typical() / self.scale[k]);
            let moved = column(k).map(f64::abs).fold(0.0, f64::max) * size;
            if moved < 0.1 {
                return Err(FitError::NotIdentifiable {
                    parameter: p.name().into(),
                    reason: format!(
                        "changing it by {:.3e} moves no reading by more than {moved:.3} counts \
                         (its Jacobian column is near zero): the grid does not reach where it \
                         matters, or its effect is below the readings' resolution",
                        size * self.scale[k]
                    ),
                });
            }
        }
        for a in 0..n {
            for b in a + 1..n {
                let (mut ab, mut aa, mut bb) = (0.0, 0.0, 0.0);
                for (ja, jb) in column(a).zip(column(b)) {
                    ab += ja * jb;
                    aa += ja * ja;
                    bb += jb * jb;
                }
                let cos = ab / (aa * bb).sqrt();
                if cos.abs() > 0.9995 {
                    return Err(FitError::NotIdentifiable {
                        parameter: self.free[b].name().into(),
                        reason: format!(
                            "its effect on the readings is {:.5} parallel to {}'s (their Jacobian \
                             columns): the scan sees only a combination of the two{}; free only one",
                            cos.abs(),
                            self.free[a].name(),
                            collinear_why(self.free[a], self.free[b]),
                        ),
                    });
                }
            }
        }
        Ok(())
    }

    /// The fit at the solver's optimum `theta`: the plume, each
    /// parameter's sd (s^2 (J^T J)^-1), the residuals; refuses a parameter
    /// whose sd exceeds both its value and its typical size, or two whose
    /// estimates are correlated beyond 0.999.
    pub fn result(&self, theta: &[f64]) -> Result<PlumeFit, FitError> {
        self.check_identifiable(theta)?;
        let (n, m) = (theta.len(), self.points.len());
        let r = self.residuals(theta);
        let rss: f64 = r.iter().map(|v| v * v).sum();
        let s2 = rss / (m - n) as f64;
        let jac = nalgebra::DMatrix::from_row_slice(m, n, &self.jacobian(theta));
        let jtj = jac.transpose() * &jac;
        let inverse = jtj
            .clone()
            .try_inverse()
            .ok_or_else(|| FitError::NotIdentifiable {
                parameter: self
                    .free
                    .iter()
                    .map(|p| p.name())
                    .collect::<Vec<_>>()
                    .join(", "),
                reason: "J^T J at the optimum is singular".into(),
            })?;
        // The sandwich (White's HC1): a point's residual stands for its own
        // variance. A scan's in-plume points scatter far more than its
        // fresh-air ones (a 20 s mean of an intermittent plume against the
        // board's noise alone), and the in-plume ones carry what the
        // parameters are told by: the pooled s^2 (J^T J)^-1 would be too
        // small by half there.
        let mut meat = nalgebra::DMatrix::<f64>::zeros(n, n);
        for (i, ri) in r.iter().enumerate() {
            let row = jac.row(i);
            meat += row.transpose() * row * (ri * ri);
        }
        let sandwich = &inverse * meat * &inverse * (m as f64 / (m - n) as f64);
        let mut covariance = vec![0.0; n * n];
        for a in 0..n {
            for b in 0..n {
                covariance[a * n + b] = sandwich[(a, b)] * self.scale[a] * self.scale[b];
            }
        }
        let (plume, baseline) = self.model(theta);
        let sd = |k: usize| covariance[k * n + k].max(0.0).sqrt();
        for (k, &p) in self.free.iter().enumerate() {
            let value = self.value_of(&plume, baseline, p);
            if sd(k) > value.abs().max(p.typical()) {
                return Err(FitError::NotIdentifiable {
                    parameter: p.name().into(),
                    reason: format!(
                        "its sd at the optimum, {:.3e}, exceeds both its value {value:.3e} and \
                         its typical size {:.3e}: the scan is too coarse or too short to tell it",
                        sd(k),
                        p.typical()
                    ),
                });
            }
            for b in k + 1..n {
                let rho = covariance[k * n + b] / (sd(k) * sd(b));
                if rho.abs() > 0.999 {
                    return Err(FitError::NotIdentifiable {
                        parameter: self.free[b].name().into(),
                        reason: format!(
                            "its estimate is correlated {rho:.4} with {}'s: the scan tells only a \
                             combination of the two{}; free only one",
                            p.name(),
                            collinear_why(p, self.free[b])
                        ),
                    });
                }
            }
        }
        let parameters = FitParameter::ALL
            .iter()
            .map(|&p| FittedValue {
                name: p.name(),
                value: self.value_of(&plume, baseline, p),
                sd: self.free.iter().position(|&f| f == p).map(sd),
            })
            .collect();
        Ok(PlumeFit {
            plume: PlumeConfig::Filament {
                rate_hz: plume.rate_hz,
                initial_width_m: plume.initial_width_m,
                sigma_p_m_s: plume.sigma_p_m_s.abs(),
                gamma_m2_s: plume.gamma_m2_s,
                particles: plume.particles,
                drift_per_m: plume.drift_per_m - self.wind_drift_per_m.unwrap_or(0.0),
            },
            wind_drift_per_m: self.wind_drift_per_m,
            mean: plume,
            parameters,
            wind_speed: FittedValue {
                name: "wind_speed_m_s",
                value: self.wind_speed.0,
                sd: self.wind_speed.1,
            },
            residual_sd: s2.sqrt(),
            residuals: self
                .points
                .iter()
                .zip(&r)
                .map(|(p, r)| FitResidual {
                    x_m: p[0],
                    y_m: p[1],
                    measured: p[2],
                    fitted: p[2] + r,
                })
                .collect(),
            odor_height_m: self.odor_height_m,
            wind_height_m: self.wind_height_m,
            probe: self.probe.clone(),
            warnings: self.warnings.clone(),
            free: self.free.clone(),
            covariance,
        })
    }
}

/// The height of `heights` nearest `z` (`z` itself for none).
fn nearest(heights: &[f64], z: f64) -> f64 {
    heights
        .iter()
        .copied()
        .min_by(|a, b| (a - z).abs().total_cmp(&(b - z).abs()))
        .unwrap_or(z)
}

/// Why two parameters act alike, where the model says.
fn collinear_why(a: FitParameter, b: FitParameter) -> &'static str {
    use FitParameter::{Gamma, SigmaP};
    match (a.min(b), a.max(b)) {
        (SigmaP, Gamma) => {
            " (both widen the mean plume linearly with the time downwind, by gamma / 2 + \
             sigma_p^2 dt: only that sum shows in a time-averaged scan)"
        }
        _ => "",
    }
}

/// The wind's drift across per metre along: the mean tangent of the
/// scan's direction points at height `z`.
fn wind_drift(scan: &Scan, z: Option<f64>) -> Option<f64> {
    let tangents: Vec<f64> = scan
        .layer(ScanQuantity::WindDirection, z?)
        .into_iter()
        .map(|p| p.value.tan())
        .collect();
    (!tangents.is_empty()).then(|| tangents.iter().sum::<f64>() / tangents.len() as f64)
}

/// The wind's speed: the anemometer points' mean at height `z` and the sd
/// of that mean, or the metadata's without an sd.
fn wind_speed(scan: &Scan, z: Option<f64>) -> Option<(f64, Option<f64>)> {
    let speeds: Vec<f64> = z
        .map(|z| scan.layer(ScanQuantity::WindSpeed, z))
        .unwrap_or_default()
        .into_iter()
        .map(|p| p.value)
        .collect();
    if speeds.is_empty() {
        return scan.metadata.wind_speed_m_s.map(|u| (u, None));
    }
    let n = speeds.len() as f64;
    let mean = speeds.iter().sum::<f64>() / n;
    let var = speeds.iter().map(|s| (s - mean).powi(2)).sum::<f64>() / (n - 1.0).max(1.0);
    Some((mean, (speeds.len() > 1).then(|| (var / n).sqrt())))
}

impl PlumeFit {
    /// A fitted parameter's value and sd (`None` for a name not fitted).
    pub fn parameter(&self, name: &str) -> Option<FittedValue> {
        self.parameters.iter().find(|p| p.name == name).copied()
    }

    /// The plume's width `downwind_m` from the source, the thesis's w: the
    /// band where the fitted mean concentration is above the robots'
    /// default "in plume" concentration, where a robot in the fitted plume
    /// reads 100 counts over its baseline ([`MeanPlume::width_m`]), with
    /// its sd from the fit's covariance and the wind speed's sd.
    pub fn width_m(&self, downwind_m: f64) -> FittedValue {
        self.derived("width_m", |m| {
            m.width_m(downwind_m, FilamentPlume::DEFAULT_THRESHOLD)
        })
    }

    /// The fitted filaments' spread `downwind_m` from the source, 4 sd of
    /// their centres ([`MeanPlume::filament_spread_m`]), with its sd.
    pub fn filament_spread_m(&self, downwind_m: f64) -> FittedValue {
        self.derived("filament_spread_m", |m| m.filament_spread_m(downwind_m))
    }

    /// A quantity of the fitted mean plume and its sd by the delta method
    /// (through the fit's covariance and the wind speed's sd).
    fn derived(&self, name: &'static str, f: impl Fn(&MeanPlume) -> f64) -> FittedValue {
        let value = f(&self.mean);
        let n = self.free.len();
        let mut gradient = vec![0.0; n];
        for (k, &p) in self.free.iter().enumerate() {
            let mut shifted = self.mean;
            let h = 1e-6 * p.typical();
            match p {
                FitParameter::SigmaP => shifted.sigma_p_m_s += h,
                FitParameter::Gamma => shifted.gamma_m2_s += h,
                FitParameter::InitialWidth => shifted.initial_width_m += h,
                FitParameter::Drift => shifted.drift_per_m += h,
                FitParameter::Particles => shifted.particles += h,
                FitParameter::Baseline => {}
            }
            gradient[k] = (f(&shifted) - value) / h;
        }
        let mut var = 0.0;
        for a in 0..n {
            for b in 0..n {
                var += gradient[a] * self.covariance[a * n + b] * gradient[b];
            }
        }
        if let Some(sd_u) = self.wind_speed.sd {
            let mut faster = self.mean;
            let h = 1e-6 * faster.wind_speed_m_s;
            faster.wind_speed_m_s += h;
            var += ((f(&faster) - value) / h * sd_u).powi(2);
        }
        FittedValue {
            name,
            value,
            sd: Some(var.sqrt()),
        }
    }

    /// The residual map as CSV: `x_m,y_m,measured,fitted,residual`, one
    /// odor point a line.
    pub fn residuals_csv(&self) -> String {
        let mut out = String::from("x_m,y_m,measured,fitted,residual\n");
        for r in &self.residuals {
            out.push_str(&format!(
                "{},{},{},{},{}\n",
                r.x_m,
                r.y_m,
                r.measured,
                r.fitted,
                r.fitted - r.measured
            ));
        }
        out
    }
}
