//! The wind field: the tunnel's wind, constant or with a fluctuating
//! direction, uniform over the arena or varying over it (the flow around
//! tall obstacles, a file's grid: [`crate::flow`]), and the robots'
//! wind-direction sensor.

use rand::RngExt;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

use crate::angle::wrap_angle;
use crate::config::{SimConfig, WindConfig, WindSensorConfig};
use crate::error::SimError;
use crate::flow::{Flow, LocalAir};

/// The standard error of a good wind board's direction (2.1.4: below 4
/// degrees): turbulence that scatters the wind's direction as much halves
/// a reading's confidence.
const BOARD_STANDARD_ERROR_RAD: f64 = 4.0 * std::f64::consts::PI / 180.0;

/// The wind at the current time. Uniform by default (the tunnel's flow is
/// laminar and homogeneous within 0.2 m/s, 2.1.7): the same velocity
/// everywhere, [`WindField::velocity`]. Where the configuration's
/// `wind.field` makes it vary over the arena, [`WindField::air_at`] is the
/// air at a point (its mean wind, turbulence and gusts, see
/// [`crate::flow`]); the tunnel's shared direction fluctuation turns that
/// flow too.
#[derive(Debug, Clone)]
pub struct WindField {
    speed: f64,
    /// Mean direction the air moves towards (radians from +x): the drift's
    /// cross-wind component turns it slightly.
    mean_direction: f64,
    fluctuation_sd: f64,
    tau_s: f64,
    /// Current deviation from the mean direction (Ornstein-Uhlenbeck).
    deviation: f64,
    /// Displacement of the air since time 0, metres: what every filament has
    /// been advected by (the field is uniform, so this is shared).
    advected: [f64; 2],
    /// How it varies over the arena, where it does.
    flow: Option<Box<Flow>>,
}

impl WindField {
    /// The field of `config`, its direction fluctuation started from its
    /// stationary distribution.
    pub fn new(config: &WindConfig, rng: &mut ChaCha8Rng) -> Self {
        let fluctuation_sd = config.direction_sd_deg.to_radians();
        let deviation = if fluctuation_sd > 0.0 {
            let n: f64 = StandardNormal.sample(rng);
            fluctuation_sd * n
        } else {
            0.0
        };
        WindField {
            speed: config.speed_m_s * (1.0 + config.drift_per_m.powi(2)).sqrt(),
            mean_direction: config.drift_per_m.atan(),
            fluctuation_sd,
            tau_s: config.direction_tau_s,
            deviation,
            advected: [0.0, 0.0],
            flow: None,
        }
    }

    /// The field of a whole configuration: [`WindField::new`]'s, and
    /// where `wind.field` varies over the arena, its flow (gusts started
    /// after the direction fluctuation; a grid file not yet read is read
    /// now). A uniform field draws what `new` draws, nothing more.
    pub fn from_config(config: &SimConfig, rng: &mut ChaCha8Rng) -> Result<Self, SimError> {
        let mut field = WindField::new(&config.wind, rng);
        let d = field.mean_direction;
        let free = [field.speed * d.cos(), field.speed * d.sin()];
        field.flow = Flow::from_config(config, free, rng)?.map(Box::new);
        Ok(field)
    }

    /// True if the wind is the same everywhere.
    pub fn is_uniform(&self) -> bool {
        self.flow.is_none()
    }

    /// The air at (x, y) now: its wind (with the turbulence's gust) and
    /// turbulence; in a uniform field [`WindField::velocity`], laminar.
    pub fn air_at(&self, x: f64, y: f64) -> LocalAir {
        self.air_and_diffusivity(x, y).0
    }

    /// The air at (x, y) and the eddy diffusivity a filament meets there, m^2/s.
    pub(crate) fn air_and_diffusivity(&self, x: f64, y: f64) -> (LocalAir, f64) {
        match &self.flow {
            None => (LocalAir::laminar(self.velocity()), 0.0),
            Some(flow) => flow.air(x, y, self.velocity(), self.deviation),
        }
    }

    /// How long the plume runs before the robots start, so that it fills
    /// the arena downwind of the source: [`SimConfig::warm_up_s`] in a
    /// uniform field; in one that varies, the mean wind's time from the
    /// source to the downwind wall along the source's line (at least
    /// [`crate::flow`]'s slowest air, 5 cm/s, on every stretch) plus the same 5 s.
    pub fn warm_up_s(&self, config: &SimConfig) -> f64 {
        match &self.flow {
            None => config.warm_up_s(),
            Some(flow) => {
                let d = self.mean_direction;
                let free = [self.speed * d.cos(), self.speed * d.sin()];
                let source = config.source_disc();
                flow.transit_s(source.x, config.arena.length_m, source.y, free) + 5.0
            }
        }
    }

    /// The mean direction the air moves towards.
    pub fn mean_direction(&self) -> f64 {
        self.mean_direction
    }

    /// The direction the air moves towards now.
    pub fn direction(&self) -> f64 {
        self.mean_direction + self.deviation
    }

    /// The wind vector now, m/s.
    pub fn velocity(&self) -> [f64; 2] {
        let d = self.direction();
        [self.speed * d.cos(), self.speed * d.sin()]
    }

    /// Air displacement since time 0.
    pub fn advected(&self) -> [f64; 2] {
        self.advected
    }

    /// Advances the field by one step.
    pub fn step(&mut self, dt: f64, rng: &mut ChaCha8Rng) {
        let [vx, vy] = self.velocity();
        self.advected[0] += vx * dt;
        self.advected[1] += vy * dt;
        if self.fluctuation_sd > 0.0 {
            // Exact OU update over dt: stationary sd stays fluctuation_sd.
            let a = (-dt / self.tau_s).exp();
            let noise: f64 = StandardNormal.sample(rng);
            self.deviation =
                a * self.deviation + self.fluctuation_sd * (1.0 - a * a).sqrt() * noise;
        }
        if let Some(flow) = &mut self.flow {
            flow.step(dt, rng);
        }
    }
}

/// The wind-direction sensor of eq. 2.14: the wind vector plus independent
/// N(0, sigma_a^2) on each component, reported in the robot frame.
#[derive(Debug, Clone, Copy)]
pub struct WindSensor {
    sigma_a: f64,
    /// The estimator's grid in the robot frame, radians (0: none).
    resolution: f64,
    /// Half-width of a uniform angle error, radians (0: none).
    uniform_error: f64,
    /// The older board's direction-dependent error (`crate::wind_bias`).
    bias: Option<crate::config::WindSensorBias>,
}

/// One reading of the wind sensor.
#[derive(Debug, Clone, Copy)]
pub struct WindMeasurement {
    /// Direction the wind comes from, radians counter-clockwise from the
    /// robot's forward axis (the run log's convention).
    pub from_robot_frame: f64,
    /// The same direction in the arena frame, as the robot computes it from
    /// its (perfect) odometry heading: the upwind direction it will steer by.
    pub upwind_world: f64,
    /// How far the board's estimate can be trusted, in (0, 1]: 1 in
    /// laminar flow, lower as turbulence scatters the wind's direction
    /// (the board's fit is poorer, 2.1.4's L_best): 1 / (1 + (s / e)^2)
    /// for a direction scatter s (the turbulent velocity's sd over the
    /// mean speed, as an angle) and a good board's standard error e = 4
    /// degrees.
    pub confidence: f64,
}

impl WindSensor {
    /// A sensor with the noise and resolution of `config`.
    pub fn new(config: &WindSensorConfig) -> Self {
        WindSensor {
            sigma_a: config.sigma_a_m_s,
            resolution: config.resolution_deg.to_radians(),
            uniform_error: config.uniform_error_deg.to_radians(),
            bias: config.bias,
        }
    }

    /// One measurement of `wind` at `at` (x, y) by a robot heading
    /// `robot_heading`: the air there, its gust and its own small eddies
    /// (drawn only where the air is turbulent), and the sensor's noise.
    pub fn measure(
        &self,
        wind: &WindField,
        at: [f64; 2],
        robot_heading: f64,
        rng: &mut ChaCha8Rng,
    ) -> WindMeasurement {
        let air = wind.air_at(at[0], at[1]);
        let [mut vx, mut vy] = air.velocity;
        if self.sigma_a > 0.0 {
            let nx: f64 = StandardNormal.sample(rng);
            let ny: f64 = StandardNormal.sample(rng);
            vx += self.sigma_a * nx;
            vy += self.sigma_a * ny;
        }
        let eddies = air.eddy_sd();
        if eddies > 0.0 {
            let nx: f64 = StandardNormal.sample(rng);
            let ny: f64 = StandardNormal.sample(rng);
            vx += eddies * nx;
            vy += eddies * ny;
        }
        let scatter = air.turbulence_sd.atan2(air.mean_speed) / BOARD_STANDARD_ERROR_RAD;
        let confidence = 1.0 / (1.0 + scatter * scatter);
        // The wind comes from the direction opposite to where it blows.
        let mut upwind_world = wrap_angle(vy.atan2(vx) + std::f64::consts::PI);
        if self.uniform_error > 0.0 {
            // Drawn only when configured: other sweeps' draws stay in place.
            let e = self.uniform_error * (2.0 * rng.random::<f64>() - 1.0);
            upwind_world = wrap_angle(upwind_world + e);
        }
        let mut from_robot_frame = wrap_angle(upwind_world - robot_heading);
        if let Some(bias) = &self.bias {
            from_robot_frame = crate::wind_bias::biased(bias, from_robot_frame);
            upwind_world = wrap_angle(from_robot_frame + robot_heading);
        }
        if self.resolution > 0.0 {
            // The estimator only evaluates directions of its grid, which
            // turns with the robot; the robot steers by what it reported.
            let reported =
                wrap_angle((from_robot_frame / self.resolution).round() * self.resolution);
            return WindMeasurement {
                from_robot_frame: reported,
                upwind_world: wrap_angle(reported + robot_heading),
                confidence,
            };
        }
        WindMeasurement {
            from_robot_frame,
            upwind_world,
            confidence,
        }
    }
}

/// A uniformly random sign, for choices the thesis leaves open.
pub(crate) fn random_sign(rng: &mut ChaCha8Rng) -> f64 {
    if rng.random::<bool>() {
        1.0
    } else {
        -1.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    fn still_air() -> WindField {
        let mut rng = ChaCha8Rng::seed_from_u64(0);
        WindField::new(&WindConfig::default(), &mut rng)
    }

    #[test]
    fn the_older_boards_estimator_reports_the_nearest_10_degrees() {
        let config = WindSensorConfig {
            sigma_a_m_s: 0.0,
            sensors: 4,
            resolution_deg: 10.0,
            ..WindSensorConfig::default()
        };
        let sensor = WindSensor::new(&config);
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        // Wind along +x comes from pi; a robot heading 0.3 rad (17.2
        // degrees) has it at 162.8 degrees on its left: reported 160.
        let m = sensor.measure(&still_air(), [8.0, 2.0], 0.3, &mut rng);
        assert!((m.from_robot_frame - 160f64.to_radians()).abs() < 1e-12);
        assert!((m.upwind_world - wrap_angle(160f64.to_radians() + 0.3)).abs() < 1e-12);
        // Noisy readings are on the grid too.
        let noisy = WindSensor::new(&WindSensorConfig {
            sigma_a_m_s: 0.17,
            ..config
        });
        for k in 0..200 {
            let m = noisy.measure(&still_air(), [8.0, 2.0], k as f64 * 0.1, &mut rng);
            let steps = m.from_robot_frame.to_degrees() / 10.0;
            assert!(
                (steps - steps.round()).abs() < 1e-9,
                "{}",
                m.from_robot_frame
            );
        }
    }

    #[test]
    fn without_a_resolution_the_reading_is_the_noisy_vector_itself() {
        let sensor = WindSensor::new(&WindSensorConfig {
            sigma_a_m_s: 0.0,
            ..WindSensorConfig::default()
        });
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let m = sensor.measure(&still_air(), [8.0, 2.0], 0.3, &mut rng);
        assert!((m.from_robot_frame - (std::f64::consts::PI - 0.3)).abs() < 1e-12);
    }
}
