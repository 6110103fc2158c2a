//! The published numbers the report compares against: Table 3.1 of the
//! thesis (Lochmatter 2010), real Khepera III robots in the wind tunnel.

/// One configuration's row of the thesis's Table 3.1 (20 runs each; means
/// other than the success rate over the successful runs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ThesisRow {
    /// The configuration's letter, `A` to `G` (as the shipped `table-3-1`
    /// sweep names them).
    pub configuration: &'static str,
    /// Successful runs over all runs, 0 to 1.
    pub success_rate: f64,
    /// Mean distance overhead d_o = d_t / d_u (dimensionless).
    pub distance_overhead: f64,
    /// Mean travelled distance d_t, metres.
    pub travelled_distance_m: f64,
    /// Mean time to target, seconds.
    pub time_to_target_s: f64,
    /// Mean share of the run's time spent in the plume, 0 to 1.
    pub ratio_in_plume: f64,
    /// Mean upwind speed d_u / time, metres per second.
    pub upwind_speed_m_s: f64,
    /// Mean robot speed d_t / time, metres per second.
    pub mean_speed_m_s: f64,
}

/// The campaign of the shipped sweep that re-simulates Table 3.1
/// (`sim/sweeps/table-3-1.toml`): a report of only its runs sets them
/// beside [`THESIS_TABLE_3_1`].
pub const THESIS_CAMPAIGN: &str = "table-3-1";

#[allow(clippy::too_many_arguments)] // one argument per column of the table
const fn row(
    configuration: &'static str,
    success_rate: f64,
    distance_overhead: f64,
    travelled_distance_m: f64,
    time_to_target_s: f64,
    ratio_in_plume: f64,
    upwind_speed_m_s: f64,
    mean_speed_m_s: f64,
) -> ThesisRow {
    ThesisRow {
        configuration,
        success_rate,
        distance_overhead,
        travelled_distance_m,
        time_to_target_s,
        ratio_in_plume,
        upwind_speed_m_s,
        mean_speed_m_s,
    }
}

/// Table 3.1 of the thesis: configurations A to G, as published.
pub const THESIS_TABLE_3_1: [ThesisRow; 7] = [
    row("A", 0.90, 1.1638, 17.08, 179.9, 0.788, 0.083, 0.096),
    row("B", 1.00, 1.4323, 21.08, 231.2, 0.633, 0.064, 0.091),
    row("C", 0.85, 1.6256, 23.90, 263.3, 0.581, 0.056, 0.091),
    row("D", 1.00, 1.1429, 16.65, 161.2, 0.820, 0.091, 0.103),
    row("E", 0.864, 1.1211, 16.36, 165.4, 0.834, 0.089, 0.099),
    row("F", 0.90, 1.102, 16.08, 162.1, 0.847, 0.090, 0.099),
    row("G", 0.40, 1.0585, 15.33, 152.0, 0.869, 0.096, 0.101),
];
