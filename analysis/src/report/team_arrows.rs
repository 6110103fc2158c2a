//! The teams figure of the thesis's Figure 3.28 b: per single-robot
//! configuration with measured teams ([`crate::TeamCheck`]), its mean d_o,
//! the mean Q_N expected of each team size, and the measured team's mean.

use std::path::{Path, PathBuf};

use charts::{Figure, TeamArrow, TeamArrowChart, TeamArrowGroup};

use crate::{Analysis, AnalysisError};

/// The chart of every team check that has both an expected and a measured
/// mean distance overhead, grouped by its single-robot configuration (in
/// the figures' order), team sizes ascending.
pub(crate) fn team_arrow_chart(analysis: &Analysis) -> TeamArrowChart {
    let mut groups: Vec<TeamArrowGroup> = Vec::new();
    for name in analysis.figure_order() {
        let Some(single) = analysis
            .configurations
            .iter()
            .find(|c| c.configuration == name)
            .and_then(|c| c.distance_overhead_mean)
        else {
            continue;
        };
        let mut teams: Vec<TeamArrow> = analysis
            .team_checks
            .iter()
            .filter(|t| t.single == name)
            .filter_map(|t| {
                Some(TeamArrow {
                    team: t.team.clone(),
                    team_size: t.team_size,
                    expected: t.expected_mean_distance_overhead?,
                    measured: t.measured_mean_distance_overhead?,
                })
            })
            .collect();
        if teams.is_empty() {
            continue;
        }
        teams.sort_by_key(|t| t.team_size);
        groups.push(TeamArrowGroup {
            name,
            single,
            teams,
        });
    }
    TeamArrowChart {
        title:
            "teams without collaboration: single robot -> expected Q_N -> measured team (mean d_o)"
                .into(),
        groups,
    }
}

/// `team-arrows`, where the analysis has a measured team beside its
/// expectation.
pub(super) fn team_arrows(analysis: &Analysis, dir: &Path) -> Result<Vec<PathBuf>, AnalysisError> {
    let chart = team_arrow_chart(analysis);
    if chart.groups.is_empty() {
        return Ok(Vec::new());
    }
    Ok(chart.write(&dir.join("team-arrows"))?)
}
