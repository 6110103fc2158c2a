use std::time::Duration;

use crate::protocol::ErrorCode;

/// Everything that can go wrong talking to a device, in words for the user.
#[derive(Debug, thiserror::Error)]
pub enum DeviceError {
    #[error("cannot open serial port {port}: {source}")]
    Open {
        port: String,
        source: serialport::Error,
    },
    #[error("{device} on {port} is gone (unplugged?): {detail}")]
    Unplugged {
        port: String,
        device: &'static str,
        detail: String,
    },
    #[error("writing to {port} blocked for more than {timeout:?}")]
    WriteTimeout { port: String, timeout: Duration },
    #[error("{device} on {port} did not answer '{command}' after {attempts} attempts ({timeout:?} each)")]
    NoReply {
        port: String,
        device: &'static str,
        command: String,
        attempts: u32,
        timeout: Duration,
    },
    #[error("{device} on {port} refused '{command}': {} {text}", code.as_str())]
    Rejected {
        port: String,
        device: &'static str,
        command: String,
        code: ErrorCode,
        text: String,
    },
    #[error("{device}: after '{command}' the device reports {found}, expected {expected}")]
    NotVerified {
        device: &'static str,
        command: String,
        expected: String,
        found: String,
    },
    #[error("invalid request: {0}")]
    Invalid(String),
    #[error("the cameras did not get ready: {0}")]
    CamerasNotReady(String),
    #[error("cannot list serial ports: {0}")]
    Discovery(#[from] serialport::Error),
    #[error("flow calibration {path}: {reason}")]
    Calibration { path: String, reason: String },
}
