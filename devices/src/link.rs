//! The serial transport: one port, timeouts, unplug detection, and the
//! log of every sentence sent and received.

use std::io::{Read, Write};
use std::time::{Duration, Instant};

use nmea::{ChecksumPolicy, Decoder, Frame, Sentence};
use serialport::SerialPort;

use crate::error::DeviceError;
use crate::protocol::MAX_SENTENCE_LEN;

/// Settings of a serial link.
#[derive(Debug, Clone)]
pub struct LinkOptions {
    /// Serial speed in baud (8N1); the boards' default is 115 200.
    pub baud_rate: u32,
    /// Longest a write may block.
    pub write_timeout: Duration,
    /// Longest wait for the first byte of a reply.
    pub reply_timeout: Duration,
    /// Longest gap between two bytes of one reply.
    pub inter_byte_timeout: Duration,
    /// Wait after opening, for boards that reset when the port opens.
    pub settle_delay: Duration,
    /// Attempts per command (the first try and the retries).
    pub attempts: u32,
    /// Pause before the first retry; doubled for each further retry.
    pub backoff_initial: Duration,
    /// Longest pause between two retries.
    pub backoff_max: Duration,
}

impl Default for LinkOptions {
    fn default() -> Self {
        LinkOptions {
            baud_rate: 115_200,
            write_timeout: Duration::from_millis(200),
            reply_timeout: Duration::from_millis(100),
            inter_byte_timeout: Duration::from_millis(20),
            settle_delay: Duration::ZERO,
            attempts: 8,
            backoff_initial: Duration::from_millis(10),
            backoff_max: Duration::from_millis(200),
        }
    }
}

/// Receives every sentence a driver sends or receives (for the run file's
/// device-events stream). `outbound` is true for sentences sent to the device.
pub trait SentenceLog: Send {
    /// Called once per sentence, `text` without its line ending; `device` is
    /// `trigger-box` or `pump`.
    fn sentence(&mut self, device: &'static str, outbound: bool, text: &str);
}

impl<F: FnMut(&'static str, bool, &str) + Send> SentenceLog for F {
    fn sentence(&mut self, device: &'static str, outbound: bool, text: &str) {
        self(device, outbound, text)
    }
}

/// What one wait for a reply produced.
pub(crate) enum Received {
    Sentence(Sentence),
    /// A complete line that failed its checksum or framing.
    Corrupt,
    TimedOut,
}

/// One open serial port to one board: sends sentences, waits for replies
/// with the [`LinkOptions`] timeouts, reports an unplugged board.
pub(crate) struct Link {
    port: Box<dyn SerialPort>,
    pub(crate) name: String,
    pub(crate) device: &'static str,
    pub(crate) options: LinkOptions,
    decoder: Decoder,
    log: Option<Box<dyn SentenceLog>>,
}

impl Link {
    /// Opens `path` (e.g. `/dev/ttyACM0`) for `device` (its name in logs and
    /// errors), waits the settle delay, and discards what the board sent before.
    pub fn open(
        path: &str,
        device: &'static str,
        options: LinkOptions,
    ) -> Result<Self, DeviceError> {
        let slice = options
            .inter_byte_timeout
            .min(Duration::from_millis(10))
            .max(Duration::from_millis(1));
        let port = serialport::new(path, options.baud_rate)
            .timeout(slice)
            .open()
            .map_err(|source| DeviceError::Open {
                port: path.to_string(),
                source,
            })?;
        if !options.settle_delay.is_zero() {
            std::thread::sleep(options.settle_delay);
        }
        let _ = port.clear(serialport::ClearBuffer::Input);
        Ok(Link {
            port,
            name: path.to_string(),
            device,
            options,
            decoder: Decoder::with_max_len(ChecksumPolicy::Required, MAX_SENTENCE_LEN),
            log: None,
        })
    }

    /// Logs every sentence sent and received from now on.
    pub fn set_log(&mut self, log: Box<dyn SentenceLog>) {
        self.log = Some(log);
    }

    fn unplugged(&self, detail: String) -> DeviceError {
        DeviceError::Unplugged {
            port: self.name.clone(),
            device: self.device,
            detail,
        }
    }

    fn record(&mut self, outbound: bool, text: &str) {
        tracing::debug!(device = self.device, port = %self.name, "{} {text}", if outbound { "->" } else { "<-" });
        if let Some(log) = self.log.as_mut() {
            log.sentence(self.device, outbound, text);
        }
    }

    pub(crate) fn send(&mut self, sentence: &Sentence) -> Result<(), DeviceError> {
        let line = sentence.encode();
        let deadline = Instant::now() + self.options.write_timeout;
        let mut bytes = line.as_bytes();
        while !bytes.is_empty() {
            match self.port.write(bytes) {
                Ok(0) => return Err(self.unplugged("the port accepts no more bytes".into())),
                Ok(n) => bytes = &bytes[n..],
                Err(e) if is_transient(&e) && Instant::now() < deadline => continue,
                Err(e) if is_transient(&e) => {
                    return Err(DeviceError::WriteTimeout {
                        port: self.name.clone(),
                        timeout: self.options.write_timeout,
                    })
                }
                Err(e) => return Err(self.unplugged(e.to_string())),
            }
        }
        let _ = self.port.flush();
        self.record(true, line.trim_end());
        Ok(())
    }

    /// Waits for the next complete line, up to the reply timeout for its
    /// first byte and the inter-byte timeout after each further byte.
    pub(crate) fn receive(&mut self) -> Result<Received, DeviceError> {
        let start = Instant::now();
        let mut last_byte: Option<Instant> = None;
        let mut buf = [0u8; 256];
        loop {
            while let Some(frame) = self.decoder.next_frame() {
                match frame {
                    Frame::Sentence(s) => {
                        self.record(false, &s.to_string());
                        return Ok(Received::Sentence(s));
                    }
                    Frame::Invalid { line, error } => {
                        self.record(false, &line);
                        tracing::debug!(device = self.device, "invalid line: {error}");
                        return Ok(Received::Corrupt);
                    }
                    Frame::Skipped { bytes } => {
                        tracing::trace!(device = self.device, "skipped {bytes} bytes")
                    }
                }
            }
            let now = Instant::now();
            let expired = match (last_byte, self.decoder.pending().is_empty()) {
                (Some(t), false) => now >= t + self.options.inter_byte_timeout,
                _ => now >= start + self.options.reply_timeout,
            };
            if expired {
                return Ok(Received::TimedOut);
            }
            match self.port.read(&mut buf) {
                // A tty read of zero bytes is a hang-up.
                Ok(0) => {
                    return Err(self.unplugged("the port was closed (read of zero bytes)".into()))
                }
                Ok(n) => {
                    self.decoder.push(&buf[..n]);
                    last_byte = Some(Instant::now());
                }
                Err(e) if is_transient(&e) => {}
                Err(e) => return Err(self.unplugged(e.to_string())),
            }
        }
    }
}

fn is_transient(e: &std::io::Error) -> bool {
    matches!(
        e.kind(),
        std::io::ErrorKind::TimedOut
            | std::io::ErrorKind::WouldBlock
            | std::io::ErrorKind::Interrupted
    )
}
