//! Calibration files: plumelab's versioned TOML, and SwisTrack's
//! calibration XML (`<calibration><parameters>` with R as aa..cc, T, C,
//! dx, dy, sx, k, f) for its CalibrationFileTSAI component.

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::{SensorConstants, TsaiCamera, TsaiParameters};

/// Format tag of the TOML calibration file.
pub const FORMAT: &str = "plumelab.tsai/1";

/// A camera calibration as stored on disk.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CalibrationFile {
    pub format: String,
    /// Height of the markers above the floor the calibration was fitted
    /// for: `image_to_world` maps onto this plane by default.
    pub marker_height_m: f64,
    pub sensor: SensorConstants,
    pub parameters: TsaiParameters,
    /// Summary of the fit that produced it, for the record.
    #[serde(default)]
    pub fit: Option<FitRecord>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FitRecord {
    pub points: usize,
    pub points_used: usize,
    pub rms_world_error_m: f64,
    pub max_world_error_m: f64,
    pub rms_reprojection_px: f64,
    pub seed: u64,
    pub created_by: String,
}

#[derive(Debug, thiserror::Error)]
pub enum CalibrationFileError {
    #[error("cannot read {path}: {source}")]
    Read {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("cannot write {path}: {source}")]
    Write {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{path}: {reason}")]
    Invalid { path: PathBuf, reason: String },
}

impl CalibrationFile {
    /// The file of a fit: its camera, and its figures for the record.
    pub fn of_fit(
        fit: &super::fit::TsaiFit,
        marker_height_m: f64,
        seed: u64,
        created_by: &str,
    ) -> Self {
        let r = &fit.report;
        CalibrationFile {
            format: FORMAT.into(),
            marker_height_m,
            sensor: fit.camera.sensor,
            parameters: fit.camera.params,
            fit: Some(FitRecord {
                points: r.points,
                points_used: r.points_used,
                rms_world_error_m: r.rms_world_error_m,
                max_world_error_m: r.max_world_error_m,
                rms_reprojection_px: r.rms_reprojection_px,
                seed,
                created_by: created_by.into(),
            }),
        }
    }

    pub fn camera(&self) -> TsaiCamera {
        TsaiCamera {
            sensor: self.sensor,
            params: self.parameters,
        }
    }

    pub fn to_toml(&self) -> String {
        toml::to_string_pretty(self).expect("a calibration is TOML")
    }

    pub fn parse(text: &str, path: &Path) -> Result<Self, CalibrationFileError> {
        let invalid = |reason: String| CalibrationFileError::Invalid {
            path: path.to_path_buf(),
            reason,
        };
        let file: CalibrationFile = toml::from_str(text).map_err(|e| invalid(e.to_string()))?;
        if file.format != FORMAT {
            return Err(invalid(format!(
                "format '{}' is not {FORMAT} (a newer plumelab, or not a calibration)",
                file.format
            )));
        }
        let values = file.parameters.to_array();
        if let Some(i) = values.iter().position(|v| !v.is_finite()) {
            return Err(invalid(format!(
                "parameters.{} is not finite",
                TsaiParameters::NAMES[i]
            )));
        }
        let s = &file.sensor;
        if !(s.dx_mm > 0.0 && s.dy_mm > 0.0 && s.ncx > 0.0 && s.nfx > 0.0) {
            return Err(invalid("sensor constants must be positive".into()));
        }
        if !(file.parameters.f > 0.0 && file.parameters.sx > 0.0) {
            return Err(invalid("parameters f and sx must be positive".into()));
        }
        Ok(file)
    }

    pub fn read(path: &Path) -> Result<Self, CalibrationFileError> {
        let text = std::fs::read_to_string(path).map_err(|source| CalibrationFileError::Read {
            path: path.to_path_buf(),
            source,
        })?;
        Self::parse(&text, path)
    }

    pub fn write(&self, path: &Path) -> Result<(), CalibrationFileError> {
        std::fs::write(path, self.to_toml()).map_err(|source| CalibrationFileError::Write {
            path: path.to_path_buf(),
            source,
        })
    }
}

/// A calibration SwisTrack's XML cannot hold.
#[derive(Debug, thiserror::Error)]
#[error("SwisTrack's calibration XML holds one radial distortion term; this calibration has two (kappa2 = {kappa2:e} 1/mm^4): export its best single-term approximation instead (`calib tsai --export-swistrack FILE --force`)")]
pub struct SwistrackExportError {
    /// The second radial term that cannot be written.
    pub kappa2: f64,
}

/// SwisTrack's calibration XML for `camera`. SwisTrack's formula has no
/// Ncx/Nfx and (in its MATLAB reference) no sx, so the effective pixel
/// spacing dx Ncx / (Nfx sx) is written as dx and sx as 1: both readings
/// then map exactly as plumelab does at z = 0. A two-term lens
/// (`kappa2 != 0`) is refused: SwisTrack would map it wrongly without a
/// word (`fit::single_term_approximation` gives the closest it can hold).
pub fn to_swistrack_xml(camera: &TsaiCamera) -> Result<String, SwistrackExportError> {
    let p = &camera.params;
    if p.kappa2 != 0.0 {
        return Err(SwistrackExportError { kappa2: p.kappa2 });
    }
    let r = p.rotation();
    let mut out = String::from("<?xml version=\"1.0\"?>\n<calibration>\n\t<parameters>\n\t\t<R>\n");
    for i in 0..3 {
        for j in 0..3 {
            let tag = format!("{}{}", (b'a' + i as u8) as char, (b'a' + j as u8) as char);
            out += &format!("\t\t\t<{tag}>{:e}</{tag}>\n", r[(i, j)]);
        }
    }
    out += "\t\t</R>\n\t\t<T>\n";
    for (tag, v) in [("Tx", p.tx), ("Ty", p.ty), ("Tz", p.tz)] {
        out += &format!("\t\t\t<{tag}>{v:e}</{tag}>\n");
    }
    out += "\t\t</T>\n\t\t<C>\n";
    for (tag, v) in [("Cx", p.cx), ("Cy", p.cy)] {
        out += &format!("\t\t\t<{tag}>{v:e}</{tag}>\n");
    }
    out += "\t\t</C>\n";
    for (tag, v) in [
        ("dx", camera.sensor.dpx() / p.sx),
        ("dy", camera.sensor.dy_mm),
        ("sx", 1.0),
        ("k", p.kappa1),
        ("f", p.f),
    ] {
        out += &format!("\t\t<{tag}>\n\t\t\t<value>{v:e}</value>\n\t\t</{tag}>\n");
    }
    out += "\t</parameters>\n</calibration>\n";
    Ok(out)
}

/// Reads SwisTrack's calibration XML. The image size is not in the file.
pub fn from_swistrack_xml(
    text: &str,
    path: &Path,
    width_px: u32,
    height_px: u32,
) -> Result<TsaiCamera, CalibrationFileError> {
    let invalid = |reason: String| CalibrationFileError::Invalid {
        path: path.to_path_buf(),
        reason,
    };
    let doc = roxmltree::Document::parse(text).map_err(|e| invalid(e.to_string()))?;
    let root = doc.root_element();
    if root.tag_name().name() != "calibration" {
        return Err(invalid(format!(
            "the root element is <{}>, not <calibration>",
            root.tag_name().name()
        )));
    }
    let params = root
        .children()
        .find(|n| n.has_tag_name("parameters"))
        .ok_or_else(|| invalid("no <parameters>".into()))?;
    let group = |name: &str| {
        params
            .children()
            .find(|n| n.has_tag_name(name))
            .ok_or_else(|| invalid(format!("no <{name}> in <parameters>")))
    };
    let number = |node: roxmltree::Node, what: &str| -> Result<f64, CalibrationFileError> {
        let text = node.text().unwrap_or("").trim();
        text.parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| invalid(format!("{what}: '{text}' is not a number")))
    };
    let child =
        |parent: roxmltree::Node, name: &str, what: &str| -> Result<f64, CalibrationFileError> {
            let node = parent
                .children()
                .find(|n| n.has_tag_name(name))
                .ok_or_else(|| invalid(format!("no <{name}> in <{what}>")))?;
            number(node, &format!("{what}/{name}"))
        };
    let r_node = group("R")?;
    let mut r = nalgebra::Matrix3::zeros();
    for i in 0..3 {
        for j in 0..3 {
            let tag = format!("{}{}", (b'a' + i as u8) as char, (b'a' + j as u8) as char);
            r[(i, j)] = child(r_node, &tag, "R")?;
        }
    }
    let t = group("T")?;
    let c = group("C")?;
    let scalar =
        |name: &str| -> Result<f64, CalibrationFileError> { child(group(name)?, "value", name) };
    let (rx, ry, rz) = TsaiParameters::angles_of(&r);
    let params = TsaiParameters {
        rx,
        ry,
        rz,
        tx: child(t, "Tx", "T")?,
        ty: child(t, "Ty", "T")?,
        tz: child(t, "Tz", "T")?,
        f: scalar("f")?,
        kappa1: scalar("k")?,
        cx: child(c, "Cx", "C")?,
        cy: child(c, "Cy", "C")?,
        sx: scalar("sx")?,
        kappa2: 0.0,
    };
    let back = params.rotation();
    let worst = (back - r).abs().max();
    if worst > 1e-6 {
        return Err(invalid(format!(
            "R is not a rotation matrix (differs from the nearest one by {worst:e})"
        )));
    }
    let (dx, dy) = (scalar("dx")?, scalar("dy")?);
    if !(dx > 0.0 && dy > 0.0 && params.f > 0.0 && params.sx > 0.0) {
        return Err(invalid("dx, dy, f and sx must be positive".into()));
    }
    Ok(TsaiCamera {
        sensor: SensorConstants::square(dx, width_px, height_px).with_dy(dy),
        params,
    })
}

impl SensorConstants {
    /// The same constants with another y spacing.
    pub fn with_dy(mut self, dy_mm: f64) -> Self {
        self.dy_mm = dy_mm;
        self
    }
}
