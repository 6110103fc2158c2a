//! The theory-beside-runs chart (the thesis's Figures 3.13-3.16): written
//! as SVG and PNG, the density shaded in greys, its numbers as CSV.

use charts::{BoxSummary, DistributionChart, DistributionGroup, Figure, FigureError};

/// A triangle density from 1 to 1.4 peaking at 1.2, 0.01 apart.
fn triangle() -> Vec<(f64, f64)> {
    (0..40)
        .map(|k| {
            let v = 1.0 + 0.005 + 0.01 * k as f64;
            (v, (0.2 - (v - 1.2).abs()).max(0.0) * 25.0)
        })
        .collect()
}

fn chart() -> DistributionChart {
    DistributionChart {
        title: "casting: theory and runs".into(),
        y_label: "distance overhead".into(),
        groups: vec![
            DistributionGroup {
                name: "A-beta-05".into(),
                density: triangle(),
                mean: Some(1.2),
                ideal: Some(1.18),
                runs: vec![1.1, 1.22, 1.25],
                runs_box: Some(BoxSummary {
                    q1: 1.15,
                    median: 1.22,
                    q3: 1.24,
                    whisker_low: 1.1,
                    whisker_high: 1.25,
                    outliers: vec![],
                }),
            },
            DistributionGroup {
                name: "A, \"10\"".into(),
                mean: Some(1.3),
                ideal: Some(1.25),
                ..Default::default()
            },
        ],
        y_floor: Some(1.0),
        ideal_label: "ideal wind sensor (eq. 3.5)".into(),
    }
}

#[test]
fn the_density_is_shaded_darkest_at_its_peak() {
    let dir = tempfile::tempdir().unwrap();
    let files = chart().write(&dir.path().join("theory")).unwrap();
    let png = std::fs::read(&files[1]).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    let svg = std::fs::read_to_string(&files[0]).unwrap();
    assert!(svg.contains("A-beta-05") && svg.contains("ideal wind sensor (eq. 3.5)"));
    // Grey fills (r = g = b < 255), the darkest (the peak's row) at 80.
    let greys: Vec<u8> = svg
        .match_indices("fill=\"#")
        .filter_map(|(i, _)| {
            let hex = &svg[i + 7..i + 13];
            let v = |k: usize| u8::from_str_radix(&hex[k..k + 2], 16).ok();
            let (r, g, b) = (v(0)?, v(2)?, v(4)?);
            (r == g && g == b && r < 255 && r > 0).then_some(r)
        })
        .collect();
    assert!(greys.len() > 10, "{greys:?}");
    assert_eq!(greys.iter().min(), Some(&80));
}

#[test]
fn its_numbers_are_csv() {
    let csv = chart().data_csv();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines[0], "group,kind,value,density");
    assert_eq!(
        lines
            .iter()
            .filter(|l| l.starts_with("A-beta-05,density,"))
            .count(),
        40
    );
    assert!(lines.contains(&"A-beta-05,mean,1.2,"));
    assert!(lines.contains(&"A-beta-05,ideal,1.18,"));
    assert!(lines.contains(&"A-beta-05,run,1.22,"));
    assert!(lines.contains(&"\"A, \"\"10\"\"\",ideal,1.25,"));
    assert_eq!(lines.len(), 1 + 40 + 2 + 3 + 2);
}

#[test]
fn nothing_to_draw_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let empty = DistributionChart {
        title: "t".into(),
        y_label: "y".into(),
        groups: vec![DistributionGroup::default()],
        y_floor: None,
        ideal_label: String::new(),
    };
    let e = empty.write(&dir.path().join("none")).unwrap_err();
    assert!(matches!(e, FigureError::Empty { .. }), "{e}");
    assert!(!dir.path().join("none.svg").exists());
}
