//! `plumelab`: the one command-line program of the suite. It parses
//! arguments, calls the library crates and prints; the logic lives in the
//! crates (see the repository's ARCHITECTURE.md).

mod commands;
mod output;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// plumelab: calibrate, drive, track, record and analyse odor-source-localization
/// experiments in a wind tunnel.
///
/// Results go to stdout (as JSON with --json); messages and progress go to stderr.
/// Exit codes: 0 success, 1 the command ran and found errors in the data
/// (for example `datasets validate`), 2 the command could not do its work
/// (bad arguments, unreadable input).
#[derive(Debug, Parser)]
#[command(
    name = "plumelab",
    version,
    propagate_version = true,
    max_term_width = 100
)]
struct Cli {
    /// Print the result as JSON on stdout.
    #[arg(long, global = true)]
    json: bool,

    /// More log output on stderr (-v info, -vv debug, -vvv trace). RUST_LOG overrides.
    #[arg(short, long, action = clap::ArgAction::Count, global = true)]
    verbose: u8,

    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Run the end-to-end demo on built-in synthetic data: record, validate, export.
    Demo(commands::demo::DemoArgs),
    /// Inspect, validate, export, import and recover run logs.
    #[command(subcommand)]
    Datasets(commands::datasets::DatasetsCommand),
    /// Turn recorded runs into metrics, intervals, figures and an HTML report.
    Analyze(commands::analyze::AnalyzeArgs),
    /// Calibrate the overhead cameras (Tsai's model) and the robots' wind-direction boards.
    #[command(subcommand)]
    Calib(commands::calib::CalibCommand),
    /// Simulate wind-tunnel experiments (plume, robots, algorithms) into run files.
    #[command(subcommand)]
    Sim(commands::sim::SimCommand),
    /// Track the robots in the cameras of a session: LEDs to world poses with identities, live NMEA/UDP.
    Track(commands::track::TrackArgs),
    /// Drive the camera trigger box and the odor-source pump; emulate them for dry runs.
    #[command(subcommand)]
    Devices(commands::devices::DevicesCommand),
    /// Run an experiment session in the tunnel (or rehearse it with --simulate).
    #[command(subcommand)]
    Experiment(commands::experiment::ExperimentCommand),
    /// The tunnel as its traversing system measured it: scans of wind and odor, their maps, the simulated plume fitted to them and compared with them.
    #[command(subcommand)]
    Tunnel(commands::tunnel::TunnelCommand),
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    init_logging(cli.verbose);
    let out = output::Output { json: cli.json };
    let result = match cli.command {
        Command::Demo(args) => commands::demo::run(args, &out),
        Command::Datasets(cmd) => commands::datasets::run(cmd, &out),
        Command::Devices(cmd) => commands::devices::run(cmd, &out),
        Command::Sim(cmd) => commands::sim::run(cmd, &out),
        Command::Calib(cmd) => commands::calib::run(cmd, &out),
        Command::Analyze(args) => commands::analyze::run(args, &out),
        Command::Track(args) => commands::track::run(args, &out),
        Command::Experiment(cmd) => commands::experiment::run(cmd, &out),
        Command::Tunnel(cmd) => commands::tunnel::run(cmd, &out),
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(2)
        }
    }
}

fn init_logging(verbose: u8) {
    use tracing_subscriber::EnvFilter;
    let default = match verbose {
        0 => "warn",
        1 => "info",
        2 => "debug",
        _ => "trace",
    };
    let filter = EnvFilter::try_from_default_env().unwrap_or_else(|_| EnvFilter::new(default));
    let _ = tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_writer(std::io::stderr)
        .with_ansi(std::io::IsTerminal::is_terminal(&std::io::stderr()))
        .try_init();
}
