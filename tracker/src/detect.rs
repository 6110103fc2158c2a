//! Red and green LED blobs in a frame: channel differences against a
//! threshold, connected components from a run-length scan, area and
//! compactness limits, intensity-weighted sub-pixel centroids.
//!
//! Hand-written rather than OpenCV's threshold + connectedComponentsWithStats:
//! the floor is dark, so nearly every pixel is rejected by one comparison,
//! and components are grown from runs of lit pixels (a run touches the
//! runs of the row above that overlap it, with 8-connectivity), so the
//! cost is one pass over the pixels plus work per run, not per pixel of a
//! label image.

use crate::image::{BgrImage, Mask, Roi};

/// Which LED.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum LedColour {
    /// Red: R above both G and B by the threshold.
    Red,
    /// Green: G above both R and B by the threshold.
    Green,
}

/// How blobs are found.
#[derive(Debug, Clone)]
pub struct DetectorConfig {
    /// A pixel is red where R - max(G, B) exceeds this (green alike).
    pub threshold: u8,
    /// Blobs smaller than this (pixels) are noise.
    pub min_area: u32,
    /// Blobs larger than this (pixels) are not an LED (lamps, sunlight).
    pub max_area: u32,
    /// Blobs less compact than this are streaks (reflections on the walls).
    pub min_compactness: f64,
    /// Only this part of the frame.
    pub roi: Option<Roi>,
    /// Only pixels the mask allows.
    pub mask: Option<Mask>,
}

impl Default for DetectorConfig {
    fn default() -> Self {
        DetectorConfig {
            threshold: 60,
            min_area: 4,
            max_area: 5000,
            min_compactness: 0.35,
            roi: None,
            mask: None,
        }
    }
}

/// One LED blob.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Blob {
    /// Its colour.
    pub colour: LedColour,
    /// Centroid, pixels (the centre of pixel (i, j) is (i + 0.5, j + 0.5)),
    /// weighted by each pixel's channel difference.
    pub x: f64,
    /// Centroid, pixels, down.
    pub y: f64,
    /// Pixels.
    pub area: u32,
    /// sqrt(minor / major) of the weighted second moments: 1 for a round
    /// blob, towards 0 for a streak.
    pub compactness: f64,
    /// Sum of the channel differences above the threshold.
    pub intensity: f64,
}

/// Sums over a component's pixels.
#[derive(Debug, Clone, Copy, Default)]
struct Moments {
    area: u32,
    w: f64,
    wx: f64,
    wy: f64,
    wxx: f64,
    wyy: f64,
    wxy: f64,
}

impl Moments {
    fn add(&mut self, x: f64, y: f64, w: f64) {
        self.area += 1;
        self.w += w;
        self.wx += w * x;
        self.wy += w * y;
        self.wxx += w * x * x;
        self.wyy += w * y * y;
        self.wxy += w * x * y;
    }

    fn merge(&mut self, o: &Moments) {
        self.area += o.area;
        self.w += o.w;
        self.wx += o.wx;
        self.wy += o.wy;
        self.wxx += o.wxx;
        self.wyy += o.wyy;
        self.wxy += o.wxy;
    }

    fn blob(&self, colour: LedColour) -> Blob {
        let (x, y) = (self.wx / self.w, self.wy / self.w);
        let sxx = self.wxx / self.w - x * x;
        let syy = self.wyy / self.w - y * y;
        let sxy = self.wxy / self.w - x * y;
        let tr = sxx + syy;
        let disc = ((sxx - syy).powi(2) / 4.0 + sxy * sxy).sqrt();
        let (major, minor) = (tr / 2.0 + disc, (tr / 2.0 - disc).max(0.0));
        let compactness = if major > 1e-12 {
            (minor / major).sqrt()
        } else {
            1.0
        };
        Blob {
            colour,
            x,
            y,
            area: self.area,
            compactness,
            intensity: self.w,
        }
    }
}

/// A run of lit pixels in one row: [start, end) columns.
#[derive(Debug, Clone, Copy)]
struct Run {
    start: usize,
    end: usize,
    /// Union-find parent (index into the runs).
    parent: usize,
}

fn root(runs: &mut [Run], mut i: usize) -> usize {
    while runs[i].parent != i {
        runs[i].parent = runs[runs[i].parent].parent;
        i = runs[i].parent;
    }
    i
}

/// Connected components of one colour, grown run by run.
struct Components {
    runs: Vec<Run>,
    moments: Vec<Moments>,
    /// Runs of the previous row: indices into `runs`.
    previous: std::ops::Range<usize>,
    current_start: usize,
}

impl Components {
    fn new() -> Self {
        Components {
            runs: Vec::new(),
            moments: Vec::new(),
            previous: 0..0,
            current_start: 0,
        }
    }

    fn start_row(&mut self) {
        self.previous = self.current_start..self.runs.len();
        self.current_start = self.runs.len();
    }

    fn open_run(&mut self, x: usize) -> usize {
        self.runs.push(Run {
            start: x,
            end: x,
            parent: self.runs.len(),
        });
        self.moments.push(Moments::default());
        self.runs.len() - 1
    }

    /// Closes run `i` at `end` and joins it to the previous row's runs it
    /// touches (8-connected: columns overlapping or diagonally adjacent).
    fn close_run(&mut self, i: usize, end: usize) {
        self.runs[i].end = end;
        let (start, end) = (self.runs[i].start, end);
        for j in self.previous.clone() {
            let p = self.runs[j];
            if p.end < start || p.start > end {
                continue;
            }
            let (a, b) = (root(&mut self.runs, i), root(&mut self.runs, j));
            if a != b {
                self.runs[a].parent = b;
            }
        }
    }

    /// Each component's sums, in the order of its first run.
    fn totals(mut self) -> Vec<Moments> {
        let n = self.runs.len();
        let mut total = vec![Moments::default(); n];
        for i in 0..n {
            let r = root(&mut self.runs, i);
            total[r].merge(&self.moments[i]);
        }
        (0..n)
            .filter(|&i| self.runs[i].parent == i)
            .map(|i| total[i])
            .collect()
    }

    fn blobs(self, colour: LedColour, config: &DetectorConfig, out: &mut Vec<Blob>) {
        for m in self.totals() {
            if m.area < config.min_area || m.area > config.max_area {
                continue;
            }
            let blob = m.blob(colour);
            if blob.compactness >= config.min_compactness {
                out.push(blob);
            }
        }
    }

    /// Every component as a blob, with the limit it fails, if any.
    fn judged(self, colour: LedColour, config: &DetectorConfig) -> Vec<(Blob, Option<Rejection>)> {
        self.totals()
            .iter()
            .map(|m| {
                let blob = m.blob(colour);
                (blob, limit_failed(&blob, config))
            })
            .collect()
    }
}

/// The area or compactness limit `blob` fails, in the order
/// [`detect_blobs`] tests them.
fn limit_failed(blob: &Blob, config: &DetectorConfig) -> Option<Rejection> {
    if blob.area < config.min_area {
        Some(Rejection::TooSmall)
    } else if blob.area > config.max_area {
        Some(Rejection::TooLarge)
    } else if blob.compactness < config.min_compactness {
        Some(Rejection::NotCompact)
    } else {
        None
    }
}

/// Why a lit blob is not an LED.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Rejection {
    /// Fewer pixels than `min_area` (noise).
    TooSmall,
    /// More pixels than `max_area` (a lamp, sunlight).
    TooLarge,
    /// Less compact than `min_compactness` (a streak: a wall's reflection).
    NotCompact,
    /// An LED by its limits, but its centroid lies outside the ROI.
    OutsideRoi,
    /// An LED by its limits, but the mask hides its centroid.
    Masked,
}

impl Rejection {
    /// A short name: `too_small`, `too_large`, `not_compact`,
    /// `outside_roi`, `masked`.
    pub fn name(self) -> &'static str {
        match self {
            Rejection::TooSmall => "too_small",
            Rejection::TooLarge => "too_large",
            Rejection::NotCompact => "not_compact",
            Rejection::OutsideRoi => "outside_roi",
            Rejection::Masked => "masked",
        }
    }
}

impl std::fmt::Display for Rejection {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Rejection::TooSmall => "area below the minimum",
            Rejection::TooLarge => "area above the maximum",
            Rejection::NotCompact => "not compact enough",
            Rejection::OutsideRoi => "outside the region of interest",
            Rejection::Masked => "under the mask",
        })
    }
}

/// A lit blob the detector did not take, and why.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RejectedBlob {
    /// The blob as the detector measured it (over the whole frame, for one
    /// outside the ROI or under the mask).
    pub blob: Blob,
    /// Why it is not an LED.
    pub reason: Rejection,
}

/// What [`explain_blobs`] found: the LEDs and what was turned away.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ExplainedBlobs {
    /// Exactly [`detect_blobs`]'s result.
    pub accepted: Vec<Blob>,
    /// The other lit blobs, reds first: every component inside the ROI
    /// that fails an area or compactness limit, and every one outside the
    /// ROI or under the mask that passes them (one that also fails a limit
    /// would be turned away anyway and is not listed).
    pub rejected: Vec<RejectedBlob>,
}

/// Whether any of the 24 bytes (8 BGR pixels) exceeds `t`: the SWAR test
/// for a byte greater than n, on three 64-bit words (exact for t < 128;
/// above, it may answer yes where no byte is, which only costs the
/// per-pixel look).
fn any_byte_above(bytes: &[u8], t: u8) -> bool {
    const ONES: u64 = 0x0101_0101_0101_0101;
    const HIGH: u64 = 0x8080_8080_8080_8080;
    if t >= 128 {
        return true;
    }
    let add = ONES * (127 - t as u64);
    bytes.chunks_exact(8).any(|c| {
        let w = u64::from_le_bytes(c.try_into().expect("8 bytes"));
        (((w & !HIGH) + add) | w) & HIGH != 0
    })
}

/// One lit pixel's part in one colour's components: extends or opens a
/// run where the channel difference `excess` above the threshold is
/// positive, closes the open run where not.
fn step(comps: &mut Components, open: &mut Option<usize>, excess: i16, x: usize, cx: f64, cy: f64) {
    if excess > 0 {
        let i = *open.get_or_insert_with(|| comps.open_run(x));
        comps.moments[i].add(cx, cy, excess as f64);
    } else if let Some(i) = open.take() {
        comps.close_run(i, x);
    }
}

/// Every red and green blob of `image` that passes the limits, reds first,
/// each colour in order of its first pixel (top to bottom).
pub fn detect_blobs(image: &BgrImage, config: &DetectorConfig) -> Vec<Blob> {
    let (red, green) = components(image, config, true);
    let mut out = Vec::new();
    red.blobs(LedColour::Red, config, &mut out);
    green.blobs(LedColour::Green, config, &mut out);
    out
}

/// [`detect_blobs`] with the blobs it turned away and why (for tuning the
/// limits, the ROI and the mask by eye): a second scan of the whole frame
/// without ROI or mask finds what they hide. Slower than [`detect_blobs`];
/// not for the tracking loop.
pub fn explain_blobs(image: &BgrImage, config: &DetectorConfig) -> ExplainedBlobs {
    let (red, green) = components(image, config, true);
    let mut explained = ExplainedBlobs::default();
    let mut limited = Vec::new();
    for (comps, colour) in [(red, LedColour::Red), (green, LedColour::Green)] {
        for (blob, failed) in comps.judged(colour, config) {
            match failed {
                None => explained.accepted.push(blob),
                Some(reason) => limited.push(RejectedBlob { blob, reason }),
            }
        }
    }
    let mut hidden = Vec::new();
    if config.roi.is_some() || config.mask.is_some() {
        let (red, green) = components(image, config, false);
        let mask = usable_mask(image, config);
        for (comps, colour) in [(red, LedColour::Red), (green, LedColour::Green)] {
            for (blob, failed) in comps.judged(colour, config) {
                if failed.is_some() {
                    continue;
                }
                let (px, py) = (blob.x.floor() as usize, blob.y.floor() as usize);
                let reason = if config.roi.is_some_and(|r| {
                    !((r.x..r.x + r.width).contains(&px) && (r.y..r.y + r.height).contains(&py))
                }) {
                    Rejection::OutsideRoi
                } else if mask.is_some_and(|m| !m.allows(px.min(m.width - 1), py.min(m.height - 1)))
                {
                    Rejection::Masked
                } else {
                    // Inside and unmasked: the first scan saw it.
                    continue;
                };
                hidden.push(RejectedBlob { blob, reason });
            }
        }
    }
    explained.rejected = limited.into_iter().chain(hidden).collect();
    // Reds first, as the accepted ones (a stable sort keeps each colour's order).
    explained.rejected.sort_by_key(|r| r.blob.colour);
    explained
}

/// The mask when it fits the image (one of another size is ignored, as
/// [`detect_blobs`] ignores it).
fn usable_mask<'a>(image: &BgrImage, config: &'a DetectorConfig) -> Option<&'a Mask> {
    config
        .mask
        .as_ref()
        .filter(|m| m.width == image.width && m.height == image.height)
}

/// Both colours' connected components of lit pixels, inside the ROI and
/// the mask when `restricted` (else over the whole frame).
fn components(
    image: &BgrImage,
    config: &DetectorConfig,
    restricted: bool,
) -> (Components, Components) {
    let whole = Roi {
        x: 0,
        y: 0,
        width: image.width,
        height: image.height,
    };
    let roi = config.roi.filter(|_| restricted).unwrap_or(whole);
    let (x0, y0) = (roi.x.min(image.width), roi.y.min(image.height));
    let (x1, y1) = (
        (roi.x + roi.width).min(image.width),
        (roi.y + roi.height).min(image.height),
    );
    let mask = usable_mask(image, config).filter(|_| restricted);
    let t = config.threshold as i16;
    let mut red = Components::new();
    let mut green = Components::new();
    for y in y0..y1 {
        red.start_row();
        green.start_row();
        let row = image.row(y);
        let (mut open_red, mut open_green): (Option<usize>, Option<usize>) = (None, None);
        let cy = y as f64 + 0.5;
        let mut x = x0;
        while x < x1 {
            // The dark floor: eight pixels at a time rejected by three word
            // tests, when no byte of them exceeds the threshold.
            if x + 8 <= x1 && !any_byte_above(&row[3 * x..3 * x + 24], config.threshold) {
                if let Some(i) = open_red.take() {
                    red.close_run(i, x);
                }
                if let Some(i) = open_green.take() {
                    green.close_run(i, x);
                }
                x += 8;
                continue;
            }
            let end = (x + 8).min(x1);
            for x in x..end {
                let p = &row[3 * x..3 * x + 3];
                let (b, g, r) = (p[0] as i16, p[1] as i16, p[2] as i16);
                let lit = (r > t || g > t) && mask.is_none_or(|m| m.allows(x, y));
                if !lit {
                    if let Some(i) = open_red.take() {
                        red.close_run(i, x);
                    }
                    if let Some(i) = open_green.take() {
                        green.close_run(i, x);
                    }
                    continue;
                }
                let cx = x as f64 + 0.5;
                step(&mut red, &mut open_red, r - g.max(b) - t, x, cx, cy);
                step(&mut green, &mut open_green, g - r.max(b) - t, x, cx, cy);
            }
            x = end;
        }
        if let Some(i) = open_red {
            red.close_run(i, x1);
        }
        if let Some(i) = open_green {
            green.close_run(i, x1);
        }
    }
    (red, green)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A dark frame with red squares (x, y, side) and one red streak.
    fn frame(w: usize, h: usize, squares: &[(usize, usize, usize)]) -> Vec<u8> {
        let mut px = vec![12u8; 3 * w * h];
        let mut paint = |x: usize, y: usize| {
            px[3 * (y * w + x)..3 * (y * w + x) + 3].copy_from_slice(&[20, 30, 230])
        };
        for &(x0, y0, side) in squares {
            for y in y0..y0 + side {
                for x in x0..x0 + side {
                    paint(x, y);
                }
            }
        }
        // A streak: 30 x 1 pixels.
        for x in 5..35 {
            paint(x, 70);
        }
        px
    }

    #[test]
    fn the_rejected_blobs_are_named_and_the_accepted_are_detect_blobs() {
        let (w, h) = (120, 80);
        // A 1-pixel speck, a 40x40 flood, two LEDs (one at x 90, outside the
        // ROI below), one LED under the mask.
        let px = frame(
            w,
            h,
            &[
                (2, 2, 1),
                (60, 2, 40),
                (10, 20, 3),
                (90, 50, 3),
                (30, 50, 3),
            ],
        );
        let image = BgrImage::new(w, h, &px).unwrap();
        let mut mask = Mask {
            width: w,
            height: h,
            data: vec![255; w * h],
        };
        for y in 45..60 {
            for x in 25..40 {
                mask.data[y * w + x] = 0;
            }
        }
        let config = DetectorConfig {
            min_area: 4,
            max_area: 500,
            roi: Some(Roi {
                x: 0,
                y: 0,
                width: 80,
                height: 80,
            }),
            mask: Some(mask),
            ..DetectorConfig::default()
        };
        let explained = explain_blobs(&image, &config);
        assert_eq!(explained.accepted, detect_blobs(&image, &config));
        assert_eq!(explained.accepted.len(), 1);
        assert!((explained.accepted[0].x - 11.5).abs() < 1e-9);
        let mut reasons: Vec<(Rejection, i64)> = explained
            .rejected
            .iter()
            .map(|r| (r.reason, r.blob.x.floor() as i64))
            .collect();
        reasons.sort();
        // The flood is cut by the ROI (x < 80) to 20 x 40 = 800 px, above
        // the maximum; over the whole frame it is too large as well, so it
        // is not listed again as outside the ROI.
        assert_eq!(
            reasons,
            [
                (Rejection::TooSmall, 2),
                (Rejection::TooLarge, 70),
                (Rejection::NotCompact, 20),
                (Rejection::OutsideRoi, 91),
                (Rejection::Masked, 31),
            ]
        );
        // Reds only here, in the order of detect_blobs's colours.
        assert!(explained
            .rejected
            .iter()
            .all(|r| r.blob.colour == LedColour::Red));
    }

    #[test]
    fn the_word_test_agrees_with_looking_at_every_byte() {
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        for _ in 0..20_000 {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            let t = (state % 200) as u8;
            let bytes: Vec<u8> = (0..24)
                .map(|i| {
                    let v = (state.rotate_left(i * 5) & 0xff) as u8;
                    if i % 3 == 0 {
                        v
                    } else {
                        v / 4
                    }
                })
                .collect();
            let naive = bytes.iter().any(|b| *b > t);
            let fast = any_byte_above(&bytes, t);
            // Exact below 128; above, never a missed byte.
            assert!(
                if t < 128 {
                    fast == naive
                } else {
                    fast || !naive
                },
                "t {t} {bytes:?}"
            );
        }
    }
}
