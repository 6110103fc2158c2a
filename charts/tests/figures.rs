//! Each chart written as SVG and PNG; the equal-aspect floor measured in
//! the drawing.

use charts::{
    BarChart, BoxPlot, BoxSummary, Figure, FigureError, FloorPlan, Histogram, HistogramChart,
    LineChart, Series, TrajectoryChart,
};

#[test]
fn charts_are_written_as_svg_and_png() {
    let dir = tempfile::tempdir().unwrap();
    let bars = BarChart {
        title: "success rate".into(),
        y_label: "rate".into(),
        bars: vec![("casting-beta-05".into(), 0.42), ("B".into(), 0.9)],
        whiskers: vec![],
        dots: vec![],
        y_range: Some((0.0, 1.0)),
    };
    let files = bars.write(&dir.path().join("sub/rate")).unwrap();
    let svg = std::fs::read_to_string(&files[0]).unwrap();
    assert!(
        svg.starts_with("<svg") && svg.contains("success rate") && svg.contains("casting-beta-05")
    );
    let png = std::fs::read(&files[1]).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");

    let line = LineChart {
        title: "odor".into(),
        x_label: "t".into(),
        y_label: "c".into(),
        series: vec![Series {
            name: "robot 0".into(),
            points: vec![(0.0, 1e12), (1.0, f64::NAN), (2.0, 3e13), (3.0, 0.0)],
        }],
        horizontal_line: Some(("threshold".into(), 2e13)),
        log_y: true,
    };
    let files = line.write(&dir.path().join("odor")).unwrap();
    assert!(std::fs::read_to_string(&files[0])
        .unwrap()
        .contains("threshold"));
}

#[test]
fn nothing_to_draw_is_an_error_naming_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let line = LineChart {
        title: "x".into(),
        x_label: "t".into(),
        y_label: "c".into(),
        series: vec![Series {
            name: "r".into(),
            points: vec![(0.0, 0.0), (1.0, -1.0)],
        }],
        horizontal_line: None,
        log_y: true,
    };
    let err = line.write(&dir.path().join("empty")).unwrap_err();
    assert!(matches!(err, FigureError::Empty { .. }));
    assert!(err.to_string().contains("empty") && err.to_string().contains("log axis"));
    assert!(!dir.path().join("empty.svg").exists());
    let bars = BarChart {
        title: "x".into(),
        y_label: "y".into(),
        bars: vec![],
        whiskers: vec![],
        dots: vec![],
        y_range: None,
    };
    assert!(bars.write(&dir.path().join("none")).is_err());
}

#[test]
fn box_plots_draw_the_given_numbers() {
    let dir = tempfile::tempdir().unwrap();
    let a = BoxSummary {
        q1: 3.25,
        median: 5.5,
        q3: 7.75,
        whisker_low: 1.0,
        whisker_high: 9.0,
        outliers: vec![100.0],
    };
    let files = BoxPlot {
        title: "boxes".into(),
        y_label: "d_o".into(),
        groups: vec![("A".into(), Some(a)), ("none".into(), None)],
        y_floor: Some(1.0),
    }
    .write(&dir.path().join("boxes"))
    .unwrap();
    assert_eq!(files.len(), 3);
    let svg = std::fs::read_to_string(&files[0]).unwrap();
    // The names are text lines of their own; an empty group's is not drawn.
    let text = |name: &str| svg.lines().any(|l| l.trim() == name);
    assert!(text("A") && !text("none"), "{svg}");
    let empty = BoxPlot {
        title: "boxes".into(),
        y_label: "d_o".into(),
        groups: vec![("none".into(), None)],
        y_floor: None,
    };
    assert!(matches!(
        empty.write(&dir.path().join("empty")),
        Err(FigureError::Empty { .. })
    ));
}

#[test]
fn histogram_bins_by_hand() {
    // [0, 1) [1, 2) [2, 3]: 3.0 falls in the last bin, NaN nowhere.
    let h = Histogram::new(&[0.0, 0.5, 1.0, 2.9, 3.0, f64::NAN], 0.0, 3.0, 3);
    assert_eq!(h.counts, vec![2, 1, 2]);
    let bins: Vec<(f64, f64, usize)> = h.bins().collect();
    assert_eq!(bins[1], (1.0, 2.0, 1));
}

#[test]
fn an_arena_is_drawn_in_equal_aspect_and_histograms_step() {
    let dir = tempfile::tempdir().unwrap();
    let chart = TrajectoryChart {
        title: "arena".into(),
        arena: (16.0, 4.0),
        source: (1.0, 2.0, 0.12),
        paths: vec![vec![(15.0, 2.0, 0.0), (8.0, 2.5, 0.5), (1.1, 2.0, 1.0)]],
        wind_rad: vec![0.0],
        ..Default::default()
    };
    let files = chart.write(&dir.path().join("arena")).unwrap();
    // Measured in the drawing, not from the figure's own size formula: the
    // floor's outline (the first polyline of five corners) in equal aspect
    // has the floor's proportions in pixels.
    let svg = std::fs::read_to_string(&files[0]).unwrap();
    assert!((outline_aspect(&svg) - 16.0 / 4.0).abs() < 0.02);
    // The wind as recorded: towards +x, said once; no claim of x = 0.
    assert_eq!(svg.matches("wind towards +x").count(), 2, "axis and arrow");
    assert!(!svg.contains("x = 0"));
    // Runs of two directions in one figure say so.
    let mixed = TrajectoryChart {
        wind_rad: vec![0.0, std::f64::consts::PI],
        ..chart.clone()
    };
    let files = mixed.write(&dir.path().join("mixed")).unwrap();
    let svg = std::fs::read_to_string(&files[0]).unwrap();
    assert!(svg.contains("runs with different wind directions: towards +x, towards -x"));
    assert!(svg.contains("wind towards -x"));
    let plan = FloorPlan {
        title: "floor".into(),
        floor: (18.0, 4.0),
        paths: vec![vec![(1.0, 1.0), (2.0, 2.0)]],
        outlines: vec![(
            "cam1".into(),
            vec![(0.5, 0.5), (3.0, 0.5), (3.0, 3.5), (0.5, 3.5), (0.5, 0.5)],
        )],
        marks: vec![(1.0, 1.0)],
        wind_rad: Vec::new(),
    };
    let files = plan.write(&dir.path().join("plan")).unwrap();
    let svg = std::fs::read_to_string(&files[0]).unwrap();
    assert!((outline_aspect(&svg) - 18.0 / 4.0).abs() < 0.02);
    let hist = HistogramChart {
        title: "Q_N".into(),
        x_label: "d_o".into(),
        y_label: "density".into(),
        series: vec![("Q_1".into(), vec![(1.0, 1.1, 2.0), (1.1, 1.2, 8.0)])],
        x_floor: Some(1.0),
    };
    assert_eq!(hist.write(&dir.path().join("q")).unwrap().len(), 3);
}

/// Width over height, in pixels, of the first closed five-point polyline
/// of an SVG (a floor's outline).
fn outline_aspect(svg: &str) -> f64 {
    let outline: Vec<(f64, f64)> = svg
        .split("<polyline")
        .filter_map(|p| p.split("points=\"").nth(1)?.split('"').next())
        .map(|pts| {
            pts.split_whitespace()
                .filter_map(|xy| {
                    let (x, y) = xy.split_once(',')?;
                    Some((x.parse().ok()?, y.parse().ok()?))
                })
                .collect::<Vec<(f64, f64)>>()
        })
        .find(|p| p.len() == 5 && p[0] == p[4])
        .expect("an outline");
    let span = |v: Vec<f64>| {
        v.iter().copied().fold(f64::MIN, f64::max) - v.iter().copied().fold(f64::MAX, f64::min)
    };
    let width = span(outline.iter().map(|p| p.0).collect());
    let height = span(outline.iter().map(|p| p.1).collect());
    width / height
}

/// The text elements of an SVG (plotters writes each text's content on a
/// line of its own after its opening tag), with whether each is turned.
fn texts(svg: &str) -> Vec<(String, bool)> {
    let lines: Vec<&str> = svg.lines().collect();
    lines
        .windows(2)
        .filter(|w| w[0].starts_with("<text"))
        .map(|w| (w[1].trim().to_string(), w[0].contains("rotate(")))
        .collect()
}

#[test]
fn names_wrap_onto_lines_where_they_fit_else_turn() {
    let dir = tempfile::tempdir().unwrap();
    let chart = |names: Vec<String>| BarChart {
        title: "d_o".into(),
        y_label: "d_o".into(),
        bars: names.into_iter().map(|n| (n, 1.2)).collect(),
        whiskers: vec![],
        dots: vec![],
        y_range: None,
    };
    // Three wide slots: each name horizontal, broken after its dashes.
    let few = chart(vec![
        "surge-spiral-gap-0.22".into(),
        "surge-cast-0.40".into(),
        "casting".into(),
    ]);
    let files = few.write(&dir.path().join("few")).unwrap();
    let texts_of_few = texts(&std::fs::read_to_string(&files[0]).unwrap());
    let names: Vec<&(String, bool)> = texts_of_few
        .iter()
        .filter(|t| t.0.starts_with("surge") || t.0.contains("0.") || t.0 == "casting")
        .collect();
    assert!(names.iter().all(|t| !t.1), "{texts_of_few:?}");
    assert!(names.iter().any(|t| t.0 == "casting"), "{texts_of_few:?}");
    assert!(
        !names.iter().any(|t| t.0 == "surge-spiral-gap-0.22"),
        "wrapped onto lines: {texts_of_few:?}"
    );
    // Ten to a column: no name fits its slot, and every name is turned.
    let many = chart((0..10).map(|k| format!("configuration{k}")).collect());
    let files = many.write(&dir.path().join("many")).unwrap();
    let turned: Vec<(String, bool)> = texts(&std::fs::read_to_string(&files[0]).unwrap())
        .into_iter()
        .filter(|t| t.0.starts_with("configuration"))
        .collect();
    assert_eq!(turned.len(), 10, "{turned:?}");
    assert!(turned.iter().all(|t| t.1), "{turned:?}");
}

#[test]
fn each_figure_writes_the_data_it_draws() {
    let dir = tempfile::tempdir().unwrap();
    let bars = BarChart {
        title: "d_o".into(),
        y_label: "d_o".into(),
        bars: vec![("A, first".into(), 1.1), ("B".into(), 1.3)],
        whiskers: vec![(1.0, 1.2), (f64::NAN, f64::NAN)],
        dots: vec![vec![1.05, 1.15], vec![]],
        y_range: None,
    };
    let files = bars.write(&dir.path().join("bars")).unwrap();
    assert_eq!(
        std::fs::read_to_string(&files[2]).unwrap(),
        "bar,height,whisker_low,whisker_high,dot\n\
         \"A, first\",1.1,1,1.2,1.05\n\"A, first\",1.1,1,1.2,1.15\nB,1.3,,,\n"
    );
    let boxes = BoxPlot {
        title: "boxes".into(),
        y_label: "d_o".into(),
        groups: vec![(
            "A".into(),
            Some(BoxSummary {
                q1: 2.0,
                median: 3.0,
                q3: 4.0,
                whisker_low: 1.0,
                whisker_high: 5.0,
                outliers: vec![9.0],
            }),
        )],
        y_floor: None,
    };
    let files = boxes.write(&dir.path().join("boxes")).unwrap();
    assert_eq!(
        std::fs::read_to_string(&files[2]).unwrap(),
        "group,statistic,value\nA,whisker_low,1\nA,q1,2\nA,median,3\nA,q3,4\nA,whisker_high,5\nA,outlier,9\n"
    );
    let trajectory = TrajectoryChart {
        title: "arena".into(),
        arena: (16.0, 4.0),
        source: (1.0, 2.0, 0.12),
        paths: vec![vec![(15.0, 2.0, 0.0)], vec![(8.0, 2.5, 0.5)]],
        wind_rad: vec![0.0],
        ..Default::default()
    };
    let files = trajectory.write(&dir.path().join("arena")).unwrap();
    assert_eq!(
        std::fs::read_to_string(&files[2]).unwrap(),
        "path,x_m,y_m,value,shade\n0,15,2,0,0\n1,8,2.5,0.5,0.5\n"
    );
    // A stem with a dot in its name keeps it.
    let files = bars.write(&dir.path().join("D-dgap-0.05")).unwrap();
    assert!(files[0].ends_with("D-dgap-0.05.svg"), "{files:?}");
}

#[test]
fn a_pdf_figure_is_at_print_size_with_its_font_embedded() {
    let dir = tempfile::tempdir().unwrap();
    let files = BarChart {
        title: "success rate".into(),
        y_label: "rate".into(),
        bars: vec![("A".into(), 0.9), ("B".into(), 0.4)],
        whiskers: vec![],
        dots: vec![],
        y_range: Some((0.0, 1.0)),
    }
    .write(&dir.path().join("rate"))
    .unwrap();
    // The SVG names a fallback for viewers without the figures' font.
    let svg = std::fs::read_to_string(&files[0]).unwrap();
    assert!(svg.contains("font-family=\"DejaVu Sans, sans-serif\""));
    let pdf = dir.path().join("rate.pdf");
    charts::svg_to_pdf(&files[0], &pdf).unwrap();
    let bytes = std::fs::read(&pdf).unwrap();
    let text = String::from_utf8_lossy(&bytes);
    assert!(text.starts_with("%PDF-"));
    // 720 px at 3 px a point: 240 pt (8.47 cm) wide.
    let media = text
        .split("/MediaBox [")
        .nth(1)
        .and_then(|m| m.split(']').next())
        .unwrap();
    let numbers: Vec<f64> = media
        .split_whitespace()
        .map(|v| v.parse().unwrap())
        .collect();
    assert!((numbers[2] - 240.0).abs() < 0.5, "{media}");
    // The font as a TrueType program in the file, and its name.
    assert!(text.contains("/FontFile2") && text.contains("DejaVuSans"));
    // An SVG that is not one is an error naming it.
    let bad = dir.path().join("bad.svg");
    std::fs::write(&bad, "<svg").unwrap();
    let err = charts::svg_to_pdf(&bad, &dir.path().join("bad.pdf")).unwrap_err();
    assert!(
        matches!(err, FigureError::Pdf { .. }) && err.to_string().contains("bad.svg"),
        "{err}"
    );
}
