//! Deterministic synthetic runs: a robot zigzagging upwind through a
//! Gaussian plume, with camera jitter, odor, wind and device traffic.
//!
//! These are stand-ins with a plausible shape, for tests, the demo and
//! benchmarks of the file formats; they are not the wind-tunnel simulator
//! (which models the filament plume and the real algorithms). Every run is a
//! pure function of its configuration and seed.
//!
//! ```
//! use sim::{SyntheticCampaign, synthetic_run};
//! let campaign = SyntheticCampaign::demo();
//! let run = synthetic_run(&campaign, 0, 0);
//! assert_eq!(run, synthetic_run(&campaign, 0, 0));
//! assert!(run.poses.len() > 100);
//! ```

use std::collections::BTreeMap;

use chrono::{TimeZone, Utc};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

use datasets::model::*;

/// One synthetic configuration: a zigzag angle and how often runs succeed.
#[derive(Debug, Clone, PartialEq)]
pub struct SyntheticConfiguration {
    /// The configuration label.
    pub label: String,
    /// Angle of the zigzag legs to the upwind direction, degrees.
    pub zigzag_deg: f64,
    /// Probability that a run reaches the source.
    pub success_probability: f64,
}

/// A campaign of synthetic runs.
#[derive(Debug, Clone, PartialEq)]
pub struct SyntheticCampaign {
    /// The campaign name of every run.
    pub campaign: String,
    /// The configurations, in order.
    pub configurations: Vec<SyntheticConfiguration>,
    /// Runs of each configuration.
    pub runs_per_configuration: usize,
    /// Every run's seed derives from this.
    pub seed: u64,
    /// Pose (and odor) sample rate, Hz.
    pub sample_rate_hz: f64,
}

impl SyntheticCampaign {
    /// Three configurations of ten runs each.
    pub fn demo() -> Self {
        let cfg = |label: &str, zigzag_deg, success_probability| SyntheticConfiguration {
            label: label.to_string(),
            zigzag_deg,
            success_probability,
        };
        SyntheticCampaign {
            campaign: "synthetic-demo".into(),
            configurations: vec![
                cfg("zigzag-20", 20.0, 0.9),
                cfg("zigzag-35", 35.0, 0.8),
                cfg("zigzag-50", 50.0, 0.6),
            ],
            runs_per_configuration: 10,
            seed: 2010,
            sample_rate_hz: 10.0,
        }
    }

    /// Runs in the campaign.
    pub fn run_count(&self) -> usize {
        self.configurations.len() * self.runs_per_configuration
    }

    /// Every run of the campaign, configuration by configuration.
    pub fn runs(&self) -> impl Iterator<Item = Run> + '_ {
        (0..self.configurations.len()).flat_map(move |c| {
            (0..self.runs_per_configuration).map(move |i| synthetic_run(self, c, i))
        })
    }
}

const SPEED_M_S: f64 = 0.106;
const TIME_LIMIT_S: f64 = 400.0;
const PLUME_HALF_WIDTH_M: f64 = 0.3;

/// Run `index` of configuration `configuration` of `campaign`.
pub fn synthetic_run(campaign: &SyntheticCampaign, configuration: usize, index: usize) -> Run {
    let config = &campaign.configurations[configuration];
    let seed = campaign
        .seed
        .wrapping_mul(0x9E37_79B9_7F4A_7C15)
        .wrapping_add((configuration as u64) << 32 | index as u64);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let arena = Arena::THESIS;
    let source = Source {
        x: 1.0,
        y: 2.0,
        radius_m: 0.12,
    };
    let succeeds = rng.random::<f64>() < config.success_probability;
    let gives_up_at_x = if succeeds {
        f64::NEG_INFINITY
    } else {
        rng.random_range(3.0..12.0)
    };
    let jitter = Normal::new(0.0, 0.004).expect("valid sigma");
    let wind_noise = Normal::new(0.0, 0.1).expect("valid sigma");
    let odor_noise = Normal::new(0.0, 3.0).expect("valid sigma");

    let mut parameters = BTreeMap::new();
    parameters.insert(
        "zigzag".to_string(),
        ParameterValue::Number(config.zigzag_deg.to_radians()),
    );
    parameters.insert(
        "plume_half_width".to_string(),
        ParameterValue::Number(PLUME_HALF_WIDTH_M),
    );
    let run_id = format!("{}-{}-{:03}", campaign.campaign, config.label, index);
    let start_time = Utc
        .timestamp_opt(
            1_700_000_000 + (configuration * 10_000 + index * 600) as i64,
            0,
        )
        .unwrap();
    let metadata = RunMetadata {
        run_id,
        campaign: campaign.campaign.clone(),
        configuration: config.label.clone(),
        algorithm: "synthetic-zigzag".into(),
        parameters,
        arena,
        source,
        wind: Wind {
            speed_m_s: 1.0,
            direction_rad: 0.0,
        },
        robots: vec![1],
        start_time,
        duration_s: 0.0,
        outcome: Outcome::unfinished(),
        provenance: Provenance {
            seed: Some(seed),
            hardware: None,
        },
        notes: "synthetic run (sim::synthetic), not a simulation of the plume".into(),
    };
    let mut run = Run::new(metadata);
    let pump = nmea::Sentence::new("PUMP", ["SET", "1.20"]);
    let ack = nmea::Sentence::new("PUMP", ["OK", "1.20"]);
    for (t, direction, s) in [(0.0, Direction::Out, &pump), (0.02, Direction::In, &ack)] {
        run.device_events.push(DeviceEvent {
            t,
            device: "pump".into(),
            direction,
            sentence: s.to_string(),
        });
    }

    let dt = 1.0 / campaign.sample_rate_hz;
    let beta = config.zigzag_deg.to_radians();
    let (mut x, mut y) = (14.5, 2.0 + rng.random_range(-0.1..0.1));
    let mut side = if rng.random::<bool>() { 1.0 } else { -1.0 };
    let mut t = 0.0;
    let mut step = 0u64;
    let outcome = loop {
        let heading = std::f64::consts::PI - side * beta;
        run.poses.push(Pose {
            t,
            robot: 1,
            x: x + jitter.sample(&mut rng),
            y: y + jitter.sample(&mut rng),
            heading,
            origin: PoseOrigin::Camera,
            quality: Some(0.9 + 0.1 * rng.random::<f64>()),
        });
        let lateral = (y - source.y) / PLUME_HALF_WIDTH_M;
        let concentration = 800.0 * (-0.5 * lateral * lateral).exp() / (1.0 + 0.2 * (x - source.x));
        run.odor.push(OdorReading {
            t,
            robot: 1,
            value: 50.0 + concentration + odor_noise.sample(&mut rng),
        });
        if step % 5 == 0 {
            // Wind blows towards +x, so it comes from the arena's pi direction.
            let (wx, wy): (f64, f64) = (
                -1.0 + wind_noise.sample(&mut rng),
                wind_noise.sample(&mut rng),
            );
            let angle = (wy.atan2(wx) - heading + std::f64::consts::PI)
                .rem_euclid(std::f64::consts::TAU)
                - std::f64::consts::PI;
            let raw = std::array::from_fn(|i| {
                let tube = i as f64 * std::f64::consts::TAU / 6.0;
                1.0 + 0.5 * (angle - tube).cos().max(0.0)
            });
            run.wind.push(WindReading {
                t,
                robot: 1,
                angle,
                confidence: 0.8,
                raw: Some(raw),
            });
        }
        if (x - source.x).hypot(y - source.y) <= source.radius_m {
            break Outcome {
                kind: OutcomeKind::Success,
                reason: "reached source".into(),
                time_s: Some(t),
            };
        }
        if x <= gives_up_at_x {
            break Outcome {
                kind: OutcomeKind::Failure,
                reason: "gave up".into(),
                time_s: Some(t),
            };
        }
        if t >= TIME_LIMIT_S {
            break Outcome {
                kind: OutcomeKind::Failure,
                reason: "time limit".into(),
                time_s: Some(t),
            };
        }
        // Zigzag inside the plume, narrowing towards the source so the
        // robot meets the source disc.
        let half_width =
            (PLUME_HALF_WIDTH_M * (x - source.x) / 13.5).clamp(0.02, PLUME_HALF_WIDTH_M);
        if (y - source.y) * side > half_width {
            side = -side;
        }
        let heading = std::f64::consts::PI - side * beta;
        x += SPEED_M_S * dt * heading.cos();
        y += SPEED_M_S * dt * heading.sin();
        step += 1;
        t = step as f64 * dt;
    };
    run.metadata.duration_s = t;
    run.metadata.outcome = outcome;
    run
}
