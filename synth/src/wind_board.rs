//! Synthetic wind-direction boards and their recordings (thesis 2.1.4): n
//! heated thermistors 360/n degrees apart around the robot, six in tubes on
//! the thesis's second board ([`BoardDesign::SECOND_BOARD`]), four around a
//! star-shaped obstacle on its first ([`BoardDesign::FIRST_BOARD`],
//! 2.1.4.2); wind over a thermistor cools it, and it reads higher (an
//! NTC's resistance rises as it cools). Recorded as [`BoardSample`]s, which
//! [`calib::wind::write_wind_board_recording`] writes as the CSV
//! `t,s1,...,sN,angle_deg` that `calib wind` reads, with the design's
//! estimator options.
//!
//! What makes a board of realistic quality here:
//! - the cooling of a sensor against the wind angle relative to its
//!   direction: a lobe `0.15 + 0.85 max(0, cos d)^1.5` plus a small
//!   asymmetry `0.04 sin 2d` (a tube's inlet is not perfectly round);
//! - on a board with an obstacle, the wake: a sensor downwind of it sees
//!   the turbulence the obstacle sheds, extra noise of `wake_noise`
//!   max(0, -cos d) of its signal (the thesis: "signals fluctuating much
//!   more than the turbulence in the wind field would suggest");
//! - per-sensor gain (sd 8 %) and offset (5-15 % of the signal): the
//!   thermistors and heaters are not matched;
//! - noise, 1 % of the signal per sample;
//! - slow drift: every sensor's gain wanders by up to 1.5 % over minutes
//!   (heater temperature), each with its own period and phase;
//! - the "laminar" 1 m/s wind's direction fluctuates by 2 degrees (sd,
//!   correlation time 2 s) about the nominal angle that is recorded.
//!
//! The board (gains, offsets, drift) is a function of `board`; the
//! recording's noise and wind of `seed`: two recordings of one board with
//! different seeds are a calibration and a held-out evaluation.

use std::f64::consts::TAU;

use calib::wind::{check_sensors, BoardSample, EstimatorOptions};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal, StandardNormal};

use crate::error::SynthError;

/// The first line of a synthetic board's recording file.
pub const BOARD_COMMENT: &str = "synthetic wind-direction board (plumelab sim wind)";

/// How a synthetic board is recorded.
#[derive(Debug, Clone, PartialEq)]
pub struct WindBoardPlan {
    /// The board's identity: its gains, offsets and drift.
    pub board: u64,
    /// The recording's noise and wind fluctuation.
    pub seed: u64,
    /// Samples per second (the board's 10 Hz).
    pub sample_rate_hz: f64,
    /// What the robot does.
    pub motion: BoardMotion,
    /// Wind angle of the first sample, degrees.
    pub start_angle_deg: f64,
    /// The board's design: its sensors, their surroundings, its estimator.
    pub design: BoardDesign,
}

/// What kind of board is recorded.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoardDesign {
    /// Thermistors, 360/n degrees apart (3..=8).
    pub sensors: usize,
    /// Extra noise of a sensor straight downwind of the board's obstacle,
    /// a share of its signal (0: no obstacle, the sensors sit in tubes).
    pub wake_noise: f64,
    /// How the board's estimator runs (written into the recording).
    pub estimator: EstimatorOptions,
}

impl BoardDesign {
    /// The thesis's second board: six thermistors in tubes, the estimator
    /// at 0.7 degrees with the prior.
    pub const SECOND_BOARD: Self = BoardDesign {
        sensors: 6,
        wake_noise: 0.0,
        estimator: EstimatorOptions::SECOND_BOARD,
    };
    /// The thesis's first board: four thermistors around a star-shaped
    /// obstacle whose wake makes the downwind ones fluctuate (3 % of the
    /// signal straight downwind, three times the sensors' own noise), the
    /// estimator at 10 degrees without the prior term.
    pub const FIRST_BOARD: Self = BoardDesign {
        sensors: 4,
        wake_noise: 0.03,
        estimator: EstimatorOptions::FIRST_BOARD,
    };

    /// Checks the design: the error names the field and the values allowed.
    pub fn validate(&self) -> Result<(), SynthError> {
        const PLAN: &str = "wind-board design";
        SynthError::check(
            check_sensors(self.sensors).is_ok(),
            PLAN,
            "sensors",
            "within 3..8",
            self.sensors,
        )?;
        SynthError::check(
            self.wake_noise.is_finite() && (0.0..=1.0).contains(&self.wake_noise),
            PLAN,
            "wake_noise",
            "within 0..1",
            self.wake_noise,
        )?;
        SynthError::check(
            self.estimator.validate().is_ok(),
            PLAN,
            "estimator.resolution_deg",
            "within 0.05..90",
            self.estimator.resolution_deg,
        )
    }
}

/// The robot's motion during a recording.
#[derive(Debug, Clone, PartialEq)]
pub enum BoardMotion {
    /// Turning counter-clockwise at `rate_deg_s` for `turns` full turns
    /// (the wind angle relative to the robot falls at that rate).
    Turning {
        /// Full turns.
        turns: f64,
        /// Degrees per second.
        rate_deg_s: f64,
    },
    /// Held at each of these wind angles (degrees) for `seconds_each`.
    Fixed {
        /// The angles, in order.
        angles_deg: Vec<f64>,
        /// Seconds at each angle.
        seconds_each: f64,
    },
}

impl WindBoardPlan {
    /// A calibration recording of the second board as the thesis made it:
    /// about 10 slow turns (6 degrees per second: a minute a turn) at 10 Hz.
    pub fn turning(board: u64, seed: u64, turns: f64) -> Self {
        WindBoardPlan {
            board,
            seed,
            sample_rate_hz: 10.0,
            motion: BoardMotion::Turning {
                turns,
                rate_deg_s: 6.0,
            },
            start_angle_deg: 0.0,
            design: BoardDesign::SECOND_BOARD,
        }
    }

    /// Checks that the recording can be made: the error names the field
    /// and the values allowed. [`record_wind_board`] calls it.
    pub fn validate(&self) -> Result<(), SynthError> {
        const PLAN: &str = "wind-board recording";
        SynthError::check_up_to(PLAN, "sample_rate_hz", self.sample_rate_hz, 1000.0)?;
        SynthError::check(
            self.start_angle_deg.is_finite(),
            PLAN,
            "start_angle_deg",
            "an angle",
            self.start_angle_deg,
        )?;
        self.design.validate()?;
        self.motion.validate()
    }
}

impl BoardMotion {
    /// Checks the motion: the error names the field and the values allowed.
    pub fn validate(&self) -> Result<(), SynthError> {
        const PLAN: &str = "board motion";
        match self {
            BoardMotion::Turning { turns, rate_deg_s } => {
                SynthError::check_up_to(PLAN, "turns", *turns, 1000.0)?;
                SynthError::check(
                    rate_deg_s.is_finite() && *rate_deg_s != 0.0 && rate_deg_s.abs() <= 360.0,
                    PLAN,
                    "rate_deg_s",
                    "non-zero and at most 360",
                    rate_deg_s,
                )
            }
            BoardMotion::Fixed {
                angles_deg,
                seconds_each,
            } => {
                if let Some(a) = angles_deg.iter().find(|a| !a.is_finite()) {
                    SynthError::check(false, PLAN, "angles_deg", "finite angles", a)?;
                }
                SynthError::check_up_to(PLAN, "seconds_each", *seconds_each, 3600.0)
            }
        }
    }
}

struct Board {
    design: BoardDesign,
    gain: Vec<f64>,
    offset: Vec<f64>,
    drift_amplitude: Vec<f64>,
    drift_period_s: Vec<f64>,
    drift_phase: Vec<f64>,
}

impl Board {
    fn new(board: u64, design: BoardDesign) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(board ^ 0x57_494e_4442_4f41);
        let gain_sd: Normal<f64> = Normal::new(1.0, 0.08).expect("valid sd");
        let n = design.sensors;
        let mut each = |f: &mut dyn FnMut(&mut ChaCha8Rng) -> f64| -> Vec<f64> {
            (0..n).map(|_| f(&mut rng)).collect()
        };
        Board {
            design,
            gain: each(&mut |r| gain_sd.sample(r).max(0.6)),
            offset: each(&mut |r| r.random_range(0.05..0.15)),
            drift_amplitude: each(&mut |r| r.random_range(0.0..0.015)),
            drift_period_s: each(&mut |r| r.random_range(200.0..900.0)),
            drift_phase: each(&mut |r| r.random_range(0.0..TAU)),
        }
    }

    /// The angle between sensor i's direction and wind from `angle_deg`
    /// (relative to the robot), radians.
    fn offset_rad(&self, i: usize, angle_deg: f64) -> f64 {
        (angle_deg - 360.0 / self.design.sensors as f64 * i as f64).to_radians()
    }

    /// Sensor i's cooling by wind from `angle_deg` (relative to the robot).
    fn cooling(&self, i: usize, angle_deg: f64) -> f64 {
        let d = self.offset_rad(i, angle_deg);
        0.15 + 0.85 * d.cos().max(0.0).powf(1.5) + 0.04 * (2.0 * d).sin()
    }

    fn read(&self, t: f64, wind_angle_deg: f64, rng: &mut ChaCha8Rng) -> Vec<f64> {
        (0..self.design.sensors)
            .map(|i| {
                let drift = 1.0
                    + self.drift_amplitude[i]
                        * (TAU * t / self.drift_period_s[i] + self.drift_phase[i]).sin();
                let signal = 1000.0
                    * (self.gain[i] * drift * (1.0 + 0.6 * self.cooling(i, wind_angle_deg))
                        + self.offset[i]);
                let n: f64 = StandardNormal.sample(rng);
                let mut noise = 0.01 * n;
                // Drawn only on boards with an obstacle, so that a board
                // without keeps its recordings' numbers.
                if self.design.wake_noise > 0.0 {
                    let downwind = (-self.offset_rad(i, wind_angle_deg).cos()).max(0.0);
                    let w: f64 = StandardNormal.sample(rng);
                    noise += self.design.wake_noise * downwind * w;
                }
                (signal * (1.0 + noise)).max(1.0)
            })
            .collect()
    }
}

const WIND_SD_DEG: f64 = 2.0;
const WIND_TAU_S: f64 = 2.0;

/// Records a synthetic board, after checking the recording
/// ([`WindBoardPlan::validate`]).
pub fn record_wind_board(rec: &WindBoardPlan) -> Result<Vec<BoardSample>, SynthError> {
    rec.validate()?;
    let board = Board::new(rec.board, rec.design);
    let mut rng = ChaCha8Rng::seed_from_u64(rec.seed);
    let dt = 1.0 / rec.sample_rate_hz;
    let nominal: Vec<f64> = match &rec.motion {
        BoardMotion::Turning { turns, rate_deg_s } => {
            let n = (turns * 360.0 / rate_deg_s.abs() * rec.sample_rate_hz).round() as usize;
            (0..n)
                .map(|k| rec.start_angle_deg - rate_deg_s * k as f64 * dt)
                .collect()
        }
        BoardMotion::Fixed {
            angles_deg,
            seconds_each,
        } => {
            let per = (seconds_each * rec.sample_rate_hz).round().max(1.0) as usize;
            angles_deg
                .iter()
                .flat_map(|&a| std::iter::repeat_n(a, per))
                .collect()
        }
    };
    // The wind's own direction fluctuation: an exact Ornstein-Uhlenbeck step.
    let keep = (-dt / WIND_TAU_S).exp();
    let kick = WIND_SD_DEG * (1.0 - keep * keep).sqrt();
    let start: f64 = StandardNormal.sample(&mut rng);
    let mut deviation = WIND_SD_DEG * start;
    Ok(nominal
        .iter()
        .enumerate()
        .map(|(k, &angle)| {
            let t = k as f64 * dt;
            let raw = board.read(t, angle + deviation, &mut rng);
            let n: f64 = StandardNormal.sample(&mut rng);
            deviation = keep * deviation + kick * n;
            BoardSample {
                t,
                raw,
                angle_deg: angle.rem_euclid(360.0),
            }
        })
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn field_of(err: SynthError) -> &'static str {
        match err {
            SynthError::OutOfRange { field, .. } => field,
            other => panic!("not a plan error: {other}"),
        }
    }

    #[test]
    fn a_recording_that_cannot_be_made_is_refused_naming_the_field() {
        let good = WindBoardPlan::turning(1, 1, 1.0);
        assert!(record_wind_board(&good).is_ok());
        let with = |motion: BoardMotion| WindBoardPlan {
            motion,
            ..good.clone()
        };
        let turning = |turns, rate_deg_s| with(BoardMotion::Turning { turns, rate_deg_s });
        let fixed = |angles_deg: Vec<f64>, seconds_each| {
            with(BoardMotion::Fixed {
                angles_deg,
                seconds_each,
            })
        };
        for (bad, field) in [
            (turning(0.0, 6.0), "turns"),
            (turning(1001.0, 6.0), "turns"),
            (turning(1.0, 0.0), "rate_deg_s"),
            (turning(1.0, -361.0), "rate_deg_s"),
            (turning(1.0, f64::NAN), "rate_deg_s"),
            (fixed(vec![0.0, f64::INFINITY], 10.0), "angles_deg"),
            (fixed(vec![0.0], 0.0), "seconds_each"),
            (
                WindBoardPlan {
                    sample_rate_hz: 0.0,
                    ..good.clone()
                },
                "sample_rate_hz",
            ),
            (
                WindBoardPlan {
                    start_angle_deg: f64::NAN,
                    ..good.clone()
                },
                "start_angle_deg",
            ),
        ] {
            assert_eq!(field_of(record_wind_board(&bad).unwrap_err()), field);
        }
        assert!(record_wind_board(&turning(1.0, -6.0)).is_ok());
        assert!(record_wind_board(&fixed(vec![0.0, 90.0], 1.0)).is_ok());
        let message = record_wind_board(&turning(0.0, 6.0))
            .unwrap_err()
            .to_string();
        assert_eq!(message, "board motion: turns must be within 0..1000, got 0");
    }
}
