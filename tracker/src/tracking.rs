//! The tracker: the cameras of a capture manifest, frame by frame,
//! from video to identified robots.
//!
//! Each frame, every camera is read and its LEDs detected, paired and
//! mapped in its own thread (decoding is the expensive part of a file),
//! then the particles are merged and given identities. A camera whose
//! stream ends or fails is reported and dropped; the others go on.

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use calib::tsai::TsaiCamera;
use lab::{CaptureManifest, CaptureManifestError};

use crate::detect::{detect_blobs, DetectorConfig};
use crate::identity::{IdentityConfig, IdentityTracker, TrackedRobot};
use crate::image::{BgrImage, Mask, Roi};
use crate::input::{FrameSource, InputError};
use crate::merge::{merge_cameras, Detection};
use crate::pair::{pair_leds, LedPair};
use crate::world::{particles_in_world, Particle};

/// What the tracker cannot start with, named.
#[derive(Debug, thiserror::Error)]
pub enum TrackError {
    /// The manifest or a calibration cannot be read.
    #[error(transparent)]
    Session(#[from] CaptureManifestError),
    /// A camera's input cannot be opened.
    #[error(transparent)]
    Input(#[from] InputError),
    /// A calibration made for another image size than the camera delivers.
    #[error("camera {camera}: the calibration is for {calibration_size:?} pixel images, the input '{input}' delivers {video_size:?}: a calibration of another camera, or of another resolution")]
    ImageSize {
        /// The camera.
        camera: String,
        /// Its input.
        input: String,
        /// Width and height of the calibration.
        calibration_size: (u32, u32),
        /// Width and height of the input's frames.
        video_size: (u32, u32),
    },
    /// A mask image that cannot be used.
    #[error("camera {camera}: mask {path}: {reason}")]
    Mask {
        /// The camera.
        camera: String,
        /// The mask file.
        path: PathBuf,
        /// Why.
        reason: String,
    },
}

/// Settings beyond the manifest.
#[derive(Debug, Clone)]
pub struct TrackingOptions {
    /// Identities: gates, births, ends and the robots' ids.
    pub identity: IdentityConfig,
    /// Particles of different cameras nearer than this are one robot, metres.
    pub merge_distance_m: f64,
    /// Only particles on the floor [0, length] x [0, width] (reflections on
    /// the walls map beyond it); `None`: anywhere.
    pub floor_m: Option<(f64, f64)>,
    /// The LED spacing when the manifest states none, metres.
    pub default_led_spacing_m: f64,
    /// Keep each frame's pixels in the output (for annotated video).
    pub keep_images: bool,
    /// Cameras without a calibration file still give image positions (for
    /// the rose pattern, which calibrates them); they give no world
    /// particles.
    pub calibrations_optional: bool,
}

impl Default for TrackingOptions {
    fn default() -> Self {
        TrackingOptions {
            identity: IdentityConfig::default(),
            merge_distance_m: 0.13,
            floor_m: None,
            default_led_spacing_m: 0.05,
            keep_images: false,
            calibrations_optional: false,
        }
    }
}

/// One camera of a running session.
pub struct CameraState {
    /// Its name.
    pub name: String,
    /// Its input as given.
    pub input: String,
    /// Its calibration (`None` in an image-only session without one).
    pub camera: Option<TsaiCamera>,
    /// Its image size, pixels.
    pub size: (u32, u32),
    source: Option<FrameSource>,
    detector: DetectorConfig,
    max_separation_px: f64,
    /// Why it was dropped, if it was.
    pub dropped: Option<String>,
}

/// One camera's part of a frame.
#[derive(Debug, Clone, Default)]
pub struct CameraFrame {
    /// Its LED pairs on the floor (image coordinates), in the order of
    /// `particles`.
    pub pairs: Vec<LedPair>,
    /// Every LED pair, before any calibration (what `--image-only` writes).
    pub image_pairs: Vec<LedPair>,
    /// Their world particles, in the same order.
    pub particles: Vec<Particle>,
    /// Time to decode the frame.
    pub decode: Duration,
    /// Time to detect, pair and map.
    pub detect: Duration,
    /// The frame itself (packed BGR), kept when the session keeps images
    /// (for annotated video).
    pub image: Option<Vec<u8>>,
}

/// Everything one frame gave.
#[derive(Debug, Clone)]
pub struct FrameOutput {
    /// Frame number (from 0).
    pub frame: u64,
    /// Its time, seconds (frame / frame rate).
    pub t: f64,
    /// Per camera (of the session's list; empty for dropped ones).
    pub cameras: Vec<CameraFrame>,
    /// Merged detections.
    pub detections: Vec<Detection>,
    /// The identified robots.
    pub robots: Vec<TrackedRobot>,
    /// Cameras dropped in this frame: name and why.
    pub dropped: Vec<(String, String)>,
    /// When every camera's frame had arrived.
    pub arrived: Instant,
}

/// A session's cameras and identities.
pub struct Tracker {
    /// The manifest.
    pub manifest: CaptureManifest,
    /// The cameras.
    pub cameras: Vec<CameraState>,
    identity: IdentityTracker,
    options: TrackingOptions,
    frame: u64,
}

/// The red-green pairing limit of a camera without a calibration, pixels:
/// twice the LEDs' distance in the lab's cameras.
const UNCALIBRATED_MAX_SEPARATION_PX: f64 = 26.0;

/// Detection, pairing and mapping of one camera's frame.
fn camera_frame(
    k: usize,
    camera: Option<&TsaiCamera>,
    detector: &DetectorConfig,
    max_separation_px: f64,
    marker_height_m: f64,
    floor: Option<(f64, f64)>,
    image: &BgrImage,
) -> CameraFrame {
    let started = Instant::now();
    let blobs = detect_blobs(image, detector);
    let (image_pairs, _) = pair_leds(&blobs, max_separation_px);
    let mut pairs = Vec::new();
    let mut particles = Vec::new();
    if let Some(camera) = camera {
        // Mapped one by one, so that a pair and its particle stay together
        // (a pair that does not map onto the plane has none).
        for pair in &image_pairs {
            if let Some(p) =
                particles_in_world(k, camera, marker_height_m, std::slice::from_ref(pair)).pop()
            {
                if floor.is_none_or(|(l, w)| (0.0..=l).contains(&p.x) && (0.0..=w).contains(&p.y)) {
                    pairs.push(*pair);
                    particles.push(p);
                }
            }
        }
    }
    CameraFrame {
        pairs,
        image_pairs,
        particles,
        decode: Duration::ZERO,
        detect: started.elapsed(),
        image: None,
    }
}

fn load_mask(camera: &str, path: &Path, size: (u32, u32)) -> Result<Mask, TrackError> {
    use opencv::prelude::*;
    let bad = |reason: String| TrackError::Mask {
        camera: camera.into(),
        path: path.into(),
        reason,
    };
    let image = opencv::imgcodecs::imread(
        path.to_str().unwrap_or_default(),
        opencv::imgcodecs::IMREAD_GRAYSCALE,
    )
    .map_err(|e| bad(e.to_string()))?;
    if image.empty() {
        return Err(bad("cannot be read as an image".into()));
    }
    let (w, h) = (image.cols() as u32, image.rows() as u32);
    if (w, h) != size {
        return Err(bad(format!(
            "{w}x{h} pixels, the camera's images are {}x{}",
            size.0, size.1
        )));
    }
    let mut data = Vec::with_capacity((w * h) as usize);
    for y in 0..h as i32 {
        let row = image.at_row::<u8>(y).map_err(|e| bad(e.to_string()))?;
        data.extend_from_slice(row);
    }
    Ok(Mask {
        width: w as usize,
        height: h as usize,
        data,
    })
}

impl Tracker {
    /// Opens every camera of the manifest at `manifest_path`.
    pub fn open(manifest_path: &Path, options: TrackingOptions) -> Result<Self, TrackError> {
        Self::open_with(manifest_path, options, true)
    }

    /// The manifest's cameras without opening their inputs, for frames that
    /// arrive in memory ([`Tracker::process_images`]): a live
    /// capture of one's own, or rendered frames. Every camera needs its
    /// calibration (its image size comes from it).
    pub fn for_images(manifest_path: &Path, options: TrackingOptions) -> Result<Self, TrackError> {
        Self::open_with(
            manifest_path,
            TrackingOptions {
                calibrations_optional: false,
                ..options
            },
            false,
        )
    }

    fn open_with(
        manifest_path: &Path,
        options: TrackingOptions,
        open_inputs: bool,
    ) -> Result<Self, TrackError> {
        let manifest = CaptureManifest::read(manifest_path)?;
        let base = manifest_path.parent().unwrap_or(Path::new(""));
        let spacing = manifest
            .led_spacing_m
            .unwrap_or(options.default_led_spacing_m);
        let mut cameras = Vec::new();
        for c in &manifest.camera {
            let source = if open_inputs {
                Some(FrameSource::open(&c.name, &c.input, base)?)
            } else {
                None
            };
            let video_size = source.as_ref().map_or((0, 0), FrameSource::size);
            let calibration_missing = !base.join(&c.calibration).exists();
            let camera = if options.calibrations_optional && calibration_missing {
                None
            } else {
                Some(manifest.load_calibration(
                    manifest_path,
                    c,
                    (video_size != (0, 0)).then_some(video_size),
                )?)
            };
            let size = match camera {
                Some(camera) => {
                    let calibration_size = (camera.sensor.width_px, camera.sensor.height_px);
                    if video_size != (0, 0) && video_size != calibration_size {
                        return Err(TrackError::ImageSize {
                            camera: c.name.clone(),
                            input: c.input.clone(),
                            calibration_size,
                            video_size,
                        });
                    }
                    calibration_size
                }
                None => video_size,
            };
            let mut detector = DetectorConfig::default();
            if let Some(t) = c.threshold {
                detector.threshold = t.clamp(1.0, 254.0) as u8;
            }
            detector.roi = c.roi.map(|[x, y, width, height]| Roi {
                x: x as usize,
                y: y as usize,
                width: width as usize,
                height: height as usize,
            });
            if let Some(mask) = &c.mask {
                detector.mask = Some(load_mask(&c.name, &base.join(mask), size)?);
            }
            // The LEDs' image distance at the image centre, from the lens's
            // scale there; pairs up to twice that (tilt, distortion) are
            // taken. Uncalibrated: the lab's cameras' (about 13 px).
            let max_separation_px = match camera {
                Some(camera) => {
                    let p = camera.params;
                    let distance = (p.lens_height() - manifest.marker_height_m).max(0.1);
                    2.0 * spacing * p.f / (camera.sensor.dpx() * distance)
                }
                None => UNCALIBRATED_MAX_SEPARATION_PX,
            };
            cameras.push(CameraState {
                name: c.name.clone(),
                input: c.input.clone(),
                camera,
                size,
                source,
                detector,
                max_separation_px: max_separation_px.max(4.0),
                dropped: None,
            });
        }
        let identity = IdentityTracker::new(options.identity.clone());
        Ok(Tracker {
            manifest,
            cameras,
            identity,
            options,
            frame: 0,
        })
    }

    /// The next frame of every camera still running; `None` when none is.
    pub fn next_frame(&mut self) -> Option<FrameOutput> {
        let marker = self.manifest.marker_height_m;
        let floor = self.options.floor_m;
        let keep = self.options.keep_images;
        let results: Vec<Option<Result<CameraFrame, String>>> = std::thread::scope(|scope| {
            let handles: Vec<_> = self
                .cameras
                .iter_mut()
                .enumerate()
                .map(|(k, cam)| {
                    scope.spawn(move || {
                        let source = cam.source.as_mut()?;
                        let started = Instant::now();
                        let image = match source.next_frame() {
                            Ok(Some(image)) => image,
                            Ok(None) => {
                                return Some(Err(format!(
                                    "its input ended after {} frames",
                                    source.frames_read()
                                )))
                            }
                            Err(e) => return Some(Err(e.to_string())),
                        };
                        let decode = started.elapsed();
                        let mut frame = camera_frame(
                            k,
                            cam.camera.as_ref(),
                            &cam.detector,
                            cam.max_separation_px,
                            marker,
                            floor,
                            &image,
                        );
                        frame.decode = decode;
                        if keep {
                            frame.image = Some(
                                (0..image.height)
                                    .flat_map(|y| image.row(y).iter().copied())
                                    .collect(),
                            );
                        }
                        Some(Ok(frame))
                    })
                })
                .collect();
            handles
                .into_iter()
                .map(|h| h.join().expect("a camera thread does not panic"))
                .collect()
        });
        self.combine(results)
    }

    /// One frame from images already in memory (as a live camera delivers
    /// them), one per camera in the session's order; `None` for a camera
    /// without a frame. Detection runs in parallel, one thread per camera.
    pub fn process_images(&mut self, images: &[Option<BgrImage<'_>>]) -> FrameOutput {
        let marker = self.manifest.marker_height_m;
        let floor = self.options.floor_m;
        // Only what detection needs crosses into the threads (an OpenCV
        // capture is not to be shared).
        let setups: Vec<(Option<&TsaiCamera>, &DetectorConfig, f64)> = self
            .cameras
            .iter()
            .map(|c| (c.camera.as_ref(), &c.detector, c.max_separation_px))
            .collect();
        let results: Vec<Option<Result<CameraFrame, String>>> = std::thread::scope(|scope| {
            let handles: Vec<_> = setups
                .iter()
                .zip(images)
                .enumerate()
                .map(|(k, (&(camera, detector, max_separation_px), image))| {
                    scope.spawn(move || {
                        let image = image.as_ref()?;
                        Some(Ok(camera_frame(
                            k,
                            camera,
                            detector,
                            max_separation_px,
                            marker,
                            floor,
                            image,
                        )))
                    })
                })
                .collect();
            handles
                .into_iter()
                .map(|h| h.join().expect("a camera thread does not panic"))
                .collect()
        });
        self.combine(results).expect("images given")
    }

    /// Merges the cameras' particles of one frame and identifies the robots.
    fn combine(
        &mut self,
        results: Vec<Option<Result<CameraFrame, String>>>,
    ) -> Option<FrameOutput> {
        let arrived = Instant::now();
        let mut dropped = Vec::new();
        let mut cameras = Vec::new();
        let mut any_frame = false;
        for (k, r) in results.into_iter().enumerate() {
            match r {
                Some(Ok(frame)) => {
                    any_frame = true;
                    cameras.push(frame)
                }
                Some(Err(why)) => {
                    let cam = &mut self.cameras[k];
                    cam.source = None;
                    cam.dropped = Some(why.clone());
                    dropped.push((cam.name.clone(), why));
                    cameras.push(CameraFrame::default());
                }
                None => cameras.push(CameraFrame::default()),
            }
        }
        if self.cameras.iter().all(|c| c.source.is_none()) && !any_frame {
            return None;
        }
        let particles: Vec<Particle> = cameras
            .iter()
            .flat_map(|c| c.particles.iter().copied())
            .collect();
        let detections = merge_cameras(&particles, self.options.merge_distance_m);
        let t = self.frame as f64 / self.manifest.frame_rate_hz;
        let robots = self.identity.update(t, &detections);
        let out = FrameOutput {
            frame: self.frame,
            t,
            cameras,
            detections,
            robots,
            dropped,
            arrived,
        };
        self.frame += 1;
        Some(out)
    }
}
