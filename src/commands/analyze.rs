//! `plumelab analyze DATASET --out DIR`, `plumelab analyze DATASET --figures DIR --format pdf`

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use analysis::{
    analyze_datasets, write_figures, write_report, AnalysisOptions, FigureFormat, IntervalMethods,
    PoseSource, Preamble, Smoothing, ThresholdFallback, UpwindDistance,
};
use clap::{Args, ValueEnum};
use datasets::ThresholdRule;

use crate::output::Output;

/// Where the upwind distance d_u is measured to.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum UpwindArg {
    /// The source's centre (the thesis's definition; a straight success has
    /// d_o a little below 1, and the exponential interval is then unavailable).
    ToSource,
    /// The target area's edge as the robot's body meets it (source radius
    /// plus --robot-radius-m): a straight run has d_o = 1.
    ToTargetEdge,
}

/// Which poses the paths are measured on.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum PosesArg {
    /// Camera (or simulation) poses; a run with only odometry poses is
    /// measured on them, and the report says so.
    Tracked,
    /// The robots' odometry poses alone.
    Odometry,
}

/// `START:END` seconds from a run's start.
fn window(text: &str) -> Result<(f64, f64), String> {
    let bad = || format!("'{text}': use START:END in seconds from the run's start, e.g. 0:5");
    let (a, b) = text.split_once(':').ok_or_else(bad)?;
    match (a.trim().parse::<f64>(), b.trim().parse::<f64>()) {
        (Ok(a), Ok(b)) if a.is_finite() && b.is_finite() && a <= b => Ok((a, b)),
        _ => Err(bad()),
    }
}

/// A format of `--figures`.
#[derive(Debug, Clone, Copy, PartialEq, ValueEnum)]
pub enum FormatArg {
    /// Vector, at print size (a column figure 8.5 cm wide), its fonts embedded.
    Pdf,
    /// Vector; its text in the viewer's fonts (DejaVu Sans, else sans-serif).
    Svg,
    /// 216 dpi at print size.
    Png,
}

impl From<FormatArg> for FigureFormat {
    fn from(f: FormatArg) -> FigureFormat {
        match f {
            FormatArg::Pdf => FigureFormat::Pdf,
            FormatArg::Svg => FigureFormat::Svg,
            FormatArg::Png => FigureFormat::Png,
        }
    }
}

#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum CiArg {
    /// Student t (normal data).
    T,
    /// Exponential: chi-square with 2n degrees of freedom on d_o - 1.
    Exp,
    /// Bootstrap percentile and BCa.
    Bootstrap,
    All,
}

/// Per-run metrics (travelled and upwind distance, distance overhead, time
/// to target, ratio in plume, speeds), the per-configuration table with
/// intervals, comparisons, team expectations, figures and an HTML report.
/// DATASET is a folder of run files or an exported Parquet folder; give
/// several (the shards of a cluster sweep) to analyse them as one. Samples
/// are read a batch at a time, so a dataset larger than memory is fine.
#[derive(Debug, Args)]
pub struct AnalyzeArgs {
    #[arg(required = true, num_args = 1..)]
    pub dataset: Vec<PathBuf>,
    /// Output folder: report.html, CSV and JSON tables, figures/ (each
    /// figure as SVG and PNG, with the CSV of its data).
    #[arg(long, required_unless_present = "figures")]
    pub out: Option<PathBuf>,
    /// Write the figures alone into this folder, for a manuscript: no
    /// report, no tables; each figure in every --format, beside the CSV of
    /// the data it was drawn from. With --out too, both are written.
    #[arg(long, value_name = "DIR")]
    pub figures: Option<PathBuf>,
    /// The formats of --figures: pdf, svg, png; repeat the flag or give a
    /// comma-separated list (`--format pdf,png`).
    #[arg(
        long = "format",
        value_enum,
        value_delimiter = ',',
        default_value = "pdf",
        requires = "figures"
    )]
    pub formats: Vec<FormatArg>,
    /// Group runs by this field: configuration (default), algorithm,
    /// campaign, obstacles (the obstacle configuration), or an algorithm
    /// parameter's name (for sweeps).
    #[arg(long)]
    pub group_by: Option<String>,
    /// Only the runs this condition selects, in SQL over the runs table:
    /// run_id, campaign, configuration, algorithm, group, outcome, success,
    /// outcome_time_s, duration_s, source_x, source_y, source_radius,
    /// team_size, odor_threshold, obstacles, source_crosswind_m,
    /// source_speed_m_s and param_NAME per algorithm parameter
    /// (Parquet partitions of no selected run are not read), for example
    /// "algorithm = 'casting' AND param_beta_deg > 20".
    #[arg(long = "where", value_name = "CONDITION")]
    pub selection: Option<String>,
    #[arg(long, value_enum, default_value_t = CiArg::All)]
    pub ci: CiArg,
    /// Confidence level of every interval.
    #[arg(long, default_value_t = 0.95)]
    pub level: f64,
    /// Team sizes for the expected team performance, comma separated.
    #[arg(long, value_delimiter = ',', default_value = "1,2,5")]
    pub teams: Vec<u32>,
    /// Where d_u is measured to.
    #[arg(long, value_enum, default_value_t = UpwindArg::ToSource)]
    pub upwind_distance: UpwindArg,
    /// The robot body's radius for --upwind-distance to-target-edge
    /// (Khepera III: 6 cm).
    #[arg(long, default_value_t = 0.06)]
    pub robot_radius_m: f64,
    /// The plume threshold (sensor units) of robots whose run records no
    /// fresh-air baseline and states no `threshold` parameter. A recorded
    /// per-robot threshold, else the run's parameter, always comes first;
    /// runs with no threshold at all get no ratio in plume (a problem of
    /// the run, listed in the report).
    #[arg(long, value_name = "VALUE", conflicts_with = "baseline")]
    pub threshold: Option<f64>,
    /// For such robots: a threshold rule (`delta:UNITS` or `sd:K`) over
    /// their readings in --baseline-window, a fresh-air period of the run.
    #[arg(long, value_name = "RULE", value_parser = str::parse::<ThresholdRule>, requires = "baseline_window")]
    pub baseline: Option<ThresholdRule>,
    /// The fresh-air window of --baseline: START:END seconds from the
    /// run's start (stated, never assumed).
    #[arg(long, value_name = "START:END", value_parser = window, requires = "baseline")]
    pub baseline_window: Option<(f64, f64)>,
    /// Which poses the paths are measured on (never mixed).
    #[arg(long, value_enum, default_value_t = PosesArg::Tracked)]
    pub poses: PosesArg,
    /// `none` (the raw recorded path) or `moving-average:K` (K poses).
    #[arg(long, default_value = "none", value_parser = str::parse::<Smoothing>)]
    pub smoothing: Smoothing,
    /// Bootstrap resamples.
    #[arg(long, default_value_t = 9999)]
    pub resamples: usize,
    /// Monte Carlo samples of each team expectation.
    #[arg(long, default_value_t = 100_000)]
    pub team_samples: usize,
    /// Seed of the bootstrap and the Monte Carlo.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// What to put at the top of report.html (what made the data, for
    /// example): an HTML fragment, or a `.json` file of the steps that made
    /// it (`plumelab.preamble/1`, as `plumelab demo` writes), which the
    /// report renders.
    #[arg(long, value_name = "FILE")]
    pub preamble: Option<PathBuf>,
    /// The runs the trajectory figure shows, by id, comma separated
    /// (default: the first configuration's first five).
    #[arg(long, value_name = "RUN_ID,...", value_delimiter = ',')]
    pub trajectories: Vec<String>,
    /// Leave out the runs this file lists (a CSV `run_id,reason`: runs
    /// whose wind readings the experimenter marks as detrimental, thesis
    /// 3.3.3.3); the report lists those left out and why.
    #[arg(long, value_name = "FILE")]
    pub annotations: Option<PathBuf>,
}

pub fn run(args: AnalyzeArgs, out: &Output) -> anyhow::Result<ExitCode> {
    if let (Some(report), Some(figures)) = (&args.out, &args.figures) {
        // The figure set removes the formats not asked for and writes each
        // figure's data CSV: in the report's folders it would delete the
        // report's figures or overwrite its tables.
        let absolute = |p: &Path| std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf());
        let (report, figures) = (absolute(report), absolute(figures));
        if figures == report || figures == report.join("figures") {
            anyhow::bail!(
                "--figures {} is the report's own folder (--out {}): give the figure set a folder of its own",
                figures.display(),
                report.display()
            );
        }
    }
    let mut options = AnalysisOptions {
        group_by: args.group_by.clone(),
        selection: args.selection.clone(),
        trajectory_runs: args.trajectories.clone(),
        ..Default::default()
    };
    options.metrics.smoothing = args.smoothing;
    options.metrics.upwind_distance = match args.upwind_distance {
        UpwindArg::ToSource => UpwindDistance::ToSource,
        UpwindArg::ToTargetEdge => UpwindDistance::ToTargetEdge {
            robot_radius_m: args.robot_radius_m,
        },
    };
    options.metrics.threshold = match (args.threshold, args.baseline, args.baseline_window) {
        (Some(v), _, _) => ThresholdFallback::Fixed(v),
        (None, Some(rule), Some(window_s)) => ThresholdFallback::Baseline { rule, window_s },
        _ => ThresholdFallback::None,
    };
    options.metrics.poses = match args.poses {
        PosesArg::Tracked => PoseSource::Tracked,
        PosesArg::Odometry => PoseSource::Odometry,
    };
    options.summary.level = args.level;
    options.summary.methods = match args.ci {
        CiArg::T => IntervalMethods::T,
        CiArg::Exp => IntervalMethods::Exponential,
        CiArg::Bootstrap => IntervalMethods::Bootstrap,
        CiArg::All => IntervalMethods::All,
    };
    options.summary.resamples = args.resamples;
    options.summary.seed = args.seed;
    options.summary.team_sizes = args.teams.clone();
    options.summary.team_samples = args.team_samples;
    options.validate()?;
    // Read first, so that a bad preamble or annotations file is refused
    // before any data is read.
    let preamble = args.preamble.as_deref().map(Preamble::read).transpose()?;
    options.annotations = args
        .annotations
        .as_deref()
        .map(analysis::Annotations::read)
        .transpose()?;
    let bar = out.progress(None, "reading");
    let result = analyze_datasets(&args.dataset, &options, &mut |p| {
        if bar.length() != Some(p.total) {
            bar.set_length(p.total);
            bar.set_message(format!("reading {}", p.unit));
        }
        bar.set_position(p.done);
    })?;
    let mut result = result;
    if let Some(preamble) = preamble {
        result.preamble = preamble;
    }
    let mut files = Vec::new();
    if let Some(dir) = &args.out {
        bar.set_message("writing the report");
        std::fs::create_dir_all(dir)?;
        files.extend(write_report(&result, dir)?);
    }
    if let Some(dir) = &args.figures {
        bar.set_message("writing the figures");
        let formats: Vec<FigureFormat> = args.formats.iter().map(|&f| f.into()).collect();
        files.extend(write_figures(&result, dir, &formats)?);
    }
    bar.finish_and_clear();
    for c in &result.configurations {
        for u in &c.distance_overhead_ci_unavailable {
            eprintln!(
                "note: {}: no {} interval: {}",
                c.configuration, u.method, u.unavailable
            );
        }
    }
    if let Some(n) = result.threshold_sources.get("none") {
        eprintln!("note: {n} robot(s) have no odor threshold, so no ratio in plume (their runs record no baseline and state no threshold parameter): give --threshold VALUE, or --baseline RULE with --baseline-window START:END");
    }
    if !result.left_out.is_empty() {
        eprintln!(
            "note: {} annotated run(s) left out (report.html, left-out.csv)",
            result.left_out.len()
        );
    }
    let problems: usize = result.configurations.iter().map(|c| c.problems.len()).sum();
    if problems > 0 {
        eprintln!("warning: {problems} run(s) have metrics that could not be computed; see report.html or runs.csv");
    }
    out.result(&result, || {
        let wrote: Vec<String> = args
            .out
            .iter()
            .map(|d| format!("report: {}", d.join("report.html").display()))
            .chain(
                args.figures
                    .iter()
                    .map(|d| format!("figures: {}", d.display())),
            )
            .collect();
        println!(
            "{} runs in {:.2} s ({}); {}",
            result.runs,
            result.seconds,
            result.smoothing,
            wrote.join("; ")
        );
        println!(
            "{:<16} {:>5} {:>8} {:>10} {:>22} {:>9} {:>8} {:>19}",
            "configuration",
            "runs",
            "success",
            "d_o",
            "t interval",
            "d_t [m]",
            "time [s]",
            "time/wall/gave up"
        );
        for c in &result.configurations {
            let t = c.distance_overhead_ci.iter().find(|i| i.method == "t");
            println!(
                "{:<16} {:>5} {:>7.0}% {:>10} {:>22} {:>9} {:>8} {:>19}",
                c.configuration,
                c.runs,
                c.success_rate * 100.0,
                c.distance_overhead_mean
                    .map(|v| format!("{v:.4}"))
                    .unwrap_or("-".into()),
                t.map(|i| format!("[{:.4}, {:.4}]", i.lower, i.upper))
                    .unwrap_or("-".into()),
                c.travelled_distance_mean_m
                    .map(|v| format!("{v:.2}"))
                    .unwrap_or("-".into()),
                c.time_to_target_mean_s
                    .map(|v| format!("{v:.1}"))
                    .unwrap_or("-".into()),
                format!(
                    "{}/{}/{}",
                    c.failures.time_limit, c.failures.touched_wall, c.failures.gave_up
                ),
            );
        }
        println!(
            "(distance statistics over successful runs only; {} files written)",
            files.len()
        );
    })?;
    Ok(ExitCode::SUCCESS)
}
