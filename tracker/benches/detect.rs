//! LED detection and pairing on a 1920x1080 frame with 5 robots (a red and
//! a green LED each, sigma 1.6 px spots) and sensor noise on a dark floor,
//! one core. The budget: 1.5 ms per frame. (The OpenCV peer, threshold +
//! connectedComponentsWithStats on the same frames, joins this bench with
//! the OpenCV dependency.)
//!
//! `cargo bench -p tracker --bench detect [-- FRAMES]`

use std::time::Instant;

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

fn main() {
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
}
