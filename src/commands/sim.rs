//! `plumelab sim ...`

use std::collections::BTreeMap;
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{bail, Context};
use calib::rose::OdometryFactors;
use clap::{Args, Subcommand};
use datasets::Arena;
use serde::{Deserialize, Serialize};
use sim::{plume_profile, run_sweep, Shard, Sweep, SweepOptions};
use synth::{
    lab_cameras, random_walks, read_capture_manifest, record_wind_board, robot_paths,
    simulate_rose, write_rose, write_videos, BoardDesign, BoardMotion, RosePlan, VideoPlan,
    WindBoardPlan, BOARD_COMMENT,
};

use charts::{BarChart, Figure, LineChart, Series};

use crate::output::Output;

#[derive(Debug, Subcommand)]
pub enum SimCommand {
    /// Simulate every run of a sweep and write them as run files (OUT/CONFIGURATION/RUN.mcap).
    Runs(RunsArgs),
    /// Measure the filament plume's cross-wind profile (time-averaged width, time in plume).
    Plume(PlumeArgs),
    /// Scan a configuration's simulated tunnel as the traversing system
    /// does (odor 30 x 5 cm, 20 s a point; wind 20 cm, 25 readings) into a
    /// scan file, the known answer for `tunnel fit`.
    Scan(ScanArgs),
    /// Record a synthetic wind-direction board (CSV t,s1..sN,angle_deg) for `calib wind`.
    Wind(WindArgs),
    /// Drive a synthetic rose pattern under the cameras: odometry, camera
    /// tracks, references and rose.toml for `calib rose`, with the truth.
    Rose(RoseArgs),
    /// Render camera video of robots (a run file's, or random walks):
    /// lossless FFV1 MKV per camera, calibrations, session.toml, truth.csv.
    Video(VideoArgs),
}

/// Each camera's frames through its true Tsai model: a dark floor with
/// sensor noise, red and green LEDs (5 cm apart, 10 cm up) with saturated
/// cores and bloom, reflections of LEDs near the metal walls as false
/// blobs, neighbouring cameras overlapping. Written as FFV1 in MKV (what
/// OpenCV reads losslessly), with each camera's calibration, a camera
/// capture manifest (plumelab.session/1) and truth.csv
/// (frame,t,robot,x,y,heading).
#[derive(Debug, Args)]
pub struct VideoArgs {
    /// The cameras: a capture manifest whose calibrations are the
    /// truth. Default: the lab's six cameras.
    #[arg(long)]
    pub cameras: Option<PathBuf>,
    /// Robots from a run file's poses (for example a simulated run).
    #[arg(long, conflicts_with = "robots")]
    pub run: Option<PathBuf>,
    /// Or this many robots on random walks that cross each other.
    #[arg(long, default_value_t = 5)]
    pub robots: u32,
    /// Seconds of video (default: the run's duration, or 20 s).
    #[arg(long)]
    pub seconds: Option<f64>,
    /// Frames per second.
    #[arg(long, default_value_t = 10.0)]
    pub fps: f64,
    /// Render at WIDTHxHEIGHT pixels instead of the cameras' own size (the
    /// same view over the same sensor, sampled more or less finely).
    #[arg(long, value_parser = super::args::parse_size)]
    pub size: Option<(u32, u32)>,
    /// Seed of the noise (and of the random walks).
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Output folder (created if missing).
    #[arg(long)]
    pub out: PathBuf,
}

/// A Khepera III (8.84 cm wheel base) drives 49 overlapping circles of
/// 1.15 m radius over the floor and three reference circles from marked
/// points, steered along them by its true pose while its odometry
/// integrates encoder ticks with the nominal wheel radii: the true wheels
/// differ by --wheel-mismatch-mm (a calibrated robot: 0.02-0.04 mm; an
/// uncalibrated one about 0.08 mm) and by a 0.15 % common scale; encoders
/// quantise, wheels slip a little. Each camera sees the marker through its
/// true Tsai model with --pixel-noise-px of noise and 1 % of frames lost.
///
/// Writes DIR/rose.toml, odometry.csv, references.toml, one CAMERA.csv per
/// camera, truth.csv (t,x,y) and the true calibrations with their camera
/// session under DIR/truth/.
#[derive(Debug, Args)]
pub struct RoseArgs {
    /// The cameras: a capture manifest (plumelab.session/1) whose
    /// calibrations are the truth. Default: the lab's six cameras (18 m x
    /// 4 m floor, lenses 1.7 m up and 1.6 m above the LEDs, 1.8 mm lenses,
    /// 1024x768, 4.6 um pixels).
    #[arg(long)]
    pub cameras: Option<PathBuf>,
    /// Output folder (created if missing).
    #[arg(long)]
    pub out: PathBuf,
    /// Seed of slip, detection noise and dropouts.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// True right minus left wheel diameter, mm (the odometry is not told).
    #[arg(long, default_value_t = 0.03)]
    pub wheel_mismatch_mm: f64,
    /// Circles of the pattern (besides the three reference circles).
    #[arg(long, default_value_t = 49)]
    pub circles: usize,
    /// Detection noise, pixels.
    #[arg(long, default_value_t = 0.5)]
    pub pixel_noise_px: f64,
}

/// The board turns at a constant rate in a laminar 1 m/s wind (or is held
/// at fixed angles); its sensors (six, or the first board's four) have
/// their own gain, offset, noise and slow drift (see synth/README.md). The board's identity is --board; the
/// recording's noise is --seed: record a board twice with two seeds for a
/// calibration and an evaluation.
#[derive(Debug, Args)]
pub struct WindArgs {
    /// The recording to write (CSV).
    #[arg(long)]
    pub out: PathBuf,
    /// Full turns to record.
    #[arg(long, default_value_t = 10.0)]
    pub turns: f64,
    /// The robot's turn rate, degrees per second (counter-clockwise).
    #[arg(long, default_value_t = 6.0)]
    pub turn_rate_deg_s: f64,
    /// Hold the robot at these wind angles instead of turning (degrees, comma separated).
    #[arg(long, value_delimiter = ',')]
    pub fixed_angles: Vec<f64>,
    /// With --fixed-angles: seconds held at each angle.
    #[arg(long, default_value_t = 20.0)]
    pub seconds_per_angle: f64,
    /// The wind angle at the first sample, degrees.
    #[arg(long, default_value_t = 0.0)]
    pub start_angle_deg: f64,
    /// The board (its gains, offsets and drift).
    #[arg(long, default_value_t = 1)]
    pub board: u64,
    /// The recording's noise.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Record the thesis's first board (2.1.4.2): 4 thermistors around a
    /// star-shaped obstacle, its estimator at 10 degrees without the prior
    /// term (the default is the second: 6 in tubes, 0.7 degrees, prior).
    #[arg(long)]
    pub first_board: bool,
    /// The board's thermistors, 3..8 (instead of the design's).
    #[arg(long)]
    pub sensors: Option<usize>,
    /// The board's estimator resolution, degrees (instead of the design's).
    #[arg(long)]
    pub resolution_deg: Option<f64>,
    /// The board's estimator runs without the prior term.
    #[arg(long)]
    pub no_prior: bool,
}

/// A sweep file lists configurations (algorithm, parameters, plume model,
/// sensor noise, team size) and the runs per configuration; see
/// sim/sweeps/ for the thesis's experiments. Run i of the sweep gets a
/// seed derived from the sweep's seed and i, so the files are the same for
/// any --jobs and any run can be replayed alone with --only.
#[derive(Debug, Args)]
pub struct RunsArgs {
    /// The sweep file (TOML).
    #[arg(long)]
    pub config: PathBuf,
    /// Output folder (created if missing).
    #[arg(long)]
    pub out: PathBuf,
    /// Seed every run's seed derives from, instead of the sweep file's
    /// `seed` (the same files as the sweep file with `seed = N`).
    #[arg(long, value_name = "N")]
    pub seed: Option<u64>,
    /// Worker threads (default: one per core).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Simulate only these runs (ids like `A-003`, comma separated).
    #[arg(long, value_delimiter = ',')]
    pub only: Vec<String>,
    /// Only list the runs with their seeds; simulate nothing.
    #[arg(long)]
    pub plan: bool,
    /// Continue an interrupted sweep in the same --out folder: complete run
    /// files are kept (each read back and checked), cut, damaged or missing
    /// ones are simulated again. The result is byte-identical to an
    /// uninterrupted sweep.
    #[arg(long)]
    pub resume: bool,
    /// Run only shard K of N: every N-th run of the plan starting at run K
    /// (1-based), e.g. `--shard $SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT`.
    /// The N shards together are the whole sweep, file for file.
    #[arg(long, value_name = "K/N")]
    pub shard: Option<Shard>,
    /// Also draw the success rate per configuration into this folder (SVG, PNG and the data as CSV).
    #[arg(long)]
    pub plot: Option<PathBuf>,
}

#[derive(Debug, Args)]
pub struct PlumeArgs {
    /// The sweep file whose configuration's plume to measure.
    #[arg(long)]
    pub config: PathBuf,
    /// The configuration (label); default: the first.
    #[arg(long)]
    pub configuration: Option<String>,
    /// Distance downwind of the source of the cross-section, metres.
    #[arg(long, default_value_t = 14.0)]
    pub downwind_m: f64,
    /// Simulated time averaged over, seconds (after the plume has filled the arena).
    #[arg(long, default_value_t = 300.0)]
    pub duration_s: f64,
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Also draw the profile, and the concentration one robot of this
    /// configuration senses over a run (its first run), into this folder.
    #[arg(long)]
    pub plot: Option<PathBuf>,
}

pub fn run(cmd: SimCommand, out: &Output) -> anyhow::Result<ExitCode> {
    match cmd {
        SimCommand::Runs(args) => runs(args, out),
        SimCommand::Plume(args) => plume(args, out),
        SimCommand::Scan(args) => scan(args, out),
        SimCommand::Wind(args) => wind(args, out),
        SimCommand::Rose(args) => rose(args, out),
        SimCommand::Video(args) => video(args, out),
    }
}

#[derive(Debug, Args)]
pub struct ScanArgs {
    /// The sweep file of the tunnel to scan.
    #[arg(long)]
    pub config: PathBuf,
    /// The configuration (label); default: the first.
    #[arg(long)]
    pub configuration: Option<String>,
    /// The scan file to write (plumelab.scan/1).
    #[arg(long)]
    pub out: PathBuf,
    /// The odor grid, X0:X1:DX,Y0:Y1:DY in metres (default: the thesis's
    /// 30 x 5 cm over 11 m downwind of the source, the whole width).
    #[arg(long, value_name = "X0:X1:DX,Y0:Y1:DY")]
    pub grid: Option<String>,
    /// The anemometer's grid, the same way (default: 20 x 20 cm over 11 m).
    #[arg(long, value_name = "X0:X1:DX,Y0:Y1:DY", conflicts_with = "no_wind")]
    pub wind_grid: Option<String>,
    /// No wind points.
    #[arg(long)]
    pub no_wind: bool,
    /// Seconds averaged per odor point.
    #[arg(long, default_value_t = 20.0)]
    pub averaging_s: f64,
    /// Seconds the probe waits at a point before averaging.
    #[arg(long, default_value_t = 0.0)]
    pub settle_s: f64,
    /// Also record the wind's direction at each wind point.
    #[arg(long)]
    pub wind_direction: bool,
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
}

/// `X0:X1:DX,Y0:Y1:DY` as a scan grid.
fn parse_grid(text: &str) -> anyhow::Result<sim::ScanGrid> {
    let axis = |part: &str| -> anyhow::Result<sim::GridAxis> {
        let v: Vec<f64> = part
            .split(':')
            .map(|n| n.trim().parse::<f64>())
            .collect::<Result<_, _>>()
            .with_context(|| format!("grid axis '{part}': not numbers"))?;
        let [from_m, to_m, step_m] = v[..] else {
            bail!("grid axis '{part}': expected FROM:TO:STEP");
        };
        Ok(sim::GridAxis {
            from_m,
            to_m,
            step_m,
        })
    };
    let Some((x, y)) = text.split_once(',') else {
        bail!("grid '{text}': expected X0:X1:DX,Y0:Y1:DY");
    };
    Ok(sim::ScanGrid {
        x: axis(x)?,
        y: axis(y)?,
    })
}

/// What `sim scan` wrote (`--json`).
#[derive(Debug, Serialize)]
pub struct SimScanSummary {
    /// The scan file.
    pub scan: PathBuf,
    /// Odor points.
    pub odor_points: usize,
    /// Wind points (speed, and direction if asked).
    pub wind_points: usize,
}

fn scan(args: ScanArgs, out: &Output) -> anyhow::Result<ExitCode> {
    let sweep = Sweep::from_file(&args.config)?;
    let config = sweep
        .configuration(args.configuration.as_deref())
        .with_context(|| args.config.display().to_string())?;
    let mut plan = sim::ScanPlan::thesis(config, args.seed);
    if let Some(grid) = &args.grid {
        plan.odor_grid = parse_grid(grid).context("--grid")?;
    }
    if let Some(grid) = &args.wind_grid {
        plan.wind_grid = Some(parse_grid(grid).context("--wind-grid")?);
    }
    if args.no_wind {
        plan.wind_grid = None;
    }
    plan.averaging_s = args.averaging_s;
    plan.settle_s = args.settle_s;
    plan.wind_direction = args.wind_direction;
    let scan = sim::synthetic_scan(config, &plan)?;
    scan.write(&args.out)?;
    let odor_points = scan.points_of(datasets::ScanQuantity::Odor).count();
    let summary = SimScanSummary {
        scan: args.out.clone(),
        odor_points,
        wind_points: scan.points.len() - odor_points,
    };
    out.result(&summary, || {
        println!(
            "wrote {} ({} odor points, {} wind points)",
            summary.scan.display(),
            summary.odor_points,
            summary.wind_points
        );
    })?;
    Ok(ExitCode::SUCCESS)
}

#[derive(Serialize)]
struct PlanEntry<'a> {
    run_id: &'a str,
    configuration: &'a str,
    index: usize,
    seed: u64,
}

fn runs(args: RunsArgs, out: &Output) -> anyhow::Result<ExitCode> {
    let mut sweep = Sweep::from_file(&args.config)?;
    if let Some(seed) = args.seed {
        sweep.seed = seed;
    }
    let planned = sweep
        .select(&args.only, args.shard)
        .with_context(|| args.config.display().to_string())?;
    if args.plan {
        let entries: Vec<PlanEntry> = planned
            .iter()
            .map(|p| PlanEntry {
                run_id: &p.run_id,
                configuration: &sweep.configurations[p.configuration].label,
                index: p.index,
                seed: p.seed,
            })
            .collect();
        out.result(&entries, || {
            for e in &entries {
                println!("{}\t{}\tseed {}", e.run_id, e.configuration, e.seed);
            }
        })?;
        return Ok(ExitCode::SUCCESS);
    }
    let mut pool = rayon::ThreadPoolBuilder::new();
    if let Some(jobs) = args.jobs {
        if jobs == 0 {
            bail!("--jobs must be at least 1");
        }
        pool = pool.num_threads(jobs);
    }
    let pool = pool.build().context("cannot start worker threads")?;
    let bar = out.progress(Some(planned.len() as u64), "simulating");
    let options = SweepOptions {
        resume: args.resume,
    };
    let summary =
        pool.install(|| run_sweep(&sweep, &planned, &args.out, &options, &|_| bar.inc(1)))?;
    bar.finish_and_clear();
    if let Some(dir) = &args.plot {
        let chart = BarChart {
            title: format!("{}: success rate per configuration", summary.sweep),
            y_label: "success rate".into(),
            bars: summary
                .configurations
                .iter()
                .map(|c| (c.configuration.clone(), c.success_rate))
                .collect(),
            whiskers: vec![],
            dots: vec![],
            y_range: Some((0.0, 1.0)),
        };
        for f in chart.write(&dir.join("success-rate"))? {
            eprintln!("wrote {}", f.display());
        }
    }
    out.result(&summary, || {
        println!(
            "{}: {} runs in {:.1} s ({:.0} runs/s) -> {}",
            summary.sweep,
            summary.runs,
            summary.seconds,
            summary.simulated as f64 / summary.seconds.max(1e-9),
            summary.out_dir.display()
        );
        if args.resume {
            println!(
                "resumed: {} complete runs kept, {} cut or damaged runs redone, {} simulated in all",
                summary.kept, summary.redone, summary.simulated
            );
        }
        println!(
            "{:<20} {:>5} {:>9} {:>8} {:>12}  failures: time limit / wall / gave up / other, aborted",
            "configuration", "runs", "successes", "rate", "mean time s"
        );
        for c in &summary.configurations {
            let f = c.failures;
            println!(
                "{:<20} {:>5} {:>9} {:>7.0}% {:>12.1}  {} / {} / {} / {}, {}",
                c.configuration,
                c.runs,
                c.successes,
                100.0 * c.success_rate,
                c.mean_duration_s,
                f.time_limit,
                f.touched_wall,
                f.gave_up,
                f.other,
                f.aborted
            );
        }
    })?;
    Ok(ExitCode::SUCCESS)
}

fn plume(args: PlumeArgs, out: &Output) -> anyhow::Result<ExitCode> {
    let sweep = Sweep::from_file(&args.config)?;
    let config = sweep
        .configuration(args.configuration.as_deref())
        .with_context(|| args.config.display().to_string())?;
    let profile: sim::PlumeProfile =
        plume_profile(config, args.seed, args.downwind_m, args.duration_s)?;
    if let Some(dir) = &args.plot {
        let profile_chart = LineChart {
            title: format!(
                "time in plume {} m downwind (threshold {:e})",
                profile.downwind_m, profile.threshold
            ),
            x_label: "cross-wind offset from the centre line [m]".into(),
            y_label: "fraction of time in plume".into(),
            series: vec![Series {
                name: format!("binary width {:.3} m", profile.binary_width_m),
                points: profile
                    .offsets_m
                    .iter()
                    .copied()
                    .zip(profile.time_in_plume.iter().copied())
                    .collect(),
            }],
            horizontal_line: None,
            log_y: false,
        };
        let mut files = profile_chart.write(&dir.join("plume-profile"))?;
        let trace = sim::concentration_trace(&sweep, &config.label, 0)?;
        let run = &trace.metadata;
        let trace_chart = LineChart {
            title: format!(
                "{}: concentration at robot 0 ({}, {})",
                run.run_id, run.algorithm, run.outcome.reason
            ),
            x_label: "time [s]".into(),
            y_label: "concentration (log)".into(),
            series: vec![Series {
                name: "robot 0".into(),
                // A log axis has no 0: no odor is drawn at 1.
                points: trace
                    .readings
                    .iter()
                    .map(|&(t, c)| (t, c.max(1.0)))
                    .collect(),
            }],
            horizontal_line: trace.threshold.map(|t| ("threshold".to_string(), t)),
            log_y: true,
        };
        files.extend(trace_chart.write(&dir.join("concentration"))?);
        for f in files {
            eprintln!("wrote {}", f.display());
        }
    }
    out.result(&profile, || {
        println!(
            "{} m downwind ({} filament samples over {} s):",
            profile.downwind_m, profile.samples, args.duration_s
        );
        println!(
            "  filament spread: sd {:.3} m, width (4 sd) {:.3} m, centre offset {:+.3} m",
            profile.lateral_sd_m, profile.width_m, profile.mean_offset_m
        );
        println!(
            "  binary plume at threshold {:e}: {:.3} m wide (time in plume integrated across)",
            profile.threshold, profile.binary_width_m
        );
        for (o, f) in profile.offsets_m.iter().zip(&profile.time_in_plume) {
            if *f > 0.0 {
                println!("  {:+.2} m  {:5.1} % in plume", o, 100.0 * f);
            }
        }
    })?;
    Ok(ExitCode::SUCCESS)
}

/// What `sim video` wrote (`--json`).
#[derive(Debug, Serialize, Deserialize)]
pub struct SimVideoSummary {
    /// The output folder.
    pub out: PathBuf,
    /// Its capture manifest.
    pub session: PathBuf,
    /// Its truth (`frame,t,robot,x,y,heading`).
    pub truth: PathBuf,
    /// Cameras rendered.
    pub cameras: usize,
    /// Robots rendered.
    pub robots: usize,
    /// Frames of each camera's video.
    pub frames_per_camera: u64,
    /// Every file written.
    pub files: Vec<PathBuf>,
}

fn video(args: VideoArgs, out: &Output) -> anyhow::Result<ExitCode> {
    let mut cameras = match &args.cameras {
        Some(path) => read_capture_manifest(path)?.0,
        None => lab_cameras(),
    };
    if let Some((w, h)) = args.size {
        for c in &mut cameras {
            c.camera = synth::resampled(&c.camera, w, h);
        }
    }
    let run = match &args.run {
        Some(path) => Some(
            datasets::runlog::read_run(path, datasets::runlog::ReadMode::Strict)
                .with_context(|| format!("cannot read {}", path.display()))?
                .run,
        ),
        None => None,
    };
    let seconds = args
        .seconds
        .or(run.as_ref().map(|r| r.metadata.duration_s))
        .unwrap_or(20.0);
    let mut plan = VideoPlan::lab(seconds, args.seed);
    plan.fps = args.fps;
    // Checked before any robot is generated (write_videos checks it too).
    plan.validate()?;
    let robots = match &run {
        Some(run) => robot_paths(run),
        None => random_walks(
            args.robots,
            plan.seconds,
            args.seed,
            (Arena::LAB.length_m, Arena::LAB.width_m),
        )?,
    };
    let frames = plan.frames();
    let bar = out.progress(
        Some(frames * cameras.len() as u64),
        "rendering camera frames",
    );
    let files = write_videos(&args.out, &cameras, &robots, &plan, |done, _| {
        bar.set_position(done as u64)
    })?;
    bar.finish_and_clear();
    let summary = SimVideoSummary {
        out: args.out.clone(),
        session: args.out.join("session.toml"),
        truth: args.out.join("truth.csv"),
        cameras: cameras.len(),
        robots: robots.len(),
        frames_per_camera: frames,
        files,
    };
    out.result(&summary, || {
        println!(
            "{} cameras x {} frames of {} robots -> {}",
            summary.cameras,
            summary.frames_per_camera,
            summary.robots,
            summary.session.display()
        );
    })?;
    Ok(ExitCode::SUCCESS)
}

/// What `sim rose` wrote (`--json`).
#[derive(Debug, Serialize, Deserialize)]
pub struct SimRoseSummary {
    /// The output folder.
    pub out: PathBuf,
    /// Its rose-pattern manifest (`rose.toml`).
    pub manifest: PathBuf,
    /// The true marker positions (`t,x,y`).
    pub truth: PathBuf,
    /// Circles driven, the reference circles with them.
    pub circles: usize,
    /// Odometry samples recorded.
    pub odometry_samples: usize,
    /// Seconds of the drive.
    pub seconds_driven: f64,
    /// Each camera's track samples, by camera.
    pub camera_samples: BTreeMap<String, usize>,
    /// The robot's true wheels, which its odometry was not told.
    pub true_odometry_factors: TrueOdometryFactors,
    /// Every file written.
    pub files: Vec<PathBuf>,
}

/// The true odometry factors of a synthetic rose pattern.
#[derive(Debug, Serialize, Deserialize)]
pub struct TrueOdometryFactors {
    /// Common scale of both wheels' travels.
    pub scale: f64,
    /// Right/left imbalance.
    pub imbalance: f64,
    /// The right wheel's radius over the left's.
    pub right_left_radius_ratio: f64,
}

fn rose(args: RoseArgs, out: &Output) -> anyhow::Result<ExitCode> {
    let (cameras, marker_height_m) = match &args.cameras {
        Some(path) => read_capture_manifest(path)?,
        None => (lab_cameras(), lab::LAB_CAMERAS.marker_height_m),
    };
    let mut plan = RosePlan::lab(args.seed);
    plan.diameter_mismatch_mm = args.wheel_mismatch_mm;
    plan.circles = args.circles;
    plan.pixel_noise_px = args.pixel_noise_px;
    plan.marker_height_m = marker_height_m;
    let bar = out.progress(None, "driving the rose pattern");
    let recording = simulate_rose(&cameras, &plan)?;
    let files = write_rose(&args.out, &cameras, &plan, &recording)?;
    bar.finish_and_clear();
    let (scale, imbalance) = recording.true_factors;
    let summary = SimRoseSummary {
        out: args.out.clone(),
        manifest: args.out.join("rose.toml"),
        truth: args.out.join("truth.csv"),
        circles: plan.circles + plan.references.len(),
        odometry_samples: recording.odometry.len(),
        seconds_driven: recording.odometry.last().map_or(0.0, |s| s.t),
        camera_samples: cameras
            .iter()
            .zip(&recording.tracks)
            .map(|(c, t)| (c.name.clone(), t.len()))
            .collect(),
        true_odometry_factors: TrueOdometryFactors {
            scale,
            imbalance,
            right_left_radius_ratio: OdometryFactors { scale, imbalance }.right_left_radius_ratio(),
        },
        files,
    };
    out.result(&summary, || {
        println!(
            "{} circles, {} odometry samples over {:.0} s, {} cameras -> {}",
            summary.circles,
            summary.odometry_samples,
            summary.seconds_driven,
            cameras.len(),
            summary.manifest.display()
        );
    })?;
    Ok(ExitCode::SUCCESS)
}

/// What `sim wind` wrote (`--json`).
#[derive(Debug, Serialize, Deserialize)]
pub struct SimWindSummary {
    /// The recording.
    pub out: PathBuf,
    /// Its samples.
    pub samples: usize,
    /// Seconds it spans.
    pub seconds: f64,
    /// The board recorded.
    pub board: u64,
    /// The recording's seed.
    pub seed: u64,
}

fn wind(args: WindArgs, out: &Output) -> anyhow::Result<ExitCode> {
    let motion = if args.fixed_angles.is_empty() {
        BoardMotion::Turning {
            turns: args.turns,
            rate_deg_s: args.turn_rate_deg_s,
        }
    } else {
        BoardMotion::Fixed {
            angles_deg: args.fixed_angles.clone(),
            seconds_each: args.seconds_per_angle,
        }
    };
    let mut design = if args.first_board {
        BoardDesign::FIRST_BOARD
    } else {
        BoardDesign::SECOND_BOARD
    };
    design.sensors = args.sensors.unwrap_or(design.sensors);
    design.estimator.resolution_deg = args
        .resolution_deg
        .unwrap_or(design.estimator.resolution_deg);
    design.estimator.prior &= !args.no_prior;
    let recording = WindBoardPlan {
        board: args.board,
        seed: args.seed,
        sample_rate_hz: 10.0,
        motion,
        start_angle_deg: args.start_angle_deg,
        design,
    };
    let samples = record_wind_board(&recording)?;
    calib::wind::write_wind_board_recording(&args.out, BOARD_COMMENT, design.estimator, &samples)?;
    let summary = SimWindSummary {
        out: args.out,
        samples: samples.len(),
        seconds: samples.last().map_or(0.0, |s| s.t),
        board: args.board,
        seed: args.seed,
    };
    out.result(&summary, || {
        println!(
            "board {}: {} samples ({:.0} s) -> {}",
            summary.board,
            summary.samples,
            summary.seconds,
            summary.out.display()
        );
    })?;
    Ok(ExitCode::SUCCESS)
}
