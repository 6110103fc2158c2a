//! The report's new figure kinds on tiny runs of the shipped sweeps: the
//! sweep figures find the swept parameters of `figure-3-8.toml` (d_gap,
//! d_lost, sigma_a) and of `obstacles-figure-3-22.toml` (the adaptive
//! threshold's beta, one series per obstacle setting); `--trajectories`
//! picks the shown runs and draws their obstacles; measured teams get
//! their arrows; the obstacle sweeps' configurations, differing by a
//! category, get one panel grouped by it (obstacles, or the obstacle
//! handling across obstacle positions); and the theory overlay follows the
//! wind speed the runs record (against `analysis::theory` at that speed).

use std::path::Path;

mod common;
use common::{analyze_quickly as analyze, fails, ok_json, s};

/// The shipped sweep `name` with fewer runs per configuration (and, given,
/// a shorter time limit; only its first `configurations`), simulated into
/// `dir/runs`; the runs' folder.
fn tiny_sweep(
    dir: &Path,
    name: &str,
    runs: usize,
    time_limit_s: Option<f64>,
    configurations: Option<usize>,
) -> std::path::PathBuf {
    let shipped = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("sim/sweeps/{name}.toml"));
    let mut text = std::fs::read_to_string(&shipped).unwrap();
    if let Some(n) = configurations {
        if let Some((cut, _)) = text.match_indices("[[configuration]]").nth(n) {
            text.truncate(cut);
        }
    }
    let mut lines: Vec<String> = text
        .lines()
        .map(|l| {
            if l.starts_with("runs_per_configuration") {
                format!("runs_per_configuration = {runs}")
            } else if l.starts_with("runs = ") {
                format!("runs = {runs}")
            } else if l.starts_with("time_limit_s") && time_limit_s.is_some() {
                String::new()
            } else {
                l.to_string()
            }
        })
        .collect();
    if let Some(t) = time_limit_s {
        let defaults = lines.iter().position(|l| l == "[defaults]").unwrap();
        lines.insert(defaults + 1, format!("time_limit_s = {t}"));
    }
    let config = dir.join(format!("{name}.toml"));
    std::fs::write(&config, lines.join("\n")).unwrap();
    let out = dir.join("runs");
    ok_json(&[
        "sim",
        "runs",
        "--config",
        s(&config),
        "--out",
        s(&out),
        "--json",
    ]);
    out
}

/// The text of the report's "Parameter sweeps" section.
fn sweep_section(out: &Path) -> String {
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    let start = html
        .find("<h2>Parameter sweeps</h2>")
        .expect("a sweep section");
    let end = html[start..].find("</ul>").unwrap() + start;
    html[start..end].to_string()
}

/// The text of the report's "Configurations by category" section.
fn category_section(out: &Path) -> String {
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    let start = html
        .find("<h2>Configurations by category</h2>")
        .expect("a category section");
    let end = html[start..].find("</ul>").unwrap() + start;
    html[start..end].to_string()
}

/// The fields of a CSV line (quoted fields as the charts write them).
fn csv_fields(line: &str) -> Vec<String> {
    let (mut fields, mut field, mut quoted) = (Vec::new(), String::new(), false);
    let mut chars = line.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '"' if quoted && chars.peek() == Some(&'"') => {
                field.push('"');
                chars.next();
            }
            '"' => quoted = !quoted,
            ',' if !quoted => fields.push(std::mem::take(&mut field)),
            c => field.push(c),
        }
    }
    fields.push(field);
    fields
}

/// The rows of a figure's CSV as fields, the header's first.
fn csv_rows(csv: &Path) -> Vec<Vec<String>> {
    std::fs::read_to_string(csv)
        .unwrap_or_else(|e| panic!("{}: {e}", csv.display()))
        .lines()
        .map(csv_fields)
        .collect()
}

/// The (group, configuration) of each configuration row of a category
/// figure's CSV, in order.
fn category_rows(csv: &Path) -> Vec<(String, String)> {
    csv_rows(csv)
        .into_iter()
        .filter(|r| r[0] == "configuration")
        .map(|r| (r[1].clone(), r[2].clone()))
        .collect()
}

#[test]
fn the_figure_3_8_sweep_is_found_over_its_three_parameters() {
    let dir = tempfile::tempdir().unwrap();
    let runs = tiny_sweep(dir.path(), "figure-3-8", 3, None, None);
    let out = dir.path().join("report");
    let json = analyze(&runs, &out, &[]);
    let section = sweep_section(&out);
    // One figure per varied parameter, each with its own nine
    // configurations: the centre configuration of E and F (d_gap 0.222)
    // is not drawn in D's series.
    for (stem, axis, series) in [
        ("d-gap", "spiral gap d_gap [m]", "D-dgap-*"),
        ("d-lost", "plume lost distance d_lost [m]", "E-dlost-*"),
        ("sigma-a", "wind sensor noise sigma_a [m/s]", "F-sigma-*"),
    ] {
        let svg =
            std::fs::read_to_string(out.join(format!("figures/sweep-surge-spiral-{stem}.svg")))
                .unwrap_or_else(|e| panic!("sweep-surge-spiral-{stem}.svg: {e}"));
        assert!(svg.contains(axis), "{stem}: the x axis names {axis}");
        assert!(svg.contains(series), "{stem}: the series {series}");
        assert!(
            section.contains(&format!("over <b>{axis}</b>: {series} (9 configurations)")),
            "{section}"
        );
    }
    assert_eq!(
        std::fs::read_dir(out.join("figures"))
            .unwrap()
            .filter(|e| {
                let name = e.as_ref().unwrap().file_name();
                let name = name.to_string_lossy();
                name.starts_with("sweep-") && name.ends_with(".svg")
            })
            .count(),
        3,
        "no sweep over a parameter that did not vary"
    );
    // The rule for the left-out d_o is stated, and each configuration with
    // fewer than 3 successes is named under its sweep.
    assert!(section.contains("fewer than 3 successful runs"));
    for c in json["configurations"].as_array().unwrap() {
        let name = c["configuration"].as_str().unwrap();
        let few = c["distance_overhead_n"].as_u64().unwrap() < 3;
        let named = section.split("d_o left out of ").skip(1).any(|rest| {
            rest.split("</li>")
                .next()
                .unwrap()
                .split(", ")
                .any(|n| n == name)
        });
        // The centre configurations of E and F at d_gap 0.222 are only in
        // their own sweeps, so each name appears at most under one.
        assert_eq!(few, named, "{name}: {section}");
    }
}

#[test]
fn the_figure_3_22_sweep_has_a_series_per_obstacle_and_trajectories_show_them() {
    let dir = tempfile::tempdir().unwrap();
    // Short runs: which parameter is swept does not depend on success.
    let runs = tiny_sweep(dir.path(), "obstacles-figure-3-22", 1, Some(60.0), None);
    let out = dir.path().join("report");
    analyze(
        &runs,
        &out,
        &["--trajectories", "A-beta-0.1-001,B-beta-0.4-001"],
    );
    let section = sweep_section(&out);
    assert!(
        section.contains("over <b>adaptive threshold beta</b>: A-beta-* (2 configurations), B-beta-* (2 configurations), none-beta-* (2 configurations)"),
        "{section}"
    );
    let svg =
        std::fs::read_to_string(out.join("figures/sweep-surge-spiral-threshold-beta.svg")).unwrap();
    assert!(svg.contains("none-beta-*") && svg.contains("adaptive threshold beta"));
    // Every run failed within a minute: no d_o drawn, the left-out mark
    // in the legend.
    assert!(svg.contains("d_o left out: fewer than 3 successful runs"));
    // The configurations differ by their obstacles (a category): one
    // panel of d_o and success-rate bars grouped by obstacle, two betas
    // in each group.
    let section = category_section(&out);
    assert!(section.contains("differ by <b>obstacles</b>"), "{section}");
    assert!(
        section.contains("<li><b>none</b>: none-beta-0.1, none-beta-0.4</li>"),
        "{section}"
    );
    assert!(
        section
            .contains("<li><b>cylinder r 0.2 at (11, 2.18) tall</b>: B-beta-0.1, B-beta-0.4</li>"),
        "{section}"
    );
    let rows = category_rows(&out.join("figures/categories-obstacles.csv"));
    assert_eq!(
        rows,
        // In the figures' order (the configurations' names).
        [
            ("cylinder r 0.2 at (5, 2.18) tall", "A-beta-0.1"),
            ("cylinder r 0.2 at (5, 2.18) tall", "A-beta-0.4"),
            ("cylinder r 0.2 at (11, 2.18) tall", "B-beta-0.1"),
            ("cylinder r 0.2 at (11, 2.18) tall", "B-beta-0.4"),
            ("none", "none-beta-0.1"),
            ("none", "none-beta-0.4"),
        ]
        .map(|(g, c)| (g.to_string(), c.to_string()))
    );
    let svg = std::fs::read_to_string(out.join("figures/categories-obstacles.svg")).unwrap();
    assert!(svg.contains("d_o left out: fewer than 3 successful runs"));
    // The two chosen runs, each with its obstacle (A at x = 5, B at 11),
    // the colour bar with the threshold under them.
    let svg = std::fs::read_to_string(out.join("figures/trajectories.svg")).unwrap();
    assert!(svg.contains("A-beta-0.1, B-beta-0.4: 2 runs"), "title");
    assert!(svg.contains("dark: tall obstacle"));
    assert!(svg.contains("odor [sensor counts as recorded]"));
    assert!(svg.contains("plume threshold"));
    assert_eq!(svg.matches("<polygon").count(), 2, "two obstacles drawn");
    // A run that is not analysed is refused, by name.
    let err = fails(&[
        "analyze",
        s(&runs),
        "--out",
        s(&dir.path().join("refused")),
        "--trajectories",
        "A-beta-0.1-001,no-such-run",
    ]);
    assert!(
        err.contains("--trajectories") && err.contains("no-such-run"),
        "{err}"
    );
}

#[test]
fn measured_teams_get_arrows_from_their_expectation() {
    let dir = tempfile::tempdir().unwrap();
    // beta = 25 deg with 1, 2 and 5 robots.
    let runs = tiny_sweep(dir.path(), "teams-casting", 3, None, Some(3));
    let out = dir.path().join("report");
    let json = analyze(&runs, &out, &[]);
    let checks = json["team_checks"].as_array().unwrap();
    assert_eq!(checks.len(), 2, "n2 and n5 against n1: {json}");
    let svg = std::fs::read_to_string(out.join("figures/team-arrows.svg")).unwrap();
    assert!(svg.contains("beta-25-n1") && svg.contains("single robot: mean d_o"));
}

#[test]
fn obstacle_handlings_are_grouped_across_obstacle_positions() {
    let dir = tempfile::tempdir().unwrap();
    // Obstacle A on the plume's boundary and in its centre (3-23), A with
    // both handlings (3-24) and the surface obstacle C with both: the
    // handling (two values) groups them, the obstacles (three) do not.
    let runs: Vec<std::path::PathBuf> = [
        "obstacles-figure-3-23",
        "obstacles-figure-3-24",
        "obstacles-c",
    ]
    .into_iter()
    .map(|name| {
        let folder = dir.path().join(name);
        std::fs::create_dir_all(&folder).unwrap();
        tiny_sweep(&folder, name, 1, Some(30.0), None)
    })
    .collect();
    let out = dir.path().join("report");
    analyze(&runs[0], &out, &[s(&runs[1]), s(&runs[2])]);
    let section = category_section(&out);
    assert!(
        section.contains("differ by <b>obstacle_handling</b>"),
        "{section}"
    );
    let mut groups: std::collections::BTreeMap<String, Vec<String>> = Default::default();
    for (group, configuration) in
        category_rows(&out.join("figures/categories-obstacle-handling.csv"))
    {
        groups.entry(group).or_default().push(configuration);
    }
    for members in groups.values_mut() {
        members.sort();
    }
    assert_eq!(
        groups,
        [
            (
                "braitenberg",
                &[
                    "A-avoidance",
                    "A-boundary",
                    "A-centre",
                    "C-avoidance",
                    "C-avoidance-default-gain",
                ][..],
            ),
            (
                "wall-following",
                &[
                    "A-wall-following",
                    "C-wall-following",
                    "C-wall-following-default-gain",
                ][..],
            ),
        ]
        .into_iter()
        .map(|(g, m)| (g.to_string(), m.iter().map(|c| c.to_string()).collect()))
        .collect()
    );
}

/// One casting configuration (beta 25 degrees, sigma_a 0.05 m/s, 2 runs
/// of at most 30 s) in a wind of `speed` m/s, labelled `label`, simulated
/// into `dir/LABEL`.
fn casting_in_wind(dir: &Path, label: &str, speed: f64) -> std::path::PathBuf {
    let config = dir.join(format!("{label}.toml"));
    std::fs::write(
        &config,
        format!(
            "name = \"wind-{label}\"\nseed = 11\nruns_per_configuration = 2\n\n[defaults]\nplume = {{ model = \"filament\" }}\nrobot = {{ kind = \"khepera3\" }}\nwind = {{ speed_m_s = {speed:?} }}\nwind_sensor = {{ sigma_a_m_s = 0.05 }}\ntime_limit_s = 30.0\n\n[[configuration]]\nlabel = \"{label}\"\nalgorithm = {{ kind = \"casting\", beta_deg = 25.0, d_lost_m = 0.614 }}\n"
        ),
    )
    .unwrap();
    let out = dir.join(label);
    common::simulate(&config, &out);
    out
}

/// The theory's mean d_o of that casting configuration at a wind angle
/// error of `sigma_rad`, from `analysis::theory` directly.
fn theory_mean(sigma_rad: f64) -> f64 {
    use analysis::theory::{Grid, LaminarModel, TheoryAlgorithm};
    let model = LaminarModel {
        algorithm: TheoryAlgorithm::Casting {
            beta_rad: 25f64.to_radians(),
        },
        d_lost_m: 0.614,
        plume_width_m: LaminarModel::THESIS_PLUME_WIDTH_M,
        sigma_rad,
        upwind_m: LaminarModel::THESIS_UPWIND_M,
    };
    model.distribution(&Grid::REPORT).unwrap().mean.unwrap()
}

#[test]
fn the_theory_overlay_takes_the_wind_speed_from_the_runs() {
    let dir = tempfile::tempdir().unwrap();
    let half = casting_in_wind(dir.path(), "half", 0.5);
    let full = casting_in_wind(dir.path(), "full", 1.0);
    let out = dir.path().join("report");
    analyze(&half, &out, &[s(&full)]);
    // sigma = sigma_a / U (eq. 3.4): 0.1 rad at 0.5 m/s, 0.05 at 1 m/s.
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(
        html.contains("<td>half</td><td>casting</td><td>0.5</td><td>0.100</td>"),
        "the table states the wind"
    );
    assert!(html.contains("<td>full</td><td>casting</td><td>1</td><td>0.050</td>"));
    let means: Vec<(String, f64)> = csv_rows(&out.join("figures/theory-casting.csv"))
        .into_iter()
        .filter(|r| r[1] == "mean")
        .map(|r| (r[0].clone(), r[2].parse().unwrap()))
        .collect();
    // The overlay a 1 m/s wind would draw (the old assumption) is not
    // the half-speed runs'.
    let (at_half, at_full) = (theory_mean(0.1), theory_mean(0.05));
    assert!(
        (at_half - at_full).abs() > 0.005,
        "{at_half} against {at_full}"
    );
    for (group, want) in [("half", at_half), ("full", at_full)] {
        let got = means.iter().find(|m| m.0 == group).unwrap().1;
        assert!(
            (got - want).abs() < 1e-12 * want,
            "{group}: {got}, want {want}"
        );
    }
    // One group of runs in two winds: no one sigma, said so.
    let grouped = dir.path().join("grouped");
    analyze(&half, &grouped, &[s(&full), "--group-by", "algorithm"]);
    let html = std::fs::read_to_string(grouped.join("report.html")).unwrap();
    assert!(
        html.contains("<b>casting</b> record different wind speeds (0.5, 1 m/s)"),
        "the disagreement is stated"
    );
    assert!(!grouped.join("figures/theory-casting.svg").exists());
}
