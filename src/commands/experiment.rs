//! `plumelab experiment run --config EXPERIMENT.toml [--simulate]`

use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use anyhow::Context;
use clap::{Args, Subcommand};
use devices::Faults;
use experiment::{
    run_experiment_watched, CameraFaults, ExperimentConfig, ExperimentEvent, ExperimentSummary,
    Rehearsal, RehearsalFaults, Rig,
};
use serde::Serialize;

use super::view::ViewArgs;
use crate::output::Output;

#[derive(Debug, Subcommand)]
pub enum ExperimentCommand {
    /// Run one experiment: pump on and settle, trigger box synchronised with
    /// the cameras, the robots tracked and told their positions, their
    /// telemetry and the devices' sentences recorded, until a robot reaches
    /// the target area, the time limit, a wall, Ctrl-C or a fault; then the
    /// devices left safe (trigger disabled, pump as configured) and a
    /// summary. The run file is flushed every second: after a crash,
    /// `plumelab datasets recover` restores all but the last second.
    Run(RunArgs),
}

#[derive(Debug, Args)]
pub struct RunArgs {
    /// The experiment's configuration (`plumelab.experiment/1`; start from
    /// experiment/EXPERIMENT.example.toml, every field explained).
    #[arg(long)]
    pub config: PathBuf,
    /// Rehearse on this machine: the trigger box and pump emulated on
    /// pseudo-terminals, the robots simulated ([simulate] of the
    /// configuration) closed loop over UDP on localhost, the cameras'
    /// frames rendered and tracked.
    #[arg(long)]
    pub simulate: bool,
    /// --simulate: faults of the emulated trigger box (e.g. unplug-after=30).
    #[arg(long, value_name = "FAULTS", requires = "simulate")]
    pub trigger_faults: Option<Faults>,
    /// --simulate: faults of the emulated pump (e.g. unplug-after=12).
    #[arg(long, value_name = "FAULTS", requires = "simulate")]
    pub pump_faults: Option<Faults>,
    /// --simulate: a rendered camera's faults (e.g. camera=cam3,drop-frame=37:
    /// its frame of pulse 37 is lost); repeatable, one camera each.
    #[arg(long, value_name = "FAULTS", requires = "simulate")]
    pub camera_faults: Vec<CameraFaults>,
    #[command(flatten)]
    pub view: ViewArgs,
}

pub fn run(cmd: ExperimentCommand, out: &Output) -> anyhow::Result<ExitCode> {
    match cmd {
        ExperimentCommand::Run(args) => run_one(args, out),
    }
}

fn run_one(args: RunArgs, out: &Output) -> anyhow::Result<ExitCode> {
    let config = ExperimentConfig::load(&args.config)?;
    let stop = Arc::new(AtomicBool::new(false));
    {
        let stop = stop.clone();
        ctrlc::set_handler(move || stop.store(true, Ordering::SeqCst))
            .context("cannot catch Ctrl-C")?;
    }
    // Served before any device opens: an address in use is said before
    // the lab is touched. The run's own scene (arena, source, obstacles,
    // cameras) comes once it starts.
    let page = args.view.serve(pages::LiveScene::default())?;
    let (rehearsal, rig) = if args.simulate {
        let faults = RehearsalFaults {
            trigger: args.trigger_faults.unwrap_or_default(),
            pump: args.pump_faults.unwrap_or_default(),
            cameras: args.camera_faults,
        };
        let (rehearsal, rig) = Rehearsal::start(&config, faults)?;
        (Some(rehearsal), rig)
    } else {
        (None, Rig::lab(&config)?)
    };
    // On a terminal the recording's progress is one line, rewritten; in a
    // log, a line per flush (what a supervisor or a test reads).
    let terminal = std::io::IsTerminal::is_terminal(&std::io::stderr());
    let live = page.as_ref().map(|p| p.feed());
    let summary = run_experiment_watched(&config, rig, &stop, live, &mut |event| match event {
        ExperimentEvent::Step(what) => eprintln!("{what}"),
        ExperimentEvent::Flushed { t, poses } if terminal => {
            eprint!("\rrecorded up to t = {t:.1} s ({poses} poses)   ")
        }
        ExperimentEvent::Flushed { t, poses } => {
            eprintln!("recorded up to t = {t:.1} s ({poses} poses)")
        }
        ExperimentEvent::FrameMissed { camera, frame } => {
            eprintln!(
                "warning: camera {camera} missed frame {frame} (no frame of that trigger pulse)"
            )
        }
    });
    if terminal {
        eprintln!();
    }
    let told = rehearsal.map(|r| r.finish().thresholds);
    let finished = match &summary {
        Ok(s) => format!("finished: {} ({})", s.outcome, s.reason),
        Err(e) => format!("failed: {e}"),
    };
    args.view.hold(page, &finished, &stop);
    let summary = summary?;
    let result = Reported {
        summary: &summary,
        simulated_robots_told: told.clone(),
    };
    out.result(&result, || {
        println!(
            "{}: {} ({})",
            summary.run_file.display(),
            summary.outcome,
            summary.reason
        );
        println!(
            "duration {:.1} s, {} frames, d_o {}",
            summary.duration_s,
            summary.frames,
            summary
                .distance_overhead
                .map_or("-".into(), |d| format!("{d:.3}"))
        );
        for b in &summary.baselines {
            println!(
                "  robot {}: fresh air {:.2} (sd {:.2}, {} readings), threshold {:.2} ({})",
                b.robot, b.mean, b.sd, b.samples, b.threshold, b.rule
            );
        }
        for (robot, threshold) in told.iter().flatten() {
            println!("  simulated robot {robot} took threshold {threshold}");
        }
        for (stream, n) in &summary.samples {
            println!("  {stream}: {n}");
        }
        for (camera, why) in &summary.dropped_cameras {
            println!("  camera {camera} dropped: {why}");
        }
        for miss in &summary.missed_frames {
            println!("  camera {} missed frame {}", miss.camera, miss.frame);
        }
        println!("trigger box after: {}", summary.trigger_after.state);
        println!("pump after: {}", summary.pump_after.state);
    })?;
    Ok(ExitCode::SUCCESS)
}

/// The summary as `--json` prints it; with `--simulate`, the thresholds the
/// simulated robots took (what a real robot's firmware would log).
#[derive(Serialize)]
struct Reported<'a> {
    #[serde(flatten)]
    summary: &'a ExperimentSummary,
    #[serde(skip_serializing_if = "Option::is_none")]
    simulated_robots_told: Option<Vec<(u32, f64)>>,
}
