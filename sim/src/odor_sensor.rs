//! The robots' odor sensor as the odor board reports it (thesis 2.1.3): a
//! MiCS-5521 VOC sensor read by the board's microcontroller, in the board's
//! ADC counts. A reading is the sensor's fresh-air baseline, plus its
//! response to the concentration at its inlet (fast to rise, slower to
//! recover), plus Gaussian noise, rounded to whole counts.
//!
//! The plume threshold the algorithms apply is in the same units, derived
//! per robot from a fresh-air baseline by a [`datasets::ThresholdRule`], as
//! the lab derives it before every run (3.2.1).

use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

use datasets::{OdorBaseline, ThresholdRule};

use crate::config::OdorSensorConfig;

/// What a robot's sensor reads in fresh air and how it answers odor.
#[derive(Debug, Clone, Copy)]
pub struct OdorSensor {
    baseline: f64,
    gain: f64,
    noise_sd: f64,
    /// The response's first-order step towards a higher target, per step.
    rise_per_step: f64,
    /// The same towards a lower target (recovery in fresh air).
    recovery_per_step: f64,
    rule: ThresholdRule,
}

impl OdorSensor {
    /// The sensor of `config`, read every `dt` seconds, in a plume whose
    /// default "in plume" concentration is `plume_threshold` (what the
    /// configuration's default gain is scaled by).
    pub fn new(config: &OdorSensorConfig, plume_threshold: f64, dt: f64) -> Self {
        // A first-order response reaches 90 % of a step after ln(10) time constants.
        let per_step = |t90: f64| {
            if t90 > 0.0 {
                1.0 - (-dt * std::f64::consts::LN_10 / t90).exp()
            } else {
                1.0
            }
        };
        OdorSensor {
            baseline: config.baseline,
            gain: config
                .gain
                .unwrap_or(datasets::ThresholdRule::THESIS_DELTA / plume_threshold),
            noise_sd: config.noise_sd,
            rise_per_step: per_step(config.rise_t90_s),
            recovery_per_step: per_step(config.recovery_t90_s),
            rule: config.threshold_rule,
        }
    }

    /// Advances `response` (the sensor's state above its baseline, in
    /// counts) by one step towards the answer to `concentration`.
    pub fn respond(&self, response: &mut f64, concentration: f64) {
        let target = self.gain * concentration;
        let k = if target > *response {
            self.rise_per_step
        } else {
            self.recovery_per_step
        };
        *response += k * (target - *response);
    }

    /// What the board reports for a sensor at `response`: baseline,
    /// response and noise, in whole counts.
    pub fn reading(&self, response: f64, rng: &mut ChaCha8Rng) -> f64 {
        let mut reading = self.baseline + response;
        if self.noise_sd > 0.0 {
            let n: f64 = StandardNormal.sample(rng);
            reading += self.noise_sd * n;
        }
        reading.round()
    }

    /// One reading in fresh air (no odor at the sensor, long enough for it
    /// to have recovered).
    pub fn fresh_air_reading(&self, rng: &mut ChaCha8Rng) -> f64 {
        self.reading(0.0, rng)
    }

    /// `robot`'s baseline from `samples` fresh-air readings, and the
    /// threshold the configuration's rule derives from it.
    pub fn baseline(&self, robot: u32, samples: usize, rng: &mut ChaCha8Rng) -> OdorBaseline {
        let readings: Vec<f64> = (0..samples.max(1))
            .map(|_| self.fresh_air_reading(rng))
            .collect();
        OdorBaseline::from_readings(robot, &readings, self.rule)
            .expect("a baseline of at least one reading")
    }

    /// The concentration whose settled, noise-free reading is the threshold
    /// the rule gives an exact baseline (the rule's margin over the
    /// baseline, over the gain): where the plume's edge lies for the
    /// algorithms, as `sim plume` measures it.
    pub fn concentration_threshold(&self) -> f64 {
        (self.nominal_threshold() - self.baseline) / self.gain
    }

    /// The threshold the rule gives the sensor's exact baseline and noise:
    /// what a configuration's robots are told, give or take their own
    /// baselines' sampling.
    pub fn nominal_threshold(&self) -> f64 {
        self.rule.threshold(self.baseline, self.noise_sd)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sensor(dt: f64) -> OdorSensor {
        OdorSensor::new(&OdorSensorConfig::default(), 2e13, dt)
    }

    /// Steps of `dt` until the response to a step from `from` to `to`
    /// (concentrations) has covered 90 % of it.
    fn steps_to_90(sensor: &OdorSensor, from: f64, to: f64, dt: f64) -> f64 {
        let mut r = sensor.gain * from;
        let goal = sensor.gain * (from + 0.9 * (to - from));
        let mut t = 0.0;
        while (to > from && r < goal) || (to < from && r > goal) {
            sensor.respond(&mut r, to);
            t += dt;
        }
        t
    }

    #[test]
    fn rises_in_a_tenth_of_a_second_and_recovers_in_one() {
        // Fine steps: the first-order response's t90 is the configured one.
        let dt = 1e-4;
        let s = sensor(dt);
        assert!((steps_to_90(&s, 0.0, 4e13, dt) - 0.1).abs() < 2.0 * dt);
        assert!((steps_to_90(&s, 4e13, 0.0, dt) - 1.0).abs() < 2.0 * dt);
    }

    #[test]
    fn the_default_gain_puts_the_plume_threshold_100_counts_up() {
        let s = sensor(0.032);
        let mut r = 0.0;
        for _ in 0..1000 {
            s.respond(&mut r, 2e13);
        }
        assert!((r - 100.0).abs() < 1e-9);
        assert!((s.concentration_threshold() - 2e13).abs() < 1.0);
        let mut rng = <ChaCha8Rng as rand::SeedableRng>::seed_from_u64(1);
        let b = s.baseline(4, 1000, &mut rng);
        assert_eq!((b.robot, b.samples), (4, 1000));
        assert!(
            (b.mean - 200.0).abs() < 0.3 && (b.sd - 2.0).abs() < 0.2,
            "{b:?}"
        );
        assert_eq!(b.threshold, b.mean + 100.0);
    }
}
