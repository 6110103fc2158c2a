//! The report's tables: one description per table ([`Table`]), written as
//! CSV (and the two principal ones as Parquet too), and `analysis.json`.

use std::path::{Path, PathBuf};

use crate::table::{Cell, Table};
use crate::{Analysis, AnalysisError};

/// Writes `runs.{csv,parquet}`, `configurations.{csv,parquet}`,
/// `comparisons.csv`, `teams.csv`, `thresholds.csv`, `robots.csv`,
/// `left-out.csv` (when annotations left runs out) and `analysis.json`
/// into `out`; returns the files in that order.
pub(super) fn write_tables(analysis: &Analysis, out: &Path) -> Result<Vec<PathBuf>, AnalysisError> {
    let mut files = Vec::new();
    files.extend(runs_table(analysis).write(out, "runs")?);
    files.extend(configurations_table(analysis).write(out, "configurations")?);
    files.push(comparisons_table(analysis).write_csv(out, "comparisons")?);
    files.push(teams_table(analysis).write_csv(out, "teams")?);
    files.push(thresholds_table(analysis).write_csv(out, "thresholds")?);
    files.push(robots_table(analysis).write_csv(out, "robots")?);
    if analysis.annotations.is_some() {
        files.push(left_out_table(analysis).write_csv(out, "left-out")?);
    }
    let path = out.join("analysis.json");
    super::write(
        &path,
        &serde_json::to_string_pretty(&serde_json::json!({
            "summary": analysis,
            "runs": analysis.run_metrics,
            "thresholds": analysis.thresholds,
            "robots": analysis.robot_metrics,
        }))
        .expect("analysis is JSON"),
    )?;
    files.push(path);
    Ok(files)
}

/// `runs.csv`: one row per run, the metrics frame's columns.
fn runs_table(analysis: &Analysis) -> Table {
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
            Cell::Number(r.plume_threshold),
            Cell::Text(r.threshold_source.clone()),
            Cell::Text(r.poses.clone()),
            Cell::Text(r.outcome_reason.clone()),
            Cell::Text(r.failure.clone()),
            Cell::Text(r.problems.join("; ")),
            Cell::Text(r.obstacles.clone()),
            Cell::Count(r.collisions.map(u64::from)),
            Cell::Number(r.wall_following_s),
            Cell::Number(r.source_y_at_end_m),
        ]);
    }
    runs
}

/// `robots.csv`: one row per run and robot, its own path against the
/// source and its place in the team ([`crate::ROBOT_METRIC_COLUMNS`]).
fn robots_table(analysis: &Analysis) -> Table {
    let mut robots = Table::new(&crate::metrics::ROBOT_METRIC_COLUMNS);
    for r in &analysis.robot_metrics {
        robots.push(vec![
            Cell::Text(r.run_id.clone()),
            Cell::Text(r.configuration.clone()),
            Cell::Text(r.group.clone()),
            Cell::Flag(r.success),
            Cell::Count(Some(u64::from(r.robot))),
            Cell::Flag(r.result),
            Cell::Text(r.formation_start.clone().unwrap_or_default()),
            Cell::Count(r.place_index.map(u64::from)),
            Cell::Text(r.place.clone()),
            Cell::Number(r.travelled_distance_m),
            Cell::Number(r.upwind_distance_m),
            Cell::Number(r.distance_overhead),
            Cell::Count(r.collisions.map(u64::from)),
            Cell::Number(r.wall_following_s),
            Cell::Number(r.start_left_m),
        ]);
    }
    robots
}

/// `left-out.csv`: the runs an annotations file left out, and why (the
/// file's own format, [`crate::Annotations`]).
fn left_out_table(analysis: &Analysis) -> Table {
    let mut table = Table::new(&["run_id", "reason"]);
    for r in &analysis.left_out {
        table.push(vec![
            Cell::Text(r.run_id.clone()),
            Cell::Text(r.reason.clone()),
        ]);
    }
    table
}

/// `configurations.csv`: one row per configuration and interval (and per
/// requested interval that could not be computed, with why).
pub(crate) fn configurations_table(analysis: &Analysis) -> Table {
    let mut table = Table::new(&[
        "configuration",
        "runs",
        "successes",
        "success_rate",
        "failures_time_limit",
        "failures_touched_wall",
        "failures_gave_up",
        "failures_other",
        "aborted",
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
                Cell::Count(Some(c.failures.time_limit as u64)),
                Cell::Count(Some(c.failures.touched_wall as u64)),
                Cell::Count(Some(c.failures.gave_up as u64)),
                Cell::Count(Some(c.failures.other as u64)),
                Cell::Count(Some(c.failures.aborted as u64)),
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

/// `comparisons.csv`: one row per pair of configurations, the difference of
/// their mean distance overheads with its bootstrap interval.
fn comparisons_table(analysis: &Analysis) -> Table {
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
    comparisons
}

/// `teams.csv`: one row per configuration and team size, the expected team
/// performance without collaboration.
fn teams_table(analysis: &Analysis) -> Table {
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
    teams
}

/// `thresholds.csv`: one row per run and robot, the plume threshold its
/// odor readings were judged against and where it came from, with the
/// fresh-air baseline it was derived from (recorded, or measured over
/// `--baseline-window`).
fn thresholds_table(analysis: &Analysis) -> Table {
    let mut table = Table::new(&[
        "run_id",
        "robot",
        "threshold",
        "source",
        "baseline_mean",
        "baseline_sd",
        "baseline_samples",
        "rule",
        "missing",
    ]);
    for t in &analysis.thresholds {
        let b = t.baseline.as_ref();
        table.push(vec![
            Cell::Text(t.run_id.clone()),
            Cell::Count(Some(u64::from(t.robot))),
            Cell::Number(t.threshold),
            Cell::Text(t.source.as_str().into()),
            Cell::Number(b.map(|b| b.mean)),
            Cell::Number(b.map(|b| b.sd)),
            Cell::Count(b.map(|b| u64::from(b.samples))),
            Cell::Text(b.map(|b| b.rule.to_string()).unwrap_or_default()),
            Cell::Text(t.missing.clone().unwrap_or_default()),
        ]);
    }
    table
}
