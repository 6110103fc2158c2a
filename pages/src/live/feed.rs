//! What a run tells its live page: the scene once, then frames, readings
//! and the devices' states as they come; kept as the page's state (for a
//! page opened late) and published as server-sent events.

use std::collections::{BTreeMap, VecDeque};
use std::sync::Mutex;
use std::time::{Duration, Instant};

use datasets::{Arena, Obstacle, OdorReading, RunMetadata, Source, WindReading};
use serde::Serialize;
use tracker::{FrameObserver, FrameOutput};

use super::thumbnail::{ThumbnailJob, Thumbnails};
use crate::EventChannel;

/// Points of a robot's trail kept (a minute at 10 Hz).
const TRAIL_POINTS: usize = 600;
/// Readings of a robot's trace kept.
const TRACE_POINTS: usize = 600;
/// The frame rate is counted over this many of the latest frames.
const RATE_FRAMES: usize = 20;
/// A camera's thumbnail at most this often: a few per second.
const THUMBNAIL_INTERVAL: Duration = Duration::from_millis(250);

/// A camera as the page shows it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LiveCamera {
    /// Its name.
    pub name: String,
    /// Its image size, pixels; `None`: unknown, no thumbnail.
    pub size: Option<(u32, u32)>,
}

/// What the page draws under the robots.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LiveScene {
    /// The run's name.
    pub title: String,
    /// The arena's floor.
    pub arena: Arena,
    /// The odor source.
    pub source: Option<Source>,
    /// The obstacles on the floor.
    pub obstacles: Vec<Obstacle>,
    /// The cameras, in the session's order.
    pub cameras: Vec<LiveCamera>,
}

impl Default for LiveScene {
    fn default() -> Self {
        LiveScene {
            title: String::new(),
            arena: Arena::LAB,
            source: None,
            obstacles: Vec::new(),
            cameras: Vec::new(),
        }
    }
}

impl LiveScene {
    /// The scene of a run described by `metadata`, seen by `cameras`.
    pub fn of_run(metadata: &RunMetadata, cameras: Vec<LiveCamera>) -> Self {
        LiveScene {
            title: metadata.run_id.clone(),
            arena: metadata.arena,
            source: Some(metadata.source),
            obstacles: metadata.obstacles.clone(),
            cameras,
        }
    }
}

/// The pump as last read.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LivePump {
    /// Whether it turns.
    pub running: bool,
    /// Its speed, percent of full speed.
    pub speed_percent: f64,
    /// The flow it was set to, l/min (`None` while stopped).
    pub flow_l_min: Option<f64>,
}

/// The trigger box as last read.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct LiveTrigger {
    /// Whether it sends pulses.
    pub enabled: bool,
    /// Time between pulses, ms.
    pub interval_ms: u32,
    /// Pulses since its last enable.
    pub pulses: u64,
}

/// The devices' states in an experiment run (`None`: not read yet).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct DeviceStates {
    /// The pump.
    pub pump: Option<LivePump>,
    /// The trigger box.
    pub trigger: Option<LiveTrigger>,
}

/// A tracked robot in a frame.
#[derive(Debug, Clone, Serialize)]
struct RobotView {
    id: u32,
    x: f64,
    y: f64,
    heading: f64,
}

/// A camera that dropped out.
#[derive(Debug, Clone, Serialize)]
struct DroppedView {
    camera: String,
    reason: String,
    frame: u64,
}

/// The latest frame, as the page's header and arena show it.
#[derive(Debug, Clone, Serialize)]
struct FrameView {
    frame: u64,
    /// Seconds on the recording's clock.
    t: f64,
    /// Frames per second over the latest frames.
    frames_per_second: f64,
    /// From the frame's arrival to the page's hearing of it, ms.
    latency_ms: f64,
    robots: Vec<RobotView>,
    /// Per camera: LED pairs it saw in this frame.
    pairs: Vec<usize>,
    /// Cameras without a frame of this pulse.
    missed: Vec<String>,
    /// Every camera dropped so far.
    dropped: Vec<DroppedView>,
}

/// Everything a page opened now needs.
#[derive(Debug, Serialize)]
struct LiveState {
    scene: LiveScene,
    status: String,
    /// The run is over: nothing more will come.
    ended: bool,
    frame: Option<FrameView>,
    trails: BTreeMap<u32, VecDeque<[f64; 2]>>,
    odor: BTreeMap<u32, VecDeque<[f64; 2]>>,
    wind: BTreeMap<u32, VecDeque<[f64; 3]>>,
    devices: Option<DeviceStates>,
    #[serde(skip)]
    dropped: Vec<DroppedView>,
    #[serde(skip)]
    arrivals: VecDeque<Instant>,
    #[serde(skip)]
    last_thumbnail: Vec<Option<Instant>>,
}

/// What a run tells its live page; see [`super::LivePage::feed`].
pub struct LiveFeed {
    channel: EventChannel,
    state: Mutex<LiveState>,
    thumbnails: Thumbnails,
}

impl std::fmt::Debug for LiveFeed {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LiveFeed")
            .field("listeners", &self.channel.listeners())
            .finish_non_exhaustive()
    }
}

fn push_bounded<T>(trace: &mut VecDeque<T>, point: T, limit: usize) {
    trace.push_back(point);
    while trace.len() > limit {
        trace.pop_front();
    }
}

impl LiveFeed {
    /// A feed of `scene` with nothing seen yet.
    pub(super) fn new(scene: LiveScene) -> Self {
        let channel = EventChannel::new();
        LiveFeed {
            thumbnails: Thumbnails::start(channel.clone()),
            channel,
            state: Mutex::new(LiveState {
                scene,
                status: String::new(),
                ended: false,
                frame: None,
                trails: BTreeMap::new(),
                odor: BTreeMap::new(),
                wind: BTreeMap::new(),
                devices: None,
                dropped: Vec::new(),
                arrivals: VecDeque::new(),
                last_thumbnail: Vec::new(),
            }),
        }
    }

    fn state(&self) -> std::sync::MutexGuard<'_, LiveState> {
        // A panic elsewhere leaves the state as it was: still worth showing.
        self.state.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// The run's arena, source, obstacles and cameras (once known).
    pub fn set_scene(&self, scene: LiveScene) {
        self.channel.publish("scene", &scene);
        self.state().scene = scene;
    }

    /// A line of what the run is doing ("fresh-air baseline", "finished").
    pub fn status(&self, text: &str) {
        self.channel.publish("status", &text);
        self.state().status = text.to_string();
    }

    /// The run is over (`text` says how): pages stop listening, the
    /// state stays served.
    pub fn ended(&self, text: &str) {
        self.channel.publish("ended", &text);
        let mut state = self.state();
        state.status = text.to_string();
        state.ended = true;
    }

    /// A robot's odor reading, onto its trace.
    pub fn odor(&self, reading: &OdorReading) {
        let point = [reading.t, reading.value];
        self.channel.publish("odor", &(reading.robot, point));
        let mut state = self.state();
        push_bounded(
            state.odor.entry(reading.robot).or_default(),
            point,
            TRACE_POINTS,
        );
    }

    /// A robot's wind reading (angle, confidence), onto its trace.
    pub fn wind(&self, reading: &WindReading) {
        let point = [reading.t, reading.angle, reading.confidence];
        self.channel.publish("wind", &(reading.robot, point));
        let mut state = self.state();
        push_bounded(
            state.wind.entry(reading.robot).or_default(),
            point,
            TRACE_POINTS,
        );
    }

    /// The devices as last read.
    pub fn devices(&self, devices: DeviceStates) {
        self.channel.publish("devices", &devices);
        self.state().devices = Some(devices);
    }

    /// The page's state as JSON: what a page opened now draws first.
    pub(super) fn snapshot(&self) -> serde_json::Value {
        let state = self.state();
        let mut value = serde_json::to_value(&*state).unwrap_or_default();
        value["thumbnails"] = serde_json::to_value(self.thumbnails.views()).unwrap_or_default();
        value
    }

    /// The page's event stream from now on.
    pub(super) fn events(&self) -> axum::response::Response {
        axum::response::IntoResponse::into_response(self.channel.stream())
    }

    /// The latest JPEG thumbnail of camera `k`.
    pub(super) fn thumbnail(&self, k: usize) -> Option<Vec<u8>> {
        self.thumbnails.jpeg(k)
    }
}

impl FrameObserver for LiveFeed {
    fn frame_recorded(&self, frame: &FrameOutput, t: f64) {
        let now = Instant::now();
        let mut state = self.state();
        push_bounded(&mut state.arrivals, frame.arrived, RATE_FRAMES);
        let frames_per_second = match (state.arrivals.front(), state.arrivals.back()) {
            (Some(first), Some(last)) if state.arrivals.len() > 1 => {
                (state.arrivals.len() - 1) as f64
                    / last
                        .saturating_duration_since(*first)
                        .as_secs_f64()
                        .max(1e-9)
            }
            _ => 0.0,
        };
        for (camera, reason) in &frame.dropped {
            state.dropped.push(DroppedView {
                camera: camera.clone(),
                reason: reason.clone(),
                frame: frame.frame,
            });
        }
        for r in &frame.robots {
            push_bounded(
                state.trails.entry(r.robot).or_default(),
                [r.x, r.y],
                TRAIL_POINTS,
            );
        }
        let view = FrameView {
            frame: frame.frame,
            t,
            frames_per_second,
            latency_ms: now.saturating_duration_since(frame.arrived).as_secs_f64() * 1e3,
            robots: frame
                .robots
                .iter()
                .map(|r| RobotView {
                    id: r.robot,
                    x: r.x,
                    y: r.y,
                    heading: r.heading,
                })
                .collect(),
            pairs: frame.cameras.iter().map(|c| c.pairs.len()).collect(),
            missed: frame.missed.clone(),
            dropped: state.dropped.clone(),
        };
        self.channel.publish("frame", &view);
        state.frame = Some(view);

        let cameras = state.scene.cameras.clone();
        state.last_thumbnail.resize(cameras.len(), None);
        for (k, c) in frame.cameras.iter().enumerate() {
            let (
                Some(pixels),
                Some(LiveCamera {
                    size: Some(size), ..
                }),
            ) = (&c.image, cameras.get(k))
            else {
                continue;
            };
            if state.last_thumbnail[k]
                .is_some_and(|last| now.duration_since(last) < THUMBNAIL_INTERVAL)
            {
                continue;
            }
            let job = ThumbnailJob {
                camera: k,
                size: *size,
                pixels: pixels.clone(),
                pairs: c
                    .pairs
                    .iter()
                    .map(|p| [p.red.x, p.red.y, p.green.x, p.green.y])
                    .collect(),
            };
            // A busy encoder skips this one; the camera's next frame is tried.
            if self.thumbnails.offer(job) {
                state.last_thumbnail[k] = Some(now);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use tracker::{CameraFrame, Detection, TrackedRobot};

    fn frame(n: u64, x: f64) -> FrameOutput {
        FrameOutput {
            frame: n,
            t: n as f64 / 10.0,
            cameras: vec![CameraFrame::default()],
            detections: vec![Detection {
                x,
                y: 2.0,
                heading: 0.0,
                sd_m: 0.02,
                particles: vec![],
            }],
            robots: vec![TrackedRobot {
                robot: 7,
                x,
                y: 2.0,
                heading: 0.5,
                detection: 0,
            }],
            dropped: if n == 1 {
                vec![("cam2".into(), "its input ended".into())]
            } else {
                vec![]
            },
            missed: vec![],
            arrived: Instant::now(),
        }
    }

    #[test]
    fn a_page_opened_late_gets_the_trails_the_latest_frame_the_readings_and_the_devices() {
        let feed = LiveFeed::new(LiveScene::default());
        for n in 0..3 {
            feed.frame_recorded(&frame(n, 1.0 + 0.1 * n as f64), 0.1 * n as f64);
        }
        feed.odor(&OdorReading {
            t: 0.2,
            robot: 7,
            value: 412.0,
        });
        feed.devices(DeviceStates {
            pump: Some(LivePump {
                running: true,
                speed_percent: 40.0,
                flow_l_min: Some(0.8),
            }),
            trigger: None,
        });
        let state = feed.snapshot();
        assert_eq!(state["frame"]["frame"], 2);
        assert_eq!(state["frame"]["robots"][0]["id"], 7);
        let trail = state["trails"]["7"].as_array().unwrap();
        assert_eq!(trail.len(), 3);
        assert!((trail[2][0].as_f64().unwrap() - 1.2).abs() < 1e-12);
        // The camera dropped at frame 1 stays listed.
        assert_eq!(state["frame"]["dropped"][0]["camera"], "cam2");
        assert_eq!(state["frame"]["dropped"][0]["frame"], 1);
        assert_eq!(state["odor"]["7"][0][1], 412.0);
        assert_eq!(state["devices"]["pump"]["flow_l_min"], 0.8);
        assert_eq!(state["scene"]["arena"]["length_m"], Arena::LAB.length_m);
        // No camera of known size: no thumbnails.
        assert_eq!(state["thumbnails"].as_array().unwrap().len(), 0);
    }
}
