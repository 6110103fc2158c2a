//! The report's figures, one function per figure family, each drawn by
//! `charts` from the [`Analysis`] in memory (no samples are read here: the
//! trajectories come from [`Analysis::trajectories`]), each written as SVG
//! and PNG with the CSV of the data it was drawn from.

use std::path::{Path, PathBuf};

use charts::{BarChart, BoxPlot, Figure, Histogram, HistogramChart};

use crate::{Analysis, AnalysisError, ConfigurationStatistics};

/// Draws every figure into `dir` (SVG, PNG and its data's CSV each);
/// returns the files in the order the report shows them.
pub(super) fn draw_figures(analysis: &Analysis, dir: &Path) -> Result<Vec<PathBuf>, AnalysisError> {
    let order: Vec<&ConfigurationStatistics> = analysis
        .figure_order()
        .into_iter()
        .map(|n| {
            analysis
                .configurations
                .iter()
                .find(|c| c.configuration == n)
                .expect("listed")
        })
        .collect();
    let mut files = Vec::new();
    files.extend(distance_overhead_bars(analysis, &order, dir)?);
    files.extend(success_rate_bars(analysis.level, &order, dir)?);
    files.extend(distance_overhead_boxes(analysis, &order, dir)?);
    files.extend(team_histograms(analysis, dir)?);
    files.extend(super::theory::theory_figures(analysis, dir)?);
    files.extend(super::teams::robot_places(analysis, dir)?);
    files.extend(trajectories(analysis, dir)?);
    files.extend(super::sweep::sweep_figures(analysis, dir)?);
    files.extend(super::categories::category_figures(analysis, dir)?);
    files.extend(super::team_arrows::team_arrows(analysis, dir)?);
    Ok(files)
}

/// The successful runs' distance overheads of configuration `c` (what its
/// bar's mean and box are made of).
fn successful_overheads(analysis: &Analysis, c: &ConfigurationStatistics) -> Vec<f64> {
    analysis
        .run_metrics
        .iter()
        .filter(|r| r.group == c.configuration && r.success)
        .filter_map(|r| r.distance_overhead)
        .collect()
}

/// The thesis's Figure 3.4: the mean distance overhead with its t interval
/// ("for normal data") per configuration that has one, each successful
/// run's value a dot over its bar (as Figures 4.26-4.30 draw them); a
/// configuration without an interval (a single run) has no whisker.
fn distance_overhead_bars(
    analysis: &Analysis,
    order: &[&ConfigurationStatistics],
    dir: &Path,
) -> Result<Vec<PathBuf>, AnalysisError> {
    let level = analysis.level;
    let t_of = |c: &ConfigurationStatistics| {
        c.distance_overhead_ci
            .iter()
            .find(|i| i.method == "t")
            .map(|i| (i.lower, i.upper))
            .unwrap_or((f64::NAN, f64::NAN))
    };
    let with_do: Vec<&ConfigurationStatistics> = order
        .iter()
        .copied()
        .filter(|c| c.distance_overhead_mean.is_some())
        .collect();
    if with_do.is_empty() {
        return Ok(Vec::new());
    }
    let dots: Vec<Vec<f64>> = with_do
        .iter()
        .map(|c| successful_overheads(analysis, c))
        .collect();
    Ok(BarChart {
        title: format!(
            "distance overhead (mean, {:.0} % t interval; dots: successful runs)",
            level * 100.0
        ),
        y_label: "d_o = d_t / d_u".into(),
        bars: with_do
            .iter()
            .map(|c| (c.configuration.clone(), c.distance_overhead_mean.unwrap()))
            .collect(),
        whiskers: with_do.iter().map(|c| t_of(c)).collect(),
        // d_o = 1 is the straight path: the scale starts there.
        y_range: Some(overhead_axis(
            with_do
                .iter()
                .map(|c| {
                    let (lo, hi) = t_of(c);
                    (c.distance_overhead_mean.unwrap_or(1.0), lo, hi)
                })
                .chain(dots.iter().flatten().map(|&v| (v, v, v))),
        )),
        dots,
    }
    .write(&dir.join("distance-overhead"))?)
}

/// The success rate per configuration with its Wilson interval.
fn success_rate_bars(
    level: f64,
    order: &[&ConfigurationStatistics],
    dir: &Path,
) -> Result<Vec<PathBuf>, AnalysisError> {
    Ok(BarChart {
        title: format!("success rate (Wilson {:.0} % interval)", level * 100.0),
        y_label: "success rate".into(),
        bars: order
            .iter()
            .map(|c| (c.configuration.clone(), c.success_rate))
            .collect(),
        whiskers: order
            .iter()
            .map(|c| {
                c.success_rate_ci
                    .as_ref()
                    .map(|i| (i.lower, i.upper))
                    .unwrap_or((f64::NAN, f64::NAN))
            })
            .collect(),
        dots: Vec::new(),
        y_range: Some((0.0, 1.0)),
    }
    .write(&dir.join("success-rate"))?)
}

/// Tukey box plots of the successful runs' distance overheads per
/// configuration (from the per-run metrics).
fn distance_overhead_boxes(
    analysis: &Analysis,
    order: &[&ConfigurationStatistics],
    dir: &Path,
) -> Result<Vec<PathBuf>, AnalysisError> {
    let groups: Vec<(String, Option<charts::BoxSummary>)> = order
        .iter()
        .map(|c| {
            let overheads = successful_overheads(analysis, c);
            (c.configuration.clone(), crate::stats::tukey_box(&overheads))
        })
        .collect();
    if groups.iter().all(|g| g.1.is_none()) {
        return Ok(Vec::new());
    }
    Ok(BoxPlot {
        title: "distance overhead of successful runs (Tukey box plots)".into(),
        y_label: "distance overhead".into(),
        groups,
        y_floor: Some(1.0),
    }
    .write(&dir.join("distance-overhead-boxes"))?)
}

/// Histograms of Q_N, one per team size, of the first configuration with
/// team expectations, on one set of bins so that the densities compare.
fn team_histograms(analysis: &Analysis, dir: &Path) -> Result<Vec<PathBuf>, AnalysisError> {
    let Some(c) = analysis
        .configurations
        .iter()
        .find(|c| c.teams.iter().any(|t| !t.values.is_empty()))
    else {
        return Ok(Vec::new());
    };
    let shown: Vec<&crate::TeamExpectation> =
        c.teams.iter().filter(|t| !t.values.is_empty()).collect();
    let lo = shown
        .iter()
        .map(|t| t.values[0])
        .fold(f64::INFINITY, f64::min);
    let hi = shown
        .iter()
        .map(|t| t.values[t.values.len() - 1])
        .fold(f64::NEG_INFINITY, f64::max)
        .max(lo + 1e-9);
    let series: Vec<(String, Vec<(f64, f64, f64)>)> = shown
        .iter()
        .map(|t| {
            let h = Histogram::new(&t.values, lo, hi, 24);
            (
                format!("Q_{} (mean {:.3})", t.team_size, t.mean.unwrap_or(f64::NAN)),
                h.bins()
                    .map(|(a, b, n)| (a, b, n as f64 / (t.samples as f64 * h.width)))
                    .collect(),
            )
        })
        .collect();
    Ok(HistogramChart {
        title: format!("{}: expected team distance overhead Q_N", c.configuration),
        x_label: "distance overhead of the first robot to arrive".into(),
        y_label: "density (failures left out)".into(),
        series,
        x_floor: Some(1.0),
    }
    .write(&dir.join("teams"))?)
}

/// The chosen runs' trajectories shaded by odor, with their colour bar.
fn trajectories(analysis: &Analysis, dir: &Path) -> Result<Vec<PathBuf>, AnalysisError> {
    let Some(shown) = &analysis.trajectories else {
        return Ok(Vec::new());
    };
    Ok(shown.chart().write(&dir.join("trajectories"))?)
}

/// A distance-overhead axis from 1 (or below, if a value is) to a little
/// above the largest mean or interval end.
fn overhead_axis(values: impl Iterator<Item = (f64, f64, f64)>) -> (f64, f64) {
    let (lo, hi) = values
        .flat_map(|(m, a, b)| [m, a, b])
        .filter(|v| v.is_finite())
        .fold((1.0f64, 1.0f64), |(lo, hi), v| (lo.min(v), hi.max(v)));
    let top = hi + 0.1 * (hi - lo).max(0.05);
    (
        if lo < 1.0 {
            lo - 0.05 * (top - lo)
        } else {
            1.0
        },
        top,
    )
}
