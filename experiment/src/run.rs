//! One experiment run, start to safe state: the lab's workflow.
//!
//! 1. The devices are opened, then the run file is created (flushed at
//!    least every second from here on).
//! 2. The fresh-air baseline, the pump still off: each robot's odor
//!    readings for `baseline.duration_s` (into the run's odor stream), its
//!    baseline and threshold (`datasets::OdorBaseline`) into the run's
//!    metadata at once, and `$THRESHOLD` to the robot. A robot that sent
//!    nothing stops the session ([`ExperimentError::NoBaseline`]).
//! 3. The pump is set to the configured flow; the plume settles.
//! 4. The trigger box is synchronised with the cameras: disable, start the
//!    cameras, wait until each is ready, set the interval, enable.
//! 5. Frame by frame, the tracker's recording loop: the robots into the
//!    run and, as `$POSITION` datagrams, to the robots; after each frame
//!    the robots' telemetry (their `$ODOMETRY` as poses of origin
//!    `odometry` beside the cameras') and the devices' sentences into the
//!    run, the devices polled every second.
//! 6. The run ends on success (a robot's body in the target area), on a
//!    wall (`touched wall`), the time limit if one is set (`time limit`),
//!    the robots' giving up, a stop request (Ctrl-C), or a device or
//!    camera fault.
//! 7. The safe state (trigger disabled, pump as configured), each device's
//!    state read back, the run file finished, and a summary.

use std::collections::BTreeMap;
use std::net::UdpSocket;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use datasets::*;
use devices::{FlowCalibration, LinkOptions, Pump, SafeState, SentenceLog, TriggerBox};
use pages::{DeviceStates, LiveCamera, LiveFeed, LivePump, LiveScene, LiveTrigger};
use serde::{Deserialize, Serialize};
use tracker::{
    FrameObserver, FrameOutput, NewRunFile, OnDroppedCamera, PoseClock, RecordChecks, RecordConfig,
    RecordEnd, RecordError, RecordEvent, Recorder, FLUSH_INTERVAL,
};

use crate::cameras::{missed_frame_event, CameraRig, FrameCheck, LabCameras};
use crate::config::{ExperimentConfig, PumpAfter};
use crate::error::ExperimentError;
use crate::telemetry::{
    stop_sentence, team_odor_sentence, threshold_sentence, RobotSentence, TelemetryListener,
};

/// Where a run's devices and robots are (from the configuration, or the
/// rehearsal's emulators and simulated robots).
pub struct Rig {
    /// The trigger box's serial port.
    pub trigger_port: String,
    /// The pump's serial port.
    pub pump_port: String,
    /// The cameras and the tracker.
    pub cameras: Box<dyn CameraRig>,
    /// Each robot's id and where it listens.
    pub robots: Vec<(u32, std::net::SocketAddr)>,
    /// Where the telemetry is received.
    pub telemetry: TelemetryListener,
    /// How the run is described (`hardware` in the run's provenance).
    pub hardware: String,
}

impl Rig {
    /// The wind tunnel's rig as `config` describes it: its serial ports,
    /// its cameras (the manifest's inputs), its robots, the telemetry
    /// socket bound.
    pub fn lab(config: &ExperimentConfig) -> Result<Rig, ExperimentError> {
        let telemetry = TelemetryListener::bind(config.telemetry.listen).map_err(|source| {
            ExperimentError::Network {
                what: format!("cannot listen for telemetry on {}", config.telemetry.listen),
                source,
            }
        })?;
        Ok(Rig {
            trigger_port: config.trigger.port.clone(),
            pump_port: config.pump.port.clone(),
            cameras: Box::new(LabCameras::new(
                config.resolve(&config.cameras),
                config.tracking_options(),
            )),
            robots: config.robots.iter().map(|r| (r.id, r.address)).collect(),
            telemetry,
            hardware: format!(
                "wind tunnel: trigger box {}, pump {}, cameras of {}",
                config.trigger.port,
                config.pump.port,
                config.cameras.display()
            ),
        })
    }
}

/// How far a run has come, for progress output.
#[derive(Debug, Clone)]
pub enum ExperimentEvent {
    /// A step of the workflow began.
    Step(String),
    /// The recording was flushed: everything up to `t` seconds is on disk.
    Flushed {
        /// Seconds since the run started.
        t: f64,
        /// Poses recorded so far.
        poses: usize,
    },
    /// A camera has no frame of a pulse the others had: it missed it.
    FrameMissed {
        /// The camera.
        camera: String,
        /// The pulse (frame number).
        frame: u64,
    },
}

/// A device's state as read back after the safe state.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct DeviceAfter {
    /// The state read back, in words, or why it could not be read.
    pub state: String,
    /// Whether it is in the safe state (trigger disabled; pump as
    /// configured); `None` if it could not be read.
    pub safe: Option<bool>,
}

/// What a run did.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ExperimentSummary {
    /// The run file.
    pub run_file: PathBuf,
    /// The run's id.
    pub run_id: String,
    /// `success`, `failure` or `aborted`.
    pub outcome: String,
    /// Why.
    pub reason: String,
    /// Seconds from the robots' start to the end.
    pub duration_s: f64,
    /// The result robot's distance overhead d_t / d_u from its tracked path
    /// (the thesis's definition; `plumelab analyze` is the reference).
    pub distance_overhead: Option<f64>,
    /// Each robot's fresh-air baseline and the threshold it was told (as
    /// the run's metadata records them).
    pub baselines: Vec<OdorBaseline>,
    /// Samples recorded per stream.
    pub samples: BTreeMap<String, usize>,
    /// Camera frames processed.
    pub frames: u64,
    /// Cameras that dropped out, with why.
    pub dropped_cameras: Vec<(String, String)>,
    /// Pulses a camera has no frame of, each with its camera.
    pub missed_frames: Vec<tracker::MissedFrame>,
    /// The trigger box's pulses since its enable at the last check.
    pub trigger_pulses: Option<u64>,
    /// Each camera's frames delivered, against `trigger_pulses`.
    pub camera_frames: Vec<(String, u64)>,
    /// `--simulate`: the tracked robots against where the simulated robots
    /// were at each pulse.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tracked_vs_simulated: Option<tracker::TrackingAccuracy>,
    /// Telemetry sentences that could not be read.
    pub telemetry_rejected: u64,
    /// Telemetry sentences lost on the way (gaps in the robots' counters).
    pub telemetry_lost: u64,
    /// The devices after the safe state.
    pub trigger_after: DeviceAfter,
    /// The pump after the safe state.
    pub pump_after: DeviceAfter,
}

/// Device sentences with when they were seen.
type SentenceQueue = Arc<Mutex<Vec<(Instant, &'static str, bool, String)>>>;

fn sentence_log(queue: &SentenceQueue) -> Box<dyn SentenceLog> {
    let queue = queue.clone();
    Box::new(move |device: &'static str, outbound: bool, text: &str| {
        if let Ok(mut q) = queue.lock() {
            q.push((Instant::now(), device, outbound, text.to_string()));
        }
    })
}

/// Seconds of `at` since the run started: the clock of every stream.
fn seconds(started: Instant, at: Instant) -> f64 {
    at.saturating_duration_since(started).as_secs_f64()
}

/// The trigger box and the pump, open, their sentences queued for the run
/// file. Dropping a driver leaves its device safe.
struct Devices {
    trigger: TriggerBox,
    trigger_port: String,
    pump: Pump,
    pump_port: String,
    calibration: FlowCalibration,
    queue: SentenceQueue,
    /// The live page, told each state read or set.
    live: Option<Arc<LiveFeed>>,
    states: DeviceStates,
}

impl Devices {
    fn open(
        config: &ExperimentConfig,
        rig: &Rig,
        live: Option<Arc<LiveFeed>>,
        events: &mut dyn FnMut(ExperimentEvent),
    ) -> Result<Devices, ExperimentError> {
        let queue: SentenceQueue = Arc::default();
        events(ExperimentEvent::Step(format!(
            "opening the trigger box on {}",
            rig.trigger_port
        )));
        let mut trigger = TriggerBox::open(&rig.trigger_port, LinkOptions::default())
            .map_err(|e| trigger_fault(&rig.trigger_port, e))?;
        trigger.set_log(sentence_log(&queue));
        events(ExperimentEvent::Step(format!(
            "opening the pump on {}",
            rig.pump_port
        )));
        let mut pump = Pump::open(&rig.pump_port, LinkOptions::default())
            .map_err(|e| pump_fault(&rig.pump_port, e))?;
        pump.set_log(sentence_log(&queue));
        let calibration_path = config.resolve(&config.pump.calibration);
        let calibration_text =
            std::fs::read_to_string(&calibration_path).map_err(|source| ExperimentError::Read {
                path: calibration_path.clone(),
                source,
            })?;
        let calibration =
            FlowCalibration::from_toml(&calibration_text, &calibration_path.display().to_string())
                .map_err(|e| pump_fault(&rig.pump_port, e))?;
        Ok(Devices {
            trigger,
            trigger_port: rig.trigger_port.clone(),
            pump,
            pump_port: rig.pump_port.clone(),
            calibration,
            queue,
            live,
            states: DeviceStates::default(),
        })
    }

    /// The pump as read or set (`flow_l_min`: the flow it was set to).
    fn saw_pump(&mut self, state: &devices::PumpState, flow_l_min: Option<f64>) {
        let flow_l_min = match self.states.pump {
            _ if !state.running => None,
            Some(LivePump {
                flow_l_min: kept, ..
            }) if flow_l_min.is_none() => kept,
            _ => flow_l_min,
        };
        self.states.pump = Some(LivePump {
            running: state.running,
            speed_percent: state.speed_percent(),
            flow_l_min,
        });
        if let Some(live) = &self.live {
            live.devices(self.states);
        }
    }

    /// The trigger box as read.
    fn saw_trigger(&mut self, state: &devices::TriggerState) {
        self.states.trigger = Some(LiveTrigger {
            enabled: state.enabled,
            interval_ms: state.interval_ms,
            pulses: u64::from(state.frames),
        });
        if let Some(live) = &self.live {
            live.devices(self.states);
        }
    }

    /// The devices' sentences since the last call into the run file.
    fn record_sentences(
        &self,
        recorder: &mut Recorder,
        started: Instant,
    ) -> Result<(), RecordError> {
        let sentences: Vec<_> = std::mem::take(&mut *self.queue.lock().expect("device log"));
        for (at, device, outbound, sentence) in sentences {
            recorder.write_device_event(&DeviceEvent {
                t: seconds(started, at),
                device: device.to_string(),
                direction: if outbound {
                    Direction::Out
                } else {
                    Direction::In
                },
                sentence,
            })?;
        }
        Ok(())
    }

    /// Asks both devices for their state: a device that stopped answering
    /// ends the run. Returns the trigger box's pulses since its enable.
    fn poll(&mut self) -> Result<u64, ExperimentError> {
        let trigger = self
            .trigger
            .status()
            .map_err(|e| trigger_fault(&self.trigger_port, e))?;
        let pump = self
            .pump
            .status()
            .map_err(|e| pump_fault(&self.pump_port, e))?;
        self.saw_trigger(&trigger);
        self.saw_pump(&pump, None);
        Ok(u64::from(trigger.frames))
    }

    /// Trigger disabled, pump as configured; then each read back.
    fn make_safe(&mut self, after: PumpAfter) -> (DeviceAfter, DeviceAfter) {
        let _ = self.trigger.disable();
        match after {
            PumpAfter::Off => {
                let _ = self.pump.stop();
            }
            PumpAfter::Keep => self.pump.keep_state(),
        }
        let trigger_after = match self.trigger.status() {
            Ok(s) => {
                self.saw_trigger(&s);
                DeviceAfter {
                    state: format!(
                        "{} at {} ms",
                        if s.enabled { "enabled" } else { "disabled" },
                        s.interval_ms
                    ),
                    safe: Some(!s.enabled),
                }
            }
            Err(e) => DeviceAfter {
                state: format!("cannot be read: {e}"),
                safe: None,
            },
        };
        let pump_after = match self.pump.status() {
            Ok(s) => {
                self.saw_pump(&s, None);
                DeviceAfter {
                    state: if s.running {
                        format!("running at {} %", s.speed_percent())
                    } else {
                        "stopped".into()
                    },
                    safe: Some(s.running == (after == PumpAfter::Keep)),
                }
            }
            Err(e) => DeviceAfter {
                state: format!("cannot be read: {e}"),
                safe: None,
            },
        };
        (trigger_after, pump_after)
    }
}

fn trigger_fault(port: &str, e: devices::DeviceError) -> ExperimentError {
    ExperimentError::Device {
        device: "trigger box".into(),
        port: port.into(),
        reason: e.to_string(),
    }
}

fn pump_fault(port: &str, e: devices::DeviceError) -> ExperimentError {
    ExperimentError::Device {
        device: "pump".into(),
        port: port.into(),
        reason: e.to_string(),
    }
}

/// The robots' sentences into the run file at `t`; the robots that said
/// they stopped, with why.
fn record_telemetry(
    recorder: &mut Recorder,
    sentences: Vec<RobotSentence>,
    t: f64,
    live: Option<&LiveFeed>,
) -> Result<Vec<(u32, String)>, RecordError> {
    let mut stopped = Vec::new();
    for s in sentences {
        match s {
            RobotSentence::Odor { robot, value, .. } => {
                let reading = OdorReading { t, robot, value };
                if let Some(live) = live {
                    live.odor(&reading);
                }
                recorder.write_odor(&reading)?
            }
            RobotSentence::Wind {
                robot,
                angle,
                confidence,
                ..
            } => {
                let reading = WindReading {
                    t,
                    robot,
                    angle,
                    confidence,
                    raw: None,
                };
                if let Some(live) = live {
                    live.wind(&reading);
                }
                recorder.write_wind(&reading)?
            }
            RobotSentence::Behaviour {
                robot,
                behaviour,
                reason,
                ..
            } => recorder.write_behaviour(&BehaviourChange {
                t,
                robot,
                behaviour,
                reason,
            })?,
            RobotSentence::Odometry {
                robot,
                x,
                y,
                heading,
                ..
            } => recorder.write_pose(&Pose {
                t,
                robot,
                x,
                y,
                heading,
                origin: PoseOrigin::Odometry,
                quality: None,
            })?,
            RobotSentence::Stopped { robot, reason, .. } => {
                recorder.write_behaviour(&BehaviourChange {
                    t,
                    robot,
                    behaviour: "stopped".into(),
                    reason: reason.clone(),
                })?;
                stopped.push((robot, reason));
            }
        }
    }
    Ok(stopped)
}

/// Why the run ended.
struct Ending {
    kind: OutcomeKind,
    reason: String,
}

impl Ending {
    /// A Ctrl-C, before the robots start too, is an abort.
    fn stopped(when: &str) -> Ending {
        Ending {
            kind: OutcomeKind::Aborted,
            reason: format!("stopped by the operator (Ctrl-C) {when}"),
        }
    }
}

/// The run's part of each turn of the recording loop: the robots' and the
/// devices' sentences into the run, and the ends of a run.
struct RunChecks<'a> {
    config: &'a ExperimentConfig,
    started: Instant,
    robots_started: Instant,
    telemetry: &'a mut TelemetryListener,
    robots: &'a [(u32, std::net::SocketAddr)],
    devices: &'a mut Devices,
    stopped: BTreeMap<u32, String>,
    last_poll: Instant,
    frame_check: &'a mut FrameCheck,
    /// Each robot's fresh-air baseline: its mates hear its readings above it.
    baselines: &'a [OdorBaseline],
    /// The socket team mates' readings are relayed from (a team of two or more).
    relay: Option<UdpSocket>,
}

impl RunChecks<'_> {
    /// Every robot's `$ODOR` among `sentences` to each of its team mates as
    /// `$TEAMODOR` (its reading above its fresh-air baseline), one
    /// datagram per mate: the readings the thesis's robots broadcast to
    /// each other (5.1). A lost datagram is not repeated.
    fn relay_team_odor(&self, sentences: &[RobotSentence]) {
        let Some(socket) = &self.relay else {
            return;
        };
        for (to, address) in self.robots {
            let datagram: String = sentences
                .iter()
                .filter_map(|s| match s {
                    RobotSentence::Odor { robot, value, .. } if robot != to => {
                        let baseline = self.baselines.iter().find(|b| b.robot == *robot)?;
                        Some(team_odor_sentence(*robot, value - baseline.mean) + "\r\n")
                    }
                    _ => None,
                })
                .collect();
            if !datagram.is_empty() {
                let _ = socket.send_to(datagram.as_bytes(), address);
            }
        }
    }

    fn radius(&self, id: u32) -> f64 {
        self.config
            .robots
            .iter()
            .find(|r| r.id == id)
            .map_or(0.06, |r| r.radius_m)
    }

    /// Success, a wall, or every robot stopped, after `frame`.
    fn ending(&self, frame: &FrameOutput) -> Option<Ending> {
        let config = self.config;
        // Success: a robot's body touches the target area.
        let (sx, sy) = (config.source.x_m, config.source.y_m);
        if let Some(r) = frame
            .robots
            .iter()
            .find(|r| (r.x - sx).hypot(r.y - sy) <= config.source.radius_m + self.radius(r.robot))
        {
            return Some(Ending {
                kind: OutcomeKind::Success,
                reason: format!("robot {} reached the source", r.robot),
            });
        }
        if frame.robots.iter().any(|r| {
            let m = self.radius(r.robot);
            r.x < m || r.y < m || r.x > config.arena.length_m - m || r.y > config.arena.width_m - m
        }) {
            // The simulator's words, so that real and simulated runs
            // group alike; which robot it was is in the poses.
            return Some(Ending {
                kind: OutcomeKind::Failure,
                reason: Outcome::TOUCHED_WALL.into(),
            });
        }
        if !self.robots.is_empty()
            && self
                .robots
                .iter()
                .all(|(id, _)| self.stopped.contains_key(id))
        {
            let reasons: Vec<String> = self
                .stopped
                .iter()
                .map(|(id, why)| format!("robot {id}: {why}"))
                .collect();
            return Some(Ending {
                kind: OutcomeKind::Failure,
                reason: format!("{}{}", Outcome::EVERY_ROBOT_STOPPED, reasons.join("; ")),
            });
        }
        None
    }
}

impl RecordChecks for RunChecks<'_> {
    type End = Ending;
    type Error = ExperimentError;

    fn before_frame(&mut self) -> Option<Ending> {
        let limit = Duration::from_secs_f64(self.config.run.time_limit_s?);
        (self.robots_started.elapsed() >= limit).then(|| Ending {
            kind: OutcomeKind::Failure,
            reason: Outcome::TIME_LIMIT.into(),
        })
    }

    fn after_frame(
        &mut self,
        frame: &FrameOutput,
        recorder: &mut Recorder,
    ) -> Result<Option<Ending>, ExperimentError> {
        let sentences = self.telemetry.drain();
        let t = seconds(self.started, Instant::now());
        self.relay_team_odor(&sentences);
        let live = self.devices.live.clone();
        for (robot, reason) in record_telemetry(recorder, sentences, t, live.as_deref())? {
            self.stopped.insert(robot, reason);
        }
        self.devices.record_sentences(recorder, self.started)?;
        self.frame_check.saw(frame);
        if self.last_poll.elapsed() >= Duration::from_secs(1) {
            self.last_poll = Instant::now();
            let pulses = self.devices.poll()?;
            // The cameras against the trigger: each miss into the run.
            let t = seconds(self.started, Instant::now());
            for miss in self.frame_check.check(pulses) {
                recorder.write_device_event(&missed_frame_event(&miss, pulses, t))?;
            }
        }
        Ok(self.ending(frame))
    }
}

/// A run under way, phase by phase.
struct ExperimentRun<'a> {
    config: &'a ExperimentConfig,
    rig: Rig,
    devices: Devices,
    recorder: Recorder,
    run_id: String,
    run_file: PathBuf,
    /// The origin of every stream's time.
    started: Instant,
    /// When the robots were told their first position.
    robots_started: Option<Instant>,
    /// The cameras' frames against the trigger's pulses.
    frame_check: FrameCheck,
    /// The robots' fresh-air baselines, once taken.
    baselines: Vec<OdorBaseline>,
}

impl<'a> ExperimentRun<'a> {
    /// Phases 1 and 2: the devices, then the run file once they answer (a
    /// run that cannot start leaves no unfinished run behind).
    fn start(
        config: &'a ExperimentConfig,
        rig: Rig,
        live: Option<Arc<LiveFeed>>,
        events: &mut dyn FnMut(ExperimentEvent),
    ) -> Result<Self, ExperimentError> {
        let started = Instant::now();
        let now = chrono::Utc::now();
        let run_id = format!(
            "{}-{}",
            config.run.configuration,
            now.format("%Y%m%dT%H%M%S%.3f")
        );
        let devices = Devices::open(config, &rig, live.clone(), events)?;
        let out_dir = config.resolve(&config.run.out);
        std::fs::create_dir_all(&out_dir).map_err(|source| ExperimentError::Write {
            path: out_dir.clone(),
            source,
        })?;
        let run_file = out_dir.join(datasets::runlog::run_file_name(&run_id));
        let metadata = config.run_metadata(&run_id, now, &rig.hardware);
        if let Some(live) = &live {
            let cameras = rig.cameras.names().into_iter();
            live.set_scene(LiveScene::of_run(
                &metadata,
                cameras
                    .map(|name| LiveCamera { name, size: None })
                    .collect(),
            ));
        }
        let recorder = Recorder::start(
            RecordConfig {
                run_file: Some(NewRunFile {
                    path: run_file.clone(),
                    metadata,
                }),
                robots: Some(config.robot_ids()),
                clock: PoseClock::ArrivalSince(started),
                on_dropped_camera: OnDroppedCamera::EndRecording,
                flush_interval: FLUSH_INTERVAL,
                udp: rig.robots.iter().map(|(_, a)| a.to_string()).collect(),
                keep_paths: true,
                observer: live.map(|l| l as Arc<dyn FrameObserver>),
                ..RecordConfig::default()
            },
            &mut |_| {},
        )?;
        Ok(ExperimentRun {
            config,
            rig,
            devices,
            recorder,
            run_id,
            run_file,
            started,
            robots_started: None,
            frame_check: FrameCheck::default(),
            baselines: Vec::new(),
        })
    }

    /// Phase 2: the fresh-air baseline, the pump off: every robot's odor
    /// readings for `baseline.duration_s` into the run, its baseline and
    /// threshold into the run's metadata (written at once, so a crash
    /// keeps them), and `$THRESHOLD` to the robot; `Some` if Ctrl-C came
    /// meanwhile.
    fn fresh_air_baseline(
        &mut self,
        stop: &AtomicBool,
        events: &mut dyn FnMut(ExperimentEvent),
    ) -> Result<Option<Ending>, ExperimentError> {
        let baseline = self.config.baseline;
        // Fresh air means the pump off: one left running by the last run
        // (`after = "keep"`) is stopped, or every threshold would sit on odor.
        let devices = &mut self.devices;
        let mut state = devices
            .pump
            .status()
            .map_err(|e| pump_fault(&devices.pump_port, e))?;
        if state.running {
            state = devices
                .pump
                .stop()
                .map_err(|e| pump_fault(&devices.pump_port, e))?;
            events(ExperimentEvent::Step(
                "the pump was running (kept from the last run): stopped for the fresh-air baseline"
                    .into(),
            ));
        }
        devices.saw_pump(&state, None);
        events(ExperimentEvent::Step(format!(
            "fresh-air baseline: {} s of the robots' odor readings, the pump off",
            baseline.duration_s
        )));
        let mut readings: BTreeMap<u32, Vec<f64>> = self
            .rig
            .robots
            .iter()
            .map(|(id, _)| (*id, Vec::new()))
            .collect();
        let until = Instant::now() + Duration::from_secs_f64(baseline.duration_s);
        loop {
            let sentences = self.rig.telemetry.drain();
            let t = seconds(self.started, Instant::now());
            for s in &sentences {
                if let (RobotSentence::Odor { value, .. }, Some(values)) =
                    (s, readings.get_mut(&s.robot()))
                {
                    values.push(*value);
                }
            }
            // A robot's `$STOPPED` before its run is kept, not judged.
            record_telemetry(
                &mut self.recorder,
                sentences,
                t,
                self.devices.live.as_deref(),
            )?;
            self.devices
                .record_sentences(&mut self.recorder, self.started)?;
            self.recorder.flush_if_due(&mut flushed(events))?;
            if stop.load(Ordering::Relaxed) {
                return Ok(Some(Ending::stopped("during the fresh-air baseline")));
            }
            if Instant::now() >= until {
                break;
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        let mut baselines = Vec::new();
        let mut silent = Vec::new();
        for (id, values) in &readings {
            match OdorBaseline::from_readings(*id, values, baseline.rule) {
                Some(b) => baselines.push(b),
                None => silent.push(*id),
            }
        }
        if !silent.is_empty() {
            return Err(ExperimentError::NoBaseline {
                robots: silent,
                duration_s: baseline.duration_s,
                run_file: self.run_file.clone(),
            });
        }
        self.recorder.set_odor_baselines(baselines.clone())?;
        self.baselines = baselines.clone();
        let socket = UdpSocket::bind("0.0.0.0:0").map_err(|source| ExperimentError::Network {
            what: "the socket the thresholds are sent from".into(),
            source,
        })?;
        for b in &baselines {
            events(ExperimentEvent::Step(format!(
                "robot {}: fresh air {:.2} (sd {:.2}, {} readings), threshold {:.2} ({})",
                b.robot, b.mean, b.sd, b.samples, b.threshold, b.rule
            )));
            if let Some((_, address)) = self.rig.robots.iter().find(|(id, _)| *id == b.robot) {
                // Like `$POSITION`, a datagram: on a lost one the robot
                // keeps its own threshold, and the run records the one sent.
                let _ =
                    socket.send_to(threshold_sentence(b.robot, b.threshold).as_bytes(), address);
            }
        }
        Ok(None)
    }

    /// Phase 3: the pump on, the plume left to settle; `Some` if Ctrl-C
    /// came meanwhile.
    fn pump_and_settle(
        &mut self,
        stop: &AtomicBool,
        events: &mut dyn FnMut(ExperimentEvent),
    ) -> Result<Option<Ending>, ExperimentError> {
        let config = self.config;
        let pump = &config.pump;
        events(ExperimentEvent::Step(format!(
            "pump on at {} l/min, settling {} s",
            pump.flow_l_min, pump.settle_s
        )));
        let devices = &mut self.devices;
        let state = devices
            .pump
            .set_flow(pump.flow_l_min, &devices.calibration)
            .map_err(|e| pump_fault(&devices.pump_port, e))?;
        devices.saw_pump(&state, Some(pump.flow_l_min));
        let settle_until = Instant::now() + Duration::from_secs_f64(pump.settle_s);
        while Instant::now() < settle_until {
            devices.record_sentences(&mut self.recorder, self.started)?;
            self.recorder.flush_if_due(&mut flushed(events))?;
            if stop.load(Ordering::Relaxed) {
                return Ok(Some(Ending::stopped("while the plume settled")));
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        Ok(None)
    }

    /// Phase 4: the trigger box synchronised with the cameras.
    fn sync_trigger(
        &mut self,
        events: &mut dyn FnMut(ExperimentEvent),
    ) -> Result<(), ExperimentError> {
        events(ExperimentEvent::Step(
            "synchronising the cameras with the trigger box".into(),
        ));
        let config = self.config;
        let trigger = &config.trigger;
        let camera_start = Duration::from_secs_f64(trigger.camera_start_s);
        let cameras = &mut self.rig.cameras;
        self.devices
            .trigger
            .sync(trigger.interval_ms, || cameras.start(camera_start))
            .map_err(|e| trigger_fault(&self.devices.trigger_port, e))?;
        self.rig
            .cameras
            .triggered(Duration::from_millis(trigger.interval_ms as u64));
        // Watching must not change the run: a failed read only leaves the
        // page's trigger state until the next poll.
        if self.devices.live.is_some() {
            if let Ok(state) = self.devices.trigger.status() {
                self.devices.saw_trigger(&state);
            }
        }
        self.devices
            .record_sentences(&mut self.recorder, self.started)?;
        Ok(())
    }

    /// Phase 5: the tracker's recording loop with the run's checks, until
    /// the run ends.
    fn record_frames(
        &mut self,
        stop: &AtomicBool,
        events: &mut dyn FnMut(ExperimentEvent),
    ) -> Result<Ending, ExperimentError> {
        events(ExperimentEvent::Step("tracking the robots".into()));
        let robots_started = *self.robots_started.insert(Instant::now());
        self.frame_check = FrameCheck::new(self.rig.cameras.names());
        let mut checks = RunChecks {
            config: self.config,
            started: self.started,
            robots_started,
            telemetry: &mut self.rig.telemetry,
            robots: &self.rig.robots,
            devices: &mut self.devices,
            stopped: BTreeMap::new(),
            last_poll: Instant::now(),
            frame_check: &mut self.frame_check,
            baselines: &self.baselines,
            relay: (self.rig.robots.len() > 1)
                .then(|| UdpSocket::bind("0.0.0.0:0").ok())
                .flatten(),
        };
        let cameras = &mut self.rig.cameras;
        let end = self.recorder.run(
            &mut || cameras.next_frame(),
            stop,
            &mut checks,
            &mut flushed(events),
        )?;
        Ok(match end {
            RecordEnd::Stopped => Ending::stopped("during the run"),
            RecordEnd::CamerasEnded => Ending {
                kind: OutcomeKind::Aborted,
                reason: "camera fault: no camera is delivering frames".into(),
            },
            RecordEnd::CameraDropped { camera, reason } => Ending {
                kind: OutcomeKind::Aborted,
                reason: format!("camera fault: camera {camera} dropped out: {reason}"),
            },
            RecordEnd::Ended(ending) => ending,
        })
    }

    /// Phase 6: the robots told to stop, the devices left safe and read
    /// back, whatever happened.
    fn safe_state(&mut self) -> (DeviceAfter, DeviceAfter) {
        for (id, address) in &self.rig.robots {
            if let Ok(socket) = UdpSocket::bind("0.0.0.0:0") {
                let _ = socket.send_to(stop_sentence(*id).as_bytes(), address);
            }
        }
        let after = self.devices.make_safe(self.config.pump.after);
        // The safe state's own sentences belong to the run too.
        let _ = self
            .devices
            .record_sentences(&mut self.recorder, self.started);
        after
    }

    /// Phase 7: the run file finished with the outcome, and the summary.
    fn finish(
        self,
        ending: Ending,
        robots_end: Instant,
        (trigger_after, pump_after): (DeviceAfter, DeviceAfter),
    ) -> Result<ExperimentSummary, ExperimentError> {
        let duration_s = self.robots_started.map_or(0.0, |s| {
            robots_end.saturating_duration_since(s).as_secs_f64()
        });
        let distance_overhead = result_overhead(
            self.config,
            self.recorder.paths(),
            ending.kind == OutcomeKind::Success,
        );
        let recorded = self.recorder.finish(
            Outcome {
                kind: ending.kind,
                reason: ending.reason.clone(),
                time_s: Some(duration_s),
            },
            duration_s,
        )?;
        Ok(ExperimentSummary {
            run_file: self.run_file,
            run_id: self.run_id,
            outcome: ending.kind.as_str().to_string(),
            reason: ending.reason,
            duration_s,
            distance_overhead,
            baselines: self.baselines,
            samples: recorded
                .samples
                .iter()
                .map(|(s, n)| (s.name().to_string(), *n))
                .collect(),
            frames: recorded.frames,
            dropped_cameras: recorded
                .dropped_cameras
                .into_iter()
                .map(|d| (d.camera, d.reason))
                .collect(),
            missed_frames: self.frame_check.missed(),
            trigger_pulses: self.frame_check.trigger_pulses(),
            camera_frames: self.frame_check.frames(),
            tracked_vs_simulated: self.rig.cameras.accuracy(),
            telemetry_rejected: self.rig.telemetry.rejected,
            telemetry_lost: self.rig.telemetry.lost,
            trigger_after,
            pump_after,
        })
    }
}

/// The recording's flush reports as the run's progress.
fn flushed<'e>(events: &'e mut dyn FnMut(ExperimentEvent)) -> impl FnMut(RecordEvent) + 'e {
    move |event| match event {
        RecordEvent::Flushed { t, poses } => events(ExperimentEvent::Flushed { t, poses }),
        RecordEvent::FrameMissed { camera, frame } => {
            events(ExperimentEvent::FrameMissed { camera, frame })
        }
        _ => {}
    }
}

/// Runs one experiment of `config` on `rig`; `stop` set (by Ctrl-C)
/// aborts it. The devices are left safe on every path out, errors included.
pub fn run_experiment(
    config: &ExperimentConfig,
    rig: Rig,
    stop: &AtomicBool,
    events: &mut dyn FnMut(ExperimentEvent),
) -> Result<ExperimentSummary, ExperimentError> {
    run_experiment_watched(config, rig, stop, None, events)
}

/// [`run_experiment`] watched by a live page (`--view`): the robots and
/// the cameras' frames, the robots' odor and wind readings, the devices'
/// states and each step of the workflow on `live`.
pub fn run_experiment_watched(
    config: &ExperimentConfig,
    rig: Rig,
    stop: &AtomicBool,
    live: Option<Arc<LiveFeed>>,
    events: &mut dyn FnMut(ExperimentEvent),
) -> Result<ExperimentSummary, ExperimentError> {
    let steps = live.clone();
    let events = &mut |event: ExperimentEvent| {
        if let (ExperimentEvent::Step(step), Some(live)) = (&event, &steps) {
            live.status(step);
        }
        events(event)
    };
    let mut run = ExperimentRun::start(config, rig, live, events)?;
    let ending = match run.fresh_air_baseline(stop, events) {
        Ok(None) => match run.pump_and_settle(stop, events) {
            Ok(None) => run
                .sync_trigger(events)
                .and_then(|()| run.record_frames(stop, events)),
            Ok(Some(ending)) => Ok(ending),
            Err(e) => Err(e),
        },
        Ok(Some(ending)) => Ok(ending),
        Err(e) => Err(e),
    };
    let robots_end = Instant::now();
    let after = run.safe_state();
    // A fault ends the run as aborted, with why; a session that could not
    // get its robots' baselines did not run at all, and says so as an
    // error once its run file and devices are put right.
    let (ending, refused) = match ending {
        Ok(ending) => (ending, None),
        Err(e) => {
            let aborted = Ending {
                kind: OutcomeKind::Aborted,
                reason: e.to_string(),
            };
            match e {
                ExperimentError::NoBaseline { .. } => (aborted, Some(e)),
                _ => (aborted, None),
            }
        }
    };
    let summary = run.finish(ending, robots_end, after)?;
    match refused {
        Some(e) => Err(e),
        None => Ok(summary),
    }
}

/// d_t / d_u of the robot that ended closest to the source, from its
/// tracked path (d_u's second term 0 for a success).
fn result_overhead(
    config: &ExperimentConfig,
    paths: &BTreeMap<u32, Vec<(f64, f64, f64)>>,
    success: bool,
) -> Option<f64> {
    let (sx, sy) = (config.source.x_m, config.source.y_m);
    let distance = |p: &(f64, f64, f64)| (p.1 - sx).hypot(p.2 - sy);
    let path = paths
        .values()
        .filter(|p| p.len() >= 2)
        .min_by(|a, b| distance(a.last().unwrap()).total_cmp(&distance(b.last().unwrap())))?;
    let travelled: f64 = path
        .windows(2)
        .map(|w| (w[1].1 - w[0].1).hypot(w[1].2 - w[0].2))
        .sum();
    let upwind = distance(&path[0]) - if success { 0.0 } else { distance(path.last()?) };
    (upwind > 1e-9).then(|| travelled / upwind)
}
