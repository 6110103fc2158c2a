//! The thesis's theory beside the runs (3.3): for every configuration the
//! theory covers, the distance overhead's distribution with a noisy wind
//! sensor ([`crate::theory`]) drawn under the measured runs as Figures
//! 3.13, 3.15 and 3.16 draw it, and a table of ideal, theoretical and
//! measured values.

use std::collections::{BTreeMap, HashMap};
use std::fmt::Write;
use std::path::{Path, PathBuf};
use std::sync::{Arc, Mutex, OnceLock};

use charts::{DistributionChart, DistributionGroup, Figure};
use datasets::ParameterValue;
use rayon::prelude::*;

use super::text::html_escape;
use crate::theory::{Grid, LaminarModel, OverheadDistribution, TheoryAlgorithm};
use crate::{Analysis, AnalysisError, ConfigurationStatistics};

/// The lattice the report computes on.
const GRID: Grid = Grid::REPORT;
/// The largest wind angle error the theory is drawn for: a third of the
/// grid's cut-off (beyond, eq. 3.4's small-angle Gaussian and the cut-off
/// no longer describe the sensor).
const MAX_SIGMA_RAD: f64 = GRID.angle_cutoff_rad / 3.0;
/// The shading's bins (of d_o), coarser than the computation's.
const SHADE_BIN: f64 = 0.005;

/// One configuration the theory covers, with its model and distribution.
struct Covered<'a> {
    statistics: &'a ConfigurationStatistics,
    model: LaminarModel,
    /// The wind speed its runs record, m/s (eq. 3.4's, sigma_a over it).
    wind_m_s: f64,
    distribution: Arc<OverheadDistribution>,
    /// Which figure it goes in (its algorithm and the label's first part,
    /// `A` of `A-beta-05`, the thesis's panels).
    panel: String,
}

/// The overlay figures, one per panel; none where the theory covers no
/// configuration.
pub(super) fn theory_figures(
    analysis: &Analysis,
    dir: &Path,
) -> Result<Vec<PathBuf>, AnalysisError> {
    let covered = covered(analysis)?;
    let mut panels: BTreeMap<&str, Vec<&Covered>> = BTreeMap::new();
    for c in &covered {
        panels.entry(c.panel.as_str()).or_default().push(c);
    }
    let mut files = Vec::new();
    for (panel, members) in panels {
        let algorithm = members[0].model.algorithm.name();
        let ideal = match members[0].model.algorithm {
            TheoryAlgorithm::Casting { .. } => "eq. 3.5",
            TheoryAlgorithm::SurgeSpiral { .. } => "eq. 3.18",
            TheoryAlgorithm::SurgeCast { .. } => "eq. 3.24",
        };
        let groups = members
            .iter()
            .map(|c| {
                let runs = successful_overheads(analysis, &c.statistics.configuration);
                DistributionGroup {
                    name: c.statistics.configuration.clone(),
                    density: c.distribution.density(SHADE_BIN),
                    mean: c.distribution.mean,
                    ideal: Some(c.model.ideal_overhead()),
                    runs_box: crate::stats::tukey_box(&runs),
                    runs,
                }
            })
            .collect();
        let chart = DistributionChart {
            title: format!("{algorithm}: successful runs over the theory (thesis 3.3)"),
            ideal_label: format!("ideal wind sensor ({ideal})"),
            y_label: "distance overhead d_t / d_u".into(),
            groups,
            y_floor: Some(1.0),
        };
        files.extend(chart.write(&dir.join(format!("theory-{}", file_part(panel))))?);
    }
    Ok(files)
}

/// The report's section: the rule, the table; empty where nothing is covered.
pub(super) fn theory_section(analysis: &Analysis) -> Result<String, AnalysisError> {
    let covered = covered(analysis)?;
    let disagreeing = wind_disagreements(analysis);
    if covered.is_empty() && disagreeing.is_empty() {
        return Ok(String::new());
    }
    let mut h = String::from("<h2>Beside the theory (thesis 3.3)</h2>\n");
    let _ = writeln!(
        h,
        "<p>The theory's point robot in a straight plume of width w (the run's, else Table 3.2's {w} m) in laminar wind, each wind reading off by an angle N(0, sigma^2), sigma = sigma_a / U (eq. 3.4), U the mean wind speed the configuration's runs record, the basic pattern repeated until {up} m upwind (eq. 3.17). Ideal: a perfect wind sensor (eqs. 3.5, 3.18, 3.24). Theory: the distribution of whole runs computed on a lattice of {cell} m and angles every {step:.2} degrees cut off at {cut:.0} degrees (the thesis's: 0.01 m and 0.02 degrees). Drawn for single robots running casting, surge-spiral or surge-cast with sigma up to {max:.3} rad and no wind sensor resolution or uniform error; surge-cast's eqs. 3.29-3.30 as read in <code>analysis::theory</code>.</p>",
        w = LaminarModel::THESIS_PLUME_WIDTH_M,
        up = LaminarModel::THESIS_UPWIND_M,
        cell = GRID.cell_m,
        step = GRID.angle_step_rad.to_degrees(),
        cut = GRID.angle_cutoff_rad.to_degrees(),
        max = MAX_SIGMA_RAD,
    );
    h += "<table><tr><th>configuration</th><th>algorithm</th><th>wind U [m/s]</th><th>sigma [rad]</th><th>ideal d_o</th><th>theory: mean d_o</th><th>measured mean d_o</th><th>theory: success</th><th>measured success</th></tr>\n";
    let f = |v: Option<f64>, d: usize| v.map(|x| format!("{x:.d$}")).unwrap_or_else(|| "-".into());
    for c in &covered {
        let _ = writeln!(
            h,
            "<tr><td>{}</td><td>{}</td><td>{}</td><td>{:.3}</td><td>{:.4}</td><td>{}</td><td>{}</td><td>{:.3}</td><td>{:.3}</td></tr>",
            html_escape(&c.statistics.configuration),
            c.model.algorithm.name(),
            c.wind_m_s,
            c.model.sigma_rad,
            c.model.ideal_overhead(),
            f(c.distribution.mean, 4),
            f(c.statistics.distance_overhead_mean, 4),
            c.distribution.success,
            c.statistics.success_rate,
        );
    }
    h += "</table>\n";
    if !disagreeing.is_empty() {
        h += "<p>Not set beside the theory: the runs of ";
        let each: Vec<String> = disagreeing
            .iter()
            .map(|(group, speeds)| {
                let speeds: Vec<String> = speeds.iter().map(|v| format!("{v}")).collect();
                format!(
                    "<b>{}</b> record different wind speeds ({} m/s)",
                    html_escape(group),
                    speeds.join(", ")
                )
            })
            .collect();
        h += &each.join("; ");
        h += ", so that no one sigma stands for them.</p>\n";
    }
    Ok(h)
}

/// The configurations the theory covers, in the figures' order, their
/// distributions computed (once per model in this process).
fn covered(analysis: &Analysis) -> Result<Vec<Covered<'_>>, AnalysisError> {
    let order = analysis.figure_order();
    let mut models: Vec<(&ConfigurationStatistics, LaminarModel, f64)> = Vec::new();
    for name in &order {
        let Some(c) = analysis
            .configurations
            .iter()
            .find(|c| &c.configuration == name)
        else {
            continue;
        };
        if let Some((model, wind_m_s)) = model_of(analysis, name) {
            models.push((c, model, wind_m_s));
        }
    }
    let distributions: Vec<Result<Arc<OverheadDistribution>, AnalysisError>> =
        models.par_iter().map(|(_, m, _)| distribution(m)).collect();
    let mut covered = Vec::new();
    for ((statistics, model, wind_m_s), d) in models.into_iter().zip(distributions) {
        let prefix = statistics
            .configuration
            .split_once('-')
            .map(|(p, _)| p)
            .unwrap_or("");
        covered.push(Covered {
            statistics,
            model,
            wind_m_s,
            distribution: d?,
            panel: if prefix.is_empty() {
                model.algorithm.name().to_string()
            } else {
                format!("{}-{prefix}", model.algorithm.name())
            },
        });
    }
    Ok(covered)
}

/// The wind speeds the runs of `group` record, each once, in order.
fn wind_speeds(analysis: &Analysis, group: &str) -> Vec<f64> {
    let mut speeds: Vec<f64> = analysis
        .records
        .iter()
        .filter(|r| r.group == group)
        .map(|r| r.wind_speed_m_s)
        .collect();
    speeds.sort_by(f64::total_cmp);
    speeds.dedup_by(|a, b| a.to_bits() == b.to_bits());
    speeds
}

/// The groups the theory would cover but for their runs recording
/// different wind speeds, with those speeds.
fn wind_disagreements(analysis: &Analysis) -> Vec<(String, Vec<f64>)> {
    analysis
        .figure_order()
        .into_iter()
        .filter_map(|group| {
            let speeds = wind_speeds(analysis, &group);
            (speeds.len() > 1
                && speeds
                    .iter()
                    .any(|&u| model_at(analysis, &group, u).is_some()))
            .then_some((group, speeds))
        })
        .collect()
}

/// The model of a group whose runs all ran one configuration the theory
/// covers in one wind, with that wind's speed (m/s); `None` otherwise.
fn model_of(analysis: &Analysis, group: &str) -> Option<(LaminarModel, f64)> {
    match wind_speeds(analysis, group)[..] {
        [wind_m_s] => model_at(analysis, group, wind_m_s).map(|m| (m, wind_m_s)),
        _ => None,
    }
}

/// The model of a group whose runs all ran one configuration the theory
/// covers, at wind speed `wind_m_s`; `None` otherwise.
fn model_at(analysis: &Analysis, group: &str, wind_m_s: f64) -> Option<LaminarModel> {
    let mut records = analysis.records.iter().filter(|r| r.group == group);
    let first = records.next()?;
    let same = records.all(|r| r.algorithm == first.algorithm && r.parameters == first.parameters);
    if !same || first.robots.len() != 1 {
        return None;
    }
    let p = &first.parameters;
    let number = |name: &str| match p.get(name) {
        Some(ParameterValue::Number(v)) => Some(*v),
        _ => None,
    };
    // What the theory does not model: a coarse or biased sensor, an
    // adaptive threshold, obstacles' handling, a team.
    let unmodelled = [
        "wind_resolution",
        "wind_uniform_error",
        "threshold_alpha",
        "obstacle_handling",
        "formation_start",
    ];
    if unmodelled.iter().any(|k| p.contains_key(*k))
        || number("team_size").is_some_and(|n| n != 1.0)
    {
        return None;
    }
    let algorithm = match first.algorithm.as_str() {
        "casting" => TheoryAlgorithm::Casting {
            beta_rad: number("beta")?,
        },
        "surge-spiral" => TheoryAlgorithm::SurgeSpiral {
            d_gap_m: number("d_gap")?,
        },
        "surge-cast" => TheoryAlgorithm::SurgeCast {
            d_cast_m: number("d_cast")?,
        },
        _ => return None,
    };
    let model = LaminarModel {
        algorithm,
        d_lost_m: number("d_lost")?,
        plume_width_m: number("plume_width").unwrap_or(LaminarModel::THESIS_PLUME_WIDTH_M),
        sigma_rad: number("sigma_a")? / wind_m_s,
        upwind_m: LaminarModel::THESIS_UPWIND_M,
    };
    (model.validate().is_ok() && model.sigma_rad <= MAX_SIGMA_RAD).then_some(model)
}

/// The model's distribution, computed once per process (the figures and
/// the page both ask).
fn distribution(model: &LaminarModel) -> Result<Arc<OverheadDistribution>, AnalysisError> {
    type Cache = Mutex<HashMap<String, Arc<OverheadDistribution>>>;
    static CACHE: OnceLock<Cache> = OnceLock::new();
    let key = format!("{model:?}");
    let cache = CACHE.get_or_init(Default::default);
    if let Some(d) = cache.lock().expect("cache").get(&key) {
        return Ok(d.clone());
    }
    let d = Arc::new(
        model
            .distribution(&GRID)
            .map_err(|e| AnalysisError::Table(format!("theory: {e}")))?,
    );
    cache.lock().expect("cache").insert(key, d.clone());
    Ok(d)
}

/// The successful runs' distance overheads of a group.
fn successful_overheads(analysis: &Analysis, group: &str) -> Vec<f64> {
    analysis
        .run_metrics
        .iter()
        .filter(|r| r.group == group && r.success)
        .filter_map(|r| r.distance_overhead)
        .collect()
}

/// A panel's name as part of a file name.
fn file_part(panel: &str) -> String {
    panel
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' {
                c
            } else {
                '_'
            }
        })
        .collect()
}
