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
//! input = "cam1.mkv"          # video file | "frames/%06d.png" | "v4l2:/dev/video0" | "gst:<pipeline>" | "swistrack://HOST:PORT"
//! ```
//! Optional per camera: `threshold`, `min_area_px`, `max_area_px`,
//! `min_compactness`, `roi = [x, y, w, h]`, `mask` (an image; black =
//! ignore).
//!
//! [`CaptureManifest::save`] writes a manifest back in the same format
//! with a backup of the file it replaces (the setup page's "save"); the
//! file's comments are not kept (TOML is read into the fields above and
//! written from them).
//!
//! A camera may be a running SwisTrack instance: `input =
//! "swistrack://HOST:PORT"` (its TCP server, port 3000 by default in
//! SwisTrack) gives the particles of its NMEA stream instead of frames
//! (`tracker/PROTOCOL.md`, "SwisTrack instances as inputs"). By default
//! they are taken in the instance's own world coordinates (its own
//! calibration, which must be in the arena frame), and such a camera needs
//! no `calibration`; its optional table:
//! ```toml
//! [[camera]]
//! name = "cam5"
//! input = "swistrack://192.168.1.15:3000"
//! calibration = "cam5.toml"   # only for positions = "image"
//! [camera.swistrack]
//! positions = "image"         # "world" (default): its world coordinates; "image": its image positions through `calibration`
//! frames = "arrival"          # "step" (default): $FRAMENUMBER is the frame; "arrival": the frame period it arrived in
//! stall_frames = 20           # dropped after this many frame periods without a step (default 20)
//! world_unit_m = 0.001        # metres per world unit of its calibration (default 1)
//! ```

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
    /// to the manifest; empty (left out) only for a SwisTrack instance
    /// giving world positions.
    #[serde(default, skip_serializing_if = "is_empty_path")]
    pub calibration: PathBuf,
    /// Its frames: a video file, an image sequence (`frames/%06d.png`),
    /// `v4l2:/dev/videoN`, `gst:<pipeline>`, or a SwisTrack instance's
    /// particles, `swistrack://HOST:PORT`.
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
    /// How a `swistrack://` input's particles are taken (`None`: the
    /// defaults); only for such an input.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub swistrack: Option<SwisTrackInput>,
}

fn is_empty_path(path: &Path) -> bool {
    path.as_os_str().is_empty()
}

/// The scheme of an input that is a SwisTrack instance's NMEA stream.
pub const SWISTRACK_SCHEME: &str = "swistrack://";

/// The `HOST:PORT` of a `swistrack://HOST:PORT` input; `None` for other
/// inputs.
pub fn swistrack_address(input: &str) -> Option<&str> {
    input.strip_prefix(SWISTRACK_SCHEME)
}

/// How a SwisTrack instance's particles are taken (`[camera.swistrack]`).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SwisTrackInput {
    /// Which of a particle's positions is used.
    #[serde(default)]
    pub positions: SwisTrackPositions,
    /// Which frame a step belongs to.
    #[serde(default)]
    pub frames: SwisTrackFrames,
    /// Frame periods without a step after which the instance is dropped
    /// (`None`: [`DEFAULT_STALL_FRAMES`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stall_frames: Option<u32>,
    /// Metres per world unit of the instance's calibration (`None`: 1,
    /// metres; 0.001 for millimetres).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub world_unit_m: Option<f64>,
}

/// Frame periods without a step before a SwisTrack instance is dropped,
/// unless its `stall_frames` says otherwise: two seconds at the lab's
/// 10 Hz, well beyond a network's or SwisTrack's own hiccups.
pub const DEFAULT_STALL_FRAMES: u32 = 20;

/// Which of a SwisTrack particle's positions is used.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SwisTrackPositions {
    /// Its world position, by the instance's own calibration, taken as
    /// being in the arena frame.
    #[default]
    World,
    /// Its image position, mapped through the camera's `calibration`.
    Image,
}

/// How a SwisTrack instance's steps meet the other cameras' frames.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SwisTrackFrames {
    /// A step's `$FRAMENUMBER` is its frame (the instance counts the same
    /// trigger pulses from the same enable).
    #[default]
    Step,
    /// A step belongs to the frame period it arrived in, counted from the
    /// session's start (an instance with a count of its own).
    Arrival,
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
    /// folder). Device inputs (`v4l2:`, `gst:`, `swistrack://`) are kept as
    /// they are, and so is a SwisTrack instance giving world positions
    /// (it needs no calibration).
    pub fn recalibrated(&self, dir: &Path, calibrations: &Path) -> std::io::Result<Self> {
        let mut manifest = self.clone();
        for c in &mut manifest.camera {
            let swistrack = swistrack_address(&c.input).is_some();
            let positions = c.swistrack.unwrap_or_default().positions;
            if !(swistrack && positions == SwisTrackPositions::World) {
                c.calibration = std::path::absolute(calibrations.join(format!("{}.toml", c.name)))?;
            }
            if !(c.input.starts_with("v4l2:") || c.input.starts_with("gst:") || swistrack) {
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
            check_swistrack(c).map_err(|reason| invalid(format!("camera {}: {reason}", c.name)))?;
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

/// A camera's input against its calibration and its `[camera.swistrack]`.
fn check_swistrack(c: &CaptureCamera) -> Result<(), String> {
    let Some(address) = swistrack_address(&c.input) else {
        if c.swistrack.is_some() {
            return Err(format!(
                "[camera.swistrack] is for a swistrack://HOST:PORT input, the input is '{}'",
                c.input
            ));
        }
        if c.calibration.as_os_str().is_empty() {
            return Err("no calibration".into());
        }
        return Ok(());
    };
    let port_ok = address
        .rsplit_once(':')
        .is_some_and(|(host, port)| !host.is_empty() && port.parse::<u16>().is_ok_and(|p| p > 0));
    if !port_ok {
        return Err(format!(
            "input '{}' is not swistrack://HOST:PORT (a host name or address and a port 1-65535)",
            c.input
        ));
    }
    let options = c.swistrack.unwrap_or_default();
    if options.positions == SwisTrackPositions::Image && c.calibration.as_os_str().is_empty() {
        return Err(
            "[camera.swistrack] positions = \"image\" maps image positions through the camera's calibration: it has none"
                .into(),
        );
    }
    if let Some(unit) = options.world_unit_m {
        if !(unit.is_finite() && unit > 0.0) {
            return Err(format!(
                "[camera.swistrack] world_unit_m = {unit} must be positive"
            ));
        }
    }
    if c.threshold.is_some()
        || c.roi.is_some()
        || c.mask.is_some()
        || c.min_area_px.is_some()
        || c.max_area_px.is_some()
        || c.min_compactness.is_some()
    {
        return Err("threshold, roi, mask and the area and compactness limits are the tracker's LED detection; a SwisTrack instance detects its own (set them in SwisTrack)".into());
    }
    if options.stall_frames == Some(0) {
        return Err("[camera.swistrack] stall_frames = 0: at least one frame period".into());
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn manifest(camera: &str) -> Result<CaptureManifest, CaptureManifestError> {
        let text = format!(
            "format = \"plumelab.session/1\"\nframe_rate_hz = 10\nmarker_height_m = 0.1\n[[camera]]\nname = \"cam5\"\n{camera}"
        );
        CaptureManifest::parse(&text, Path::new("session.toml"))
    }

    #[test]
    fn a_swistrack_instance_needs_no_calibration_for_world_positions() {
        let m = manifest("input = \"swistrack://localhost:3000\"\n").unwrap();
        let c = &m.camera[0];
        assert_eq!(swistrack_address(&c.input), Some("localhost:3000"));
        assert_eq!(
            c.swistrack.unwrap_or_default().positions,
            SwisTrackPositions::World
        );
        assert_eq!(
            c.swistrack.unwrap_or_default().frames,
            SwisTrackFrames::Step
        );
        // Written and read again the same, without a calibration line.
        let text = toml::to_string_pretty(&m).unwrap();
        assert!(!text.contains("calibration"), "{text}");
        assert_eq!(
            CaptureManifest::parse(&text, Path::new("s.toml")).unwrap(),
            m
        );
    }

    #[test]
    fn the_swistrack_table_is_read() {
        let m = manifest(
            "input = \"swistrack://10.0.0.2:3000\"\ncalibration = \"cam5.toml\"\n[camera.swistrack]\npositions = \"image\"\nframes = \"arrival\"\nstall_frames = 5\n",
        )
        .unwrap();
        assert_eq!(
            m.camera[0].swistrack,
            Some(SwisTrackInput {
                positions: SwisTrackPositions::Image,
                frames: SwisTrackFrames::Arrival,
                stall_frames: Some(5),
                world_unit_m: None,
            })
        );
    }

    #[test]
    fn bad_swistrack_cameras_are_named() {
        let cases = [
            (
                "input = \"swistrack://localhost\"\n",
                "not swistrack://HOST:PORT",
            ),
            (
                "input = \"swistrack://:3000\"\n",
                "not swistrack://HOST:PORT",
            ),
            (
                "input = \"swistrack://h:99999\"\n",
                "not swistrack://HOST:PORT",
            ),
            (
                "input = \"swistrack://h:3000\"\n[camera.swistrack]\npositions = \"image\"\n",
                "has none",
            ),
            (
                "input = \"swistrack://h:3000\"\n[camera.swistrack]\nstall_frames = 0\n",
                "stall_frames = 0",
            ),
            (
                "input = \"cam5.mkv\"\ncalibration = \"c.toml\"\n[camera.swistrack]\n",
                "is for a swistrack://",
            ),
            ("input = \"cam5.mkv\"\n", "no calibration"),
            (
                "input = \"swistrack://h:3000\"\nthreshold = 40\n",
                "detects its own",
            ),
        ];
        for (camera, expected) in cases {
            let e = manifest(camera).unwrap_err().to_string();
            assert!(
                e.contains("camera cam5") && e.contains(expected),
                "{camera}: {e}"
            );
        }
    }
}
