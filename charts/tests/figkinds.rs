//! The sweep, team-arrow and shaded trajectory charts: each draws, its
//! data CSV has a row per drawn value, and what it marks is in the SVG.

use charts::{
    CategoryGroup, CategoryPanelChart, ConfigurationResult, Figure, FloorObstacle, MeanInterval,
    Shading, SweepChart, SweepPoint, SweepSeries, TeamArrow, TeamArrowChart, TeamArrowGroup,
    TrajectoryChart,
};

fn point(x: f64, successes: usize, d_o: Option<f64>) -> SweepPoint {
    SweepPoint {
        x,
        result: result(&format!("c-{x}"), successes, d_o),
    }
}

fn result(configuration: &str, successes: usize, d_o: Option<f64>) -> ConfigurationResult {
    ConfigurationResult {
        configuration: configuration.into(),
        runs: 10,
        successes,
        success_rate: successes as f64 / 10.0,
        success_interval: Some((0.1, 0.9)),
        distance_overhead: d_o.map(|m| MeanInterval {
            mean: m,
            lower: m - 0.25,
            upper: m + 0.25,
        }),
    }
}

fn sweep() -> SweepChart {
    SweepChart {
        title: "surge-spiral over d_gap".into(),
        x_label: "spiral gap d_gap [m]".into(),
        series: vec![
            SweepSeries {
                name: "none-beta-*".into(),
                points: vec![point(0.1, 9, Some(1.25)), point(0.4, 8, Some(1.1))],
                group_mean: Some(MeanInterval {
                    mean: 1.15,
                    lower: 1.1,
                    upper: 1.2,
                }),
            },
            SweepSeries {
                name: "A-beta-*".into(),
                points: vec![point(0.1, 2, None), point(0.4, 7, Some(1.4))],
                group_mean: None,
            },
        ],
        left_out: "d_o left out: fewer than 3 successful runs".into(),
    }
}

#[test]
fn a_sweep_draws_both_panels_and_its_data() {
    let dir = tempfile::tempdir().unwrap();
    let chart = sweep();
    let files = chart.write(&dir.path().join("sweep")).unwrap();
    let svg = std::fs::read_to_string(&files[0]).unwrap();
    for text in [
        "none-beta-*",
        "A-beta-*",
        "spiral gap d_gap [m]",
        "success rate",
        "distance overhead d_o",
        "d_o left out: fewer than 3 successful runs",
    ] {
        assert!(svg.contains(text), "{text}");
    }
    let csv = chart.data_csv();
    let lines: Vec<&str> = csv.lines().collect();
    // Header, four points, one group mean.
    assert_eq!(lines.len(), 6, "{csv}");
    assert!(lines[0].starts_with("kind,series,configuration,x,"));
    assert_eq!(
        lines[1],
        "point,none-beta-*,c-0.1,0.1,10,9,0.9,0.1,0.9,1.25,1,1.5,true"
    );
    assert!(lines.contains(&"point,A-beta-*,c-0.1,0.1,10,2,0.2,0.1,0.9,,,,false"));
    assert!(lines.contains(&"group_mean,none-beta-*,,,20,17,,,,1.15,1.1,1.2,true"));

    // Nothing left out: no left-out mark in the legend.
    let mut all = sweep();
    all.series[1].points[0].result.distance_overhead = Some(MeanInterval {
        mean: 1.3,
        lower: f64::NAN,
        upper: f64::NAN,
    });
    let files = all.write(&dir.path().join("all")).unwrap();
    let svg = std::fs::read_to_string(&files[0]).unwrap();
    assert!(!svg.contains("d_o left out"));
    // No finite x: nothing to draw.
    let empty = SweepChart {
        series: vec![SweepSeries {
            name: "x".into(),
            points: vec![point(f64::NAN, 1, None)],
            group_mean: None,
        }],
        ..sweep()
    };
    assert!(empty.write(&dir.path().join("empty")).is_err());
}

#[test]
fn team_arrows_draw_a_head_per_arrow_and_their_rows() {
    let dir = tempfile::tempdir().unwrap();
    let chart = TeamArrowChart {
        title: "teams".into(),
        groups: vec![
            TeamArrowGroup {
                name: "beta-25-n1".into(),
                single: 1.6,
                teams: vec![
                    TeamArrow {
                        team: "beta-25-n2".into(),
                        team_size: 2,
                        expected: 1.3,
                        measured: 1.5,
                    },
                    TeamArrow {
                        team: "beta-25-n5".into(),
                        team_size: 5,
                        expected: 1.1,
                        measured: 1.45,
                    },
                ],
            },
            // No single-robot value: not drawn.
            TeamArrowGroup {
                name: "lost".into(),
                single: f64::NAN,
                teams: vec![],
            },
        ],
    };
    let files = chart.write(&dir.path().join("arrows")).unwrap();
    let svg = std::fs::read_to_string(&files[0]).unwrap();
    assert!(svg.contains("beta-25-n1") && !svg.contains(">lost<"));
    // Long arrows: a thin and a thick head per team.
    assert_eq!(svg.matches("<polygon").count(), 4, "{svg}");
    let csv = chart.data_csv();
    assert_eq!(
        csv,
        "single,team,team_size,single_distance_overhead,expected_distance_overhead,measured_distance_overhead\n\
         beta-25-n1,beta-25-n2,2,1.6,1.3,1.5\n\
         beta-25-n1,beta-25-n5,5,1.6,1.1,1.45\n"
    );
    let none = TeamArrowChart {
        title: "none".into(),
        groups: vec![],
    };
    assert!(none.write(&dir.path().join("none")).is_err());
}

#[test]
fn shaded_trajectories_have_a_colour_bar_obstacles_and_the_source_path() {
    let shading = Shading {
        label: "odor [counts]".into(),
        low: 200.0,
        high: 600.0,
        sqrt: false,
        thresholds: vec![300.0, 300.0],
    };
    assert_eq!(shading.shade(300.0), 0.25);
    assert_eq!(shading.shade(100.0), 0.0);
    assert_eq!(shading.shade(f64::NAN), 0.0);
    let sqrt = Shading {
        sqrt: true,
        ..shading.clone()
    };
    assert_eq!(sqrt.shade(300.0), 0.5);
    let dir = tempfile::tempdir().unwrap();
    let chart = TrajectoryChart {
        title: "runs".into(),
        arena: (16.0, 4.0),
        source: (1.0, 2.0, 0.12),
        paths: vec![
            vec![(15.0, 2.0, 200.0), (8.0, 2.5, 300.0)],
            vec![(14.0, 2.0, 600.0)],
        ],
        wind_rad: vec![0.0, 0.0],
        shading: Some(shading),
        obstacles: vec![
            FloorObstacle {
                outline: vec![(5.0, 1.8), (5.4, 1.8), (5.4, 2.2), (5.0, 2.2)],
                tall: true,
            },
            FloorObstacle {
                outline: vec![(9.0, 1.0), (9.5, 1.0), (9.5, 1.2)],
                tall: false,
            },
        ],
        source_path: vec![(1.0, 2.0), (1.0, 2.46), (1.0, 1.54)],
    };
    let files = chart.write(&dir.path().join("runs")).unwrap();
    let svg = std::fs::read_to_string(&files[0]).unwrap();
    for text in [
        "odor [counts]",
        "thick mark: plume threshold 300",
        "dark: tall obstacle",
        "light: surface obstacle",
        "blue line: the moving source",
    ] {
        assert!(svg.contains(text), "{text}");
    }
    assert_eq!(svg.matches("<polygon").count(), 2, "the two obstacles");
    let csv = chart.data_csv();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines[0], "path,x_m,y_m,value,shade");
    assert_eq!(lines.len(), 4);
    assert_eq!(lines[2], "0,8,2.5,300,0.25");
    assert_eq!(lines[3], "1,14,2,600,1");
    // Without shading, no colour bar: the figure keeps its old height.
    let plain = TrajectoryChart {
        shading: None,
        ..chart.clone()
    };
    let files = plain.write(&dir.path().join("plain")).unwrap();
    let svg_plain = std::fs::read_to_string(&files[0]).unwrap();
    assert!(!svg_plain.contains("odor [counts]"));
    let height = |svg: &str| -> u32 {
        svg.split("height=\"")
            .nth(1)
            .unwrap()
            .split('"')
            .next()
            .unwrap()
            .parse()
            .unwrap()
    };
    assert!(height(&svg) > height(&svg_plain));
}

fn by_obstacle() -> CategoryPanelChart {
    CategoryPanelChart {
        title: "surge-spiral by obstacles".into(),
        groups: vec![
            CategoryGroup {
                name: "none".into(),
                configurations: vec![
                    result("none-beta-0.1", 9, Some(1.3)),
                    result("none-beta-0.4", 8, Some(1.2)),
                ],
                group_mean: Some(MeanInterval {
                    mean: 1.25,
                    lower: 1.1,
                    upper: 1.4,
                }),
            },
            CategoryGroup {
                name: "cylinder r 0.2 at (5, 2.18) tall".into(),
                configurations: vec![result("A-beta-0.1", 2, None)],
                group_mean: None,
            },
        ],
        left_out: "d_o left out: fewer than 3 successful runs".into(),
    }
}

#[test]
fn a_category_panel_draws_both_bars_its_groups_and_its_data() {
    let dir = tempfile::tempdir().unwrap();
    let chart = by_obstacle();
    let files = chart.write(&dir.path().join("categories")).unwrap();
    let svg = std::fs::read_to_string(&files[0]).unwrap();
    for text in [
        "success rate",
        "d_o of successful runs",
        "group mean d_o (interval)",
        "d_o left out: fewer than 3 successful runs",
        // The group's name wrapped onto lines under its bar.
        "cylinder r",
        "tall",
    ] {
        assert!(svg.contains(text), "{text}");
    }
    let csv = chart.data_csv();
    let lines: Vec<&str> = csv.lines().collect();
    // Header, three configurations, one group mean.
    assert_eq!(lines.len(), 5, "{csv}");
    assert_eq!(
        lines[1],
        "configuration,none,none-beta-0.1,10,9,0.9,0.1,0.9,1.3,1.05,1.55,true"
    );
    assert_eq!(lines[3], "group_mean,none,,20,17,,,,1.25,1.1,1.4,true");
    assert_eq!(
        lines[4],
        "configuration,\"cylinder r 0.2 at (5, 2.18) tall\",A-beta-0.1,10,2,0.2,0.1,0.9,,,,false"
    );
    // Nothing left out and no group mean: neither in the legend.
    let mut plain = by_obstacle();
    plain.groups[0].group_mean = None;
    plain.groups[1].configurations[0].distance_overhead = Some(MeanInterval {
        mean: 1.5,
        lower: f64::NAN,
        upper: f64::NAN,
    });
    let files = plain.write(&dir.path().join("plain")).unwrap();
    let svg = std::fs::read_to_string(&files[0]).unwrap();
    assert!(!svg.contains("d_o left out") && !svg.contains("group mean"));
    let empty = CategoryPanelChart {
        groups: vec![],
        ..by_obstacle()
    };
    assert!(empty.write(&dir.path().join("empty")).is_err());
}
