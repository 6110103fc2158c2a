//! The capture manifest `plumelab.session/1` (the file keeps its historic
//! name `session.toml` and format tag): the lab's cameras,
//! their calibrations and their inputs. Read by the tracker and the
//! experiment session, written by the synthetic lab and the demo; this
//! module is the only one that reads or writes the file.
//!
//! ```toml
//! format = "plumelab.session/1"
//! frame_rate_hz = 10          # frame n of every camera is at t = n / frame_rate_hz
//! marker_height_m = 0.10      # LED height above the floor
//! led_spacing_m = 0.05        # optional: expected red-green distance
//! [[camera]]
//! name = "cam1"
//! calibration = "cam1.toml"   # plumelab.tsai/1 or SwisTrack XML, relative to this file
//! input = "cam1.mkv"          # video file | "frames/%06d.png" | "v4l2:/dev/video0" | "gst:<pipeline>"
//! ```
//! Optional per camera: `threshold`, `min_area_px`, `max_area_px`,
//! `min_compactness`, `roi = [x, y, w, h]`, `mask` (an image; black =
//! ignore).
//!
//! [`CaptureManifest::save`] writes a manifest back in the same format
//! with a backup of the file it replaces (the setup page's "save"); the
//! file's comments are not kept (TOML is read into the fields above and
//! written from them).

use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use calib::tsai::TsaiCamera;
use calib::tsai::{from_swistrack_xml, CalibrationFile, CalibrationFileError};

/// Format tag of the capture manifest.
pub const CAPTURE_MANIFEST_FORMAT: &str = "plumelab.session/1";

/// A capture manifest.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CaptureManifest {
    /// Must be [`CAPTURE_MANIFEST_FORMAT`].
    pub format: String,
    /// Camera frames per second; frame n of every camera is at n / rate.
    pub frame_rate_hz: f64,
    /// LED height above the floor: image-to-world maps onto this plane.
    pub marker_height_m: f64,
    /// Expected red-green LED distance, metres, for pairing limits.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub led_spacing_m: Option<f64>,
    /// The cameras.
    pub camera: Vec<CaptureCamera>,
}

/// One camera of a capture manifest.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CaptureCamera {
    /// Its name.
    pub name: String,
    /// Its calibration (`plumelab.tsai/1` TOML or SwisTrack XML), relative
    /// to the manifest.
    pub calibration: PathBuf,
    /// Its frames: a video file, an image sequence (`frames/%06d.png`),
    /// `v4l2:/dev/videoN` or `gst:<pipeline>`.
    pub input: String,
    /// Colour threshold of the LED detection.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub threshold: Option<f64>,
    /// Blobs of fewer pixels are noise [default: the tracker's].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min_area_px: Option<u32>,
    /// Blobs of more pixels are not an LED [default: the tracker's].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_area_px: Option<u32>,
    /// Blobs less compact than this (sqrt of the minor over the major
    /// second moment; 1 = round) are streaks [default: the tracker's].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min_compactness: Option<f64>,
    /// Region of interest, pixels: x, y, width, height.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub roi: Option<[u32; 4]>,
    /// A mask image, relative to the manifest: black pixels are ignored.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mask: Option<PathBuf>,
}

/// Copies the file at `path` to the first free of `NAME.bak`,
/// `NAME.1.bak`, `NAME.2.bak`, ... beside it and returns the copy's path;
/// `None` when there is no file at `path`. For the manifest and the mask
/// images a save replaces.
pub fn back_up(path: &Path) -> Result<Option<PathBuf>, CaptureManifestError> {
    if !path.is_file() {
        return Ok(None);
    }
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let backup = (0..)
        .map(|n| match n {
            0 => path.with_file_name(format!("{name}.bak")),
            n => path.with_file_name(format!("{name}.{n}.bak")),
        })
        .find(|p| !p.exists())
        .expect("a free backup name");
    std::fs::copy(path, &backup).map_err(|source| CaptureManifestError::Write {
        path: backup.clone(),
        source,
    })?;
    Ok(Some(backup))
}

/// A capture manifest that cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum CaptureManifestError {
    /// The manifest cannot be read.
    #[error("cannot read {path}: {source}")]
    Read {
        /// The file.
        path: PathBuf,
        /// The operating system's error.
        source: std::io::Error,
    },
    /// The manifest is not a valid capture manifest.
    #[error("{path}: {reason}")]
    Invalid {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        reason: String,
    },
    /// The manifest cannot be written.
    #[error("cannot write {path}: {source}")]
    Write {
        /// The file.
        path: PathBuf,
        /// The operating system's error.
        source: std::io::Error,
    },
    /// A camera's calibration cannot be loaded.
    #[error("camera {camera}: {source}")]
    Calibration {
        /// The camera's name.
        camera: String,
        /// Why.
        source: CalibrationFileError,
    },
}

impl CaptureManifest {
    /// Reads and checks a manifest.
    pub fn read(path: &Path) -> Result<Self, CaptureManifestError> {
        let text = std::fs::read_to_string(path).map_err(|source| CaptureManifestError::Read {
            path: path.to_path_buf(),
            source,
        })?;
        Self::parse(&text, path)
    }

    /// Writes the manifest to `path` (TOML, the fields in the order above).
    pub fn write(&self, path: &Path) -> Result<(), CaptureManifestError> {
        let text = toml::to_string_pretty(self).expect("a capture manifest is TOML");
        std::fs::write(path, text).map_err(|source| CaptureManifestError::Write {
            path: path.to_path_buf(),
            source,
        })
    }

    /// Replaces the manifest at `path` with this one (written as
    /// [`CaptureManifest::write`] does: the old file's comments are lost),
    /// keeping the old file as a backup: `NAME.bak` beside it, or when
    /// that exists already `NAME.1.bak`, `NAME.2.bak`, ... (a backup is
    /// never overwritten, so `NAME.bak` is always the first manifest).
    /// Returns the backup's path (`None` when there was no file to keep).
    /// Checked as [`CaptureManifest::read`] checks before anything is
    /// written; the new file is written beside and renamed over the old, so
    /// a failed write leaves the old manifest in place.
    pub fn save(&self, path: &Path) -> Result<Option<PathBuf>, CaptureManifestError> {
        let text = toml::to_string_pretty(self).expect("a capture manifest is TOML");
        Self::parse(&text, path)?;
        let backup = back_up(path)?;
        let written = |source| CaptureManifestError::Write {
            path: path.to_path_buf(),
            source,
        };
        let mut partial = path.as_os_str().to_owned();
        partial.push(".partial");
        let partial = PathBuf::from(partial);
        std::fs::write(&partial, text).map_err(written)?;
        std::fs::rename(&partial, path).map_err(written)?;
        Ok(backup)
    }

    /// The same cameras, each calibrated by `calibrations/NAME.toml` (the
    /// folder `calib rose` writes), with every file path (input, mask) made
    /// absolute so that the copy can be written anywhere; `dir` is the
    /// folder this manifest's relative paths are relative to (its own
    /// folder). Device inputs (`v4l2:`, `gst:`) are kept as they are.
    pub fn recalibrated(&self, dir: &Path, calibrations: &Path) -> std::io::Result<Self> {
        let mut manifest = self.clone();
        for c in &mut manifest.camera {
            c.calibration = std::path::absolute(calibrations.join(format!("{}.toml", c.name)))?;
            if !(c.input.starts_with("v4l2:") || c.input.starts_with("gst:")) {
                c.input = std::path::absolute(dir.join(&c.input))?
                    .to_string_lossy()
                    .into_owned();
            }
            if let Some(mask) = &c.mask {
                c.mask = Some(std::path::absolute(dir.join(mask))?);
            }
        }
        Ok(manifest)
    }

    /// Parses and checks manifest text; `path` names it in errors.
    pub fn parse(text: &str, path: &Path) -> Result<Self, CaptureManifestError> {
        let invalid = |reason: String| CaptureManifestError::Invalid {
            path: path.to_path_buf(),
            reason,
        };
        let m: CaptureManifest = toml::from_str(text).map_err(|e| invalid(e.to_string()))?;
        if m.format != CAPTURE_MANIFEST_FORMAT {
            return Err(invalid(format!(
                "format '{}' is not {CAPTURE_MANIFEST_FORMAT} (a newer plumelab, or not a capture manifest)",
                m.format
            )));
        }
        if !(m.frame_rate_hz.is_finite() && m.frame_rate_hz > 0.0) {
            return Err(invalid(format!(
                "frame_rate_hz = {} must be positive",
                m.frame_rate_hz
            )));
        }
        if !(m.marker_height_m.is_finite() && m.marker_height_m >= 0.0) {
            return Err(invalid(format!(
                "marker_height_m = {} must be zero or positive",
                m.marker_height_m
            )));
        }
        if let Some(s) = m.led_spacing_m {
            if !(s.is_finite() && s > 0.0) {
                return Err(invalid(format!("led_spacing_m = {s} must be positive")));
            }
        }
        if m.camera.is_empty() {
            return Err(invalid("no [[camera]]".into()));
        }
        let mut names = std::collections::BTreeSet::new();
        for c in &m.camera {
            if c.name.is_empty() || !names.insert(c.name.as_str()) {
                return Err(invalid(format!(
                    "camera name '{}' is empty or used twice",
                    c.name
                )));
            }
            if let Some(t) = c.min_compactness {
                if !(0.0..=1.0).contains(&t) {
                    return Err(invalid(format!(
                        "camera {}: min_compactness = {t} must be from 0 to 1",
                        c.name
                    )));
                }
            }
            if let (Some(min), Some(max)) = (c.min_area_px, c.max_area_px) {
                if min > max {
                    return Err(invalid(format!(
                        "camera {}: min_area_px = {min} is above max_area_px = {max}",
                        c.name
                    )));
                }
            }
            if let Some([_, _, w, h]) = c.roi {
                if w == 0 || h == 0 {
                    return Err(invalid(format!(
                        "camera {}: roi has zero width or height",
                        c.name
                    )));
                }
            }
        }
        Ok(m)
    }

    /// Loads camera `camera`'s calibration, the path taken relative to the
    /// manifest at `manifest_path`. SwisTrack's XML holds no image size:
    /// `image_size` gives it (the tracker reads it from the video); without,
    /// an XML calibration is refused.
    pub fn load_calibration(
        &self,
        manifest_path: &Path,
        camera: &CaptureCamera,
        image_size: Option<(u32, u32)>,
    ) -> Result<TsaiCamera, CaptureManifestError> {
        let path = manifest_path
            .parent()
            .unwrap_or(Path::new(""))
            .join(&camera.calibration);
        let failed = |source| CaptureManifestError::Calibration {
            camera: camera.name.clone(),
            source,
        };
        let text = std::fs::read_to_string(&path).map_err(|source| {
            failed(CalibrationFileError::Read {
                path: path.clone(),
                source,
            })
        })?;
        if text.trim_start().starts_with('<') {
            let Some((w, h)) = image_size else {
                return Err(failed(CalibrationFileError::Invalid {
                    path,
                    reason: "a SwisTrack calibration holds no image size; here a plumelab.tsai/1 calibration is needed (convert it with `plumelab calib import-swistrack --image-size WxH`)".into(),
                }));
            };
            from_swistrack_xml(&text, &path, w, h).map_err(failed)
        } else {
            Ok(CalibrationFile::parse(&text, &path)
                .map_err(failed)?
                .camera())
        }
    }
}
