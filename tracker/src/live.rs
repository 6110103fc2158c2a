//! What the tracker sends out: SwisTrack's NMEA stream over TCP, so that
//! SwisTrack-era clients keep working, the robots' positions over UDP (the
//! sentence is in `tracker/PROTOCOL.md`), and the image-only rows the rose
//! pattern reads.

use std::io::Write;
use std::net::{TcpListener, TcpStream, ToSocketAddrs, UdpSocket};
use std::sync::{Arc, Mutex};
use std::time::Duration;

use crate::session::FrameOutput;
use crate::world::Particle;

/// The particles of a frame in the order the merge saw them.
fn flat_particles(out: &FrameOutput) -> Vec<Particle> {
    out.cameras
        .iter()
        .flat_map(|c| c.particles.iter().copied())
        .collect()
}

/// SwisTrack's sentences for one frame: `$FRAMENUMBER,n`, then per robot
/// `$PARTICLE,id,x_img,y_img,x_world,y_world,area,orientation,compactness`
/// (numbers as C's `%f`; the image values are those of the robot's most
/// accurate camera), with checksums, CR LF ended.
pub fn nmea_frame(out: &FrameOutput) -> String {
    let particles = flat_particles(out);
    let mut text = nmea::Sentence::new("FRAMENUMBER", [out.frame.to_string()]).encode();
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
    text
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

/// A TCP server sending every client the NMEA stream.
pub struct NmeaServer {
    clients: Arc<Mutex<Vec<TcpStream>>>,
    port: u16,
}

impl NmeaServer {
    /// Listens on `port` of every interface (0: any free port).
    pub fn bind(port: u16) -> std::io::Result<Self> {
        let listener = TcpListener::bind(("0.0.0.0", port))?;
        let port = listener.local_addr()?.port();
        let clients: Arc<Mutex<Vec<TcpStream>>> = Arc::default();
        let accepted = Arc::clone(&clients);
        std::thread::spawn(move || {
            for stream in listener.incoming().flatten() {
                // A slow client must not hold the tracker up.
                let _ = stream.set_write_timeout(Some(Duration::from_millis(20)));
                let _ = stream.set_nodelay(true);
                accepted.lock().expect("clients").push(stream);
            }
        });
        Ok(NmeaServer { clients, port })
    }

    /// The port it listens on.
    pub fn port(&self) -> u16 {
        self.port
    }

    /// Clients connected now.
    pub fn clients(&self) -> usize {
        self.clients.lock().expect("clients").len()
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
        let mut clients = self.clients.lock().expect("clients");
        clients.retain_mut(|c| c.write_all(text.as_bytes()).is_ok());
    }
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
