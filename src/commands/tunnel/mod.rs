//! `plumelab tunnel`: the tunnel as measured by its traversing system:
//! scans imported into the scan format, their maps and figures, and the
//! simulated plume fitted to them and compared with them.

use std::process::ExitCode;

use clap::Subcommand;

use crate::output::Output;

mod compare;
mod fit;
mod import;
mod map;
mod store;

#[derive(Debug, Subcommand)]
pub enum TunnelCommand {
    /// Turn a traversing-system log (a point a line with its raw samples) or
    /// a plain grid of values into a scan file (CSV x,y,z,quantity,value,sd,n
    /// with `# key: value` metadata).
    Import(import::ImportArgs),
    /// Draw a scan's maps (wind speed, odor; per height) and work out the
    /// wind's homogeneity and the plume's width, centre line and drift, into
    /// DIR/index.html.
    Map(map::MapArgs),
    /// Store a scan beside a campaign's exported runs (Parquet tables scans
    /// and scan_points in the export's Hive layout, by configuration).
    Store(store::StoreArgs),
    /// Fit the simulator's filament plume to an odor scan: PLUME.toml (read
    /// by sweeps as `plume = { from = "PLUME.toml" }`), its residual map,
    /// and the scan's wind map as a wind grid file.
    Fit(fit::FitArgs),
    /// A sweep configuration's simulated cross-wind profiles beside a
    /// scan's measured ones at chosen distances downwind (figure and CSV).
    Compare(compare::CompareArgs),
}

pub fn run(cmd: TunnelCommand, out: &Output) -> anyhow::Result<ExitCode> {
    match cmd {
        TunnelCommand::Import(args) => import::run(args, out),
        TunnelCommand::Map(args) => map::run(args, out),
        TunnelCommand::Store(args) => store::run(args, out),
        TunnelCommand::Fit(args) => fit::run(args, out),
        TunnelCommand::Compare(args) => compare::run(args, out),
    }
}
