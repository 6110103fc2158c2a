//! Which parameter sweeps an analysis holds, and their figures (the
//! thesis's Figures 3.7-3.9 and 3.22-3.24): d_o with its interval above
//! the success rate, over the swept parameter's value.
//!
//! A sweep is found from the configurations alone. A configuration's
//! setting is its algorithm and the parameters its runs record (a
//! parameter its runs disagree on is no part of it). For an algorithm and
//! one of its numeric parameters `p`, the configurations whose settings
//! agree on everything but `p` form a series; a series with at least two
//! values of `p` is a sweep over `p`, and the series of one algorithm and
//! parameter share a figure. Where a series holds two configurations at
//! one value of `p` (a sweep file's centre configuration appears in each
//! of its one-parameter sweeps, or the configurations differ only in what
//! the runs' parameters do not record, such as the obstacles), the series
//! is split by the configurations' labels with their numbers taken out
//! (`D-dgap-0.05` and `E-dlost-0.61` are `D-dgap-*` and `E-dlost-*`).

use std::collections::{BTreeMap, BTreeSet};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use charts::{ConfigurationResult, Figure, MeanInterval, SweepChart, SweepPoint, SweepSeries};
use datasets::ParameterValue;

use super::text::html_escape;
use crate::input::parameter_text;
use crate::{Analysis, AnalysisError, ConfigurationStatistics};

/// A configuration with fewer successful runs (with a distance overhead)
/// than this has its d_o left out of a sweep figure: with two, the 95 % t
/// interval's half width is 12.7 standard errors (t(0.975, 1)), with three
/// 4.3, so that one poorly measured point would set the axis and hide the
/// others; three is also the fewest the BCa interval takes.
pub(crate) const MIN_SUCCESSES: usize = 3;

/// A figure shows at most this many series (settings of the other fields);
/// a parameter whose configurations make more is not drawn as a sweep
/// (a team size varied at each of nine upwind angles makes nine series of
/// three points: the team figures show that).
const MAX_SERIES: usize = 6;

/// One sweep figure: an algorithm's configurations over one parameter.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Sweep {
    /// The algorithm the configurations run.
    pub algorithm: String,
    /// The swept parameter, as the runs record it (`d_gap`, `beta`, ...).
    pub parameter: String,
    /// The series, each (name, configurations with their x in the
    /// parameter's recorded unit), in x order.
    pub series: Vec<(String, Vec<(f64, String)>)>,
}

/// A configuration's setting: its algorithm and the parameters all its
/// runs agree on.
#[derive(Debug, Clone, Default)]
pub(super) struct Setting {
    /// The algorithm, `None` where the runs ran several.
    pub(super) algorithm: Option<String>,
    /// The numeric parameters, in their recorded units.
    pub(super) numbers: BTreeMap<String, f64>,
    /// The other parameters in words, and `obstacles` ([`crate::obstacles_text`]).
    pub(super) texts: BTreeMap<String, String>,
}

/// Each configuration's setting, from the analysed runs' records: a
/// parameter is part of it where every run of the configuration records
/// it with the same value.
pub(super) fn settings(analysis: &Analysis) -> BTreeMap<&str, Setting> {
    let mut runs_of: BTreeMap<&str, Vec<&crate::RunRecord>> = BTreeMap::new();
    for r in &analysis.records {
        runs_of.entry(r.group.as_str()).or_default().push(r);
    }
    runs_of
        .into_iter()
        .map(|(group, runs)| {
            let first = runs[0];
            let mut s = Setting {
                algorithm: runs
                    .iter()
                    .all(|r| r.algorithm == first.algorithm)
                    .then(|| first.algorithm.clone()),
                ..Setting::default()
            };
            for (name, value) in &first.parameters {
                if !runs.iter().all(|r| r.parameters.get(name) == Some(value)) {
                    continue;
                }
                match value {
                    ParameterValue::Number(v) => {
                        s.numbers.insert(name.clone(), *v);
                    }
                    other => {
                        s.texts.insert(name.clone(), parameter_text(other));
                    }
                }
            }
            // Configurations that differ only in their obstacles are
            // different settings, not points of one series.
            if runs.iter().all(|r| r.obstacles == first.obstacles) {
                s.texts
                    .insert("obstacles".into(), crate::obstacles_text(&first.obstacles));
            }
            (group, s)
        })
        .collect()
}

/// A configuration's label with its numbers taken out (`D-dgap-0.05`:
/// `D-dgap-*`), what the configurations of one sweep in a sweep file share.
fn label_pattern(label: &str) -> String {
    let mut out = String::new();
    let mut number = String::new();
    let flush = |number: &mut String, out: &mut String| {
        if number.chars().any(|c| c.is_ascii_digit()) {
            out.push('*');
        } else {
            out.push_str(number);
        }
        number.clear();
    };
    for c in label.chars() {
        if c.is_ascii_digit() || (c == '.' && !number.is_empty()) {
            number.push(c);
        } else {
            flush(&mut number, &mut out);
            out.push(c);
        }
    }
    flush(&mut number, &mut out);
    out
}

/// The sweeps among the analysed configurations, by algorithm and
/// parameter (see the module's documentation).
pub(crate) fn find_sweeps(analysis: &Analysis) -> Vec<Sweep> {
    let settings = settings(analysis);
    let order = analysis.figure_order();
    let mut by_algorithm: BTreeMap<&str, Vec<&str>> = BTreeMap::new();
    for name in &order {
        if let Some(a) = settings
            .get(name.as_str())
            .and_then(|s| s.algorithm.as_deref())
        {
            by_algorithm.entry(a).or_default().push(name.as_str());
        }
    }
    let mut sweeps = Vec::new();
    for (algorithm, names) in by_algorithm {
        let parameters: BTreeSet<&String> = names
            .iter()
            .flat_map(|n| settings[n].numbers.keys())
            .collect();
        for p in parameters {
            // The configurations that agree on all but p.
            let mut classes: BTreeMap<String, Vec<(f64, &str)>> = BTreeMap::new();
            for &n in &names {
                let s = &settings[n];
                let Some(x) = s.numbers.get(p).copied().filter(|x| x.is_finite()) else {
                    continue;
                };
                let others: Vec<String> = s
                    .numbers
                    .iter()
                    .filter(|(k, _)| *k != p)
                    .map(|(k, v)| format!("{k}={:x}", v.to_bits()))
                    .chain(s.texts.iter().map(|(k, v)| format!("{k}:{v}")))
                    .collect();
                classes.entry(others.join(";")).or_default().push((x, n));
            }
            let mut series: Vec<(String, Vec<(f64, String)>)> = Vec::new();
            for members in classes.into_values() {
                for (pattern, part) in split_repeats(members) {
                    let distinct: BTreeSet<u64> = part.iter().map(|m| m.0.to_bits()).collect();
                    if distinct.len() >= 2 {
                        series.push((
                            pattern,
                            part.into_iter().map(|(x, n)| (x, n.to_string())).collect(),
                        ));
                    }
                }
            }
            if series.is_empty() || series.len() > MAX_SERIES {
                continue;
            }
            name_series(&mut series, &settings, p, algorithm);
            sweeps.push(Sweep {
                algorithm: algorithm.to_string(),
                parameter: p.clone(),
                series,
            });
        }
    }
    sweeps
}

/// A class split by label pattern where it holds two configurations at
/// one x; within a part, a repeated x keeps its first configuration. Each
/// part with its pattern (empty where the class was not split), in x order.
fn split_repeats(mut members: Vec<(f64, &str)>) -> Vec<(String, Vec<(f64, &str)>)> {
    let xs: BTreeSet<u64> = members.iter().map(|m| m.0.to_bits()).collect();
    let parts: Vec<(String, Vec<(f64, &str)>)> = if xs.len() == members.len() {
        vec![(String::new(), members)]
    } else {
        let mut by_pattern: BTreeMap<String, Vec<(f64, &str)>> = BTreeMap::new();
        for m in members.drain(..) {
            by_pattern.entry(label_pattern(m.1)).or_default().push(m);
        }
        by_pattern.into_iter().collect()
    };
    parts
        .into_iter()
        .map(|(pattern, mut part)| {
            part.sort_by(|a, b| a.0.total_cmp(&b.0));
            part.dedup_by(|a, b| a.0.to_bits() == b.0.to_bits());
            (pattern, part)
        })
        .collect()
}

/// Names the series of one figure: by the parameters that tell them apart
/// (`team_size = 2`; their label patterns where only the obstacles
/// differ), else by their label patterns, else the algorithm.
fn name_series(
    series: &mut [(String, Vec<(f64, String)>)],
    settings: &BTreeMap<&str, Setting>,
    p: &str,
    algorithm: &str,
) {
    let first_setting = |s: &(String, Vec<(f64, String)>)| &settings[s.1[0].1.as_str()];
    let mut differing: BTreeSet<String> = BTreeSet::new();
    if series.len() > 1 {
        let reference = first_setting(&series[0]).clone();
        for s in series.iter() {
            let set = first_setting(s);
            for (k, v) in &set.numbers {
                if k != p && reference.numbers.get(k) != Some(v) {
                    differing.insert(k.clone());
                }
            }
            for (k, v) in &set.texts {
                if reference.texts.get(k) != Some(v) {
                    differing.insert(k.clone());
                }
            }
        }
    }
    // Obstacles in words are long for a legend: where they are all that
    // differs and the labels tell the series apart, the labels name them.
    let patterns: Vec<String> = series.iter().map(|s| label_pattern(&s.1[0].1)).collect();
    if differing.len() == 1
        && differing.contains("obstacles")
        && patterns.iter().collect::<BTreeSet<_>>().len() == patterns.len()
    {
        for (s, name) in series.iter_mut().zip(patterns) {
            s.0 = name;
        }
        series.sort_by(|a, b| a.0.cmp(&b.0));
        return;
    }
    let names: Vec<String> = series
        .iter()
        .map(|s| {
            let set = first_setting(s);
            let said: Vec<String> = differing
                .iter()
                .map(|k| match (set.numbers.get(k), set.texts.get(k)) {
                    (Some(v), _) => {
                        let (scale, unit) = parameter_axis(k).1;
                        format!("{k} = {}{unit}", charts_number(v * scale))
                    }
                    (None, Some(t)) => format!("{k} = {t}"),
                    (None, None) => format!("{k} not set"),
                })
                .collect();
            if !said.is_empty() {
                said.join(", ")
            } else if !s.0.is_empty() {
                s.0.clone()
            } else {
                algorithm.to_string()
            }
        })
        .collect();
    for (s, name) in series.iter_mut().zip(names) {
        s.0 = name;
    }
}

/// A number as a label says it: at most four significant digits.
fn charts_number(v: f64) -> String {
    let text = format!("{:.4}", v);
    let text = text.trim_end_matches('0').trim_end_matches('.');
    if text.is_empty() || text == "-0" {
        "0".into()
    } else {
        text.into()
    }
}

/// A recorded parameter's axis: its words, and (scale, unit) from the
/// recorded SI value to the axis's (angles in degrees, as the thesis
/// draws them).
fn parameter_axis(name: &str) -> (String, (f64, &'static str)) {
    let deg = (180.0 / std::f64::consts::PI, " deg");
    let (words, scale) = match name {
        "beta" => ("upwind angle beta [deg]", deg),
        "d_gap" => ("spiral gap d_gap [m]", (1.0, " m")),
        "d_cast" => ("cast distance d_cast [m]", (1.0, " m")),
        "d_lost" => ("plume lost distance d_lost [m]", (1.0, " m")),
        "sigma_a" => ("wind sensor noise sigma_a [m/s]", (1.0, " m/s")),
        "speed" => ("robot speed [m/s]", (1.0, " m/s")),
        "team_size" => ("robots per team", (1.0, "")),
        "threshold" => ("odor threshold [sensor counts]", (1.0, "")),
        "threshold_alpha" => ("adaptive threshold alpha", (1.0, "")),
        "threshold_beta" => ("adaptive threshold beta", (1.0, "")),
        "threshold_delta" => ("adaptive threshold delta [counts]", (1.0, "")),
        "wind_resolution" => ("wind sensor resolution [deg]", deg),
        "wind_uniform_error" => ("wind sensor uniform error [deg]", deg),
        "formation_spacing" => ("formation spacing [m]", (1.0, " m")),
        "plume_width" => ("plume width [m]", (1.0, " m")),
        other => return (other.to_string(), (1.0, "")),
    };
    (words.to_string(), scale)
}

/// The mean of `c`'s d_o with its t interval, `None` below
/// [`MIN_SUCCESSES`].
fn drawn_overhead(c: &ConfigurationStatistics) -> Option<MeanInterval> {
    if c.distance_overhead_n < MIN_SUCCESSES {
        return None;
    }
    let mean = c.distance_overhead_mean?;
    let t = c.distance_overhead_ci.iter().find(|i| i.method == "t");
    Some(MeanInterval {
        mean,
        lower: t.map_or(f64::NAN, |i| i.lower),
        upper: t.map_or(f64::NAN, |i| i.upper),
    })
}

/// What a figure draws of configuration `c`: its success rate with its
/// Wilson interval, its d_o with its t interval unless left out.
pub(super) fn drawn_result(c: &ConfigurationStatistics) -> ConfigurationResult {
    ConfigurationResult {
        configuration: c.configuration.clone(),
        runs: c.runs,
        successes: c.successes,
        success_rate: c.success_rate,
        success_interval: c.success_rate_ci.as_ref().map(|i| (i.lower, i.upper)),
        distance_overhead: drawn_overhead(c),
    }
}

/// The group mean of related configurations (the thesis's Figure 3.22):
/// the mean d_o of the pooled successful runs of those whose d_o is drawn,
/// with its t interval; `None` where none is drawn.
pub(super) fn group_mean(
    analysis: &Analysis,
    configurations: &[&ConfigurationStatistics],
) -> Option<MeanInterval> {
    let pooled: Vec<f64> = configurations
        .iter()
        .filter(|c| drawn_overhead(c).is_some())
        .flat_map(|c| c.distance_overheads.iter().copied())
        .collect();
    if pooled.is_empty() {
        return None;
    }
    let t = crate::stats::t_interval(&pooled, analysis.level);
    Some(MeanInterval {
        mean: crate::stats::mean(&pooled),
        lower: t.as_ref().map_or(f64::NAN, |i| i.lower),
        upper: t.as_ref().map_or(f64::NAN, |i| i.upper),
    })
}

/// A sweep's chart: each configuration's point; with several series, each
/// one's group mean (the pooled successful runs of its drawn
/// configurations, with their t interval).
pub(crate) fn sweep_chart(analysis: &Analysis, sweep: &Sweep) -> SweepChart {
    let find = |name: &str| {
        analysis
            .configurations
            .iter()
            .find(|c| c.configuration == name)
    };
    let (x_label, (scale, _)) = parameter_axis(&sweep.parameter);
    let series = sweep
        .series
        .iter()
        .map(|(name, members)| {
            let configurations: Vec<(f64, &ConfigurationStatistics)> = members
                .iter()
                .filter_map(|(x, n)| find(n).map(|c| (*x, c)))
                .collect();
            let statistics: Vec<&ConfigurationStatistics> =
                configurations.iter().map(|(_, c)| *c).collect();
            let group_mean = if sweep.series.len() > 1 {
                group_mean(analysis, &statistics)
            } else {
                None
            };
            SweepSeries {
                name: name.clone(),
                points: configurations
                    .iter()
                    .map(|(x, c)| SweepPoint {
                        x: x * scale,
                        result: drawn_result(c),
                    })
                    .collect(),
                group_mean,
            }
        })
        .collect();
    SweepChart {
        title: format!(
            "{} over {}: d_o ({:.0} % t), success rate (Wilson)",
            sweep.algorithm,
            x_label.split(" [").next().unwrap_or(&x_label),
            analysis.level * 100.0
        ),
        x_label,
        series,
        left_out: left_out_rule(),
    }
}

/// The legend's words for a configuration whose d_o is left out.
pub(super) fn left_out_rule() -> String {
    format!("d_o left out: fewer than {MIN_SUCCESSES} successful runs")
}

/// `name` as part of a figure's file name: letters and digits kept, any
/// other character a `-`.
pub(super) fn file_part(name: &str) -> String {
    name.chars()
        .map(|c| if c.is_ascii_alphanumeric() { c } else { '-' })
        .collect()
}

/// The file stem of a sweep's figure.
fn stem(sweep: &Sweep) -> String {
    format!(
        "sweep-{}-{}",
        file_part(&sweep.algorithm),
        file_part(&sweep.parameter)
    )
}

/// Every sweep's figure (`sweep-ALGORITHM-PARAMETER`).
pub(super) fn sweep_figures(
    analysis: &Analysis,
    dir: &Path,
) -> Result<Vec<PathBuf>, AnalysisError> {
    let mut files = Vec::new();
    for sweep in find_sweeps(analysis) {
        files.extend(sweep_chart(analysis, &sweep).write(&dir.join(stem(&sweep)))?);
    }
    Ok(files)
}

/// The report's words on its sweep figures: which sweeps were found, how,
/// and the rule for the d_o left out, as HTML; empty without a sweep.
pub(super) fn sweep_notes(analysis: &Analysis) -> String {
    let sweeps = find_sweeps(analysis);
    if sweeps.is_empty() {
        return String::new();
    }
    let mut h = String::from("<h2>Parameter sweeps</h2>\n<p>A sweep is found from the configurations: those of one algorithm whose recorded parameters agree on all but one numeric parameter form a series over it (configurations at the same value are told apart by their labels with the numbers taken out). Each sweep figure draws the mean distance overhead of the successful runs with its t interval above, and the success rate with its Wilson interval below, on the parameter's value.</p>\n");
    let _ = writeln!(
        h,
        "<p><b>Left out:</b> a configuration with fewer than {MIN_SUCCESSES} successful runs has no d_o point (a grey cross marks it; its success rate is drawn): with 2 runs the {:.0} % t interval is 12.7 standard errors wide each side, with 3 it is 4.3, so one poorly measured point would set the axis and hide the rest (the thesis leaves such a bar out of Figure 3.7 C). Where a figure has several series, each one's <b>group mean</b> (a line on a band) is the mean of all successful runs of its drawn configurations with their t interval (the thesis's Figure 3.22).</p>\n<ul>",
        analysis.level * 100.0
    );
    for s in &sweeps {
        let left_out: Vec<&str> = s
            .series
            .iter()
            .flat_map(|(_, m)| m.iter())
            .filter(|(_, n)| {
                analysis
                    .configurations
                    .iter()
                    .find(|c| &c.configuration == n)
                    .is_some_and(|c| drawn_overhead(c).is_none())
            })
            .map(|(_, n)| n.as_str())
            .collect();
        let series: Vec<String> = s
            .series
            .iter()
            .map(|(name, m)| format!("{} ({} configurations)", html_escape(name), m.len()))
            .collect();
        let _ = write!(
            h,
            "<li><b>{}</b> over <b>{}</b>: {}",
            html_escape(&s.algorithm),
            html_escape(&parameter_axis(&s.parameter).0),
            series.join(", ")
        );
        if !left_out.is_empty() {
            let _ = write!(
                h,
                "; d_o left out of {}",
                left_out
                    .iter()
                    .map(|n| html_escape(n))
                    .collect::<Vec<_>>()
                    .join(", ")
            );
        }
        h += "</li>\n";
    }
    h += "</ul>\n";
    h
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn label_patterns_take_the_numbers_out() {
        assert_eq!(label_pattern("D-dgap-0.05"), "D-dgap-*");
        assert_eq!(label_pattern("E-dlost-1.20"), "E-dlost-*");
        assert_eq!(label_pattern("beta-25-n1"), "beta-*-n*");
        assert_eq!(label_pattern("none-beta-0.1"), "none-beta-*");
        assert_eq!(label_pattern("A"), "A");
        assert_eq!(label_pattern("x.y"), "x.y");
    }

    #[test]
    fn repeats_are_split_by_label_and_lone_values_dropped() {
        let members = vec![
            (0.222, "D-dgap-0.22"),
            (0.1, "D-dgap-0.10"),
            (0.222, "E-dlost-0.61"),
            (0.3, "D-dgap-0.30"),
            (0.222, "F-sigma-0.10"),
        ];
        let parts = split_repeats(members);
        let d = parts.iter().find(|p| p.0 == "D-dgap-*").unwrap();
        assert_eq!(
            d.1,
            vec![
                (0.1, "D-dgap-0.10"),
                (0.222, "D-dgap-0.22"),
                (0.3, "D-dgap-0.30")
            ]
        );
        assert!(parts
            .iter()
            .filter(|p| p.0 != "D-dgap-*")
            .all(|p| p.1.len() == 1));
        // Without a repeat, the class stays whole whatever the labels.
        let parts = split_repeats(vec![(0.2, "B"), (0.1, "A"), (0.3, "C")]);
        assert_eq!(
            parts,
            vec![(String::new(), vec![(0.1, "A"), (0.2, "B"), (0.3, "C")])]
        );
    }
}
