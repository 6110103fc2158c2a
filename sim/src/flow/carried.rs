//! The filament plume in a wind that varies over the arena.

use std::f64::consts::TAU;

use datasets::{Obstacle, ObstacleHeight, Source};
use rand::RngExt;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

use crate::config::SimConfig;
use crate::plume::{FilamentParameters, CUTOFF_WIDTHS};
use crate::wind::WindField;

use super::SLOWEST_AIR_M_S;

/// Filaments this far beyond the arena's walls have left the tunnel.
const BEYOND_WALLS_M: f64 = 1.0;

#[derive(Debug, Clone, Copy)]
struct Carried {
    /// Where it is across the floor.
    xy: [f64; 2],
    /// Its height above the sensors', as far as drawn.
    z: f64,
    /// Variance of its height's walk since last drawn (drawn lazily: the
    /// height moves nothing else).
    z_variance: f64,
    birth_step: u64,
}

/// Farrell's filament plume (the model of [`crate::FilamentPlume`]) in a
/// wind that varies over the arena.
///
/// Each filament moves every step by the wind where it is, its random walk
/// and the eddies there (a walk of variance 2 K dt for the eddy
/// diffusivity K), so the plume bends around a tall obstacle, meanders
/// with the wake's gusts and spreads (dilutes) in its turbulence. A move
/// that would take it into a tall obstacle is not made. A filament's
/// width grows with age as in the uniform plume. Its height walks by the
/// model's random walk alone, drawn lazily like the uniform plume's: the
/// eddies shed by a tall obstacle stand upright and mix the air across
/// the floor, not up and down.
///
/// The uniform plume finds a query's filaments by birth order; here birth
/// order says nothing of place, so the filaments are binned on a grid of
/// cells as wide as a filament's reach (rebuilt at the first query after a
/// step), and a query visits the cells its reach touches.
#[derive(Debug, Clone)]
pub struct CarriedPlume {
    model: FilamentParameters,
    filaments: Vec<Carried>,
    step: u64,
    /// Filaments owed to the emission rate (fractional part carried over).
    due: f64,
    /// The floor filaments stay on: (x0, y0, x1, y1).
    bounds: [f64; 4],
    max_age_steps: u64,
    /// The tall obstacles, which filaments do not enter.
    solids: Vec<Obstacle>,
    bins: Bins,
    /// A query's filaments (kept to save the allocation).
    scratch: Vec<usize>,
}

/// Filaments by cell: cell c holds `order[start[c]..start[c + 1]]`.
#[derive(Debug, Clone, Default)]
struct Bins {
    /// Built for this step (0: never).
    built_at: u64,
    cell_m: f64,
    columns: usize,
    rows: usize,
    start: Vec<u32>,
    order: Vec<u32>,
}

impl CarriedPlume {
    /// Where new filaments are emitted (a moving source moves it).
    pub(crate) fn source_mut(&mut self) -> &mut Source {
        &mut self.model.source
    }

    /// The plume of `model` in `config`'s arena among its tall obstacles,
    /// empty. A filament lives at most as long as the slowest air the
    /// warm-up counts with takes down the whole arena: a field with a
    /// recirculation (a CFD file's) could otherwise keep filaments forever.
    pub(crate) fn new(model: FilamentParameters, config: &SimConfig) -> Self {
        let (l, w) = (config.arena.length_m, config.arena.width_m);
        let max_age_s = l / SLOWEST_AIR_M_S;
        CarriedPlume {
            max_age_steps: (max_age_s / model.dt).ceil() as u64,
            model,
            filaments: Vec::new(),
            step: 0,
            due: 0.0,
            bounds: [
                -BEYOND_WALLS_M,
                -BEYOND_WALLS_M,
                l + BEYOND_WALLS_M,
                w + BEYOND_WALLS_M,
            ],
            solids: config
                .obstacles
                .iter()
                .filter(|o| o.height() == ObstacleHeight::Tall)
                .copied()
                .collect(),
            bins: Bins::default(),
            scratch: Vec::new(),
        }
    }

    /// Filaments alive.
    pub fn len(&self) -> usize {
        self.filaments.len()
    }

    /// True before the first filament is emitted.
    pub fn is_empty(&self) -> bool {
        self.filaments.is_empty()
    }

    fn width(&self, f: &Carried) -> f64 {
        self.model
            .width((self.step - f.birth_step) as f64 * self.model.dt)
    }

    /// Moves every filament on by one step of `wind`, drops those that
    /// left the floor or lived too long, and emits the step's new ones.
    pub(crate) fn step(&mut self, wind: &WindField, rng: &mut ChaCha8Rng) {
        self.step += 1;
        let dt = self.model.dt;
        let walk_variance = self.model.walk_sd_per_step.powi(2);
        let drift = self.model.drift_per_m;
        let solids = &self.solids;
        for f in &mut self.filaments {
            let (air, diffusivity) = wind.air_and_diffusivity(f.xy[0], f.xy[1]);
            let variance = walk_variance + 2.0 * diffusivity * dt;
            let sd = variance.sqrt();
            let mut next = [
                f.xy[0] + air.velocity[0] * dt,
                f.xy[1] + air.velocity[1] * dt,
            ];
            if drift != 0.0 {
                // The plume's own drift: across per metre the air carries it along x.
                next[1] += drift * air.velocity[0] * dt;
            }
            if sd > 0.0 {
                let nx: f64 = StandardNormal.sample(rng);
                let ny: f64 = StandardNormal.sample(rng);
                next[0] += sd * nx;
                next[1] += sd * ny;
            }
            let enters =
                |o: &Obstacle| o.contains(next[0], next[1]) && !o.contains(f.xy[0], f.xy[1]);
            if !solids.iter().any(enters) {
                f.xy = next;
            }
            f.z_variance += walk_variance;
        }
        let [x0, y0, x1, y1] = self.bounds;
        let (now, max_age) = (self.step, self.max_age_steps);
        self.filaments.retain(|f| {
            let [x, y] = f.xy;
            x >= x0 && x <= x1 && y >= y0 && y <= y1 && now - f.birth_step <= max_age
        });
        self.due += self.model.rate_hz * dt;
        let source: Source = self.model.source;
        while self.due >= 1.0 {
            self.due -= 1.0;
            // Uniform over the disc: radius by the square root.
            let r = source.radius_m * rng.random::<f64>().sqrt();
            let phi = TAU * rng.random::<f64>();
            self.filaments.push(Carried {
                xy: [source.x + r * phi.cos(), source.y + r * phi.sin()],
                z: 0.0,
                z_variance: 0.0,
                birth_step: self.step,
            });
        }
    }

    /// How far a filament can reach now: the oldest (widest) filament's
    /// cut-off (filaments are kept in birth order).
    fn reach(&self) -> f64 {
        self.filaments
            .first()
            .map_or(0.0, |f| CUTOFF_WIDTHS * self.width(f))
    }

    /// Bins the filaments for this step's queries, once.
    fn bin(&mut self) {
        if self.bins.built_at == self.step {
            return;
        }
        let [x0, y0, x1, y1] = self.bounds;
        let cell = self.reach().max(0.05);
        let columns = ((x1 - x0) / cell).ceil().max(1.0) as usize;
        let rows = ((y1 - y0) / cell).ceil().max(1.0) as usize;
        let bins = &mut self.bins;
        bins.built_at = self.step;
        bins.cell_m = cell;
        bins.columns = columns;
        bins.rows = rows;
        bins.start.clear();
        bins.start.resize(columns * rows + 1, 0);
        let cell_of = |xy: [f64; 2]| {
            let c = (((xy[0] - x0) / cell) as usize).min(columns - 1);
            let r = (((xy[1] - y0) / cell) as usize).min(rows - 1);
            r * columns + c
        };
        for f in &self.filaments {
            bins.start[cell_of(f.xy) + 1] += 1;
        }
        for c in 1..bins.start.len() {
            bins.start[c] += bins.start[c - 1];
        }
        bins.order.clear();
        bins.order.resize(self.filaments.len(), 0);
        let mut fill: Vec<u32> = bins.start[..columns * rows].to_vec();
        for (i, f) in self.filaments.iter().enumerate() {
            let c = cell_of(f.xy);
            bins.order[fill[c] as usize] = i as u32;
            fill[c] += 1;
        }
    }

    /// Indices of the filaments in the cells within `reach` of (x, y), cell by cell.
    fn near(&self, x: f64, y: f64, reach: f64) -> impl Iterator<Item = usize> + '_ {
        let b = &self.bins;
        let [x0, y0, ..] = self.bounds;
        let span = |v: f64, origin: f64, n: usize| {
            let lo = ((v - reach - origin) / b.cell_m).floor().max(0.0) as usize;
            let hi = ((v + reach - origin) / b.cell_m).floor().max(0.0) as usize;
            lo.min(n)..(hi + 1).min(n)
        };
        let columns = span(x, x0, b.columns);
        span(y, y0, b.rows).flat_map(move |r| {
            let cells = r * b.columns + columns.start..r * b.columns + columns.end;
            let range = b.start[cells.start] as usize..b.start[cells.end] as usize;
            b.order[range].iter().map(|&i| i as usize)
        })
    }

    /// Brings a filament's height up to now.
    fn draw_height(f: &mut Carried, rng: &mut ChaCha8Rng) {
        if f.z_variance > 0.0 {
            let n: f64 = StandardNormal.sample(rng);
            f.z += f.z_variance.sqrt() * n;
            f.z_variance = 0.0;
        }
    }

    /// One filament's concentration at (x, y, 0).
    fn contribution(&self, f: &Carried, x: f64, y: f64) -> f64 {
        let w = self.width(f);
        let (dx, dy) = (f.xy[0] - x, f.xy[1] - y);
        let d2 = dx * dx + dy * dy + f.z * f.z;
        let w2 = w * w;
        if d2 < CUTOFF_WIDTHS * CUTOFF_WIDTHS * w2 {
            self.model.particles / (w2 * w) * (-d2 / w2).exp()
        } else {
            0.0
        }
    }

    /// Concentration at (x, y), at the sensors' height.
    pub(crate) fn concentration(&mut self, x: f64, y: f64, rng: &mut ChaCha8Rng) -> f64 {
        self.bin();
        let reach = self.reach();
        let mut near = std::mem::take(&mut self.scratch);
        near.clear();
        near.extend(self.near(x, y, reach));
        let mut c = 0.0;
        for &i in &near {
            let (dx, dy) = (self.filaments[i].xy[0] - x, self.filaments[i].xy[1] - y);
            if dx * dx + dy * dy >= reach * reach {
                continue;
            }
            Self::draw_height(&mut self.filaments[i], rng);
            c += self.contribution(&self.filaments[i], x, y);
        }
        self.scratch = near;
        c
    }

    /// The concentration at (x, y) summed over every filament, every
    /// height drawn first: the plain computation the binned
    /// [`crate::Plume::concentration`] must agree with (used by the tests).
    #[doc(hidden)]
    pub fn concentration_exhaustive(&mut self, x: f64, y: f64, rng: &mut ChaCha8Rng) -> f64 {
        for f in &mut self.filaments {
            Self::draw_height(f, rng);
        }
        self.filaments
            .iter()
            .map(|f| {
                let w = self.width(f);
                let d2 = (f.xy[0] - x).powi(2) + (f.xy[1] - y).powi(2) + f.z.powi(2);
                self.model.particles / w.powi(3) * (-d2 / (w * w)).exp()
            })
            .sum()
    }

    /// Lateral (y) positions of the filaments whose centre is now within
    /// `half_band_m` of the cross-section at `x`: samples of the plume's
    /// cross-wind profile.
    pub fn lateral_positions_at(&self, x: f64, half_band_m: f64, out: &mut Vec<f64>) {
        out.extend(
            self.filaments
                .iter()
                .filter(|f| (f.xy[0] - x).abs() <= half_band_m)
                .map(|f| f.xy[1]),
        );
    }
}
