//! A running SwisTrack instance as one of the session's cameras: its TCP
//! server's NMEA stream read step by step (`datasets`'
//! [`NmeaStepReader`], both `$PARTICLE` layouts), each step one camera
//! frame of particles, merged with the video cameras' like any other
//! (`tracker/PROTOCOL.md`, "SwisTrack instances as inputs").
//!
//! The stream is read on a thread of its own, so that a step is taken the
//! moment it arrives (its arrival time is the one of the `arrival` rule)
//! and a stalled instance is noticed while the tracker waits for it: no
//! step within `stall_frames` frame periods, or the stream closed, and the
//! camera is dropped like a camera whose video ended.

use std::io::Read;
use std::net::{Shutdown, TcpStream, ToSocketAddrs};
use std::sync::mpsc::{self, Receiver, RecvTimeoutError};
use std::time::{Duration, Instant};

use calib::tsai::TsaiCamera;
use datasets::import::{NmeaLayout, NmeaParticle, NmeaStep, NmeaStepReader};
use lab::{SwisTrackFrames, SwisTrackInput, SwisTrackPositions, DEFAULT_STALL_FRAMES};

use crate::camera_frame::CameraFrame;
use crate::detect::{Blob, LedColour};
use crate::expected_accuracy::{CENTRE_SD_M, CORNER_SD_M};
use crate::pair::LedPair;
use crate::world::{particles_in_world, Particle};

/// The expected accuracy of a SwisTrack instance's world position,
/// metres: the instance says nothing of where in its image it saw the
/// robot, so midway between the image centre's and the corner's.
pub const SWISTRACK_WORLD_SD_M: f64 = (CENTRE_SD_M + CORNER_SD_M) / 2.0;

/// How long a connection to an instance may take before it is refused.
const CONNECT_TIMEOUT: Duration = Duration::from_secs(5);

/// A SwisTrack instance that cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum SwisTrackError {
    /// Nothing accepts a connection at the address (or it cannot be
    /// resolved).
    #[error("camera {camera}: cannot connect to the SwisTrack instance at {address}: {reason} (is SwisTrack running there, its TCP server on that port?)")]
    Connect {
        /// The camera.
        camera: String,
        /// Its `HOST:PORT`.
        address: String,
        /// What the network said.
        reason: String,
    },
    /// A session of frames in memory (a rehearsal's rendered frames) has
    /// no TCP streams.
    #[error("camera {camera}: a SwisTrack instance ({input}) gives its particles over TCP, and this session takes frames in memory only: leave the camera out of it")]
    NotInMemory {
        /// The camera.
        camera: String,
        /// Its input.
        input: String,
    },
}

/// What the reading thread passes on.
enum Arrival {
    /// A step, when it arrived, and the stream's layout.
    Step(NmeaStep, Instant, NmeaLayout),
    /// The stream ended or failed; why.
    Ended(String),
}

/// A connected SwisTrack instance.
pub(crate) struct SwisTrackCamera {
    address: String,
    input: SwisTrackInput,
    arrivals: Receiver<Arrival>,
    /// Shut down when the camera is dropped, which ends the reading thread.
    stream: TcpStream,
    stall: Duration,
    frame_rate_hz: f64,
    /// The arrival rule's origin: the tracker's first ask for a frame, when
    /// the other cameras' frame 0 is read too (not the connection, which
    /// comes before the session's start-up and any wait for clients).
    origin: Option<Instant>,
    /// The LEDs' image distance, pixels, for image positions.
    led_distance_px: f64,
    /// The pulse of the last step given.
    last_pulse: Option<u64>,
    steps: u64,
}

impl SwisTrackCamera {
    /// Connects camera `camera` to the instance at `address`
    /// (`HOST:PORT`); `led_distance_px` is the LEDs' image distance, for
    /// image positions.
    pub(crate) fn connect(
        camera: &str,
        address: &str,
        input: SwisTrackInput,
        frame_rate_hz: f64,
        led_distance_px: f64,
    ) -> Result<Self, SwisTrackError> {
        let refused = |reason: String| SwisTrackError::Connect {
            camera: camera.into(),
            address: address.into(),
            reason,
        };
        let addrs: Vec<_> = address
            .to_socket_addrs()
            .map_err(|e| refused(e.to_string()))?
            .collect();
        let mut last = "the name resolves to no address".to_string();
        let mut stream = None;
        for addr in &addrs {
            match TcpStream::connect_timeout(addr, CONNECT_TIMEOUT) {
                Ok(s) => {
                    stream = Some(s);
                    break;
                }
                Err(e) => last = e.to_string(),
            }
        }
        let stream = stream.ok_or_else(|| refused(last))?;
        let reading = stream.try_clone().map_err(|e| refused(e.to_string()))?;
        let (send, arrivals) = mpsc::channel();
        std::thread::Builder::new()
            .name(format!("swistrack {camera}"))
            .spawn(move || read_steps(reading, &send))
            .map_err(|e| refused(e.to_string()))?;
        let stall_frames = input.stall_frames.unwrap_or(DEFAULT_STALL_FRAMES);
        Ok(SwisTrackCamera {
            address: address.into(),
            input,
            arrivals,
            stream,
            stall: Duration::from_secs_f64(f64::from(stall_frames) / frame_rate_hz),
            frame_rate_hz,
            origin: None,
            led_distance_px,
            last_pulse: None,
            steps: 0,
        })
    }

    /// The next step as camera `k`'s frame, with its pulse; `Err` (why)
    /// when the stream stalled, closed or cannot be used.
    pub(crate) fn next_frame(
        &mut self,
        k: usize,
        camera: Option<&TsaiCamera>,
        marker_height_m: f64,
        floor: Option<(f64, f64)>,
    ) -> Result<(u64, CameraFrame), String> {
        let origin = *self.origin.get_or_insert_with(Instant::now);
        let deadline = Instant::now() + self.stall;
        loop {
            let wait = deadline.saturating_duration_since(Instant::now());
            let (step, arrived) = match self.arrivals.recv_timeout(wait) {
                Ok(Arrival::Step(step, arrived, layout)) => {
                    if layout == NmeaLayout::Old && self.input.positions == SwisTrackPositions::Image {
                        return Err("its SwisTrack stream is in the 4-field layout (id,x,y,alpha), which has no image positions: positions = \"image\" cannot be used, \"world\" can".into());
                    }
                    (step, arrived)
                }
                Ok(Arrival::Ended(why)) => return Err(why),
                Err(RecvTimeoutError::Timeout) => {
                    return Err(format!(
                        "its SwisTrack stream at {} stalled: no step in {} frame periods ({:.1} s) after {} steps",
                        self.address,
                        self.input.stall_frames.unwrap_or(DEFAULT_STALL_FRAMES),
                        self.stall.as_secs_f64(),
                        self.steps
                    ))
                }
                Err(RecvTimeoutError::Disconnected) => {
                    return Err(format!("its SwisTrack stream at {} ended", self.address))
                }
            };
            let pulse = match self.input.frames {
                SwisTrackFrames::Step => match step.frame {
                    Some(frame) => frame,
                    // A step without a frame number cannot be placed.
                    None => continue,
                },
                // Steps from before the session started belong to no frame.
                SwisTrackFrames::Arrival if arrived < origin => continue,
                SwisTrackFrames::Arrival => {
                    let period = arrived.saturating_duration_since(origin).as_secs_f64()
                        * self.frame_rate_hz;
                    let pulse = period.floor() as u64;
                    // Two steps in one period (jitter): the later one the
                    // next frame, so that frames stay in order.
                    self.last_pulse.map_or(pulse, |last| pulse.max(last + 1))
                }
            };
            self.last_pulse = Some(pulse);
            self.steps += 1;
            let started = Instant::now();
            let mut frame = self.camera_frame(k, camera, marker_height_m, &step.particles)?;
            if let Some((l, w)) = floor {
                let on_floor = |p: &Particle| (0.0..=l).contains(&p.x) && (0.0..=w).contains(&p.y);
                if frame.pairs.is_empty() {
                    frame.particles.retain(on_floor);
                } else {
                    let (pairs, particles) = frame
                        .pairs
                        .iter()
                        .zip(&frame.particles)
                        .filter(|(_, p)| on_floor(p))
                        .map(|(pair, p)| (*pair, *p))
                        .unzip();
                    (frame.pairs, frame.particles) = (pairs, particles);
                }
            }
            frame.detect = started.elapsed();
            return Ok((pulse, frame));
        }
    }

    /// A step's particles as camera `k`'s frame.
    fn camera_frame(
        &self,
        k: usize,
        camera: Option<&TsaiCamera>,
        marker_height_m: f64,
        particles: &[NmeaParticle],
    ) -> Result<CameraFrame, String> {
        let mut frame = CameraFrame::default();
        match self.input.positions {
            SwisTrackPositions::World => {
                let unit = self.input.world_unit_m.unwrap_or(1.0);
                frame.particles = particles
                    .iter()
                    .map(|p| Particle {
                        camera: k,
                        x: p.world.0 * unit,
                        y: p.world.1 * unit,
                        // The image angle (y down) of a camera whose image
                        // runs along the arena's +x and -y.
                        heading: -p.orientation,
                        image: p.image.unwrap_or((f64::NAN, f64::NAN)),
                        image_angle: p.orientation,
                        sd_m: SWISTRACK_WORLD_SD_M,
                        area: p.area.unwrap_or(0.0).max(0.0) as u32,
                        compactness: p.compactness.unwrap_or(1.0),
                    })
                    .collect();
            }
            SwisTrackPositions::Image => {
                let camera = camera.ok_or_else(|| {
                    "its SwisTrack particles' image positions need the camera's calibration, which was not found".to_string()
                })?;
                for p in particles {
                    let Some(pair) = self.led_pair(p) else {
                        continue;
                    };
                    frame.image_pairs.push(pair);
                    // Mapped one by one, so that a pair and its particle
                    // stay together.
                    if let Some(particle) =
                        particles_in_world(k, camera, marker_height_m, &[pair]).pop()
                    {
                        frame.pairs.push(pair);
                        frame.particles.push(particle);
                    }
                }
            }
        }
        Ok(frame)
    }

    /// A particle's image position and angle as the red and green LEDs
    /// they came from (the LEDs' distance apart along the angle), so that
    /// the camera model maps it as it maps the video cameras' pairs, the
    /// heading with it. `None`: its image values are not numbers.
    fn led_pair(&self, p: &NmeaParticle) -> Option<LedPair> {
        let (x, y) = p.image.filter(|(x, y)| x.is_finite() && y.is_finite())?;
        let (c, s) = (p.orientation.cos(), p.orientation.sin());
        let half = self.led_distance_px / 2.0;
        let led = |colour, sign: f64| Blob {
            colour,
            x: x + sign * half * c,
            y: y + sign * half * s,
            area: (p.area.unwrap_or(0.0).max(0.0) / 2.0) as u32,
            compactness: p.compactness.unwrap_or(1.0),
            intensity: 0.0,
        };
        Some(LedPair {
            red: led(LedColour::Red, -1.0),
            green: led(LedColour::Green, 1.0),
        })
    }
}

impl Drop for SwisTrackCamera {
    fn drop(&mut self) {
        // Ends the reading thread (its read returns) and tells the instance.
        let _ = self.stream.shutdown(Shutdown::Both);
    }
}

/// The reading thread: the stream's steps as they arrive, then why it
/// ended; returns when the stream ends or the camera is gone.
fn read_steps(mut stream: TcpStream, send: &mpsc::Sender<Arrival>) {
    let mut reader = NmeaStepReader::new(NmeaLayout::Auto);
    let mut buf = [0u8; 4096];
    let mut steps = 0u64;
    let why = loop {
        match stream.read(&mut buf) {
            Ok(0) => break format!("its SwisTrack stream closed after {steps} steps"),
            Ok(n) => {
                reader.push(&buf[..n]);
                while let Some(step) = reader.next_step() {
                    steps += 1;
                    let arrival = Arrival::Step(step, Instant::now(), reader.layout());
                    if send.send(arrival).is_err() {
                        return;
                    }
                }
            }
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
            Err(e) => break format!("its SwisTrack stream failed after {steps} steps: {e}"),
        }
    };
    let why = match reader.last_bad() {
        Some(bad) => format!(
            "{why} ({} sentences not read, the last: {bad})",
            reader.bad_sentences()
        ),
        None => why,
    };
    let _ = send.send(Arrival::Ended(why));
}
