//! `plumelab calib tsai`, `calib import-swistrack` and `calib synthetic-points`:
//! one camera fitted to point pairs, SwisTrack's calibrations converted, and
//! point pairs of the synthetic lab camera to try the fit on.

use std::collections::BTreeMap;
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::{bail, Context};
use calib::points::{read_points, write_points};
use calib::tsai::SensorConstants;
use calib::tsai::{
    fit_tsai, single_term_approximation, Distortion, FitOptions, Height, Objective,
    ParameterEstimate,
};
use calib::tsai::{to_swistrack_xml, CalibrationFile, CALIBRATION_FORMAT};
use charts::{BarChart, Figure, Histogram, ScatterChart};
use clap::{Args, ValueEnum};
use serde::Serialize;

use crate::commands::args::{parse_size, DistortionArg};
use crate::output::Output;

#[derive(Debug, Args)]
pub struct ImportArgs {
    /// SwisTrack's calibration XML (<calibration><parameters> R, T, C, dx, dy, sx, k, f).
    pub xml: PathBuf,
    /// Image size in pixels, WIDTHxHEIGHT (not stored in SwisTrack's file).
    #[arg(long, default_value = "1024x768", value_parser = parse_size)]
    pub image_size: (u32, u32),
    /// Height of the markers above the floor the calibration is for.
    #[arg(long, default_value_t = 0.0)]
    pub marker_height_m: f64,
    /// The calibration file to write (TOML).
    #[arg(long)]
    pub out: PathBuf,
}

#[derive(Debug, Args)]
pub struct SyntheticArgs {
    #[arg(long, default_value_t = 3500)]
    pub points: usize,
    /// Gaussian image noise, pixels.
    #[arg(long, default_value_t = 0.5)]
    pub noise_px: f64,
    #[arg(long, default_value_t = 0.0)]
    pub marker_height_m: f64,
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// The points file to write (text, x_image y_image x_world y_world).
    #[arg(long)]
    pub out: PathBuf,
}

#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum ObjectiveArg {
    /// Root-mean-square world-plane error.
    Rms,
    /// Maximum world-plane error (what the lab's 2009 PSO minimised).
    Max,
}

/// Fits the 11 parameters of Tsai's model (rotation, translation, focal
/// length, radial distortion, principal point, scale) to point pairs.
/// Overhead cameras look almost straight down, where focal length and
/// height cannot be told apart: state the camera height (fixed or a range)
/// or the lens's focal length, or both.
#[derive(Debug, Args)]
pub struct TsaiArgs {
    /// Point pairs: text (`x_image y_image x_world y_world`, whitespace or
    /// commas, optional header, world in metres) or SwisTrack point-list XML.
    #[arg(long)]
    pub points: PathBuf,
    /// Image size in pixels, WIDTHxHEIGHT.
    #[arg(long, default_value = "1024x768", value_parser = parse_size)]
    pub image_size: (u32, u32),
    /// Sensor element size in mm (square pixels; from the datasheet).
    #[arg(long, default_value_t = 0.0046)]
    pub pixel_size_mm: f64,
    /// Lens focal length in mm; the fit stays within 20 % of it.
    #[arg(long)]
    pub focal_mm: Option<f64>,
    /// The lens's height above the floor in metres (not above the markers):
    /// fixed there; Tz follows from it and the camera's tilt.
    #[arg(long, conflicts_with = "camera_height_range_m")]
    pub camera_height_m: Option<f64>,
    /// The lens's height above the floor as a range in metres, LO..HI: searched
    /// within it (warned about only where the bound costs accuracy).
    #[arg(long, value_parser = parse_range)]
    pub camera_height_range_m: Option<(f64, f64)>,
    /// Height of the markers (LEDs) above the floor: the calibrated plane.
    #[arg(long, default_value_t = 0.0)]
    pub marker_height_m: f64,
    #[arg(long, value_enum, default_value_t = ObjectiveArg::Rms)]
    pub objective: ObjectiveArg,
    /// The lens model: k1 (Tsai's one radial term) or k1k2 (two).
    #[arg(long, value_enum, default_value_t = DistortionArg::K1)]
    pub distortion: DistortionArg,
    /// Huber loss with this scale in metres (robust to a few bad points).
    #[arg(long)]
    pub huber_m: Option<f64>,
    /// Reject points whose error exceeds this many RMS errors (and refit).
    #[arg(long)]
    pub reject_outliers: Option<f64>,
    /// Seed of the particle swarm and the cross-validation folds.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Folds of the cross-validation (0: none).
    #[arg(long, default_value_t = 5)]
    pub folds: usize,
    /// Draw residual vectors, the error histogram and error against distance
    /// from the image centre into this folder (SVG and PNG).
    #[arg(long)]
    pub plot: Option<PathBuf>,
    /// Also write the calibration as SwisTrack XML (CalibrationFileTSAI).
    /// Refused for a k1k2 fit: SwisTrack holds one radial term.
    #[arg(long)]
    pub export_swistrack: Option<PathBuf>,
    /// With --export-swistrack of a k1k2 fit: write the best single-term
    /// approximation instead, and say how far it maps from the fit.
    #[arg(long, requires = "export_swistrack")]
    pub force: bool,
    /// The calibration file to write (TOML).
    #[arg(long)]
    pub out: PathBuf,
}

fn parse_range(s: &str) -> Result<(f64, f64), String> {
    let (a, b) = s
        .split_once("..")
        .ok_or_else(|| format!("'{s}' is not LO..HI"))?;
    match (a.trim().parse::<f64>(), b.trim().parse::<f64>()) {
        (Ok(a), Ok(b)) if a < b => Ok((a, b)),
        _ => Err(format!("'{s}' is not LO..HI with LO < HI")),
    }
}

#[derive(Serialize)]
struct TsaiSummary {
    points: usize,
    points_used: usize,
    mean_world_error_m: f64,
    rms_world_error_m: f64,
    max_world_error_m: f64,
    rms_reprojection_px: f64,
    cross_validation_rms_m: Option<f64>,
    lens_height_m: f64,
    seconds: f64,
    parameters: BTreeMap<String, ParameterEstimate>,
    rejected: Vec<calib::tsai::RejectedPoint>,
    warnings: Vec<String>,
    /// The lens model fitted.
    distortion: Distortion,
    #[serde(skip_serializing_if = "Option::is_none")]
    swistrack_approximation_max_m: Option<f64>,
    out: PathBuf,
    files: Vec<PathBuf>,
}

pub(super) fn import_swistrack(args: ImportArgs, out: &Output) -> anyhow::Result<ExitCode> {
    let text = std::fs::read_to_string(&args.xml)
        .with_context(|| format!("cannot read {}", args.xml.display()))?;
    let (w, h) = args.image_size;
    let camera = calib::tsai::from_swistrack_xml(&text, &args.xml, w, h)?;
    let file = CalibrationFile {
        format: CALIBRATION_FORMAT.into(),
        marker_height_m: args.marker_height_m,
        sensor: camera.sensor,
        parameters: camera.params,
        fit: None,
    };
    file.write(&args.out)?;
    out.result(
        &serde_json::json!({"out": args.out, "parameters": camera.params}),
        || {
            println!("{} -> {}", args.xml.display(), args.out.display());
        },
    )?;
    Ok(ExitCode::SUCCESS)
}

pub(super) fn synthetic_points(args: SyntheticArgs, out: &Output) -> anyhow::Result<ExitCode> {
    if !(args.noise_px >= 0.0 && args.noise_px.is_finite()) {
        bail!("--noise-px must be zero or positive");
    }
    let camera = synth::tilted_lab_camera();
    let points = calib::synthetic::point_pairs(
        &camera,
        args.points,
        args.marker_height_m,
        args.noise_px,
        args.seed,
    );
    write_points(
        &args.out,
        "synthetic lab camera (synth::tilted_lab_camera)",
        &points,
    )?;
    out.result(
        &serde_json::json!({"points": points.len(), "out": args.out, "parameters": camera.params}),
        || {
            println!("{} point pairs -> {}", points.len(), args.out.display());
        },
    )?;
    Ok(ExitCode::SUCCESS)
}

pub(super) fn tsai(args: TsaiArgs, out: &Output) -> anyhow::Result<ExitCode> {
    let points = read_points(&args.points)?;
    let (width, height) = args.image_size;
    if !(args.pixel_size_mm > 0.0) {
        bail!("--pixel-size-mm must be positive");
    }
    let mut options = FitOptions::new(SensorConstants::square(args.pixel_size_mm, width, height));
    options.plane_z_m = args.marker_height_m;
    options.focal_mm = args.focal_mm;
    options.height = match (args.camera_height_m, args.camera_height_range_m) {
        (Some(h), _) => Height::Fixed(h),
        (None, Some((lo, hi))) => Height::Range(lo, hi),
        (None, None) => Height::Unknown,
    };
    options.objective = match args.objective {
        ObjectiveArg::Rms => Objective::Rms,
        ObjectiveArg::Max => Objective::Max,
    };
    options.distortion = args.distortion.into();
    if options.distortion == Distortion::K1k2 && args.export_swistrack.is_some() && !args.force {
        bail!("--export-swistrack with --distortion k1k2: SwisTrack's calibration XML holds one radial term; add --force to write the best single-term approximation (and how far it is from the fit)");
    }
    options.huber_m = args.huber_m;
    options.reject_beyond_rms = args.reject_outliers;
    options.seed = args.seed;
    options.folds = args.folds;
    let bar = out.progress(None, "fitting");
    let fit = fit_tsai(&points, &options)
        .with_context(|| format!("{}: cannot calibrate", args.points.display()))?;
    bar.finish_and_clear();
    let r = &fit.report;
    let created_by = concat!("plumelab ", env!("CARGO_PKG_VERSION"));
    CalibrationFile::of_fit(&fit, args.marker_height_m, args.seed, created_by).write(&args.out)?;
    let mut files = vec![args.out.clone()];
    let mut warnings = r.warnings.clone();
    let mut swistrack_approximation_max_m = None;
    if let Some(xml) = &args.export_swistrack {
        let text = match to_swistrack_xml(&fit.camera) {
            Ok(text) => text,
            Err(e) if !args.force => {
                bail!(
                    "{}: not written (the calibration is in {}): {e}",
                    xml.display(),
                    args.out.display()
                )
            }
            Err(_) => {
                let (k1, worst) = single_term_approximation(&fit.camera, args.marker_height_m)
                    .context("cannot approximate the two-term lens by one term")?;
                warnings.push(format!(
                    "{}: SwisTrack's single-term approximation of the two-term fit, up to {:.1} mm off it over the image",
                    xml.display(),
                    worst * 1e3
                ));
                swistrack_approximation_max_m = Some(worst);
                to_swistrack_xml(&k1).expect("a single-term camera")
            }
        };
        std::fs::write(xml, text).with_context(|| format!("cannot write {}", xml.display()))?;
        files.push(xml.clone());
    }
    if let Some(dir) = &args.plot {
        files.extend(plots(dir, &points, &fit, args.marker_height_m)?);
    }
    let summary = TsaiSummary {
        points: r.points,
        points_used: r.points_used,
        mean_world_error_m: r.mean_world_error_m,
        rms_world_error_m: r.rms_world_error_m,
        max_world_error_m: r.max_world_error_m,
        rms_reprojection_px: r.rms_reprojection_px,
        cross_validation_rms_m: r.cross_validation_rms_m,
        lens_height_m: fit.camera.params.lens_height(),
        seconds: r.seconds,
        parameters: r.parameters.clone(),
        rejected: r.rejected.clone(),
        warnings,
        distortion: r.distortion,
        swistrack_approximation_max_m,
        out: args.out.clone(),
        files,
    };
    for w in &summary.warnings {
        eprintln!("warning: {w}");
    }
    out.result(&summary, || {
        println!(
            "{} points ({} used), fitted in {:.2} s -> {}",
            summary.points,
            summary.points_used,
            summary.seconds,
            summary.out.display()
        );
        println!("lens {:.4} m above the floor", summary.lens_height_m);
        println!(
            "world error: mean {:.4} m, rms {:.4} m, max {:.4} m; reprojection rms {:.3} px",
            summary.mean_world_error_m,
            summary.rms_world_error_m,
            summary.max_world_error_m,
            summary.rms_reprojection_px
        );
        if let Some(cv) = summary.cross_validation_rms_m {
            println!("cross-validation rms world error: {cv:.4} m");
        }
        for (name, p) in &summary.parameters {
            if p.fixed {
                println!("  {name:<7} {:>14.8} (fixed)", p.value);
            } else {
                println!("  {name:<7} {:>14.8} +- {:.2e}", p.value, p.sd);
            }
        }
        if !summary.rejected.is_empty() {
            let list: Vec<String> = summary
                .rejected
                .iter()
                .map(|r| format!("{} ({:.3} m)", r.index, r.error_m))
                .collect();
            println!("rejected points (0-based): {}", list.join(", "));
        }
    })?;
    Ok(ExitCode::SUCCESS)
}

/// Residual vectors over the image, error histogram, error against the
/// distance from the image centre.
fn plots(
    dir: &std::path::Path,
    points: &[calib::points::PointPair],
    fit: &calib::tsai::TsaiFit,
    plane_z: f64,
) -> anyhow::Result<Vec<PathBuf>> {
    let camera = &fit.camera;
    let (w, h) = (
        camera.sensor.width_px as f64,
        camera.sensor.height_px as f64,
    );
    let residuals = fit.residuals(points, plane_z);
    let max_error = residuals
        .iter()
        .map(|r| r.error_m)
        .fold(0.0, f64::max)
        .max(1e-12);
    // The longest residual is drawn 60 px long; world y grows up the image
    // (v down), as the model's axes do.
    let scale = 60.0 / max_error;
    let segments = residuals
        .iter()
        .filter_map(|r| {
            let (dx, dy) = r.world_error?;
            Some((r.image, (r.image.0 + scale * dx, r.image.1 - scale * dy)))
        })
        .collect();
    let mut files = ScatterChart {
        title: format!(
            "world residuals x{:.0} (longest = {:.1} cm)",
            scale,
            max_error * 100.0
        ),
        x_label: "u [px]".into(),
        y_label: "v [px]".into(),
        points: residuals.iter().map(|r| r.image).collect(),
        segments,
        x_range: Some((0.0, w)),
        y_range: Some((h, 0.0)),
    }
    .write(&dir.join("residuals"))?;
    files.extend(
        ScatterChart {
            title: "world error against distance from the image centre".into(),
            x_label: "distance from the image centre [px]".into(),
            y_label: "world error [cm]".into(),
            points: residuals
                .iter()
                .map(|r| {
                    let d = (r.image.0 - w / 2.0).hypot(r.image.1 - h / 2.0);
                    (d, r.error_m * 100.0)
                })
                .collect(),
            segments: vec![],
            x_range: None,
            y_range: None,
        }
        .write(&dir.join("error-vs-radius"))?,
    );
    let errors_cm: Vec<f64> = residuals.iter().map(|r| r.error_m * 100.0).collect();
    let histogram = Histogram::new(&errors_cm, 0.0, max_error * 100.0, 20);
    files.extend(
        BarChart {
            title: "world error histogram".into(),
            y_label: "points".into(),
            bars: histogram
                .bins()
                .map(|(a, b, c)| (format!("{a:.2}-{b:.2} cm"), c as f64))
                .collect(),
            whiskers: vec![],
            dots: vec![],
            y_range: None,
        }
        .write(&dir.join("error-histogram"))?,
    );
    Ok(files)
}
