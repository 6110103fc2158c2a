//! `plumelab demo`: the whole suite on built-in deterministic data, without
//! hardware. Each step is the command a user would type, run as its own
//! process (printed before it runs), so the demo is also a tour:
//!
//! 1. a synthetic rose pattern under the six cameras, reconstructed and
//!    used to calibrate them, with the accuracy against the truth;
//! 2. a wind board calibrated from a turning recording, judged on another;
//! 3. a small campaign simulated (casting, surge-spiral, surge-cast with two
//!    parameters each, and one team);
//! 4. two of its runs rendered as camera video through the true cameras and
//!    tracked back through the calibrated ones, with the tracking error;
//! 5. one experiment session rehearsed (`experiment run --simulate`);
//! 6. everything analysed into report.html, which says where each number
//!    came from; and the shipped Table 3.1 sweep beside the thesis's real
//!    robots.

use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode, Stdio};
use std::time::Instant;

use anyhow::{bail, Context};
use clap::Args;
use datasets::runlog;
use experiment::ExperimentSummary;
use lab::CaptureManifest;
use serde::de::{DeserializeOwned, IgnoredAny};
use serde::Serialize;
use sim::SweepSummary;
use tracker::RecordSummary;

use crate::commands::calib::rose::RoseSummary;
use crate::commands::calib::wind::EvalSummary;
use crate::commands::sim::{SimRoseSummary, SimVideoSummary, SimWindSummary};
use crate::output::Output;

#[derive(Debug, Args)]
pub struct DemoArgs {
    /// Output folder (replaced if it holds an earlier demo; refused if it
    /// holds anything else).
    #[arg(long, default_value = "demo-out")]
    pub out: PathBuf,
    /// Seed of every synthetic recording and simulation.
    #[arg(long, default_value_t = 2010)]
    pub seed: u64,
}

/// Marks a folder as the demo's (so that it may be replaced).
const MARKER: &str = ".plumelab-demo";

/// The demo's campaign: the three algorithms with two parameters each and
/// one team, on the filament plume; run with the demo's seed.
const CAMPAIGN: &str = include_str!("../../sim/sweeps/demo-campaign.toml");

/// The shipped sweep of the thesis's Table 3.1.
const TABLE_3_1: &str = include_str!("../../sim/sweeps/table-3-1.toml");

/// The rehearsed session: the shipped example configuration with the
/// cameras calibrated in step 1, the demo's campaign label and seed.
fn experiment_config(seed: u64) -> anyhow::Result<String> {
    let table: toml::Table = toml::from_str(experiment::EXAMPLE_CONFIG)?;
    let mut config = toml::Value::Table(table);
    config["cameras"] = "../calibration/session.toml".into();
    config["run"]["campaign"] = "demo-rehearsal".into();
    config["run"]["configuration"] = "rehearsal-casting-20".into();
    config["telemetry"]["listen"] = "127.0.0.1:0".into();
    config["robot"][0]["address"] = "127.0.0.1:9".into();
    config["simulate"]["seed"] = toml::Value::Integer(seed as i64);
    Ok(toml::to_string(&config)?)
}

#[derive(Serialize)]
struct DemoSummary {
    out_dir: PathBuf,
    report: PathBuf,
    table_3_1_report: PathBuf,
    seconds: f64,
    steps: Vec<Step>,
}

#[derive(Serialize)]
struct Step {
    what: String,
    commands: Vec<String>,
    results: Vec<(String, String)>,
}

/// Runs the demo's steps as the user's commands would.
struct Runner {
    exe: PathBuf,
    out: PathBuf,
    steps: Vec<Step>,
}

impl Runner {
    fn step(&mut self, what: &str) {
        eprintln!("\n== {}/6 {what}", self.steps.len() + 1);
        self.steps.push(Step {
            what: what.into(),
            commands: vec![],
            results: vec![],
        });
    }

    fn note(&mut self, name: &str, value: String) {
        eprintln!("   {name}: {value}");
        if let Some(s) = self.steps.last_mut() {
            s.results.push((name.into(), value));
        }
    }

    /// `plumelab ARGS --json` in the demo folder, its result read as the
    /// type the command prints (a field missing is an error naming the
    /// command and the field). Its progress and messages go to the
    /// terminal.
    fn summary<T: DeserializeOwned>(&mut self, args: &[&str]) -> anyhow::Result<T> {
        let shown = format!("plumelab {}", args.join(" "));
        eprintln!("$ {shown}");
        if let Some(s) = self.steps.last_mut() {
            s.commands.push(shown.clone());
        }
        let output = Command::new(&self.exe)
            .args(args)
            .arg("--json")
            .current_dir(&self.out)
            .stdin(Stdio::null())
            .stderr(Stdio::inherit())
            .output()
            .with_context(|| format!("cannot run {shown}"))?;
        if !output.status.success() {
            bail!("the demo's step failed: {shown}");
        }
        serde_json::from_slice(&output.stdout)
            .with_context(|| format!("{shown}: not the result this command prints"))
    }

    /// `plumelab ARGS --json` as [`Runner::summary`] runs it, for a step
    /// whose result the demo does not read.
    fn run(&mut self, args: &[&str]) -> anyhow::Result<()> {
        self.summary::<IgnoredAny>(args).map(|_| ())
    }
}

/// Prepares the output folder: created, or emptied if it is an earlier
/// demo's.
fn prepare(out: &Path) -> anyhow::Result<()> {
    if out.exists() {
        let empty = std::fs::read_dir(out)?.next().is_none();
        if !empty && !out.join(MARKER).exists() {
            bail!(
                "{} exists and is not an earlier demo's output; give another --out",
                out.display()
            );
        }
        std::fs::remove_dir_all(out).with_context(|| format!("cannot clear {}", out.display()))?;
    }
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    std::fs::write(out.join(MARKER), "written by plumelab demo\n")?;
    Ok(())
}

/// A copy of the capture manifest `from` with every camera's
/// calibration replaced by `calibrations/CAMERA.toml`, written to `to`.
fn with_calibrations(from: &Path, calibrations: &Path, to: &Path) -> anyhow::Result<()> {
    let dir = from.parent().unwrap_or(Path::new(""));
    CaptureManifest::read(from)?
        .recalibrated(dir, calibrations)?
        .write(to)?;
    Ok(())
}

pub fn run(args: DemoArgs, out: &Output) -> anyhow::Result<ExitCode> {
    let started = Instant::now();
    prepare(&args.out)?;
    let dir = std::path::absolute(&args.out)?;
    let seed = args.seed.to_string();
    let mut r = Runner {
        exe: std::env::current_exe().context("cannot find the plumelab program")?,
        out: dir.clone(),
        steps: vec![],
    };

    r.step("the six cameras calibrated from one robot's rose pattern");
    r.summary::<SimRoseSummary>(&["sim", "rose", "--out", "rose", "--seed", &seed])?;
    let rose: RoseSummary = r.summary(&[
        "calib",
        "rose",
        "--session",
        "rose/rose.toml",
        "--out",
        "calibration",
        "--truth",
        "rose/truth.csv",
        // The lab's 1.8 mm lenses have two radial terms (`synth::lens_kappa2`).
        "--distortion",
        "k1k2",
    ])?;
    let truth = rose
        .truth
        .as_ref()
        .context("calib rose --truth: no comparison with the truth")?;
    r.note(
        "pattern",
        format!(
            "{} circles, {} crossings, {} camera samples",
            rose.circles, rose.crossings, truth.samples
        ),
    );
    r.note(
        "reconstruction against the truth",
        format!(
            "global mean {:.1} mm, max {:.1} mm; local mean {:.1} mm",
            1e3 * truth.global_error_mean_m,
            1e3 * truth.global_error_max_m,
            1e3 * truth.local_error_mean_m
        ),
    );
    let cameras =
        rose.cameras
            .iter()
            .map(|c| {
                let against = c.against_truth.as_ref().with_context(|| {
                    format!("calib rose --truth: camera {} not compared", c.name)
                })?;
                Ok(format!(
                    "{} {:.1} mm",
                    c.name,
                    1e3 * against.max_world_error_m
                ))
            })
            .collect::<anyhow::Result<Vec<String>>>()?;
    r.note(
        "each camera's largest error against the truth",
        cameras.join(", "),
    );
    with_calibrations(
        &dir.join("rose/truth/session.toml"),
        &dir.join("calibration"),
        &dir.join("calibration/session.toml"),
    )?;

    r.step("a wind-direction board calibrated and judged on another recording");
    std::fs::create_dir_all(dir.join("wind"))?;
    r.summary::<SimWindSummary>(&["sim", "wind", "--out", "wind/turning.csv", "--seed", &seed])?;
    r.summary::<SimWindSummary>(&[
        "sim",
        "wind",
        "--out",
        "wind/fixed.csv",
        "--fixed-angles",
        "0,45,90,135,180,225,270,315",
        "--seed",
        &(args.seed + 1).to_string(),
    ])?;
    r.run(&[
        "calib",
        "wind",
        "fit",
        "--recording",
        "wind/turning.csv",
        "--out",
        "wind/board.toml",
    ])?;
    let wind: EvalSummary = r.summary(&[
        "calib",
        "wind",
        "eval",
        "--calibration",
        "wind/board.toml",
        "--recording",
        "wind/fixed.csv",
        "--plot",
        "wind",
    ])?;
    r.note(
        "estimated wind angle on the independent recording",
        format!(
            "standard error {:.2} deg, {:.0} % within 8 deg ({} samples)",
            wind.evaluation.standard_error_deg,
            100.0 * wind.evaluation.within_8_deg,
            wind.evaluation.samples
        ),
    );

    r.step("a small campaign simulated");
    std::fs::write(dir.join("campaign.toml"), CAMPAIGN)?;
    let campaign: SweepSummary = r.summary(&[
        "sim",
        "runs",
        "--config",
        "campaign.toml",
        "--seed",
        &seed,
        "--out",
        "runs",
    ])?;
    r.note(
        "runs",
        format!(
            "{} in {} configurations",
            campaign.runs,
            campaign.configurations.len()
        ),
    );

    r.step("two runs rendered as camera video and tracked back");
    let mut picked: Vec<PathBuf> = Vec::new();
    for configuration in ["casting-10", "surge-cast-0.43"] {
        let mut files: Vec<PathBuf> = std::fs::read_dir(dir.join("runs").join(configuration))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|e| e == runlog::EXTENSION))
            .collect();
        files.sort();
        if let Some(first) = files.into_iter().next() {
            picked.push(first);
        }
    }
    for run_file in &picked {
        let name = run_file
            .file_stem()
            .unwrap_or_default()
            .to_string_lossy()
            .into_owned();
        let video = format!("video/{name}");
        let run_arg = run_file
            .strip_prefix(&dir)
            .unwrap_or(run_file)
            .display()
            .to_string();
        r.summary::<SimVideoSummary>(&[
            "sim",
            "video",
            "--run",
            &run_arg,
            "--cameras",
            "rose/truth/session.toml",
            "--seconds",
            "12",
            "--seed",
            &seed,
            "--out",
            &video,
        ])?;
        with_calibrations(
            &dir.join(&video).join("session.toml"),
            &dir.join("calibration"),
            &dir.join(&video).join("calibrated-session.toml"),
        )?;
        let tracked: RecordSummary = r.summary(&[
            "track",
            "--session",
            &format!("{video}/calibrated-session.toml"),
            "--out",
            &format!("{video}/tracked.mcap"),
            "--arena",
            "18x4",
            "--truth",
            &format!("{video}/truth.csv"),
        ])?;
        let a = tracked
            .accuracy
            .context("track --truth: no accuracy against the truth")?;
        r.note(
            &format!("{name}: tracking error through the calibrated cameras"),
            format!(
                "mean {:.1} mm, max {:.1} mm, {:.0} % of the true poses tracked",
                1e3 * a.mean_error_m,
                1e3 * a.max_error_m,
                100.0 * a.tracked as f64 / a.true_poses as f64
            ),
        );
    }

    r.step("an experiment session rehearsed against emulated devices and simulated robots");
    std::fs::create_dir_all(dir.join("experiment"))?;
    std::fs::write(
        dir.join("experiment/pump.toml"),
        "# speed [%] to flow [l/min], as measured\npoints = [[0.0, 0.0], [50.0, 1.0], [100.0, 2.1]]\n",
    )?;
    std::fs::write(
        dir.join("experiment/EXPERIMENT.toml"),
        experiment_config(args.seed)?,
    )?;
    let session: ExperimentSummary = r.summary(&[
        "experiment",
        "run",
        "--config",
        "experiment/EXPERIMENT.toml",
        "--simulate",
    ])?;
    r.note(
        "session",
        format!(
            "{} ({}), {:.1} s, d_o {}, {} frames, trigger box after: {}, pump after: {}",
            session.outcome,
            session.reason,
            session.duration_s,
            session
                .distance_overhead
                .map_or("-".into(), |d| format!("{d:.3}")),
            session.frames,
            session.trigger_after.state,
            session.pump_after.state,
        ),
    );

    r.step("everything analysed into the report");
    preamble(&r.steps, &seed).write(&dir.join("preamble.json"))?;
    r.run(&[
        "analyze",
        "runs",
        "experiment/runs",
        "--out",
        "analysis",
        "--preamble",
        "preamble.json",
        "--upwind-distance",
        "to-target-edge",
        "--seed",
        &seed,
    ])?;
    std::fs::write(dir.join("table-3-1.toml"), TABLE_3_1)?;
    r.summary::<SweepSummary>(&[
        "sim",
        "runs",
        "--config",
        "table-3-1.toml",
        "--out",
        "runs-table-3-1",
    ])?;
    r.run(&[
        "analyze",
        "runs-table-3-1",
        "--out",
        "analysis-table-3-1",
        "--seed",
        &seed,
    ])?;
    let report = dir.join("analysis/report.html");
    let summary = DemoSummary {
        out_dir: dir.clone(),
        table_3_1_report: dir.join("analysis-table-3-1/report.html"),
        report: report.clone(),
        seconds: started.elapsed().as_secs_f64(),
        steps: r.steps,
    };
    out.result(&summary, || {
        println!("demo finished in {:.0} s", summary.seconds);
        println!(
            "the Table 3.1 sweep beside the thesis: {}",
            summary.table_3_1_report.display()
        );
        println!("{}", summary.report.display());
    })?;
    Ok(ExitCode::SUCCESS)
}

/// The report's opening: what made the data, step by step, with the
/// commands (so every number can be traced and remade).
fn preamble(steps: &[Step], seed: &str) -> analysis::PreambleSteps {
    let mut shown: Vec<analysis::PreambleStep> = steps
        .iter()
        .map(|s| analysis::PreambleStep {
            title: s.what.clone(),
            commands: s.commands.clone(),
            results: s.results.clone(),
        })
        .collect();
    shown.push(analysis::PreambleStep {
        title: "the analysis below".into(),
        commands: vec![format!(
            "plumelab analyze runs experiment/runs --out analysis --upwind-distance to-target-edge --seed {seed}"
        )],
        results: vec![("what".into(), "the campaign and the rehearsed session; d_u to the target's edge, so that a straight run has d_o = 1".into())],
    });
    analysis::PreambleSteps::new(
        "How this data was made (plumelab demo)",
        "Every step below is a plumelab command run by plumelab demo on built-in, seeded data; run the same commands to get the same numbers.",
        shown,
    )
}
