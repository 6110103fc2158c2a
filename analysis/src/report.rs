//! Writing an analysis: CSV and JSON of every table, the figures, and a
//! self-contained HTML report (inline SVG, the tables, each interval's
//! method stated).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use charts::{BarChart, BoxPlot, Figure, Histogram, HistogramChart, TrajectoryChart};

use crate::table::{Cell, Table};
use crate::{Analysis, AnalysisError};

fn write(path: &Path, text: &str) -> Result<(), AnalysisError> {
    std::fs::write(path, text).map_err(|source| AnalysisError::Write {
        path: path.to_path_buf(),
        source,
    })
}

/// Writes `OUT/{runs.csv, runs.parquet, configurations.csv,
/// configurations.parquet, comparisons.csv, teams.csv, analysis.json,
/// figures/*, report.html}`; returns the files.
pub fn write_report(analysis: &Analysis, out: &Path) -> Result<Vec<PathBuf>, AnalysisError> {
    let figures_dir = out.join("figures");
    std::fs::create_dir_all(&figures_dir).map_err(|source| AnalysisError::Write {
        path: figures_dir.clone(),
        source,
    })?;
    let mut files = Vec::new();

    files.extend(runs_table(analysis).write(out, "runs")?);

    files.extend(configurations_table(analysis).write(out, "configurations")?);

    let mut comparisons = Table::new(&[
        "a",
        "b",
        "mean_difference",
        "ci_lower",
        "ci_upper",
        "differs",
    ]);
    for c in &analysis.comparisons {
        comparisons.push(vec![
            Cell::Text(c.a.clone()),
            Cell::Text(c.b.clone()),
            Cell::Number(Some(c.mean_difference)),
            Cell::Number(Some(c.difference_ci.lower)),
            Cell::Number(Some(c.difference_ci.upper)),
            Cell::Flag(c.differs),
        ]);
    }
    files.push(comparisons.write_csv(out, "comparisons")?);

    let mut teams = Table::new(&[
        "configuration",
        "team_size",
        "expected_success",
        "monte_carlo_success",
        "mean_distance_overhead",
        "samples",
    ]);
    for c in &analysis.configurations {
        for t in &c.teams {
            teams.push(vec![
                Cell::Text(c.configuration.clone()),
                Cell::Count(Some(u64::from(t.team_size))),
                Cell::Number(Some(t.expected_success)),
                Cell::Number(Some(t.monte_carlo_success)),
                Cell::Number(t.mean),
                Cell::Count(Some(t.samples as u64)),
            ]);
        }
    }
    files.push(teams.write_csv(out, "teams")?);

    let path = out.join("analysis.json");
    write(
        &path,
        &serde_json::to_string_pretty(&serde_json::json!({
            "summary": analysis,
            "runs": analysis.run_metrics,
        }))
        .expect("analysis is JSON"),
    )?;
    files.push(path);

    let figures = draw_figures(analysis, &figures_dir)?;
    let html = html_report(analysis, &figures)?;
    let path = out.join("report.html");
    write(&path, &html)?;
    files.extend(figures);
    files.push(path);
    Ok(files)
}

/// `runs.csv`: one row per run, the metrics frame's columns.
pub(crate) fn runs_table(analysis: &Analysis) -> Table {
    let mut runs = Table::new(&crate::metrics::RUN_METRIC_COLUMNS);
    for r in &analysis.run_metrics {
        runs.push(vec![
            Cell::Text(r.run_id.clone()),
            Cell::Text(r.configuration.clone()),
            Cell::Text(r.group.clone()),
            Cell::Flag(r.success),
            Cell::Count(r.robot.map(u64::from)),
            Cell::Number(r.travelled_distance_m),
            Cell::Number(r.upwind_distance_m),
            Cell::Number(r.distance_overhead),
            Cell::Number(r.time_to_target_s),
            Cell::Number(r.ratio_in_plume),
            Cell::Number(r.upwind_speed_m_s),
            Cell::Number(r.mean_speed_m_s),
            Cell::Text(r.problems.join("; ")),
        ]);
    }
    runs
}

/// `configurations.csv`: one row per configuration and interval (and per
/// requested interval that could not be computed, with why).
pub(crate) fn configurations_table(analysis: &Analysis) -> Table {
    let mut table = Table::new(&[
        "configuration",
        "runs",
        "successes",
        "success_rate",
        "success_wilson_lower",
        "success_wilson_upper",
        "success_cp_lower",
        "success_cp_upper",
        "distance_overhead_n",
        "distance_overhead_mean",
        "distance_overhead_sd",
        "ci_method",
        "ci_lower",
        "ci_upper",
        "travelled_distance_mean_m",
        "time_to_target_mean_s",
        "ratio_in_plume_mean",
        "upwind_speed_mean_m_s",
        "mean_speed_m_s",
        "ci_unavailable",
    ]);
    for c in &analysis.configurations {
        // One row per interval, and one per requested interval that could
        // not be computed (with why).
        let mut intervals: Vec<(&str, Option<f64>, Option<f64>, &str)> = c
            .distance_overhead_ci
            .iter()
            .map(|i| (i.method, Some(i.lower), Some(i.upper), ""))
            .collect();
        intervals.extend(
            c.distance_overhead_ci_unavailable
                .iter()
                .map(|u| (u.method, None, None, u.unavailable.as_str())),
        );
        if intervals.is_empty() {
            intervals.push(("", None, None, ""));
        }
        for (method, lower, upper, why) in intervals {
            table.push(vec![
                Cell::Text(c.configuration.clone()),
                Cell::Count(Some(c.runs as u64)),
                Cell::Count(Some(c.successes as u64)),
                Cell::Number(Some(c.success_rate)),
                Cell::Number(c.success_rate_ci.as_ref().map(|i| i.lower)),
                Cell::Number(c.success_rate_ci.as_ref().map(|i| i.upper)),
                Cell::Number(c.success_rate_ci_clopper_pearson.as_ref().map(|i| i.lower)),
                Cell::Number(c.success_rate_ci_clopper_pearson.as_ref().map(|i| i.upper)),
                Cell::Count(Some(c.distance_overhead_n as u64)),
                Cell::Number(c.distance_overhead_mean),
                Cell::Number(c.distance_overhead_sd),
                Cell::Text(method.into()),
                Cell::Number(lower),
                Cell::Number(upper),
                Cell::Number(c.travelled_distance_mean_m),
                Cell::Number(c.time_to_target_mean_s),
                Cell::Number(c.ratio_in_plume_mean),
                Cell::Number(c.upwind_speed_mean_m_s),
                Cell::Number(c.mean_speed_m_s),
                Cell::Text(why.into()),
            ]);
        }
    }
    table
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

fn numeric_order(names: &mut [String]) {
    if names.iter().all(|n| n.parse::<f64>().is_ok()) {
        names.sort_by(|a, b| {
            a.parse::<f64>()
                .unwrap()
                .total_cmp(&b.parse::<f64>().unwrap())
        });
    }
}

fn draw_figures(analysis: &Analysis, dir: &Path) -> Result<Vec<PathBuf>, AnalysisError> {
    let mut files = Vec::new();
    let mut order: Vec<String> = analysis
        .configurations
        .iter()
        .map(|c| c.configuration.clone())
        .collect();
    numeric_order(&mut order);
    let by_name = |n: &str| {
        analysis
            .configurations
            .iter()
            .find(|c| c.configuration == n)
            .expect("listed")
    };
    // The thesis's Figure 3.4: mean with the t interval ("for normal
    // data"); a configuration without one (a single run) has no whisker.
    let t_of = |c: &crate::ConfigurationSummary| {
        c.distance_overhead_ci
            .iter()
            .find(|i| i.method == "t")
            .map(|i| (i.lower, i.upper))
            .unwrap_or((f64::NAN, f64::NAN))
    };
    let with_do: Vec<&String> = order
        .iter()
        .filter(|n| by_name(n).distance_overhead_mean.is_some())
        .collect();
    if !with_do.is_empty() {
        files.extend(
            BarChart {
                title: format!(
                    "distance overhead (mean, {:.0} % t interval; successful runs)",
                    analysis.level * 100.0
                ),
                y_label: "distance overhead d_t / d_u".into(),
                bars: with_do
                    .iter()
                    .map(|n| ((*n).clone(), by_name(n).distance_overhead_mean.unwrap()))
                    .collect(),
                whiskers: with_do.iter().map(|n| t_of(by_name(n))).collect(),
                // d_o = 1 is the straight path: the scale starts there.
                y_range: Some(overhead_axis(with_do.iter().map(|n| {
                    let c = by_name(n);
                    let (lo, hi) = t_of(c);
                    (c.distance_overhead_mean.unwrap_or(1.0), lo, hi)
                }))),
            }
            .write(&dir.join("distance-overhead"))?,
        );
    }
    files.extend(
        BarChart {
            title: format!(
                "success rate (Wilson {:.0} % interval)",
                analysis.level * 100.0
            ),
            y_label: "success rate".into(),
            bars: order
                .iter()
                .map(|n| (n.clone(), by_name(n).success_rate))
                .collect(),
            whiskers: order
                .iter()
                .map(|n| {
                    by_name(n)
                        .success_rate_ci
                        .as_ref()
                        .map(|i| (i.lower, i.upper))
                        .unwrap_or((f64::NAN, f64::NAN))
                })
                .collect(),
            y_range: Some((0.0, 1.0)),
        }
        .write(&dir.join("success-rate"))?,
    );
    let groups: Vec<(String, Option<charts::BoxSummary>)> = order
        .iter()
        .map(|n| {
            let overheads: Vec<f64> = analysis
                .run_metrics
                .iter()
                .filter(|r| &r.group == n && r.success)
                .filter_map(|r| r.distance_overhead)
                .collect();
            (n.clone(), crate::stats::tukey_box(&overheads))
        })
        .collect();
    if groups.iter().any(|g| g.1.is_some()) {
        files.extend(
            BoxPlot {
                title: "distance overhead of successful runs (Tukey box plots)".into(),
                y_label: "distance overhead".into(),
                groups,
                y_floor: Some(1.0),
            }
            .write(&dir.join("distance-overhead-boxes"))?,
        );
    }
    // Q_N histograms of the first configuration with team expectations.
    if let Some(c) = analysis
        .configurations
        .iter()
        .find(|c| c.teams.iter().any(|t| !t.values.is_empty()))
    {
        // One set of bins for every team size, so that the densities compare.
        let shown: Vec<&crate::teams::TeamExpectation> =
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
        files.extend(
            HistogramChart {
                title: format!("{}: expected team distance overhead Q_N", c.configuration),
                x_label: "distance overhead of the first robot to arrive".into(),
                y_label: "density (failures left out)".into(),
                series,
                x_floor: Some(1.0),
            }
            .write(&dir.join("teams"))?,
        );
    }
    // Trajectories of up to 5 runs of the first configuration, shaded by
    // odor (their samples read again: the pipeline keeps none).
    if let Some(first) = order.first() {
        let picked: Vec<&crate::input::RunRecord> = analysis
            .records
            .iter()
            .filter(|r| &r.group == first)
            .take(5)
            .collect();
        if let Some(r0) = picked.first() {
            let samples = crate::input::read_runs_samples(&picked)?;
            let failed = |e: polars::prelude::PolarsError| {
                AnalysisError::Table(format!("trajectories: {e}"))
            };
            let columns = |frame: &polars::prelude::DataFrame,
                           names: [&str; 3]|
             -> Result<Vec<(String, f64, f64)>, AnalysisError> {
                let ids = frame
                    .column("run_id")
                    .and_then(|c| Ok(c.str()?.clone()))
                    .map_err(failed)?;
                let a = frame
                    .column(names[1])
                    .and_then(|c| Ok(c.f64()?.clone()))
                    .map_err(failed)?;
                let b = frame
                    .column(names[2])
                    .and_then(|c| Ok(c.f64()?.clone()))
                    .map_err(failed)?;
                Ok(ids
                    .iter()
                    .zip(a.iter())
                    .zip(b.iter())
                    .map(|((id, a), b)| {
                        (
                            id.unwrap_or("").to_string(),
                            a.unwrap_or(f64::NAN),
                            b.unwrap_or(f64::NAN),
                        )
                    })
                    .collect())
            };
            let odor = columns(&samples.odor, ["run_id", "t", "value"])?;
            let t = samples
                .poses
                .column("t")
                .and_then(|c| Ok(c.f64()?.clone()))
                .map_err(failed)?;
            let poses = columns(&samples.poses, ["run_id", "x", "y"])?;
            let max_odor = odor
                .iter()
                .map(|o| o.2)
                .filter(|v| v.is_finite())
                .fold(0.0f64, f64::max)
                .max(1e-300);
            let paths = picked
                .iter()
                .map(|r| {
                    let readings: Vec<(f64, f64)> = odor
                        .iter()
                        .filter(|o| o.0 == r.run_id)
                        .map(|o| (o.1, o.2))
                        .collect();
                    poses
                        .iter()
                        .zip(t.iter())
                        .filter(|(p, _)| p.0 == r.run_id)
                        .map(|(p, t)| {
                            let t = t.unwrap_or(f64::NAN);
                            let k = readings.partition_point(|o| o.0 < t);
                            let c = readings
                                .get(k)
                                .or(readings.last())
                                .map(|o| o.1)
                                .unwrap_or(0.0);
                            (p.1, p.2, (c / max_odor).sqrt())
                        })
                        .collect()
                })
                .collect();
            let (sx, sy, sr) = r0.source;
            files.extend(
                TrajectoryChart {
                    title: format!("{first}: trajectories shaded by odor (grey none, red most)"),
                    arena: r0.arena,
                    source: (sx, sy, sr),
                    paths,
                }
                .write(&dir.join("trajectories"))?,
            );
        }
    }
    Ok(files)
}

/// Table 3.1 of the thesis (real Khepera III robots in the wind tunnel,
/// 20 runs per configuration): configuration, success ratio, distance
/// overhead, travelled distance [m], time to target [s], ratio in plume,
/// upwind speed [m/s], mean robot speed [m/s].
pub const THESIS_TABLE_3_1: [(&str, f64, f64, f64, f64, f64, f64, f64); 7] = [
    ("A", 0.90, 1.1638, 17.08, 179.9, 0.788, 0.083, 0.096),
    ("B", 1.00, 1.4323, 21.08, 231.2, 0.633, 0.064, 0.091),
    ("C", 0.85, 1.6256, 23.90, 263.3, 0.581, 0.056, 0.091),
    ("D", 1.00, 1.1429, 16.65, 161.2, 0.820, 0.091, 0.103),
    ("E", 0.864, 1.1211, 16.36, 165.4, 0.834, 0.089, 0.099),
    ("F", 0.90, 1.102, 16.08, 162.1, 0.847, 0.090, 0.099),
    ("G", 0.40, 1.0585, 15.33, 152.0, 0.869, 0.096, 0.101),
];

/// The simulated Table 3.1 beside the thesis's real-robot values, when the
/// analysed runs are the shipped `table-3-1` sweep's.
fn thesis_comparison(analysis: &Analysis) -> Option<String> {
    let is_sweep =
        !analysis.records.is_empty() && analysis.records.iter().all(|r| r.campaign == "table-3-1");
    if !is_sweep {
        return None;
    }
    let f = fixed;
    let mut h = String::from("<h2>Beside the thesis's real robots (Table 3.1)</h2>\n<p>The same configurations in the wind tunnel with Khepera III robots (Lochmatter 2010, Table 3.1, 20 runs each) and here in simulation.</p>\n<table><tr><th>configuration</th><th>success: simulated</th><th>success: real robots</th><th>distance overhead: simulated</th><th>distance overhead: real robots</th><th>time to target [s]: simulated</th><th>real robots</th><th>ratio in plume: simulated</th><th>real robots</th></tr>\n");
    for (name, success, d_o, _, time, plume, _, _) in THESIS_TABLE_3_1 {
        let Some(c) = analysis
            .configurations
            .iter()
            .find(|c| c.configuration == name)
        else {
            continue;
        };
        let _ = writeln!(
            h,
            "<tr><td>{name}</td><td>{:.1} %</td><td>{:.1} %</td><td>{}</td><td>{d_o:.4}</td><td>{}</td><td>{time:.1}</td><td>{}</td><td>{:.1} %</td></tr>",
            c.success_rate * 100.0,
            success * 100.0,
            f(c.distance_overhead_mean, 4),
            f(c.time_to_target_mean_s, 1),
            f(c.ratio_in_plume_mean.map(|r| r * 100.0), 1).to_string() + " %",
            plume * 100.0
        );
    }
    h += "</table>\n";
    Some(h)
}

/// Where the report's numbers come from: the runs by campaign with how
/// they were made, and the options of the analysis.
fn provenance(analysis: &Analysis) -> String {
    let mut by_campaign: std::collections::BTreeMap<
        &str,
        (usize, std::collections::BTreeSet<&str>),
    > = Default::default();
    for r in &analysis.records {
        let e = by_campaign.entry(r.campaign.as_str()).or_default();
        e.0 += 1;
        e.1.insert(r.made_by.as_str());
    }
    let mut h = String::from("<h2>Where the numbers come from</h2>\n<ul>\n");
    for (campaign, (n, made)) in &by_campaign {
        let made: Vec<String> = made.iter().map(|m| html_escape(m)).collect();
        let _ = writeln!(
            h,
            "<li>campaign <b>{}</b>: {n} run(s); {}</li>",
            html_escape(campaign),
            made.join("; ")
        );
    }
    let _ = writeln!(
        h,
        "<li>read from: {}</li>",
        analysis
            .sources
            .iter()
            .map(|s| html_escape(s))
            .collect::<Vec<_>>()
            .join(", ")
    );
    let _ = writeln!(
        h,
        "<li>per-run metrics: {}; {}; the tables <code>runs.csv</code> / <code>runs.parquet</code> hold every run's values, <code>configurations.csv</code> / <code>.parquet</code> every interval</li>",
        html_escape(&analysis.smoothing),
        html_escape(&analysis.upwind_distance)
    );
    let _ = writeln!(
        h,
        "<li>intervals at {:.0} %, bootstrap and Monte Carlo seeded (the same command gives the same numbers)</li>\n</ul>",
        analysis.level * 100.0
    );
    h
}

/// `v` with `d` decimals, `-` when missing (the report's tables).
fn fixed(v: Option<f64>, d: usize) -> String {
    v.map(|x| format!("{x:.d$}")).unwrap_or_else(|| "-".into())
}

/// Text safe inside HTML (for fragments such as `Analysis::preamble`).
pub fn html_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

fn html_report(analysis: &Analysis, figures: &[PathBuf]) -> Result<String, AnalysisError> {
    let f = fixed;
    let mut h = String::from("<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>plumelab analysis</title><style>body{font-family:sans-serif;max-width:1100px;margin:2em auto}table{border-collapse:collapse}td,th{border:1px solid #999;padding:3px 6px;text-align:right}th{background:#eee}td:first-child{text-align:left}</style></head><body>\n");
    let _ = writeln!(h, "<h1>Analysis of {} runs</h1>", analysis.runs);
    h += &analysis.preamble;
    let _ = writeln!(h, "<p>Path length: {}. Means other than the success rate are over successful runs only, as in the thesis's Table 3.1. Interval level {:.0} %.</p>", html_escape(&analysis.smoothing), analysis.level * 100.0);
    let _ = writeln!(
        h,
        "<p>Upwind distance: {}. Distance overhead d_o = d_t / d_u.</p>",
        html_escape(&analysis.upwind_distance)
    );
    h += "<h2>Per configuration</h2>\n<table><tr><th>configuration</th><th>runs</th><th>success ratio [Wilson]</th><th>distance overhead</th><th>intervals</th><th>travelled distance [m]</th><th>time to target [s]</th><th>ratio in plume</th><th>upwind speed [m/s]</th><th>mean robot speed [m/s]</th></tr>\n";
    for c in &analysis.configurations {
        let cis: Vec<String> = c
            .distance_overhead_ci
            .iter()
            .map(|i| format!("{}: [{:.4}, {:.4}]", i.method, i.lower, i.upper))
            .chain(c.distance_overhead_ci_unavailable.iter().map(|u| {
                format!(
                    "{}: unavailable ({})",
                    u.method,
                    html_escape(&u.unavailable)
                )
            }))
            .collect();
        let _ = writeln!(
            h,
            "<tr><td>{}</td><td>{}</td><td>{:.1} % [{}, {}]</td><td>{} (n = {})</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            html_escape(&c.configuration),
            c.runs,
            c.success_rate * 100.0,
            f(c.success_rate_ci.as_ref().map(|i| i.lower), 3),
            f(c.success_rate_ci.as_ref().map(|i| i.upper), 3),
            f(c.distance_overhead_mean, 4),
            c.distance_overhead_n,
            cis.join("<br>"),
            f(c.travelled_distance_mean_m, 2),
            f(c.time_to_target_mean_s, 1),
            f(c.ratio_in_plume_mean.map(|r| r * 100.0), 1),
            f(c.upwind_speed_mean_m_s, 3),
            f(c.mean_speed_m_s, 3)
        );
    }
    h += "</table>\n";
    if let Some(thesis) = thesis_comparison(analysis) {
        h += &thesis;
    }
    h += &provenance(analysis);
    h += "<h2>Methods</h2><ul>\
<li><b>t</b>: mean +- t(1 - a/2, n - 1) s / sqrt(n), for normal data.</li>\
<li><b>exponential</b>: d_o - 1 taken as exponential: [1 + 2n m / chi2(1 - a/2, 2n), 1 + 2n m / chi2(a/2, 2n)], m the mean of d_o - 1.</li>\
<li><b>bootstrap-percentile</b> and <b>bootstrap-bca</b> (bias-corrected and accelerated, jackknife acceleration): seeded resampling of the runs.</li>\
<li>Success rate: <b>Wilson</b> score interval (table) and <b>Clopper-Pearson</b> (CSV, JSON).</li>\
<li>Teams without collaboration: Q_N by Monte Carlo (min over N runs drawn with replacement; failures count as infinite); expected success 1 - (1 - s)^N.</li>\
<li>Comparisons: bootstrap percentile interval of the difference of mean distance overheads.</li></ul>\n";
    h += "<h2>Teams</h2>\n<table><tr><th>configuration</th><th>N</th><th>expected success 1-(1-s)^N</th><th>Monte Carlo success</th><th>mean Q_N</th><th>measured team size</th></tr>\n";
    for c in &analysis.configurations {
        for t in &c.teams {
            let _ = writeln!(
                h,
                "<tr><td>{}</td><td>{}</td><td>{:.3}</td><td>{:.3}</td><td>{}</td><td>{}</td></tr>",
                html_escape(&c.configuration),
                t.team_size,
                t.expected_success,
                t.monte_carlo_success,
                f(t.mean, 4),
                c.measured_team_size
                    .map(|s| s.to_string())
                    .unwrap_or_else(|| "-".into())
            );
        }
    }
    h += "</table>\n";
    if !analysis.team_checks.is_empty() {
        h += "<h2>Measured teams against their expectation</h2>\n<table><tr><th>single</th><th>team</th><th>N</th><th>expected success</th><th>measured success</th><th>expected mean d_o</th><th>measured mean d_o</th></tr>\n";
        for t in &analysis.team_checks {
            let _ = writeln!(h, "<tr><td>{}</td><td>{}</td><td>{}</td><td>{:.3}</td><td>{:.3}</td><td>{}</td><td>{}</td></tr>", html_escape(&t.single), html_escape(&t.team), t.team_size, t.expected_success, t.measured_success, f(t.expected_mean_distance_overhead, 4), f(t.measured_mean_distance_overhead, 4));
        }
        h += "</table>\n";
    }
    h += "<h2>Comparisons of mean distance overhead</h2>\n<table><tr><th>a</th><th>b</th><th>mean a - b</th><th>interval</th><th>differs</th></tr>\n";
    for c in &analysis.comparisons {
        let _ = writeln!(
            h,
            "<tr><td>{}</td><td>{}</td><td>{:.4}</td><td>[{:.4}, {:.4}]</td><td>{}</td></tr>",
            html_escape(&c.a),
            html_escape(&c.b),
            c.mean_difference,
            c.difference_ci.lower,
            c.difference_ci.upper,
            if c.differs { "yes" } else { "no" }
        );
    }
    h += "</table>\n<h2>Figures</h2>\n";
    for svg in figures
        .iter()
        .filter(|p| p.extension().is_some_and(|e| e == "svg"))
    {
        let text = std::fs::read_to_string(svg).map_err(|source| AnalysisError::Write {
            path: svg.clone(),
            source,
        })?;
        let body = text.find("<svg").map(|i| &text[i..]).unwrap_or(&text);
        let _ = writeln!(h, "<div class=\"figure\">{body}</div>");
    }
    let problems: Vec<&String> = analysis
        .configurations
        .iter()
        .flat_map(|c| c.problems.iter())
        .collect();
    if !problems.is_empty() {
        h += "<h2>Runs with problems (not averaged where a metric is missing)</h2><ul>\n";
        for p in problems {
            let _ = writeln!(h, "<li>{}</li>", html_escape(p));
        }
        h += "</ul>\n";
    }
    // A check any browser runs: every figure has drawn something (what the
    // headless-browser test reads back), and a console error if not.
    h += "<script>window.addEventListener('load',function(){var f=document.querySelectorAll('div.figure > svg'),n=0;f.forEach(function(s,i){var b=s.getBBox();if(b.width>0&&b.height>0){n++}else{console.error('figure '+(i+1)+' did not render')}});document.body.setAttribute('data-figures-rendered',n+' of '+f.length)});</script>\n";
    h += "</body></html>\n";
    Ok(h)
}
