//! Odor plumes: the thesis's filament model (2.2.3, after Farrell et al.)
//! and the theory's straight binary plume (3.3.1). The filament plume in
//! a wind that varies over the arena is [`crate::flow`]'s
//! [`CarriedPlume`]: this file's fast queries rely on a uniform wind.

use std::collections::VecDeque;
use std::f64::consts::TAU;

use rand::RngExt;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

use datasets::Source;

use crate::config::{PlumeConfig, SimConfig, StraightProfile};
use crate::flow::CarriedPlume;
use crate::wind::WindField;

/// A filament contributes nothing measurable beyond this many widths
/// (exp(-36) ~ 2e-16 of its peak).
pub(crate) const CUTOFF_WIDTHS: f64 = 6.0;
/// How many walk standard deviations a filament may stray from its birth
/// order position before a query misses it (probability ~ 1e-9).
const WALK_SDS: f64 = 6.0;

/// A plume the simulator can query.
#[derive(Debug, Clone)]
pub enum Plume {
    /// Farrell's filament plume.
    Filament(FilamentPlume),
    /// The theory's straight binary plume.
    Straight(StraightPlume),
    /// Farrell's filament plume carried by a wind that varies over the arena.
    Carried(CarriedPlume),
}

impl Plume {
    /// The plume of a configuration, empty (no filament emitted yet): the
    /// filament plume carried by the flow where the configuration's wind
    /// varies over the arena.
    pub fn from_config(config: &SimConfig) -> Self {
        let plume = Plume::new(
            &config.plume,
            config.source_disc(),
            config.dt_s,
            config.arena.length_m,
        );
        match plume {
            Plume::Filament(uniform) if !crate::flow::is_uniform(config) => {
                Plume::Carried(CarriedPlume::new(uniform.parameters(), config))
            }
            plume => plume,
        }
    }

    /// A plume of the model `config` from `source` in a uniform wind,
    /// stepped every `dt` seconds; filaments past `arena_length_m` are dropped.
    pub fn new(config: &PlumeConfig, source: Source, dt: f64, arena_length_m: f64) -> Self {
        match *config {
            PlumeConfig::Filament {
                rate_hz,
                initial_width_m,
                sigma_p_m_s,
                gamma_m2_s,
                particles,
                drift_per_m,
            } => Plume::Filament(FilamentPlume {
                filaments: VecDeque::new(),
                source,
                rate_hz,
                initial_width_m,
                walk_sd_per_step: sigma_p_m_s * dt,
                gamma_m2_s,
                particles,
                drift_per_m,
                dt,
                step: 0,
                due: 0.0,
                drop_beyond_x: arena_length_m + 1.0,
                shapes: Vec::new(),
                near: Vec::new(),
            }),
            PlumeConfig::Straight { width_m, profile } => Plume::Straight(StraightPlume {
                source,
                width_m,
                profile,
            }),
        }
    }

    /// The concentration this model calls "in plume": what the odor
    /// sensor's default gain maps to the thesis's threshold margin of 100
    /// counts (see [`crate::OdorSensorConfig::gain`]).
    pub fn default_threshold(&self) -> f64 {
        match self {
            Plume::Filament(_) | Plume::Carried(_) => FilamentPlume::DEFAULT_THRESHOLD,
            Plume::Straight(_) => 0.5,
        }
    }

    /// Moves the source's centre to (x, y): filaments are emitted there
    /// from the next step on (a moving source, thesis 5.3).
    pub fn move_source(&mut self, x: f64, y: f64) {
        let source = match self {
            Plume::Filament(p) => &mut p.source,
            Plume::Carried(p) => p.source_mut(),
            Plume::Straight(p) => &mut p.source,
        };
        (source.x, source.y) = (x, y);
    }

    /// Advances the plume by one step (the wind field has already moved).
    pub fn step(&mut self, wind: &WindField, rng: &mut ChaCha8Rng) {
        match self {
            Plume::Filament(p) => p.step(wind, rng),
            Plume::Carried(p) => p.step(wind, rng),
            Plume::Straight(_) => {}
        }
    }

    /// Concentration at arena point (x, y), at the sensors' height.
    pub fn concentration(&mut self, x: f64, y: f64, wind: &WindField, rng: &mut ChaCha8Rng) -> f64 {
        match self {
            Plume::Filament(p) => p.concentration(x, y, wind, rng),
            Plume::Carried(p) => p.concentration(x, y, rng),
            Plume::Straight(p) => p.concentration(x, y, wind),
        }
    }
}

/// The filament model's parameters, which the uniform and the carried
/// plume share.
#[derive(Debug, Clone, Copy)]
pub(crate) struct FilamentParameters {
    pub(crate) source: Source,
    pub(crate) rate_hz: f64,
    pub(crate) initial_width_m: f64,
    pub(crate) walk_sd_per_step: f64,
    pub(crate) gamma_m2_s: f64,
    pub(crate) particles: f64,
    pub(crate) drift_per_m: f64,
    pub(crate) dt: f64,
}

impl FilamentParameters {
    /// A filament's width at `age_s`: w^2 = w0^2 + gamma * age.
    pub(crate) fn width(&self, age_s: f64) -> f64 {
        (self.initial_width_m.powi(2) + self.gamma_m2_s * age_s).sqrt()
    }
}

#[derive(Debug, Clone)]
struct Filament {
    /// Birth position minus the air's displacement at birth: the position
    /// now is this + the displacement now + the walk.
    origin: [f64; 3],
    /// The source centre's x minus the air's x displacement at birth:
    /// monotone in birth order, so filaments can be binary-searched by it.
    key_x: f64,
    walk: [f64; 3],
    walk_step: u64,
    birth_step: u64,
}

/// Farrell's filament plume.
///
/// # The filament model as implemented
/// The source emits `rate_hz` filaments per second, each starting at a
/// uniformly random point of the source disc (at the sensors' height, z = 0)
/// with width w0. Every step a filament moves with the wind and by a random
/// walk, `p += a dt + v`, v three independent N(0, (sigma_p dt)^2): the
/// thesis gives sigma_p = 0.1 "m" per step, but that would spread the plume
/// metres wide within seconds; read as a velocity (0.1 m/s times dt) it gives
/// the ~35 cm plume width 14 m downwind that its Table 3.2 reports (checked
/// in the tests). The width grows as dw/dt = gamma / (2 w), i.e.
/// w^2 = w0^2 + gamma * age (eq. 2.10 with its dt restored). A filament adds
/// `s / w^3 * exp(-|u - p|^2 / w^2)` to the concentration at u (eq. 2.12 as
/// corrected in the notes).
///
/// # Why it is fast
/// Two observations make a query cost a few hundred filaments instead of
/// the ~1 500 alive, and make a step cost nothing per filament:
/// - The wind is uniform, so every filament's advection is the same shared
///   displacement; only the random walk is its own. A random walk's
///   increments are independent Gaussians, so a filament's walk is advanced
///   lazily, only when a query needs it, by one draw of N(0, k (sigma_p dt)^2)
///   for the k steps since its last update: the same distribution as k
///   single steps.
/// - Filaments are kept in birth order, which (with the wind always blowing
///   downwind) is x order up to the source radius and the walk. That is the
///   spatial binning: a query finds the birth range that can be near it by
///   binary search and visits only that.
#[derive(Debug, Clone)]
pub struct FilamentPlume {
    filaments: VecDeque<Filament>,
    source: Source,
    rate_hz: f64,
    initial_width_m: f64,
    walk_sd_per_step: f64,
    gamma_m2_s: f64,
    particles: f64,
    /// The plume's own sideways drift per metre downwind.
    drift_per_m: f64,
    dt: f64,
    step: u64,
    /// Filaments owed to the emission rate (fractional part carried over).
    due: f64,
    drop_beyond_x: f64,
    /// A filament's shape by its age in steps, filled as queries reach
    /// older ones: every filament of an age has the same width, so a
    /// query looks it up instead of taking a square root per filament.
    shapes: Vec<Shape>,
    /// A query's filaments within the cutoff, (squared distance, shape):
    /// kept between queries so that none allocates.
    near: Vec<(f64, Shape)>,
}

/// What a query needs of a filament's width, computed once per age.
#[derive(Debug, Clone, Copy)]
struct Shape {
    /// Squared width.
    w2: f64,
    /// Peak concentration, s / w^3.
    peak: f64,
    /// Squared distance beyond which it contributes nothing measurable.
    cutoff2: f64,
}

impl FilamentPlume {
    /// The default "in plume" threshold: the concentration at which the
    /// time-averaged binary plume 14 m downwind is 35 cm wide, the width w
    /// of the thesis's Table 3.2 (measured by `plume_profile`; checked in
    /// the tests). The thesis's own c = 100 is in Webots' units, which it
    /// does not give: with s = 8.3e9 and widths in metres, 100 would count a
    /// robot 60 cm from the centre line as in the plume (a 1.3 m wide band).
    /// 2e13 is also what the mean field predicts: the filaments' mean
    /// concentration, rate/U * s pi^(3/2) / (2 pi sd_y sd_z) ~ 6.6e13 on the
    /// centre line, falls to 2e13 at 17.7 cm.
    pub const DEFAULT_THRESHOLD: f64 = 2.0e13;

    /// Filaments alive.
    pub fn len(&self) -> usize {
        self.filaments.len()
    }

    /// True before the first filament is emitted.
    pub fn is_empty(&self) -> bool {
        self.filaments.is_empty()
    }

    /// Its model's parameters.
    pub(crate) fn parameters(&self) -> FilamentParameters {
        FilamentParameters {
            source: self.source,
            rate_hz: self.rate_hz,
            initial_width_m: self.initial_width_m,
            walk_sd_per_step: self.walk_sd_per_step,
            gamma_m2_s: self.gamma_m2_s,
            particles: self.particles,
            drift_per_m: self.drift_per_m,
            dt: self.dt,
        }
    }

    /// The displacement every filament shares since time 0: the air's,
    /// and across the wind the plume's own drift along the air's x travel
    /// (exactly the air's where there is none).
    fn carried(&self, wind: &WindField) -> [f64; 2] {
        let a = wind.advected();
        if self.drift_per_m == 0.0 {
            a
        } else {
            [a[0], a[1] + self.drift_per_m * a[0]]
        }
    }

    fn step(&mut self, wind: &WindField, rng: &mut ChaCha8Rng) {
        self.step += 1;
        let a = self.carried(wind);
        while let Some(f) = self.filaments.front() {
            if f.key_x + a[0] > self.drop_beyond_x {
                self.filaments.pop_front();
            } else {
                break;
            }
        }
        self.due += self.rate_hz * self.dt;
        while self.due >= 1.0 {
            self.due -= 1.0;
            // Uniform over the disc: radius by the square root.
            let r = self.source.radius_m * rng.random::<f64>().sqrt();
            let phi = TAU * rng.random::<f64>();
            let (x, y) = (self.source.x + r * phi.cos(), self.source.y + r * phi.sin());
            self.filaments.push_back(Filament {
                origin: [x - a[0], y - a[1], 0.0],
                key_x: self.source.x - a[0],
                walk: [0.0; 3],
                walk_step: self.step,
                birth_step: self.step,
            });
        }
    }

    fn width(&self, f: &Filament) -> f64 {
        self.width_at_age(self.step - f.birth_step)
    }

    /// The width of every filament `age_steps` steps old.
    fn width_at_age(&self, age_steps: u64) -> f64 {
        let age = age_steps as f64 * self.dt;
        (self.initial_width_m.powi(2) + self.gamma_m2_s * age).sqrt()
    }

    /// Fills [`Self::shapes`] up to filaments `oldest_steps` old.
    fn extend_shapes(&mut self, oldest_steps: u64) {
        while self.shapes.len() as u64 <= oldest_steps {
            let w = self.width_at_age(self.shapes.len() as u64);
            let w2 = w * w;
            self.shapes.push(Shape {
                w2,
                peak: self.particles / (w2 * w),
                cutoff2: CUTOFF_WIDTHS * CUTOFF_WIDTHS * w2,
            });
        }
    }

    /// Brings a filament's random walk up to the current step; returns it.
    #[inline(always)]
    fn advance_walk(
        f: &mut Filament,
        now: u64,
        sd_per_step: f64,
        rng: &mut ChaCha8Rng,
    ) -> [f64; 3] {
        let k = now - f.walk_step;
        if k > 0 && sd_per_step > 0.0 {
            // sqrt(1) is 1 exactly: the common case skips the root.
            let sd = if k == 1 {
                sd_per_step
            } else {
                sd_per_step * (k as f64).sqrt()
            };
            for w in &mut f.walk {
                let n: f64 = StandardNormal.sample(rng);
                *w += sd * n;
            }
        }
        f.walk_step = now;
        f.walk
    }

    /// Indices of filaments that may be within `reach` of x, by birth order.
    fn candidates(&self, x: f64, reach: f64, wind: &WindField) -> std::ops::Range<usize> {
        let Some(oldest) = self.filaments.front() else {
            return 0..0;
        };
        let age_steps = (self.step - oldest.birth_step) as f64;
        let slack = self.source.radius_m
            + WALK_SDS * self.walk_sd_per_step * age_steps.sqrt()
            + CUTOFF_WIDTHS * self.width(oldest)
            + reach;
        let ax = wind.advected()[0];
        // key_x + ax decreases along the deque (older filaments are further downwind).
        let start = self.filaments.partition_point(|f| f.key_x + ax > x + slack);
        let end = self
            .filaments
            .partition_point(|f| f.key_x + ax >= x - slack);
        start..end.max(start)
    }

    fn concentration(&mut self, x: f64, y: f64, wind: &WindField, rng: &mut ChaCha8Rng) -> f64 {
        let range = self.candidates(x, 0.0, wind);
        if range.is_empty() {
            return 0.0;
        }
        let a = self.carried(wind);
        let (now, sd) = (self.step, self.walk_sd_per_step);
        // The oldest candidate is the first (birth order).
        self.extend_shapes(now - self.filaments[range.start].birth_step);
        let shapes = &self.shapes;
        // The deque's two halves as plain slices: no index wrapping per filament.
        let (front, back) = self.filaments.as_mut_slices();
        let split = front.len();
        let halves = [
            &mut front[range.start.min(split)..range.end.min(split)],
            &mut back[range.start.max(split) - split..range.end.max(split) - split],
        ];
        // Two passes: the walks (a chain of random draws) first, then the
        // exponentials of the filaments near enough, in the same order, so
        // that neither waits on the other.
        let near = &mut self.near;
        near.clear();
        for half in halves {
            for f in half.iter_mut() {
                let shape = shapes[(now - f.birth_step) as usize];
                // The walk comes back in registers, not read back from memory
                // just written (a stalled store-to-load forward).
                let walk = Self::advance_walk(f, now, sd, rng);
                let dx = f.origin[0] + a[0] + walk[0] - x;
                let dy = f.origin[1] + a[1] + walk[1] - y;
                let dz = f.origin[2] + walk[2];
                let d2 = dx * dx + dy * dy + dz * dz;
                if d2 < shape.cutoff2 {
                    near.push((d2, shape));
                }
            }
        }
        let mut c = 0.0;
        for &(d2, shape) in near.iter() {
            c += shape.peak * (-d2 / shape.w2).exp();
        }
        c
    }

    /// The concentration at (x, y) summed over every filament, with every
    /// walk brought up to date first: the plain O(filaments) computation the
    /// binned [`Plume::concentration`] must agree with (used by the tests).
    #[doc(hidden)]
    pub fn concentration_exhaustive(
        &mut self,
        x: f64,
        y: f64,
        wind: &WindField,
        rng: &mut ChaCha8Rng,
    ) -> f64 {
        let a = self.carried(wind);
        let (now, sd) = (self.step, self.walk_sd_per_step);
        let mut c = 0.0;
        for i in 0..self.filaments.len() {
            let w = self.width(&self.filaments[i]);
            let f = &mut self.filaments[i];
            Self::advance_walk(f, now, sd, rng);
            let p = [
                f.origin[0] + a[0] + f.walk[0],
                f.origin[1] + a[1] + f.walk[1],
                f.origin[2] + f.walk[2],
            ];
            let d2 = (p[0] - x).powi(2) + (p[1] - y).powi(2) + p[2].powi(2);
            c += self.particles / w.powi(3) * (-d2 / (w * w)).exp();
        }
        c
    }

    /// Lateral (y) positions of the filaments whose centre is now within
    /// `half_band_m` of the cross-section at `x`: samples of the plume's
    /// cross-wind profile.
    pub fn lateral_positions_at(
        &mut self,
        x: f64,
        half_band_m: f64,
        wind: &WindField,
        rng: &mut ChaCha8Rng,
        out: &mut Vec<f64>,
    ) {
        let range = self.candidates(x, half_band_m, wind);
        let a = self.carried(wind);
        let (now, sd) = (self.step, self.walk_sd_per_step);
        for i in range {
            let f = &mut self.filaments[i];
            Self::advance_walk(f, now, sd, rng);
            if (f.origin[0] + a[0] + f.walk[0] - x).abs() <= half_band_m {
                out.push(f.origin[1] + a[1] + f.walk[1]);
            }
        }
    }
}

/// The theory's plume: a band of constant width from the source downwind
/// along the mean wind, concentration 1 inside and 0 outside.
#[derive(Debug, Clone, Copy)]
pub struct StraightPlume {
    source: Source,
    width_m: f64,
    profile: StraightProfile,
}

impl StraightPlume {
    fn concentration(&self, x: f64, y: f64, wind: &WindField) -> f64 {
        let d = wind.mean_direction();
        let (dx, dy) = (x - self.source.x, y - self.source.y);
        let along = dx * d.cos() + dy * d.sin();
        let across = -dx * d.sin() + dy * d.cos();
        if along >= 0.0 && across.abs() <= self.width_m / 2.0 {
            match self.profile {
                StraightProfile::Flat => 1.0,
                StraightProfile::Parabolic => 1.0 - (2.0 * across / self.width_m).powi(2),
            }
        } else {
            0.0
        }
    }
}
