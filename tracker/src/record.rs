//! The recording loop: the tracker's frames into a run file, and
//! out while they arrive (SwisTrack's NMEA over TCP, `$POSITION` datagrams
//! over UDP), with per-camera files (image-only rows, annotated video),
//! the cameras that drop out and the loop's statistics.
//!
//! `plumelab track` records a capture manifest's inputs to their
//! end ([`record_tracking`]); an experiment run drives the same loop
//! ([`Recorder::run`]) with its own checks after each frame (telemetry and
//! device sentences into the same run file, success, walls, time limit).

use std::collections::{BTreeMap, BTreeSet};
use std::fs::File;
use std::io::{BufWriter, Write as _};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use datasets::runlog::{RunWriteError, RunWriter, WriterOptions};
use datasets::{
    BehaviourChange, DeviceEvent, OdorBaseline, OdorReading, Outcome, OutcomeKind, Pose,
    RunMetadata, Stream, WindReading,
};
use serde::{Deserialize, Serialize};

use crate::accuracy::{tracking_accuracy, TrackingAccuracy, TruePose};
use crate::annotate::Annotator;
use crate::live::{
    image_only_rows, nmea_frame, udp_datagram, NmeaServer, UdpSender, IMAGE_ONLY_HEADER,
};
use crate::pulse::MissedFrame;
use crate::tracking::{FrameOutput, Tracker};

/// The longest a recorded sample stays in memory before it is handed to
/// the operating system: a crash loses at most this (`datasets recover`
/// restores the rest). Half the second the lab's runs promise.
pub const FLUSH_INTERVAL: Duration = Duration::from_millis(500);

/// A robot tracked this far from its true place (`--truth`) is another
/// robot, not an error of this one.
const TRUTH_GATE_M: f64 = 0.2;

/// The run file a recording creates.
#[derive(Debug, Clone)]
pub struct NewRunFile {
    /// Where (replaced if it exists).
    pub path: PathBuf,
    /// What the run is; its outcome and duration are written when the
    /// recording finishes. With [`PoseClock::FrameTime`] its start time
    /// is when the file is created (after any wait for an NMEA client);
    /// with [`PoseClock::ArrivalSince`] it is the caller's, the wall-clock
    /// time of the clock's origin.
    pub metadata: RunMetadata,
}

/// Where a pose's time comes from.
#[derive(Debug, Clone, Copy)]
pub enum PoseClock {
    /// The frame's own time (frame number / frame rate): recorded video,
    /// whose time is the file's and not the wall clock's.
    FrameTime,
    /// Seconds from this instant to the frame's arrival: a live run whose
    /// other streams (telemetry, devices) count from the same instant.
    ArrivalSince(Instant),
}

/// What a camera that drops out does to the recording.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum OnDroppedCamera {
    /// The other cameras go on (files of unequal length, a camera unplugged
    /// while the others still see the robots).
    KeepRecording,
    /// The recording ends before that frame is recorded: in an experiment
    /// run, robots no camera sees are steered blind.
    EndRecording,
}

/// SwisTrack's NMEA stream served over TCP while recording.
#[derive(Debug, Clone, Copy)]
pub struct NmeaOut {
    /// Where to listen ([`nmea_listen_address`](crate::nmea_listen_address):
    /// a bare port is localhost's; port 0: any free one, reported as
    /// [`RecordEvent::NmeaListening`]).
    pub address: std::net::SocketAddr,
    /// Wait up to this long for the first client before recording, so
    /// that a client started alongside misses no frame.
    pub wait_for_client: Option<Duration>,
}

/// Files of their own per camera, written frame by frame.
#[derive(Debug, Clone, Default)]
pub struct CameraFiles {
    /// `DIR/CAMERA.csv`: every LED pair's image position before any
    /// calibration ([`IMAGE_ONLY_HEADER`]), what `calib rose` reads.
    pub image_only: Option<PathBuf>,
    /// `DIR/CAMERA.annotated.mkv`: the frames with LEDs, pairs, ids and
    /// tracks drawn (the tracker must keep images: `keep_images`).
    pub annotate: Option<PathBuf>,
    /// Per camera, in the session's order: name, width and height, pixels.
    pub cameras: Vec<(String, u32, u32)>,
    /// The cameras' frame rate (the annotated videos').
    pub frame_rate_hz: f64,
}

impl CameraFiles {
    /// The per-camera files of `session`'s cameras into these folders.
    pub fn of(session: &Tracker, image_only: Option<PathBuf>, annotate: Option<PathBuf>) -> Self {
        CameraFiles {
            image_only,
            annotate,
            cameras: session
                .cameras
                .iter()
                .map(|c| (c.name.clone(), c.size.0, c.size.1))
                .collect(),
            frame_rate_hz: session.manifest.frame_rate_hz,
        }
    }
}

/// What a recording writes and sends, and how it ends.
#[derive(Debug, Clone)]
pub struct RecordConfig {
    /// The run file; `None`: none (image-only files, or a stream only).
    pub run_file: Option<NewRunFile>,
    /// The run's robots written when it finishes; `None`: those tracked.
    pub robots: Option<Vec<u32>>,
    /// The poses' time.
    pub clock: PoseClock,
    /// A camera that drops out.
    pub on_dropped_camera: OnDroppedCamera,
    /// The run file is flushed at least this often while recording.
    pub flush_interval: Duration,
    /// SwisTrack's NMEA stream over TCP.
    pub nmea: Option<NmeaOut>,
    /// Every frame's `$POSITION` datagram to each of these (`host:port`).
    pub udp: Vec<String>,
    /// Per-camera files.
    pub camera_files: CameraFiles,
    /// A rendered video's truth: the summary says how far each true robot
    /// was tracked.
    pub truth: Option<Vec<TruePose>>,
    /// Keep each robot's path (t, x, y) for [`Recorder::paths`].
    pub keep_paths: bool,
    /// Shown every recorded frame (a live page); `None`: nobody watches.
    pub observer: Option<Arc<dyn FrameObserver>>,
}

/// Watches the recording loop without driving it: shown each frame once it
/// is recorded, with its time on the recording's clock. It runs on the
/// loop's thread, so it must return at once (hand slow work elsewhere or
/// drop it).
pub trait FrameObserver: std::fmt::Debug + Send + Sync {
    /// `frame` was recorded at `t` seconds.
    fn frame_recorded(&self, frame: &FrameOutput, t: f64);
}

impl Default for RecordConfig {
    fn default() -> Self {
        RecordConfig {
            run_file: None,
            robots: None,
            clock: PoseClock::FrameTime,
            on_dropped_camera: OnDroppedCamera::KeepRecording,
            flush_interval: FLUSH_INTERVAL,
            nmea: None,
            udp: Vec::new(),
            camera_files: CameraFiles::default(),
            truth: None,
            keep_paths: false,
            observer: None,
        }
    }
}

/// What a recording reports while it runs.
#[derive(Debug, Clone)]
pub enum RecordEvent {
    /// The NMEA stream is served on this TCP port.
    NmeaListening {
        /// The port.
        port: u16,
    },
    /// No NMEA client connected within the wait; recording anyway.
    NoNmeaClient {
        /// Seconds waited.
        waited_s: f64,
    },
    /// A camera dropped out.
    CameraDropped {
        /// Its name.
        camera: String,
        /// Why.
        reason: String,
        /// The frame it dropped out at.
        frame: u64,
    },
    /// A running camera has no frame of this pulse: it missed it.
    FrameMissed {
        /// Its name.
        camera: String,
        /// The pulse (frame number).
        frame: u64,
    },
    /// A frame was recorded.
    Frame {
        /// Its number.
        frame: u64,
    },
    /// The run file was flushed: everything up to `t` is on disk.
    Flushed {
        /// Seconds on the recording's clock.
        t: f64,
        /// Poses recorded so far.
        poses: usize,
    },
}

/// A camera that dropped out.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DroppedCamera {
    /// Its name.
    pub camera: String,
    /// Why.
    pub reason: String,
    /// The frame it dropped out at.
    pub frame: u64,
}

/// How long the live outputs took after a frame had arrived.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LiveLatency {
    /// Mean, milliseconds.
    pub mean_ms: f64,
    /// Largest, milliseconds.
    pub max_ms: f64,
}

/// What a recording did (`plumelab track --json` prints it as it is).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct RecordSummary {
    /// The run file.
    #[serde(rename = "out")]
    pub run_file: Option<PathBuf>,
    /// Frames recorded.
    pub frames: u64,
    /// Cameras of the frames.
    pub cameras: usize,
    /// The robots tracked, by id.
    pub robots: Vec<u32>,
    /// Poses written.
    pub poses: usize,
    /// Seconds from the recorder's start to its end.
    pub seconds: f64,
    /// Frames per second of that.
    pub frames_per_second: f64,
    /// Detection, pairing and mapping per camera frame, milliseconds.
    pub detect_ms_per_frame: f64,
    /// Decoding per camera frame, milliseconds (0 for frames in memory).
    pub decode_ms_per_frame: f64,
    /// Cameras that dropped out.
    pub dropped_cameras: Vec<DroppedCamera>,
    /// Pulses a running camera has no frame of (the frame where it missed
    /// one).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub missed_frames: Vec<MissedFrame>,
    /// With a live output (NMEA, UDP): its latency.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub live_latency: Option<LiveLatency>,
    /// With a truth: the tracked poses against it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub accuracy: Option<TrackingAccuracy>,
    /// The files written: the run file, then the per-camera files.
    pub files: Vec<PathBuf>,
    /// Samples written per stream (those written at all).
    #[serde(skip)]
    pub samples: BTreeMap<Stream, usize>,
}

/// A recording that cannot go on or finish, naming the file or socket.
#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    /// The run file cannot be created or written.
    #[error(transparent)]
    RunFile(#[from] RunWriteError),
    /// A per-camera file or its folder cannot be created.
    #[error("cannot create {path}: {source}")]
    Create {
        /// The file or folder.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// A per-camera file cannot be written.
    #[error("cannot write {path}: {source}")]
    Write {
        /// The file or folder.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The NMEA server cannot listen.
    #[error("cannot listen on TCP {address}: {source}")]
    Listen {
        /// The address and port.
        address: std::net::SocketAddr,
        /// Why.
        source: std::io::Error,
    },
    /// A UDP destination cannot be reached.
    #[error("cannot send UDP to {address}: {source}")]
    Udp {
        /// `host:port`.
        address: String,
        /// Why.
        source: std::io::Error,
    },
    /// Nothing tracked is near the truth given.
    #[error("no tracked pose is near the truth (the truth of another video?)")]
    NothingNearTruth,
}

/// What ended a recording.
#[derive(Debug, Clone, PartialEq)]
pub enum RecordEnd<T> {
    /// No camera delivers frames any more (their inputs ended or failed).
    CamerasEnded,
    /// The stop flag was set (Ctrl-C).
    Stopped,
    /// A camera dropped out ([`OnDroppedCamera::EndRecording`]).
    CameraDropped {
        /// Its name.
        camera: String,
        /// Why.
        reason: String,
    },
    /// The caller's checks ended it.
    Ended(T),
}

/// The caller's part of each turn of the loop: what else goes into the run
/// and when the run is over. `()` has none.
pub trait RecordChecks {
    /// Why the caller ends a recording.
    type End;
    /// The caller's errors (a recording error among them).
    type Error: From<RecordError>;

    /// Before waiting for the next frame: `Some` ends the recording (a
    /// time limit).
    fn before_frame(&mut self) -> Option<Self::End> {
        None
    }

    /// After a frame was recorded: other streams into the run file through
    /// `recorder`, and `Some` to end the recording.
    fn after_frame(
        &mut self,
        frame: &FrameOutput,
        recorder: &mut Recorder,
    ) -> Result<Option<Self::End>, Self::Error>;
}

impl RecordChecks for () {
    type End = std::convert::Infallible;
    type Error = RecordError;

    fn after_frame(
        &mut self,
        _frame: &FrameOutput,
        _recorder: &mut Recorder,
    ) -> Result<Option<Self::End>, RecordError> {
        Ok(None)
    }
}

/// The per-camera files while they are written.
struct OpenCameraFiles {
    names: Vec<String>,
    image_only: Vec<(PathBuf, BufWriter<File>)>,
    annotator: Option<(PathBuf, Annotator)>,
}

impl OpenCameraFiles {
    fn create(files: CameraFiles) -> Result<Self, RecordError> {
        let names: Vec<String> = files.cameras.iter().map(|c| c.0.clone()).collect();
        let annotator = match files.annotate {
            Some(dir) => {
                let a = Annotator::create(&dir, &files.cameras, files.frame_rate_hz).map_err(
                    |source| RecordError::Create {
                        path: dir.clone(),
                        source,
                    },
                )?;
                Some((dir, a))
            }
            None => None,
        };
        let mut image_only = Vec::new();
        if let Some(dir) = &files.image_only {
            std::fs::create_dir_all(dir).map_err(|source| RecordError::Create {
                path: dir.clone(),
                source,
            })?;
            for name in &names {
                let path = dir.join(format!("{name}.csv"));
                let created = File::create(&path).and_then(|f| {
                    let mut f = BufWriter::new(f);
                    writeln!(f, "{IMAGE_ONLY_HEADER}")?;
                    Ok(f)
                });
                let f = created.map_err(|source| RecordError::Create {
                    path: path.clone(),
                    source,
                })?;
                image_only.push((path, f));
            }
        }
        Ok(OpenCameraFiles {
            names,
            image_only,
            annotator,
        })
    }

    fn write(&mut self, frame: &FrameOutput) -> Result<(), RecordError> {
        for (k, (path, f)) in self.image_only.iter_mut().enumerate() {
            f.write_all(image_only_rows(frame, k, &self.names[k]).as_bytes())
                .map_err(|source| RecordError::Write {
                    path: path.clone(),
                    source,
                })?;
        }
        if let Some((dir, a)) = self.annotator.as_mut() {
            a.write(frame).map_err(|source| RecordError::Write {
                path: dir.clone(),
                source,
            })?;
        }
        Ok(())
    }

    fn finish(self) -> Result<Vec<PathBuf>, RecordError> {
        let mut files = Vec::new();
        if let Some((dir, a)) = self.annotator {
            files.extend(
                a.finish()
                    .map_err(|source| RecordError::Write { path: dir, source })?,
            );
        }
        for (path, mut f) in self.image_only {
            f.flush().map_err(|source| RecordError::Write {
                path: path.clone(),
                source,
            })?;
            files.push(path);
        }
        Ok(files)
    }
}

/// The loop's statistics.
#[derive(Debug, Default)]
struct Statistics {
    frames: u64,
    cameras: usize,
    robots: BTreeSet<u32>,
    samples: BTreeMap<Stream, usize>,
    decode: Duration,
    detect: Duration,
    camera_frames: u32,
    latency_sum_ms: f64,
    latency_max_ms: f64,
    live_frames: u64,
    dropped: Vec<DroppedCamera>,
    missed: Vec<MissedFrame>,
    last_t: f64,
}

impl Statistics {
    fn per_camera_frame_ms(&self, d: Duration) -> f64 {
        if self.camera_frames > 0 {
            d.as_secs_f64() * 1e3 / self.camera_frames as f64
        } else {
            0.0
        }
    }
}

/// A recording under way: frames in, run file and live outputs out.
pub struct Recorder {
    started: Instant,
    writer: Option<(PathBuf, RunWriter<BufWriter<File>>)>,
    robots: Option<Vec<u32>>,
    clock: PoseClock,
    on_dropped_camera: OnDroppedCamera,
    flush_interval: Duration,
    last_flush: Instant,
    nmea: Option<NmeaServer>,
    udp: Vec<UdpSender>,
    camera_files: OpenCameraFiles,
    truth: Option<Vec<TruePose>>,
    keep_paths: bool,
    paths: BTreeMap<u32, Vec<(f64, f64, f64)>>,
    stats: Statistics,
    observer: Option<Arc<dyn FrameObserver>>,
}

impl Recorder {
    /// Opens the outputs of `config`: the sockets first and the run file
    /// last, so that a recording that cannot start leaves no run behind.
    pub fn start(
        config: RecordConfig,
        events: &mut dyn FnMut(RecordEvent),
    ) -> Result<Self, RecordError> {
        let started = Instant::now();
        let mut udp = Vec::new();
        for address in &config.udp {
            udp.push(
                UdpSender::connect(address.as_str()).map_err(|source| RecordError::Udp {
                    address: address.clone(),
                    source,
                })?,
            );
        }
        let mut nmea = match config.nmea {
            Some(out) => {
                let server =
                    NmeaServer::bind(out.address).map_err(|source| RecordError::Listen {
                        address: out.address,
                        source,
                    })?;
                events(RecordEvent::NmeaListening {
                    port: server.port(),
                });
                if let Some(wait) = out.wait_for_client {
                    if !server.wait_for_client(wait) {
                        events(RecordEvent::NoNmeaClient {
                            waited_s: wait.as_secs_f64(),
                        });
                    }
                }
                Some(server)
            }
            None => None,
        };
        let cameras = config.camera_files.cameras.len();
        let camera_files = OpenCameraFiles::create(config.camera_files)?;
        let writer = match config.run_file {
            Some(mut run) => {
                if let PoseClock::FrameTime = config.clock {
                    run.metadata.start_time = chrono::Utc::now();
                }
                let options = WriterOptions {
                    flush_interval: config.flush_interval,
                    ..WriterOptions::default()
                };
                let writer = RunWriter::create_with(&run.path, run.metadata, options)?;
                Some((run.path, writer))
            }
            None => None,
        };
        // Clients hear of the run only once everything it writes exists.
        if let Some(server) = &mut nmea {
            server.start_run();
        }
        Ok(Recorder {
            started,
            writer,
            robots: config.robots,
            clock: config.clock,
            on_dropped_camera: config.on_dropped_camera,
            flush_interval: config.flush_interval,
            last_flush: Instant::now(),
            nmea,
            udp,
            camera_files,
            keep_paths: config.keep_paths || config.truth.is_some(),
            truth: config.truth,
            paths: BTreeMap::new(),
            stats: Statistics {
                cameras,
                ..Statistics::default()
            },
            observer: config.observer,
        })
    }

    /// Records frames until none comes, `stop` is set, a camera drops out
    /// ([`OnDroppedCamera::EndRecording`]) or `checks` end it; the run file
    /// is flushed every `flush_interval` meanwhile.
    pub fn run<C: RecordChecks + ?Sized>(
        &mut self,
        frames: &mut dyn FnMut() -> Option<FrameOutput>,
        stop: &AtomicBool,
        checks: &mut C,
        events: &mut dyn FnMut(RecordEvent),
    ) -> Result<RecordEnd<C::End>, C::Error> {
        loop {
            if stop.load(Ordering::Relaxed) {
                return Ok(RecordEnd::Stopped);
            }
            if let Some(end) = checks.before_frame() {
                return Ok(RecordEnd::Ended(end));
            }
            let Some(frame) = frames() else {
                return Ok(RecordEnd::CamerasEnded);
            };
            if let Some((camera, reason)) = self.record(&frame, events)? {
                return Ok(RecordEnd::CameraDropped { camera, reason });
            }
            if let Some(end) = checks.after_frame(&frame, self)? {
                return Ok(RecordEnd::Ended(end));
            }
            self.flush_if_due(events)?;
        }
    }

    /// Records one frame: live outputs, poses, per-camera files. Returns
    /// the camera that ended the recording by dropping out, if one did
    /// (the frame is then not recorded).
    pub fn record(
        &mut self,
        frame: &FrameOutput,
        events: &mut dyn FnMut(RecordEvent),
    ) -> Result<Option<(String, String)>, RecordError> {
        let t = match self.clock {
            PoseClock::FrameTime => frame.t,
            PoseClock::ArrivalSince(origin) => frame
                .arrived
                .saturating_duration_since(origin)
                .as_secs_f64(),
        };
        let stats = &mut self.stats;
        stats.frames += 1;
        stats.last_t = t;
        stats.cameras = stats.cameras.max(frame.cameras.len());
        for (camera, reason) in &frame.dropped {
            events(RecordEvent::CameraDropped {
                camera: camera.clone(),
                reason: reason.clone(),
                frame: frame.frame,
            });
            stats.dropped.push(DroppedCamera {
                camera: camera.clone(),
                reason: reason.clone(),
                frame: frame.frame,
            });
        }
        for camera in &frame.missed {
            events(RecordEvent::FrameMissed {
                camera: camera.clone(),
                frame: frame.frame,
            });
            stats.missed.push(MissedFrame {
                camera: camera.clone(),
                frame: frame.frame,
            });
        }
        if self.on_dropped_camera == OnDroppedCamera::EndRecording {
            if let Some(first) = frame.dropped.first() {
                return Ok(Some(first.clone()));
            }
        }
        if self.nmea.is_some() || !self.udp.is_empty() {
            if let Some(server) = &self.nmea {
                server.broadcast(&nmea_frame(frame));
            }
            if !self.udp.is_empty() {
                let datagram = udp_datagram(frame);
                for sender in &self.udp {
                    // A lost datagram is replaced by the next frame's.
                    let _ = sender.send(&datagram);
                }
            }
            let ms = frame.arrived.elapsed().as_secs_f64() * 1e3;
            stats.latency_sum_ms += ms;
            stats.latency_max_ms = stats.latency_max_ms.max(ms);
            stats.live_frames += 1;
        }
        for c in &frame.cameras {
            // A camera without a frame this time decoded nothing.
            if !c.decode.is_zero() {
                stats.decode += c.decode;
                stats.detect += c.detect;
                stats.camera_frames += 1;
            }
        }
        for r in &frame.robots {
            stats.robots.insert(r.robot);
            if self.keep_paths {
                self.paths.entry(r.robot).or_default().push((t, r.x, r.y));
            }
            if let Some((_, writer)) = self.writer.as_mut() {
                writer.write_pose(&r.pose(t))?;
                *stats.samples.entry(Stream::Poses).or_default() += 1;
            }
        }
        self.camera_files.write(frame)?;
        if let Some(observer) = &self.observer {
            observer.frame_recorded(frame, t);
        }
        events(RecordEvent::Frame { frame: frame.frame });
        Ok(None)
    }

    /// Hands everything written so far to the operating system if the
    /// flush interval has passed since the last time.
    pub fn flush_if_due(&mut self, events: &mut dyn FnMut(RecordEvent)) -> Result<(), RecordError> {
        if self.last_flush.elapsed() < self.flush_interval {
            return Ok(());
        }
        self.last_flush = Instant::now();
        let Some((_, writer)) = self.writer.as_mut() else {
            return Ok(());
        };
        writer.flush()?;
        let t = match self.clock {
            PoseClock::FrameTime => self.stats.last_t,
            PoseClock::ArrivalSince(origin) => self
                .last_flush
                .saturating_duration_since(origin)
                .as_secs_f64(),
        };
        events(RecordEvent::Flushed {
            t,
            poses: self.samples().get(&Stream::Poses).copied().unwrap_or(0),
        });
        Ok(())
    }

    /// Writes a pose that is not the cameras' (a robot's odometry) into
    /// the run file; the tracked paths stay the cameras'.
    pub fn write_pose(&mut self, pose: &Pose) -> Result<(), RecordError> {
        self.write(Stream::Poses, |w| w.write_pose(pose))
    }

    /// Records the robots' fresh-air baselines in the run file's metadata
    /// at once (see [`RunWriter::set_odor_baselines`]).
    pub fn set_odor_baselines(&mut self, baselines: Vec<OdorBaseline>) -> Result<(), RecordError> {
        if let Some((_, writer)) = self.writer.as_mut() {
            writer.set_odor_baselines(baselines)?;
        }
        Ok(())
    }

    /// Writes an odor reading into the run file (none without one).
    pub fn write_odor(&mut self, reading: &OdorReading) -> Result<(), RecordError> {
        self.write(Stream::Odor, |w| w.write_odor(reading))
    }

    /// Writes a wind reading into the run file.
    pub fn write_wind(&mut self, reading: &WindReading) -> Result<(), RecordError> {
        self.write(Stream::Wind, |w| w.write_wind(reading))
    }

    /// Writes a behaviour change into the run file.
    pub fn write_behaviour(&mut self, change: &BehaviourChange) -> Result<(), RecordError> {
        self.write(Stream::Behaviour, |w| w.write_behaviour(change))
    }

    /// Writes a device's sentence into the run file.
    pub fn write_device_event(&mut self, event: &DeviceEvent) -> Result<(), RecordError> {
        self.write(Stream::DeviceEvents, |w| w.write_device_event(event))
    }

    fn write(
        &mut self,
        stream: Stream,
        write: impl FnOnce(&mut RunWriter<BufWriter<File>>) -> Result<(), RunWriteError>,
    ) -> Result<(), RecordError> {
        if let Some((_, writer)) = self.writer.as_mut() {
            write(writer)?;
            *self.stats.samples.entry(stream).or_default() += 1;
        }
        Ok(())
    }

    /// Samples written per stream so far (those written at all).
    pub fn samples(&self) -> &BTreeMap<Stream, usize> {
        &self.stats.samples
    }

    /// Each robot's path (t, x, y) so far (with `keep_paths` or a truth).
    pub fn paths(&self) -> &BTreeMap<u32, Vec<(f64, f64, f64)>> {
        &self.paths
    }

    /// The last recorded frame's time on the recording's clock (0 before any).
    pub fn last_t(&self) -> f64 {
        self.stats.last_t
    }

    /// Ends the recording: the run file's outcome and duration written, the
    /// per-camera files closed, the tracked poses compared with the truth.
    pub fn finish(self, outcome: Outcome, duration_s: f64) -> Result<RecordSummary, RecordError> {
        let Recorder {
            started,
            writer,
            robots,
            camera_files,
            truth,
            paths,
            stats,
            ..
        } = self;
        let mut files = Vec::new();
        let mut run_file = None;
        if let Some((path, mut writer)) = writer {
            writer.set_robots(robots.unwrap_or_else(|| stats.robots.iter().copied().collect()));
            writer.finish(outcome, duration_s)?;
            files.push(path.clone());
            run_file = Some(path);
        }
        files.extend(camera_files.finish()?);
        let accuracy = match &truth {
            Some(truth) => {
                let tracked: Vec<(f64, f64, f64)> = paths.values().flatten().copied().collect();
                Some(
                    tracking_accuracy(&tracked, truth, TRUTH_GATE_M)
                        .ok_or(RecordError::NothingNearTruth)?,
                )
            }
            None => None,
        };
        let seconds = started.elapsed().as_secs_f64();
        Ok(RecordSummary {
            run_file,
            frames: stats.frames,
            cameras: stats.cameras,
            robots: stats.robots.iter().copied().collect(),
            poses: stats.samples.get(&Stream::Poses).copied().unwrap_or(0),
            seconds,
            frames_per_second: stats.frames as f64 / seconds.max(1e-9),
            detect_ms_per_frame: stats.per_camera_frame_ms(stats.detect),
            decode_ms_per_frame: stats.per_camera_frame_ms(stats.decode),
            live_latency: (stats.live_frames > 0).then(|| LiveLatency {
                mean_ms: stats.latency_sum_ms / stats.live_frames as f64,
                max_ms: stats.latency_max_ms,
            }),
            dropped_cameras: stats.dropped,
            missed_frames: stats.missed,
            accuracy,
            files,
            samples: stats.samples,
        })
    }
}

/// Records `session`'s frames to the end of its inputs (or until `stop`):
/// what `plumelab track` does. The tracker knows no outcome, so the run is
/// marked aborted, with why.
pub fn record_tracking(
    session: &mut Tracker,
    config: RecordConfig,
    stop: &AtomicBool,
    events: &mut dyn FnMut(RecordEvent),
) -> Result<RecordSummary, RecordError> {
    let mut recorder = Recorder::start(config, events)?;
    let end = recorder.run(&mut || session.next_frame(), stop, &mut (), events)?;
    let reason = match end {
        RecordEnd::Stopped => "tracked camera recording, stopped by the operator (Ctrl-C)",
        _ => "tracked camera recording (no outcome known to the tracker)",
    };
    let duration_s = recorder.last_t();
    recorder.finish(
        Outcome {
            kind: OutcomeKind::Aborted,
            reason: reason.into(),
            time_s: None,
        },
        duration_s,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::camera_frame::CameraFrame;
    use crate::identity::TrackedRobot;
    use crate::merge::Detection;
    use crate::world::Particle;

    /// Frame `n` of two cameras with robot 7 seen by the first; `dropped`
    /// cameras dropped in it.
    fn frame(n: u64, dropped: &[&str]) -> FrameOutput {
        let particle = Particle {
            camera: 0,
            x: 1.0 + 0.01 * n as f64,
            y: 2.0,
            heading: 0.0,
            image: (100.0, 200.0),
            image_angle: 0.0,
            sd_m: 0.02,
            area: 20,
            compactness: 0.9,
        };
        let seen = CameraFrame {
            particles: vec![particle],
            decode: Duration::from_millis(4),
            detect: Duration::from_millis(2),
            ..CameraFrame::default()
        };
        FrameOutput {
            frame: n,
            t: n as f64 / 10.0,
            cameras: vec![seen, CameraFrame::default()],
            detections: vec![Detection {
                x: particle.x,
                y: particle.y,
                heading: 0.0,
                sd_m: 0.02,
                particles: vec![0],
            }],
            robots: vec![TrackedRobot {
                robot: 7,
                x: particle.x,
                y: particle.y,
                heading: 0.0,
                detection: 0,
            }],
            dropped: dropped
                .iter()
                .map(|c| (c.to_string(), "its input ended".to_string()))
                .collect(),
            missed: vec![],
            arrived: Instant::now(),
        }
    }

    fn frames(list: Vec<FrameOutput>) -> impl FnMut() -> Option<FrameOutput> {
        let mut list = list.into_iter();
        move || list.next()
    }

    /// A new run file `NAME.mcap` in `dir`.
    fn run_file(dir: &std::path::Path, name: &str) -> NewRunFile {
        NewRunFile {
            path: dir.join(format!("{name}.mcap")),
            metadata: metadata(),
        }
    }

    fn read_back(path: &std::path::Path) -> datasets::Run {
        datasets::runlog::read_run(path, datasets::runlog::ReadMode::Strict)
            .unwrap()
            .run
    }

    fn metadata() -> RunMetadata {
        RunMetadata {
            run_id: "recorded".into(),
            campaign: "test".into(),
            configuration: "test".into(),
            algorithm: "none".into(),
            parameters: Default::default(),
            arena: datasets::Arena::THESIS,
            source: datasets::Source {
                x: 1.0,
                y: 2.0,
                radius_m: 0.12,
            },
            wind: datasets::Wind {
                speed_m_s: 1.0,
                direction_rad: 0.0,
            },
            robots: vec![],
            start_time: chrono::DateTime::UNIX_EPOCH,
            duration_s: 0.0,
            outcome: Outcome::unfinished(),
            provenance: Default::default(),
            notes: String::new(),
            odor_baselines: Vec::new(),
            obstacles: Vec::new(),
            source_motion: None,
        }
    }

    #[test]
    fn a_dropped_camera_is_kept_on_or_ends_the_recording_before_its_frame() {
        let dir = tempfile::tempdir().unwrap();
        let list = || {
            vec![
                frame(0, &[]),
                frame(1, &[]),
                frame(2, &["cam2"]),
                frame(3, &[]),
            ]
        };
        let stop = AtomicBool::new(false);
        let mut seen = Vec::new();

        // Kept on: every frame recorded, the camera listed once.
        let config = RecordConfig {
            run_file: Some(run_file(dir.path(), "kept")),
            ..RecordConfig::default()
        };
        let mut recorder = Recorder::start(config, &mut |_| {}).unwrap();
        let end = recorder
            .run(&mut frames(list()), &stop, &mut (), &mut |e| seen.push(e))
            .unwrap();
        assert_eq!(end, RecordEnd::CamerasEnded);
        let summary = recorder.finish(Outcome::unfinished(), 0.3).unwrap();
        assert_eq!((summary.frames, summary.poses), (4, 4));
        assert_eq!(
            summary.dropped_cameras,
            [DroppedCamera {
                camera: "cam2".into(),
                reason: "its input ended".into(),
                frame: 2
            }]
        );
        assert!(seen
            .iter()
            .any(|e| matches!(e, RecordEvent::CameraDropped { frame: 2, .. })));
        let run = read_back(&dir.path().join("kept.mcap"));
        assert_eq!(run.poses.len(), 4);
        assert_eq!(run.metadata.robots, [7]);
        assert!((run.poses[3].t - 0.3).abs() < 1e-9);

        // Ended: the frame it dropped at is counted, not recorded.
        let config = RecordConfig {
            run_file: Some(run_file(dir.path(), "ended")),
            on_dropped_camera: OnDroppedCamera::EndRecording,
            robots: Some(vec![7, 9]),
            ..RecordConfig::default()
        };
        let mut recorder = Recorder::start(config, &mut |_| {}).unwrap();
        let end = recorder
            .run(&mut frames(list()), &stop, &mut (), &mut |_| {})
            .unwrap();
        assert_eq!(
            end,
            RecordEnd::CameraDropped {
                camera: "cam2".into(),
                reason: "its input ended".into()
            }
        );
        let summary = recorder.finish(Outcome::unfinished(), 0.2).unwrap();
        assert_eq!((summary.frames, summary.poses), (3, 2));
        let run = read_back(&dir.path().join("ended.mcap"));
        assert_eq!(run.poses.len(), 2);
        assert_eq!(run.metadata.robots, [7, 9]);
    }

    #[test]
    fn statistics_count_only_cameras_that_delivered_and_live_outputs_are_timed() {
        let receiver = std::net::UdpSocket::bind("127.0.0.1:0").unwrap();
        let config = RecordConfig {
            udp: vec![receiver.local_addr().unwrap().to_string()],
            keep_paths: true,
            ..RecordConfig::default()
        };
        let mut recorder = Recorder::start(config, &mut |_| {}).unwrap();
        let stop = AtomicBool::new(false);
        recorder
            .run(
                &mut frames(vec![frame(0, &[]), frame(1, &[])]),
                &stop,
                &mut (),
                &mut |_| {},
            )
            .unwrap();
        assert_eq!(recorder.paths()[&7].len(), 2);
        assert!((recorder.last_t() - 0.1).abs() < 1e-12);
        let summary = recorder.finish(Outcome::unfinished(), 0.1).unwrap();
        // Two frames of one camera each: 4 ms decoding, 2 ms detection per
        // camera frame (the second camera had none).
        assert!((summary.decode_ms_per_frame - 4.0).abs() < 1e-9);
        assert!((summary.detect_ms_per_frame - 2.0).abs() < 1e-9);
        assert_eq!((summary.cameras, summary.robots.as_slice()), (2, &[7][..]));
        assert_eq!(summary.poses, 0, "no run file, no poses written");
        let latency = summary.live_latency.expect("timed");
        assert!(latency.max_ms >= latency.mean_ms);
        // The datagrams are the protocol's, frame by frame.
        let mut buf = [0u8; 512];
        for n in 0..2 {
            let len = receiver.recv(&mut buf).unwrap();
            assert_eq!(
                std::str::from_utf8(&buf[..len]).unwrap(),
                udp_datagram(&frame(n, &[]))
            );
        }
    }

    #[test]
    fn an_observer_sees_each_recorded_frame_at_its_time_but_not_one_that_ended_the_recording() {
        #[derive(Debug, Default)]
        struct Seen(std::sync::Mutex<Vec<(u64, f64, usize)>>);
        impl FrameObserver for Seen {
            fn frame_recorded(&self, frame: &FrameOutput, t: f64) {
                self.0
                    .lock()
                    .unwrap()
                    .push((frame.frame, t, frame.robots.len()));
            }
        }
        let seen = Arc::new(Seen::default());
        let config = RecordConfig {
            on_dropped_camera: OnDroppedCamera::EndRecording,
            observer: Some(seen.clone()),
            ..RecordConfig::default()
        };
        let mut recorder = Recorder::start(config, &mut |_| {}).unwrap();
        let list = vec![frame(0, &[]), frame(1, &[]), frame(2, &["cam2"])];
        recorder
            .run(
                &mut frames(list),
                &AtomicBool::new(false),
                &mut (),
                &mut |_| {},
            )
            .unwrap();
        assert_eq!(*seen.0.lock().unwrap(), [(0, 0.0, 1), (1, 0.1, 1)]);
    }

    #[test]
    fn a_stop_flag_ends_before_the_next_frame_and_checks_end_after_one() {
        struct AfterTwo(u32);
        impl RecordChecks for AfterTwo {
            type End = &'static str;
            type Error = RecordError;
            fn after_frame(
                &mut self,
                _frame: &FrameOutput,
                recorder: &mut Recorder,
            ) -> Result<Option<&'static str>, RecordError> {
                self.0 += 1;
                recorder.write_odor(&OdorReading {
                    t: 0.0,
                    robot: 7,
                    value: 1.0,
                })?;
                Ok((self.0 == 2).then_some("enough"))
            }
        }
        let dir = tempfile::tempdir().unwrap();
        let config = RecordConfig {
            run_file: Some(run_file(dir.path(), "run")),
            ..RecordConfig::default()
        };
        let mut recorder = Recorder::start(config, &mut |_| {}).unwrap();
        let list = (0..5).map(|n| frame(n, &[])).collect();
        let end = recorder
            .run(
                &mut frames(list),
                &AtomicBool::new(false),
                &mut AfterTwo(0),
                &mut |_| {},
            )
            .unwrap();
        assert_eq!(end, RecordEnd::Ended("enough"));
        assert_eq!(recorder.samples()[&Stream::Odor], 2);
        let end = recorder
            .run(
                &mut frames(vec![frame(5, &[])]),
                &AtomicBool::new(true),
                &mut (),
                &mut |_| {},
            )
            .unwrap();
        assert_eq!(end, RecordEnd::Stopped);
        let summary = recorder.finish(Outcome::unfinished(), 0.1).unwrap();
        assert_eq!(summary.frames, 2);
    }
}
