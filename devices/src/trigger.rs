//! The camera trigger box driver.

use crate::client::{Client, Guarded, SafeState};
use crate::error::DeviceError;
use crate::link::{Link, LinkOptions, SentenceLog};
use crate::protocol::{
    Protocol, TriggerCommand, TriggerProtocol, TriggerState, TRIGGER_INTERVAL_MS,
};

/// The trigger box. Until [`SafeState::keep_state`] is called, dropping the
/// driver (an error, a panic, Ctrl-C handled by the caller) disables the
/// trigger.
pub struct TriggerBox {
    board: Guarded<TriggerProtocol>,
}

impl TriggerBox {
    /// Opens the trigger box on serial port `port` (e.g. `/dev/ttyACM0`);
    /// sends nothing yet.
    pub fn open(port: &str, options: LinkOptions) -> Result<Self, DeviceError> {
        let link = Link::open(port, TriggerProtocol::DEVICE, options)?;
        Ok(TriggerBox {
            board: Guarded::new(Client::new(link)),
        })
    }

    /// Logs every sentence sent and received.
    pub fn set_log(&mut self, log: Box<dyn SentenceLog>) {
        self.board.client.link.set_log(log);
    }

    /// The board's state: enabled, interval, pulses since enabled.
    pub fn status(&mut self) -> Result<TriggerState, DeviceError> {
        self.board.status()
    }

    /// Starts the pulses, verified with a status query.
    pub fn enable(&mut self) -> Result<TriggerState, DeviceError> {
        self.board
            .set_verified(&TriggerCommand::Enable, "enabled", |s| s.enabled)
    }

    /// Stops the pulses, verified with a status query.
    pub fn disable(&mut self) -> Result<TriggerState, DeviceError> {
        self.board
            .set_verified(&TriggerCommand::Disable, "disabled", |s| !s.enabled)
    }

    /// Sets the time between pulses in milliseconds
    /// ([`TRIGGER_INTERVAL_MS`](crate::TRIGGER_INTERVAL_MS), 10..=60000),
    /// verified with a status query.
    pub fn set_interval(&mut self, interval_ms: u32) -> Result<TriggerState, DeviceError> {
        if !TRIGGER_INTERVAL_MS.contains(&interval_ms) {
            return Err(DeviceError::Invalid(format!(
                "trigger interval {interval_ms} ms is outside {}..{} ms",
                TRIGGER_INTERVAL_MS.start(),
                TRIGGER_INTERVAL_MS.end()
            )));
        }
        let expected = format!("interval {interval_ms} ms");
        self.board
            .set_verified(&TriggerCommand::Interval(interval_ms), &expected, |s| {
                s.interval_ms == interval_ms
            })
    }

    /// The synchronisation procedure: disable; wait until `cameras_ready`
    /// returns (the tracker resets and starts every camera there); set the
    /// interval; enable; verify. All cameras then expose on the same pulses.
    pub fn sync(
        &mut self,
        interval_ms: u32,
        cameras_ready: impl FnOnce() -> Result<(), String>,
    ) -> Result<TriggerState, DeviceError> {
        self.disable()?;
        cameras_ready().map_err(DeviceError::CamerasNotReady)?;
        self.set_interval(interval_ms)?;
        let state = self.enable()?;
        if state.interval_ms != interval_ms {
            return Err(DeviceError::NotVerified {
                device: TriggerProtocol::DEVICE,
                command: "sync".into(),
                expected: format!("enabled at {interval_ms} ms"),
                found: format!("{state:?}"),
            });
        }
        Ok(state)
    }
}

impl SafeState for TriggerBox {
    fn safe_state(&mut self) -> Result<(), DeviceError> {
        self.board.safe_state()
    }

    fn keep_state(&mut self) {
        self.board.keep_state()
    }
}
