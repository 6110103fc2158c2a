//! `report.html`: one self-contained page (inline SVG, the tables, each
//! interval's method stated, where the numbers come from). Every figure is
//! fitted to the page's width (never wider: no sideways scrolling, the
//! 16 m arena included) and links its files and the CSV of its data.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use super::text::{fixed, html_escape};
use super::thesis::{THESIS_CAMPAIGN, THESIS_TABLE_3_1};
use crate::{Analysis, AnalysisError};

/// The simulated Table 3.1 beside the thesis's real-robot values, when the
/// analysed runs are the shipped `table-3-1` sweep's.
fn thesis_comparison(analysis: &Analysis) -> Option<String> {
    let is_sweep = !analysis.records.is_empty()
        && analysis
            .records
            .iter()
            .all(|r| r.campaign == THESIS_CAMPAIGN);
    if !is_sweep {
        return None;
    }
    let f = fixed;
    let mut h = String::from("<h2>Beside the thesis's real robots (Table 3.1)</h2>\n<p>The same configurations in the wind tunnel with Khepera III robots (Lochmatter 2010, Table 3.1, 20 runs each) and here in simulation.</p>\n<table><tr><th>configuration</th><th>success: simulated</th><th>success: real robots</th><th>distance overhead: simulated</th><th>distance overhead: real robots</th><th>time to target [s]: simulated</th><th>real robots</th><th>ratio in plume: simulated</th><th>real robots</th></tr>\n");
    for thesis in &THESIS_TABLE_3_1 {
        let name = thesis.configuration;
        let (success, d_o, time, plume) = (
            thesis.success_rate,
            thesis.distance_overhead,
            thesis.time_to_target_s,
            thesis.ratio_in_plume,
        );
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
    let origins: Vec<String> = analysis
        .pose_origins
        .iter()
        .map(|(origin, n)| format!("{n} run(s) on {}", html_escape(origin)))
        .collect();
    let _ = writeln!(
        h,
        "<li>paths measured on {}: {}</li>",
        html_escape(&analysis.poses),
        origins.join(", ")
    );
    let _ = writeln!(
        h,
        "<li>intervals at {:.0} %, bootstrap and Monte Carlo seeded (the same command gives the same numbers)</li>\n</ul>",
        analysis.level * 100.0
    );
    h
}

/// Robots shown in the report's table of thresholds (all are in
/// `thresholds.csv`).
const THRESHOLD_ROWS: usize = 40;

/// Which plume threshold each robot's odor readings were judged against
/// and where it came from: the counts by source, then robot by robot.
fn thresholds(analysis: &Analysis) -> String {
    let mut h = String::from("<h2>Odor thresholds (ratio in plume)</h2>\n<p>A reading is in the plume above its robot's threshold: the threshold the run recorded from the robot's fresh-air baseline (<b>recorded</b>), else the run's <b>threshold parameter</b>, else ");
    h += &html_escape(&analysis.threshold_fallback);
    h += ". Robots by source: ";
    let counts: Vec<String> = analysis
        .threshold_sources
        .iter()
        .map(|(source, n)| format!("{} {n}", html_escape(source)))
        .collect();
    h += &counts.join(", ");
    h += ".</p>\n<table><tr><th>run</th><th>robot</th><th>threshold</th><th>source</th><th>baseline mean</th><th>sd</th><th>samples</th><th>rule</th><th>why none</th></tr>\n";
    for t in analysis.thresholds.iter().take(THRESHOLD_ROWS) {
        let b = t.baseline.as_ref();
        let source = match t.threshold {
            Some(_) => t.source.as_str(),
            None => "none",
        };
        let _ = writeln!(
            h,
            "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            html_escape(&t.run_id),
            t.robot,
            fixed(t.threshold, 2),
            source,
            fixed(b.map(|b| b.mean), 2),
            fixed(b.map(|b| b.sd), 2),
            b.map_or("-".into(), |b| b.samples.to_string()),
            b.map_or("-".into(), |b| b.rule.to_string()),
            html_escape(t.missing.as_deref().unwrap_or(""))
        );
    }
    h += "</table>\n";
    if analysis.thresholds.len() > THRESHOLD_ROWS {
        let _ = writeln!(
            h,
            "<p>The first {THRESHOLD_ROWS} of {} robots; <code>thresholds.csv</code> has every one.</p>",
            analysis.thresholds.len()
        );
    }
    h
}

/// The page's style: a readable column, every figure (inline SVG, or an
/// image) scaled to the column's width, a table wider than the page
/// scrolling inside itself rather than the page.
const STYLE: &str = "body{font-family:sans-serif;max-width:1100px;margin:2em auto;padding:0 1em}\
table{border-collapse:collapse;display:block;max-width:100%;overflow-x:auto}\
td,th{border:1px solid #999;padding:3px 6px;text-align:right}th{background:#eee}td:first-child{text-align:left}\
figure.figure{margin:1.5em 0}figure.figure>svg,figure.figure>img{display:block;width:100%;height:auto}\
figcaption{font-size:90%;color:#333}";

/// The figures, each its SVG inline at the page's width with a caption
/// linking its files (SVG, PNG, PDF where written) and the CSV of its data.
fn figures_html(figures: &[PathBuf]) -> Result<String, AnalysisError> {
    let mut h = String::new();
    let svgs = figures
        .iter()
        .filter(|p| p.extension().is_some_and(|e| e == "svg"));
    for (k, svg) in svgs.enumerate() {
        let text = std::fs::read_to_string(svg).map_err(|source| AnalysisError::Write {
            path: svg.clone(),
            source,
        })?;
        let body = text.find("<svg").map(|i| &text[i..]).unwrap_or(&text);
        let stem = svg.file_stem().and_then(|s| s.to_str()).unwrap_or_default();
        let sibling = |ext: &str| {
            let path = svg.with_extension(ext);
            figures.contains(&path).then(|| figure_link(&path))
        };
        let mut links: Vec<String> = ["svg", "png", "pdf"]
            .into_iter()
            .filter_map(|ext| {
                sibling(ext).map(|href| format!("<a href=\"{href}\">{}</a>", ext.to_uppercase()))
            })
            .collect();
        if let Some(href) = sibling("csv") {
            links.push(format!("<a href=\"{href}\">data (CSV)</a>"));
        }
        let _ = writeln!(
            h,
            "<figure class=\"figure\" id=\"figure-{}\">{body}<figcaption>Figure {}, <code>{}</code>: {}</figcaption></figure>",
            html_escape(stem),
            k + 1,
            html_escape(stem),
            links.join(" &middot; ")
        );
    }
    Ok(h)
}

/// A figure's file as the page links it: `figures/NAME` (the page sits
/// beside the figures' folder).
fn figure_link(path: &Path) -> String {
    let name = path
        .file_name()
        .and_then(|n| n.to_str())
        .unwrap_or_default();
    let folder = path
        .parent()
        .and_then(|p| p.file_name())
        .and_then(|n| n.to_str())
        .unwrap_or("figures");
    html_escape(&format!("{folder}/{name}")).replace('"', "&quot;")
}

/// `report.html`: the tables, the methods and the figures' SVG inline;
/// `sections` (HTML) after the provenance.
pub(super) fn html_report(
    analysis: &Analysis,
    figures: &[PathBuf],
    sections: &str,
) -> Result<String, AnalysisError> {
    let f = fixed;
    let mut h = String::from("<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><meta name=\"viewport\" content=\"width=device-width\"><title>plumelab analysis</title><style>");
    h += STYLE;
    h += "</style></head><body>\n";
    let _ = writeln!(h, "<h1>Analysis of {} runs</h1>", analysis.runs);
    h += &analysis.preamble.html();
    let _ = writeln!(h, "<p>Path length: {}. Means other than the success rate are over successful runs only, as in the thesis's Table 3.1. Interval level {:.0} %.</p>", html_escape(&analysis.smoothing), analysis.level * 100.0);
    let _ = writeln!(
        h,
        "<p>Upwind distance: {}. Distance overhead d_o = d_t / d_u.</p>",
        html_escape(&analysis.upwind_distance)
    );
    h += "<h2>Per configuration</h2>\n<table><tr><th>configuration</th><th>runs</th><th>success ratio [Wilson]</th><th>failures: time limit / wall / gave up / other</th><th>aborted</th><th>distance overhead</th><th>intervals</th><th>travelled distance [m]</th><th>time to target [s]</th><th>ratio in plume</th><th>upwind speed [m/s]</th><th>mean robot speed [m/s]</th></tr>\n";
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
            "<tr><td>{}</td><td>{}</td><td>{:.1} % [{}, {}]</td><td>{} / {} / {} / {}</td><td>{}</td><td>{} (n = {})</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            html_escape(&c.configuration),
            c.runs,
            c.success_rate * 100.0,
            f(c.success_rate_ci.as_ref().map(|i| i.lower), 3),
            f(c.success_rate_ci.as_ref().map(|i| i.upper), 3),
            c.failures.time_limit,
            c.failures.touched_wall,
            c.failures.gave_up,
            c.failures.other,
            c.failures.aborted,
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
    h += &super::theory::theory_section(analysis)?;
    h += &provenance(analysis);
    h += sections;
    h += &thresholds(analysis);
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
    h += "</table>\n";
    h += &super::sweep::sweep_notes(analysis);
    h += &super::categories::category_notes(analysis);
    h += "<h2>Figures</h2>\n";
    h += &figures_html(figures)?;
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
    h += "<script>window.addEventListener('load',function(){var f=document.querySelectorAll('figure.figure > svg'),n=0;f.forEach(function(s,i){var b=s.getBBox();if(b.width>0&&b.height>0){n++}else{console.error('figure '+(i+1)+' did not render')}});document.body.setAttribute('data-figures-rendered',n+' of '+f.length)});</script>\n";
    h += "</body></html>\n";
    Ok(h)
}
