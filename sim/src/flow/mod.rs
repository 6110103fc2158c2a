//! The air where it is not the same everywhere: the built-in flow around
//! tall obstacles and a gridded field read from a file, with their
//! turbulence; and the filament plume such a field carries.
//!
//! # What the field is at a point
//! A mean wind that depends on the place ([`potential`]: inviscid flow
//! around each tall obstacle as an elliptic cylinder, superposed; or
//! [`grid`]: bilinear in a file's grid), turned by the tunnel's shared
//! direction fluctuation, plus turbulence of a standard deviation sigma
//! per component that depends on the place (a bluff body's [`wake`], or the
//! file's column). Half of sigma's variance is coherent: one
//! Ornstein-Uhlenbeck gust per wake (the wake's swing as it sheds
//! vortices) or one for the whole file, which every filament and robot in
//! it feels together, so the plume meanders. The other half is eddies
//! smaller than the plume: a filament diffuses by it (eddy diffusivity K =
//! (sigma^2 / 2) tau, Taylor's, with tau the gust's correlation time) and
//! each wind reading meets its own.
//!
//! # What it does not capture
//! No vortices are resolved (the wake's swing is a random process, not a
//! Karman street), the flow is two-dimensional (the obstacles are tall;
//! the plume's height only diffuses), the walls are not in the potential
//! flow (the blockage of a 4 m tunnel by a 0.6 m obstacle speeds the air
//! beside it by a few percent), several obstacles' disturbances are summed
//! (exact only far apart), and the odor does not change the air. The
//! thesis holds turbulence hard to simulate (3.4.4); this is the shape of
//! its effects (a plume bent round the obstacle, diluted and intermittent
//! behind it, a wind sensor that scatters there), not its detail.

mod carried;
mod potential;
mod wake;

use std::sync::Arc;

use datasets::ObstacleHeight;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

use crate::wind_grid::WindGrid;
pub use carried::CarriedPlume;

use crate::config::{SimConfig, WindFieldConfig};
use crate::error::SimError;
use potential::Body;
use wake::Wake;

/// Correlation time of a file field's gust, seconds: a file gives the
/// turbulence's strength, not its time scale; half a second is the
/// shedding time of a 0.6 m obstacle in the 1 m/s tunnel.
const FILE_GUST_TAU_S: f64 = 0.5;

/// The slowest air the simulator counts on to carry the plume on, m/s:
/// the warm-up takes each stretch of the plume's way at least this fast,
/// and a filament lives at most as long as air this slow takes down the
/// arena.
pub(crate) const SLOWEST_AIR_M_S: f64 = 0.05;

/// The air at one point, now.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LocalAir {
    /// The wind, m/s, with the turbulence's coherent gust in it.
    pub velocity: [f64; 2],
    /// The mean wind's speed there, m/s (without the gust).
    pub mean_speed: f64,
    /// The turbulent velocity's standard deviation per component, m/s
    /// (0: laminar).
    pub turbulence_sd: f64,
}

impl LocalAir {
    /// The air of a uniform field moving at `velocity`.
    pub(crate) fn laminar(velocity: [f64; 2]) -> Self {
        LocalAir {
            velocity,
            mean_speed: velocity[0].hypot(velocity[1]),
            turbulence_sd: 0.0,
        }
    }

    /// The standard deviation per component of the eddies smaller than
    /// the plume (half the turbulence's variance), m/s.
    pub(crate) fn eddy_sd(&self) -> f64 {
        self.turbulence_sd * std::f64::consts::FRAC_1_SQRT_2
    }
}

/// True if `config`'s wind is the same everywhere: the uniform field, or
/// the flow around obstacles with no tall one.
pub(crate) fn is_uniform(config: &SimConfig) -> bool {
    match &config.wind.field {
        WindFieldConfig::Uniform => true,
        WindFieldConfig::AroundObstacles => !config
            .obstacles
            .iter()
            .any(|o| o.height() == ObstacleHeight::Tall),
        WindFieldConfig::File(_) => false,
    }
}

/// How the mean wind varies over the arena.
#[derive(Debug, Clone)]
enum Shape {
    /// Potential flow around the tall obstacles, a wake behind each
    /// (`wakes[k]` behind `bodies[k]`).
    AroundObstacles { bodies: Vec<Body>, wakes: Vec<Wake> },
    /// A file's grid.
    Grid(Arc<WindGrid>),
}

/// A coherent gust: a two-component Ornstein-Uhlenbeck process of unit
/// variance per component.
#[derive(Debug, Clone, Copy)]
struct Gust {
    state: [f64; 2],
    tau_s: f64,
}

/// A field's variation over the arena and its gusts' state.
#[derive(Debug, Clone)]
pub(crate) struct Flow {
    shape: Shape,
    /// One per wake, or one for a file's field.
    gusts: Vec<Gust>,
}

impl Flow {
    /// The flow of `config` where its wind varies over the arena (`None`
    /// where it is uniform), its gusts started from their stationary
    /// distribution. `free` is the wind's mean velocity upwind of
    /// everything; a file not yet read is read now, relative to the
    /// working directory.
    pub(crate) fn from_config(
        config: &SimConfig,
        free: [f64; 2],
        rng: &mut ChaCha8Rng,
    ) -> Result<Option<Flow>, SimError> {
        if is_uniform(config) {
            return Ok(None);
        }
        let direction = free[1].atan2(free[0]);
        let speed = free[0].hypot(free[1]);
        let (shape, taus) = match &config.wind.field {
            WindFieldConfig::File(file) => {
                let grid = match file.grid() {
                    Some(grid) => grid.clone(),
                    None => {
                        file.read(std::path::Path::new(""), &config.arena)
                            .map_err(|source| SimError::WindGrid {
                                configuration: config.label.clone(),
                                source,
                            })?
                    }
                };
                (Shape::Grid(grid), vec![FILE_GUST_TAU_S])
            }
            _ => {
                let bodies: Vec<Body> = config
                    .obstacles
                    .iter()
                    .filter_map(|o| Body::from_obstacle(o, direction))
                    .collect();
                let wakes: Vec<Wake> = bodies
                    .iter()
                    .map(|b| Wake::new(b.centre(), b.half_width(direction), speed))
                    .collect();
                let taus = wakes.iter().map(Wake::tau_s).collect();
                (Shape::AroundObstacles { bodies, wakes }, taus)
            }
        };
        let gusts = taus
            .into_iter()
            .map(|tau_s| Gust {
                state: [normal(rng), normal(rng)],
                tau_s,
            })
            .collect();
        Ok(Some(Flow { shape, gusts }))
    }

    /// Advances the gusts by `dt` (the exact Ornstein-Uhlenbeck update).
    pub(crate) fn step(&mut self, dt: f64, rng: &mut ChaCha8Rng) {
        for g in &mut self.gusts {
            let a = (-dt / g.tau_s).exp();
            let s = (1.0 - a * a).sqrt();
            for c in &mut g.state {
                *c = a * *c + s * normal(rng);
            }
        }
    }

    /// The mean wind at (x, y) in a free stream `free` (the tunnel's wind
    /// now, turned by its fluctuation `deviation` from the mean
    /// direction), each gust's turbulence sd there given to `turbulence`.
    fn mean(
        &self,
        x: f64,
        y: f64,
        free: [f64; 2],
        deviation: f64,
        mut turbulence: impl FnMut(&Gust, f64),
    ) -> [f64; 2] {
        match &self.shape {
            Shape::AroundObstacles { bodies, wakes } => {
                let speed = free[0].hypot(free[1]);
                let along = [free[0] / speed, free[1] / speed];
                let mut v = free;
                for body in bodies {
                    let b = body.velocity(x, y, free);
                    v[0] += b[0] - free[0];
                    v[1] += b[1] - free[1];
                }
                let mut kept = 1.0;
                for (wake, gust) in wakes.iter().zip(&self.gusts) {
                    let w = wake.at(x, y, along);
                    kept *= 1.0 - w.deficit;
                    turbulence(gust, w.intensity * speed);
                }
                [v[0] * kept, v[1] * kept]
            }
            Shape::Grid(grid) => {
                let s = grid.sample(x, y);
                turbulence(&self.gusts[0], s.turbulence_sd);
                let (sin, cos) = deviation.sin_cos();
                let [u, v] = s.velocity;
                [u * cos - v * sin, u * sin + v * cos]
            }
        }
    }

    /// The air at (x, y) (see [`Flow::mean`] for `free` and `deviation`),
    /// and the eddy diffusivity there, m^2/s.
    pub(crate) fn air(&self, x: f64, y: f64, free: [f64; 2], deviation: f64) -> (LocalAir, f64) {
        let mut gust = [0.0; 2];
        let mut variance = 0.0;
        let mut diffusivity = 0.0;
        let mean = self.mean(x, y, free, deviation, |g, sd| {
            if sd > 0.0 {
                let coherent = sd * std::f64::consts::FRAC_1_SQRT_2;
                gust[0] += coherent * g.state[0];
                gust[1] += coherent * g.state[1];
                variance += sd * sd;
                diffusivity += 0.5 * sd * sd * g.tau_s;
            }
        });
        let air = LocalAir {
            velocity: [mean[0] + gust[0], mean[1] + gust[1]],
            mean_speed: mean[0].hypot(mean[1]),
            turbulence_sd: variance.sqrt(),
        };
        (air, diffusivity)
    }

    /// Seconds the mean wind takes from `x0` to `x1` along the line y,
    /// each stretch at least at [`SLOWEST_AIR_M_S`] (a stagnation point
    /// takes not forever).
    pub(crate) fn transit_s(&self, x0: f64, x1: f64, y: f64, free: [f64; 2]) -> f64 {
        const STEP_M: f64 = 0.05;
        let n = ((x1 - x0) / STEP_M).ceil().max(1.0) as usize;
        let dx = (x1 - x0) / n as f64;
        (0..n)
            .map(|k| {
                let x = x0 + (k as f64 + 0.5) * dx;
                let u = self.mean(x, y, free, 0.0, |_, _| {})[0];
                dx / u.max(SLOWEST_AIR_M_S)
            })
            .sum()
    }
}

fn normal(rng: &mut ChaCha8Rng) -> f64 {
    StandardNormal.sample(rng)
}
