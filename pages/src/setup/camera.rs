//! One camera of the setup page: its frames (a recording frame by frame,
//! a device as it delivers them), its detector settings as edited, and
//! its mask as painted.

use std::path::{Path, PathBuf};

use lab::CaptureCamera;
use serde::{Deserialize, Serialize};
use tracker::{
    camera_detector, explain_blobs, BgrImage, DetectorConfig, ExplainedBlobs, FrameSource, Mask,
    Roi,
};

use super::draw::MaskShape;
use super::SetupError;

/// The detector settings a page edits (the manifest's per-camera fields).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DetectorSettings {
    /// Colour threshold, 1 to 254.
    pub threshold: u8,
    /// Smallest LED, pixels.
    pub min_area_px: u32,
    /// Largest LED, pixels.
    pub max_area_px: u32,
    /// Least compactness of an LED, 0 to 1.
    pub min_compactness: f64,
    /// Region of interest `[x, y, width, height]`, pixels; `None`: the
    /// whole frame.
    pub roi: Option<[u32; 4]>,
}

impl DetectorSettings {
    fn of(detector: &DetectorConfig) -> Self {
        DetectorSettings {
            threshold: detector.threshold,
            min_area_px: detector.min_area,
            max_area_px: detector.max_area,
            min_compactness: detector.min_compactness,
            roi: detector
                .roi
                .map(|r| [r.x as u32, r.y as u32, r.width as u32, r.height as u32]),
        }
    }

    /// The reasons these cannot be used, as the manifest's checks would say.
    fn check(&self, camera: &str) -> Result<(), SetupError> {
        let bad = |reason: String| SetupError::Settings {
            camera: camera.into(),
            reason,
        };
        if self.threshold == 0 || self.threshold == 255 {
            return Err(bad(format!(
                "threshold {} is not from 1 to 254",
                self.threshold
            )));
        }
        if self.min_area_px > self.max_area_px {
            return Err(bad(format!(
                "min_area_px {} is above max_area_px {}",
                self.min_area_px, self.max_area_px
            )));
        }
        if !(0.0..=1.0).contains(&self.min_compactness) {
            return Err(bad(format!(
                "min_compactness {} is not from 0 to 1",
                self.min_compactness
            )));
        }
        if let Some([_, _, w, h]) = self.roi {
            if w == 0 || h == 0 {
                return Err(bad("the ROI has zero width or height".into()));
            }
        }
        Ok(())
    }
}

/// A camera's frame on show: its number and its pixels, packed BGR.
struct ShownFrame {
    frame: u64,
    pixels: Vec<u8>,
}

/// One camera as the setup page has it.
pub(super) struct SetupCamera {
    pub(super) name: String,
    pub(super) input: String,
    base: PathBuf,
    source: FrameSource,
    /// A device: every look is its newest frame.
    pub(super) live: bool,
    pub(super) size: (u32, u32),
    /// Frames of a recording as its container reports them.
    pub(super) frames: Option<u64>,
    shown: Option<ShownFrame>,
    pub(super) detector: DetectorConfig,
    /// The mask was painted or cleared since it was loaded.
    pub(super) mask_edited: bool,
}

/// Whether an input is a device (frames as they come, no frame numbers).
fn is_device(input: &str) -> bool {
    input.starts_with("v4l2:") || input.starts_with("gst:")
}

impl SetupCamera {
    /// Opens a manifest camera's input and reads its detector settings
    /// (and mask) as the tracker would.
    pub(super) fn open(camera: &CaptureCamera, base: &Path) -> Result<Self, SetupError> {
        let mut source = FrameSource::open(&camera.name, &camera.input, base)?;
        let frames = source.frame_count().filter(|_| !is_device(&camera.input));
        let mut size = source.size();
        let mut shown = None;
        if size == (0, 0) {
            // Some inputs know their size only once a frame is read.
            let image = source.next_frame()?.ok_or_else(|| SetupError::NoFrames {
                camera: camera.name.clone(),
            })?;
            size = (image.width as u32, image.height as u32);
            shown = Some(ShownFrame {
                frame: 0,
                pixels: packed(&image),
            });
        }
        let detector = camera_detector(camera, base, size)?;
        Ok(SetupCamera {
            name: camera.name.clone(),
            input: camera.input.clone(),
            base: base.to_path_buf(),
            source,
            live: is_device(&camera.input),
            size,
            frames,
            shown,
            detector,
            mask_edited: false,
        })
    }

    pub(super) fn settings(&self) -> DetectorSettings {
        DetectorSettings::of(&self.detector)
    }

    pub(super) fn set_settings(&mut self, settings: DetectorSettings) -> Result<(), SetupError> {
        settings.check(&self.name)?;
        let d = &mut self.detector;
        d.threshold = settings.threshold;
        d.min_area = settings.min_area_px;
        d.max_area = settings.max_area_px;
        d.min_compactness = settings.min_compactness;
        d.roi = settings.roi.map(|[x, y, width, height]| Roi {
            x: x as usize,
            y: y as usize,
            width: width as usize,
            height: height as usize,
        });
        Ok(())
    }

    /// Puts frame `frame` of a recording on show (a device: the frame on
    /// show when that one is asked again, so that the page's blobs and its
    /// image are of one frame; else its next frame) and returns its number.
    /// Forward by reading on; back by opening the input again and reading
    /// up to it, so that the frame is exactly the one the tracker reads as
    /// number `frame`.
    pub(super) fn show(&mut self, frame: u64) -> Result<u64, SetupError> {
        let on_show = self.shown.as_ref().map(|s| s.frame);
        let wanted = if self.live && on_show != Some(frame) {
            self.source.frames_read()
        } else {
            frame
        };
        if let Some(shown) = self.shown.as_ref().filter(|s| s.frame == wanted) {
            return Ok(shown.frame);
        }
        if !self.live && wanted < self.source.frames_read() {
            self.source = FrameSource::open(&self.name, &self.input, &self.base)?;
        }
        loop {
            let number = self.source.frames_read();
            let Some(image) = self.source.next_frame()? else {
                let frames = self.source.frames_read();
                self.frames = Some(frames);
                return Err(SetupError::PastTheEnd {
                    camera: self.name.clone(),
                    frame,
                    frames,
                });
            };
            if number == wanted {
                self.shown = Some(ShownFrame {
                    frame: number,
                    pixels: packed(&image),
                });
                return Ok(number);
            }
        }
    }

    /// The frame on show (after [`SetupCamera::show`]).
    pub(super) fn image(&self) -> Result<BgrImage<'_>, SetupError> {
        let shown = self.shown.as_ref().ok_or_else(|| SetupError::NoFrames {
            camera: self.name.clone(),
        })?;
        BgrImage::new(self.size.0 as usize, self.size.1 as usize, &shown.pixels).map_err(|e| {
            SetupError::Image {
                camera: self.name.clone(),
                reason: e.to_string(),
            }
        })
    }

    /// The LEDs of frame `frame` and the blobs turned away, with this
    /// camera's settings as they are now.
    pub(super) fn explain(&mut self, frame: u64) -> Result<(u64, ExplainedBlobs), SetupError> {
        let number = self.show(frame)?;
        Ok((number, explain_blobs(&self.image()?, &self.detector)))
    }

    /// Paints `shapes` black (ignored) on the mask; `clear` first makes
    /// every pixel looked at again.
    pub(super) fn paint_mask(
        &mut self,
        clear: bool,
        shapes: &[MaskShape],
    ) -> Result<(), SetupError> {
        let (w, h) = (self.size.0 as usize, self.size.1 as usize);
        let mut mask = match (clear, self.detector.mask.take()) {
            (false, Some(mask)) => mask,
            _ => Mask {
                width: w,
                height: h,
                data: vec![255; w * h],
            },
        };
        super::draw::fill_shapes(&mut mask, shapes).map_err(|reason| SetupError::Image {
            camera: self.name.clone(),
            reason,
        })?;
        self.detector.mask = mask.data.iter().any(|&v| v == 0).then_some(mask);
        self.mask_edited = true;
        Ok(())
    }
}

/// An image's pixels without row padding.
fn packed(image: &BgrImage) -> Vec<u8> {
    (0..image.height)
        .flat_map(|y| image.row(y).iter().copied())
        .collect()
}
