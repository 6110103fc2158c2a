//! One experiment session, start to safe state: the lab's workflow.
//!
//! 1. The devices are opened, then the run file is created (flushed at
//!    least every second from here on).
//! 2. The pump is set to the configured flow; the plume settles.
//! 3. The trigger box is synchronised with the cameras: disable, start the
//!    cameras, wait until each is ready, set the interval, enable.
//! 4. Frame by frame: the tracker's robots into the run and, as
//!    `$POSITION` datagrams, to the robots; the robots' telemetry and the
//!    devices' sentences into the run; the devices polled every second.
//! 5. The run ends on success (a robot's body in the target area), on a
//!    wall, the time limit, the robots' giving up, a stop request (Ctrl-C),
//!    or a device or camera fault.
//! 6. The safe state (trigger disabled, pump as configured), each device's
//!    state read back, the run file finished, and a summary.

use std::collections::BTreeMap;
use std::net::UdpSocket;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use datasets::runlog::{RunWriter, WriterOptions};
use datasets::*;
use devices::{FlowCalibration, LinkOptions, Pump, SafeState, SentenceLog, TriggerBox};
use serde::Serialize;
use tracker::udp_datagram;

use crate::cameras::CameraRig;
use crate::config::{ExperimentConfig, PumpAfter};
use crate::error::ExperimentError;
use crate::telemetry::{stop_sentence, RobotSentence, TelemetryListener};

/// Where the session's devices and robots are (from the configuration, or
/// the rehearsal's emulators and simulated robots).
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

/// How far a session has come, for progress output.
#[derive(Debug, Clone)]
pub enum SessionEvent {
    /// A step of the workflow began.
    Step(String),
    /// The recording was flushed: everything up to `t` seconds is on disk.
    Flushed {
        /// Seconds since the session started.
        t: f64,
        /// Poses recorded so far.
        poses: usize,
    },
}

/// A device's state as read back after the safe state.
#[derive(Debug, Clone, Serialize)]
pub struct DeviceAfter {
    /// The state read back, in words, or why it could not be read.
    pub state: String,
    /// Whether it is in the safe state (trigger disabled; pump as
    /// configured); `None` if it could not be read.
    pub safe: Option<bool>,
}

/// What a session did.
#[derive(Debug, Clone, Serialize)]
pub struct SessionSummary {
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
    /// Samples recorded per stream.
    pub samples: BTreeMap<String, usize>,
    /// Camera frames processed.
    pub frames: u64,
    /// Cameras that dropped out, with why.
    pub dropped_cameras: Vec<(String, String)>,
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

/// The recording and what the session keeps of it for the summary.
struct Recording {
    writer: RunWriter<std::io::BufWriter<std::fs::File>>,
    path: PathBuf,
    started: Instant,
    samples: BTreeMap<Stream, usize>,
    /// Each robot's tracked path (t, x, y).
    paths: BTreeMap<u32, Vec<(f64, f64, f64)>>,
    last_flush: Instant,
}

impl Recording {
    fn t(&self, at: Instant) -> f64 {
        at.saturating_duration_since(self.started).as_secs_f64()
    }

    fn count(&mut self, stream: Stream) {
        *self.samples.entry(stream).or_default() += 1;
    }

    fn failed(&self, e: impl std::fmt::Display) -> ExperimentError {
        ExperimentError::Recording {
            path: self.path.clone(),
            reason: e.to_string(),
        }
    }

    fn device_events(&mut self, queue: &SentenceQueue) -> Result<(), ExperimentError> {
        let events: Vec<_> = std::mem::take(&mut *queue.lock().expect("device log"));
        for (at, device, outbound, sentence) in events {
            let event = DeviceEvent {
                t: self.t(at),
                device: device.to_string(),
                direction: if outbound {
                    Direction::Out
                } else {
                    Direction::In
                },
                sentence,
            };
            self.writer
                .write_device_event(&event)
                .map_err(|e| self.failed(e))?;
            self.count(Stream::DeviceEvents);
        }
        Ok(())
    }

    fn telemetry(
        &mut self,
        sentences: Vec<RobotSentence>,
        at: Instant,
    ) -> Result<Vec<(u32, String)>, ExperimentError> {
        let t = self.t(at);
        let mut stopped = Vec::new();
        for s in sentences {
            match s {
                RobotSentence::Odor { robot, value, .. } => {
                    self.writer
                        .write_odor(&OdorReading { t, robot, value })
                        .map_err(|e| self.failed(e))?;
                    self.count(Stream::Odor);
                }
                RobotSentence::Wind {
                    robot,
                    angle,
                    confidence,
                    ..
                } => {
                    self.writer
                        .write_wind(&WindReading {
                            t,
                            robot,
                            angle,
                            confidence,
                            raw: None,
                        })
                        .map_err(|e| self.failed(e))?;
                    self.count(Stream::Wind);
                }
                RobotSentence::Behaviour {
                    robot,
                    behaviour,
                    reason,
                    ..
                } => {
                    self.writer
                        .write_behaviour(&BehaviourChange {
                            t,
                            robot,
                            behaviour,
                            reason,
                        })
                        .map_err(|e| self.failed(e))?;
                    self.count(Stream::Behaviour);
                }
                RobotSentence::Stopped { robot, reason, .. } => {
                    self.writer
                        .write_behaviour(&BehaviourChange {
                            t,
                            robot,
                            behaviour: "stopped".into(),
                            reason: reason.clone(),
                        })
                        .map_err(|e| self.failed(e))?;
                    self.count(Stream::Behaviour);
                    stopped.push((robot, reason));
                }
            }
        }
        Ok(stopped)
    }

    /// Hands everything written so far to the operating system (at most
    /// every second): a crash after this loses nothing before it.
    fn flush_if_due(
        &mut self,
        events: &mut dyn FnMut(SessionEvent),
    ) -> Result<(), ExperimentError> {
        if self.last_flush.elapsed() >= Duration::from_millis(500) {
            self.writer.flush().map_err(|e| self.failed(e))?;
            self.last_flush = Instant::now();
            events(SessionEvent::Flushed {
                t: self.t(self.last_flush),
                poses: self.samples.get(&Stream::Poses).copied().unwrap_or(0),
            });
        }
        Ok(())
    }
}

/// Why the run ended.
struct Ending {
    kind: OutcomeKind,
    reason: String,
}

/// Runs one session of `config` on `rig`; `stop` set (by Ctrl-C) aborts
/// it. The devices are left safe on every path out, errors included.
pub fn run_session(
    config: &ExperimentConfig,
    mut rig: Rig,
    stop: &AtomicBool,
    events: &mut dyn FnMut(SessionEvent),
) -> Result<SessionSummary, ExperimentError> {
    let started = Instant::now();
    let out_dir = config.resolve(&config.run.out);
    std::fs::create_dir_all(&out_dir).map_err(|source| ExperimentError::Write {
        path: out_dir.clone(),
        source,
    })?;
    let now = chrono::Utc::now();
    let run_id = format!(
        "{}-{}",
        config.run.configuration,
        now.format("%Y%m%dT%H%M%S%.3f")
    );
    let path = out_dir.join(datasets::runlog::run_file_name(&run_id));
    let metadata = RunMetadata {
        run_id: run_id.clone(),
        campaign: config.run.campaign.clone(),
        configuration: config.run.configuration.clone(),
        algorithm: config.run.algorithm.clone(),
        parameters: config.run.parameters.clone(),
        arena: Arena {
            length_m: config.arena.length_m,
            width_m: config.arena.width_m,
        },
        source: Source {
            x: config.source.x_m,
            y: config.source.y_m,
            radius_m: config.source.radius_m,
        },
        wind: Wind {
            speed_m_s: config.wind.speed_m_s,
            direction_rad: config.wind.direction_rad,
        },
        robots: config.robot_ids(),
        start_time: now,
        duration_s: 0.0,
        outcome: Outcome {
            kind: OutcomeKind::Aborted,
            reason: "the recording did not finish".into(),
            time_s: None,
        },
        provenance: Provenance {
            seed: None,
            hardware: Some(rig.hardware.clone()),
        },
        notes: config.run.notes.clone(),
    };
    let queue: SentenceQueue = Arc::default();
    let device = |what: &str, port: &str| {
        let what = what.to_string();
        let port = port.to_string();
        move |e: devices::DeviceError| ExperimentError::Device {
            device: what.clone(),
            port: port.clone(),
            reason: e.to_string(),
        }
    };

    // The devices; dropping a driver leaves it safe, so every early return
    // from here on is safe too.
    events(SessionEvent::Step(format!(
        "opening the trigger box on {}",
        rig.trigger_port
    )));
    let mut trigger = TriggerBox::open(&rig.trigger_port, LinkOptions::default())
        .map_err(device("trigger box", &rig.trigger_port))?;
    trigger.set_log(sentence_log(&queue));
    events(SessionEvent::Step(format!(
        "opening the pump on {}",
        rig.pump_port
    )));
    let mut pump = Pump::open(&rig.pump_port, LinkOptions::default())
        .map_err(device("pump", &rig.pump_port))?;
    pump.set_log(sentence_log(&queue));
    let calibration_path = config.resolve(&config.pump.calibration);
    let calibration_text =
        std::fs::read_to_string(&calibration_path).map_err(|source| ExperimentError::Read {
            path: calibration_path.clone(),
            source,
        })?;
    let calibration =
        FlowCalibration::from_toml(&calibration_text, &calibration_path.display().to_string())
            .map_err(device("pump", &rig.pump_port))?;

    // The run file once the devices answer: a session that cannot start
    // leaves no unfinished run behind.
    let writer = RunWriter::create_with(
        &path,
        metadata,
        WriterOptions {
            flush_interval: Duration::from_millis(500),
            ..WriterOptions::default()
        },
    )
    .map_err(|e| ExperimentError::Recording {
        path: path.clone(),
        reason: e.to_string(),
    })?;
    let mut rec = Recording {
        writer,
        path: path.clone(),
        started,
        samples: BTreeMap::new(),
        paths: BTreeMap::new(),
        last_flush: Instant::now(),
    };
    let mut frames = 0u64;
    let mut robots_started: Option<Instant> = None;
    let mut dropped_cameras: Vec<(String, String)> = Vec::new();
    let ending = (|| -> Result<Ending, ExperimentError> {
        // A Ctrl-C before the robots start is still an abort.
        let aborted = |what: &str| Ending {
            kind: OutcomeKind::Aborted,
            reason: format!("stopped by the operator (Ctrl-C) {what}"),
        };
        events(SessionEvent::Step(format!(
            "pump on at {} l/min, settling {} s",
            config.pump.flow_l_min, config.pump.settle_s
        )));
        pump.set_flow(config.pump.flow_l_min, &calibration)
            .map_err(device("pump", &rig.pump_port))?;
        let settle_until = Instant::now() + Duration::from_secs_f64(config.pump.settle_s);
        while Instant::now() < settle_until {
            rec.device_events(&queue)?;
            rec.flush_if_due(events)?;
            if stop.load(Ordering::Relaxed) {
                return Ok(aborted("while the plume settled"));
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        events(SessionEvent::Step(
            "synchronising the cameras with the trigger box".into(),
        ));
        let camera_start = Duration::from_secs_f64(config.trigger.camera_start_s);
        let cameras = &mut rig.cameras;
        trigger
            .sync(config.trigger.interval_ms, || cameras.start(camera_start))
            .map_err(device("trigger box", &rig.trigger_port))?;
        rig.cameras
            .triggered(Duration::from_millis(config.trigger.interval_ms as u64));
        rec.device_events(&queue)?;
        events(SessionEvent::Step("tracking the robots".into()));
        let started_at = *robots_started.insert(Instant::now());
        let positions =
            UdpSocket::bind("0.0.0.0:0").map_err(|source| ExperimentError::Network {
                what: "the positions socket".into(),
                source,
            })?;
        let limit = Duration::from_secs_f64(config.run.time_limit_s);
        let radius = |id: u32| {
            config
                .robots
                .iter()
                .find(|r| r.id == id)
                .map_or(0.06, |r| r.radius_m)
        };
        let mut stopped: BTreeMap<u32, String> = BTreeMap::new();
        let mut last_poll = Instant::now();
        loop {
            if stop.load(Ordering::Relaxed) {
                return Ok(aborted("during the run"));
            }
            if started_at.elapsed() >= limit {
                return Ok(Ending {
                    kind: OutcomeKind::Failure,
                    reason: "time limit".into(),
                });
            }
            let Some(frame) = rig.cameras.next_frame() else {
                return Ok(Ending {
                    kind: OutcomeKind::Aborted,
                    reason: "camera fault: no camera is delivering frames".into(),
                });
            };
            frames += 1;
            dropped_cameras.extend(frame.dropped.iter().cloned());
            if let Some((name, why)) = frame.dropped.first() {
                return Ok(Ending {
                    kind: OutcomeKind::Aborted,
                    reason: format!("camera fault: camera {name} dropped out: {why}"),
                });
            }
            let t = rec.t(frame.arrived);
            for r in &frame.robots {
                rec.writer
                    .write_pose(&r.pose(t))
                    .map_err(|e| rec.failed(e))?;
                rec.count(Stream::Poses);
                rec.paths.entry(r.robot).or_default().push((t, r.x, r.y));
            }
            let datagram = udp_datagram(&frame);
            for (_, address) in &rig.robots {
                // A lost datagram is replaced by the next frame's.
                let _ = positions.send_to(datagram.as_bytes(), address);
            }
            let sentences = rig.telemetry.drain();
            for (robot, reason) in rec.telemetry(sentences, Instant::now())? {
                stopped.insert(robot, reason);
            }
            rec.device_events(&queue)?;
            rec.flush_if_due(events)?;
            if last_poll.elapsed() >= Duration::from_secs(1) {
                last_poll = Instant::now();
                trigger
                    .status()
                    .map_err(device("trigger box", &rig.trigger_port))?;
                pump.status().map_err(device("pump", &rig.pump_port))?;
            }
            // Success: a robot's body touches the target area.
            let (sx, sy) = (config.source.x_m, config.source.y_m);
            if let Some(r) = frame
                .robots
                .iter()
                .find(|r| (r.x - sx).hypot(r.y - sy) <= config.source.radius_m + radius(r.robot))
            {
                return Ok(Ending {
                    kind: OutcomeKind::Success,
                    reason: format!("robot {} reached the source", r.robot),
                });
            }
            if let Some(r) = frame.robots.iter().find(|r| {
                let m = radius(r.robot);
                r.x < m
                    || r.y < m
                    || r.x > config.arena.length_m - m
                    || r.y > config.arena.width_m - m
            }) {
                return Ok(Ending {
                    kind: OutcomeKind::Failure,
                    reason: format!("robot {} touched a wall", r.robot),
                });
            }
            if !rig.robots.is_empty() && rig.robots.iter().all(|(id, _)| stopped.contains_key(id)) {
                let reasons: Vec<String> = stopped
                    .iter()
                    .map(|(id, why)| format!("robot {id}: {why}"))
                    .collect();
                return Ok(Ending {
                    kind: OutcomeKind::Failure,
                    reason: format!("every robot stopped ({})", reasons.join("; ")),
                });
            }
        }
    })();
    let robots_end = Instant::now();

    // The safe state, whatever happened; then read each device back.
    for (id, address) in &rig.robots {
        if let Ok(socket) = UdpSocket::bind("0.0.0.0:0") {
            let _ = socket.send_to(stop_sentence(*id).as_bytes(), address);
        }
    }
    let _ = trigger.disable();
    match config.pump.after {
        PumpAfter::Off => {
            let _ = pump.stop();
        }
        PumpAfter::Keep => pump.keep_state(),
    }
    let trigger_after = match trigger.status() {
        Ok(s) => DeviceAfter {
            state: format!(
                "{} at {} ms",
                if s.enabled { "enabled" } else { "disabled" },
                s.interval_ms
            ),
            safe: Some(!s.enabled),
        },
        Err(e) => DeviceAfter {
            state: format!("cannot be read: {e}"),
            safe: None,
        },
    };
    let pump_after = match pump.status() {
        Ok(s) => DeviceAfter {
            state: if s.running {
                format!("running at {} %", s.speed_percent())
            } else {
                "stopped".into()
            },
            safe: Some(s.running == (config.pump.after == PumpAfter::Keep)),
        },
        Err(e) => DeviceAfter {
            state: format!("cannot be read: {e}"),
            safe: None,
        },
    };
    let _ = rec.device_events(&queue);
    let ending = match ending {
        Ok(e) => e,
        Err(e) => Ending {
            kind: OutcomeKind::Aborted,
            reason: e.to_string(),
        },
    };
    let duration_s = robots_started.map_or(0.0, |s| {
        robots_end.saturating_duration_since(s).as_secs_f64()
    });
    let samples: BTreeMap<String, usize> = rec
        .samples
        .iter()
        .map(|(s, n)| (s.name().to_string(), *n))
        .collect();
    let distance_overhead =
        result_overhead(config, &rec.paths, ending.kind == OutcomeKind::Success);
    let Recording { mut writer, .. } = rec;
    writer.set_robots(config.robot_ids());
    writer
        .finish(
            Outcome {
                kind: ending.kind,
                reason: ending.reason.clone(),
                time_s: Some(duration_s),
            },
            duration_s,
        )
        .map_err(|e| ExperimentError::Recording {
            path: path.clone(),
            reason: e.to_string(),
        })?;
    Ok(SessionSummary {
        run_file: path,
        run_id,
        outcome: ending.kind.as_str().to_string(),
        reason: ending.reason,
        duration_s,
        distance_overhead,
        samples,
        frames,
        dropped_cameras,
        telemetry_rejected: rig.telemetry.rejected,
        telemetry_lost: rig.telemetry.lost,
        trigger_after,
        pump_after,
    })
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
