//! `EXPERIMENT.toml`: what a session needs to know, in the lab's words.

use std::collections::BTreeMap;
use std::net::SocketAddr;
use std::path::{Path, PathBuf};

use datasets::ParameterValue;
use serde::Deserialize;

use crate::error::{ExperimentError, FrameError};

/// The run's labels: what the run is a run of.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunSection {
    /// The campaign the run belongs to.
    pub campaign: String,
    /// The configuration label (runs are grouped by it).
    pub configuration: String,
    /// The plume-tracking algorithm the robots run.
    pub algorithm: String,
    /// Its parameters, recorded with the run (`param_NAME` in the tables).
    #[serde(default)]
    pub parameters: BTreeMap<String, ParameterValue>,
    /// Folder of the run files (relative to the configuration file).
    pub out: PathBuf,
    /// The run ends as a failure (`time limit`) after this long, seconds;
    /// none by default: the thesis's real runs (3.2.1, 4.4.4) had no time
    /// limit, a run ended at the source, a wall or the robot's giving up.
    #[serde(default)]
    pub time_limit_s: Option<f64>,
    /// Free text kept with the run.
    #[serde(default)]
    pub notes: String,
}

/// The floor, metres, in the arena frame: x along the tunnel from its
/// inlet (upwind) end, the wind blowing towards +x.
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ArenaSection {
    /// Along the wind.
    pub length_m: f64,
    /// Across the wind.
    pub width_m: f64,
}

impl ArenaSection {
    /// As the run file records it.
    pub fn arena(&self) -> datasets::Arena {
        datasets::Arena {
            length_m: self.length_m,
            width_m: self.width_m,
        }
    }
}

/// The odor source; its disc is the target area.
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SourceSection {
    /// Its centre, metres.
    pub x_m: f64,
    /// Its centre, metres.
    pub y_m: f64,
    /// The target area's radius, metres: a run succeeds when a robot's body
    /// touches it.
    pub radius_m: f64,
}

impl SourceSection {
    /// As the run file records it.
    pub fn source(&self) -> datasets::Source {
        datasets::Source {
            x: self.x_m,
            y: self.y_m,
            radius_m: self.radius_m,
        }
    }
}

/// The tunnel's wind, as set (recorded with the run).
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WindSection {
    /// Metres per second.
    pub speed_m_s: f64,
    /// Direction the wind blows towards, radians counter-clockwise from +x:
    /// the arena frame's 0 (towards +x), the only direction a session takes.
    #[serde(default)]
    pub direction_rad: f64,
}

impl WindSection {
    /// As the run file records it.
    pub fn wind(&self) -> datasets::Wind {
        datasets::Wind {
            speed_m_s: self.speed_m_s,
            // The frame's direction however it was written (0, 2 pi): 0.
            direction_rad: self.direction_rad.sin().atan2(self.direction_rad.cos()),
        }
    }
}

/// The camera trigger box.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TriggerSection {
    /// Its serial port (`/dev/ttyACM0`).
    pub port: String,
    /// The exposure interval, milliseconds (66: 15 Hz).
    pub interval_ms: u32,
    /// How long every camera may take to deliver its first frame, seconds.
    #[serde(default = "defaults::camera_start_s")]
    pub camera_start_s: f64,
}

/// What the pump does when the run has ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum PumpAfter {
    /// Stopped (the safe state).
    Off,
    /// Left running for the next run (the plume stays developed).
    Keep,
}

/// The odor-source pump.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PumpSection {
    /// Its serial port.
    pub port: String,
    /// The flow, litres per minute.
    pub flow_l_min: f64,
    /// The speed-to-flow table (`devices pump` calibration TOML; relative
    /// to the configuration file).
    pub calibration: PathBuf,
    /// How long the plume develops before the robots start, seconds.
    pub settle_s: f64,
    /// The pump after the run (`off` by default).
    #[serde(default = "defaults::pump_after")]
    pub after: PumpAfter,
}

/// One robot.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotSection {
    /// Its id (the tracker gives it to the first robot it sees, in order).
    pub id: u32,
    /// Where it listens for positions (`$POSITION` datagrams).
    pub address: SocketAddr,
    /// Its body's radius, metres (Khepera III: 0.06).
    #[serde(default = "defaults::robot_radius_m")]
    pub radius_m: f64,
}

/// The robots' telemetry.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TelemetrySection {
    /// Where the session listens for the robots' sentences.
    pub listen: SocketAddr,
}

/// The fresh-air baseline (thesis 3.2.1, 4.4.4: each robot's odor sensor
/// measured in clean air in the tunnel before every run, the plume threshold
/// set from it): read before the pump runs.
#[derive(Debug, Clone, Copy, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BaselineSection {
    /// How long the robots' fresh-air readings are collected, seconds
    /// (10 by default: the thesis gives no duration; at the odor board's
    /// streaming rate that is a few hundred readings, and ten times the
    /// MiCS-5521's recovery of about 1 s, 2.1.3).
    #[serde(default = "defaults::baseline_s")]
    pub duration_s: f64,
    /// How each robot's threshold follows from its baseline (`{ delta =
    /// 100.0 }` by default: Fig. 3.5's "100 units above the baseline"; or
    /// `{ sd = K }`).
    #[serde(default = "defaults::baseline_rule")]
    pub rule: datasets::ThresholdRule,
}

impl Default for BaselineSection {
    fn default() -> Self {
        BaselineSection {
            duration_s: defaults::baseline_s(),
            rule: defaults::baseline_rule(),
        }
    }
}

/// What `--simulate` rehearses with: the simulator's configuration of the
/// tunnel and robots (a sweep's configuration table: plume, wind, robot,
/// algorithm; the arena and source are the experiment's).
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SimulateSection {
    /// Seed of the simulated plume, robots and camera noise.
    #[serde(default)]
    pub seed: u64,
    /// The simulated world.
    pub world: sim::SimConfig,
}

/// A whole `EXPERIMENT.toml`.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExperimentConfig {
    /// Format marker: `plumelab.experiment/1`.
    pub format: String,
    /// The run's labels and limits.
    pub run: RunSection,
    /// The floor.
    pub arena: ArenaSection,
    /// The odor source and target area.
    pub source: SourceSection,
    /// The wind.
    pub wind: WindSection,
    /// The capture manifest (`plumelab.session/1`; relative to the
    /// configuration file).
    pub cameras: PathBuf,
    /// The trigger box.
    pub trigger: TriggerSection,
    /// The pump.
    pub pump: PumpSection,
    /// The robots' telemetry.
    pub telemetry: TelemetrySection,
    /// The fresh-air baseline before the pump runs (defaults if absent).
    #[serde(default)]
    pub baseline: BaselineSection,
    /// The robots.
    #[serde(rename = "robot")]
    pub robots: Vec<RobotSection>,
    /// The rehearsal's world (`--simulate`).
    #[serde(default)]
    pub simulate: Option<SimulateSection>,
    /// The folder of the configuration file (paths are relative to it).
    #[serde(skip)]
    pub base: PathBuf,
}

/// The format marker an experiment configuration starts with.
pub const EXPERIMENT_FORMAT: &str = "plumelab.experiment/1";

mod defaults {
    pub fn camera_start_s() -> f64 {
        10.0
    }
    pub fn pump_after() -> super::PumpAfter {
        super::PumpAfter::Off
    }
    pub fn robot_radius_m() -> f64 {
        0.06
    }
    pub fn baseline_s() -> f64 {
        10.0
    }
    pub fn baseline_rule() -> datasets::ThresholdRule {
        datasets::ThresholdRule::THESIS
    }
}

impl ExperimentConfig {
    /// Reads and checks `path`.
    pub fn load(path: &Path) -> Result<Self, ExperimentError> {
        let text = std::fs::read_to_string(path).map_err(|source| ExperimentError::Read {
            path: path.into(),
            source,
        })?;
        Self::parse(&text, path)
    }

    /// Parses and checks the text of `path`.
    pub fn parse(text: &str, path: &Path) -> Result<Self, ExperimentError> {
        let invalid = |reason: String| ExperimentError::Config {
            path: path.into(),
            reason,
        };
        let base = path.parent().unwrap_or(Path::new(""));
        // A plume file the rehearsal names (`plume = { from = ... }`) is read
        // relative to this file, into the numbers the world is built from.
        let resolved = sim::resolve_plume_from_at(text, &["simulate", "world"], base)
            .map_err(|e| invalid(format!("simulate.world.plume: {e}")))?;
        let mut config: ExperimentConfig = match resolved {
            None => toml::from_str(text).map_err(|e| invalid(e.to_string()))?,
            Some(table) => {
                ExperimentConfig::deserialize(table).map_err(|e| invalid(e.to_string()))?
            }
        };
        config.base = base.to_path_buf();
        if config.format != EXPERIMENT_FORMAT {
            return Err(invalid(format!(
                "format is '{}', expected '{EXPERIMENT_FORMAT}'",
                config.format
            )));
        }
        let positive = |what: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(invalid(format!(
                    "{what} must be a positive number, got {v}"
                )))
            }
        };
        if let Some(limit) = config.run.time_limit_s {
            positive("run.time_limit_s", limit)?;
        }
        positive("baseline.duration_s", config.baseline.duration_s)?;
        config
            .baseline
            .rule
            .check()
            .map_err(|why| invalid(format!("baseline.rule {why}")))?;
        positive("arena.length_m", config.arena.length_m)?;
        positive("arena.width_m", config.arena.width_m)?;
        positive("source.radius_m", config.source.radius_m)?;
        positive("pump.flow_l_min", config.pump.flow_l_min)?;
        positive("trigger.camera_start_s", config.trigger.camera_start_s)?;
        if !(config.pump.settle_s.is_finite() && config.pump.settle_s >= 0.0) {
            return Err(invalid(format!(
                "pump.settle_s must be zero or positive, got {}",
                config.pump.settle_s
            )));
        }
        if config.trigger.interval_ms == 0 {
            return Err(invalid("trigger.interval_ms must be at least 1".into()));
        }
        config
            .check_frame()
            .map_err(|error| ExperimentError::Frame {
                path: path.into(),
                error,
            })?;
        if config.robots.is_empty() {
            return Err(invalid("no [[robot]]: a session needs at least one".into()));
        }
        let mut ids: Vec<u32> = config.robots.iter().map(|r| r.id).collect();
        ids.sort_unstable();
        if let Some(w) = ids.windows(2).find(|w| w[0] == w[1]) {
            return Err(invalid(format!("robot id {} is listed twice", w[0])));
        }
        for r in &config.robots {
            positive(&format!("robot {} radius_m", r.id), r.radius_m)?;
        }
        if let Some(simulate) = &mut config.simulate {
            // A session's source is where the pump is: it does not move
            // (a moving source is the simulator's, `plumelab sim runs`).
            if simulate.world.source.motion.is_some() {
                return Err(invalid(
                    "simulate.world.source.motion: a session's source stands still (the pump's outlet); rehearse a moving source with `plumelab sim runs`".into(),
                ));
            }
            // A wind grid file is named relative to the experiment file.
            simulate
                .world
                .load_wind_file(&config.base)
                .map_err(|e| invalid(format!("simulate.world: {e}")))?;
        }
        Ok(config)
    }

    /// The arena frame kept: the wind towards +x, the source's disc on the
    /// floor, the rehearsal's robots released downwind of the source.
    fn check_frame(&self) -> Result<(), FrameError> {
        let direction = self.wind.direction_rad;
        // The frame's direction only, however it is written (0, 2 pi).
        if !(direction.is_finite() && direction.sin().abs() < 1e-9 && direction.cos() > 0.0) {
            return Err(FrameError::WindDirection {
                direction_rad: direction,
            });
        }
        let (source, arena) = (&self.source, &self.arena);
        let r = source.radius_m;
        if !(source.x_m - r >= 0.0
            && source.x_m + r <= arena.length_m
            && source.y_m - r >= 0.0
            && source.y_m + r <= arena.width_m)
        {
            return Err(FrameError::SourceOffArena {
                x_m: source.x_m,
                y_m: source.y_m,
                radius_m: r,
                length_m: arena.length_m,
                width_m: arena.width_m,
            });
        }
        if let Some(simulate) = &self.simulate {
            // The first robot of the team starts nearest the source.
            let start = simulate.world.team.start_x_m[0];
            // Downwind of the source's disc, not on it.
            if !(start > source.x_m + source.radius_m) {
                return Err(FrameError::StartUpwind {
                    field: "simulate.world.team.start_x_m".into(),
                    start_x_m: start,
                    source_x_m: source.x_m,
                    radius_m: source.radius_m,
                });
            }
        }
        Ok(())
    }

    /// The metadata a run of this session starts its run file with: its
    /// labels, arena, source and the wind as set, unfinished, no baselines
    /// yet.
    pub fn run_metadata(
        &self,
        run_id: &str,
        start_time: chrono::DateTime<chrono::Utc>,
        hardware: &str,
    ) -> datasets::RunMetadata {
        datasets::RunMetadata {
            run_id: run_id.into(),
            campaign: self.run.campaign.clone(),
            configuration: self.run.configuration.clone(),
            algorithm: self.run.algorithm.clone(),
            parameters: self.run.parameters.clone(),
            arena: self.arena.arena(),
            source: self.source.source(),
            wind: self.wind.wind(),
            robots: self.robot_ids(),
            start_time,
            duration_s: 0.0,
            outcome: datasets::Outcome::unfinished(),
            provenance: datasets::Provenance {
                seed: None,
                hardware: Some(hardware.into()),
            },
            notes: self.run.notes.clone(),
            odor_baselines: Vec::new(),
            // A rehearsal's obstacles are its simulated world's.
            obstacles: self
                .simulate
                .as_ref()
                .map(|s| s.world.obstacles.clone())
                .unwrap_or_default(),
            source_motion: None,
        }
    }

    /// A path of the configuration, relative to its file.
    pub fn resolve(&self, path: &Path) -> PathBuf {
        self.base.join(path)
    }

    /// The robots' ids, in the configuration's order.
    pub fn robot_ids(&self) -> Vec<u32> {
        self.robots.iter().map(|r| r.id).collect()
    }

    /// How the tracker sees this run: the robots' ids given in order of
    /// first appearance, particles off the arena (wall reflections) no
    /// robots.
    pub fn tracking_options(&self) -> tracker::TrackingOptions {
        tracker::TrackingOptions {
            identity: tracker::IdentityConfig {
                robot_ids: self.robot_ids(),
                ..tracker::IdentityConfig::default()
            },
            floor_m: Some((self.arena.length_m, self.arena.width_m)),
            ..tracker::TrackingOptions::default()
        }
    }
}
