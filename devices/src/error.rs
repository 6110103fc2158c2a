use std::time::Duration;

use crate::protocol::ErrorCode;

/// Everything that can go wrong talking to a device, in words for the user.
#[derive(Debug, thiserror::Error)]
pub enum DeviceError {
    /// The serial port could not be opened: wrong path, no permission
    /// (the `dialout` group), or another program holds it.
    #[error("cannot open serial port {port}: {source}")]
    Open {
        /// The port's path, e.g. `/dev/ttyACM0`.
        port: String,
        /// What the operating system said.
        source: serialport::Error,
    },
    /// A read or write failed or moved zero bytes: the board went away,
    /// typically its USB cable was pulled.
    #[error("{device} on {port} is gone (unplugged?): {detail}")]
    Unplugged {
        /// The port's path.
        port: String,
        /// Which board: `trigger-box` or `pump`.
        device: &'static str,
        /// What the read or write reported.
        detail: String,
    },
    /// A command could not be written within the link's write timeout: the
    /// other side is not reading.
    #[error("writing to {port} blocked for more than {timeout:?}")]
    WriteTimeout {
        /// The port's path.
        port: String,
        /// The write timeout in force ([`LinkOptions::write_timeout`](crate::LinkOptions::write_timeout)).
        timeout: Duration,
    },
    /// Every attempt at a command timed out or got a corrupt reply: the
    /// board is silent, the wrong board, or at the wrong baud rate.
    #[error("{device} on {port} did not answer '{command}' after {attempts} attempts ({timeout:?} each)")]
    NoReply {
        /// The port's path.
        port: String,
        /// Which board: `trigger-box` or `pump`.
        device: &'static str,
        /// The command, as the driver names it.
        command: String,
        /// Attempts made, the first try included.
        attempts: u32,
        /// The reply timeout of each attempt.
        timeout: Duration,
    },
    /// The board answered `ERR` (other than `CHECKSUM`, which is retried):
    /// the command was malformed, out of range or unknown, and changed nothing.
    #[error("{device} on {port} refused '{command}': {} {text}", code.as_str())]
    Rejected {
        /// The port's path.
        port: String,
        /// Which board: `trigger-box` or `pump`.
        device: &'static str,
        /// The command, as the driver names it.
        command: String,
        /// The board's error code.
        code: ErrorCode,
        /// The board's explanation.
        text: String,
    },
    /// The board acknowledged a command but the `STATUS` that followed shows
    /// a different state than the one asked for.
    #[error("{device}: after '{command}' the device reports {found}, expected {expected}")]
    NotVerified {
        /// Which board: `trigger-box` or `pump`.
        device: &'static str,
        /// The command, as the driver names it.
        command: String,
        /// The state asked for, in words.
        expected: String,
        /// The state the board reported.
        found: String,
    },
    /// A request the driver refuses before sending it, such as a trigger
    /// interval or pump speed outside the protocol's range.
    #[error("invalid request: {0}")]
    Invalid(String),
    /// The callback of [`TriggerBox::sync`](crate::TriggerBox::sync) reported
    /// that the cameras did not start; the trigger stays disabled.
    #[error("the cameras did not get ready: {0}")]
    CamerasNotReady(String),
    /// The operating system's list of serial ports could not be read.
    #[error("cannot list serial ports: {0}")]
    Discovery(#[from] serialport::Error),
    /// A pump flow calibration file is unreadable TOML or its points are not
    /// increasing, finite speeds in 0..100 %.
    #[error("flow calibration {path}: {reason}")]
    Calibration {
        /// The calibration file's path, as given.
        path: String,
        /// What is wrong with it.
        reason: String,
    },
}
