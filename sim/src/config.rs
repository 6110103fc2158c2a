//! What one simulated configuration is made of. Every field has the thesis's
//! value as its default (sections 2.2 and 3.2.2), so a sweep file only states
//! what differs. Units are SI except where a name says otherwise (`_deg`).

use std::path::{Path, PathBuf};
use std::sync::Arc;

use serde::{Deserialize, Serialize};

use crate::error::SimError;
use crate::wind_grid::{GridError, WindGrid};

/// One configuration of the simulator: arena, plume, sensors, robots and
/// algorithm. Runs of a configuration differ only in their seed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimConfig {
    /// The label runs are grouped by (`A`, `casting-beta-10`, ...).
    pub label: String,
    /// Runs of this configuration; `None` takes the sweep's `runs_per_configuration`.
    #[serde(default)]
    pub runs: Option<usize>,
    /// The floor robots drive on.
    #[serde(default)]
    pub arena: ArenaConfig,
    /// The odor source disc.
    #[serde(default)]
    pub source: SourceConfig,
    /// The wind field.
    #[serde(default)]
    pub wind: WindConfig,
    /// The odor plume model.
    #[serde(default)]
    pub plume: PlumeConfig,
    /// The odor sensor and its "in plume" threshold.
    #[serde(default)]
    pub odor_sensor: OdorSensorConfig,
    /// The wind-direction sensor.
    #[serde(default)]
    pub wind_sensor: WindSensorConfig,
    /// The robots' kinematics.
    #[serde(default)]
    pub robot: RobotConfig,
    /// How many robots start together, and where.
    #[serde(default)]
    pub team: TeamConfig,
    /// The plume-tracking algorithm and its parameters.
    pub algorithm: AlgorithmConfig,
    /// Obstacles on the floor (thesis 3.4, `[[configurations.obstacles]]`);
    /// none by default, and then left out of the configuration's JSON so
    /// earlier sweeps' files stay byte-identical.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub obstacles: Vec<datasets::Obstacle>,
    /// How the robots deal with obstacles through their infrared ring
    /// (3.4.2); `None` (the default): they do not (no ring, today's
    /// behaviour), and then left out of the configuration's JSON.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub obstacle_handling: Option<ObstacleHandling>,
    /// The "in plume" threshold the algorithms judge readings by: each
    /// robot's fixed one from its fresh-air baseline (the default, left out
    /// of the JSON), or the additive-increase multiplicative-decrease one
    /// of eqs. 3.32-3.33.
    #[serde(default, skip_serializing_if = "OdorThreshold::is_fixed")]
    pub odor_threshold: OdorThreshold,
    /// A run that has not reached the source after this long fails;
    /// `None` (the default): no limit, as the thesis's simulated runs
    /// (3.2.2: a run ended at the source or at a wall) and its real ones
    /// (3.2.1: at the target, a wall or a give-up) had none. Every
    /// algorithm's run ends without one: upwind legs reach the source or
    /// the upwind wall, casts and spirals a wall, surge-cast gives up.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub time_limit_s: Option<f64>,
    /// Simulation time step (the thesis's 32 ms).
    #[serde(default = "defaults::dt_s")]
    pub dt_s: f64,
    /// Poses and odor readings are recorded every this many seconds
    /// (rounded to whole steps); behaviour changes and wind readings always.
    #[serde(default = "defaults::log_interval_s")]
    pub log_interval_s: f64,
}

/// Runs of one configuration a sweep may ask for.
pub const MAX_RUNS_PER_CONFIGURATION: usize = 100_000;

mod defaults {
    pub fn dt_s() -> f64 {
        0.032
    }
    pub fn log_interval_s() -> f64 {
        0.096
    }
}

/// The arena: a rectangle from (0, 0) to (length, width), wind along +x.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ArenaConfig {
    /// Along the wind (the thesis's 16 m).
    pub length_m: f64,
    /// Across the wind (4 m).
    pub width_m: f64,
}

impl Default for ArenaConfig {
    fn default() -> Self {
        ArenaConfig {
            length_m: 16.0,
            width_m: 4.0,
        }
    }
}

/// The source disc; `y_m` defaults to the arena's centre line.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SourceConfig {
    /// Distance of the source's centre from the upwind wall (1 m).
    pub x_m: f64,
    /// Its cross-wind position; `None`: the centre line.
    pub y_m: Option<f64>,
    /// Radius of the source area (12 cm).
    pub radius_m: f64,
    /// A run succeeds when a robot's body comes within this distance of
    /// the source area (0: the body touches it, the thesis's "physical
    /// vicinity"). See the README on surge-spiral for why it matters.
    #[serde(skip_serializing_if = "is_zero")]
    pub reach_margin_m: f64,
    /// The source moving across the wind during the run (thesis 5.3:
    /// `motion = { crosswind_m = 0.92, speed_m_s = 0.01 }`), from the
    /// release on, centred where it stands; `None` (the default): still.
    /// The plume is emitted from where it is, and success is reaching it
    /// there; the run's metadata records the motion.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub motion: Option<datasets::SourceMotion>,
}

impl Default for SourceConfig {
    fn default() -> Self {
        SourceConfig {
            x_m: 1.0,
            y_m: None,
            radius_m: 0.12,
            reach_margin_m: 0.0,
            motion: None,
        }
    }
}

/// Fields added after the first sweeps are left out of a configuration's
/// JSON while they hold their default, so that the run files of every
/// earlier sweep stay byte-identical (the JSON is in each run's notes).
fn is_zero(v: &f64) -> bool {
    *v == 0.0
}

/// The tunnel's wind blowing along +x, optionally drifting sideways and
/// with a fluctuating direction (an Ornstein-Uhlenbeck process shared by
/// the whole arena); uniform by default, or varying over the arena as
/// `field` says (see [`WindFieldConfig`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct WindConfig {
    /// Mean wind speed (1 m/s).
    pub speed_m_s: f64,
    /// Sideways drift of the plume in metres per metre downwind (the
    /// tunnel's 0.05); the wind gets that cross-wind component.
    pub drift_per_m: f64,
    /// Standard deviation of the direction fluctuation, degrees (0: none).
    pub direction_sd_deg: f64,
    /// Correlation time of the direction fluctuation.
    pub direction_tau_s: f64,
    /// How the wind varies over the arena: `"uniform"` (the default, the
    /// laminar tunnel of 2.1.7), `"around-obstacles"` (the built-in flow
    /// around the configuration's tall obstacles, with a turbulent wake
    /// behind each) or `{ from = "FILE.csv" }` (a gridded field as a CFD
    /// program or a measured wind map exports it). Left out of the
    /// configuration's JSON while uniform.
    #[serde(skip_serializing_if = "WindFieldConfig::is_uniform")]
    pub field: WindFieldConfig,
}

impl Default for WindConfig {
    fn default() -> Self {
        WindConfig {
            speed_m_s: 1.0,
            drift_per_m: 0.0,
            direction_sd_deg: 0.0,
            direction_tau_s: 5.0,
            field: WindFieldConfig::Uniform,
        }
    }
}

/// How the wind varies over the arena (`wind.field`; the models are in
/// [`crate::WindField`]'s docs and the README's section on the flow).
#[derive(Debug, Clone, Default, PartialEq)]
pub enum WindFieldConfig {
    /// The same wind everywhere (`"uniform"`): the laminar tunnel.
    #[default]
    Uniform,
    /// Potential flow around the configuration's tall obstacles, slower and
    /// turbulent in a wake behind each (`"around-obstacles"`); surface
    /// obstacles leave the wind as it is, so with no tall obstacle this is
    /// the uniform field.
    AroundObstacles,
    /// A gridded field read from a file (`{ from = "FILE.csv" }`, format in
    /// [`crate::WindGrid`]).
    File(WindGridFile),
}

impl WindFieldConfig {
    /// The words of a field written as a string.
    const UNIFORM: &'static str = "uniform";
    const AROUND_OBSTACLES: &'static str = "around-obstacles";

    /// True for the default, uniform field.
    pub fn is_uniform(&self) -> bool {
        matches!(self, WindFieldConfig::Uniform)
    }
}

impl Serialize for WindFieldConfig {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            WindFieldConfig::Uniform => s.serialize_str(Self::UNIFORM),
            WindFieldConfig::AroundObstacles => s.serialize_str(Self::AROUND_OBSTACLES),
            WindFieldConfig::File(file) => file.serialize(s),
        }
    }
}

impl<'de> Deserialize<'de> for WindFieldConfig {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct Field;
        impl<'de> serde::de::Visitor<'de> for Field {
            type Value = WindFieldConfig;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                write!(
                    f,
                    "\"{}\", \"{}\" or {{ from = \"FILE.csv\" }}",
                    WindFieldConfig::UNIFORM,
                    WindFieldConfig::AROUND_OBSTACLES
                )
            }
            fn visit_str<E: serde::de::Error>(self, v: &str) -> Result<Self::Value, E> {
                match v {
                    WindFieldConfig::UNIFORM => Ok(WindFieldConfig::Uniform),
                    WindFieldConfig::AROUND_OBSTACLES => Ok(WindFieldConfig::AroundObstacles),
                    other => Err(E::invalid_value(serde::de::Unexpected::Str(other), &self)),
                }
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(
                self,
                map: A,
            ) -> Result<Self::Value, A::Error> {
                WindGridFile::deserialize(serde::de::value::MapAccessDeserializer::new(map))
                    .map(WindFieldConfig::File)
            }
        }
        d.deserialize_any(Field)
    }
}

/// A gridded wind field's file: where it is and which height of it to take.
/// Its grid is read once, when the sweep is read ([`SimConfig::load_wind_file`]),
/// and shared by every run; a configuration never read that way reads it
/// when its tunnel is built, from `from` as the working directory sees it.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WindGridFile {
    /// The CSV file, relative to the sweep file (as written there: the
    /// run's notes keep it so).
    pub from: PathBuf,
    /// For a file with a `z` column holding several heights: the height of
    /// the odor sensors, metres; the layer nearest it is taken. A file
    /// without `z` is one layer, whatever this says.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub height_m: Option<f64>,
    /// The grid, once read.
    #[serde(skip)]
    grid: Option<Arc<WindGrid>>,
}

/// Files are the same file whether or not their grid has been read.
impl PartialEq for WindGridFile {
    fn eq(&self, other: &Self) -> bool {
        self.from == other.from && self.height_m == other.height_m
    }
}

impl WindGridFile {
    /// A file not yet read.
    pub fn new(from: impl Into<PathBuf>, height_m: Option<f64>) -> Self {
        WindGridFile {
            from: from.into(),
            height_m,
            grid: None,
        }
    }

    /// Its grid, if it has been read.
    pub fn grid(&self) -> Option<&Arc<WindGrid>> {
        self.grid.as_ref()
    }

    /// The grid read (`from` relative to `base`), checked against `arena`.
    pub(crate) fn read(
        &self,
        base: &Path,
        arena: &ArenaConfig,
    ) -> Result<Arc<WindGrid>, GridError> {
        let grid = WindGrid::read(&base.join(&self.from), self.height_m)?;
        grid.check_inside(arena.length_m, arena.width_m)?;
        Ok(Arc::new(grid))
    }
}

/// The odor plume model.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "model", rename_all = "kebab-case", deny_unknown_fields)]
pub enum PlumeConfig {
    /// Farrell's filament model as in the thesis (2.2.3).
    Filament {
        /// Filaments emitted per second (100).
        #[serde(default = "filament::rate_hz")]
        rate_hz: f64,
        /// Width of a new filament (10 cm).
        #[serde(default = "filament::initial_width_m")]
        initial_width_m: f64,
        /// Random-walk velocity of a filament, m/s per axis (see
        /// [`crate::FilamentPlume`] for why this is a velocity).
        #[serde(default = "filament::sigma_p_m_s")]
        sigma_p_m_s: f64,
        /// Growth of a filament's squared width, m^2/s (4e-7).
        #[serde(default = "filament::gamma_m2_s")]
        gamma_m2_s: f64,
        /// Particles per filament (s).
        #[serde(default = "filament::particles")]
        particles: f64,
        /// The plume's own sideways drift, metres across per metre
        /// downwind, on top of the wind's (`wind.drift_per_m` turns the wind
        /// the robots feel as well; this moves only the filaments): what a
        /// fit to a tunnel scan finds (`plumelab tunnel fit`). 0 by
        /// default, and then left out of the configuration's JSON.
        #[serde(default, skip_serializing_if = "is_zero")]
        drift_per_m: f64,
    },
    /// The theory's straight binary plume (3.3.1): concentration 1 within
    /// `width_m / 2` of the line from the source downwind, else 0.
    Straight {
        /// Width of the band (35.4 cm, Table 3.2).
        #[serde(default = "straight_width_m")]
        width_m: f64,
        /// The concentration across the band: 1 (`flat`, the default,
        /// left out of the configuration's JSON) or 1 - (2 y / width)^2
        /// (`parabolic`, the odor-hit probability of 4.4.2's abstract
        /// simulation, eq. 4.27, with a width of 50 cm).
        #[serde(default, skip_serializing_if = "StraightProfile::is_flat")]
        profile: StraightProfile,
    },
}

/// The concentration across the straight plume's band.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum StraightProfile {
    /// 1 everywhere in the band (the theory's binary plume, 3.3.1).
    #[default]
    Flat,
    /// 1 - (2 y / width)^2, y the distance from the centre line (eq. 4.27).
    Parabolic,
}

impl StraightProfile {
    fn is_flat(&self) -> bool {
        *self == StraightProfile::Flat
    }
}

mod filament {
    pub fn rate_hz() -> f64 {
        100.0
    }
    pub fn initial_width_m() -> f64 {
        0.1
    }
    pub fn sigma_p_m_s() -> f64 {
        0.1
    }
    pub fn gamma_m2_s() -> f64 {
        4e-7
    }
    pub fn particles() -> f64 {
        8.3e9
    }
}

fn straight_width_m() -> f64 {
    0.354
}

impl Default for PlumeConfig {
    fn default() -> Self {
        PlumeConfig::Filament {
            rate_hz: filament::rate_hz(),
            initial_width_m: filament::initial_width_m(),
            sigma_p_m_s: filament::sigma_p_m_s(),
            gamma_m2_s: filament::gamma_m2_s(),
            particles: filament::particles(),
            drift_per_m: 0.0,
        }
    }
}

impl PlumeConfig {
    /// The model's name as written in run metadata (`filament`, `straight`).
    pub fn name(&self) -> &'static str {
        match self {
            PlumeConfig::Filament { .. } => "filament",
            PlumeConfig::Straight { .. } => "straight",
        }
    }

    /// The plume's own sideways drift per metre downwind (the filament
    /// model's `drift_per_m`; 0 for the straight plume).
    pub fn drift_per_m(&self) -> f64 {
        match self {
            PlumeConfig::Filament { drift_per_m, .. } => *drift_per_m,
            PlumeConfig::Straight { .. } => 0.0,
        }
    }
}

/// The robot's odor sensor as its odor board reports it (a MiCS-5521 VOC
/// sensor, thesis 2.1.3; see [`crate::OdorSensor`]), in the board's ADC
/// counts, and the rule that turns its fresh-air baseline into each
/// robot's "in plume" threshold.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct OdorSensorConfig {
    /// The fresh-air reading, counts. The thesis gives no absolute level
    /// (Figure 3.5's bars are "arbitrary units" starting at each run's
    /// baseline); 200 keeps the readings clear of zero, so that noise below
    /// the baseline is recorded as it is.
    pub baseline: f64,
    /// Counts per unit of the plume model's concentration; `None`: the
    /// thesis's threshold margin ([`datasets::ThresholdRule::THESIS_DELTA`],
    /// 100 counts) at the concentration the plume model calls "in plume"
    /// by default ([`crate::Plume::default_threshold`]: the one that makes
    /// the filament plume the 35 cm of Table 3.2). The thesis tuned both by
    /// hand (Figure 3.10) and the sensor's sensitivity is not on its
    /// datasheet (2.1.3), so this is the gain that makes the two agree.
    pub gain: Option<f64>,
    /// Standard deviation of the reading's Gaussian noise, counts. Table
    /// 3.2: the odor sensor error is "negligible" on the real robots and
    /// "Gaussian, small" in simulation; 2 counts is a fiftieth of the
    /// threshold margin, so fresh air never reads as plume.
    pub noise_sd: f64,
    /// Time for the response to a step in concentration to reach 90 % of
    /// it, rising (2.1.3: about 0.1 s upon exposure to ethanol; Table 3.2's
    /// t90 of about 0.1 s). 0: at once.
    pub rise_t90_s: f64,
    /// The same falling, as the sensor recovers in fresh air (2.1.3: about
    /// 1 s). 0: at once.
    pub recovery_t90_s: f64,
    /// How each robot's threshold follows from its fresh-air baseline: the
    /// thesis's plume threshold "was set to 100 units above the baseline"
    /// (Figure 3.5), `{ delta = 100.0 }`.
    pub threshold_rule: datasets::ThresholdRule,
    /// Seconds of fresh-air readings (one per step) each robot's baseline
    /// takes before it is released ("a few measurement samples in fresh
    /// air", 5.2; 2 s at the 32 ms step are 63 readings, whose mean is
    /// within a third of a count of the sensor's baseline).
    pub baseline_s: f64,
    /// How far ahead of the robot's centre the sensor sits (0: at the
    /// centre; the real robots' sensor is about 7 cm ahead).
    #[serde(skip_serializing_if = "is_zero")]
    pub forward_offset_m: f64,
}

impl Default for OdorSensorConfig {
    fn default() -> Self {
        OdorSensorConfig {
            baseline: 200.0,
            gain: None,
            noise_sd: 2.0,
            rise_t90_s: 0.1,
            recovery_t90_s: 1.0,
            threshold_rule: datasets::ThresholdRule::THESIS,
            baseline_s: 2.0,
            forward_offset_m: 0.0,
        }
    }
}

/// The wind-direction sensor: the wind vector plus N(0, sigma_a^2) on each
/// component (eq. 2.14), as an angle in the robot frame, as the board's
/// estimator reports it.
///
/// The defaults are the model of the thesis's simulation (2.2.5). The
/// older board that gave every Table 3.1 real run its wind readings
/// (2.1.4.2) is `{ sensors = 4, resolution_deg = 10.0, sigma_a_m_s = 0.17 }`:
/// 4 thermistors around a star-shaped obstacle, its estimator evaluating
/// directions 10 degrees apart, "accuracies in the order of +-10 degrees"
/// (0.17 m/s of noise on a 1 m/s wind is 10 degrees). Its estimator had no
/// prior term, nor has eq. 2.14 (each reading is independent of the last).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct WindSensorConfig {
    /// m/s; 0 is a perfect sensor; the thesis's 0.1 is about 5.7 degrees at 1 m/s.
    pub sigma_a_m_s: f64,
    /// Thermistors on the board (6: the second board, 2.1.4; 4: the first,
    /// 2.1.4.2), recorded with the runs (parameter `wind_sensors`). Eq.
    /// 2.14 has no thermistors: the count changes the readings only
    /// through the noise and resolution that go with it.
    #[serde(skip_serializing_if = "is_six")]
    pub sensors: u32,
    /// The estimator's resolution, degrees: readings (in the robot frame)
    /// are the nearest direction of a grid this fine, as the first board's
    /// estimator evaluated directions 10 degrees apart (2.1.4.2). 0: none
    /// (the second board refines down to 0.7 degrees, below its noise).
    #[serde(skip_serializing_if = "is_zero")]
    pub resolution_deg: f64,
    /// A uniform error of up to this many degrees either way added to
    /// every reading (0: none): 4.4.2's abstract simulation reads the
    /// wind as U(-w_e, w_e), w_e = 360/32 = 11.25 degrees (eq. 4.26), with
    /// `sigma_a_m_s = 0`.
    #[serde(skip_serializing_if = "is_zero")]
    pub uniform_error_deg: f64,
    /// The older board's error that depends on where the wind comes from
    /// in the robot's frame (2.1.4.2; see [`WindSensorBias`]); `None` (the
    /// default): none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bias: Option<WindSensorBias>,
    /// Repeat a reading whose confidence is below a threshold that drops
    /// with every repeat (3.4.2, item 1); `None` (the default): every
    /// reading is taken as it is.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub low_confidence: Option<LowConfidence>,
}

/// A wind reading's systematic error as a function of the direction the
/// wind comes from in the robot's frame, a: `amplitude_deg * sin(harmonic
/// * a + phase_deg)` added to the reading before the estimator's grid.
///
/// The first board's 4 thermistors sat around a star-shaped obstacle
/// whose wake cools them "differently and as a function of the wind
/// direction" (2.1.4.2, Figure 2.8): its error repeats with the board's
/// 4-fold symmetry (harmonic 4) and reached "+-10 degrees in general",
/// 25 at "a few critical angles". The thesis gives no curve; a harmonic of
/// the symmetry is the smallest model with that shape. Chapter 3's real
/// runs show such errors: cross-wind legs "almost systematically biased
/// towards the downwind direction", upwind legs "2-5 degrees higher than
/// what was configured" (3.3.3.3, which blames the 10 degree resolution,
/// `resolution_deg`; the two together are the first board).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WindSensorBias {
    /// Largest error, degrees.
    pub amplitude_deg: f64,
    /// Periods of the error over one turn of the robot (4: the first board's symmetry).
    #[serde(default = "bias_harmonic")]
    pub harmonic: u32,
    /// Phase of the error, degrees (0: none where the wind comes from straight ahead).
    #[serde(default)]
    pub phase_deg: f64,
}

fn bias_harmonic() -> u32 {
    4
}

fn is_six(v: &u32) -> bool {
    *v == 6
}

impl Default for WindSensorConfig {
    fn default() -> Self {
        WindSensorConfig {
            sigma_a_m_s: 0.1,
            sensors: 6,
            resolution_deg: 0.0,
            uniform_error_deg: 0.0,
            bias: None,
            low_confidence: None,
        }
    }
}

/// Khepera III wheel base (distance between the wheels' contact points).
pub const KHEPERA3_WHEEL_BASE_M: f64 = 0.0884;
/// Khepera III top wheel speed (about 30 cm/s, thesis 7.1).
pub const KHEPERA3_TOP_SPEED_M_S: f64 = 0.3;
/// Khepera III body radius (12 cm diameter).
pub const KHEPERA3_RADIUS_M: f64 = 0.06;
/// Khepera III nominal wheel diameter (what its odometry and motor
/// commands assume).
pub const KHEPERA3_WHEEL_DIAMETER_M: f64 = 0.041;
/// Which robot drives.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RobotKind {
    /// Khepera III: differential drive, 12 cm diameter, 8.84 cm wheel base.
    Khepera3,
    /// A holonomic point that turns instantly (the theory's robot).
    Point,
}

impl RobotKind {
    /// The body's radius (0 for the point).
    pub fn radius_m(&self) -> f64 {
        match self {
            RobotKind::Khepera3 => KHEPERA3_RADIUS_M,
            RobotKind::Point => 0.0,
        }
    }

    /// The kind's name as written in run metadata.
    pub fn name(&self) -> &'static str {
        match self {
            RobotKind::Khepera3 => "khepera3",
            RobotKind::Point => "point",
        }
    }
}

/// The robots' kinematics.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RobotConfig {
    /// Which robot.
    pub kind: RobotKind,
    /// Forward speed on straight lines.
    pub speed_m_s: f64,
    /// The right wheel's true diameter minus the left's, metres (a
    /// Khepera III only; 0, the default: equal wheels). The robot drives
    /// and keeps its odometry by the nominal diameter
    /// ([`crate::KHEPERA3_WHEEL_DIAMETER_M`]), so a mismatch bends what it
    /// believes is a straight path without its knowing: the thesis's
    /// robots had 0.08 mm (8e-5, Figure 3.5), which curves a straight leg
    /// on a circle of 45 m radius (counter-clockwise for a larger right
    /// wheel). Its wind readings, taken in its true frame, are turned into
    /// the arena frame by its odometry's heading.
    #[serde(skip_serializing_if = "is_zero")]
    pub wheel_mismatch_m: f64,
}

impl Default for RobotConfig {
    fn default() -> Self {
        RobotConfig {
            kind: RobotKind::Khepera3,
            speed_m_s: 0.106,
            wheel_mismatch_m: 0.0,
        }
    }
}

/// A team of robots released on the plume's centre line at evenly spaced x
/// positions in `start_x_m` (interval centres: one robot starts in the
/// middle, by default 15.5 m: 14.5 m downwind of the source at 1 m, where
/// the thesis released its robots, 3.2.1 and 3.2.2).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TeamConfig {
    /// Robots released together (1 to 50).
    pub size: u32,
    /// The x interval they are spread over, metres (the first robot nearest the source).
    pub start_x_m: [f64; 2],
    /// A crosswind line instead (thesis 5.2): every robot at the middle of
    /// `start_x_m`, `spacing_m` apart across the wind, placed `left`,
    /// `middle` or `right` of the plume; `None` (the default): the line
    /// along the wind above.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub formation: Option<FormationStart>,
    /// The crosswind line's spacing, metres; `None`: 0.25 m, about where
    /// the formation's forces balance for 3 robots (see the README's
    /// "Formation").
    #[serde(skip_serializing_if = "Option::is_none")]
    pub spacing_m: Option<f64>,
    /// Whether the robots' bodies can overlap (see [`Contact`]).
    #[serde(skip_serializing_if = "Contact::is_none")]
    pub contact: Contact,
    /// How robots keep clear of each other (steer-apart by default, left
    /// out of the JSON then).
    #[serde(skip_serializing_if = "Avoidance::is_steer_apart")]
    pub avoidance: Avoidance,
}

/// What happens when two robots' bodies meet.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Contact {
    /// Nothing: bodies pass through each other (only the steering apart
    /// keeps them apart), as every sweep before contact was modelled.
    #[default]
    None,
    /// Bodies are rigid discs that cannot overlap: after every step's
    /// moves, overlapping bodies are pushed apart (the rule is
    /// [`crate::separate_bodies`]'s), as the thesis's Webots robots
    /// "physically interacting with each other" (3.5.2) were.
    Rigid,
}

impl Contact {
    fn is_none(&self) -> bool {
        *self == Contact::None
    }
}

impl Default for TeamConfig {
    fn default() -> Self {
        TeamConfig {
            size: 1,
            start_x_m: [15.0, 16.0],
            formation: None,
            spacing_m: None,
            contact: Contact::None,
            avoidance: Avoidance::SteerApart,
        }
    }
}

/// Where a crosswind line of robots starts against the plume (thesis
/// 5.2), left and right as seen facing upwind (left is -y).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum FormationStart {
    /// Slightly left of the plume: only the rightmost robot in it.
    Left,
    /// The middle robot on the plume's centre, as many on either side.
    Middle,
    /// Slightly right of the plume: only the leftmost robot in it.
    Right,
}

impl FormationStart {
    /// The name as a sweep writes it.
    pub fn name(&self) -> &'static str {
        match self {
            FormationStart::Left => "left",
            FormationStart::Middle => "middle",
            FormationStart::Right => "right",
        }
    }
}

/// The default spacing of a crosswind line, metres.
const FORMATION_SPACING_M: f64 = 0.25;
/// How far inside the plume's edge the one robot in it starts on a `left`
/// or `right` line: 10 cm off the centre line, inside the 35 cm plume of
/// Table 3.2 (its edge 17.7 cm off), its neighbour 15 cm outside it.
const FORMATION_EDGE_OFFSET_M: f64 = 0.10;

impl TeamConfig {
    /// The x coordinate robot `i` of the team starts at.
    pub fn start_x(&self, i: u32) -> f64 {
        let [a, b] = self.start_x_m;
        if self.formation.is_some() {
            return (a + b) / 2.0;
        }
        a + (b - a) * (i as f64 + 0.5) / self.size as f64
    }

    /// The crosswind offset robot `i` starts at from the plume's centre
    /// line (0 but on a crosswind line). Robot 0 is the leftmost facing
    /// upwind (lowest y).
    pub fn start_offset_y(&self, i: u32) -> f64 {
        let Some(start) = self.formation else {
            return 0.0;
        };
        let spacing = self.spacing_m.unwrap_or(FORMATION_SPACING_M);
        let last = self.size.saturating_sub(1) as f64;
        let i = i as f64;
        match start {
            FormationStart::Middle => (i - last / 2.0) * spacing,
            // Rightmost (highest y) just inside the plume.
            FormationStart::Left => -FORMATION_EDGE_OFFSET_M - (last - i) * spacing,
            FormationStart::Right => FORMATION_EDGE_OFFSET_M + i * spacing,
        }
    }
}

/// The force model's parameters (5.2), a sweep's
/// `algorithm = { kind = "formation", r = 0.1225 }`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FormationParameters {
    /// The mean forward speed s, m/s (the thesis's 7.1 cm/s).
    #[serde(default = "formation_defaults::s_m_s")]
    pub s_m_s: f64,
    /// The constant upwind drag u (1).
    #[serde(default = "formation_defaults::one")]
    pub u: f64,
    /// The weight a of the attractive force (1).
    #[serde(default = "formation_defaults::one")]
    pub a: f64,
    /// The weight r of the repulsive force, m^2 (0.1225 for 3 robots,
    /// 0.4225 for 5).
    pub r: f64,
    /// The forward speed's factor k_v (1).
    #[serde(default = "formation_defaults::one")]
    pub k_v: f64,
    /// The differential speed's factor k_h (1).
    #[serde(default = "formation_defaults::one")]
    pub k_h: f64,
}

mod formation_defaults {
    pub fn s_m_s() -> f64 {
        0.071
    }
    pub fn one() -> f64 {
        1.0
    }
}

impl FormationParameters {
    /// The thesis's parameters (5.2) with repulsion `r`.
    pub fn thesis(r: f64) -> Self {
        FormationParameters {
            s_m_s: formation_defaults::s_m_s(),
            u: 1.0,
            a: 1.0,
            r,
            k_v: 1.0,
            k_h: 1.0,
        }
    }

    /// Checks every value; the error names the field.
    pub(crate) fn check(&self) -> Result<(), (&'static str, String)> {
        let fields = [
            ("s_m_s", self.s_m_s),
            ("u", self.u),
            ("a", self.a),
            ("r", self.r),
            ("k_v", self.k_v),
            ("k_h", self.k_h),
        ];
        for (field, v) in fields {
            if !(v.is_finite() && v >= 0.0) {
                return Err((field, format!("must be zero or positive, got {v}")));
            }
        }
        if !(self.s_m_s > 0.0 && self.s_m_s <= 5.0) {
            return Err((
                "s_m_s",
                format!("must be within 0..5 m/s, got {}", self.s_m_s),
            ));
        }
        Ok(())
    }
}

/// The plume-tracking algorithm and its parameters (3.1).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum AlgorithmConfig {
    /// Upwind at `beta_deg` to the wind until the plume is lost for
    /// `d_lost_m`, then cross-wind back until odor is hit.
    Casting {
        /// Angle of the upwind legs to the wind, degrees.
        beta_deg: f64,
        /// Plume-lost distance, metres.
        d_lost_m: f64,
    },
    /// Straight upwind until lost, then an Archimedean spiral of gap `d_gap_m`.
    SurgeSpiral {
        /// Growth of the spiral's radius per turn, metres.
        d_gap_m: f64,
        /// Plume-lost distance, metres.
        d_lost_m: f64,
    },
    /// Straight upwind until lost, then cross-wind `d_cast_m` to each side;
    /// gives up if that finds no odor.
    SurgeCast {
        /// Cross-wind distance to each side, metres.
        d_cast_m: f64,
        /// Plume-lost distance, metres.
        d_lost_m: f64,
    },
    /// The crosswind formation (chapter 5): every robot steers by virtual
    /// upwind and crosswind forces from its team mates' relative positions
    /// and shared odor readings (eqs. 5.1-5.8); a team of two or more.
    Formation(FormationParameters),
    /// The robot-centric probabilistic algorithm (4.4): a particle filter
    /// of the source's position around the robot, and every loop the wheel
    /// turn towards the target that promises the most information. Every
    /// default is the thesis's (4.4.2, 4.4.3, Table 4.2).
    RobotCentric(RobotCentricConfig),
}

/// The robot-centric algorithm's parameters (4.4, the tables of 4.4.2 and
/// 4.4.3). `algorithm = { kind = "robot-centric", particles = 256 }` states
/// only what differs from the thesis's.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RobotCentricConfig {
    /// Particles of the source belief (1024; 4.4.2 varies 256 to 1024).
    pub particles: u32,
    /// The perception-to-action loop: one odor hit, one wind reading, one
    /// decision every this many seconds (128 ms; rounded to whole steps).
    pub loop_interval_s: f64,
    /// Distance of the 10 evaluated targets from the robot, t (25 cm).
    pub target_distance_m: f64,
    /// Differential speed d (5.8 cm/s): turning, one wheel runs this much
    /// faster than the forward speed s (`robot.speed_m_s`) and the other
    /// this much slower.
    pub differential_speed_m_s: f64,
    /// How an odor reading becomes the probability of a hit: eq. 4.28
    /// (`log2`, Webots) or eq. 4.29 (`linear`, the real robots).
    pub hits: HitRule,
    /// The concentration ceiling p_t of the hit rule (9 for eq. 4.28 on
    /// Webots' scale; 4096 counts for eq. 4.29 on the real robots).
    pub p_t: f64,
    /// Side of the square around the robot the particles cover and the
    /// quality histograms bin (4 m).
    pub area_m: f64,
    /// Particles moved to random places in that square at the end of each
    /// loop, round robin, to forget old observations (8).
    pub relocated_per_loop: u32,
    /// Every loop each particle moves by a uniform step of up to this much
    /// along each axis, which flattens the belief (the thesis gives no
    /// figure; 1 cm).
    pub diffusion_m: f64,
}

impl Default for RobotCentricConfig {
    fn default() -> Self {
        RobotCentricConfig {
            particles: 1024,
            loop_interval_s: 0.128,
            target_distance_m: 0.25,
            differential_speed_m_s: 0.058,
            hits: HitRule::Log2,
            p_t: 9.0,
            area_m: 4.0,
            relocated_per_loop: 8,
            diffusion_m: 0.01,
        }
    }
}

/// How the robot-centric algorithm turns its odor sensor's reading above
/// the fresh-air baseline, c - b (counts), into the probability of a hit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum HitRule {
    /// Eq. 4.28 (Webots): log2(c - b) / p_t, at most 1, none at or below
    /// one count. Webots' concentration units are taken as our counts
    /// above the baseline: its plume threshold of 100 (3.2.2) is our
    /// threshold margin of 100 counts.
    Log2,
    /// Eq. 4.29 (the real robots): (c - b) / p_t within 0 and 1.
    Linear,
}

impl AlgorithmConfig {
    /// The algorithm's name as written in run metadata.
    pub fn name(&self) -> &'static str {
        match self {
            AlgorithmConfig::Casting { .. } => "casting",
            AlgorithmConfig::SurgeSpiral { .. } => "surge-spiral",
            AlgorithmConfig::SurgeCast { .. } => "surge-cast",
            AlgorithmConfig::Formation(_) => "formation",
            AlgorithmConfig::RobotCentric(_) => "robot-centric",
        }
    }

    /// The plume-lost distance of the algorithms that have one (all but
    /// the formation and the robot-centric one, which keeps a belief instead).
    pub fn d_lost_m(&self) -> Option<f64> {
        match *self {
            AlgorithmConfig::Casting { d_lost_m, .. }
            | AlgorithmConfig::SurgeSpiral { d_lost_m, .. }
            | AlgorithmConfig::SurgeCast { d_lost_m, .. } => Some(d_lost_m),
            AlgorithmConfig::Formation(_) => None,
            AlgorithmConfig::RobotCentric(_) => None,
        }
    }
}

/// How the robots deal with obstacles (3.4.2), both on the wheel speeds of
/// eq. 3.31 from their infrared ring ([`crate::InfraredRing`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ObstacleHandling {
    /// Braitenberg obstacle avoidance running in parallel with the
    /// algorithm, whose heading gives the bias speeds.
    Braitenberg,
    /// The algorithm alone in open space; near an obstacle, wall following
    /// until a wind reading (every few seconds) blows towards the obstacle.
    WallFollowing,
}

impl ObstacleHandling {
    /// The name as written in a sweep and in run metadata.
    pub fn name(&self) -> &'static str {
        match self {
            ObstacleHandling::Braitenberg => "braitenberg",
            ObstacleHandling::WallFollowing => "wall-following",
        }
    }
}

/// The "in plume" threshold the algorithms judge odor readings by.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case", deny_unknown_fields)]
pub enum OdorThreshold {
    /// Each robot's threshold from its fresh-air baseline, fixed for the run
    /// ([`OdorSensorConfig::threshold_rule`]).
    #[default]
    Fixed,
    /// The additive-increase multiplicative-decrease threshold of eqs.
    /// 3.32-3.33 (see [`crate::AdaptiveThreshold`]), in sensor counts,
    /// started from the robot's fresh-air baseline.
    Adaptive {
        /// Counts the baseline rises per reading above it (the thesis's 0.01).
        #[serde(default = "aimd_alpha")]
        alpha: f64,
        /// How fast the baseline follows a reading at or below it, 0 to 1.
        beta: f64,
        /// The threshold's margin over the baseline, counts.
        delta: f64,
    },
}

fn aimd_alpha() -> f64 {
    0.01
}

impl OdorThreshold {
    /// True for the default, fixed threshold.
    pub fn is_fixed(&self) -> bool {
        *self == OdorThreshold::Fixed
    }

    fn check(&self) -> Result<(), Invalid> {
        if let OdorThreshold::Adaptive { alpha, beta, delta } = *self {
            non_negative("adaptive.alpha", alpha)?;
            positive("adaptive.beta", beta)?;
            within("adaptive.beta", beta, 0.0, 1.0)?;
            non_negative("adaptive.delta", delta)?;
        }
        Ok(())
    }
}

/// Repeated wind readings on low confidence (3.4.2, item 1): a reading
/// whose confidence is below `threshold` is taken again, the threshold
/// lowered by `decrease` each time, until one passes. The thesis gives no
/// values; the defaults repeat readings below 0.8 at most eight times.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LowConfidence {
    /// The confidence the first reading must reach, in (0, 1].
    pub threshold: f64,
    /// How much lower each repeat's threshold is.
    pub decrease: f64,
}

impl Default for LowConfidence {
    fn default() -> Self {
        LowConfidence {
            threshold: 0.8,
            decrease: 0.1,
        }
    }
}

impl LowConfidence {
    /// Whether a reading of `confidence` passes after `repeats` repeats
    /// (the threshold lowered by `decrease` each time; it always passes
    /// once the threshold is down to zero, or after
    /// [`LowConfidence::MAX_REPEATS`]: a robot does not stand measuring
    /// for ever however small the decrease).
    pub fn accepts(&self, confidence: f64, repeats: u32) -> bool {
        repeats >= Self::MAX_REPEATS
            || confidence >= self.threshold - self.decrease * repeats as f64
    }

    /// Repeats after which a reading is taken whatever its confidence.
    pub const MAX_REPEATS: u32 = 20;

    fn check(&self) -> Result<(), Invalid> {
        positive("low_confidence.threshold", self.threshold)?;
        within("low_confidence.threshold", self.threshold, 0.0, 1.0)?;
        positive("low_confidence.decrease", self.decrease)?;
        within("low_confidence.decrease", self.decrease, 0.0, 1.0)
    }
}

/// How the robots of a team keep clear of each other.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Avoidance {
    /// Robots closer than 10 cm (beyond their bodies) bend their heading
    /// away from each other (the simulator's first rule).
    #[default]
    SteerApart,
    /// Braitenberg avoidance (eq. 3.31) on the infrared ring, which senses
    /// the other robots' bodies (and walls and obstacles).
    Infrared,
}

impl Avoidance {
    fn is_steer_apart(&self) -> bool {
        *self == Avoidance::SteerApart
    }
}

impl SimConfig {
    /// The source's y coordinate (the arena's centre line unless stated).
    pub fn source_y(&self) -> f64 {
        self.source.y(&self.arena)
    }

    /// How long the plume runs before the robots start, so that it fills
    /// the arena downwind of the source.
    pub fn warm_up_s(&self) -> f64 {
        (self.arena.length_m - self.source.x_m) / self.wind.speed_m_s + 5.0
    }

    /// The source disc (filaments are born on it; reaching it is success),
    /// as the run's metadata records it.
    pub fn source_disc(&self) -> datasets::Source {
        datasets::Source {
            x: self.source.x_m,
            y: self.source_y(),
            radius_m: self.source.radius_m,
        }
    }

    /// Reads the grid of a wind field from a file (`wind.field = { from =
    /// ... }`, relative to `base`: the sweep file's folder), unless it has
    /// been read; checks it against the arena. Nothing to do for another field.
    pub fn load_wind_file(&mut self, base: &Path) -> Result<(), SimError> {
        load_wind_files(std::slice::from_mut(self), base)
    }

    /// Where a robot released at `x` starts across the wind: on the plume's
    /// centre line (the source's y, drifted with the wind and the plume's own drift).
    pub fn release_y(&self, x: f64) -> f64 {
        let source = self.source_disc();
        source.y + (x - source.x) * self.drift_per_m()
    }

    /// How far the plume's centre line moves across per metre downwind:
    /// the wind's drift and the plume's own.
    pub fn drift_per_m(&self) -> f64 {
        self.wind.drift_per_m + self.plume.drift_per_m()
    }

    /// True if the robots drive on wheel speeds from their infrared ring
    /// (obstacle handling, or infrared avoidance of each other).
    pub fn uses_infrared(&self) -> bool {
        self.obstacle_handling.is_some() || self.team.avoidance == Avoidance::Infrared
    }

    /// True if a body of `radius` at (x, y) is clear of the walls.
    pub fn arena_contains(&self, x: f64, y: f64, radius: f64) -> bool {
        x - radius >= 0.0
            && x + radius <= self.arena.length_m
            && y - radius >= 0.0
            && y + radius <= self.arena.width_m
    }

    /// Checks every value a run depends on; the error names the field.
    pub fn validate(&self) -> Result<(), SimError> {
        self.check()
            .map_err(|Invalid { field, reason }| SimError::Config {
                configuration: self.label.clone(),
                field,
                reason,
            })
    }

    /// The configuration's own fields first, then each part's, in the
    /// order a sweep file lists them.
    fn check(&self) -> Result<(), Invalid> {
        refuse(self.label.is_empty(), "label", || {
            "must not be empty".into()
        })?;
        refuse(self.label.contains(['/', '\\']), "label", || {
            format!("'{}' must not contain a path separator", self.label)
        })?;
        if let Some(runs) = self.runs {
            refuse(runs > MAX_RUNS_PER_CONFIGURATION, "runs", || {
                format!("at most {MAX_RUNS_PER_CONFIGURATION} runs, got {runs}")
            })?;
        }
        // Bounds that keep one run's work and memory finite (a typo of a
        // few zeros should be an error, not a run that never ends).
        if let Some(limit) = self.time_limit_s {
            positive("time_limit_s", limit)?;
            within("time_limit_s", limit, 0.0, 86_400.0)?;
        }
        positive("dt_s", self.dt_s)?;
        within("dt_s", self.dt_s, 1e-3, 0.5)?;
        positive("log_interval_s", self.log_interval_s)?;
        self.arena.check().map_err(|e| e.under("arena"))?;
        self.source
            .check(&self.arena)
            .map_err(|e| e.under("source"))?;
        self.wind.check().map_err(|e| e.under("wind"))?;
        self.plume.check().map_err(|e| e.under("plume"))?;
        refuse(
            !self.wind.field.is_uniform() && matches!(self.plume, PlumeConfig::Straight { .. }),
            "wind.field",
            || {
                "the straight plume (3.3.1) is a band along the mean wind and follows no flow: \
                a field that varies over the arena needs the filament plume"
                    .into()
            },
        )?;
        self.odor_sensor
            .check()
            .map_err(|e| e.under("odor_sensor"))?;
        self.wind_sensor
            .check()
            .map_err(|e| e.under("wind_sensor"))?;
        self.robot.check().map_err(|e| e.under("robot"))?;
        self.team.check(&self.arena).map_err(|e| e.under("team"))?;
        self.algorithm.check().map_err(|e| e.under("algorithm"))?;
        refuse(
            matches!(self.algorithm, AlgorithmConfig::Formation(_)) && self.team.size < 2,
            "team.size",
            || "the formation needs a team of 2 or more robots".into(),
        )?;
        self.check_release()?;
        self.check_obstacles()?;
        let wheel_driven = matches!(
            self.algorithm,
            AlgorithmConfig::Formation(_) | AlgorithmConfig::RobotCentric(_)
        );
        refuse(
            wheel_driven && self.uses_infrared(),
            if self.obstacle_handling.is_some() {
                "obstacle_handling"
            } else {
                "team.avoidance"
            },
            || {
                format!(
                    "drives by the infrared ring through a heading; the {} algorithm drives its wheels itself (no obstacle handling for it yet)",
                    self.algorithm.name()
                )
            },
        )?;
        refuse(
            self.robot.wheel_mismatch_m != 0.0 && (wheel_driven || self.uses_infrared()),
            "robot.wheel_mismatch_m",
            || {
                "is modelled for heading-steered driving only; wheel-driven behaviours (the formation, the robot-centric algorithm, infrared obstacle handling or avoidance) drive equal wheels".into()
            },
        )?;
        refuse(
            self.uses_infrared() && self.robot.kind != RobotKind::Khepera3,
            if self.obstacle_handling.is_some() {
                "obstacle_handling"
            } else {
                "team.avoidance"
            },
            || {
                "needs the Khepera III's infrared ring and wheels (robot.kind = \"khepera3\")"
                    .into()
            },
        )?;
        self.odor_threshold
            .check()
            .map_err(|e| e.under("odor_threshold"))
    }

    /// Where each robot of the team is released.
    fn release_points(&self) -> Vec<(f64, f64)> {
        (0..self.team.size)
            .map(|i| {
                let x = self.team.start_x(i);
                (x, self.release_y(x) + self.team.start_offset_y(i))
            })
            .collect()
    }

    /// Every robot released wholly on the floor and clear of the others
    /// (a crosswind line's spacing and size decide both).
    fn check_release(&self) -> Result<(), Invalid> {
        let body = self.robot.kind.radius_m();
        let release = self.release_points();
        for (i, &(x, y)) in release.iter().enumerate() {
            refuse(!self.arena_contains(x, y, body), "team", || {
                format!(
                    "robot {i} would be released at ({x:.3}, {y:.3}), its body not wholly inside the {} x {} m arena (team.size, team.spacing_m, team.start_x_m)",
                    self.arena.length_m, self.arena.width_m
                )
            })?;
        }
        if self.team.formation.is_some() && body > 0.0 {
            let spacing = (self.team.start_offset_y(1) - self.team.start_offset_y(0)).abs();
            refuse(
                self.team.size > 1 && spacing < 2.0 * body,
                "team.spacing_m",
                || {
                    format!("{spacing} m puts the robots' {body} m bodies over each other (at least {} m)", 2.0 * body)
                },
            )?;
        }
        Ok(())
    }

    /// Why `obstacle` cannot be in this configuration's arena: its sizes, whether it
    /// lies inside the arena, clear of the source's disc and of the bodies
    /// (of `body_radius`) at the robots' `release` points.
    fn obstacle_misplaced(
        &self,
        obstacle: &datasets::Obstacle,
        release: &[(f64, f64)],
        body_radius: f64,
    ) -> Result<(), String> {
        obstacle.check()?;
        let (x0, y0, x1, y1) = obstacle.bounds();
        let arena = self.arena;
        if x0 < 0.0 || y0 < 0.0 || x1 > arena.length_m || y1 > arena.width_m {
            return Err(format!(
                "reaches ({x0:.3}, {y0:.3})..({x1:.3}, {y1:.3}), outside the {} x {} m arena",
                arena.length_m, arena.width_m
            ));
        }
        let source = self.source_disc();
        if obstacle.distance(source.x, source.y) <= source.radius_m {
            return Err(format!(
                "covers the source's disc at ({}, {})",
                source.x, source.y
            ));
        }
        for (i, &(x, y)) in release.iter().enumerate() {
            if obstacle.distance(x, y) <= body_radius {
                return Err(format!(
                    "covers robot {i}'s release point ({x:.3}, {y:.3}) (a body of {body_radius} m radius)"
                ));
            }
        }
        Ok(())
    }

    /// Every obstacle inside the arena, clear of the source's disc (along
    /// all of a moving source's stroke) and of every robot's release
    /// point; the field names the obstacle (`obstacles[1]`, counted from 0
    /// as in the run's metadata).
    fn check_obstacles(&self) -> Result<(), Invalid> {
        let release = self.release_points();
        let body = self.robot.kind.radius_m();
        let source = self.source_disc();
        for (i, obstacle) in self.obstacles.iter().enumerate() {
            let field = format!("obstacles[{i}]");
            self.obstacle_misplaced(obstacle, &release, body)
                .map_err(|reason| Invalid::new(&field, reason))?;
            if let Some(motion) = self.source.motion {
                // The stroke, sampled finer than the source's radius.
                let samples = (motion.crosswind_m / source.radius_m.max(0.01)).ceil() as usize + 1;
                for k in 0..=samples {
                    let y = source.y - motion.crosswind_m / 2.0
                        + motion.crosswind_m * k as f64 / samples as f64;
                    refuse(
                        obstacle.distance(source.x, y) <= source.radius_m,
                        &field,
                        || {
                            format!(
                                "lies on the moving source's stroke (its disc at ({:.3}, {y:.3}))",
                                source.x
                            )
                        },
                    )?;
                }
            }
        }
        Ok(())
    }
}

/// Reads the grid files of `configurations`' wind fields (relative to
/// `base`), each file once however many configurations share it, each
/// grid checked against its configuration's arena.
pub(crate) fn load_wind_files(
    configurations: &mut [SimConfig],
    base: &Path,
) -> Result<(), SimError> {
    let mut read: Vec<(PathBuf, Option<f64>, Arc<WindGrid>)> = Vec::new();
    for c in configurations {
        let WindFieldConfig::File(file) = &mut c.wind.field else {
            continue;
        };
        if file.grid.is_some() {
            continue;
        }
        let failed = |source| SimError::WindGrid {
            configuration: c.label.clone(),
            source,
        };
        let path = base.join(&file.from);
        let known = read
            .iter()
            .find(|(p, h, _)| *p == path && *h == file.height_m)
            .map(|(_, _, g)| g.clone());
        let grid = match known {
            Some(grid) => {
                grid.check_inside(c.arena.length_m, c.arena.width_m)
                    .map_err(failed)?;
                grid
            }
            None => {
                let grid = file.read(base, &c.arena).map_err(failed)?;
                read.push((path, file.height_m, grid.clone()));
                grid
            }
        };
        file.grid = Some(grid);
    }
    Ok(())
}

/// A value a run cannot use: its field, named from the part that checked
/// it (`d_gap_m`) until the configuration names the part (`algorithm.d_gap_m`).
#[derive(Debug)]
struct Invalid {
    field: String,
    reason: String,
}

impl Invalid {
    fn new(field: &str, reason: String) -> Self {
        Invalid {
            field: field.into(),
            reason,
        }
    }

    /// The same value, named from the configuration that holds `part`
    /// (a whole part is named by its own name).
    fn under(self, part: &str) -> Self {
        let field = if self.field.is_empty() {
            part.to_string()
        } else {
            format!("{part}.{}", self.field)
        };
        Invalid { field, ..self }
    }
}

/// `field` refused for `reason` if `bad`.
fn refuse(bad: bool, field: &str, reason: impl FnOnce() -> String) -> Result<(), Invalid> {
    if bad {
        Err(Invalid::new(field, reason()))
    } else {
        Ok(())
    }
}

fn positive(field: &str, v: f64) -> Result<(), Invalid> {
    refuse(!(v.is_finite() && v > 0.0), field, || {
        format!("must be a positive number, got {v}")
    })
}

fn non_negative(field: &str, v: f64) -> Result<(), Invalid> {
    refuse(!(v.is_finite() && v >= 0.0), field, || {
        format!("must be zero or positive, got {v}")
    })
}

fn within(field: &str, v: f64, lo: f64, hi: f64) -> Result<(), Invalid> {
    refuse(!(v >= lo && v <= hi), field, || {
        format!("must be within {lo}..{hi}, got {v}")
    })
}

impl ArenaConfig {
    fn check(&self) -> Result<(), Invalid> {
        positive("length_m", self.length_m)?;
        within("length_m", self.length_m, 0.0, 1_000.0)?;
        positive("width_m", self.width_m)?;
        within("width_m", self.width_m, 0.0, 1_000.0)
    }
}

impl SourceConfig {
    /// Its cross-wind position in `arena` (the centre line unless stated).
    fn y(&self, arena: &ArenaConfig) -> f64 {
        self.y_m.unwrap_or(arena.width_m / 2.0)
    }

    fn check(&self, arena: &ArenaConfig) -> Result<(), Invalid> {
        positive("radius_m", self.radius_m)?;
        within("reach_margin_m", self.reach_margin_m, 0.0, 10.0)?;
        if let Some(motion) = self.motion {
            positive("motion.crosswind_m", motion.crosswind_m)?;
            within("motion.crosswind_m", motion.crosswind_m, 0.0, arena.width_m)?;
            positive("motion.speed_m_s", motion.speed_m_s)?;
            within("motion.speed_m_s", motion.speed_m_s, 0.0, 5.0)?;
            let (sy, half) = (self.y(arena), motion.crosswind_m / 2.0);
            refuse(
                sy - half <= 0.0 || sy + half >= arena.width_m,
                "motion",
                || format!("the stroke {} .. {} leaves the arena", sy - half, sy + half),
            )?;
        }
        let (sx, sy) = (self.x_m, self.y(arena));
        refuse(
            !(sx > 0.0 && sx < arena.length_m && sy > 0.0 && sy < arena.width_m),
            "",
            || format!("({sx}, {sy}) is not inside the arena"),
        )?;
        Ok(())
    }
}

impl WindConfig {
    fn check(&self) -> Result<(), Invalid> {
        positive("speed_m_s", self.speed_m_s)?;
        within("speed_m_s", self.speed_m_s, 0.05, 20.0)?;
        positive("direction_tau_s", self.direction_tau_s)?;
        non_negative("direction_sd_deg", self.direction_sd_deg)?;
        // The filament index relies on the wind always blowing downwind
        // (see plume.rs); a fluctuation this large would also not be a tunnel.
        refuse(self.direction_sd_deg > 20.0, "direction_sd_deg", || {
            format!(
                "at most 20 degrees is supported, got {}",
                self.direction_sd_deg
            )
        })?;
        refuse(
            !self.drift_per_m.is_finite() || self.drift_per_m.abs() > 0.5,
            "drift_per_m",
            || format!("must be within -0.5..0.5 m per m, got {}", self.drift_per_m),
        )?;
        if let WindFieldConfig::File(file) = &self.field {
            refuse(file.from.as_os_str().is_empty(), "field.from", || {
                "must name a file".into()
            })?;
            if let Some(h) = file.height_m {
                within("field.height_m", h, -100.0, 100.0)?;
            }
        }
        Ok(())
    }
}

impl PlumeConfig {
    fn check(&self) -> Result<(), Invalid> {
        match *self {
            PlumeConfig::Filament {
                rate_hz,
                initial_width_m,
                sigma_p_m_s,
                gamma_m2_s,
                particles,
                drift_per_m,
            } => {
                positive("rate_hz", rate_hz)?;
                refuse(
                    !drift_per_m.is_finite() || drift_per_m.abs() > 0.5,
                    "drift_per_m",
                    || format!("must be within -0.5..0.5 m per m, got {drift_per_m}"),
                )?;
                positive("initial_width_m", initial_width_m)?;
                positive("particles", particles)?;
                non_negative("sigma_p_m_s", sigma_p_m_s)?;
                non_negative("gamma_m2_s", gamma_m2_s)?;
                refuse(rate_hz > 1_000.0, "rate_hz", || {
                    format!("at most 1000 filaments per second, got {rate_hz}")
                })?;
                Ok(())
            }
            PlumeConfig::Straight { width_m, .. } => positive("width_m", width_m),
        }
    }
}

impl OdorSensorConfig {
    fn check(&self) -> Result<(), Invalid> {
        within("baseline", self.baseline, -1e9, 1e9)?;
        if let Some(gain) = self.gain {
            positive("gain", gain)?;
        }
        non_negative("noise_sd", self.noise_sd)?;
        within("rise_t90_s", self.rise_t90_s, 0.0, 60.0)?;
        within("recovery_t90_s", self.recovery_t90_s, 0.0, 60.0)?;
        self.threshold_rule
            .check()
            .map_err(|why| Invalid::new("threshold_rule", why))?;
        positive("baseline_s", self.baseline_s)?;
        within("baseline_s", self.baseline_s, 0.0, 3_600.0)?;
        within("forward_offset_m", self.forward_offset_m, 0.0, 1.0)?;
        Ok(())
    }
}

impl WindSensorConfig {
    fn check(&self) -> Result<(), Invalid> {
        non_negative("sigma_a_m_s", self.sigma_a_m_s)?;
        // calib::wind's board limits (MIN_SENSORS..=MAX_SENSORS), which
        // the simulator core cannot name: it stands below calib.
        refuse(!(3..=8).contains(&self.sensors), "sensors", || {
            format!("must be 3 to 8 thermistors, got {}", self.sensors)
        })?;
        within("resolution_deg", self.resolution_deg, 0.0, 90.0)?;
        within("uniform_error_deg", self.uniform_error_deg, 0.0, 180.0)?;
        if let Some(bias) = &self.bias {
            within("bias.amplitude_deg", bias.amplitude_deg, 0.0, 90.0)?;
            refuse(!(1..=36).contains(&bias.harmonic), "bias.harmonic", || {
                format!("must be 1 to 36 periods per turn, got {}", bias.harmonic)
            })?;
            within("bias.phase_deg", bias.phase_deg, -360.0, 360.0)?;
        }
        if let Some(low) = &self.low_confidence {
            low.check()?;
        }
        Ok(())
    }
}

impl RobotConfig {
    fn check(&self) -> Result<(), Invalid> {
        positive("speed_m_s", self.speed_m_s)?;
        within("speed_m_s", self.speed_m_s, 0.0, 5.0)?;
        // A millimetre is already a badly built robot (a turn of 2.3 m radius).
        within("wheel_mismatch_m", self.wheel_mismatch_m, -1e-3, 1e-3)?;
        refuse(
            self.kind == RobotKind::Point && self.wheel_mismatch_m != 0.0,
            "wheel_mismatch_m",
            || "a point robot has no wheels; use kind = \"khepera3\"".into(),
        )
    }
}

impl TeamConfig {
    fn check(&self, arena: &ArenaConfig) -> Result<(), Invalid> {
        refuse(self.size == 0 || self.size > 50, "size", || {
            format!("must be 1 to 50 robots, got {}", self.size)
        })?;
        let [a, b] = self.start_x_m;
        refuse(
            !(a.is_finite() && b.is_finite() && a <= b && a > 0.0 && b <= arena.length_m),
            "start_x_m",
            || {
                format!(
                    "[{a}, {b}] must be an interval inside the arena's length {}",
                    arena.length_m
                )
            },
        )?;
        if let Some(spacing) = self.spacing_m {
            positive("spacing_m", spacing)?;
            within("spacing_m", spacing, 0.0, arena.width_m)?;
        }
        Ok(())
    }
}

impl AlgorithmConfig {
    fn check(&self) -> Result<(), Invalid> {
        if let Some(d_lost_m) = self.d_lost_m() {
            positive("d_lost_m", d_lost_m)?;
        }
        match *self {
            AlgorithmConfig::Casting { beta_deg, .. } => {
                positive("beta_deg", beta_deg)?;
                refuse(beta_deg >= 90.0, "beta_deg", || {
                    format!("must be below 90 degrees (upwind), got {beta_deg}")
                })?;
                Ok(())
            }
            AlgorithmConfig::SurgeSpiral { d_gap_m, .. } => positive("d_gap_m", d_gap_m),
            AlgorithmConfig::SurgeCast { d_cast_m, .. } => positive("d_cast_m", d_cast_m),
            AlgorithmConfig::Formation(p) => p
                .check()
                .map_err(|(field, reason)| Invalid::new(field, reason)),
            AlgorithmConfig::RobotCentric(c) => c.check(),
        }
    }
}

impl RobotCentricConfig {
    fn check(&self) -> Result<(), Invalid> {
        refuse(!(8..=65_536).contains(&self.particles), "particles", || {
            format!("must be 8 to 65536, got {}", self.particles)
        })?;
        positive("loop_interval_s", self.loop_interval_s)?;
        within("loop_interval_s", self.loop_interval_s, 0.0, 60.0)?;
        positive("target_distance_m", self.target_distance_m)?;
        within("target_distance_m", self.target_distance_m, 0.0, 10.0)?;
        non_negative("differential_speed_m_s", self.differential_speed_m_s)?;
        within(
            "differential_speed_m_s",
            self.differential_speed_m_s,
            0.0,
            5.0,
        )?;
        positive("p_t", self.p_t)?;
        positive("area_m", self.area_m)?;
        within("area_m", self.area_m, 0.0, 100.0)?;
        refuse(
            self.relocated_per_loop > self.particles,
            "relocated_per_loop",
            || {
                format!(
                    "at most the {} particles, got {}",
                    self.particles, self.relocated_per_loop
                )
            },
        )?;
        non_negative("diffusion_m", self.diffusion_m)?;
        within("diffusion_m", self.diffusion_m, 0.0, 1.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use datasets::{Obstacle, ObstacleHeight};

    #[test]
    fn obstacles_on_the_source_or_a_release_point_are_refused() {
        let config: SimConfig = toml::from_str(
            r#"
            label = "o"
            algorithm = { kind = "surge-spiral", d_gap_m = 0.222, d_lost_m = 0.614 }
            "#,
        )
        .unwrap();
        let post = |x_m, y_m| Obstacle::Cylinder {
            x_m,
            y_m,
            radius_m: 0.2,
            height: ObstacleHeight::Tall,
        };
        let release = [(15.5, 2.0)];
        assert!(config
            .obstacle_misplaced(&post(5.0, 2.0), &release, 0.06)
            .is_ok());
        let e = config
            .obstacle_misplaced(&post(1.2, 2.0), &release, 0.06)
            .unwrap_err();
        assert!(e.contains("source"), "{e}");
        let e = config
            .obstacle_misplaced(&post(15.7, 2.0), &release, 0.06)
            .unwrap_err();
        assert!(e.contains("robot 0's release point"), "{e}");
        let e = config
            .obstacle_misplaced(&post(5.0, 3.9), &release, 0.06)
            .unwrap_err();
        assert!(e.contains("outside"), "{e}");
    }
}
