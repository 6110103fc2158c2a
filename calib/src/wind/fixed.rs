//! The same estimator in the board's integer arithmetic (a 40 MHz
//! microcontroller without floating point), and the table in the integer
//! form the firmware loads.
//!
//! Number formats:
//! - shares q_i and table means mu: Q24 (`u32`, 2^24 = 1.0);
//! - table standard deviations sigma: Q28 (`u32`, 2^28 = 1.0), at least 1;
//! - angles: binary angles (`u16`, 65536 = 360 degrees, 0.0055 degrees a
//!   unit), so wrapping is the integers' own and every search step of the
//!   second board (22.5 degrees = 4096 down to 0.3515625 degrees = 64) is
//!   exact; the final parabola's offset is rounded to a unit (a lattice of
//!   another number of steps than a power of two, such as the first
//!   board's 36, rounds each lattice angle to the nearest unit);
//! - the cost L: Q24 (`u64`), each term the square of a Q12 ratio (rounded
//!   to nearest; clamped at 4096 sigma, hopeless anyway), summed with
//!   saturation.
//!
//! Linear interpolation of the table: entry k = a >> 10, fraction
//! f = a & 1023 (of 1024), kept unshifted (mu in Q34, sigma in Q38) until
//! the ratio `((q << 10) - mu) << 16 / sigma` gives Q12: one 64-bit
//! division per sensor (the board's class of microcontroller multiplies
//! 32 x 32 -> 64 in one instruction and divides in a few dozen cycles;
//! at most about 95 evaluations an estimate fit its 1 ms).
//!
//! Why so fine: the estimator's cost often has two near-equal minima, and
//! anything that moves the cost by more than a few thousandths picks the
//! other one. Measured on a synthetic board (1 800 held-out samples, before
//! the search ended with a parabola): with 16-bit tables (shares in Q16,
//! sigma in Q20) the cost moved by 0.01-0.05 and 49 estimates (2.7 %) left
//! the floating-point one by more than 0.7 degrees, up to 3.2; with these
//! 32-bit tables none did. With the parabola, over 30 boards and 162 000
//! estimates, 10 do (up to 2.4 degrees), each between two minima whose
//! costs differ by about 0.004. The 32-bit tables are 3 KB of the board's
//! flash.

use super::board::TABLE_ANGLES;
use super::board::{poor_fit, EstimatorOptions};
use super::estimate::SIGMA_A_DEG;
use super::search::{search, Grid, Landscape};
use super::table::WindTable;

/// One in Q24 (shares and means).
pub const Q24_ONE: f64 = (1u64 << 24) as f64;
/// One in Q28 (standard deviations).
pub const Q28_ONE: f64 = (1u64 << 28) as f64;
/// Binary-angle units per degree.
pub const BAM_PER_DEG: f64 = 65536.0 / 360.0;
/// sigma_A in binary-angle units (16 degrees).
const SIGMA_A_BAM: i64 = (SIGMA_A_DEG * BAM_PER_DEG + 0.5) as i64;
const COST_ONE: f64 = (1u64 << 24) as f64;
const RATIO_LIMIT: i64 = 1 << 24;

/// The table as the firmware holds it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FixedTable {
    /// The board's sensors, n.
    pub sensors: usize,
    /// Search units per circle ([`EstimatorOptions::units_per_circle`]:
    /// 1024 on the second board, 36 on the first).
    pub units_per_circle: u32,
    /// Whether the cost holds the prior term.
    pub prior: bool,
    /// Q24 means, `[angle][sensor]`, 64 rows of n.
    pub mu: Vec<Vec<u32>>,
    /// Q28 standard deviations, `[angle][sensor]`, at least 1.
    pub sigma: Vec<Vec<u32>>,
}

fn to_fixed(v: f64, one: f64) -> u32 {
    (v * one).round().clamp(0.0, u32::MAX as f64) as u32
}

impl FixedTable {
    /// The table rounded to the board's formats.
    pub fn from_table(table: &WindTable) -> Self {
        let rows = |rows: &[Vec<f64>], one: f64, least: u32| -> Vec<Vec<u32>> {
            rows.iter()
                .map(|r| r.iter().map(|&v| to_fixed(v, one).max(least)).collect())
                .collect()
        };
        FixedTable {
            sensors: table.sensors,
            units_per_circle: table.estimator.units_per_circle(),
            prior: table.estimator.prior,
            mu: rows(&table.mu, Q24_ONE, 0),
            sigma: rows(&table.sigma, Q28_ONE, 1),
        }
    }

    /// The estimator's options this table runs with (the resolution as
    /// its lattice's step).
    pub fn estimator(&self) -> EstimatorOptions {
        EstimatorOptions {
            resolution_deg: 360.0 / self.units_per_circle as f64,
            prior: self.prior,
        }
    }

    /// The sensor term at binary angle `a`, Q24 (sensors 1..n-1).
    pub fn sensor_term(&self, q: &[u32], a: u16) -> u64 {
        let k = (a >> 10) as usize;
        let n = (k + 1) % TABLE_ANGLES;
        let f = (a & 1023) as i64;
        let lerp = |x: u32, y: u32| ((x as i64) << 10) + (y as i64 - x as i64) * f;
        let mut sum = 0u64;
        for i in 0..self.sensors - 1 {
            let mu = lerp(self.mu[k][i], self.mu[n][i]);
            let sigma = lerp(self.sigma[k][i], self.sigma[n][i]).max(1);
            let z = ratio_q12((((q[i] as i64) << 10) - mu) << 4, sigma);
            sum = sum.saturating_add((z * z) as u64);
        }
        sum
    }
}

/// `num / den` rounded to nearest, in Q12 of whatever `num / den` is
/// (`den` positive), clamped at 4096.
fn ratio_q12(num: i64, den: i64) -> i64 {
    let scaled = num << 12;
    let half = den / 2;
    let z = if scaled >= 0 {
        (scaled + half) / den
    } else {
        (scaled - half) / den
    };
    z.clamp(-RATIO_LIMIT, RATIO_LIMIT)
}

/// Q24 shares of a board's raw readings, as the board computes them from
/// its ADC counts (rounded to nearest).
pub fn normalise_fixed(raw: &[u32]) -> Vec<u32> {
    let sum: u64 = raw.iter().map(|&v| v as u64).sum::<u64>().max(1);
    raw.iter()
        .map(|&v| ((((v as u64) << 24) + sum / 2) / sum) as u32)
        .collect()
}

/// Floating-point shares rounded to Q24 (for recordings that hold the raw
/// values in another unit than the board's ADC counts).
pub fn quantise_shares(q: &[f64]) -> Vec<u32> {
    q.iter().map(|&v| to_fixed(v, Q24_ONE)).collect()
}

/// One fixed-point estimate.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FixedEstimate {
    /// Binary angle (65536 = 360 degrees).
    pub angle: u16,
    /// The best cost, Q24.
    pub confidence_q24: u64,
}

impl FixedEstimate {
    /// The angle in degrees, [0, 360).
    pub fn angle_deg(&self) -> f64 {
        self.angle as f64 / BAM_PER_DEG
    }

    /// The confidence as a plain number (comparable with the floating-point one).
    pub fn confidence(&self) -> f64 {
        self.confidence_q24 as f64 / COST_ONE
    }
}

/// The fixed-point estimator over a sequence of samples.
#[derive(Debug, Clone)]
pub struct FixedEstimator<'a> {
    table: &'a FixedTable,
    grid: Grid,
    poor_fit_q24: u64,
    previous: Option<u16>,
}

impl<'a> FixedEstimator<'a> {
    /// An estimator that has seen no sample yet, run as the table says.
    pub fn new(table: &'a FixedTable) -> Self {
        FixedEstimator {
            table,
            grid: Grid::new(&table.estimator()),
            poor_fit_q24: (poor_fit(table.sensors - 1) * COST_ONE) as u64,
            previous: None,
        }
    }

    /// Estimates the wind angle of Q24 shares `q` (one per sensor).
    pub fn estimate(&mut self, q: &[u32]) -> FixedEstimate {
        let (angle, cost) = search(
            &FixedLandscape {
                table: self.table,
                q,
                poor_fit_q24: self.poor_fit_q24,
            },
            &self.grid,
            self.previous,
        );
        self.previous = Some(angle);
        FixedEstimate {
            angle,
            confidence_q24: cost,
        }
    }
}

/// One sample's cost in the board's integers.
struct FixedLandscape<'a> {
    table: &'a FixedTable,
    q: &'a [u32],
    poor_fit_q24: u64,
}

impl FixedLandscape<'_> {
    /// Binary-angle units in one search unit.
    fn unit_bam(&self) -> f64 {
        65536.0 / self.table.units_per_circle as f64
    }
}

impl Landscape for FixedLandscape<'_> {
    type Angle = u16;
    type Cost = u64;

    fn zero(&self) -> u16 {
        0
    }

    fn moved(&self, a: u16, units: i32) -> u16 {
        // Exact for a power of two of units per circle; otherwise the
        // nearest binary angle (the search then only steps from 0).
        a.wrapping_add((units as f64 * self.unit_bam()).round() as i64 as u16)
    }

    fn cost(&self, a: u16, prior: Option<u16>) -> u64 {
        let p = prior.map_or(0, |p| {
            let d = a.wrapping_sub(p) as i16 as i64;
            let z = ratio_q12(d, SIGMA_A_BAM);
            (z * z) as u64
        });
        p.saturating_add(self.table.sensor_term(self.q, a))
    }

    fn poor(&self, a: u16) -> bool {
        self.table.sensor_term(self.q, a) > self.poor_fit_q24
    }

    fn vertex(&self, centre: u16, left: u64, at: u64, right: u64) -> u16 {
        let (left, at, right) = (left as i128, at as i128, right as i128);
        let curvature = left - 2 * at + right;
        if curvature <= 0 {
            return centre;
        }
        let unit = self.unit_bam() as i128;
        let num = unit * (left - right);
        let den = 2 * curvature;
        let rounded = if num >= 0 {
            (num + den / 2) / den
        } else {
            (num - den / 2) / den
        };
        centre.wrapping_add_signed(rounded.clamp(-unit, unit) as i16)
    }
}
