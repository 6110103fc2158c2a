//! `plumelab tunnel ...`: the tunnel's scans (the traversing system's wind
//! and odor maps) and the simulated plume against them.

use std::process::ExitCode;

use clap::Subcommand;

use crate::output::Output;

mod compare;
mod fit;

#[derive(Debug, Subcommand)]
pub enum TunnelCommand {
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
        TunnelCommand::Fit(args) => fit::run(args, out),
        TunnelCommand::Compare(args) => compare::run(args, out),
    }
}
