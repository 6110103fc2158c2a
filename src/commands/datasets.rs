//! `plumelab datasets ...`

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{bail, Context};
use clap::{Args, Subcommand, ValueEnum};
use datasets::import::{FileLayout, HeadingSource, NmeaLayout, SwisTrackOptions};
use datasets::inspect::{self, Limits};
use datasets::runlog::{self, ReadMode, WriterOptions};
use datasets::tables::{self, TableFormat};
use datasets::LoadedRun;
use datasets::{Arena, Dataset, OutcomeKind, Source};
use serde::Serialize;

use crate::output::Output;

#[derive(Debug, Subcommand)]
pub enum DatasetsCommand {
    /// Show runs, robots, durations, sample counts and rates per stream.
    Info(InfoArgs),
    /// Check schema and physical sanity; exit code 1 when any error is found.
    Validate(ValidateArgs),
    /// Write a dataset as Parquet (Hive-partitioned by configuration), CSV, or MCAP run files.
    Export(ExportArgs),
    /// Convert legacy recordings into run files.
    #[command(subcommand)]
    Import(ImportCommand),
    /// Write a clean run file from a damaged or unfinished one (a crash mid-recording).
    Recover(RecoverArgs),
}

/// DATASET is a run file (.mcap), a folder of run files (searched recursively),
/// or a folder written by `datasets export --format parquet`.
#[derive(Debug, Args)]
pub struct InfoArgs {
    pub dataset: PathBuf,
    /// List every run, not only the totals.
    #[arg(long)]
    pub runs: bool,
}

#[derive(Debug, Args)]
pub struct ValidateArgs {
    /// A run file, a folder of run files, or an exported Parquet folder.
    pub dataset: PathBuf,
    /// Fastest plausible robot speed, m/s; faster moves are reported as jumps.
    #[arg(long, default_value_t = Limits::default().max_speed_m_s)]
    pub max_speed: f64,
    /// Position noise allowed on top of the speed limit, metres.
    #[arg(long, default_value_t = Limits::default().jump_tolerance_m)]
    pub jump_tolerance: f64,
    /// How far outside the arena a pose may lie, metres.
    #[arg(long, default_value_t = Limits::default().arena_margin_m)]
    pub arena_margin: f64,
    /// How far from the source disc a successful robot's centre may stay, metres
    /// (its body touches the source area: robot radius plus tracking error).
    #[arg(long, default_value_t = Limits::default().source_margin_m)]
    pub source_margin: f64,
    /// Findings listed per check and run (the rest are counted).
    #[arg(long, default_value_t = Limits::default().max_findings_per_check)]
    pub max_findings: usize,
}

#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum ExportFormat {
    /// Parquet tables, TABLE/configuration=VALUE/part-0.parquet.
    Parquet,
    /// One CSV file per table.
    Csv,
    /// One MCAP run file per run (for example from exported Parquet).
    Mcap,
}

#[derive(Debug, Args)]
pub struct ExportArgs {
    /// A run file, a folder of run files, or an exported Parquet folder.
    pub dataset: PathBuf,
    #[arg(long, value_enum)]
    pub format: ExportFormat,
    /// Output folder (created if missing).
    #[arg(long)]
    pub out: PathBuf,
}

#[derive(Debug, Subcommand)]
pub enum ImportCommand {
    /// SwisTrack's NMEA logs, the lab's per-track files (2010), particles files
    /// (2022) and simulation particle files.
    Swistrack(SwisTrackArgs),
}

#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum LayoutArg {
    /// Decide from each file's first line (and an NMEA log's first $PARTICLE).
    Auto,
    /// NMEA log with $PARTICLE,id,x_img,y_img,x_world,y_world,area,orientation,compactness
    Nmea,
    /// NMEA log with $PARTICLE,id,x,y,alpha (older SwisTrack)
    NmeaOld,
    /// The lab's per-track files (2009-2010, ComponentOutputFile): PREFIX_%08d.txt,
    /// frame, x/y image, x/y world, area, orientation, compactness, timestamp (ms)
    Tracks2010,
    /// One particles.csv (2022, ComponentOutputParticlesToFile): frame, ISO 8601
    /// time, x/y image, x/y world, area, orientation, compactness; no ids
    Particles2022,
    /// A simulation particle file (SimulationParticles' input): NMEA frames with
    /// $PARTICLE,id,x_image,y_image,orientation,x_world,y_world
    SimulationParticles,
}

#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum HeadingArg {
    /// The direction of travel of the world track (SwisTrack's orientation is
    /// an image angle, not a world heading).
    FromTrack,
    /// SwisTrack's orientation field as recorded (an image-frame angle).
    ImageAngle,
}

#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum WorldUnit {
    M,
    Cm,
    Mm,
}

#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum AngleUnit {
    Rad,
    Deg,
}

#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum OutcomeArg {
    Success,
    Failure,
    Aborted,
}

/// The layout of each file is told by its first line (--layout forces one).
/// The per-track files of one recording (PREFIX_00000003.txt,
/// PREFIX_00000007.txt, ... or their folder) become one run with robots 3,
/// 7, ... on a common clock; a particles file without ids gets its robots
/// by optimal assignment frame to frame; an NMEA log or a simulation
/// particle file is one run.
#[derive(Debug, Args)]
#[command(after_help = datasets::import::ASSUMED_FRAME)]
pub struct SwisTrackArgs {
    /// SwisTrack files, or folders of them.
    #[arg(required = true)]
    pub files: Vec<PathBuf>,
    /// Output folder for the run files.
    #[arg(long)]
    pub out: PathBuf,
    /// The files' layout.
    #[arg(long, value_enum, default_value = "auto")]
    pub layout: LayoutArg,
    /// One run per file, also for the per-track files of one recording.
    #[arg(long)]
    pub run_per_file: bool,
    /// Where the poses' headings come from.
    #[arg(long, value_enum, default_value = "from-track")]
    pub heading: HeadingArg,
    /// Particles files without ids: a particle farther than this (metres)
    /// from every robot's predicted position is a new robot.
    #[arg(long, default_value_t = 0.3)]
    pub match_distance_m: f64,
    /// Camera frame rate, Hz: the clock of NMEA logs (frame numbers only) and of
    /// per-track rows whose timestamp is -1.
    #[arg(long, default_value_t = 15.0)]
    pub frame_rate: f64,
    /// Unit of the world coordinates in the files.
    #[arg(long, value_enum, default_value = "m")]
    pub world_unit: WorldUnit,
    /// Unit of the orientation field.
    #[arg(long, value_enum, default_value = "rad")]
    pub orientation_unit: AngleUnit,
    /// Skip malformed lines (they are listed) instead of stopping at the first.
    #[arg(long)]
    pub skip_bad_lines: bool,
    /// Robot id for a single-track file whose name has no number.
    #[arg(long)]
    pub robot: Option<u32>,
    #[arg(long, default_value = "swistrack-import")]
    pub campaign: String,
    #[arg(long, default_value = "imported")]
    pub configuration: String,
    #[arg(long, default_value = "unknown")]
    pub algorithm: String,
    /// Arena size LENGTHxWIDTH in metres.
    #[arg(long, default_value = "18x4", value_parser = str::parse::<Arena>)]
    pub arena: Arena,
    /// Source X,Y,RADIUS in metres, arena frame.
    #[arg(long, default_value = "1,2,0.12", value_parser = parse_source)]
    pub source: Source,
    /// Outcome to record (SwisTrack files do not say); default: aborted, "not recorded".
    #[arg(long, value_enum)]
    pub outcome: Option<OutcomeArg>,
}

#[derive(Debug, Args)]
pub struct RecoverArgs {
    /// The damaged run file.
    pub input: PathBuf,
    /// Where to write the clean run file.
    pub output: PathBuf,
}

/// `N` numbers separated by any of `separators`; `form` shows the expected text.
fn parse_numbers<const N: usize>(
    text: &str,
    separators: &[char],
    form: &str,
) -> Result<[f64; N], String> {
    let parts: Vec<&str> = text.split(separators).collect();
    if parts.len() != N {
        return Err(format!("expected {form}"));
    }
    let mut out = [0.0; N];
    for (slot, part) in out.iter_mut().zip(parts) {
        *slot = part
            .trim()
            .parse()
            .map_err(|_| format!("'{part}' is not a number (expected {form})"))?;
    }
    Ok(out)
}

fn parse_source(text: &str) -> Result<Source, String> {
    let [x, y, radius_m] = parse_numbers(text, &[','], "X,Y,RADIUS, for example 1,2,0.12")?;
    Ok(Source { x, y, radius_m })
}

pub fn run(cmd: DatasetsCommand, out: &Output) -> anyhow::Result<ExitCode> {
    match cmd {
        DatasetsCommand::Info(a) => info(a, out),
        DatasetsCommand::Validate(a) => validate(a, out),
        DatasetsCommand::Export(a) => export(a, out),
        DatasetsCommand::Import(ImportCommand::Swistrack(a)) => import_swistrack(a, out),
        DatasetsCommand::Recover(a) => recover(a, out),
    }
}

fn info(args: InfoArgs, out: &Output) -> anyhow::Result<ExitCode> {
    let dataset = Dataset::open(&args.dataset)?;
    let bar = out.progress(dataset.file_count().map(|n| n as u64), "reading");
    let mut runs = vec![];
    for loaded in dataset.load(ReadMode::Strict) {
        bar.inc(1);
        runs.push(inspect::run_info(&loaded?));
    }
    bar.finish_and_clear();
    let info = inspect::dataset_info(dataset.root.clone(), runs);
    out.result(&info, || print_info(&info, args.runs))?;
    Ok(ExitCode::SUCCESS)
}

fn print_info(info: &inspect::DatasetInfo, each_run: bool) {
    println!(
        "{}: {} runs, {:.1} s recorded in all",
        info.root.display(),
        info.runs,
        info.total_duration_s
    );
    println!("robots: {:?}", info.robots);
    for (c, n) in &info.configurations {
        println!("  configuration {c}: {n} runs");
    }
    for (s, n) in &info.samples {
        println!("  {s}: {n} samples");
    }
    if info.damaged_runs > 0 {
        println!(
            "{} runs are damaged or unfinished (see `datasets validate`)",
            info.damaged_runs
        );
    }
    if each_run {
        for r in &info.run_info {
            let streams: Vec<String> = r
                .streams
                .iter()
                .map(|s| match s.rate_hz {
                    Some(hz) => format!("{} {} ({hz:.1} Hz)", s.stream, s.samples),
                    None => format!("{} {}", s.stream, s.samples),
                })
                .collect();
            println!(
                "{} [{}] {} {:.1} s robots {:?}: {}{}",
                r.run_id,
                r.configuration,
                r.outcome,
                r.duration_s,
                r.robots,
                streams.join(", "),
                r.damage
                    .as_ref()
                    .map(|d| format!(" DAMAGED: {d}"))
                    .unwrap_or_default()
            );
        }
    }
}

fn validate(args: ValidateArgs, out: &Output) -> anyhow::Result<ExitCode> {
    let dataset = Dataset::open(&args.dataset)?;
    let limits = Limits {
        max_speed_m_s: args.max_speed,
        jump_tolerance_m: args.jump_tolerance,
        arena_margin_m: args.arena_margin,
        source_margin_m: args.source_margin,
        max_findings_per_check: args.max_findings,
    };
    let bar = out.progress(dataset.file_count().map(|n| n as u64), "validating");
    let report = inspect::validate_dataset(dataset.load(ReadMode::Strict), limits, || bar.inc(1));
    bar.finish_and_clear();
    out.result(&report, || {
        for f in &report.findings {
            println!("{f}");
        }
        println!(
            "{} runs checked: {} errors, {} warnings",
            report.runs, report.errors, report.warnings
        );
    })?;
    Ok(if !report.ok() {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    })
}

#[derive(Serialize)]
struct McapExport {
    out_dir: PathBuf,
    runs: usize,
    files: Vec<PathBuf>,
}

fn export(args: ExportArgs, out: &Output) -> anyhow::Result<ExitCode> {
    let dataset = Dataset::open(&args.dataset)?;
    let bar = out.progress(dataset.file_count().map(|n| n as u64), "reading");
    match args.format {
        ExportFormat::Mcap => {
            std::fs::create_dir_all(&args.out)
                .with_context(|| format!("cannot create {}", args.out.display()))?;
            let mut files = vec![];
            for loaded in dataset.load(ReadMode::Strict) {
                bar.inc(1);
                let loaded = undamaged(loaded)?;
                let path = run_file_path(&args.out, &loaded.run.metadata.run_id)?;
                runlog::write_run(&path, &loaded.run, WriterOptions::default())?;
                files.push(path);
            }
            bar.finish_and_clear();
            let summary = McapExport {
                out_dir: args.out.clone(),
                runs: files.len(),
                files,
            };
            out.result(&summary, || {
                eprintln!(
                    "wrote {} run files to {}",
                    summary.runs,
                    summary.out_dir.display()
                )
            })?;
        }
        ExportFormat::Parquet | ExportFormat::Csv => {
            let format = if matches!(args.format, ExportFormat::Parquet) {
                TableFormat::Parquet
            } else {
                TableFormat::Csv
            };
            let mut exporter = tables::TableExporter::new(format);
            for loaded in dataset.load(ReadMode::Strict) {
                bar.inc(1);
                let loaded = undamaged(loaded)?;
                exporter.add(&loaded.run);
            }
            bar.finish_and_clear();
            let summary = exporter.write(&args.out)?;
            out.result(&summary, || {
                eprintln!(
                    "wrote {} runs to {}",
                    summary.runs,
                    summary.out_dir.display()
                );
                for (table, rows) in &summary.rows {
                    eprintln!("  {table}: {rows} rows");
                }
            })?;
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// Export refuses damaged runs: a partial run would pass for a whole one.
fn undamaged(loaded: Result<LoadedRun, datasets::DatasetError>) -> anyhow::Result<LoadedRun> {
    let loaded = loaded?;
    if let Some(d) = &loaded.damage {
        bail!(
            "{}: {d}; recover it first with `plumelab datasets recover`",
            loaded.source.display()
        );
    }
    Ok(loaded)
}

/// `DIR/RUN_ID.mcap`, refusing run ids that would escape the folder.
fn run_file_path(dir: &Path, run_id: &str) -> anyhow::Result<PathBuf> {
    if run_id.is_empty() || run_id.contains(['/', '\\']) || run_id == "." || run_id == ".." {
        bail!("run id '{run_id}' cannot be used as a file name");
    }
    Ok(dir.join(runlog::run_file_name(run_id)))
}

#[derive(Serialize)]
struct ImportedFile {
    inputs: Vec<PathBuf>,
    output: PathBuf,
    format: &'static str,
    robots: Vec<u32>,
    frames: usize,
    particles: usize,
    duration_s: f64,
    skipped_lines: Vec<(PathBuf, usize, String)>,
    ignored_sentences: std::collections::BTreeMap<String, usize>,
}

fn import_swistrack(args: SwisTrackArgs, out: &Output) -> anyhow::Result<ExitCode> {
    let (file_layout, layout) = match args.layout {
        LayoutArg::Auto => (FileLayout::Auto, NmeaLayout::Auto),
        LayoutArg::Nmea => (FileLayout::Nmea, NmeaLayout::Current),
        LayoutArg::NmeaOld => (FileLayout::Nmea, NmeaLayout::Old),
        LayoutArg::Tracks2010 => (FileLayout::Tracks2010, NmeaLayout::Auto),
        LayoutArg::Particles2022 => (FileLayout::Particles2022, NmeaLayout::Auto),
        LayoutArg::SimulationParticles => (FileLayout::SimulationParticles, NmeaLayout::Auto),
    };
    let options = SwisTrackOptions {
        file_layout,
        layout,
        heading: match args.heading {
            HeadingArg::FromTrack => HeadingSource::FromTrack,
            HeadingArg::ImageAngle => HeadingSource::ImageAngle,
        },
        match_distance_m: args.match_distance_m,
        run_per_file: args.run_per_file,
        frame_rate_hz: args.frame_rate,
        world_unit_m: match args.world_unit {
            WorldUnit::M => 1.0,
            WorldUnit::Cm => 0.01,
            WorldUnit::Mm => 0.001,
        },
        orientation_in_degrees: matches!(args.orientation_unit, AngleUnit::Deg),
        skip_bad_lines: args.skip_bad_lines,
        robot: args.robot,
        campaign: args.campaign,
        configuration: args.configuration,
        algorithm: args.algorithm,
        arena: args.arena,
        source: args.source,
        outcome: args.outcome.map(|o| match o {
            OutcomeArg::Success => OutcomeKind::Success,
            OutcomeArg::Failure => OutcomeKind::Failure,
            OutcomeArg::Aborted => OutcomeKind::Aborted,
        }),
        ..SwisTrackOptions::default()
    };
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("cannot create {}", args.out.display()))?;
    let bar = out.progress(None, "importing");
    let reports = datasets::import::import_swistrack_files(&args.files, &options)?;
    let mut imported = vec![];
    for report in reports {
        let output = run_file_path(&args.out, &report.run.metadata.run_id)?;
        runlog::write_run(&output, &report.run, WriterOptions::default())?;
        imported.push(ImportedFile {
            inputs: report.inputs.clone(),
            output,
            format: report.format,
            robots: report.run.metadata.robots.clone(),
            frames: report.frames,
            particles: report.particles,
            duration_s: report.run.metadata.duration_s,
            skipped_lines: report.skipped_lines,
            ignored_sentences: report.ignored_sentences,
        });
    }
    bar.finish_and_clear();
    out.result(&imported, || {
        for i in &imported {
            eprintln!(
                "{} -> {}: {} ({} frames, {} particles, robots {:?}, {:.1} s)",
                i.inputs
                    .iter()
                    .map(|p| p.display().to_string())
                    .collect::<Vec<_>>()
                    .join(", "),
                i.output.display(),
                i.format,
                i.frames,
                i.particles,
                i.robots,
                i.duration_s
            );
            for (file, line, reason) in &i.skipped_lines {
                eprintln!("  skipped {}:{line}: {reason}", file.display());
            }
            for (name, n) in &i.ignored_sentences {
                eprintln!("  ignored {n} ${name} sentences");
            }
        }
        eprintln!(
            "arena {:?} and source {:?} were recorded as given (check them)",
            options.arena, options.source
        );
    })?;
    Ok(ExitCode::SUCCESS)
}

fn recover(args: RecoverArgs, out: &Output) -> anyhow::Result<ExitCode> {
    let recovery = runlog::recover_run(&args.input, &args.output)?;
    out.result(&recovery, || eprintln!("{recovery}"))?;
    Ok(ExitCode::SUCCESS)
}
