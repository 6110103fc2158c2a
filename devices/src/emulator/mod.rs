//! Device emulators on pseudo-terminals: the firmware of PROTOCOL.md behind
//! a real tty, with injectable faults, for tests and dry runs.
//!
//! ```
//! use devices::{EmulatedDevice, Emulator, Faults, LinkOptions, Pump, SafeState};
//!
//! // Every second reply dropped: the driver retries with the same id.
//! let faults: Faults = "drop=0.5,seed=3".parse().unwrap();
//! let emulator = Emulator::spawn(EmulatedDevice::Pump, faults).unwrap();
//! let mut pump = Pump::open(emulator.path().to_str().unwrap(), LinkOptions::default()).unwrap();
//! assert_eq!(pump.set_speed(40.0).unwrap().speed_percent(), 40.0);
//! pump.keep_state();
//! drop(pump);
//! let log = emulator.stop();
//! assert!(log.commands >= 2); // SPEED, then the STATUS that verifies it
//! ```

mod firmware;

pub use firmware::{Applied, EmulatedBoard, Firmware, PumpFirmware, TriggerFirmware};

use std::os::fd::{AsFd, OwnedFd};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use nix::poll::{poll, PollFd, PollFlags, PollTimeout};
use nix::sys::termios;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::protocol::{Protocol, PumpProtocol, TriggerProtocol, MAX_SENTENCE_LEN};

/// Which board an [`Emulator`] plays.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum EmulatedDevice {
    /// The camera trigger box (`PLTRG`).
    TriggerBox,
    /// The odor-source pump (`PLPMP`).
    Pump,
}

/// Faults the emulator injects into its replies.
#[derive(Debug, Clone, PartialEq)]
pub struct Faults {
    /// Probability that a reply is not sent.
    pub drop: f64,
    /// Probability that one byte of a reply is changed (its checksum then fails).
    pub corrupt: f64,
    /// Probability that random bytes are sent before a reply.
    pub garbage: f64,
    /// Delay before each reply.
    pub delay: Duration,
    /// After this many commands the emulator closes its side, like a pulled USB cable.
    pub unplug_after: Option<u64>,
    /// Seed of the fault generator.
    pub seed: u64,
}

impl Default for Faults {
    fn default() -> Self {
        Faults {
            drop: 0.0,
            corrupt: 0.0,
            garbage: 0.0,
            delay: Duration::ZERO,
            unplug_after: None,
            seed: 1,
        }
    }
}

impl std::str::FromStr for Faults {
    type Err = String;

    /// `drop=0.05,corrupt=0.05,garbage=0.01,delay-ms=20,unplug-after=100,seed=7`
    fn from_str(text: &str) -> Result<Self, String> {
        let mut f = Faults::default();
        for part in text.split(',').map(str::trim).filter(|p| !p.is_empty()) {
            let (key, value) = part
                .split_once('=')
                .ok_or_else(|| format!("'{part}' is not KEY=VALUE"))?;
            let prob = |v: &str| -> Result<f64, String> {
                let p: f64 = v
                    .parse()
                    .map_err(|_| format!("{key}: '{v}' is not a number"))?;
                if (0.0..=1.0).contains(&p) {
                    Ok(p)
                } else {
                    Err(format!("{key}: {p} is not a probability in 0..1"))
                }
            };
            let int = |v: &str| -> Result<u64, String> {
                v.parse()
                    .map_err(|_| format!("{key}: '{v}' is not a whole number"))
            };
            match key {
                "drop" => f.drop = prob(value)?,
                "corrupt" => f.corrupt = prob(value)?,
                "garbage" => f.garbage = prob(value)?,
                "delay-ms" => f.delay = Duration::from_millis(int(value)?),
                "unplug-after" => f.unplug_after = Some(int(value)?),
                "seed" => f.seed = int(value)?,
                other => return Err(format!("unknown fault '{other}' (drop, corrupt, garbage, delay-ms, unplug-after, seed)")),
            }
        }
        Ok(f)
    }
}

/// What the emulator saw and did.
#[derive(Debug, Clone, Default)]
pub struct EmulatorLog {
    /// Lines received and handled (valid commands, repeats and refusals).
    pub commands: u64,
    /// Replies written to the tty (corrupted ones included).
    pub replies_sent: u64,
    /// Replies withheld by the `drop` fault.
    pub dropped: u64,
    /// Replies with one byte changed by the `corrupt` fault.
    pub corrupted: u64,
    /// Replies preceded by random bytes by the `garbage` fault.
    pub garbage: u64,
    /// Every command line handled, in order.
    pub applied: Vec<Applied>,
    /// Whether the emulator closed its side after `unplug_after` commands.
    pub unplugged: bool,
}

/// The emulator could not set up its pseudo-terminal or thread.
#[derive(Debug, thiserror::Error)]
#[error("cannot create a pseudo-terminal: {0}")]
pub struct EmulatorError(String);

/// A running emulator; stops when dropped.
pub struct Emulator {
    path: PathBuf,
    stop: Arc<AtomicBool>,
    log: Arc<Mutex<EmulatorLog>>,
    thread: Option<JoinHandle<()>>,
}

impl Emulator {
    /// Starts emulating `device` with `faults` on a new pseudo-terminal, in
    /// its own thread.
    pub fn spawn(device: EmulatedDevice, faults: Faults) -> Result<Self, EmulatorError> {
        let err = |e: nix::Error| EmulatorError(e.to_string());
        let pty = nix::pty::openpty(None, None).map_err(err)?;
        // Raw mode: no echo, no line editing, no CR/LF translation.
        let mut t = termios::tcgetattr(&pty.slave).map_err(err)?;
        termios::cfmakeraw(&mut t);
        termios::tcsetattr(&pty.slave, termios::SetArg::TCSANOW, &t).map_err(err)?;
        let path = nix::unistd::ttyname(pty.slave.as_fd()).map_err(err)?;
        let stop = Arc::new(AtomicBool::new(false));
        let log = Arc::new(Mutex::new(EmulatorLog::default()));
        let (stop2, log2) = (stop.clone(), log.clone());
        let (master, slave) = (pty.master, pty.slave);
        let thread = std::thread::Builder::new()
            .name(format!("emulator {device:?}"))
            .spawn(move || {
                let now = Instant::now();
                match device {
                    EmulatedDevice::TriggerBox => serve::<TriggerProtocol, _>(
                        EmulatedBoard::new(TriggerFirmware::new(now)),
                        master,
                        slave,
                        faults,
                        &stop2,
                        &log2,
                    ),
                    EmulatedDevice::Pump => serve::<PumpProtocol, _>(
                        EmulatedBoard::new(PumpFirmware::default()),
                        master,
                        slave,
                        faults,
                        &stop2,
                        &log2,
                    ),
                }
            })
            .map_err(|e| EmulatorError(e.to_string()))?;
        Ok(Emulator {
            path,
            stop,
            log,
            thread: Some(thread),
        })
    }

    /// The tty a driver opens.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// A snapshot of the log so far.
    pub fn log(&self) -> EmulatorLog {
        self.log.lock().expect("emulator log").clone()
    }

    /// Whether the emulator has stopped by itself (after `unplug_after`).
    pub fn is_finished(&self) -> bool {
        self.thread.as_ref().is_none_or(|t| t.is_finished())
    }

    /// Stops the emulator and returns its log.
    pub fn stop(mut self) -> EmulatorLog {
        self.shutdown();
        self.log()
    }

    fn shutdown(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

impl Drop for Emulator {
    fn drop(&mut self) {
        self.shutdown();
    }
}

fn serve<P: Protocol, F: Firmware<P>>(
    mut board: EmulatedBoard<P, F>,
    master: OwnedFd,
    slave: OwnedFd,
    faults: Faults,
    stop: &AtomicBool,
    log: &Mutex<EmulatorLog>,
) {
    let mut rng = ChaCha8Rng::seed_from_u64(faults.seed);
    let mut decoder = nmea::Decoder::with_max_len(nmea::ChecksumPolicy::Optional, MAX_SENTENCE_LEN);
    let mut buf = [0u8; 512];
    let mut line = Vec::with_capacity(128);
    while !stop.load(Ordering::Relaxed) {
        let mut fds = [PollFd::new(master.as_fd(), PollFlags::POLLIN)];
        match poll(&mut fds, PollTimeout::from(20u8)) {
            Ok(0) => continue,
            Ok(_) => {}
            Err(nix::Error::EINTR) => continue,
            Err(_) => break,
        }
        let n = match nix::unistd::read(&master, &mut buf) {
            Ok(0) => continue,
            Ok(n) => n,
            // EIO: no process has the tty open right now; wait for one.
            Err(nix::Error::EIO) | Err(nix::Error::EAGAIN) | Err(nix::Error::EINTR) => {
                std::thread::sleep(Duration::from_millis(5));
                continue;
            }
            Err(_) => break,
        };
        decoder.push(&buf[..n]);
        while let Some(frame) = decoder.next_frame() {
            // The firmware parses the line itself, checksum included, so the
            // decoder only cuts lines: rebuild the line it saw.
            line.clear();
            match frame {
                nmea::Frame::Sentence(s) => line.extend_from_slice(s.encode().as_bytes()),
                nmea::Frame::Invalid { line: text, .. } => line.extend_from_slice(text.as_bytes()),
                nmea::Frame::Skipped { .. } => continue,
            }
            let (reply, applied) = board.handle(&line, Instant::now());
            let mut l = log.lock().expect("emulator log");
            l.commands += 1;
            l.applied.push(applied);
            let commands = l.commands;
            let mut bytes = reply.encode().into_bytes();
            let dropped = rng.random::<f64>() < faults.drop;
            if dropped {
                l.dropped += 1;
            } else {
                if rng.random::<f64>() < faults.corrupt {
                    // Change one byte of the body: the checksum no longer matches.
                    let i = rng.random_range(1..bytes.len() - 5);
                    bytes[i] = if bytes[i] == b'0' { b'1' } else { b'0' };
                    l.corrupted += 1;
                }
                if rng.random::<f64>() < faults.garbage {
                    let noise: Vec<u8> = (0..rng.random_range(1..40))
                        .map(|_| rng.random::<u8>())
                        .collect();
                    bytes.splice(0..0, noise);
                    l.garbage += 1;
                }
                l.replies_sent += 1;
            }
            drop(l);
            if !faults.delay.is_zero() {
                std::thread::sleep(faults.delay);
            }
            if !dropped && write_all(&master, &bytes).is_err() {
                break;
            }
            if faults.unplug_after.is_some_and(|n| commands >= n) {
                log.lock().expect("emulator log").unplugged = true;
                // Closing both ends makes the driver's next read or write fail.
                drop(master);
                drop(slave);
                return;
            }
        }
    }
    drop(slave);
}

fn write_all(fd: &OwnedFd, mut bytes: &[u8]) -> nix::Result<()> {
    while !bytes.is_empty() {
        match nix::unistd::write(fd, bytes) {
            Ok(n) => bytes = &bytes[n..],
            Err(nix::Error::EAGAIN) | Err(nix::Error::EINTR) => {
                std::thread::sleep(Duration::from_millis(1))
            }
            Err(e) => return Err(e),
        }
    }
    Ok(())
}
