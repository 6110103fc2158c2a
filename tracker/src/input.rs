//! Camera frames through OpenCV's videoio: video files, image sequences,
//! V4L2 devices and GStreamer pipelines (the route to GigE cameras), as
//! 8-bit BGR.

use std::path::Path;
use std::time::Duration;

use opencv::core::{Mat, CV_8UC3};
use opencv::prelude::*;
use opencv::videoio::{self, VideoCapture};

use crate::decode::{DecodeThread, Decoded};
use crate::image::BgrImage;

/// A camera input that cannot be opened or read, named.
#[derive(Debug, thiserror::Error)]
pub enum InputError {
    /// OpenCV could not open it.
    #[error("camera {camera}: cannot open input '{input}': {reason}")]
    Open {
        /// The camera's name.
        camera: String,
        /// The input as given.
        input: String,
        /// Why.
        reason: String,
    },
    /// A frame could not be read or is not 8-bit BGR.
    #[error("camera {camera}: input '{input}', frame {frame}: {reason}")]
    Frame {
        /// The camera's name.
        camera: String,
        /// The input as given.
        input: String,
        /// Frames read before it.
        frame: u64,
        /// Why.
        reason: String,
    },
}

/// One camera's frames.
pub struct FrameSource {
    camera: String,
    input: String,
    reader: Reader,
    size: (u32, u32),
    frame_count: Option<u64>,
    frame: Mat,
    frames_read: u64,
    last_decode: Duration,
}

/// Where a source's frames are decoded.
enum Reader {
    /// In the caller's thread, when asked for.
    Here(VideoCapture),
    /// On its own thread, ahead ([`FrameSource::decode_ahead`]).
    Ahead(DecodeThread),
    /// Nowhere: only while the capture moves to its thread.
    Moving,
}

impl std::fmt::Debug for FrameSource {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("FrameSource")
            .field("camera", &self.camera)
            .field("input", &self.input)
            .field("frames_read", &self.frames_read)
            .finish()
    }
}

impl FrameSource {
    /// Opens `input` (a capture manifest's `input`: a video file, an image
    /// sequence `frames/%06d.png`, `v4l2:/dev/videoN` or `gst:<pipeline>`;
    /// paths relative to `base`) for camera `camera`.
    pub fn open(camera: &str, input: &str, base: &Path) -> Result<Self, InputError> {
        let failed = |reason: String| InputError::Open {
            camera: camera.into(),
            input: input.into(),
            reason,
        };
        let opened = if let Some(device) = input.strip_prefix("v4l2:") {
            VideoCapture::from_file(device, videoio::CAP_V4L2)
        } else if let Some(pipeline) = input.strip_prefix("gst:") {
            VideoCapture::from_file(pipeline, videoio::CAP_GSTREAMER)
        } else {
            let path = base.join(input);
            if input.contains('%') {
                VideoCapture::from_file(&path, videoio::CAP_IMAGES)
            } else {
                if !path.is_file() {
                    return Err(failed(format!("{} does not exist", path.display())));
                }
                VideoCapture::from_file(&path, videoio::CAP_FFMPEG)
            }
        };
        let capture = opened.map_err(|e| failed(e.to_string()))?;
        if !capture.is_opened().map_err(|e| failed(e.to_string()))? {
            return Err(failed("OpenCV's videoio cannot read it (a missing file, an unknown codec, or no such device)".into()));
        }
        let get = |p| capture.get(p).unwrap_or(0.0).max(0.0) as u32;
        let size = (
            get(videoio::CAP_PROP_FRAME_WIDTH),
            get(videoio::CAP_PROP_FRAME_HEIGHT),
        );
        // Asked once here: once decoding moves to its own thread the
        // capture is not this thread's to ask.
        let count = capture.get(videoio::CAP_PROP_FRAME_COUNT).unwrap_or(0.0);
        let frame_count = (count.is_finite() && count >= 1.0).then_some(count as u64);
        Ok(FrameSource {
            camera: camera.into(),
            input: input.into(),
            reader: Reader::Here(capture),
            size,
            frame_count,
            frame: Mat::default(),
            frames_read: 0,
            last_decode: Duration::ZERO,
        })
    }

    /// From now on decodes up to `frames` frames ahead on a thread of its
    /// own (0: keeps decoding when asked). The frames are the same. Files
    /// and image sequences only: a device (`v4l2:`, `gst:`) delivers at its
    /// own rate anyway, and a thread blocked in its read (a camera whose
    /// trigger stopped) would hold the session's end for the device's
    /// timeout, or for ever.
    pub fn decode_ahead(&mut self, frames: usize) {
        let device = self.input.starts_with("v4l2:") || self.input.starts_with("gst:");
        if frames == 0 || device {
            return;
        }
        self.reader = match std::mem::replace(&mut self.reader, Reader::Moving) {
            Reader::Here(capture) => Reader::Ahead(DecodeThread::start(capture, frames)),
            other => other,
        };
    }

    /// The frame size the input reports, pixels.
    pub fn size(&self) -> (u32, u32) {
        self.size
    }

    /// How long decoding the last frame took (on its thread when decoded
    /// ahead, so not the time [`FrameSource::next_frame`] waited).
    pub fn last_decode_time(&self) -> Duration {
        self.last_decode
    }

    /// The frames a file or an image sequence holds, as its container
    /// says (`None` when it says nothing, as a device does).
    pub fn frame_count(&self) -> Option<u64> {
        self.frame_count
    }

    /// Frames read so far.
    pub fn frames_read(&self) -> u64 {
        self.frames_read
    }

    /// The next frame, or `None` at the end of the input.
    pub fn next_frame(&mut self) -> Result<Option<BgrImage<'_>>, InputError> {
        let failed = |frame: u64, reason: String| InputError::Frame {
            camera: self.camera.clone(),
            input: self.input.clone(),
            frame,
            reason,
        };
        match &mut self.reader {
            Reader::Here(capture) => {
                let started = std::time::Instant::now();
                let got = capture
                    .read(&mut self.frame)
                    .map_err(|e| failed(self.frames_read, e.to_string()))?;
                self.last_decode = started.elapsed();
                if !got || self.frame.empty() {
                    return Ok(None);
                }
            }
            Reader::Ahead(thread) => {
                let done = std::mem::replace(&mut self.frame, Mat::default());
                if !done.empty() {
                    thread.recycle(done);
                }
                match thread.next() {
                    Decoded::Frame(frame, took) => {
                        self.frame = frame;
                        self.last_decode = took;
                    }
                    Decoded::End => return Ok(None),
                    Decoded::Failed(reason) => return Err(failed(self.frames_read, reason)),
                }
            }
            Reader::Moving => return Ok(None),
        }
        if self.frame.typ() != CV_8UC3 {
            return Err(failed(
                self.frames_read,
                format!("not 8-bit BGR (OpenCV type {})", self.frame.typ()),
            ));
        }
        self.frames_read += 1;
        let (w, h) = (self.frame.cols() as usize, self.frame.rows() as usize);
        let stride = self.frame.mat_step().first().copied().unwrap_or(3 * w);
        if !self.frame.is_continuous() {
            // videoio delivers whole frames; a view into a larger buffer
            // would not be a frame read from a camera.
            return Err(failed(
                self.frames_read,
                "a non-continuous frame buffer".into(),
            ));
        }
        let data = self
            .frame
            .data_bytes()
            .map_err(|e| failed(self.frames_read, e.to_string()))?;
        BgrImage::with_stride(w, h, stride, data)
            .map(Some)
            .map_err(|e| failed(self.frames_read, e.to_string()))
    }
}
