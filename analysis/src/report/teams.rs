//! The report's parts for the experiments beyond Table 3.1: each robot of
//! a team by its place (thesis Figure 5.4), runs with a moving source
//! (5.3), runs with obstacles (3.4) and the runs an annotations file left
//! out (3.3.3.3). Each part is there only when the analysed runs have it.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use charts::{BoxPlot, Figure};

use super::text::{fixed, html_escape};
use crate::{Analysis, AnalysisError, RobotMetrics};

/// How d_u of a moving-source run is measured, in words (the report and
/// the docs say the same).
pub(crate) const MOVING_SOURCE_UPWIND: &str = "For a moving source (thesis 5.3) d_u is measured to where the source was when the robot's path ended: d_u = |start - S(t_end)| - |end - S(t_end)|, the second term 0 for the robot that reached it, S(t) the source's centre at time t from the run's recorded motion. A successful robot met the source there, so the straight line from its start to that place is the shortest path that catches it; d_o = 1 is that straight path. (Measured to the source's mean or release position instead, a robot that followed the source sideways could score below 1.)";

/// The per-robot groups of the figure and the table: per configuration of
/// teams (more than one robot) and place, the robots' distance overheads
/// in the team's successful runs, in the figure's configuration order.
fn robots_by_place(analysis: &Analysis) -> Vec<(String, String, Vec<&RobotMetrics>)> {
    let mut out = Vec::new();
    for configuration in analysis.figure_order() {
        let robots: Vec<&RobotMetrics> = analysis
            .robot_metrics
            .iter()
            .filter(|r| r.group == configuration && r.place != "single")
            .collect();
        let mut places: BTreeMap<u32, (String, Vec<&RobotMetrics>)> = BTreeMap::new();
        for r in robots {
            let Some(k) = r.place_index else { continue };
            places
                .entry(k)
                .or_insert_with(|| (r.place.clone(), Vec::new()))
                .1
                .push(r);
        }
        for (_, (place, rs)) in places {
            out.push((configuration.clone(), place, rs));
        }
    }
    out
}

/// The successful runs' distance overheads of `robots`.
fn overheads(robots: &[&RobotMetrics]) -> Vec<f64> {
    robots
        .iter()
        .filter(|r| r.success)
        .filter_map(|r| r.distance_overhead)
        .collect()
}

/// Figure 5.4: every robot's distance overhead in the successful runs of
/// teams, by configuration and the robot's place (left, middle, right on a
/// crosswind line), as Tukey box plots.
pub(super) fn robot_places(analysis: &Analysis, dir: &Path) -> Result<Vec<PathBuf>, AnalysisError> {
    let groups: Vec<(String, Option<charts::BoxSummary>)> = robots_by_place(analysis)
        .iter()
        .map(|(c, place, rs)| {
            (
                format!("{c}: {place}"),
                crate::stats::tukey_box(&overheads(rs)),
            )
        })
        .collect();
    if groups.iter().all(|g| g.1.is_none()) {
        return Ok(Vec::new());
    }
    Ok(BoxPlot {
        title: "each robot's distance overhead by its place in the team (successful runs)".into(),
        y_label: "distance overhead".into(),
        groups,
        y_floor: Some(1.0),
    }
    .write(&dir.join("robot-places"))?)
}

/// The mean of `values`, `None` for none.
fn mean(values: &[f64]) -> Option<f64> {
    (!values.is_empty()).then(|| crate::stats::compensated_mean(values))
}

/// The report's sections for these experiments, each only where the runs
/// have what it shows (empty for a plain single-robot sweep).
pub(super) fn sections(analysis: &Analysis) -> String {
    let mut h = String::new();
    h += &left_out(analysis);
    h += &teams(analysis);
    h += &moving_source(analysis);
    h += &obstacles(analysis);
    h
}

/// The runs the annotations file left out, and why.
fn left_out(analysis: &Analysis) -> String {
    let Some(file) = &analysis.annotations else {
        return String::new();
    };
    let mut h = format!(
        "<h2>Runs left out</h2>\n<p>{} run(s) left out by the experimenter's annotations <code>{}</code> (runs whose wind readings were detrimental, thesis 3.3.3.3); every number above and below is without them. <code>left-out.csv</code> lists them.</p>\n",
        analysis.left_out.len(),
        html_escape(&file.display().to_string())
    );
    if !analysis.left_out.is_empty() {
        h += "<table><tr><th>run</th><th>reason</th></tr>\n";
        for r in &analysis.left_out {
            let _ = writeln!(
                h,
                "<tr><td>{}</td><td style=\"text-align:left\">{}</td></tr>",
                html_escape(&r.run_id),
                html_escape(&r.reason)
            );
        }
        h += "</table>\n";
    }
    if !analysis.annotations_unmatched.is_empty() {
        let ids: Vec<String> = analysis
            .annotations_unmatched
            .iter()
            .map(|id| html_escape(id))
            .collect();
        let _ = writeln!(
            h,
            "<p>Listed but not among the analysed runs (none left out for them): {}.</p>",
            ids.join(", ")
        );
    }
    h
}

/// Each robot of a team by its place (Figure 5.4's numbers).
fn teams(analysis: &Analysis) -> String {
    let groups = robots_by_place(analysis);
    if groups.is_empty() {
        return String::new();
    }
    let mut h = String::from("<h2>Each robot of a team (Figure 5.4)</h2>\n<p>Every robot's own distance overhead d_t / d_u in the team's successful runs, by its place in the team where it started: across the wind for a crosswind line (left, middle, right facing upwind; K of N counted from the left), else along the wind (K of N counted from upwind). Its d_u ends at its own last pose (the end term 0 for the robot that reached the source, the team's result robot). <code>robots.csv</code> has every robot of every run.</p>\n<table><tr><th>configuration</th><th>place</th><th>robots</th><th>mean d_o</th><th>lowest</th><th>highest</th><th>result robot of</th></tr>\n");
    for (configuration, place, robots) in &groups {
        let d = overheads(robots);
        let results = robots.iter().filter(|r| r.result && r.success).count();
        let _ = writeln!(
            h,
            "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{results} run(s)</td></tr>",
            html_escape(configuration),
            html_escape(place),
            d.len(),
            fixed(mean(&d), 4),
            fixed(d.iter().copied().reduce(f64::min), 4),
            fixed(d.iter().copied().reduce(f64::max), 4),
        );
    }
    h += "</table>\n";
    h
}

/// How d_u is measured for a moving source, when a run has one.
fn moving_source(analysis: &Analysis) -> String {
    let moving = analysis
        .records
        .iter()
        .filter(|r| r.source_motion.is_some())
        .count();
    if moving == 0 {
        return String::new();
    }
    format!(
        "<h2>Moving source</h2>\n<p>{moving} run(s) with a moving source. {} <code>runs.csv</code> gives the source's y at that time (<code>source_y_at_end_m</code>).</p>\n",
        html_escape(MOVING_SOURCE_UPWIND)
    )
}

/// Per group: success, d_o, collisions and wall following, when a run has
/// obstacles.
fn obstacles(analysis: &Analysis) -> String {
    if analysis.run_metrics.iter().all(|r| r.obstacles == "none") {
        return String::new();
    }
    let mut h = String::from("<h2>Obstacles (3.4)</h2>\n<p>Per group (<code>--group-by obstacles</code> groups by the obstacle configuration): the result robot's collisions with obstacles (its <code>collision</code> events) and its time wall following (from each <code>wall-following</code> behaviour to its next behaviour), means over all runs; distance overhead over the successful runs.</p>\n<table><tr><th>group</th><th>obstacles</th><th>runs</th><th>success</th><th>mean d_o</th><th>mean collisions</th><th>mean wall following [s]</th></tr>\n");
    for group in analysis.figure_order() {
        let runs: Vec<&crate::RunMetrics> = analysis
            .run_metrics
            .iter()
            .filter(|r| r.group == group)
            .collect();
        let mut kinds: Vec<&str> = runs.iter().map(|r| r.obstacles.as_str()).collect();
        kinds.sort_unstable();
        kinds.dedup();
        let successes = runs.iter().filter(|r| r.success).count();
        let d: Vec<f64> = runs
            .iter()
            .filter(|r| r.success)
            .filter_map(|r| r.distance_overhead)
            .collect();
        let collisions: Vec<f64> = runs
            .iter()
            .filter_map(|r| r.collisions.map(f64::from))
            .collect();
        let following: Vec<f64> = runs.iter().filter_map(|r| r.wall_following_s).collect();
        let _ = writeln!(
            h,
            "<tr><td>{}</td><td style=\"text-align:left\">{}</td><td>{}</td><td>{:.1} %</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            html_escape(&group),
            html_escape(&kinds.join("; ")),
            runs.len(),
            100.0 * successes as f64 / runs.len().max(1) as f64,
            fixed(mean(&d), 4),
            fixed(mean(&collisions), 2),
            fixed(mean(&following), 1),
        );
    }
    h += "</table>\n";
    h
}
