//! `plumelab tunnel import`: a traversing-system log or a plain grid into
//! a scan file.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context;
use clap::Args;
use datasets::{Scan, ScanQuantity};
use serde::Serialize;

use crate::output::Output;

/// A log has a point a line: `x y z s1 s2 ...` (metres, then the raw
/// samples; spaces, tabs or commas between), averaged into the point's
/// value, sd and n. A grid has a header line of x values (after a label
/// cell) and a line per y: its y and a value per x. `#` lines of either
/// are `# key: value` metadata, as in a scan file.
#[derive(Debug, Args)]
pub struct ImportArgs {
    /// A traversing-system log, a point a line with its samples.
    #[arg(long, required_unless_present = "grid")]
    pub log: Option<PathBuf>,
    /// A plain grid of values with x and y headers.
    #[arg(long, conflicts_with = "log")]
    pub grid: Option<PathBuf>,
    /// What was measured: wind_speed_m_s, wind_direction_rad or odor.
    #[arg(long)]
    pub quantity: ScanQuantity,
    /// The grid's height above the floor, metres (a log gives each point's).
    #[arg(long)]
    pub z: Option<f64>,
    /// Metadata over the file's own, KEY=VALUE as a `# KEY: VALUE` line
    /// takes it (arena=16,4; source=1,2,0.05; sensor=...); repeatable.
    #[arg(long = "meta", value_name = "KEY=VALUE", value_parser = key_value)]
    pub metadata: Vec<(String, String)>,
    /// The scan file to write.
    #[arg(long)]
    pub out: PathBuf,
}

fn key_value(s: &str) -> Result<(String, String), String> {
    let (k, v) = s
        .split_once('=')
        .ok_or_else(|| format!("'{s}' is not KEY=VALUE"))?;
    Ok((k.trim().to_string(), v.trim().to_string()))
}

#[derive(Serialize)]
struct Imported {
    out: PathBuf,
    quantity: ScanQuantity,
    points: usize,
    heights: Vec<f64>,
}

pub fn run(args: ImportArgs, out: &Output) -> anyhow::Result<ExitCode> {
    let input = args
        .log
        .as_ref()
        .or(args.grid.as_ref())
        .expect("clap requires one");
    let text = std::fs::read_to_string(input)
        .with_context(|| format!("cannot read {}", input.display()))?;
    let scan = match (&args.log, args.z) {
        (Some(_), _) => Scan::import_log(&text, input, args.quantity, &args.metadata)?,
        (None, Some(z)) => Scan::import_grid(&text, input, args.quantity, z, &args.metadata)?,
        (None, None) => anyhow::bail!("--grid needs --z, the grid's height"),
    };
    scan.write(&args.out)?;
    let result = Imported {
        out: args.out.clone(),
        quantity: args.quantity,
        points: scan.points.len(),
        heights: scan.heights(args.quantity),
    };
    out.result(&result, || {
        println!(
            "{}: {} {} points at {} height(s)",
            result.out.display(),
            result.points,
            result.quantity,
            result.heights.len()
        )
    })?;
    Ok(ExitCode::SUCCESS)
}
