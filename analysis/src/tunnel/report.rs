//! A scan's report: a map per quantity and height (Figures 2.10, 2.11,
//! 3.20), the plume's centre and width along the tunnel, the figures'
//! data, a JSON summary and `index.html` with it all.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use charts::{Figure, ScanMap, ScatterChart};
use datasets::{Scan, ScanQuantity};
use serde::Serialize;

use super::{plume_estimates, wind_homogeneity, PlumeEstimate, PlumeOptions, WindHomogeneity};
use super::{WorkingArea, SPREAD_IN_SD};

/// What the report is taken over.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct ScanReportOptions {
    /// The plume's estimates.
    pub plume: PlumeOptions,
    /// The working area of the wind's homogeneity (the whole scan without one).
    pub wind_area: Option<WorkingArea>,
}

/// What [`write_scan_report`] found and wrote.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ScanReport {
    /// The scan's name on the page (its file).
    pub name: String,
    /// Points per quantity.
    pub points: Vec<(ScanQuantity, usize)>,
    /// The wind speed's homogeneity per height.
    pub homogeneity: Vec<WindHomogeneity>,
    /// The plume per height of the odor points.
    pub plume: Vec<PlumeEstimate>,
    /// Every file written: figures (SVG, PNG), their data (CSV), the
    /// summary (JSON) and the page.
    pub files: Vec<PathBuf>,
    /// `index.html`.
    pub page: PathBuf,
}

/// A report that cannot be written.
#[derive(Debug, thiserror::Error)]
pub enum TunnelError {
    /// A figure that cannot be drawn.
    #[error(transparent)]
    Figure(#[from] charts::FigureError),
    /// A figure just written that cannot be read back into the page.
    #[error("cannot read {path}: {source}")]
    Read {
        /// The file.
        path: PathBuf,
        /// What the operating system said.
        source: std::io::Error,
    },
    /// A file of the report that cannot be written.
    #[error("cannot write {path}: {source}")]
    Write {
        /// The file.
        path: PathBuf,
        /// What the operating system said.
        source: std::io::Error,
    },
}

fn write(path: PathBuf, text: &str, files: &mut Vec<PathBuf>) -> Result<(), TunnelError> {
    std::fs::write(&path, text).map_err(|source| TunnelError::Write {
        path: path.clone(),
        source,
    })?;
    files.push(path);
    Ok(())
}

/// A height as a file name's part: `z5cm`, `z12.5cm`.
fn height_stem(z_m: f64) -> String {
    let cm = (z_m * 1000.0).round() / 10.0;
    format!("z{cm}cm")
}

/// What a quantity's map shows and its unit.
fn value_label(q: ScanQuantity) -> &'static str {
    match q {
        ScanQuantity::WindSpeed => "wind speed [m/s]",
        ScanQuantity::WindDirection => "wind direction [rad from +x]",
        ScanQuantity::Odor => "odor [sensor counts]",
    }
}

/// The plume's lines over an odor map: the centre line through the fitted
/// rows, and the band of the spread (centre +- spread / 2) row by row.
fn plume_lines(plume: &PlumeEstimate) -> Vec<(String, Vec<(f64, f64)>)> {
    let fits: Vec<(f64, &super::SectionFit)> = plume
        .sections
        .iter()
        .filter_map(|s| Some((s.x_m, s.fit.as_ref()?)))
        .collect();
    let mut lines = Vec::new();
    if let (Some(line), Some(first), Some(last)) = (plume.centre_line, fits.first(), fits.last()) {
        let ends = [plume.reference_x_m.min(first.0), last.0];
        lines.push((
            format!(
                "centre line, drift {:.1} +- {:.1} cm/m",
                line.slope * 100.0,
                line.slope_sd * 100.0
            ),
            ends.iter().map(|&x| (x, line.at(x).0)).collect(),
        ));
    }
    if !fits.is_empty() {
        for (name, side) in [
            (format!("spread ({SPREAD_IN_SD} sd)"), 0.5),
            (String::new(), -0.5),
        ] {
            lines.push((
                name,
                fits.iter()
                    .map(|(x, f)| (*x, f.centre_y_m + side * f.spread_m))
                    .collect(),
            ));
        }
    }
    lines
}

/// A chart of the rows' estimates along the tunnel with their +- 1 sd bars
/// and the fitted line.
fn along_chart(
    plume: &PlumeEstimate,
    title: String,
    y_label: &str,
    value: fn(&super::SectionFit) -> (f64, f64),
    line: Option<super::LineFit>,
) -> ScatterChart {
    let fits: Vec<(f64, (f64, f64))> = plume
        .sections
        .iter()
        .filter_map(|s| Some((s.x_m, value(s.fit.as_ref()?))))
        .collect();
    let mut segments: Vec<_> = fits
        .iter()
        .map(|&(x, (v, sd))| ((x, v - sd), (x, v + sd)))
        .collect();
    if let (Some(line), Some(first), Some(last)) = (line, fits.first(), fits.last()) {
        segments.push(((first.0, line.at(first.0).0), (last.0, line.at(last.0).0)));
    }
    ScatterChart {
        title,
        x_label: "x [m]".into(),
        y_label: y_label.into(),
        points: fits.iter().map(|&(x, (v, _))| (x, v)).collect(),
        segments,
        x_range: None,
        y_range: None,
    }
}

/// The rows' estimates as CSV.
fn plume_csv(plume: &PlumeEstimate) -> String {
    let mut out = String::from("x_m,downwind_m,readings,centre_y_m,centre_sd_m,sigma_m,sigma_sd_m,spread_m,spread_sd_m,width_m,width_sd_m,baseline,baseline_sd,amplitude,amplitude_sd,unavailable\n");
    let opt = |v: Option<f64>| v.map(|v| v.to_string()).unwrap_or_default();
    for s in &plume.sections {
        let _ = write!(out, "{},{},{},", s.x_m, opt(s.downwind_m), s.readings);
        match &s.fit {
            Some(f) => {
                let _ = writeln!(
                    out,
                    "{},{},{},{},{},{},{},{},{},{},{},{},",
                    f.centre_y_m,
                    f.centre_sd_m,
                    f.sigma_m,
                    f.sigma_sd_m,
                    f.spread_m,
                    f.spread_sd_m,
                    opt(f.width_m),
                    opt(f.width_sd_m),
                    f.baseline,
                    f.baseline_sd,
                    f.amplitude,
                    f.amplitude_sd
                );
            }
            None => {
                let reason = s.unavailable.as_deref().unwrap_or("").replace('"', "'");
                let _ = writeln!(out, ",,,,,,,,,,,,\"{reason}\"");
            }
        }
    }
    out
}

/// Writes the maps, the plume's figures, their data, `summary.json` and
/// `index.html` of `scan` (called `name` on the page) into `dir`.
pub fn write_scan_report(
    scan: &Scan,
    name: &str,
    options: &ScanReportOptions,
    dir: &Path,
) -> Result<ScanReport, TunnelError> {
    std::fs::create_dir_all(dir).map_err(|source| TunnelError::Write {
        path: dir.to_path_buf(),
        source,
    })?;
    let homogeneity = wind_homogeneity(scan, options.wind_area);
    let plume = plume_estimates(scan, &options.plume);
    let mut files = Vec::new();
    // (caption, stem) of every SVG on the page, in order.
    let mut figures: Vec<(String, PathBuf)> = Vec::new();
    let arena = scan.metadata.arena_or_lab();
    let source = scan.metadata.source.map(|s| (s.x_m, s.y_m));
    let obstacles: Vec<_> = scan
        .metadata
        .obstacles
        .iter()
        .map(|o| o.outline(48))
        .collect();
    for q in ScanQuantity::ALL {
        for z in scan.heights(q) {
            let stem = dir.join(format!("{q}-{}", height_stem(z)));
            let lines = match q {
                ScanQuantity::Odor => plume
                    .iter()
                    .find(|p| p.z_m == z)
                    .map(plume_lines)
                    .unwrap_or_default(),
                _ => Vec::new(),
            };
            let title = format!("{} at z = {} m", value_label(q), z);
            let map = ScanMap {
                title: title.clone(),
                arena,
                cells: scan
                    .layer(q, z)
                    .iter()
                    .map(|p| (p.x_m, p.y_m, p.value))
                    .collect(),
                value_label: value_label(q).into(),
                value_range: None,
                source,
                obstacles: obstacles.clone(),
                lines,
                show_points: true,
            };
            files.extend(map.write(&stem)?);
            figures.push((title, stem));
        }
    }
    for p in &plume {
        let h = height_stem(p.z_m);
        let charts = [
            (
                "centre",
                along_chart(
                    p,
                    format!("plume centre across the wind at z = {} m (+- 1 sd)", p.z_m),
                    "centre y [m]",
                    |f| (f.centre_y_m, f.centre_sd_m),
                    p.centre_line,
                ),
            ),
            (
                "spread",
                along_chart(
                    p,
                    format!(
                        "plume spread ({SPREAD_IN_SD} sd) at z = {} m (+- 1 sd)",
                        p.z_m
                    ),
                    "spread [m]",
                    |f| (f.spread_m, f.spread_sd_m),
                    p.spread_line,
                ),
            ),
        ];
        for (what, chart) in charts {
            if chart.points.is_empty() {
                continue;
            }
            let stem = dir.join(format!("plume-{what}-{h}"));
            files.extend(chart.write(&stem)?);
            figures.push((chart.title.clone(), stem));
        }
        write(
            dir.join(format!("plume-{h}.csv")),
            &plume_csv(p),
            &mut files,
        )?;
    }
    let page = dir.join("index.html");
    let mut report = ScanReport {
        name: name.to_string(),
        points: ScanQuantity::ALL
            .into_iter()
            .map(|q| (q, scan.points_of(q).count()))
            .filter(|(_, n)| *n > 0)
            .collect(),
        homogeneity,
        plume,
        files: Vec::new(),
        page: page.clone(),
    };
    let html = html(scan, &report, &figures, options)?;
    write(page, &html, &mut files)?;
    let summary = dir.join("summary.json");
    files.push(summary.clone());
    report.files = files;
    let json = serde_json::to_string_pretty(&report).expect("a scan report is JSON");
    std::fs::write(&summary, json).map_err(|source| TunnelError::Write {
        path: summary,
        source,
    })?;
    Ok(report)
}

/// Text safe in HTML.
fn escape(s: &str) -> String {
    s.chars()
        .map(|c| match c {
            '&' => "&amp;".into(),
            '<' => "&lt;".into(),
            '>' => "&gt;".into(),
            '"' => "&quot;".into(),
            c => c.to_string(),
        })
        .collect()
}

/// `v +- sd` with `d` decimals, scaled by `unit` (100 for centimetres).
fn pm(v: f64, sd: f64, unit: f64, d: usize) -> String {
    format!("{:.d$} &plusmn; {:.d$}", v * unit, sd * unit)
}

fn html(
    scan: &Scan,
    report: &ScanReport,
    figures: &[(String, PathBuf)],
    options: &ScanReportOptions,
) -> Result<String, TunnelError> {
    let mut h = String::from("<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>plumelab tunnel scan</title><style>body{font-family:sans-serif;max-width:1200px;margin:2em auto}table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #999;padding:3px 6px;text-align:right}th{background:#eee}td:first-child{text-align:left}div.figure svg{max-width:100%;height:auto}</style></head><body>\n");
    let _ = writeln!(h, "<h1>Tunnel scan {}</h1>", escape(&report.name));
    let m = &scan.metadata;
    h += "<h2>The scan</h2>\n<table>";
    let mut row = |k: &str, v: String| {
        let _ = writeln!(h, "<tr><td>{k}</td><td>{}</td></tr>", escape(&v));
    };
    for (q, n) in &report.points {
        row(&format!("{q} points"), n.to_string());
    }
    let (l, w) = m.arena_or_lab();
    row(
        "arena",
        format!(
            "{l} m x {w} m{}",
            if m.arena.is_none() {
                " (the lab's floor: no arena in the scan)"
            } else {
                ""
            }
        ),
    );
    let texts = [
        ("date", m.date.clone()),
        ("sensor", m.sensor.clone()),
        ("averaging", m.averaging_s.map(|s| format!("{s} s a point"))),
        (
            "samples per point",
            m.samples_per_point.map(|n| n.to_string()),
        ),
        (
            "source",
            m.source
                .map(|s| format!("x = {} m, y = {} m, z = {} m", s.x_m, s.y_m, s.z_m)),
        ),
        ("flow", m.flow.clone()),
        ("nominal wind", m.wind_speed_m_s.map(|v| format!("{v} m/s"))),
        (
            "obstacles",
            (!m.obstacles.is_empty()).then(|| m.obstacles.len().to_string()),
        ),
    ];
    for (k, v) in texts {
        if let Some(v) = v {
            row(k, v);
        }
    }
    for (k, v) in &m.other {
        row(k, v.clone());
    }
    h += "</table>\n";
    if !report.homogeneity.is_empty() {
        let area = match options.wind_area {
            Some(a) => format!(
                "x {} to {} m, y {} to {} m",
                a.x_min_m, a.x_max_m, a.y_min_m, a.y_max_m
            ),
            None => "every point of the scan".into(),
        };
        let _ = writeln!(h, "<h2>Wind homogeneity</h2>\n<p>Over the working area ({}). The thesis (2.1.7): about 1 m/s, within 0.2 m/s between the fastest and the slowest point. Uncertainties are one standard error: of the mean sd/&radic;N, of the sd sd/&radic;(2(N-1)), of the range from the two extreme points' own sd/&radic;n.</p>", escape(&area));
        h += "<table><tr><th>z [m]</th><th>points</th><th>mean [m/s]</th><th>sd [m/s]</th><th>min [m/s]</th><th>max [m/s]</th><th>range max - min [m/s]</th></tr>\n";
        for x in &report.homogeneity {
            let _ = writeln!(
                h,
                "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{:.3}</td><td>{:.3}</td><td>{}</td></tr>",
                x.z_m,
                x.points,
                pm(x.mean_m_s, x.mean_sd_m_s, 1.0, 3),
                pm(x.sd_m_s, x.sd_sd_m_s, 1.0, 3),
                x.min_m_s,
                x.max_m_s,
                match x.range_sd_m_s {
                    Some(sd) => pm(x.range_m_s, sd, 1.0, 3),
                    None => format!("{:.3}", x.range_m_s),
                }
            );
        }
        h += "</table>\n";
    }
    for p in &report.plume {
        let _ = writeln!(h, "<h2>The plume at z = {} m</h2>", p.z_m);
        let _ = writeln!(h, "<p>Across the wind at each downwind row, a Gaussian section b + A exp(-(y - &mu;)&sup2; / (2&sigma;&sup2;)) fitted by weighted least squares (Levenberg-Marquardt; weights n/sd&sup2; of the points where the scan has them); each parameter's uncertainty is one sd from the fit's covariance scaled by its residuals. The plume's width is the thesis's w (Table 3.2, 35 cm at 14 m, measured across the wind on the thresholded signal, Figure 3.10: the band a robot takes as in the plume){}; its spread is {SPREAD_IN_SD} &sigma;, the band holding about 95 % of the odor (wider: about 46 cm at 14 m in the shipped plume). The centre line is a weighted straight line through the rows' centres; its slope is the sideways drift (2.1.7: about 5 cm/m). Lines are referred to x = {} m ({}).</p>",
            match options.plume.threshold_delta {
                Some(d) => format!(": the band where the fitted section is above its baseline + {d} counts, what a robot with the thesis's threshold sees in the mean reading"),
                None => ": not computed without a threshold".to_string(),
            },
            p.reference_x_m,
            if scan.metadata.source.is_some() { "the source" } else { "the first row: the scan names no source" });
        match (p.centre_line, p.spread_line) {
            (Some(c), w) => {
                h += "<table>";
                let _ = writeln!(
                    h,
                    "<tr><td>sideways drift [cm/m]</td><td>{}</td></tr>",
                    pm(c.slope, c.slope_sd, 100.0, 2)
                );
                let _ = writeln!(
                    h,
                    "<tr><td>centre line at x = {} m [m]</td><td>{}</td></tr>",
                    c.reference_x_m,
                    pm(c.at_reference, c.at_reference_sd, 1.0, 3)
                );
                if let Some(r) = c.reduced_chi2 {
                    let _ = writeln!(h, "<tr><td>centres' scatter about the line (reduced &chi;&sup2;)</td><td>{r:.2}</td></tr>");
                }
                if let Some(w) = w {
                    let _ = writeln!(
                        h,
                        "<tr><td>spread growth [cm/m]</td><td>{}</td></tr>",
                        pm(w.slope, w.slope_sd, 100.0, 2)
                    );
                }
                let _ = writeln!(
                    h,
                    "<tr><td>rows fitted</td><td>{} of {}</td></tr>",
                    c.points,
                    p.sections.len()
                );
                h += "</table>\n";
            }
            (None, _) => {
                let _ = writeln!(
                    h,
                    "<p>{}</p>",
                    escape(p.unavailable.as_deref().unwrap_or("no centre line"))
                );
            }
        }
        h += "<table><tr><th>x [m]</th><th>downwind [m]</th><th>readings</th><th>centre y [m]</th><th>spread [cm]</th><th>width (above threshold) [cm]</th><th>baseline</th><th>peak above it</th><th>residual rms</th></tr>\n";
        for s in &p.sections {
            let down = s
                .downwind_m
                .map(|d| format!("{d:.2}"))
                .unwrap_or_else(|| "-".into());
            match &s.fit {
                Some(f) => {
                    let above = match (f.width_m, f.width_sd_m) {
                        (Some(v), Some(sd)) => pm(v, sd, 100.0, 1),
                        _ => "-".into(),
                    };
                    let _ = writeln!(h, "<tr><td>{}</td><td>{down}</td><td>{}</td><td>{}</td><td>{}</td><td>{above}</td><td>{}</td><td>{}</td><td>{:.2}</td></tr>",
                        s.x_m, s.readings, pm(f.centre_y_m, f.centre_sd_m, 1.0, 3), pm(f.spread_m, f.spread_sd_m, 100.0, 1),
                        pm(f.baseline, f.baseline_sd, 1.0, 1), pm(f.amplitude, f.amplitude_sd, 1.0, 1), f.residual_rms);
                }
                None => {
                    let _ = writeln!(h, "<tr><td>{}</td><td>{down}</td><td>{}</td><td colspan=\"6\" style=\"text-align:left\">{}</td></tr>",
                        s.x_m, s.readings, escape(s.unavailable.as_deref().unwrap_or("")));
                }
            }
        }
        h += "</table>\n";
    }
    h += "<h2>Maps and figures</h2>\n<p>Each map: the grid points' values as colour (viridis), the grid points as dots, the arena's outline, the source (ringed dot) and obstacles; an odor map also shows the fitted centre line and the width band. PNG beside each SVG; the drawn values in the CSV of the same name.</p>\n";
    for (caption, stem) in figures {
        let svg = charts::figure_file(&stem, "svg");
        let text = std::fs::read_to_string(&svg).map_err(|source| TunnelError::Read {
            path: svg.clone(),
            source,
        })?;
        let body = text.find("<svg").map_or(text.as_str(), |i| &text[i..]);
        let file = |ext: &str| {
            svg.with_extension(ext)
                .file_name()
                .map(|f| f.to_string_lossy().into_owned())
                .unwrap_or_default()
        };
        let _ = writeln!(
            h,
            "<h3>{}</h3>\n<div class=\"figure\">{body}</div>\n<p><a href=\"{}\">PNG</a> &middot; <a href=\"{}\">SVG</a></p>",
            escape(caption),
            escape(&file("png")),
            escape(&file("svg"))
        );
    }
    // Every figure drew something (what the headless-browser test reads
    // back), and a console error if not.
    h += "<script>window.addEventListener('load',function(){var f=document.querySelectorAll('div.figure > svg'),n=0;f.forEach(function(s,i){var b=s.getBBox();if(b.width>0&&b.height>0){n++}else{console.error('figure '+(i+1)+' did not render')}});document.body.setAttribute('data-figures-rendered',n+' of '+f.length)});</script>\n";
    h += "</body></html>\n";
    Ok(h)
}
