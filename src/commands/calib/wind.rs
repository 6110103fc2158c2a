//! `plumelab calib wind ...`: the wind-direction board's table, estimates,
//! evaluation and firmware export.

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use anyhow::{bail, Context};
use calib::wind::{
    binary_len, estimate_recording, evaluate, fit_wind_table, normalise, sample_angles, to_binary,
    to_c_header, write_estimates, AngleSource, Arithmetic, EstimatorOptions, FixedTable,
    WindBoardRecording, WindEvaluation, WindTable, TABLE_ANGLES,
};
use charts::{Figure, ScatterChart};
use clap::{Args, Subcommand};
use serde::{Deserialize, Serialize};

use crate::output::Output;

#[derive(Debug, Subcommand)]
pub enum WindCommand {
    /// Fit the calibration table (64 angles, mean and standard deviation of
    /// each sensor's share) from a turning recording.
    Fit(FitArgs),
    /// Estimate the wind angle of every sample of a recording, as the board does.
    Estimate(EstimateArgs),
    /// Judge a table on an independent recording of known angles.
    Eval(EvalArgs),
    /// Write the table for the firmware: binary (wind_table.bin) and C header (wind_table.h).
    Export(ExportArgs),
}

/// How the recording's angles are known: its `angle_deg` column, or a
/// constant turn (the robot turning counter-clockwise at R degrees per
/// second makes the wind angle relative to it fall at R).
#[derive(Debug, Args)]
pub struct AngleArgs {
    /// The robot turned at this constant rate (degrees per second,
    /// counter-clockwise positive); for recordings without angle_deg.
    #[arg(long)]
    pub turn_rate_deg_s: Option<f64>,
    /// With --turn-rate-deg-s: the wind angle at the first sample, degrees.
    #[arg(long, default_value_t = 0.0, requires = "turn_rate_deg_s")]
    pub start_angle_deg: f64,
}

impl AngleArgs {
    fn source(&self) -> anyhow::Result<AngleSource> {
        Ok(match self.turn_rate_deg_s {
            None => AngleSource::Recorded,
            Some(r) if r.is_finite() && r != 0.0 => AngleSource::TurnRate {
                rate_deg_s: r,
                start_deg: self.start_angle_deg,
            },
            Some(r) => bail!("--turn-rate-deg-s must be a non-zero number, got {r}"),
        })
    }
}

/// A recording is CSV `t,s1,...,sN[,angle_deg]` (seconds, the board's N
/// raw sensor values, 3..8, the wind angle relative to the robot in
/// degrees counter-clockwise from its forward axis); `#` lines are
/// comments, but for `# board: resolution_deg=R prior=on|off`, the
/// board's estimator options, which the table keeps.
#[derive(Debug, Args)]
pub struct FitArgs {
    /// The turning recording: CSV t,s1,...,sN[,angle_deg] (seconds, the N
    /// raw values, the wind angle relative to the robot in degrees
    /// counter-clockwise from its forward axis); at least 3 full turns, the
    /// thesis's about 10.
    #[arg(long)]
    pub recording: PathBuf,
    #[command(flatten)]
    pub angles: AngleArgs,
    /// The table to write (TOML, plumelab.wind/1).
    #[arg(long)]
    pub out: PathBuf,
    /// Also draw samples, mean and standard deviation per sensor over the
    /// angle (the thesis's Figure 2.7) into this folder.
    #[arg(long)]
    pub plot: Option<PathBuf>,
    /// The board's estimator resolution, degrees (instead of the
    /// recording's `# board:` line, or the second board's 0.7).
    #[arg(long)]
    pub resolution_deg: Option<f64>,
    /// The board's estimator with or without the prior term (instead of
    /// the recording's `# board:` line, or on).
    #[arg(long, value_enum)]
    pub prior: Option<Switch>,
}

/// On or off.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Switch {
    On,
    Off,
}

#[derive(Debug, Args)]
pub struct EstimateArgs {
    /// The table (plumelab.wind/1).
    #[arg(long)]
    pub calibration: PathBuf,
    /// The recording to estimate (angle_deg, if present, is ignored).
    #[arg(long)]
    pub recording: PathBuf,
    /// Where to write `t,angle_deg,confidence` per sample.
    #[arg(long)]
    pub out: PathBuf,
    /// Use the board's integer arithmetic instead of floating point.
    #[arg(long)]
    pub fixed_point: bool,
}

#[derive(Debug, Args)]
pub struct EvalArgs {
    /// The table (plumelab.wind/1).
    #[arg(long)]
    pub calibration: PathBuf,
    /// An independent recording of known angles (not the one the table was fitted on).
    #[arg(long)]
    pub recording: PathBuf,
    #[command(flatten)]
    pub angles: AngleArgs,
    /// Also draw the error over the angle into this folder.
    #[arg(long)]
    pub plot: Option<PathBuf>,
}

#[derive(Debug, Args)]
pub struct ExportArgs {
    /// The table (plumelab.wind/1).
    #[arg(long)]
    pub calibration: PathBuf,
    /// Folder for wind_table.bin and wind_table.h (created if missing).
    #[arg(long)]
    pub out: PathBuf,
}

pub fn run(cmd: WindCommand, out: &Output) -> anyhow::Result<ExitCode> {
    match cmd {
        WindCommand::Fit(args) => fit(args, out),
        WindCommand::Estimate(args) => estimate(args, out),
        WindCommand::Eval(args) => eval(args, out),
        WindCommand::Export(args) => export(args, out),
    }
}

#[derive(Serialize)]
struct FitSummary {
    recording: PathBuf,
    out: PathBuf,
    samples: usize,
    turns: f64,
    /// Mean standard deviation of the shares over the table (sensors 1..n-1).
    mean_sigma: f64,
    /// The board's sensors.
    sensors: usize,
    /// How its estimator runs (from the recording's board line, or the options given).
    estimator: EstimatorOptions,
    seconds: f64,
    files: Vec<PathBuf>,
}

fn fit(args: FitArgs, out: &Output) -> anyhow::Result<ExitCode> {
    let started = Instant::now();
    let rec = WindBoardRecording::read(&args.recording)?;
    let source = args.angles.source()?;
    let mut table = fit_wind_table(&rec, source)?;
    if let Some(r) = args.resolution_deg {
        table.estimator.resolution_deg = r;
    }
    if let Some(prior) = args.prior {
        table.estimator.prior = prior == Switch::On;
    }
    if let Err(reason) = table.estimator.validate() {
        bail!("--resolution-deg: {reason}");
    }
    table.write(&args.out)?;
    let mut files = vec![args.out.clone()];
    if let Some(dir) = &args.plot {
        files.extend(plot_table(
            &table,
            &rec,
            &sample_angles(&rec, source)?,
            dir,
        )?);
    }
    let summary = FitSummary {
        recording: args.recording,
        out: args.out,
        samples: table.samples,
        turns: table.turns,
        sensors: table.sensors,
        estimator: table.estimator,
        mean_sigma: table
            .sigma
            .iter()
            .map(|s| s[..s.len() - 1].iter().sum::<f64>() / (s.len() - 1) as f64)
            .sum::<f64>()
            / TABLE_ANGLES as f64,
        seconds: started.elapsed().as_secs_f64(),
        files,
    };
    out.result(&summary, || {
        println!(
            "{}: {} samples over {:.1} turns of a {}-sensor board -> {} (mean share sd {:.5}; estimator {} deg, {})",
            summary.recording.display(),
            summary.samples,
            summary.turns,
            summary.sensors,
            summary.out.display(),
            summary.mean_sigma,
            summary.estimator.resolution_deg,
            if summary.estimator.prior { "with the prior" } else { "no prior" }
        );
        for f in &summary.files[1..] {
            println!("wrote {}", f.display());
        }
    })?;
    Ok(ExitCode::SUCCESS)
}

/// The thesis's Figure 2.7: each sensor's shares over the angle, with the
/// table's mean and mean +- one standard deviation.
fn plot_table(
    table: &WindTable,
    rec: &WindBoardRecording,
    angles: &[f64],
    dir: &Path,
) -> anyhow::Result<Vec<PathBuf>> {
    let every = (rec.len() / 3000).max(1);
    let mut files = Vec::new();
    for i in 0..table.sensors {
        let points = rec
            .raw
            .iter()
            .zip(angles)
            .step_by(every)
            .map(|(raw, a)| (a.rem_euclid(360.0), normalise(raw)[i]))
            .collect();
        let mut segments = Vec::new();
        for sds in [-1.0, 0.0, 1.0] {
            let line = table.share_curve(i, sds);
            segments.extend(line.windows(2).map(|w| (w[0], w[1])));
        }
        files.extend(
            ScatterChart {
                title: format!(
                    "sensor s{}: share over the wind angle, table mean +- sd",
                    i + 1
                ),
                x_label: "wind angle relative to the robot [deg]".into(),
                y_label: format!("q{0} = s{0} / (s1 + ... + s{1})", i + 1, table.sensors),
                points,
                segments,
                x_range: Some((0.0, 360.0)),
                y_range: None,
            }
            .write(&dir.join(format!("wind-s{}", i + 1)))?,
        );
    }
    Ok(files)
}

#[derive(Serialize)]
struct EstimateSummary {
    out: PathBuf,
    samples: usize,
    arithmetic: &'static str,
    seconds: f64,
}

fn estimate(args: EstimateArgs, out: &Output) -> anyhow::Result<ExitCode> {
    let table = WindTable::read(&args.calibration)?;
    let rec = WindBoardRecording::read(&args.recording)?;
    let arithmetic = if args.fixed_point {
        Arithmetic::Fixed
    } else {
        Arithmetic::Float
    };
    let started = Instant::now();
    let estimates = estimate_recording(&table, &rec, arithmetic)?;
    let seconds = started.elapsed().as_secs_f64();
    write_estimates(&args.out, &estimates)?;
    let summary = EstimateSummary {
        out: args.out,
        samples: estimates.len(),
        arithmetic: if args.fixed_point { "fixed" } else { "float" },
        seconds,
    };
    out.result(&summary, || {
        println!(
            "{} samples estimated ({}) -> {}",
            summary.samples,
            summary.arithmetic,
            summary.out.display()
        );
    })?;
    Ok(ExitCode::SUCCESS)
}

#[derive(Serialize, Deserialize)]
pub struct EvalSummary {
    calibration: PathBuf,
    recording: PathBuf,
    /// The board's sensors.
    #[serde(default)]
    sensors: usize,
    /// How its estimator ran.
    #[serde(default)]
    estimator: EstimatorOptions,
    #[serde(flatten)]
    pub evaluation: WindEvaluation,
    files: Vec<PathBuf>,
}

fn eval(args: EvalArgs, out: &Output) -> anyhow::Result<ExitCode> {
    let table = WindTable::read(&args.calibration)?;
    let rec = WindBoardRecording::read(&args.recording)?;
    let truth = sample_angles(&rec, args.angles.source()?)?;
    let evaluation = evaluate(&table, &rec, &truth)?;
    let mut files = Vec::new();
    if let Some(dir) = &args.plot {
        let bias: Vec<(f64, f64)> = evaluation
            .bias_deg
            .iter()
            .enumerate()
            .filter_map(|(k, b)| b.map(|b| (table.angles_deg[k], b)))
            .collect();
        files.extend(
            ScatterChart {
                title: format!(
                    "estimation error (standard error {:.2} deg); line: mean per table angle",
                    evaluation.standard_error_deg
                ),
                x_label: "true wind angle [deg]".into(),
                y_label: "error [deg]".into(),
                points: evaluation.errors.clone(),
                segments: bias.windows(2).map(|w| (w[0], w[1])).collect(),
                x_range: Some((0.0, 360.0)),
                y_range: None,
            }
            .write(&dir.join("wind-error"))?,
        );
    }
    let summary = EvalSummary {
        sensors: table.sensors,
        estimator: table.estimator,
        calibration: args.calibration,
        recording: args.recording,
        evaluation,
        files,
    };
    out.result(&summary, || {
        let e = &summary.evaluation;
        println!(
            "{} samples of {} ({}-sensor board, estimator {} deg, {})",
            e.samples,
            summary.recording.display(),
            summary.sensors,
            summary.estimator.resolution_deg,
            if summary.estimator.prior {
                "with the prior"
            } else {
                "no prior"
            }
        );
        println!(
            "  standard error {:.2} deg (fixed point {:.2}), mean error {:+.2} deg",
            e.standard_error_deg, e.fixed_point_standard_error_deg, e.mean_error_deg
        );
        println!(
            "  within 4 deg {:.1} %, within 8 deg {:.1} %",
            100.0 * e.within_4_deg,
            100.0 * e.within_8_deg
        );
        println!(
            "  fixed point differs from floating point by at most {:.3} deg",
            e.fixed_point_max_difference_deg
        );
        println!(
            "  {:.0} estimates/s floating point, {:.0} fixed point (one core)",
            e.estimates_per_second.float, e.estimates_per_second.fixed
        );
        for f in &summary.files {
            println!("wrote {}", f.display());
        }
    })?;
    Ok(ExitCode::SUCCESS)
}

fn export(args: ExportArgs, out: &Output) -> anyhow::Result<ExitCode> {
    let table = WindTable::read(&args.calibration)?;
    let fixed = FixedTable::from_table(&table);
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("cannot create {}", args.out.display()))?;
    let bin = args.out.join("wind_table.bin");
    let header = args.out.join("wind_table.h");
    std::fs::write(&bin, to_binary(&fixed))
        .with_context(|| format!("cannot write {}", bin.display()))?;
    std::fs::write(&header, to_c_header(&fixed))
        .with_context(|| format!("cannot write {}", header.display()))?;
    let bytes = binary_len(fixed.sensors);
    out.result(
        &serde_json::json!({"binary": bin, "header": header, "binary_bytes": bytes, "sensors": fixed.sensors}),
        || {
            println!("{} ({bytes} bytes), {}", bin.display(), header.display());
        },
    )?;
    Ok(ExitCode::SUCCESS)
}
