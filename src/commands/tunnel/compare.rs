//! `plumelab tunnel compare`: simulated and measured cross-wind profiles
//! side by side.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{bail, Context};
use charts::{Figure, LineChart, Series};
use clap::Args;
use datasets::{Scan, ScanQuantity};
use serde::Serialize;
use sim::{synthetic_scan_along, GridAxis, ScanGrid, ScanPlan, Sweep};

use crate::output::Output;

#[derive(Debug, Args)]
pub struct CompareArgs {
    /// The measured scan (plumelab.scan/1) with odor points.
    #[arg(long)]
    pub scan: PathBuf,
    /// The sweep file of the simulated tunnel.
    #[arg(long)]
    pub config: PathBuf,
    /// Its configuration (label); default: the first.
    #[arg(long)]
    pub configuration: Option<String>,
    /// Distances downwind of the source to compare at, metres (each the
    /// scan's nearest cross-section).
    #[arg(long, value_delimiter = ',', default_value = "2,6,10,14")]
    pub at: Vec<f64>,
    /// Seconds the simulated probe averages a point (default: the scan's averaging, else 20).
    #[arg(long)]
    pub averaging_s: Option<f64>,
    /// The height of the scan's odor layer to compare, metres (needed when
    /// the scan has odor at several heights: the simulated plume is the one
    /// at the robots' sensors).
    #[arg(long)]
    pub height: Option<f64>,
    /// Seed of the simulated scan.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Folder for the figures (compare-<D>m.svg/.png) and compare.csv.
    #[arg(long)]
    pub out: PathBuf,
}

/// One compared point.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct ComparedPoint {
    /// The distance asked for, metres downwind.
    pub downwind_m: f64,
    /// The scan's cross-section, metres.
    pub x_m: f64,
    /// Across, metres.
    pub y_m: f64,
    /// The scan's reading, counts.
    pub measured: f64,
    /// The simulated probe's, counts.
    pub simulated: f64,
}

/// What `tunnel compare` found and wrote (`--json`).
#[derive(Debug, Serialize)]
pub struct CompareSummary {
    /// The height of the odor layer compared, metres.
    pub height_m: f64,
    /// Per distance: (asked, cross-section x, rms difference in counts).
    pub sections: Vec<(f64, f64, f64)>,
    /// Files written.
    pub files: Vec<PathBuf>,
}

pub fn run(args: CompareArgs, out: &Output) -> anyhow::Result<ExitCode> {
    let scan = Scan::read(&args.scan)?;
    let sweep = Sweep::from_file(&args.config)?;
    let config = sweep
        .configuration(args.configuration.as_deref())
        .with_context(|| args.config.display().to_string())?;
    let heights = scan.heights(ScanQuantity::Odor);
    if heights.is_empty() {
        bail!("{}: no odor points to compare", args.scan.display());
    }
    let named = || {
        heights
            .iter()
            .map(|h| format!("{h}"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let height = match args.height {
        Some(z) => *heights
            .iter()
            .find(|h| (*h - z).abs() < 5e-3)
            .with_context(|| {
                format!(
                    "{}: --height {z}: the scan has odor at {} m only",
                    args.scan.display(),
                    named()
                )
            })?,
        None if heights.len() == 1 => heights[0],
        None => bail!(
            "{}: the scan has odor at several heights ({} m): the simulated plume is the one at \
             the robots' sensors, so compare one of them (--height Z)",
            args.scan.display(),
            named()
        ),
    };
    let odor = scan.layer(ScanQuantity::Odor, height);
    let source_x = scan.metadata.source.map_or(config.source.x_m, |s| s.x_m);
    let mut xs: Vec<f64> = odor.iter().map(|p| p.x_m).collect();
    xs.sort_by(f64::total_cmp);
    xs.dedup_by(|a, b| (*a - *b).abs() < 1e-6);
    std::fs::create_dir_all(&args.out).with_context(|| args.out.display().to_string())?;
    let mut compared = Vec::new();
    let mut summary = CompareSummary {
        height_m: height,
        sections: Vec::new(),
        files: Vec::new(),
    };
    for &d in &args.at {
        let x = xs
            .iter()
            .copied()
            .min_by(|a, b| {
                (a - source_x - d)
                    .abs()
                    .total_cmp(&(b - source_x - d).abs())
            })
            .expect("a scan with odor points has a cross-section");
        // The measured section's points in the scan's order (the path the
        // traversing system took), at whatever spacing it has.
        let section: Vec<_> = odor.iter().filter(|p| (p.x_m - x).abs() < 1e-6).collect();
        let path: Vec<(f64, f64)> = section.iter().map(|p| (p.x_m, p.y_m)).collect();
        let mut plan = ScanPlan::thesis(config, args.seed);
        plan.wind_grid = None;
        plan.averaging_s = args
            .averaging_s
            .or(scan.metadata.averaging_s)
            .unwrap_or(20.0);
        let single = GridAxis {
            from_m: 0.0,
            to_m: 0.0,
            step_m: 1.0,
        };
        plan.odor_grid = ScanGrid {
            x: GridAxis {
                from_m: x,
                to_m: x,
                ..single
            },
            y: GridAxis {
                from_m: path[0].1,
                to_m: path[0].1,
                ..single
            },
        };
        let simulated = synthetic_scan_along(config, &plan, &path)?;
        let simulated: Vec<f64> = simulated
            .points_of(ScanQuantity::Odor)
            .map(|s| s.value)
            .collect();
        let mut points = Vec::new();
        for (p, &s) in section.iter().zip(&simulated) {
            points.push(ComparedPoint {
                downwind_m: d,
                x_m: x,
                y_m: p.y_m,
                measured: p.value,
                simulated: s,
            });
        }
        let diffs: Vec<f64> = points
            .iter()
            .map(|p| p.simulated - p.measured)
            .filter(|v| v.is_finite())
            .collect();
        if diffs.is_empty() {
            bail!(
                "{}: the cross-section at x = {x} m has no point both measured and simulated",
                args.scan.display()
            );
        }
        let rms = (diffs.iter().map(|v| v * v).sum::<f64>() / diffs.len() as f64).sqrt();
        points.sort_by(|a, b| a.y_m.total_cmp(&b.y_m));
        summary.sections.push((d, x, rms));
        let series = |name: &str, f: &dyn Fn(&ComparedPoint) -> f64| Series {
            name: name.into(),
            points: points.iter().map(|p| (p.y_m, f(p))).collect(),
        };
        let chart = LineChart {
            title: format!(
                "{} m downwind (x = {x} m): measured and simulated ({})",
                (x - source_x) as f32,
                config.label
            ),
            x_label: "y across the tunnel [m]".into(),
            y_label: "mean odor reading [counts]".into(),
            series: vec![
                series("measured", &|p| p.measured),
                series("simulated", &|p| p.simulated),
                series("simulated - measured", &|p| p.simulated - p.measured),
            ],
            horizontal_line: Some(("0".into(), 0.0)),
            log_y: false,
        };
        summary
            .files
            .extend(chart.write(&args.out.join(format!("compare-{d}m")))?);
        compared.extend(points);
    }
    let mut csv = String::from("downwind_m,x_m,y_m,measured,simulated,difference\n");
    for p in &compared {
        csv.push_str(&format!(
            "{},{},{},{},{},{}\n",
            p.downwind_m,
            p.x_m,
            p.y_m,
            p.measured,
            p.simulated,
            p.simulated - p.measured
        ));
    }
    let path = args.out.join("compare.csv");
    std::fs::write(&path, csv).with_context(|| path.display().to_string())?;
    summary.files.push(path);
    out.result(&summary, || {
        println!("odor layer at z = {} m", summary.height_m);
        for (d, x, rms) in &summary.sections {
            println!("{d} m downwind (x = {x} m): rms difference {rms:.2} counts");
        }
        for f in &summary.files {
            println!("wrote {}", f.display());
        }
    })?;
    Ok(ExitCode::SUCCESS)
}
