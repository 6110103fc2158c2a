//! The wind-tunnel simulator of plumelab.
//!
//! The simulator steps a filament (or straight) odor plume in the
//! tunnel's wind (uniform, or flowing around tall obstacles, or a file's
//! gridded field), Khepera III (or point) robots and the thesis's
//! plume-tracking algorithms together, and writes every run in the run-log format of
//! [`datasets`]. Runs are pure functions of their configuration and seed.
//!
//! ```
//! use sim::{simulate_run, RunContext, SimConfig};
//! use datasets::OutcomeKind;
//!
//! let config: SimConfig = toml::from_str(r#"
//!     label = "surge-spiral"
//!     algorithm = { kind = "surge-spiral", d_gap_m = 0.222, d_lost_m = 0.614 }
//!     plume = { model = "straight" }
//! "#).unwrap();
//! let ctx = RunContext {
//!     run_id: "example-001".into(),
//!     campaign: "docs".into(),
//!     seed: 7,
//!     start_time: chrono::DateTime::UNIX_EPOCH,
//! };
//! let run = simulate_run(&config, &ctx).unwrap();
//! assert_eq!(run.metadata.outcome.kind, OutcomeKind::Success);
//! assert_eq!(run, simulate_run(&config, &ctx).unwrap()); // seeded: same run
//! ```
//!
//! The principal types:
//! - [`SimConfig`]: one configuration (TOML), every default the thesis's;
//!   its parts ([`PlumeConfig`], [`AlgorithmConfig`], ...) sit below the
//!   models that read them.
//! - [`Plume`] ([`FilamentPlume`], [`StraightPlume`], [`CarriedPlume`]),
//!   [`WindField`] (its variation over the arena in [`WindFieldConfig`]:
//!   around obstacles, or a [`WindGrid`] file) and [`WindSensor`],
//!   [`OdorSensor`] (the odor board's counts), [`Body`]: the models, each
//!   built from its configuration.
//! - [`Algorithm`]: casting, surge-spiral and surge-cast, the crosswind
//!   [`Formation`] (its team mates' shared readings, [`TeamMate`]) and the
//!   robot-centric probabilistic algorithm ([`RobotCentric`], its source
//!   [`Belief`] of weighted particles), behind the [`RobotIo`] services of
//!   a robot.
//! - [`simulate_run`]: one run, the tunnel stepped to its outcome;
//!   [`Sweep`] and [`run_sweep`]: many, in
//!   parallel, to run files, resumable ([`SweepOptions::resume`]) and
//!   splittable across machines ([`Shard`]); [`Sweep::select`] picks runs
//!   by id and shard.
//! - [`InfraredRing`]: the Khepera III's 9 infrared sensors, reading
//!   walls, obstacles and other robots; [`Braitenberg`] (eq. 3.31) and
//!   [`WallFollowing`] drive the wheels from it ([`ObstacleHandling`],
//!   3.4.2); [`AdaptiveThreshold`]: the odor threshold of eqs. 3.32-3.33.
//! - [`plume_profile`]: the filament plume's cross-wind profile.
//! - [`synthetic_scan`]: the tunnel's traversing system scanning a simulated
//!   plume ([`ScanPlan`]); [`MeanPlume`]: the filament plume's time-averaged
//!   concentration in closed form; [`fit_plume`]: its parameters fitted to a
//!   scan ([`PlumeFitProblem`], [`PlumeFit`]), written as a plume file that
//!   sweeps read (`plume = { from = "PLUME.toml" }`, [`resolve_plume_from`]).
//! - [`LiveWorld`]: the same tunnel, the same step, driven on demand for a
//!   rehearsed experiment session (robots' telemetry out, tracked headings
//!   in).
//!
//! It depends on `datasets` only: the synthetic lab (cameras, video, rose
//! patterns, wind boards, rendered frames) is the `synth` crate.
#![deny(missing_docs)]

mod algorithms;
mod angle;
mod config;
mod contact;
mod engine;
mod error;
mod flow;
mod infrared;
mod live;
mod obstacle_handling;
mod obstacles;
mod odor_sensor;
mod odor_threshold;
mod plume;
mod probabilistic;
mod profile;
mod robot;
mod scan;
mod sweep;
mod wind;
mod wind_bias;
mod wind_grid;
mod world;

pub use algorithms::{
    plume_side, Algorithm, Casting, Decision, Formation, FormationForces, Observation,
    PlumeLostFilter, RobotCentric, RobotIo, SurgeCast, SurgeSpiral, TeamMate, TARGETS,
};
pub use angle::wrap_angle;
pub use config::{
    AlgorithmConfig, ArenaConfig, Avoidance, Contact, FormationParameters, FormationStart, HitRule,
    LowConfidence, ObstacleHandling, OdorSensorConfig, OdorThreshold, PlumeConfig,
    RobotCentricConfig, RobotConfig, RobotKind, SimConfig, SourceConfig, StraightProfile,
    TeamConfig, WindConfig, WindFieldConfig, WindGridFile, WindSensorBias, WindSensorConfig,
    KHEPERA3_RADIUS_M, KHEPERA3_TOP_SPEED_M_S, KHEPERA3_WHEEL_BASE_M, KHEPERA3_WHEEL_DIAMETER_M,
    MAX_RUNS_PER_CONFIGURATION,
};
pub use contact::{separate_bodies, Disc, MAX_CONTACT_PASSES};
pub use engine::{simulate_run, RunContext};
pub use error::SimError;
pub use flow::{CarriedPlume, LocalAir};
pub use infrared::{ir_ambient, ir_value, InfraredRing, Surroundings, IR_ANGLES_DEG, IR_SENSORS};
pub use live::{LiveWorld, Telemetry};
pub use obstacle_handling::{Braitenberg, WallFollowing, AVOIDANCE_WEIGHTS};
pub use odor_sensor::OdorSensor;
pub use odor_threshold::AdaptiveThreshold;
pub use plume::{FilamentPlume, Plume, StraightPlume};
pub use probabilistic::{Belief, Particle};
pub use profile::{concentration_trace, plume_profile, ConcentrationTrace, PlumeProfile};
pub use robot::Body;
pub use scan::{
    fit_plume, plume_file_text, resolve_plume_from, resolve_plume_from_at, synthetic_scan,
    synthetic_scan_along, wind_grid_text, wind_layer_height, FitError, FitOptions, FitParameter,
    FitResidual, FittedValue, GridAxis, MeanPlume, PlumeFileError, PlumeFit, PlumeFitProblem,
    ScanBoard, ScanGrid, ScanPlan, WindMapLayer, PLUME_FORMAT,
};
pub use sweep::{
    run_path, run_seed, run_sweep, ConfigurationSummary, PlannedRun, Shard, Sweep, SweepOptions,
    SweepSummary, UnknownConfiguration, UnknownRun,
};
pub use wind::{WindField, WindMeasurement, WindSensor};
pub use wind_grid::{GridError, GridSample, WindGrid};
