//! Configurations that differ by a category, not a number (the obstacles,
//! the obstacle handling, the algorithm, any parameter recorded in
//! words): the thesis's Figures 3.22-3.24, d_o with its interval and the
//! success rate in one panel, the configurations grouped by the category
//! with each group's mean d_o across its configurations.
//!
//! The category is found from the configurations' settings
//! ([`super::sweep`]'s, so a parameter a configuration's runs disagree on
//! is no part of it): of the fields in words whose values differ between
//! the configurations, the one with the fewest values groups them (ties
//! go to the obstacle handling, then the obstacles, then the algorithm,
//! then by name), so that a campaign of obstacle positions run with two
//! handlings is grouped by handling across the positions. The other
//! differences are told by the configurations' names under their bars.

use std::collections::BTreeSet;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use charts::{CategoryGroup, CategoryPanelChart, Figure};

use super::sweep::{
    drawn_result, file_part, group_mean, left_out_rule, settings, Setting, MIN_SUCCESSES,
};
use super::text::html_escape;
use crate::{Analysis, AnalysisError, ConfigurationStatistics};

/// A figure holds at most this many configurations (a full page's width
/// gives each about 35 pt); an analysis of more is not drawn so.
const MAX_CONFIGURATIONS: usize = 36;

/// The fields that take a tie, in this order (then by name).
const PREFERRED: [&str; 3] = ["obstacle_handling", "obstacles", "algorithm"];

/// The configurations grouped by one category.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Categories {
    /// The field that groups them (`obstacle_handling`, `obstacles`,
    /// `algorithm` or a parameter's name).
    pub field: String,
    /// Each group: the field's value and its configurations, groups in
    /// the order their first configuration has in the figures, the
    /// configurations in that order too.
    pub groups: Vec<(String, Vec<String>)>,
}

/// A configuration's value of `field`: its algorithm, or a text of its
/// setting; `None` where its runs disagree or do not record it.
fn value_of<'a>(setting: &'a Setting, field: &str) -> Option<&'a str> {
    if field == "algorithm" {
        setting.algorithm.as_deref()
    } else {
        setting.texts.get(field).map(String::as_str)
    }
}

/// The category that groups the analysed configurations, if they differ
/// by one (see the module's documentation).
pub(crate) fn find_categories(analysis: &Analysis) -> Option<Categories> {
    let settings = settings(analysis);
    let order = analysis.figure_order();
    if order.len() < 2 || order.len() > MAX_CONFIGURATIONS {
        return None;
    }
    let of = |name: &String| settings.get(name.as_str());
    let fields: BTreeSet<&str> = std::iter::once("algorithm")
        .chain(
            order
                .iter()
                .filter_map(of)
                .flat_map(|s| s.texts.keys().map(String::as_str)),
        )
        .collect();
    let rank = |field: &str| {
        PREFERRED
            .iter()
            .position(|p| *p == field)
            .unwrap_or(PREFERRED.len())
    };
    let field = fields
        .into_iter()
        .filter_map(|field| {
            let values: BTreeSet<Option<&str>> = order
                .iter()
                .map(|n| of(n).and_then(|s| value_of(s, field)))
                .collect();
            (values.len() >= 2).then_some((values.len(), rank(field), field))
        })
        .min()?
        .2;
    let mut groups: Vec<(String, Vec<String>)> = Vec::new();
    for name in &order {
        let value = of(name)
            .and_then(|s| value_of(s, field))
            .map_or_else(|| format!("({field} not one value)"), str::to_string);
        match groups.iter_mut().find(|g| g.0 == value) {
            Some(g) => g.1.push(name.clone()),
            None => groups.push((value, vec![name.clone()])),
        }
    }
    Some(Categories {
        field: field.to_string(),
        groups,
    })
}

/// The chart of `categories`: each configuration's bars; each group of
/// two or more configurations with its group mean.
pub(crate) fn category_chart(analysis: &Analysis, categories: &Categories) -> CategoryPanelChart {
    let find = |name: &String| {
        analysis
            .configurations
            .iter()
            .find(|c| &c.configuration == name)
    };
    let groups = categories
        .groups
        .iter()
        .map(|(value, members)| {
            let statistics: Vec<&ConfigurationStatistics> =
                members.iter().filter_map(find).collect();
            CategoryGroup {
                name: value.clone(),
                configurations: statistics.iter().map(|c| drawn_result(c)).collect(),
                group_mean: if statistics.len() > 1 {
                    group_mean(analysis, &statistics)
                } else {
                    None
                },
            }
        })
        .collect();
    CategoryPanelChart {
        title: format!(
            "by {}: d_o ({:.0} % t), success rate (Wilson); group means",
            categories.field,
            analysis.level * 100.0
        ),
        groups,
        left_out: left_out_rule(),
    }
}

/// The file stem of the figure (`categories-FIELD`).
fn stem(categories: &Categories) -> String {
    format!("categories-{}", file_part(&categories.field))
}

/// The category figure, where the configurations differ by a category.
pub(super) fn category_figures(
    analysis: &Analysis,
    dir: &Path,
) -> Result<Vec<PathBuf>, AnalysisError> {
    let Some(categories) = find_categories(analysis) else {
        return Ok(Vec::new());
    };
    Ok(category_chart(analysis, &categories).write(&dir.join(stem(&categories)))?)
}

/// The report's words on the category figure: the grouping, the rule, as
/// HTML; empty without one.
pub(super) fn category_notes(analysis: &Analysis) -> String {
    let Some(categories) = find_categories(analysis) else {
        return String::new();
    };
    let mut h = String::from("<h2>Configurations by category</h2>\n");
    let _ = writeln!(
        h,
        "<p>The configurations differ by <b>{field}</b> (of the fields recorded in words, the one with the fewest values), so figure <code>{stem}</code> groups them by it: each configuration's mean distance overhead of its successful runs with its {level:.0} % t interval and its success rate with its Wilson interval (grey, right axis) side by side, as the thesis's Figures 3.22-3.24. A group of several configurations has its <b>group mean</b> (a line on its band): the mean of all successful runs of its drawn configurations with their t interval. A configuration with fewer than {MIN_SUCCESSES} successful runs has no d_o bar (a grey cross marks it), by the rule of the parameter sweeps.</p>\n<ul>",
        field = html_escape(&categories.field),
        stem = html_escape(&stem(&categories)),
        level = analysis.level * 100.0,
    );
    for (value, members) in &categories.groups {
        let _ = writeln!(
            h,
            "<li><b>{}</b>: {}</li>",
            html_escape(value),
            members
                .iter()
                .map(|m| html_escape(m))
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    h += "</ul>\n";
    h
}
