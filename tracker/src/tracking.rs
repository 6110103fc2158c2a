//! The tracker: the cameras of a capture manifest, frame by frame,
//! from video to identified robots.
//!
//! Each frame, every camera is read and its LEDs detected, paired and
//! mapped in its own thread (decoding is the expensive part of a file),
//! then the frames of one trigger pulse are paired (`pulse.rs`: by pulse,
//! not by arrival), their particles merged and given identities. A camera
//! whose stream ends or fails is reported and dropped; the others go on.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use calib::tsai::TsaiCamera;
use lab::{CaptureCamera, CaptureManifest, CaptureManifestError, SwisTrackPositions};

use crate::camera_frame::CameraFrame;
use crate::decode::DecodeOptions;
use crate::detect::{detect_blobs, DetectorConfig};
use crate::identity::{IdentityConfig, IdentityTracker, TrackedRobot};
use crate::image::{BgrImage, Mask, Roi};
use crate::input::{FrameSource, InputError};
use crate::merge::{merge_cameras, Detection};
use crate::pair::{pair_leds, pair_leds_known, PairingPrior};
use crate::pulse::{CameraPulses, PairedPulse, PulseError, PulsePairing};
use crate::reflections::{StaticBlobConfig, StaticBlobs};
use crate::swistrack_camera::{SwisTrackCamera, SwisTrackError};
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
    /// A background frame that cannot be used.
    #[error("camera {camera}: background frame {path}: {reason}")]
    Background {
        /// The camera.
        camera: String,
        /// The image file.
        path: PathBuf,
        /// Why.
        reason: String,
    },
    /// A SwisTrack instance that cannot be connected to.
    #[error(transparent)]
    SwisTrack(#[from] SwisTrackError),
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
    /// How each camera learns the blobs that stay put while robots pass
    /// (floor, not robot: `reflections.rs`).
    pub static_blobs: StaticBlobConfig,
    /// Background frames (the floor without robots) by camera name: image
    /// files, relative to the manifest's folder; their blobs are floor from
    /// the first frame.
    pub background_frames: BTreeMap<String, PathBuf>,
    /// How the cameras' videos are decoded (each ahead on its own thread).
    pub decode: DecodeOptions,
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
            static_blobs: StaticBlobConfig::default(),
            background_frames: BTreeMap::new(),
            decode: DecodeOptions::default(),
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
    /// A SwisTrack instance giving particles instead of frames.
    swistrack: Option<SwisTrackCamera>,
    detector: DetectorConfig,
    max_separation_px: f64,
    floor_blobs: StaticBlobs,
    /// Why it was dropped, if it was.
    pub dropped: Option<String>,
}

/// Everything one frame (one trigger pulse) gave.
#[derive(Debug, Clone)]
pub struct FrameOutput {
    /// Frame number: the trigger pulse its cameras' frames were exposed on,
    /// from 0 (a file's frame index).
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
    /// Running cameras without a frame of this pulse (they missed it).
    pub missed: Vec<String>,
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
    pairing: PulsePairing<CameraFrame>,
    /// Cameras dropped since the last frame: name and why.
    dropped: Vec<(String, String)>,
    /// The pulse of [`Tracker::process_images`]'s next frame.
    next_image_pulse: u64,
    /// The manifest's LED spacing, or the options' default.
    led_spacing_m: f64,
}

/// A camera's frame that arrived in memory, with the pulse it was exposed
/// on.
#[derive(Debug, Clone)]
pub struct PulsedImage<'a> {
    /// The camera (its index in the session's order).
    pub camera: usize,
    /// The trigger pulse, counted from the trigger's enable.
    pub pulse: u64,
    /// Its pixels.
    pub image: BgrImage<'a>,
}

/// The red-green pairing limit of a camera without a calibration, pixels:
/// twice the LEDs' distance in the lab's cameras.
const UNCALIBRATED_MAX_SEPARATION_PX: f64 = 26.0;

/// What every camera's frame of one session is paired and mapped with.
#[derive(Clone, Copy)]
struct FrameSetting<'a> {
    marker_height_m: f64,
    led_spacing_m: f64,
    floor: Option<(f64, f64)>,
    frame_rate_hz: f64,
    /// Where the robots are expected (their tracks so far).
    identity: &'a IdentityTracker,
}

/// Detection, pairing and mapping of one camera's frame of `pulse`: a
/// calibrated camera's LEDs paired by what is known (the LED spacing on
/// the plane, the robots' predicted markers, its floor spots), an
/// uncalibrated one's by image distance alone.
#[allow(clippy::too_many_arguments)]
fn camera_frame(
    k: usize,
    camera: Option<&TsaiCamera>,
    detector: &DetectorConfig,
    max_separation_px: f64,
    floor_blobs: &mut StaticBlobs,
    setting: FrameSetting,
    pulse: u64,
    image: &BgrImage,
) -> CameraFrame {
    let started = Instant::now();
    let (marker_height_m, floor) = (setting.marker_height_m, setting.floor);
    let blobs = detect_blobs(image, detector);
    let t = pulse as f64 / setting.frame_rate_hz;
    let on_floor = floor_blobs.observe(t, &blobs);
    let (image_pairs, _) = match camera {
        Some(camera) => {
            let predictions = setting.identity.predict(t);
            let prior = PairingPrior {
                camera,
                marker_height_m,
                led_spacing_m: setting.led_spacing_m,
                predictions: &predictions,
            };
            pair_leds_known(&blobs, &on_floor, &prior)
        }
        None => pair_leds(&blobs, max_separation_px),
    };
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

/// A manifest camera's detector: its threshold, area and compactness
/// limits (the defaults where it names none), ROI and mask (read from its
/// image, relative to `base`, which must be `size` pixels).
pub fn camera_detector(
    camera: &CaptureCamera,
    base: &Path,
    size: (u32, u32),
) -> Result<DetectorConfig, TrackError> {
    let mut detector = DetectorConfig::default();
    if let Some(t) = camera.threshold {
        detector.threshold = t.clamp(1.0, 254.0) as u8;
    }
    detector.min_area = camera.min_area_px.unwrap_or(detector.min_area);
    detector.max_area = camera.max_area_px.unwrap_or(detector.max_area);
    detector.min_compactness = camera.min_compactness.unwrap_or(detector.min_compactness);
    detector.roi = camera.roi.map(|[x, y, width, height]| Roi {
        x: x as usize,
        y: y as usize,
        width: width as usize,
        height: height as usize,
    });
    if let Some(mask) = &camera.mask {
        detector.mask = Some(load_mask(&camera.name, &base.join(mask), size)?);
    }
    Ok(detector)
}

/// The session's setting of every camera's frames.
fn frame_setting<'a>(
    manifest: &CaptureManifest,
    options: &TrackingOptions,
    led_spacing_m: f64,
    identity: &'a IdentityTracker,
) -> FrameSetting<'a> {
    FrameSetting {
        marker_height_m: manifest.marker_height_m,
        led_spacing_m,
        floor: options.floor_m,
        frame_rate_hz: manifest.frame_rate_hz,
        identity,
    }
}

/// The blobs of camera `camera`'s background frame at `path` (the floor
/// without robots), found as its frames' are.
fn background_blobs(
    camera: &str,
    path: &Path,
    size: (u32, u32),
    detector: &DetectorConfig,
) -> Result<Vec<crate::detect::Blob>, TrackError> {
    use opencv::prelude::*;
    let bad = |reason: String| TrackError::Background {
        camera: camera.into(),
        path: path.into(),
        reason,
    };
    let image = read_camera_image(path, size, opencv::imgcodecs::IMREAD_COLOR).map_err(bad)?;
    let mut data = Vec::with_capacity(3 * (size.0 * size.1) as usize);
    for y in 0..size.1 as i32 {
        let row = image
            .at_row::<opencv::core::Vec3b>(y)
            .map_err(|e| bad(e.to_string()))?;
        data.extend(row.iter().flat_map(|p| p.0));
    }
    let frame =
        BgrImage::new(size.0 as usize, size.1 as usize, &data).map_err(|e| bad(e.to_string()))?;
    Ok(detect_blobs(&frame, detector))
}

/// An image file of a camera's size, read as OpenCV's `flags` say; the
/// error says why it cannot be used.
fn read_camera_image(
    path: &Path,
    size: (u32, u32),
    flags: i32,
) -> Result<opencv::core::Mat, String> {
    use opencv::prelude::*;
    let image = opencv::imgcodecs::imread(path.to_str().unwrap_or_default(), flags)
        .map_err(|e| e.to_string())?;
    if image.empty() {
        return Err("cannot be read as an image".into());
    }
    let (w, h) = (image.cols() as u32, image.rows() as u32);
    if (w, h) != size {
        return Err(format!(
            "{w}x{h} pixels, the camera's images are {}x{}",
            size.0, size.1
        ));
    }
    Ok(image)
}

fn load_mask(camera: &str, path: &Path, size: (u32, u32)) -> Result<Mask, TrackError> {
    use opencv::prelude::*;
    let bad = |reason: String| TrackError::Mask {
        camera: camera.into(),
        path: path.into(),
        reason,
    };
    let image = read_camera_image(path, size, opencv::imgcodecs::IMREAD_GRAYSCALE).map_err(bad)?;
    let (w, h) = size;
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
            let swistrack =
                lab::swistrack_address(&c.input).map(|a| (a, c.swistrack.unwrap_or_default()));
            if swistrack.is_some() && !open_inputs {
                return Err(SwisTrackError::NotInMemory {
                    camera: c.name.clone(),
                    input: c.input.clone(),
                }
                .into());
            }
            let source = if open_inputs && swistrack.is_none() {
                let mut source = FrameSource::open(&c.name, &c.input, base)?;
                source.decode_ahead(options.decode.frames_ahead);
                Some(source)
            } else {
                None
            };
            let video_size = source.as_ref().map_or((0, 0), FrameSource::size);
            let calibration_missing = !base.join(&c.calibration).exists();
            let world_only =
                swistrack.is_some_and(|(_, s)| s.positions == SwisTrackPositions::World);
            let camera = if world_only || (options.calibrations_optional && calibration_missing) {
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
            let detector = camera_detector(c, base, size)?;
            let floor_blobs = match options.background_frames.get(&c.name) {
                Some(path) => StaticBlobs::with_background(
                    options.static_blobs.clone(),
                    &background_blobs(&c.name, &base.join(path), size, &detector)?,
                ),
                None => StaticBlobs::new(options.static_blobs.clone()),
            };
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
            let swistrack = match swistrack {
                Some((address, input)) => Some(SwisTrackCamera::connect(
                    &c.name,
                    address,
                    input,
                    manifest.frame_rate_hz,
                    max_separation_px / 2.0,
                )?),
                None => None,
            };
            cameras.push(CameraState {
                name: c.name.clone(),
                input: c.input.clone(),
                camera,
                size,
                source,
                swistrack,
                detector,
                max_separation_px: max_separation_px.max(4.0),
                floor_blobs,
                dropped: None,
            });
        }
        let identity = IdentityTracker::new(options.identity.clone());
        let pairing = PulsePairing::new(cameras.len());
        Ok(Tracker {
            led_spacing_m: spacing,
            manifest,
            cameras,
            identity,
            options,
            pairing,
            dropped: Vec::new(),
            next_image_pulse: 0,
        })
    }

    /// The next frame of every camera still running, paired by pulse (a
    /// file's frame index is its pulse); `None` when no camera is left.
    pub fn next_frame(&mut self) -> Option<FrameOutput> {
        for (k, cam) in self.cameras.iter().enumerate() {
            if cam.source.is_none() && cam.swistrack.is_none() {
                self.pairing.end(k);
            }
        }
        loop {
            if let Some(paired) = self.pairing.next_paired() {
                return Some(self.combine(paired));
            }
            let setting = frame_setting(
                &self.manifest,
                &self.options,
                self.led_spacing_m,
                &self.identity,
            );
            let keep = self.options.keep_images;
            let pairing = &self.pairing;
            let results: Vec<Option<Result<(u64, CameraFrame), String>>> =
                std::thread::scope(|scope| {
                    let handles: Vec<_> = self
                        .cameras
                        .iter_mut()
                        .enumerate()
                        .map(|(k, cam)| {
                            // A camera with a frame waiting is not read again
                            // until that frame's pulse is paired.
                            let waiting = pairing.has_pending(k);
                            scope.spawn(move || {
                                if waiting {
                                    return None;
                                }
                                if let Some(swistrack) = cam.swistrack.as_mut() {
                                    let camera = cam.camera.as_ref();
                                    return Some(swistrack.next_frame(
                                        k,
                                        camera,
                                        setting.marker_height_m,
                                        setting.floor,
                                    ));
                                }
                                let source = cam.source.as_mut()?;
                                // The input's frame index is its pulse: an
                                // input numbers its frames by count.
                                let pulse = source.frames_read();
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
                                let mut frame = camera_frame(
                                    k,
                                    cam.camera.as_ref(),
                                    &cam.detector,
                                    cam.max_separation_px,
                                    &mut cam.floor_blobs,
                                    setting,
                                    pulse,
                                    &image,
                                );
                                if keep {
                                    frame.image = Some(
                                        (0..image.height)
                                            .flat_map(|y| image.row(y).iter().copied())
                                            .collect(),
                                    );
                                }
                                frame.decode = source.last_decode_time();
                                Some(Ok((pulse, frame)))
                            })
                        })
                        .collect();
                    handles
                        .into_iter()
                        .map(|h| h.join().expect("a camera thread does not panic"))
                        .collect()
                });
            let mut progress = false;
            for (k, r) in results.into_iter().enumerate() {
                match r {
                    Some(Ok((pulse, frame))) => match self.pairing.push(k, pulse, frame) {
                        Ok(()) => progress = true,
                        Err(e) => {
                            self.drop_camera(k, e.to_string());
                            progress = true;
                        }
                    },
                    Some(Err(why)) => {
                        self.drop_camera(k, why);
                        progress = true;
                    }
                    None => {}
                }
            }
            if !progress {
                // No camera is left to read, nothing waits to be paired.
                return None;
            }
        }
    }

    /// Camera `k` stops: reported with the next frame, no longer waited for.
    fn drop_camera(&mut self, k: usize, why: String) {
        let cam = &mut self.cameras[k];
        cam.source = None;
        cam.swistrack = None;
        cam.dropped = Some(why.clone());
        self.dropped.push((cam.name.clone(), why));
        self.pairing.end(k);
    }

    /// Frames that arrived in memory (a live capture of one's own, or
    /// rendered frames), each camera's with the pulse it was exposed on, in
    /// any grouping: a camera's own frames in the order of their pulses.
    /// Detection runs in parallel, one thread per camera taking its frames
    /// in pulse order (its floor spots learn in sequence); the frames wait
    /// to be paired by pulse ([`Tracker::paired_frame`]).
    pub fn receive_images(&mut self, images: &[PulsedImage<'_>]) -> Result<(), PulseError> {
        let cameras = self.cameras.len();
        if let Some(image) = images.iter().find(|i| i.camera >= cameras) {
            return Err(PulseError::UnknownCamera {
                camera: image.camera,
                cameras,
            });
        }
        let setting = frame_setting(
            &self.manifest,
            &self.options,
            self.led_spacing_m,
            &self.identity,
        );
        let mut detected: Vec<Option<CameraFrame>> = vec![None; images.len()];
        std::thread::scope(|scope| {
            let handles: Vec<_> = self
                .cameras
                .iter_mut()
                .enumerate()
                .map(|(k, cam)| {
                    // Only what detection needs crosses into the threads (an
                    // OpenCV capture is not to be shared); a camera's frames
                    // in their order, as its floor spots learn from them.
                    let (camera, detector, max_separation_px, floor_blobs) = (
                        cam.camera.as_ref(),
                        &cam.detector,
                        cam.max_separation_px,
                        &mut cam.floor_blobs,
                    );
                    scope.spawn(move || {
                        images
                            .iter()
                            .enumerate()
                            .filter(|(_, image)| image.camera == k)
                            .map(|(i, image)| {
                                let frame = camera_frame(
                                    k,
                                    camera,
                                    detector,
                                    max_separation_px,
                                    floor_blobs,
                                    setting,
                                    image.pulse,
                                    &image.image,
                                );
                                (i, frame)
                            })
                            .collect::<Vec<_>>()
                    })
                })
                .collect();
            for h in handles {
                for (i, frame) in h.join().expect("a camera thread does not panic") {
                    detected[i] = Some(frame);
                }
            }
        });
        for (image, frame) in images.iter().zip(detected) {
            let frame = frame.expect("every image's camera was detected");
            self.pairing.push(image.camera, image.pulse, frame)?;
        }
        Ok(())
    }

    /// The oldest pulse of the received images every camera has answered
    /// for (a frame of it, or of a later pulse: it missed this one); `None`
    /// while a camera has not.
    pub fn paired_frame(&mut self) -> Option<FrameOutput> {
        let paired = self.pairing.next_paired()?;
        Some(self.combine(paired))
    }

    /// One frame of images already in memory, one per camera in the
    /// session's order, all of the next pulse; `None` for a camera without
    /// a frame of it. (For frames that each carry their own pulse:
    /// [`Tracker::receive_images`].)
    pub fn process_images(&mut self, images: &[Option<BgrImage<'_>>]) -> FrameOutput {
        let pulse = self.next_image_pulse;
        self.next_image_pulse += 1;
        let given: Vec<PulsedImage<'_>> = images
            .iter()
            .enumerate()
            .filter_map(|(camera, image)| {
                image.clone().map(|image| PulsedImage {
                    camera,
                    pulse,
                    image,
                })
            })
            .collect();
        self.receive_images(&given)
            .expect("process_images numbers its pulses itself");
        let paired = match self.pairing.flush() {
            Some(paired) => paired,
            None => PairedPulse {
                pulse,
                frames: vec![None; self.cameras.len()],
                missed: (0..self.cameras.len()).collect(),
            },
        };
        self.combine(paired)
    }

    /// Each camera's frames against the pulses, in the session's order.
    pub fn camera_pulses(&self) -> &[CameraPulses] {
        self.pairing.cameras()
    }

    /// Merges the cameras' particles of one pulse and identifies the robots.
    fn combine(&mut self, paired: PairedPulse<CameraFrame>) -> FrameOutput {
        let arrived = Instant::now();
        let cameras: Vec<CameraFrame> = paired
            .frames
            .into_iter()
            .map(Option::unwrap_or_default)
            .collect();
        let particles: Vec<Particle> = cameras
            .iter()
            .flat_map(|c| c.particles.iter().copied())
            .collect();
        let detections = merge_cameras(&particles, self.options.merge_distance_m);
        let t = paired.pulse as f64 / self.manifest.frame_rate_hz;
        let robots = self.identity.update(t, &detections);
        FrameOutput {
            frame: paired.pulse,
            t,
            cameras,
            detections,
            robots,
            dropped: std::mem::take(&mut self.dropped),
            missed: paired
                .missed
                .iter()
                .map(|&k| self.cameras[k].name.clone())
                .collect(),
            arrived,
        }
    }
}
