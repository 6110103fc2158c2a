//! The report's new figure kinds on tiny runs of the shipped sweeps: the
//! sweep figures find the swept parameters of `figure-3-8.toml` (d_gap,
//! d_lost, sigma_a) and of `obstacles-figure-3-22.toml` (the adaptive
//! threshold's beta, one series per obstacle setting); `--trajectories`
//! picks the shown runs and draws their obstacles; measured teams get
//! their arrows.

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
