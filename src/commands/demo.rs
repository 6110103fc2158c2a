//! `plumelab demo`: the end-to-end path on built-in synthetic data.
//! It grows as the suite does; today: generate a campaign of runs, record
//! each as an MCAP run file, validate the dataset, export it to Parquet and
//! CSV, and read the Parquet back to check the round trip.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{bail, Context};
use clap::Args;
use datasets::inspect::{self, Limits};
use datasets::runlog::{self, ReadMode, WriterOptions};
use datasets::tables::{self, TableFormat};
use datasets::Dataset;
use serde::Serialize;
use sim::SyntheticCampaign;

use crate::output::Output;

#[derive(Debug, Args)]
pub struct DemoArgs {
    /// Output folder (replaced if it holds an earlier demo).
    #[arg(long, default_value = "demo-out")]
    pub out: PathBuf,
    /// Runs per configuration (three configurations).
    #[arg(long, default_value_t = 10)]
    pub runs_per_configuration: usize,
    /// Seed of the synthetic campaign.
    #[arg(long, default_value_t = 2010)]
    pub seed: u64,
}

#[derive(Serialize)]
struct DemoSummary {
    out_dir: PathBuf,
    runs: usize,
    run_files: PathBuf,
    parquet: PathBuf,
    csv: PathBuf,
    validation_errors: usize,
    validation_warnings: usize,
    samples: std::collections::BTreeMap<datasets::Stream, usize>,
    successes_by_configuration: std::collections::BTreeMap<String, (usize, usize)>,
    parquet_round_trip_exact: bool,
}

pub fn run(args: DemoArgs, out: &Output) -> anyhow::Result<ExitCode> {
    let campaign = SyntheticCampaign {
        runs_per_configuration: args.runs_per_configuration,
        seed: args.seed,
        ..SyntheticCampaign::demo()
    };
    let runs_dir = args.out.join("runs");
    if runs_dir.exists() {
        std::fs::remove_dir_all(&runs_dir)
            .with_context(|| format!("cannot clear {}", runs_dir.display()))?;
    }
    std::fs::create_dir_all(&runs_dir)
        .with_context(|| format!("cannot create {}", runs_dir.display()))?;

    eprintln!(
        "1/4 recording {} synthetic runs into {}",
        campaign.run_count(),
        runs_dir.display()
    );
    let bar = out.progress(Some(campaign.run_count() as u64), "recording");
    let mut runs = vec![];
    for run in campaign.runs() {
        bar.inc(1);
        let path = runs_dir.join(format!("{}.{}", run.metadata.run_id, runlog::EXTENSION));
        runlog::write_run(&path, &run, WriterOptions::default())?;
        runs.push(run);
    }
    bar.finish_and_clear();

    eprintln!("2/4 validating");
    let loaded: Vec<_> = Dataset::open(&runs_dir)?
        .load(ReadMode::Strict)
        .collect::<Result<_, _>>()?;
    let report =
        inspect::validate_dataset(loaded.iter().cloned().map(Ok), Limits::default(), || {});
    for f in &report.findings {
        eprintln!("  {f}");
    }
    let infos: Vec<_> = loaded.iter().map(inspect::run_info).collect();
    let info = inspect::dataset_info(runs_dir.clone(), infos);

    eprintln!("3/4 exporting Parquet and CSV");
    let parquet = args.out.join("parquet");
    let csv = args.out.join("csv");
    for dir in [&parquet, &csv] {
        if dir.exists() {
            std::fs::remove_dir_all(dir)
                .with_context(|| format!("cannot clear {}", dir.display()))?;
        }
    }
    tables::export_runs(&runs, TableFormat::Parquet, &parquet)?;
    tables::export_runs(&runs, TableFormat::Csv, &csv)?;

    eprintln!("4/4 reading the Parquet tables back");
    let back = tables::read_parquet_tables(&parquet)?;
    let mut sorted = runs.clone();
    sorted.sort_by(|a, b| {
        (&a.metadata.configuration, &a.metadata.run_id)
            .cmp(&(&b.metadata.configuration, &b.metadata.run_id))
    });
    let exact = back == sorted;

    let summary = DemoSummary {
        out_dir: args.out.clone(),
        runs: runs.len(),
        run_files: runs_dir,
        parquet,
        csv,
        validation_errors: report.errors,
        validation_warnings: report.warnings,
        successes_by_configuration: info
            .configurations
            .iter()
            .map(|(c, &n)| (c.clone(), (info.successes.get(c).copied().unwrap_or(0), n)))
            .collect(),
        samples: info.samples,
        parquet_round_trip_exact: exact,
    };
    out.result(&summary, || {
        println!("demo written to {}", summary.out_dir.display());
        println!(
            "  {} runs as MCAP files in {}",
            summary.runs,
            summary.run_files.display()
        );
        println!(
            "  Parquet tables (Hive-partitioned by configuration) in {}",
            summary.parquet.display()
        );
        println!("  CSV tables in {}", summary.csv.display());
        for (s, n) in &summary.samples {
            println!("  {s}: {n} samples");
        }
        for (c, (ok, n)) in &summary.successes_by_configuration {
            println!("  configuration {c}: {ok} of {n} runs reached the source");
        }
        println!(
            "  validation: {} errors, {} warnings",
            summary.validation_errors, summary.validation_warnings
        );
        println!(
            "  Parquet round trip exact: {}",
            summary.parquet_round_trip_exact
        );
        println!(
            "next: plumelab datasets info {} --runs",
            summary.run_files.display()
        );
    })?;
    if !exact || report.errors > 0 {
        bail!("the demo's own data failed its checks (round trip exact: {exact}, validation errors: {})", report.errors);
    }
    Ok(ExitCode::SUCCESS)
}
