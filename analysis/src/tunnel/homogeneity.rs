//! How homogeneous the wind is over the working area (2.1.7: within 0.2
//! m/s between the fastest and the slowest point).

use datasets::{Scan, ScanQuantity};
use serde::Serialize;

use super::WorkingArea;

/// The wind speeds of one height over the working area.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WindHomogeneity {
    /// The height, metres.
    pub z_m: f64,
    /// Points inside the working area.
    pub points: usize,
    /// Their mean speed, m/s.
    pub mean_m_s: f64,
    /// The mean's standard error, sd / sqrt(points).
    pub mean_sd_m_s: f64,
    /// The speeds' standard deviation across the points, m/s.
    pub sd_m_s: f64,
    /// The sd's standard error, sd / sqrt(2 (points - 1)) (normal speeds).
    pub sd_sd_m_s: f64,
    /// The slowest point's speed.
    pub min_m_s: f64,
    /// The fastest point's speed.
    pub max_m_s: f64,
    /// max - min: the thesis's homogeneity figure.
    pub range_m_s: f64,
    /// The range's sd from the two extreme points' own standard errors
    /// (their sd / sqrt(n)), where the scan gives them.
    pub range_sd_m_s: Option<f64>,
}

/// The homogeneity of the scan's wind speed at each height it has, over
/// `area` (the whole scan without one); none without wind-speed points.
pub fn wind_homogeneity(scan: &Scan, area: Option<WorkingArea>) -> Vec<WindHomogeneity> {
    let mut out = Vec::new();
    for z in scan.heights(ScanQuantity::WindSpeed) {
        let points: Vec<_> = scan
            .layer(ScanQuantity::WindSpeed, z)
            .into_iter()
            .filter(|p| area.is_none_or(|a| a.contains(p.x_m, p.y_m)))
            .collect();
        if points.is_empty() {
            continue;
        }
        let n = points.len() as f64;
        let mean = points.iter().map(|p| p.value).sum::<f64>() / n;
        let sd = if points.len() > 1 {
            (points.iter().map(|p| (p.value - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt()
        } else {
            0.0
        };
        let by_value =
            |a: &&&datasets::ScanPoint, b: &&&datasets::ScanPoint| a.value.total_cmp(&b.value);
        let (lo, hi) = (
            points.iter().min_by(by_value).copied(),
            points.iter().max_by(by_value).copied(),
        );
        let (Some(lo), Some(hi)) = (lo, hi) else {
            continue;
        };
        let standard_error = |p: &datasets::ScanPoint| Some(p.sd? / f64::from(p.n?).sqrt());
        out.push(WindHomogeneity {
            z_m: z,
            points: points.len(),
            mean_m_s: mean,
            mean_sd_m_s: sd / n.sqrt(),
            sd_m_s: sd,
            sd_sd_m_s: if points.len() > 1 {
                sd / (2.0 * (n - 1.0)).sqrt()
            } else {
                0.0
            },
            min_m_s: lo.value,
            max_m_s: hi.value,
            range_m_s: hi.value - lo.value,
            range_sd_m_s: standard_error(lo)
                .zip(standard_error(hi))
                .map(|(a, b)| a.hypot(b)),
        });
    }
    out
}
