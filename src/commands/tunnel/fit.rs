//! `plumelab tunnel fit`: the filament plume fitted to a scan.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::Context;
use charts::Figure;
use clap::Args;
use datasets::Scan;
use serde::Serialize;
use sim::{fit_plume, plume_file_text, wind_grid_text, FitOptions, FitParameter, FittedValue};

use crate::output::Output;

/// The residual map: fitted minus measured at every odor point, on a
/// colour scale symmetric about 0, the fitted centre line over it.
fn residual_map(scan: &Scan, fit: &sim::PlumeFit) -> charts::ScanMap {
    let cells: Vec<(f64, f64, f64)> = fit
        .residuals
        .iter()
        .map(|r| (r.x_m, r.y_m, r.fitted - r.measured))
        .collect();
    let largest = cells
        .iter()
        .map(|c| c.2.abs())
        .fold(0.0, f64::max)
        .max(1e-9);
    let (x0, x1) = cells
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), c| {
            (lo.min(c.0), hi.max(c.0))
        });
    let from = fit.mean.source_xy[0].min(x0);
    charts::ScanMap {
        title: format!(
            "fitted - measured odor (residual sd {:.2} counts)",
            fit.residual_sd
        ),
        arena: scan.metadata.arena_or_lab(),
        cells,
        value_label: "fitted - measured [counts]".into(),
        value_range: Some((-largest, largest)),
        source: Some((fit.mean.source_xy[0], fit.mean.source_xy[1])),
        obstacles: Vec::new(),
        lines: vec![(
            "fitted centre line".into(),
            vec![(from, fit.mean.centre_y(from)), (x1, fit.mean.centre_y(x1))],
        )],
        show_points: false,
    }
}

#[derive(Debug, Args)]
pub struct FitArgs {
    /// The scan file (plumelab.scan/1) with odor points.
    #[arg(long)]
    pub scan: PathBuf,
    /// The plume file to write (PLUME.toml); the residuals are written
    /// beside it as PLUME.residuals.csv and drawn as PLUME.residual-map.svg
    /// and .png (with the drawn values in PLUME.residual-map.csv), the
    /// scan's wind map as
    /// PLUME.wind.csv (when the scan has wind points).
    #[arg(long)]
    pub out: PathBuf,
    /// The parameters to fit, comma-separated, of sigma_p_m_s, gamma_m2_s,
    /// initial_width_m, drift_per_m, particles, baseline (the others keep
    /// the shipped plume's values).
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "sigma_p_m_s,drift_per_m,particles,baseline"
    )]
    pub free: Vec<String>,
    /// The height whose wind the fit and the wind grid take, metres (of a
    /// scan with wind at several heights; default: the height of the odor
    /// layer fitted, the robots' sensors').
    #[arg(long)]
    pub wind_height: Option<f64>,
    /// The plume's width is reported this far downwind of the source, metres.
    #[arg(long, default_value_t = 14.0)]
    pub width_at_m: f64,
}

/// What `tunnel fit` found and wrote (`--json`).
#[derive(Debug, Serialize)]
pub struct FitSummary {
    /// Every parameter, fitted (with its sd) or fixed.
    pub parameters: Vec<FittedValue>,
    /// The wind speed the fit used.
    pub wind_speed: FittedValue,
    /// The measured wind's own drift per metre, where the scan gave directions.
    pub wind_drift_per_m: Option<f64>,
    /// The plume's width at `width_at_m`, the thesis's w: the band where a
    /// robot in the fitted plume reads, on average, 100 counts over its
    /// baseline.
    pub width_m: FittedValue,
    /// The fitted filaments' spread (4 sd of their centres) there.
    pub filament_spread_m: FittedValue,
    /// Where the width is taken, metres downwind.
    pub width_at_m: f64,
    /// The residuals' standard deviation, counts.
    pub residual_sd: f64,
    /// Odor points fitted.
    pub points: usize,
    /// How the fit modelled the scan's probe.
    pub probe: String,
    /// What the fit could not model as the scan says.
    pub warnings: Vec<String>,
    /// The height of the wind layer taken, metres.
    pub wind_height_m: Option<f64>,
    /// Files written.
    pub files: Vec<PathBuf>,
}

/// `PLUME.toml` -> `PLUME.<suffix>` beside it.
fn beside(out: &Path, suffix: &str) -> PathBuf {
    let stem = out.file_stem().unwrap_or_default().to_string_lossy();
    out.with_file_name(format!("{stem}.{suffix}"))
}

pub fn run(args: FitArgs, out: &Output) -> anyhow::Result<ExitCode> {
    let scan = Scan::read(&args.scan)?;
    let free = args
        .free
        .iter()
        .map(|name| {
            FitParameter::from_name(name.trim()).with_context(|| {
                let names: Vec<&str> = FitParameter::ALL.iter().map(|p| p.name()).collect();
                format!(
                    "--free: no parameter '{name}' (one of {})",
                    names.join(", ")
                )
            })
        })
        .collect::<anyhow::Result<Vec<_>>>()?;
    let wind_heights = scan.heights(datasets::ScanQuantity::WindSpeed);
    if let Some(z) = args.wind_height {
        if !wind_heights.iter().any(|h| (h - z).abs() < 5e-3) {
            let all: Vec<String> = wind_heights.iter().map(|h| h.to_string()).collect();
            anyhow::bail!(
                "{}: --wind-height {z}: the scan has wind at {} only",
                args.scan.display(),
                if all.is_empty() {
                    "no height".to_string()
                } else {
                    format!("{} m", all.join(", "))
                }
            );
        }
    }
    let options = FitOptions {
        free,
        wind_height_m: args.wind_height,
        ..FitOptions::default()
    };
    let fit = fit_plume(&scan, &options).with_context(|| args.scan.display().to_string())?;
    let width = fit.width_m(args.width_at_m);
    let spread = fit.filament_spread_m(args.width_at_m);
    let mut files = Vec::new();
    let write = |path: PathBuf, text: String, files: &mut Vec<PathBuf>| -> anyhow::Result<()> {
        std::fs::write(&path, text).with_context(|| path.display().to_string())?;
        files.push(path);
        Ok(())
    };
    let residuals = beside(&args.out, "residuals.csv");
    let wind = beside(&args.out, "wind.csv");
    let wind_text = match wind_grid_text(
        &scan,
        args.wind_height.unwrap_or(fit.odor_height_m),
        &format!(
            "The wind map of {} as a wind grid (plumelab tunnel fit):\n\
             wind.field = {{ from = \"{}\" }}",
            args.scan.display(),
            wind.file_name().unwrap_or_default().to_string_lossy()
        ),
    ) {
        None => None,
        Some(Ok(layer)) => Some(layer.text),
        // The plume's fit does not need it: say why there is no grid file.
        Some(Err(e)) => {
            eprintln!(
                "warning: the scan's wind points are no wind grid the simulator reads ({e}): no {}",
                wind.display()
            );
            None
        }
    };
    let mut account = toml::Table::new();
    let name_of = |p: &Path| {
        p.file_name()
            .unwrap_or_default()
            .to_string_lossy()
            .to_string()
    };
    account.insert("scan".into(), args.scan.display().to_string().into());
    account.insert("points".into(), (fit.residuals.len() as i64).into());
    account.insert("residual_sd_counts".into(), fit.residual_sd.into());
    account.insert("residuals".into(), name_of(&residuals).into());
    account.insert("wind_speed_m_s".into(), fit.wind_speed.value.into());
    if let Some(sd) = fit.wind_speed.sd {
        account.insert("wind_speed_sd_m_s".into(), sd.into());
    }
    if let Some(d) = fit.wind_drift_per_m {
        account.insert("wind_drift_per_m".into(), d.into());
    }
    if wind_text.is_some() {
        account.insert("wind_grid".into(), name_of(&wind).into());
    }
    if let Some(z) = fit.wind_height_m {
        account.insert("wind_height_m".into(), z.into());
    }
    account.insert("probe".into(), fit.probe.clone().into());
    if !fit.warnings.is_empty() {
        account.insert(
            "warnings".into(),
            toml::Value::Array(fit.warnings.iter().map(|w| w.clone().into()).collect()),
        );
    }
    for w in &fit.warnings {
        eprintln!("warning: {w}");
    }
    let mut sd = toml::Table::new();
    for p in &fit.parameters {
        if let Some(v) = p.sd {
            sd.insert(p.name.into(), v.into());
        }
    }
    account.insert("sd".into(), toml::Value::Table(sd));
    let baseline = fit.parameter("baseline").map_or(0.0, |b| b.value);
    account.insert("baseline_counts".into(), baseline.into());
    account.insert(
        format!("width_at_{}_m", args.width_at_m),
        toml::Value::Array(vec![width.value.into(), width.sd.unwrap_or(0.0).into()]),
    );
    account.insert(
        format!("filament_spread_at_{}_m", args.width_at_m),
        toml::Value::Array(vec![spread.value.into(), spread.sd.unwrap_or(0.0).into()]),
    );
    let comment = format!(
        "The filament plume fitted to the scan {} (plumelab tunnel fit):\n\
         least squares over its {} odor points. A sweep configuration reads it as\n\
         plume = {{ from = \"{}\" }}; the fit used the wind speed {:.3} m/s: set\n\
         wind.speed_m_s to it (or wind.field to the wind grid beside) for the same plume.",
        args.scan.display(),
        fit.residuals.len(),
        name_of(&args.out),
        fit.wind_speed.value,
    );
    write(
        args.out.clone(),
        plume_file_text(&comment, &fit.plume, account),
        &mut files,
    )?;
    write(residuals, fit.residuals_csv(), &mut files)?;
    files.extend(residual_map(&scan, &fit).write(&beside(&args.out, "residual-map"))?);
    if let Some(text) = wind_text {
        write(wind, text, &mut files)?;
    }
    let summary = FitSummary {
        parameters: fit.parameters.clone(),
        wind_speed: fit.wind_speed,
        wind_drift_per_m: fit.wind_drift_per_m,
        width_m: width,
        filament_spread_m: spread,
        width_at_m: args.width_at_m,
        residual_sd: fit.residual_sd,
        points: fit.residuals.len(),
        probe: fit.probe.clone(),
        warnings: fit.warnings.clone(),
        wind_height_m: fit.wind_height_m,
        files,
    };
    out.result(&summary, || {
        println!(
            "{} odor points, residual sd {:.2} counts; the probe: {}",
            summary.points, summary.residual_sd, summary.probe
        );
        for p in &summary.parameters {
            match p.sd {
                Some(sd) => println!("  {:<16} {:.6e} +- {:.2e}", p.name, p.value, sd),
                None => println!("  {:<16} {:.6e} (fixed)", p.name, p.value),
            }
        }
        println!(
            "  wind speed       {:.3} m/s{}",
            summary.wind_speed.value,
            summary
                .wind_speed
                .sd
                .map(|s| format!(" +- {s:.3}"))
                .unwrap_or_default()
        );
        println!(
            "  width at {} m    {:.3} +- {:.3} m",
            summary.width_at_m,
            summary.width_m.value,
            summary.width_m.sd.unwrap_or(0.0)
        );
        println!(
            "  filaments' spread {:.3} +- {:.3} m (4 sd of their centres)",
            summary.filament_spread_m.value,
            summary.filament_spread_m.sd.unwrap_or(0.0)
        );
        for f in &summary.files {
            println!("wrote {}", f.display());
        }
    })?;
    Ok(ExitCode::SUCCESS)
}
