//! `plumelab calib`: one file per subcommand group (Tsai fits and SwisTrack
//! calibrations, the rose pattern, the wind-direction board).

use std::process::ExitCode;

use clap::Subcommand;

use crate::output::Output;

pub mod rose;
mod tsai;
pub mod wind;

#[derive(Debug, Subcommand)]
pub enum CalibCommand {
    /// Fit Tsai's camera model to image/world point pairs.
    Tsai(tsai::TsaiArgs),
    /// Convert a SwisTrack calibration XML (CalibrationFileTSAI) into a calibration file.
    ImportSwistrack(tsai::ImportArgs),
    /// Write point pairs of the synthetic lab camera (1024x768, 4.6 um pixels,
    /// 1.8 mm lens 1.7 m up, tilted, barrel distortion of two radial terms)
    /// for trying `calib tsai`.
    SyntheticPoints(tsai::SyntheticArgs),
    /// Calibrate every camera at once from a rose-pattern recording: one
    /// robot's odometry circles, the cameras' image tracks, three references.
    Rose(rose::RoseArgs),
    /// The robots' wind-direction board: fit its table, estimate, evaluate, export for the firmware.
    #[command(subcommand)]
    Wind(wind::WindCommand),
}

pub fn run(cmd: CalibCommand, out: &Output) -> anyhow::Result<ExitCode> {
    match cmd {
        CalibCommand::Tsai(args) => tsai::tsai(args, out),
        CalibCommand::SyntheticPoints(args) => tsai::synthetic_points(args, out),
        CalibCommand::ImportSwistrack(args) => tsai::import_swistrack(args, out),
        CalibCommand::Rose(args) => rose::run(args, out),
        CalibCommand::Wind(cmd) => wind::run(cmd, out),
    }
}
