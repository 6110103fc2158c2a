//! LED detection and pairing on a 1920x1080 frame with 5 robots (a red and
//! a green LED each, sigma 1.6 px spots) and sensor noise on a dark floor,
//! one core. The budget: 1.5 ms per frame and at least 3x faster than the
//! peer in the same run: a plain OpenCV pipeline on the same frames (per
//! colour: channel max, saturating subtract, threshold,
//! connectedComponentsWithStats with 8-connectivity and its centroids).
//!
//! `cargo bench -p tracker --bench detect [-- FRAMES]`

use std::time::Instant;

use opencv::core::{self, Mat, Vector};
use opencv::imgproc;
use opencv::prelude::*;
use rand::{RngExt, SeedableRng};
use tracker::{detect_blobs, pair_leds, BgrImage, DetectorConfig};

fn frame(seed: u64) -> Vec<u8> {
    let (w, h) = (1920usize, 1080usize);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let mut bgr: Vec<u8> = (0..3 * w * h)
        .map(|_| 6 + (rng.random::<f64>() * 14.0) as u8)
        .collect();
    for _ in 0..5 {
        let (cx, cy) = (
            100.0 + rng.random::<f64>() * 1700.0,
            100.0 + rng.random::<f64>() * 880.0,
        );
        let a = rng.random::<f64>() * std::f64::consts::TAU;
        for (dx, dy, colour) in [
            (-6.0, 0.0, [20.0, 30.0, 230.0]),
            (6.0, 0.0, [30.0, 220.0, 25.0]),
        ] {
            let (x0, y0) = (
                cx + dx * a.cos() - dy * a.sin(),
                cy + dx * a.sin() + dy * a.cos(),
            );
            for y in (y0 as usize - 8)..(y0 as usize + 8) {
                for x in (x0 as usize - 8)..(x0 as usize + 8) {
                    let d2 = (x as f64 + 0.5 - x0).powi(2) + (y as f64 + 0.5 - y0).powi(2);
                    let g = (-d2 / (2.0 * 1.6 * 1.6)).exp();
                    for c in 0..3 {
                        let i = 3 * (y * w + x) + c;
                        bgr[i] = (bgr[i] as f64 + colour[c] * g).min(255.0) as u8;
                    }
                }
            }
        }
    }
    bgr
}

/// The peer: blobs of both colours as a plain OpenCV pipeline counts them.
fn opencv_blobs(bgr: &[u8], threshold: f64, min_area: i32) -> usize {
    let flat = Mat::new_rows_cols_with_data(1080, 1920 * 3, bgr).expect("frame");
    let image = flat.reshape(3, 1080).expect("BGR");
    let mut channels = Vector::<Mat>::new();
    core::split(&image, &mut channels).expect("split");
    let (b, g, r) = (
        channels.get(0).unwrap(),
        channels.get(1).unwrap(),
        channels.get(2).unwrap(),
    );
    let mut count = 0;
    for (main, a, c) in [(&r, &g, &b), (&g, &r, &b)] {
        let (mut others, mut diff, mut mask) = (Mat::default(), Mat::default(), Mat::default());
        core::max(a, c, &mut others).expect("max");
        core::subtract(main, &others, &mut diff, &core::no_array(), -1).expect("subtract");
        imgproc::threshold(&diff, &mut mask, threshold, 255.0, imgproc::THRESH_BINARY)
            .expect("threshold");
        let (mut labels, mut stats, mut centroids) =
            (Mat::default(), Mat::default(), Mat::default());
        let n = imgproc::connected_components_with_stats(
            &mask,
            &mut labels,
            &mut stats,
            &mut centroids,
            8,
            core::CV_32S,
        )
        .expect("components");
        for label in 1..n {
            if *stats
                .at_2d::<i32>(label, imgproc::CC_STAT_AREA)
                .expect("area")
                >= min_area
            {
                count += 1;
            }
        }
    }
    count
}

fn main() {
    opencv::core::set_num_threads(1).expect("one OpenCV thread");
    let frames: usize = std::env::args()
        .skip(1)
        .find_map(|a| a.parse().ok())
        .unwrap_or(200);
    let images: Vec<Vec<u8>> = (0..8).map(frame).collect();
    let config = DetectorConfig::default();
    let mut robots = 0;
    let started = Instant::now();
    for k in 0..frames {
        let image = BgrImage::new(1920, 1080, &images[k % images.len()]).expect("frame");
        let blobs = detect_blobs(&image, &config);
        robots += pair_leds(&blobs, 20.0).0.len();
    }
    let ms = started.elapsed().as_secs_f64() * 1e3 / frames as f64;
    println!("detection + pairing, 1920x1080, 5 robots: {ms:.3} ms per frame on one core ({:.1} robots per frame found; budget 1.5 ms)", robots as f64 / frames as f64);
    let mut blobs = 0;
    let started = Instant::now();
    for k in 0..frames {
        blobs += opencv_blobs(
            &images[k % images.len()],
            config.threshold as f64,
            config.min_area as i32,
        );
    }
    let peer = started.elapsed().as_secs_f64() * 1e3 / frames as f64;
    println!("peer, OpenCV threshold + connectedComponentsWithStats: {peer:.3} ms per frame on one thread ({:.1} blobs per frame, no pairing); ours is {:.1}x faster", blobs as f64 / frames as f64, peer / ms);
}
