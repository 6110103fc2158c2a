//! LED detection and pairing on frames drawn here with known answers.

use proptest::prelude::*;
use rand::{RngExt, SeedableRng};
use tracker::{detect_blobs, pair_leds, BgrImage, Blob, DetectorConfig, LedColour, Mask, Roi};

/// A dark frame with sensor noise.
struct Frame {
    w: usize,
    h: usize,
    bgr: Vec<u8>,
}

impl Frame {
    fn dark(w: usize, h: usize, seed: u64) -> Self {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let bgr = (0..3 * w * h)
            .map(|_| 8 + (rng.random::<f64>() * 12.0) as u8)
            .collect();
        Frame { w, h, bgr }
    }

    fn add(&mut self, x: usize, y: usize, bgr: [f64; 3]) {
        let i = 3 * (y * self.w + x);
        for c in 0..3 {
            self.bgr[i + c] = (self.bgr[i + c] as f64 + bgr[c]).min(255.0) as u8;
        }
    }

    /// A Gaussian spot of `sigma` px centred at (cx, cy) (image coordinates,
    /// pixel (i, j) covering [i, i + 1) x [j, j + 1)), sampled at pixel centres.
    fn spot(&mut self, cx: f64, cy: f64, sigma: f64, bgr: [f64; 3]) {
        let r = (4.0 * sigma).ceil() as i64;
        for y in (cy as i64 - r).max(0)..=(cy as i64 + r).min(self.h as i64 - 1) {
            for x in (cx as i64 - r).max(0)..=(cx as i64 + r).min(self.w as i64 - 1) {
                let d2 = (x as f64 + 0.5 - cx).powi(2) + (y as f64 + 0.5 - cy).powi(2);
                let g = (-d2 / (2.0 * sigma * sigma)).exp();
                self.add(x as usize, y as usize, bgr.map(|v| v * g));
            }
        }
    }

    fn image(&self) -> BgrImage<'_> {
        BgrImage::new(self.w, self.h, &self.bgr).unwrap()
    }
}

const RED: [f64; 3] = [20.0, 30.0, 220.0];
const GREEN: [f64; 3] = [30.0, 210.0, 25.0];

#[test]
fn centroids_are_sub_pixel() {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
    let mut worst: f64 = 0.0;
    for k in 0..40 {
        let mut frame = Frame::dark(200, 150, k);
        let (cx, cy) = (
            20.0 + rng.random::<f64>() * 160.0,
            20.0 + rng.random::<f64>() * 110.0,
        );
        let colour = if k % 2 == 0 { RED } else { GREEN };
        frame.spot(cx, cy, 1.6, colour);
        let blobs = detect_blobs(&frame.image(), &DetectorConfig::default());
        assert_eq!(blobs.len(), 1, "{blobs:?}");
        let b = blobs[0];
        assert_eq!(
            b.colour,
            if k % 2 == 0 {
                LedColour::Red
            } else {
                LedColour::Green
            }
        );
        worst = worst.max((b.x - cx).hypot(b.y - cy));
        assert!(b.compactness > 0.8, "{b:?}");
    }
    assert!(worst < 0.1, "worst centroid error {worst} px");
}

#[test]
fn noise_streaks_and_floods_are_not_leds() {
    let mut frame = Frame::dark(120, 80, 9);
    frame.add(10, 10, RED); // one hot pixel
    for x in 30..70 {
        frame.add(x, 40, RED); // a reflection along a wall: a streak
    }
    for y in 60..80 {
        for x in 0..120 {
            frame.add(x, y, GREEN); // a lit patch far too large
        }
    }
    frame.spot(90.0, 20.0, 1.5, GREEN);
    let config = DetectorConfig {
        max_area: 500,
        ..Default::default()
    };
    let blobs = detect_blobs(&frame.image(), &config);
    assert_eq!(blobs.len(), 1, "{blobs:?}");
    assert_eq!(blobs[0].colour, LedColour::Green);
    assert!((blobs[0].x - 90.0).abs() < 0.2);
}

#[test]
fn components_join_diagonally_and_through_later_rows() {
    let mut frame = Frame::dark(40, 40, 1);
    // A U: two bars that only meet in the bottom row, and a diagonal.
    for y in 5..15 {
        frame.add(5, y, RED);
        frame.add(12, y, RED);
    }
    for x in 5..=12 {
        frame.add(x, 15, RED);
    }
    for i in 0..6 {
        frame.add(25 + i, 25 + i, GREEN);
    }
    let config = DetectorConfig {
        min_compactness: 0.0,
        ..Default::default()
    };
    let blobs = detect_blobs(&frame.image(), &config);
    let red: Vec<&Blob> = blobs
        .iter()
        .filter(|b| b.colour == LedColour::Red)
        .collect();
    let green: Vec<&Blob> = blobs
        .iter()
        .filter(|b| b.colour == LedColour::Green)
        .collect();
    assert_eq!((red.len(), green.len()), (1, 1), "{blobs:?}");
    assert_eq!(red[0].area, 10 + 10 + 8);
    assert_eq!(green[0].area, 6);
    // Pixel centres 25.5 ... 30.5, weighted by their (noisy) colour.
    assert!((green[0].x - 28.0).abs() < 0.05 && (green[0].y - 28.0).abs() < 0.05);
    assert!(
        green[0].compactness < 0.05,
        "a diagonal line is not compact"
    );
}

#[test]
fn roi_and_mask_hide_what_they_hide() {
    let mut frame = Frame::dark(100, 100, 2);
    frame.spot(20.0, 20.0, 1.5, RED);
    frame.spot(80.0, 80.0, 1.5, GREEN);
    frame.spot(80.0, 20.0, 1.5, GREEN);
    let roi = DetectorConfig {
        roi: Some(Roi {
            x: 50,
            y: 0,
            width: 50,
            height: 100,
        }),
        ..Default::default()
    };
    assert_eq!(detect_blobs(&frame.image(), &roi).len(), 2);
    let mut data = vec![255u8; 100 * 100];
    for y in 60..100 {
        for x in 60..100 {
            data[y * 100 + x] = 0;
        }
    }
    let masked = DetectorConfig {
        mask: Some(Mask {
            width: 100,
            height: 100,
            data,
        }),
        ..Default::default()
    };
    let blobs = detect_blobs(&frame.image(), &masked);
    assert_eq!(blobs.len(), 2);
    assert!(blobs.iter().all(|b| b.y < 50.0));
    // A buffer too small for its size is refused.
    assert!(BgrImage::new(10, 10, &[0u8; 299]).is_err());
}

fn blob(colour: LedColour, x: f64, y: f64) -> Blob {
    Blob {
        colour,
        x,
        y,
        area: 9,
        compactness: 1.0,
        intensity: 100.0,
    }
}

#[test]
fn pairing_is_one_to_one_and_least_total_distance() {
    // One green between two reds: one pair, one red alone (SwisTrack's
    // greedy matching gave the green to both).
    let blobs = [
        blob(LedColour::Red, 0.0, 0.0),
        blob(LedColour::Red, 10.0, 0.0),
        blob(LedColour::Green, 5.5, 0.0),
    ];
    let (pairs, alone) = pair_leds(&blobs, 8.0);
    assert_eq!((pairs.len(), alone.len()), (1, 1));
    assert_eq!(pairs[0].red.x, 10.0);
    // Nearest first would pair red 10 with green 6 and leave the others
    // 16 apart; the least total distance pairs both.
    let blobs = [
        blob(LedColour::Red, 0.0, 0.0),
        blob(LedColour::Red, 10.0, 0.0),
        blob(LedColour::Green, 6.0, 0.0),
        blob(LedColour::Green, 16.0, 0.0),
    ];
    let (pairs, alone) = pair_leds(&blobs, 7.0);
    assert_eq!((pairs.len(), alone.len()), (2, 0));
    let p = pairs.iter().find(|p| p.red.x == 0.0).unwrap();
    assert_eq!(p.green.x, 6.0);
    assert!((p.image_angle()).abs() < 1e-12 && (p.separation_px() - 6.0).abs() < 1e-12);
}

/// The best matching by brute force: most pairs within the limit, then
/// the least total distance.
fn brute_force(red: &[(f64, f64)], green: &[(f64, f64)], limit: f64) -> (usize, f64) {
    fn go(
        i: usize,
        red: &[(f64, f64)],
        green: &[(f64, f64)],
        used: &mut Vec<bool>,
        limit: f64,
    ) -> (usize, f64) {
        if i == red.len() {
            return (0, 0.0);
        }
        let mut best = go(i + 1, red, green, used, limit);
        for j in 0..green.len() {
            let d = (red[i].0 - green[j].0).hypot(red[i].1 - green[j].1);
            if !used[j] && d <= limit {
                used[j] = true;
                let (n, s) = go(i + 1, red, green, used, limit);
                used[j] = false;
                let candidate = (n + 1, s + d);
                if candidate.0 > best.0 || (candidate.0 == best.0 && candidate.1 < best.1 - 1e-9) {
                    best = candidate;
                }
            }
        }
        best
    }
    go(0, red, green, &mut vec![false; green.len()], limit)
}

proptest! {
    #[test]
    fn pairing_matches_a_brute_force_optimum(
        red in prop::collection::vec((0.0f64..40.0, 0.0f64..40.0), 0..5),
        green in prop::collection::vec((0.0f64..40.0, 0.0f64..40.0), 0..5),
        limit in 3.0f64..20.0,
    ) {
        let mut blobs: Vec<Blob> = red.iter().map(|&(x, y)| blob(LedColour::Red, x, y)).collect();
        blobs.extend(green.iter().map(|&(x, y)| blob(LedColour::Green, x, y)));
        let (pairs, alone) = pair_leds(&blobs, limit);
        prop_assert_eq!(2 * pairs.len() + alone.len(), blobs.len());
        let total: f64 = pairs.iter().map(|p| p.separation_px()).sum();
        let (n, best) = brute_force(&red, &green, limit);
        prop_assert_eq!(pairs.len(), n);
        // Integer costs of a millionth of the limit per pair.
        prop_assert!((total - best).abs() < 1e-5 * limit * (n as f64 + 1.0), "{} vs {}", total, best);
    }
}
