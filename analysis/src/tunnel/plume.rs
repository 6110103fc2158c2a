//! The plume from an odor scan: a Gaussian section fitted across the wind
//! at each downwind row, then its centre line (the slope is the sideways
//! drift, 2.1.7's 5 cm/m) and its width along the tunnel.

use std::collections::BTreeMap;

use datasets::{Scan, ScanPoint, ScanQuantity};
use serde::Serialize;

use super::line::LineFit;
use super::lm;
use super::profile::{CrossWindProblem, AMPLITUDE, BASELINE, CENTRE, SIGMA};
use super::WorkingArea;

/// A plume's spread: this many standard deviations of its cross-wind
/// section, the band holding about 95 % of the odor. Not the thesis's
/// width (Table 3.2's w, 35 cm at 14 m: the band a robot reads as in the
/// plume, above its threshold; [`SectionFit::width_m`]): the mean
/// concentration's section is wider than that band, about 46 cm at 14 m
/// in the shipped plume.
pub const SPREAD_IN_SD: f64 = 4.0;

/// Readings further apart than this many section sds cannot resolve the
/// section's shape (two readings across its core).
const RESOLVABLE_SPACING_IN_SD: f64 = 2.5;

/// A row has a plume where the fitted peak is this many of its sds above
/// the baseline: the fit places the peak freely, so noise alone gives a
/// two- or three-sd "peak" somewhere in many rows of a large scan.
const DETECTION_IN_SD: f64 = 5.0;

/// The Gaussian section fitted to one downwind row, each parameter with
/// its sd (from the fit's covariance, scaled by its residuals).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SectionFit {
    /// The reading outside the plume (the fresh-air baseline), counts.
    pub baseline: f64,
    /// Its sd.
    pub baseline_sd: f64,
    /// The peak above the baseline, counts.
    pub amplitude: f64,
    /// Its sd.
    pub amplitude_sd: f64,
    /// The centre line's y at this row, metres.
    pub centre_y_m: f64,
    /// Its sd.
    pub centre_sd_m: f64,
    /// The section's standard deviation across the wind, metres.
    pub sigma_m: f64,
    /// Its sd.
    pub sigma_sd_m: f64,
    /// The spread, [`SPREAD_IN_SD`] x sigma.
    pub spread_m: f64,
    /// Its sd.
    pub spread_sd_m: f64,
    /// The plume's width as the thesis gives it (Table 3.2's w, "measured
    /// in cross-wind direction" on the thresholded signal, Figure 3.10:
    /// the band a robot takes as in the plume): where the fitted section is
    /// above baseline + the threshold's delta, metres; `None` without a
    /// delta, 0 where the peak stays below it.
    pub width_m: Option<f64>,
    /// Its sd (from the amplitude's and sigma's covariance).
    pub width_sd_m: Option<f64>,
    /// Root mean square of the readings' residuals, counts.
    pub residual_rms: f64,
    /// Readings minus parameters.
    pub dof: usize,
}

/// One downwind row of the odor grid and what it gave.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CrossSection {
    /// Along the tunnel, metres.
    pub x_m: f64,
    /// Downwind of the source (x - the source's x), where the scan names it.
    pub downwind_m: Option<f64>,
    /// Readings across.
    pub readings: usize,
    /// The fitted section; `None` where the row does not give one.
    pub fit: Option<SectionFit>,
    /// Why not.
    pub unavailable: Option<String>,
}

/// The plume at one height of an odor scan.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlumeEstimate {
    /// The height, metres.
    pub z_m: f64,
    /// The x the lines are referred to: the source's, else the first row's.
    pub reference_x_m: f64,
    /// Every downwind row, upwind first.
    pub sections: Vec<CrossSection>,
    /// The centre's y against x through the fitted rows (weighted by their
    /// centres' sds): `slope` is the sideways drift, metres per metre.
    pub centre_line: Option<LineFit>,
    /// The spread against x through the fitted rows.
    pub spread_line: Option<LineFit>,
    /// Why a line is missing (fewer than two fitted rows).
    pub unavailable: Option<String>,
}

impl PlumeEstimate {
    /// The sideways drift, metres per metre downwind, and its sd.
    pub fn drift_per_m(&self) -> Option<(f64, f64)> {
        self.centre_line.map(|l| (l.slope, l.slope_sd))
    }

    /// The spread at `x_m` from the spread line, and its sd.
    pub fn spread_at(&self, x_m: f64) -> Option<(f64, f64)> {
        self.spread_line.map(|l| l.at(x_m))
    }
}

/// How the plume is estimated.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PlumeOptions {
    /// The threshold's margin over the baseline, counts, for
    /// [`SectionFit::width_m`] (the thesis's 100; `None`: not
    /// computed, say for a scan of relative levels as Figure 3.20's).
    pub threshold_delta: Option<f64>,
    /// Only the readings inside it (the whole scan without one).
    pub area: Option<WorkingArea>,
}

impl Default for PlumeOptions {
    fn default() -> Self {
        PlumeOptions {
            threshold_delta: Some(datasets::ThresholdRule::THESIS_DELTA),
            area: None,
        }
    }
}

/// The plume at each height of the scan's odor points.
pub fn plume_estimates(scan: &Scan, options: &PlumeOptions) -> Vec<PlumeEstimate> {
    scan.heights(ScanQuantity::Odor)
        .into_iter()
        .map(|z| {
            let layer: Vec<&ScanPoint> = scan
                .layer(ScanQuantity::Odor, z)
                .into_iter()
                .filter(|p| options.area.is_none_or(|a| a.contains(p.x_m, p.y_m)))
                .collect();
            estimate_layer(z, &layer, scan.metadata.source.map(|s| s.x_m), options)
        })
        .collect()
}

fn estimate_layer(
    z_m: f64,
    layer: &[&ScanPoint],
    source_x: Option<f64>,
    options: &PlumeOptions,
) -> PlumeEstimate {
    let mut rows: BTreeMap<i64, Vec<&ScanPoint>> = BTreeMap::new();
    for p in layer {
        rows.entry((p.x_m * 1e6).round() as i64)
            .or_default()
            .push(p);
    }
    let sections: Vec<CrossSection> = rows
        .into_values()
        .map(|mut row| {
            row.sort_by(|a, b| a.y_m.total_cmp(&b.y_m));
            let x_m = row[0].x_m;
            let (fit, unavailable) = match fit_section(&row, options.threshold_delta) {
                Ok(fit) => (Some(fit), None),
                Err(reason) => (None, Some(reason)),
            };
            CrossSection {
                x_m,
                downwind_m: source_x.map(|s| x_m - s),
                readings: row.len(),
                fit,
                unavailable,
            }
        })
        .collect();
    let reference_x_m = source_x
        .or_else(|| sections.first().map(|s| s.x_m))
        .unwrap_or(0.0);
    let fitted: Vec<(f64, &SectionFit)> = sections
        .iter()
        .filter_map(|s| Some((s.x_m, s.fit.as_ref()?)))
        .collect();
    let line = |value: fn(&SectionFit) -> (f64, f64)| {
        let points: Vec<(f64, f64, f64)> = fitted
            .iter()
            .map(|(x, f)| {
                let (v, sd) = value(f);
                (*x, v, sd)
            })
            .collect();
        LineFit::fit(&points, reference_x_m)
    };
    let centre_line = line(|f| (f.centre_y_m, f.centre_sd_m));
    let spread_line = line(|f| (f.spread_m, f.spread_sd_m));
    let unavailable = centre_line.is_none().then(|| {
        format!(
            "{} of {} downwind rows gave a plume section: the centre line and the drift need two",
            fitted.len(),
            sections.len()
        )
    });
    PlumeEstimate {
        z_m,
        reference_x_m,
        sections,
        centre_line,
        spread_line,
        unavailable,
    }
}

/// The Gaussian section of one row (sorted by y), or why there is none.
fn fit_section(row: &[&ScanPoint], threshold_delta: Option<f64>) -> Result<SectionFit, String> {
    let weighted = row
        .iter()
        .all(|p| p.sd.is_some_and(|sd| sd > 0.0) && p.n.is_some());
    let problem = CrossWindProblem {
        ys: row.iter().map(|p| p.y_m).collect(),
        values: row.iter().map(|p| p.value).collect(),
        root_weights: row
            .iter()
            .map(|p| match (weighted, p.sd, p.n) {
                (true, Some(sd), Some(n)) => f64::from(n).sqrt() / sd,
                _ => 1.0,
            })
            .collect(),
    };
    let solution = lm::solve(&problem)?;
    let (p, c) = (solution.p, solution.covariance);
    let sd = |k: usize| c[k][k].max(0.0).sqrt();
    let (lo, hi) = (problem.ys[0], problem.ys[problem.ys.len() - 1]);
    let spacing = (hi - lo) / (problem.ys.len() - 1) as f64;
    let (amplitude, sigma, centre) = (p[AMPLITUDE], p[SIGMA], p[CENTRE]);
    if !(amplitude > DETECTION_IN_SD * sd(AMPLITUDE)) {
        return Err(format!(
            "no plume: the peak {amplitude:.3} is not above {DETECTION_IN_SD} times its sd {:.3}",
            sd(AMPLITUDE)
        ));
    }
    if !(lo..=hi).contains(&centre) || sigma > hi - lo {
        return Err(format!(
            "no plume inside the row: centre y = {centre:.3} m, sd {sigma:.3} m, readings from {lo} to {hi} m"
        ));
    }
    if spacing > RESOLVABLE_SPACING_IN_SD * sigma {
        return Err(format!(
            "too coarse: readings {:.0} cm apart cannot resolve a section of sd {:.1} cm",
            spacing * 100.0,
            sigma * 100.0
        ));
    }
    let threshold = threshold_delta.map(|delta| thresholded_width(amplitude, sigma, delta, &c));
    Ok(SectionFit {
        baseline: p[BASELINE],
        baseline_sd: sd(BASELINE),
        amplitude,
        amplitude_sd: sd(AMPLITUDE),
        centre_y_m: centre,
        centre_sd_m: sd(CENTRE),
        sigma_m: sigma,
        sigma_sd_m: sd(SIGMA),
        spread_m: SPREAD_IN_SD * sigma,
        spread_sd_m: SPREAD_IN_SD * sd(SIGMA),
        width_m: threshold.map(|t| t.0),
        width_sd_m: threshold.map(|t| t.1),
        residual_rms: solution.rms,
        dof: solution.dof,
    })
}

/// The width where `A exp(-d^2 / (2 s^2))` exceeds `delta`,
/// 2 s sqrt(2 ln(A / delta)), and its sd by the gradient through the
/// covariance of A and s.
fn thresholded_width(a: f64, s: f64, delta: f64, c: &[[f64; 4]; 4]) -> (f64, f64) {
    if !(a > delta) || !(delta > 0.0) {
        return (0.0, 0.0);
    }
    let root = (2.0 * (a / delta).ln()).sqrt();
    let width = 2.0 * s * root;
    let d_a = 2.0 * s / (a * root);
    let d_s = 2.0 * root;
    let var = d_a * d_a * c[AMPLITUDE][AMPLITUDE]
        + d_s * d_s * c[SIGMA][SIGMA]
        + 2.0 * d_a * d_s * c[AMPLITUDE][SIGMA];
    (width, var.max(0.0).sqrt())
}
