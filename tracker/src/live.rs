//! What the tracker sends out: SwisTrack's NMEA stream over TCP, so that
//! SwisTrack-era clients keep working, the robots' positions over UDP (both
//! in `tracker/PROTOCOL.md`), and the image-only rows the rose pattern reads.

use std::io::Write;
use std::net::{Ipv4Addr, Shutdown, SocketAddr, TcpListener, TcpStream, ToSocketAddrs, UdpSocket};
use std::sync::{Arc, Mutex, MutexGuard, PoisonError};
use std::time::Duration;

use chrono::{DateTime, Local};

use crate::tracking::FrameOutput;
use crate::world::Particle;

/// A sentence without fields, as SwisTrack's core sends its step and
/// trigger markers.
fn marker(name: &str) -> String {
    nmea::Sentence::new(name, [""; 0]).encode()
}

/// SwisTrack's time stamp of `$START` and `$STOP`: wxWidgets' default
/// `wxDateTime::Format()`, C's `%c` of the local time (in the C locale).
fn swistrack_time(at: &DateTime<Local>) -> String {
    at.format("%a %b %e %H:%M:%S %Y").to_string()
}

/// What SwisTrack sends when a run starts (its GUI's Run: the core
/// started, then its trigger): `$START,<local time>`, `$TRIGGER_START`.
fn nmea_run_start(at: &DateTime<Local>) -> String {
    nmea::Sentence::new("START", [swistrack_time(at)]).encode() + &marker("TRIGGER_START")
}

/// What SwisTrack sends when a run ends (the trigger stopped, then the
/// core): `$TRIGGER_STOP`, `$STOP,<local time>`.
fn nmea_run_stop(at: &DateTime<Local>) -> String {
    marker("TRIGGER_STOP") + &nmea::Sentence::new("STOP", [swistrack_time(at)]).encode()
}

/// The particles of a frame in the order the merge saw them.
fn flat_particles(out: &FrameOutput) -> Vec<Particle> {
    out.cameras
        .iter()
        .flat_map(|c| c.particles.iter().copied())
        .collect()
}

/// SwisTrack's sentences for one frame, one step of its core:
/// `$STEP_START`, `$FRAMENUMBER,n`, then per robot
/// `$PARTICLE,id,x_img,y_img,x_world,y_world,area,orientation,compactness`
/// (numbers as C's `%f`; the image values are those of the robot's most
/// accurate camera), `$STEP_STOP`; with checksums, CR LF ended. Clients
/// frame by `$STEP_START` / `$STEP_STOP`, as SwisTrack's own do.
pub fn nmea_frame(out: &FrameOutput) -> String {
    let particles = flat_particles(out);
    let mut text = marker("STEP_START");
    text += &nmea::Sentence::new("FRAMENUMBER", [out.frame.to_string()]).encode();
    for r in &out.robots {
        let detection = &out.detections[r.detection];
        let best = detection
            .particles
            .iter()
            .map(|&i| particles[i])
            .min_by(|a, b| a.sd_m.total_cmp(&b.sd_m))
            .expect("a detection has a particle");
        let f = |v: f64| format!("{v:.6}");
        text += &nmea::Sentence::new(
            "PARTICLE",
            [
                r.robot.to_string(),
                f(best.image.0),
                f(best.image.1),
                f(r.x),
                f(r.y),
                f(best.area as f64),
                f(best.image_angle),
                f(best.compactness),
            ],
        )
        .encode();
    }
    text + &marker("STEP_STOP")
}

/// The robots' positions of one frame as one UDP datagram: per robot
/// `$POSITION,frame,t,id,x,y,heading` (metres, radians, `%f`).
pub fn udp_datagram(out: &FrameOutput) -> String {
    let f = |v: f64| format!("{v:.6}");
    out.robots
        .iter()
        .map(|r| {
            nmea::Sentence::new(
                "POSITION",
                [
                    out.frame.to_string(),
                    f(out.t),
                    r.robot.to_string(),
                    f(r.x),
                    f(r.y),
                    f(r.heading),
                ],
            )
            .encode()
        })
        .collect()
}

/// The header of an image-only track file (one per camera), what
/// `calib rose` reads.
pub const IMAGE_ONLY_HEADER: &str = "t,frame,camera,particle,x_image,y_image,heading_image";

/// Camera `camera`'s image-only rows of one frame: every LED pair before
/// any calibration (`particle` is the pair's index in the frame), each
/// line ended.
pub fn image_only_rows(out: &FrameOutput, camera: usize, name: &str) -> String {
    let mut text = String::new();
    for (i, p) in out.cameras[camera].image_pairs.iter().enumerate() {
        let (u, v) = p.image_position();
        text += &format!(
            "{},{},{name},{i},{u:.3},{v:.3},{:.6}\n",
            out.t,
            out.frame,
            p.image_angle()
        );
    }
    text
}

/// A TCP server sending every client the NMEA stream. Dropped after
/// [`start_run`](Self::start_run), it ends the run as SwisTrack does
/// (`$TRIGGER_STOP`, `$STOP`), however the recording ended.
pub struct NmeaServer {
    clients: Arc<Mutex<Vec<TcpStream>>>,
    port: u16,
    running: bool,
}

/// Where `--nmea-tcp` listens: a bare `PORT` is that port of localhost
/// (0: any free one), `ADDR:PORT` is that address (`0.0.0.0:PORT` for
/// every interface, so that programs on other machines can connect).
pub fn nmea_listen_address(text: &str) -> Result<SocketAddr, String> {
    if let Ok(port) = text.parse::<u16>() {
        return Ok(SocketAddr::from((Ipv4Addr::LOCALHOST, port)));
    }
    text.to_socket_addrs()
        .ok()
        .and_then(|mut addresses| addresses.next())
        .ok_or_else(|| format!("'{text}' is neither a port nor an ADDRESS:PORT"))
}

impl NmeaServer {
    /// Listens on `address` (port 0: any free port).
    pub fn bind(address: SocketAddr) -> std::io::Result<Self> {
        let listener = TcpListener::bind(address)?;
        let port = listener.local_addr()?.port();
        let clients: Arc<Mutex<Vec<TcpStream>>> = Arc::default();
        let accepted = Arc::clone(&clients);
        std::thread::spawn(move || {
            for stream in listener.incoming().flatten() {
                // A slow client must not hold the tracker up.
                let _ = stream.set_write_timeout(Some(Duration::from_millis(20)));
                let _ = stream.set_nodelay(true);
                lock(&accepted).push(stream);
            }
        });
        Ok(NmeaServer {
            clients,
            port,
            running: false,
        })
    }

    /// The port it listens on.
    pub fn port(&self) -> u16 {
        self.port
    }

    /// Clients connected now.
    pub fn clients(&self) -> usize {
        lock(&self.clients).len()
    }

    /// Waits until a client is connected or `timeout` has passed.
    pub fn wait_for_client(&self, timeout: Duration) -> bool {
        let until = std::time::Instant::now() + timeout;
        while std::time::Instant::now() < until {
            if self.clients() > 0 {
                return true;
            }
            std::thread::sleep(Duration::from_millis(10));
        }
        self.clients() > 0
    }

    /// Sends `text` to every client; clients that fail are dropped.
    pub fn broadcast(&self, text: &str) {
        let mut clients = lock(&self.clients);
        clients.retain_mut(|c| c.write_all(text.as_bytes()).is_ok());
    }

    /// Tells the clients connected now that the run starts (`$START` with
    /// the local time, `$TRIGGER_START`), before its first frame.
    pub fn start_run(&mut self) {
        self.broadcast(&nmea_run_start(&Local::now()));
        self.running = true;
    }
}

impl Drop for NmeaServer {
    /// Tells the clients the run stopped, then ends their streams, so that
    /// a client reading to the end returns.
    fn drop(&mut self) {
        if self.running {
            self.broadcast(&nmea_run_stop(&Local::now()));
        }
        for client in lock(&self.clients).drain(..) {
            let _ = client.shutdown(Shutdown::Write);
        }
    }
}

/// The client list, even after a thread panicked holding it: a list of
/// sockets cannot be left half-changed, and the run's end must still go out.
fn lock(clients: &Mutex<Vec<TcpStream>>) -> MutexGuard<'_, Vec<TcpStream>> {
    clients.lock().unwrap_or_else(PoisonError::into_inner)
}

/// Sends datagrams to the robots' address.
pub struct UdpSender {
    socket: UdpSocket,
}

impl UdpSender {
    /// A sender to `address` (`host:port`).
    pub fn connect(address: impl ToSocketAddrs) -> std::io::Result<Self> {
        let socket = UdpSocket::bind("0.0.0.0:0")?;
        socket.connect(address)?;
        Ok(UdpSender { socket })
    }

    /// Sends one datagram (a lost datagram is the robots' next frame's problem).
    pub fn send(&self, text: &str) -> std::io::Result<()> {
        self.socket.send(text.as_bytes()).map(|_| ())
    }
}

#[cfg(test)]
mod tests {
    use std::io::Read;
    use std::time::Instant;

    use chrono::TimeZone;

    use super::*;

    fn local(y: i32, mo: u32, d: u32, h: u32, mi: u32, s: u32) -> DateTime<Local> {
        Local.with_ymd_and_hms(y, mo, d, h, mi, s).unwrap()
    }

    fn no_robots(frame: u64) -> FrameOutput {
        FrameOutput {
            frame,
            t: frame as f64 / 10.0,
            cameras: vec![],
            detections: vec![],
            robots: vec![],
            dropped: vec![],
            missed: vec![],
            arrived: Instant::now(),
        }
    }

    // Checksums by hand (Python's functools.reduce(xor, body)), times as
    // C's strftime("%c") writes them in the C locale.
    #[test]
    fn a_frame_is_one_step_and_a_run_starts_and_stops_as_swistracks_core() {
        assert_eq!(
            nmea_frame(&no_robots(42)),
            "$STEP_START*0D\r\n$FRAMENUMBER,42*74\r\n$STEP_STOP*55\r\n"
        );
        assert_eq!(
            nmea_run_start(&local(2026, 12, 17, 14, 26, 18)),
            "$START,Thu Dec 17 14:26:18 2026*6F\r\n$TRIGGER_START*47\r\n"
        );
        assert_eq!(
            nmea_run_stop(&local(2026, 12, 7, 9, 5, 0)),
            "$TRIGGER_STOP*1F\r\n$STOP,Mon Dec  7 09:05:00 2026*27\r\n"
        );
    }

    #[test]
    fn a_client_gets_the_run_started_its_frames_and_the_run_stopped() {
        let mut server = NmeaServer::bind(nmea_listen_address("0").unwrap()).unwrap();
        let mut client = TcpStream::connect(("127.0.0.1", server.port())).unwrap();
        client
            .set_read_timeout(Some(Duration::from_secs(30)))
            .unwrap();
        assert!(server.wait_for_client(Duration::from_secs(30)));
        server.start_run();
        server.broadcast(&nmea_frame(&no_robots(0)));
        drop(server);
        // The drop ends the stream after the run's stop: read to its end.
        let mut received = String::new();
        client.read_to_string(&mut received).unwrap();
        assert!(received.ends_with("\r\n"), "{received:?}");
        let names: Vec<&str> = received
            .lines()
            .map(|l| l.trim_start_matches('$').split([',', '*']).next().unwrap())
            .collect();
        assert_eq!(
            names,
            [
                "START",
                "TRIGGER_START",
                "STEP_START",
                "FRAMENUMBER",
                "STEP_STOP",
                "TRIGGER_STOP",
                "STOP"
            ]
        );
    }
}
