//! `plumelab tunnel store`: a scan into an export folder beside the runs.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;
use datasets::tables::{read_scans, write_scans, StoredScan};
use datasets::Scan;
use serde::Serialize;

use crate::output::Output;

/// Adds the scan to EXPORT/scans and EXPORT/scan_points (Parquet,
/// `configuration=C` partitions). A scan of the same id already stored is
/// refused unless `--replace`. The tables are written beside the old ones
/// and swapped in once complete: a failed store loses nothing.
#[derive(Debug, Args)]
pub struct StoreArgs {
    /// The scan file.
    #[arg(long)]
    pub scan: PathBuf,
    /// The export folder of the campaign's runs (`datasets export --format parquet`).
    #[arg(long)]
    pub export: PathBuf,
    /// The scan's id (default: the file's name without its extension).
    #[arg(long)]
    pub id: Option<String>,
    /// The configuration whose runs it characterises (default: none).
    #[arg(long, default_value = "")]
    pub configuration: String,
    /// Replace a scan of the same id stored before (without it, refused).
    #[arg(long)]
    pub replace: bool,
}

#[derive(Serialize)]
struct Stored {
    scan_id: String,
    replaced: bool,
    configuration: String,
    scans_stored: usize,
    files: Vec<PathBuf>,
}

pub fn run(args: StoreArgs, out: &Output) -> anyhow::Result<ExitCode> {
    let scan = Scan::read(&args.scan)?;
    let scan_id = args.id.clone().unwrap_or_else(|| {
        args.scan
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default()
    });
    let mut stored = read_scans(&args.export)?;
    if let Some(old) = stored.iter().find(|s| s.scan_id == scan_id) {
        if !args.replace {
            anyhow::bail!(
                "{}: a scan '{scan_id}' is stored already (configuration '{}'): give --replace \
                 to replace it, or --id for another name",
                args.export.display(),
                old.configuration
            );
        }
    }
    let replaced = stored.iter().any(|s| s.scan_id == scan_id);
    stored.retain(|s| s.scan_id != scan_id);
    stored.push(StoredScan {
        scan_id: scan_id.clone(),
        configuration: args.configuration.clone(),
        scan,
    });
    let files = write_scans(&args.export, &stored)?;
    let result = Stored {
        scan_id,
        replaced,
        configuration: args.configuration,
        scans_stored: stored.len(),
        files,
    };
    out.result(&result, || {
        println!(
            "{}: scan '{}' {} ({} scans in the export)",
            args.export.display(),
            result.scan_id,
            if result.replaced {
                "replaced"
            } else {
                "stored"
            },
            result.scans_stored
        )
    })?;
    Ok(ExitCode::SUCCESS)
}
