//! Each camera's latest frame as a small JPEG, encoded on a thread of its
//! own so that the recording loop only hands the pixels over.

use std::sync::mpsc::{sync_channel, SyncSender, TrySendError};
use std::sync::{Arc, Mutex};

use opencv::core::{Mat, Size, Vector};
use opencv::prelude::*;
use opencv::{imgcodecs, imgproc};
use serde::Serialize;

use crate::EventChannel;

/// A thumbnail's width, pixels.
const THUMBNAIL_WIDTH: i32 = 320;
/// Frames waiting for the encoder before new ones are skipped: one queue
/// for every camera, so enough for each of the lab's six to have one
/// waiting (each a full frame's copy, 2.4 MB at 1024 x 768).
const QUEUED_FRAMES: usize = 8;
/// JPEG quality, 0-100.
const JPEG_QUALITY: i32 = 75;

/// A camera's frame to encode.
pub(super) struct ThumbnailJob {
    /// The camera (its index in the session's order).
    pub camera: usize,
    /// The frame's size, pixels.
    pub size: (u32, u32),
    /// Packed BGR.
    pub pixels: Vec<u8>,
    /// Its LED pairs (red x, y, green x, y), the frame's pixels.
    pub pairs: Vec<[f64; 4]>,
}

/// A thumbnail as the page hears of it; the image is `/camera/K`.
#[derive(Debug, Clone, Serialize)]
pub(super) struct ThumbnailView {
    camera: usize,
    /// Counts the camera's thumbnails: the page asks for `/camera/K?SEQ`.
    seq: u64,
    /// The frame's size (the pairs' pixels), not the thumbnail's.
    width: u32,
    height: u32,
    pairs: Vec<[f64; 4]>,
}

type Store = Arc<Mutex<Vec<Option<(ThumbnailView, Vec<u8>)>>>>;

/// The encoder thread and the latest thumbnail of each camera.
pub(super) struct Thumbnails {
    jobs: Mutex<Option<SyncSender<ThumbnailJob>>>,
    store: Store,
}

impl Thumbnails {
    /// Starts the encoder; it publishes `thumbnail` events on `channel`
    /// and ends when this is dropped.
    pub fn start(channel: EventChannel) -> Self {
        let (jobs, queue) = sync_channel::<ThumbnailJob>(QUEUED_FRAMES);
        let store: Store = Arc::default();
        let shared = store.clone();
        let started = std::thread::Builder::new()
            .name("live page thumbnails".into())
            .spawn(move || {
                for job in queue {
                    // A frame OpenCV cannot encode has no thumbnail.
                    let Ok(jpeg) = encode(&job) else { continue };
                    let mut store = shared.lock().unwrap_or_else(|e| e.into_inner());
                    if store.len() <= job.camera {
                        store.resize(job.camera + 1, None);
                    }
                    let seq = store[job.camera].as_ref().map_or(0, |(v, _)| v.seq + 1);
                    let view = ThumbnailView {
                        camera: job.camera,
                        seq,
                        width: job.size.0,
                        height: job.size.1,
                        pairs: job.pairs,
                    };
                    channel.publish("thumbnail", &view);
                    store[job.camera] = Some((view, jpeg));
                }
            });
        Thumbnails {
            // Without a thread the page has no thumbnails, the run goes on.
            jobs: Mutex::new(started.ok().map(|_| jobs)),
            store,
        }
    }

    /// Hands a frame to the encoder unless it is busy; whether it took it.
    pub fn offer(&self, job: ThumbnailJob) -> bool {
        let jobs = self.jobs.lock().unwrap_or_else(|e| e.into_inner());
        match jobs.as_ref().map(|j| j.try_send(job)) {
            Some(Ok(())) => true,
            Some(Err(TrySendError::Full(_) | TrySendError::Disconnected(_))) | None => false,
        }
    }

    /// Every camera's latest thumbnail.
    pub fn views(&self) -> Vec<ThumbnailView> {
        let store = self.store.lock().unwrap_or_else(|e| e.into_inner());
        store.iter().flatten().map(|(v, _)| v.clone()).collect()
    }

    /// Camera `k`'s latest JPEG.
    pub fn jpeg(&self, k: usize) -> Option<Vec<u8>> {
        let store = self.store.lock().unwrap_or_else(|e| e.into_inner());
        store.get(k)?.as_ref().map(|(_, jpeg)| jpeg.clone())
    }
}

/// The frame shrunk to [`THUMBNAIL_WIDTH`] and encoded as JPEG.
fn encode(job: &ThumbnailJob) -> opencv::Result<Vec<u8>> {
    let (w, h) = (job.size.0 as i32, job.size.1 as i32);
    let flat = Mat::new_rows_cols_with_data(h, 3 * w, &job.pixels)?;
    let image = flat.reshape(3, h)?;
    let width = THUMBNAIL_WIDTH.min(w);
    let height = ((h as f64 * width as f64 / w as f64).round() as i32).max(1);
    let mut small = Mat::default();
    imgproc::resize(
        &image,
        &mut small,
        Size::new(width, height),
        0.0,
        0.0,
        imgproc::INTER_AREA,
    )?;
    let mut jpeg = Vector::<u8>::new();
    let params = Vector::<i32>::from_slice(&[imgcodecs::IMWRITE_JPEG_QUALITY, JPEG_QUALITY]);
    imgcodecs::imencode(".jpg", &small, &mut jpeg, &params)?;
    Ok(jpeg.to_vec())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_frame_is_shrunk_to_the_thumbnails_width_keeping_its_aspect_and_its_colours() {
        // 640 x 480, the left half red, the right half green (BGR).
        let (w, h) = (640usize, 480usize);
        let mut pixels = vec![0u8; 3 * w * h];
        for (i, p) in pixels.chunks_mut(3).enumerate() {
            p.copy_from_slice(if i % w < w / 2 {
                &[0, 0, 255]
            } else {
                &[0, 255, 0]
            });
        }
        let job = ThumbnailJob {
            camera: 0,
            size: (w as u32, h as u32),
            pixels,
            pairs: Vec::new(),
        };
        let jpeg = encode(&job).unwrap();
        let image =
            imgcodecs::imdecode(&Vector::<u8>::from_slice(&jpeg), imgcodecs::IMREAD_COLOR).unwrap();
        assert_eq!((image.cols(), image.rows()), (320, 240));
        let left = image.at_2d::<opencv::core::Vec3b>(120, 40).unwrap();
        let right = image.at_2d::<opencv::core::Vec3b>(120, 280).unwrap();
        assert!(left[2] > 200 && left[1] < 60, "{left:?}");
        assert!(right[1] > 200 && right[2] < 60, "{right:?}");
    }

    #[test]
    fn a_frame_of_the_wrong_size_is_refused_not_read_past() {
        let job = ThumbnailJob {
            camera: 0,
            size: (64, 48),
            pixels: vec![0; 10],
            pairs: Vec::new(),
        };
        assert!(encode(&job).is_err());
    }
}
