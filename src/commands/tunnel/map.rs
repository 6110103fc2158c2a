//! `plumelab tunnel map`: a scan's maps, figures and report page.

use std::path::PathBuf;
use std::process::ExitCode;

use analysis::tunnel::{write_scan_report, PlumeOptions, ScanReportOptions, WorkingArea};
use clap::Args;
use datasets::Scan;

use crate::output::Output;

/// Writes into DIR a map per quantity and height (SVG, PNG and the drawn
/// values as CSV): colour per grid point, the grid points, the arena, the
/// source, obstacles, and on an odor map the plume's fitted centre line and
/// width; the plume's centre and width along the tunnel; summary.json; and
/// index.html with the wind's homogeneity (mean, sd, range) and the plume's
/// width, centre line and sideways drift, each with its uncertainty.
#[derive(Debug, Args)]
pub struct MapArgs {
    /// The scan file (CSV x,y,z,quantity,value[,sd,n]).
    #[arg(long)]
    pub scan: PathBuf,
    /// Output folder (created if missing).
    #[arg(long)]
    pub out: PathBuf,
    /// The wind's working area, X_MIN,X_MAX,Y_MIN,Y_MAX in metres (default:
    /// every point of the scan).
    #[arg(long, value_name = "X0,X1,Y0,Y1")]
    pub working_area: Option<WorkingArea>,
    /// The odor threshold's margin over the baseline, sensor counts: the
    /// plume's width above it is reported beside its 4-sd width.
    #[arg(long, default_value_t = datasets::ThresholdRule::THESIS_DELTA, conflicts_with = "relative")]
    pub threshold_delta: f64,
    /// The odor values are relative levels (Figure 3.20): no width above a
    /// threshold.
    #[arg(long)]
    pub relative: bool,
}

pub fn run(args: MapArgs, out: &Output) -> anyhow::Result<ExitCode> {
    let scan = Scan::read(&args.scan)?;
    let name = args
        .scan
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let options = ScanReportOptions {
        plume: PlumeOptions {
            threshold_delta: (!args.relative).then_some(args.threshold_delta),
            area: None,
        },
        wind_area: args.working_area,
    };
    let report = write_scan_report(&scan, &name, &options, &args.out)?;
    out.result(&report, || {
        for h in &report.homogeneity {
            println!(
                "wind at z = {} m: mean {:.3} +- {:.3} m/s, sd {:.3} m/s, range {:.3} m/s over {} points",
                h.z_m, h.mean_m_s, h.mean_sd_m_s, h.sd_m_s, h.range_m_s, h.points
            );
        }
        for p in &report.plume {
            match p.drift_per_m() {
                Some((d, sd)) => println!(
                    "plume at z = {} m: drift {:.2} +- {:.2} cm/m over {} rows",
                    p.z_m,
                    d * 100.0,
                    sd * 100.0,
                    p.centre_line.map_or(0, |l| l.points)
                ),
                None => println!(
                    "plume at z = {} m: {}",
                    p.z_m,
                    p.unavailable.as_deref().unwrap_or("")
                ),
            }
        }
        println!("{}", report.page.display());
    })?;
    Ok(ExitCode::SUCCESS)
}
