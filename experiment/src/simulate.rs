//! `--simulate`: the same session against stand-ins for the lab, so that
//! the whole chain can be rehearsed on any machine: the trigger box and the
//! pump are the device emulators on pseudo-terminals (the drivers cannot
//! tell), the robots are the simulator's (their algorithms in a simulated
//! plume, closed loop: telemetry out and positions in over UDP on
//! localhost; fresh-air readings until they are told their `$THRESHOLD`,
//! released at the first `$POSITION`, their odometry at 10 Hz), and the
//! cameras' frames are rendered from where the
//! simulated robots are, through the session's calibrations, and tracked.

use std::net::{SocketAddr, UdpSocket};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use calib::tsai::TsaiCamera;
use devices::{EmulatedDevice, Emulator, EmulatorLog, Faults};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use sim::{LiveWorld, Telemetry};
use synth::{render_live_frame, VideoPlan};
use tracker::{BgrImage, FrameOutput, IdentityConfig, Tracker, TrackingOptions};

use crate::cameras::CameraRig;
use crate::config::ExperimentConfig;
use crate::error::ExperimentError;
use crate::run::Rig;
use crate::telemetry::{RobotSentence, TelemetryListener};

/// Faults to inject into the emulated devices (the emulators' syntax:
/// `unplug-after=20,drop=0.05`).
#[derive(Debug, Clone, Default)]
pub struct RehearsalFaults {
    /// The trigger box's.
    pub trigger: Faults,
    /// The pump's.
    pub pump: Faults,
}

/// The stand-ins of a rehearsed session, running.
pub struct Rehearsal {
    trigger: Emulator,
    pump: Emulator,
    stop: Arc<AtomicBool>,
    robots: Option<JoinHandle<()>>,
    told: Told,
}

/// The thresholds the simulated robots were told, as they heard them.
type Told = Arc<Mutex<Vec<(u32, f64)>>>;

/// What the emulated devices saw.
#[derive(Debug, Clone)]
pub struct RehearsalReport {
    /// The trigger box emulator's log.
    pub trigger: EmulatorLog,
    /// The pump emulator's log.
    pub pump: EmulatorLog,
    /// Each `$THRESHOLD` a simulated robot took, (robot, threshold), in
    /// order of arrival (what its algorithm then used as "in the plume").
    pub thresholds: Vec<(u32, f64)>,
}

impl Rehearsal {
    /// Starts the emulators, the simulated robots and the rendered cameras
    /// for `config` (which needs a `[simulate]` section); returns them and
    /// the rig a session runs on.
    pub fn start(
        config: &ExperimentConfig,
        faults: RehearsalFaults,
    ) -> Result<(Rehearsal, Rig), ExperimentError> {
        let section = config.simulate.as_ref().ok_or_else(|| {
            ExperimentError::Simulate(
                "the configuration has no [simulate] section (the simulated world: seed and a [simulate.world] table as in a sweep)".into(),
            )
        })?;
        let failed = |e: &dyn std::fmt::Display| ExperimentError::Simulate(e.to_string());
        let trigger =
            Emulator::spawn(EmulatedDevice::TriggerBox, faults.trigger).map_err(|e| failed(&e))?;
        let pump = Emulator::spawn(EmulatedDevice::Pump, faults.pump).map_err(|e| failed(&e))?;

        // The world has the experiment's arena, source and wind (the
        // simulator's wind blows towards +x, the only direction a session's
        // frame check lets through).
        let mut world = section.world.clone();
        world.wind.speed_m_s = config.wind.speed_m_s;
        world.arena.length_m = config.arena.length_m;
        world.arena.width_m = config.arena.width_m;
        world.source.x_m = config.source.x_m;
        world.source.y_m = Some(config.source.y_m);
        world.source.radius_m = config.source.radius_m;
        let ids = config.robot_ids();
        let world = LiveWorld::new(&world, &ids, section.seed).map_err(|e| failed(&e))?;
        let dt = world.dt();
        let world = Arc::new(Mutex::new(world));

        let telemetry =
            TelemetryListener::bind("127.0.0.1:0".parse().expect("address")).map_err(|source| {
                ExperimentError::Network {
                    what: "the telemetry socket".into(),
                    source,
                }
            })?;
        let telemetry_address = telemetry
            .address()
            .map_err(|source| ExperimentError::Network {
                what: "the telemetry socket".into(),
                source,
            })?;
        let mut sockets = Vec::new();
        for &id in &ids {
            let socket =
                UdpSocket::bind("127.0.0.1:0").map_err(|source| ExperimentError::Network {
                    what: format!("simulated robot {id}'s socket"),
                    source,
                })?;
            socket
                .set_nonblocking(true)
                .map_err(|source| ExperimentError::Network {
                    what: format!("simulated robot {id}'s socket"),
                    source,
                })?;
            sockets.push((id, socket));
        }
        let robots: Vec<(u32, SocketAddr)> = sockets
            .iter()
            .map(|(id, s)| (*id, s.local_addr().expect("bound")))
            .collect();
        let stop = Arc::new(AtomicBool::new(false));
        let told = Told::default();
        let thread = {
            let (world, stop, told) = (world.clone(), stop.clone(), told.clone());
            std::thread::Builder::new()
                .name("simulated robots".into())
                .spawn(move || drive_robots(&world, sockets, telemetry_address, dt, &stop, &told))
                .map_err(|e| failed(&e))?
        };

        let manifest = config.resolve(&config.cameras);
        let options = TrackingOptions {
            identity: IdentityConfig {
                robot_ids: ids.clone(),
                ..IdentityConfig::default()
            },
            floor_m: Some((config.arena.length_m, config.arena.width_m)),
            ..TrackingOptions::default()
        };
        let session = Tracker::for_images(&manifest, options).map_err(|e| failed(&e))?;
        let cameras: Vec<TsaiCamera> = session.cameras.iter().filter_map(|c| c.camera).collect();
        let plan = VideoPlan {
            marker_height_m: session.manifest.marker_height_m,
            led_spacing_m: session.manifest.led_spacing_m.unwrap_or(0.05),
            floor_m: (config.arena.length_m, config.arena.width_m),
            ..VideoPlan::lab(0.0, section.seed)
        };
        let rendered = RenderedCameras {
            session,
            cameras,
            world,
            plan,
            rng: ChaCha8Rng::seed_from_u64(section.seed ^ 0x5eed),
            interval: None,
            next: Instant::now(),
        };
        let rig = Rig {
            trigger_port: trigger.path().display().to_string(),
            pump_port: pump.path().display().to_string(),
            cameras: Box::new(rendered),
            robots,
            telemetry,
            hardware: format!(
                "rehearsal (--simulate): emulated trigger box and pump on pseudo-terminals, {} simulated robot(s) ({}), rendered frames of the session's cameras, seed {}",
                ids.len(),
                config.run.algorithm,
                section.seed
            ),
        };
        Ok((
            Rehearsal {
                trigger,
                pump,
                stop,
                robots: Some(thread),
                told,
            },
            rig,
        ))
    }

    /// Stops the stand-ins; returns what the emulators saw.
    pub fn finish(mut self) -> RehearsalReport {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(t) = self.robots.take() {
            let _ = t.join();
        }
        RehearsalReport {
            trigger: self.trigger.stop(),
            pump: self.pump.stop(),
            thresholds: std::mem::take(&mut *self.told.lock().expect("thresholds")),
        }
    }
}

/// How often the simulated robots send their odometry (`$ODOMETRY`), Hz.
const ODOMETRY_HZ: f64 = 10.0;

/// The simulated robots in real time, as their firmware would run: until
/// the session tells a robot its `$THRESHOLD`, it streams fresh-air odor
/// readings (the session's baseline) each step; the team is released at
/// the first `$POSITION` the tracker sends; from then on every step, what
/// the tracker sent each robot (its heading, for its algorithm), the world
/// stepped, each robot's telemetry and, at [`ODOMETRY_HZ`], its odometry
/// sent from its own socket.
fn drive_robots(
    world: &Mutex<LiveWorld>,
    sockets: Vec<(u32, UdpSocket)>,
    telemetry: SocketAddr,
    dt: f64,
    stop: &AtomicBool,
    told: &Mutex<Vec<(u32, f64)>>,
) {
    let tick = Duration::from_secs_f64(dt);
    let odometry_every = ((1.0 / ODOMETRY_HZ) / dt).round().max(1.0) as u64;
    let mut next = Instant::now();
    let mut heard: Vec<Option<(Instant, f64)>> = vec![None; sockets.len()];
    let mut thresholds: Vec<Option<f64>> = vec![None; sockets.len()];
    let mut released = false;
    let mut steps = 0u64;
    let mut seq = vec![0u64; sockets.len()];
    let mut send = |k: usize, sentence: &dyn Fn(u64) -> RobotSentence| {
        seq[k] += 1;
        let _ = sockets[k]
            .1
            .send_to(sentence(seq[k]).encode().as_bytes(), telemetry);
    };
    let mut buf = [0u8; 4096];
    while !stop.load(Ordering::Relaxed) {
        let mut stops = Vec::new();
        for (k, (id, socket)) in sockets.iter().enumerate() {
            while let Ok(n) = socket.recv(&mut buf) {
                let text = String::from_utf8_lossy(&buf[..n]);
                for line in text.split(['\r', '\n']).filter(|l| !l.is_empty()) {
                    let Ok(s) = nmea::Sentence::parse(line, nmea::ChecksumPolicy::Required) else {
                        continue;
                    };
                    match s.name.as_str() {
                        "POSITION" if s.field::<u32>(2, "id").ok() == Some(*id) => {
                            if let Ok(h) = s.field::<f64>(5, "heading") {
                                heard[k] = Some((Instant::now(), h));
                                released = true;
                            }
                        }
                        "THRESHOLD" if s.field::<u32>(0, "id").ok() == Some(*id) => {
                            if let Ok(threshold) = s.field::<f64>(1, "threshold") {
                                thresholds[k] = Some(threshold);
                                if world.lock().expect("world").set_threshold(*id, threshold) {
                                    told.lock().expect("thresholds").push((*id, threshold));
                                }
                            }
                        }
                        "STOP" if s.field::<u32>(0, "id").ok() == Some(*id) => stops.push(*id),
                        _ => {}
                    }
                }
            }
        }
        // A heading older than half a second is not the robot's any more.
        let tracked: Vec<(u32, f64)> = sockets
            .iter()
            .zip(&heard)
            .filter_map(|((id, _), h)| {
                h.filter(|(at, _)| at.elapsed() < Duration::from_millis(500))
                    .map(|(_, heading)| (*id, heading))
            })
            .collect();
        if !released {
            // Before the run: fresh air, until told the threshold.
            let mut w = world.lock().expect("world");
            for (k, (id, _)) in sockets.iter().enumerate() {
                if thresholds[k].is_some() {
                    continue;
                }
                if let Some(value) = w.fresh_air_reading(*id) {
                    let robot = *id;
                    send(k, &|seq| RobotSentence::Odor { robot, seq, value });
                }
            }
            drop(w);
            next = pace(next, tick);
            continue;
        }
        let (reports, odometry) = {
            let mut w = world.lock().expect("world");
            for id in stops {
                w.stop(id);
            }
            let reports = w.step(&tracked);
            steps += 1;
            let odometry = (steps % odometry_every == 0).then(|| w.odometry());
            (reports, odometry)
        };
        for (robot, x, y, heading) in odometry.into_iter().flatten() {
            if let Some(k) = sockets.iter().position(|(id, _)| *id == robot) {
                send(k, &|seq| RobotSentence::Odometry {
                    robot,
                    seq,
                    x,
                    y,
                    heading,
                });
            }
        }
        for report in reports {
            let robot = match &report {
                Telemetry::Odor { robot, .. }
                | Telemetry::Wind { robot, .. }
                | Telemetry::Behaviour { robot, .. }
                | Telemetry::Stopped { robot, .. } => *robot,
            };
            let Some(k) = sockets.iter().position(|(id, _)| *id == robot) else {
                continue;
            };
            send(k, &|seq| match report.clone() {
                Telemetry::Odor { value, .. } => RobotSentence::Odor { robot, seq, value },
                Telemetry::Wind {
                    angle, confidence, ..
                } => RobotSentence::Wind {
                    robot,
                    seq,
                    angle,
                    confidence,
                },
                Telemetry::Behaviour {
                    behaviour, reason, ..
                } => RobotSentence::Behaviour {
                    robot,
                    seq,
                    behaviour,
                    reason,
                },
                Telemetry::Stopped { reason, .. } => RobotSentence::Stopped { robot, seq, reason },
            });
        }
        next = pace(next, tick);
    }
}

/// Sleeps until `next` and returns the step after it; behind (a slow
/// machine), drops the lost time rather than race.
fn pace(next: Instant, tick: Duration) -> Instant {
    let next = next + tick;
    let now = Instant::now();
    if next > now {
        std::thread::sleep(next - now);
        next
    } else {
        now
    }
}

/// The session's cameras rendered from the simulated world at the trigger
/// box's pulses.
struct RenderedCameras {
    session: Tracker,
    cameras: Vec<TsaiCamera>,
    world: Arc<Mutex<LiveWorld>>,
    plan: VideoPlan,
    rng: ChaCha8Rng,
    interval: Option<Duration>,
    next: Instant,
}

impl CameraRig for RenderedCameras {
    fn start(&mut self, _timeout: Duration) -> Result<(), String> {
        if self.cameras.len() != self.session.cameras.len() {
            return Err("every camera of a rehearsal needs its calibration".into());
        }
        Ok(())
    }

    fn triggered(&mut self, interval: Duration) {
        self.interval = Some(interval);
        self.next = Instant::now() + interval;
    }

    fn next_frame(&mut self) -> Option<FrameOutput> {
        let interval = self.interval?;
        let now = Instant::now();
        if self.next > now {
            std::thread::sleep(self.next - now);
        }
        self.next += interval;
        let poses = self.world.lock().ok()?.poses();
        let seeds: Vec<u64> = (0..self.cameras.len())
            .map(|_| rand::RngExt::random(&mut self.rng))
            .collect();
        let plan = &self.plan;
        let frames: Vec<Vec<u8>> = std::thread::scope(|scope| {
            let handles: Vec<_> = self
                .cameras
                .iter()
                .zip(&seeds)
                .map(|(camera, seed)| {
                    let poses = &poses;
                    scope.spawn(move || {
                        let mut rng = ChaCha8Rng::seed_from_u64(*seed);
                        render_live_frame(camera, poses, plan, &mut rng)
                    })
                })
                .collect();
            handles
                .into_iter()
                .map(|h| h.join().expect("render"))
                .collect()
        });
        let images: Vec<Option<BgrImage<'_>>> = self
            .cameras
            .iter()
            .zip(&frames)
            .map(|(c, f)| {
                BgrImage::new(c.sensor.width_px as usize, c.sensor.height_px as usize, f).ok()
            })
            .collect();
        Some(self.session.process_images(&images))
    }

    fn names(&self) -> Vec<String> {
        self.session
            .cameras
            .iter()
            .map(|c| c.name.clone())
            .collect()
    }
}
