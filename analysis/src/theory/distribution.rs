//! The distance overhead's distribution with a noisy wind sensor
//! (3.3.3.2): one iteration's distribution S^(1)(t, u) on the lattice,
//! convolved with itself (eq. 3.15) until every run has come the upwind
//! distance (eq. 3.17), the runs that got there collected iteration by
//! iteration.

use std::collections::HashMap;

use serde::Serialize;

use super::{Grid, LaminarModel, TheoryError};

/// Histogram bins of d_o, this wide.
const BIN_WIDTH: f64 = 0.001;
/// Lattice values below this are dropped (and counted in
/// [`OverheadDistribution::unresolved`]): the thesis's "values ... zero or
/// very small".
const NEGLIGIBLE: f64 = 1e-15;
/// The computation ends when less than this is still under way.
const UNDER_WAY: f64 = 1e-10;
/// Or after this many iterations.
const MAX_ITERATIONS: usize = 2000;

/// The distance overhead of whole runs under a [`LaminarModel`] with its
/// noisy wind sensor, as Figures 3.13, 3.15 and 3.16 shade it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct OverheadDistribution {
    /// The probability of a successful run with d_o in bin `k`, `[1 + k
    /// w, 1 + (k + 1) w)`, `w` = [`OverheadDistribution::bin_width`]; the
    /// bins sum to [`OverheadDistribution::success`].
    pub mass: Vec<f64>,
    /// The bins' width.
    pub bin_width: f64,
    /// The probability that a run reaches the source (Figures 3.14, 3.17).
    pub success: f64,
    /// The mean d_o of the successful runs (the figures' solid line);
    /// `None` if no run succeeds.
    pub mean: Option<f64>,
    /// The probability left under way or dropped as negligible when the
    /// computation ended (about 1e-10).
    pub unresolved: f64,
    /// Iterations combined.
    pub iterations: usize,
    /// The lattice it was computed on.
    pub grid: Grid,
}

impl OverheadDistribution {
    /// The density of the successful runs' d_o, per unit of d_o, on bins
    /// of about `bin_width` (a whole number of the computation's), at each
    /// bin's centre.
    pub fn density(&self, bin_width: f64) -> Vec<(f64, f64)> {
        if self.success <= 0.0 {
            return Vec::new();
        }
        let per = (bin_width / self.bin_width).round().max(1.0) as usize;
        let width = self.bin_width * per as f64;
        self.mass
            .chunks(per)
            .enumerate()
            .map(|(k, m)| {
                (
                    1.0 + (k as f64 + 0.5) * width,
                    m.iter().sum::<f64>() / (self.success * width),
                )
            })
            .collect()
    }

    /// The `p`-quantile (0 to 1) of the successful runs' d_o, to a bin.
    pub fn quantile(&self, p: f64) -> Option<f64> {
        if self.success <= 0.0 || !(0.0..=1.0).contains(&p) {
            return None;
        }
        let target = p * self.success;
        let mut sum = 0.0;
        for (k, m) in self.mass.iter().enumerate() {
            sum += m;
            if sum >= target && *m > 0.0 {
                return Some(1.0 + (k as f64 + 0.5) * self.bin_width);
            }
        }
        self.mass
            .iter()
            .rposition(|m| *m > 0.0)
            .map(|k| 1.0 + (k as f64 + 0.5) * self.bin_width)
    }
}

impl LaminarModel {
    /// The distribution of the distance overhead of whole runs, computed
    /// on `grid` as the thesis did (3.3.3.2, "Implementation Issues"),
    /// with the lattice indexed by d_u and d_t - d_u (the same lattice
    /// points; a single iteration's (d_t, d_u) shared among its four
    /// nearest points, which keeps its mean).
    ///
    /// ```
    /// use analysis::theory::{Grid, LaminarModel, TheoryAlgorithm};
    /// let mut model = LaminarModel::thesis(TheoryAlgorithm::Casting { beta_rad: 0.5 });
    /// model.sigma_rad = 0.0;
    /// // An ideal sensor: every run the same, eq. 3.5.
    /// let d = model.distribution(&Grid::REPORT)?;
    /// assert!((d.success - 1.0).abs() < 1e-9);
    /// assert!((d.mean.unwrap() - model.ideal_overhead()).abs() < 2e-3);
    /// # Ok::<(), analysis::theory::TheoryError>(())
    /// ```
    pub fn distribution(&self, grid: &Grid) -> Result<OverheadDistribution, TheoryError> {
        self.validate()?;
        grid.validate()?;
        let step = single_iteration(self, grid);
        Ok(combine(&step, self, grid))
    }
}

/// S^(1) on the lattice: (d_u cell, d_t - d_u cell, probability), the
/// failing iterations left out (eq. 3.13).
struct Step {
    entries: Vec<(i64, i64, f64)>,
    /// Where the lattice ends (the extent, in cells).
    end: i64,
}

fn single_iteration(model: &LaminarModel, grid: &Grid) -> Step {
    let angles = grid.angles(model.sigma_rad);
    let cell = grid.cell_m;
    let end = (grid.extent_m / cell).round() as i64;
    let mut lattice: HashMap<(i64, i64), f64> = HashMap::new();
    let mut deposit = |t: f64, u: f64, p: f64| {
        if !(t < grid.extent_m && u < grid.extent_m) {
            // The thesis's cell (30 m, 30 m): a d_t / d_u of about 1.
            *lattice.entry((end, 0)).or_default() += p;
            return;
        }
        let (fu, fe) = (u.max(-grid.extent_m) / cell, (t - u).max(0.0) / cell);
        let (iu, ie) = (fu.floor(), fe.floor());
        let (wu, we) = (fu - iu, fe - ie);
        let (iu, ie) = (iu as i64, ie as i64);
        for (du, de, w) in [
            (0, 0, (1.0 - wu) * (1.0 - we)),
            (1, 0, wu * (1.0 - we)),
            (0, 1, (1.0 - wu) * we),
            (1, 1, wu * we),
        ] {
            if w > 0.0 {
                *lattice.entry((iu + du, ie + de)).or_default() += p * w;
            }
        }
    };
    for &(a1, p1) in &angles {
        if model.side_only() {
            // The reacquisition depends on alpha2 only through the side:
            // once per side (a representative alpha2 of each).
            let wrong: f64 = angles
                .iter()
                .filter(|(a2, _)| super::model::wrong_side(a1, *a2))
                .map(|a| a.1)
                .sum();
            for (a2, p2) in [(0.0, 1.0 - wrong), (2.0 * a1, wrong)] {
                if p2 > 0.0 {
                    if let Some(it) = model.iteration(a1, a2) {
                        deposit(it.travelled_m, it.upwind_m, p1 * p2);
                    }
                }
            }
            continue;
        }
        for &(a2, p2) in &angles {
            if let Some(it) = model.iteration(a1, a2) {
                deposit(it.travelled_m, it.upwind_m, p1 * p2);
            }
        }
    }
    let mut entries: Vec<(i64, i64, f64)> = lattice
        .into_iter()
        .filter(|(_, p)| *p > NEGLIGIBLE)
        .map(|((u, e), p)| (u, e, p))
        .collect();
    entries.sort_by_key(|e| (e.0, e.1));
    Step { entries, end }
}

/// The runs under way: probabilities on rows `first_row..` (d_u cells)
/// and `width` columns (d_t - d_u cells), row-major.
struct UnderWay {
    first_row: i64,
    rows: usize,
    width: usize,
    p: Vec<f64>,
}

fn combine(step: &Step, model: &LaminarModel, grid: &Grid) -> OverheadDistribution {
    let cell = grid.cell_m;
    let stop_row = (model.upwind_m / cell - 1e-9).ceil() as i64;
    let mut result = OverheadDistribution {
        mass: Vec::new(),
        bin_width: BIN_WIDTH,
        success: 0.0,
        mean: None,
        unresolved: 0.0,
        iterations: 0,
        grid: *grid,
    };
    if step.entries.is_empty() {
        return result;
    }
    let du_min = step.entries.iter().map(|e| e.0).min().unwrap_or(0);
    let du_max = step.entries.iter().map(|e| e.0).max().unwrap_or(0);
    let de_max = step.entries.iter().map(|e| e.1).max().unwrap_or(0) as usize;
    // Rows below this (runs that went downwind) join it: far below the
    // start, and never reached in practice.
    let floor_row = (3 * du_min.min(0)).max(-step.end);
    let mut now = UnderWay {
        first_row: 0,
        rows: 1,
        width: 1,
        p: vec![1.0],
    };
    let mut weighted = 0.0;
    let mut dropped = 0.0;
    let mut under_way = 1.0;
    while under_way > UNDER_WAY && result.iterations < MAX_ITERATIONS {
        result.iterations += 1;
        // The runs under way, on the stride of the convolution's output,
        // so that each entry of S^(1) adds one contiguous shifted copy.
        let width = now.width + de_max;
        let mut padded = vec![0.0; now.rows * width];
        for r in 0..now.rows {
            padded[r * width..r * width + now.width]
                .copy_from_slice(&now.p[r * now.width..(r + 1) * now.width]);
        }
        let out_first = now.first_row + du_min;
        let out_rows = now.rows + (du_max - du_min) as usize;
        // (The last row's shift spills past it into zeros: room for it.)
        let mut out = vec![0.0; out_rows * width + de_max];
        for &(du, de, p) in &step.entries {
            let offset = (du - du_min) as usize * width + de as usize;
            for (o, q) in out[offset..offset + padded.len()].iter_mut().zip(&padded) {
                *o += p * q;
            }
        }
        // Arrived (eq. 3.17): collected; the rest goes on.
        let mut next_first = i64::MAX;
        let mut next_last = i64::MIN;
        let mut next_width = 0;
        under_way = 0.0;
        for r in 0..out_rows {
            let row = out_first + r as i64;
            let values = &mut out[r * width..(r + 1) * width];
            if row >= stop_row {
                let u = row as f64 * cell;
                for (c, m) in values.iter().enumerate() {
                    if *m > 0.0 {
                        let d_o = (u + c as f64 * cell) / u;
                        let bin = ((d_o - 1.0) / BIN_WIDTH).floor().max(0.0) as usize;
                        if bin >= result.mass.len() {
                            result.mass.resize(bin + 1, 0.0);
                        }
                        result.mass[bin] += m;
                        result.success += m;
                        weighted += m * d_o;
                    }
                }
                continue;
            }
            for (c, m) in values.iter_mut().enumerate() {
                if *m <= 0.0 {
                    continue;
                }
                if *m < NEGLIGIBLE {
                    dropped += *m;
                    *m = 0.0;
                    continue;
                }
                under_way += *m;
                let row = row.max(floor_row);
                next_first = next_first.min(row);
                next_last = next_last.max(row);
                next_width = next_width.max(c + 1);
            }
        }
        if under_way <= 0.0 {
            break;
        }
        let rows = (next_last - next_first + 1) as usize;
        let mut p = vec![0.0; rows * next_width];
        for r in 0..out_rows {
            let row = out_first + r as i64;
            if row >= stop_row {
                continue;
            }
            let into = (row.max(floor_row) - next_first) as usize;
            if into >= rows {
                continue;
            }
            for c in 0..next_width {
                p[into * next_width + c] += out[r * width + c];
            }
        }
        now = UnderWay {
            first_row: next_first,
            rows,
            width: next_width,
            p,
        };
    }
    result.unresolved = under_way.max(0.0) + dropped;
    result.mean = (result.success > 0.0).then(|| weighted / result.success);
    result
}
