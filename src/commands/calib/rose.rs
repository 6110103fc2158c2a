//! `plumelab calib rose`: every camera calibrated from a rose-pattern recording.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::Context;
use calib::rose::{
    calibrate_cameras, cameras_against_truth, compare_with_truth, read_truth, reconstruct,
    refine_jointly, write_camera_calibration, write_reconstruction, CameraCalibration, CameraTruth,
    JointReport, Reconstruction, ReferenceAgreement, RoseOptions, RoseRecording, TruthComparison,
};
use charts::{Figure, FloorPlan};
use clap::Args;
use serde::{Deserialize, Serialize};

use crate::output::Output;

/// A robot with calibrated odometry drives about 49 overlapping circles
/// while the cameras record its image track. Where two circles' tracks
/// cross in an image, both passed one point: the crossings and two or more
/// reference points (on one line or not) place every circle, and calibrate
/// the odometry's scale and right/left wheel imbalance on the way; how well
/// the references agree with the result is reported per reference. Every camera is then fitted
/// (Tsai) to its samples' reconstructed world positions.
///
/// The manifest (format "plumelab.rose/1") names the odometry CSV
/// (t,circle,x,y,heading), the references TOML ([[reference]] circle, x, y,
/// optional t), the marker height, and per [[camera]] its track CSV
/// (t,x_image,y_image; the tracker's --image-only files work), image_size,
/// pixel_size_mm, focal_mm and camera_height_m (or camera_height_range_m).
///
/// Writes DIR/CAMERA.points, DIR/CAMERA.toml, DIR/CAMERA.xml (SwisTrack),
/// DIR/reconstruction.csv (t,circle,x,y) and DIR/pattern.svg/.png.
#[derive(Debug, Args)]
pub struct RoseArgs {
    /// The rose-pattern manifest (rose.toml).
    #[arg(long)]
    pub session: PathBuf,
    /// Output folder (created if missing).
    #[arg(long)]
    pub out: PathBuf,
    /// True positions (CSV t,x,y) of a synthetic or checked recording: adds
    /// global and local errors, and each camera's error against them.
    #[arg(long)]
    pub truth: Option<PathBuf>,
    /// Refine all cameras and circle placements together afterwards, so that
    /// positions in camera overlaps agree.
    #[arg(long)]
    pub joint: bool,
    /// Place circles rigidly as recorded, without calibrating the odometry
    /// (for comparison: wheel mismatch then bends every circle).
    #[arg(long)]
    pub rigid: bool,
    /// The cameras' lens model: k1 (Tsai's one radial term, what SwisTrack
    /// reads) or k1k2 (two terms; then no SwisTrack XML is written).
    #[arg(long, value_enum, default_value_t = crate::commands::args::DistortionArg::K1)]
    pub distortion: crate::commands::args::DistortionArg,
    /// Seed of the cameras' particle swarms and cross-validation folds.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
}

#[derive(Serialize, Deserialize)]
pub struct OdometryCalibration {
    scale: f64,
    imbalance: f64,
    right_left_radius_ratio: f64,
    wheel_base_m: f64,
    estimated: bool,
}

#[derive(Serialize, Deserialize)]
pub struct CameraSummary {
    pub name: String,
    points: usize,
    mean_world_error_m: f64,
    max_world_error_m: f64,
    rms_reprojection_px: f64,
    cross_validation_rms_m: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub against_truth: Option<CameraTruth>,
    warnings: Vec<String>,
    files: Vec<PathBuf>,
}

#[derive(Serialize, Deserialize)]
pub struct RoseSummary {
    pub circles: usize,
    pub crossings: usize,
    references: usize,
    /// Each reference's residual against the reconstruction, RMS and largest.
    reference_agreement: ReferenceAgreement,
    residual_rms_m: f64,
    reconstruction_seconds: f64,
    seconds: f64,
    odometry_calibration: OdometryCalibration,
    pub cameras: Vec<CameraSummary>,
    #[serde(skip_serializing_if = "Option::is_none")]
    joint: Option<JointReport>,
    #[serde(flatten, skip_serializing_if = "Option::is_none")]
    pub truth: Option<TruthComparison>,
    files: Vec<PathBuf>,
}

pub fn run(args: RoseArgs, out: &Output) -> anyhow::Result<ExitCode> {
    let started = std::time::Instant::now();
    let session = RoseRecording::read(&args.session)?;
    let truth = args
        .truth
        .as_ref()
        .map(|p| read_truth(p).map(|t| (p, t)))
        .transpose()?;
    let mut options = RoseOptions::new(session.wheel_base_m());
    options.estimate_odometry = !args.rigid;
    let bar = out.progress(None, "reconstructing the pattern");
    let mut rec = reconstruct(&session, &options)
        .with_context(|| format!("{}: cannot reconstruct", args.session.display()))?;
    bar.set_message(format!("fitting {} cameras", session.cameras.len()));
    let mut calibrations = calibrate_cameras(&session, &rec, args.distortion.into(), args.seed)?;
    let joint = if args.joint {
        bar.set_message("refining cameras and circles jointly");
        Some(refine_jointly(
            &session,
            &mut rec,
            &mut calibrations,
            &options,
        ))
    } else {
        None
    };
    bar.finish_and_clear();
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("cannot create {}", args.out.display()))?;
    let marker = session.manifest.marker_height_m;
    let against: Vec<Option<CameraTruth>> = match &truth {
        Some((_, t)) => cameras_against_truth(&session, &calibrations, t)
            .into_iter()
            .map(Some)
            .collect(),
        None => vec![None; calibrations.len()],
    };
    let mut cameras = Vec::new();
    for (cal, against_truth) in calibrations.iter().zip(against) {
        let created_by = concat!("plumelab ", env!("CARGO_PKG_VERSION"), " calib rose");
        let (files, skipped) =
            write_camera_calibration(&args.out, cal, marker, args.seed, created_by)?;
        let r = &cal.fit.report;
        let mut warnings = r.warnings.clone();
        warnings.extend(skipped);
        cameras.push(CameraSummary {
            name: cal.name.clone(),
            points: cal.points.len(),
            mean_world_error_m: r.mean_world_error_m,
            max_world_error_m: r.max_world_error_m,
            rms_reprojection_px: r.rms_reprojection_px,
            cross_validation_rms_m: r.cross_validation_rms_m,
            against_truth,
            warnings,
            files,
        });
    }
    let reconstruction = args.out.join("reconstruction.csv");
    write_reconstruction(&reconstruction, &rec)?;
    let mut files = vec![reconstruction];
    files.extend(plot(&args.out, &session, &rec, &calibrations)?);
    let truth = truth
        .map(|(path, t)| compare_with_truth(&rec, &t, path))
        .transpose()?;
    let summary = RoseSummary {
        circles: rec.circles.len(),
        crossings: rec.crossings.len(),
        references: rec.references.len(),
        reference_agreement: rec.reference_agreement(),
        residual_rms_m: rec.residual_rms_m(),
        reconstruction_seconds: rec.seconds,
        seconds: started.elapsed().as_secs_f64(),
        odometry_calibration: OdometryCalibration {
            scale: rec.factors.scale,
            imbalance: rec.factors.imbalance,
            right_left_radius_ratio: rec.factors.right_left_radius_ratio(),
            wheel_base_m: options.wheel_base_m,
            estimated: options.estimate_odometry,
        },
        cameras,
        joint,
        truth,
        files,
    };
    for c in &summary.cameras {
        for w in &c.warnings {
            eprintln!("warning: camera {}: {w}", c.name);
        }
    }
    out.result(&summary, || print_summary(&summary, &args.out))?;
    Ok(ExitCode::SUCCESS)
}

fn print_summary(s: &RoseSummary, dir: &Path) {
    println!(
        "{} circles, {} crossings, {} references: residual rms {:.1} mm, reconstructed in {:.2} s ({:.1} s in all)",
        s.circles,
        s.crossings,
        s.references,
        s.residual_rms_m * 1e3,
        s.reconstruction_seconds,
        s.seconds
    );
    let a = &s.reference_agreement;
    println!(
        "references against the reconstruction: rms {:.1} mm, max {:.1} mm{}",
        a.rms_m * 1e3,
        a.max_m * 1e3,
        if a.redundancy == 0 {
            " (they fix the placement exactly: no check)"
        } else {
            ""
        }
    );
    for r in &a.references {
        println!(
            "  circle {:>3} at ({:.3}, {:.3}) m: {:.1} mm",
            r.circle,
            r.x,
            r.y,
            r.residual_m * 1e3
        );
    }
    let o = &s.odometry_calibration;
    if o.estimated {
        println!(
            "odometry calibration: scale {:.5}, right/left wheel radius ratio {:.6}",
            o.scale, o.right_left_radius_ratio
        );
    }
    if let Some(j) = &s.joint {
        println!(
            "joint refinement: {} iterations, camera overlaps disagree by {:.1} mm rms (was {:.1})",
            j.iterations,
            j.overlap_rms_after_m * 1e3,
            j.overlap_rms_before_m * 1e3
        );
    }
    if let Some(t) = &s.truth {
        println!(
            "against the truth: global error mean {:.1} mm, max {:.1} mm; local error mean {:.1} mm",
            t.global_error_mean_m * 1e3,
            t.global_error_max_m * 1e3,
            t.local_error_mean_m * 1e3
        );
    }
    for c in &s.cameras {
        let mut line = format!(
            "  {:<8} {:>6} points  world error mean {:.1} mm, max {:.1} mm; reprojection rms {:.2} px",
            c.name,
            c.points,
            c.mean_world_error_m * 1e3,
            c.max_world_error_m * 1e3,
            c.rms_reprojection_px
        );
        if let Some(t) = &c.against_truth {
            let _ = write!(
                line,
                "; against the truth mean {:.1} mm, max {:.1} mm",
                t.mean_world_error_m * 1e3,
                t.max_world_error_m * 1e3
            );
        }
        println!("{line}");
    }
    println!("-> {}", dir.display());
}

/// The reconstructed circles over the floor with each camera's field of
/// view (its image border mapped onto the marker plane), as in the
/// thesis's Figure 2.14.
fn plot(
    dir: &Path,
    session: &RoseRecording,
    rec: &Reconstruction,
    calibrations: &[CameraCalibration],
) -> anyhow::Result<Vec<PathBuf>> {
    let h = session.manifest.marker_height_m;
    let paths: Vec<Vec<(f64, f64)>> = rec
        .circles
        .iter()
        .enumerate()
        .map(|(k, c)| {
            let step = c.t.len().div_ceil(400).max(1);
            c.t.iter()
                .step_by(step)
                .filter_map(|&t| rec.world_at(k, t))
                .collect()
        })
        .collect();
    let outlines = calibrations
        .iter()
        .map(|cal| (cal.name.clone(), cal.fit.camera.footprint(h)))
        .collect();
    let (mut x1, mut y1) = (0.0f64, 0.0f64);
    for p in paths.iter().flatten() {
        x1 = x1.max(p.0);
        y1 = y1.max(p.1);
    }
    let figure = FloorPlan {
        title: format!(
            "rose pattern: {} circles, {} crossings, the cameras' fields of view",
            rec.circles.len(),
            rec.crossings.len()
        ),
        floor: (x1.ceil().max(1.0), y1.ceil().max(1.0)),
        paths,
        outlines,
        marks: rec.references.iter().map(|r| r.world).collect(),
        wind_rad: Vec::new(),
    };
    Ok(figure.write(&dir.join("pattern"))?)
}
