//! Synthetic wind-direction boards and their recordings (thesis 2.1.4): six
//! heated thermistors, each in a tube, tubes in a star 60 degrees apart;
//! wind through a tube cools its thermistor, which reads higher (an NTC's
//! resistance rises as it cools). Recorded as [`BoardSample`]s, which
//! [`calib::wind::write_wind_board_recording`] writes as the CSV
//! `t,s1,s2,s3,s4,s5,s6,angle_deg` that `calib wind` reads.
//!
//! What makes a board of realistic quality here:
//! - the cooling of a sensor against the wind angle relative to its tube:
//!   a lobe `0.15 + 0.85 max(0, cos d)^1.5` plus a small asymmetry
//!   `0.04 sin 2d` (a tube's inlet is not perfectly round);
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

use calib::wind::BoardSample;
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
    /// A calibration recording as the thesis made it: about 10 slow turns
    /// (6 degrees per second: a minute a turn) at 10 Hz.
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
    gain: [f64; 6],
    offset: [f64; 6],
    drift_amplitude: [f64; 6],
    drift_period_s: [f64; 6],
    drift_phase: [f64; 6],
}

impl Board {
    fn new(board: u64) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(board ^ 0x57_494e_4442_4f41);
        let gain_sd: Normal<f64> = Normal::new(1.0, 0.08).expect("valid sd");
        Board {
            gain: std::array::from_fn(|_| gain_sd.sample(&mut rng).max(0.6)),
            offset: std::array::from_fn(|_| rng.random_range(0.05..0.15)),
            drift_amplitude: std::array::from_fn(|_| rng.random_range(0.0..0.015)),
            drift_period_s: std::array::from_fn(|_| rng.random_range(200.0..900.0)),
            drift_phase: std::array::from_fn(|_| rng.random_range(0.0..TAU)),
        }
    }

    /// Sensor i's cooling by wind from `angle_deg` (relative to the robot).
    fn cooling(i: usize, angle_deg: f64) -> f64 {
        let d = (angle_deg - 60.0 * i as f64).to_radians();
        0.15 + 0.85 * d.cos().max(0.0).powf(1.5) + 0.04 * (2.0 * d).sin()
    }

    fn read(&self, t: f64, wind_angle_deg: f64, rng: &mut ChaCha8Rng) -> [f64; 6] {
        std::array::from_fn(|i| {
            let drift = 1.0
                + self.drift_amplitude[i]
                    * (TAU * t / self.drift_period_s[i] + self.drift_phase[i]).sin();
            let signal = 1000.0
                * (self.gain[i] * drift * (1.0 + 0.6 * Self::cooling(i, wind_angle_deg))
                    + self.offset[i]);
            let n: f64 = StandardNormal.sample(rng);
            (signal * (1.0 + 0.01 * n)).max(1.0)
        })
    }
}

const WIND_SD_DEG: f64 = 2.0;
const WIND_TAU_S: f64 = 2.0;

/// Records a synthetic board, after checking the recording
/// ([`WindBoardPlan::validate`]).
pub fn record_wind_board(rec: &WindBoardPlan) -> Result<Vec<BoardSample>, SynthError> {
    rec.validate()?;
    let board = Board::new(rec.board);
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
