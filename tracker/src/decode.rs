//! A camera's video decoded on its own thread, ahead of the detector.
//!
//! Decoding a lossless 1024x768 FFV1 frame costs about as much as
//! detecting, pairing and mapping it several times over, so a tracker that
//! decodes a camera's frame only when it asks for it leaves the cores idle
//! while it merges and identifies, and waits on the slowest camera every
//! frame. Here each camera's capture lives on its own thread and decodes
//! into a bounded queue; the frames' buffers (OpenCV `Mat`s, which
//! `VideoCapture::read` refills in place when the size matches) go back to
//! the thread once the detector is done with them, so no frame is
//! allocated after the first few.
//!
//! OpenCV 4.6's FFmpeg backend gives every decoder one thread per core
//! itself (`thread_count` = the number of CPUs; `CAP_PROP_N_THREADS`, the
//! open parameter to choose it, arrived in OpenCV 4.7), so nothing is
//! asked of it here.

use std::sync::mpsc::{self, Receiver, Sender, SyncSender};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use opencv::core::Mat;
use opencv::prelude::*;
use opencv::videoio::VideoCapture;

/// How a camera's frames are decoded.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct DecodeOptions {
    /// Frames each camera decodes ahead of the detector, on its own
    /// thread; 0: a frame is decoded when the tracker asks for it, in the
    /// tracker's thread for that camera.
    pub frames_ahead: usize,
}

impl Default for DecodeOptions {
    fn default() -> Self {
        // Two frames absorb a slow frame of one camera; more only hold
        // memory (2.4 MB a frame).
        DecodeOptions { frames_ahead: 2 }
    }
}

/// What a decoding thread delivers.
pub(crate) enum Decoded {
    /// A frame, with the time its decoding took.
    Frame(Mat, Duration),
    /// The input ended.
    End,
    /// OpenCV failed to read it.
    Failed(String),
}

/// A capture on its own thread, its frames in a bounded queue.
pub(crate) struct DecodeThread {
    frames: Option<Receiver<Decoded>>,
    spare: Sender<Mat>,
    thread: Option<JoinHandle<()>>,
}

impl DecodeThread {
    /// Moves `capture` onto a thread that decodes up to `ahead` (at least 1)
    /// frames ahead.
    pub(crate) fn start(mut capture: VideoCapture, ahead: usize) -> Self {
        let (deliver, frames) = mpsc::sync_channel::<Decoded>(ahead.max(1));
        let (spare, spares) = mpsc::channel::<Mat>();
        let thread = std::thread::spawn(move || decode_loop(&mut capture, &deliver, &spares));
        DecodeThread {
            frames: Some(frames),
            spare,
            thread: Some(thread),
        }
    }

    /// The next frame (waiting for it), the end, or the failure.
    pub(crate) fn next(&self) -> Decoded {
        match self.frames.as_ref().map(Receiver::recv) {
            Some(Ok(decoded)) => decoded,
            // The thread ended after its last message.
            _ => Decoded::End,
        }
    }

    /// Gives a frame's buffer back to be decoded into again.
    pub(crate) fn recycle(&self, frame: Mat) {
        // A thread that has ended has no use for it.
        let _ = self.spare.send(frame);
    }
}

impl Drop for DecodeThread {
    fn drop(&mut self) {
        // Closing the queue stops the thread at its next frame.
        self.frames = None;
        if let Some(thread) = self.thread.take() {
            let _ = thread.join();
        }
    }
}

fn decode_loop(capture: &mut VideoCapture, deliver: &SyncSender<Decoded>, spares: &Receiver<Mat>) {
    loop {
        let mut frame = spares.try_recv().unwrap_or_else(|_| Mat::default());
        let started = Instant::now();
        let decoded = match capture.read(&mut frame) {
            Ok(true) if !frame.empty() => Decoded::Frame(frame, started.elapsed()),
            Ok(_) => Decoded::End,
            Err(e) => Decoded::Failed(e.to_string()),
        };
        let last = !matches!(decoded, Decoded::Frame(..));
        if deliver.send(decoded).is_err() || last {
            return;
        }
    }
}
