//! The camera trigger box driver.

use crate::client::Client;
use crate::error::DeviceError;
use crate::link::{Link, LinkOptions, SentenceLog};
use crate::protocol::{Protocol, Trigger, TriggerCommand, TriggerState, TRIGGER_INTERVAL_MS};

/// Attempts spent on reaching the safe state when dropped: bounded, so an
/// unplugged board cannot hold up the exit.
const SAFE_STATE_ATTEMPTS: u32 = 3;

/// The trigger box. Until [`TriggerBox::keep_state`] is called, dropping
/// the driver (an error, a panic, Ctrl-C handled by the caller) disables
/// the trigger.
pub struct TriggerBox {
    client: Client<Trigger>,
    armed: bool,
}

impl TriggerBox {
    pub fn open(port: &str, options: LinkOptions) -> Result<Self, DeviceError> {
        Ok(TriggerBox {
            client: Client::new(Link::open(port, Trigger::DEVICE, options)?),
            armed: true,
        })
    }

    /// Logs every sentence sent and received.
    pub fn set_log(&mut self, log: Box<dyn SentenceLog>) {
        self.client.link.set_log(log);
    }

    pub fn status(&mut self) -> Result<TriggerState, DeviceError> {
        self.client.request(&TriggerCommand::Status)
    }

    pub fn enable(&mut self) -> Result<TriggerState, DeviceError> {
        self.client.request(&TriggerCommand::Enable)?;
        self.verify("ENABLE", "enabled", |s| s.enabled)
    }

    pub fn disable(&mut self) -> Result<TriggerState, DeviceError> {
        self.client.request(&TriggerCommand::Disable)?;
        self.verify("DISABLE", "disabled", |s| !s.enabled)
    }

    pub fn set_interval(&mut self, interval_ms: u32) -> Result<TriggerState, DeviceError> {
        if !TRIGGER_INTERVAL_MS.contains(&interval_ms) {
            return Err(DeviceError::Invalid(format!(
                "trigger interval {interval_ms} ms is outside {}..{} ms",
                TRIGGER_INTERVAL_MS.start(),
                TRIGGER_INTERVAL_MS.end()
            )));
        }
        self.client
            .request(&TriggerCommand::Interval(interval_ms))?;
        self.verify("INTERVAL", &format!("interval {interval_ms} ms"), |s| {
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
        self.enable()?;
        self.verify("sync", &format!("enabled at {interval_ms} ms"), |s| {
            s.enabled && s.interval_ms == interval_ms
        })
    }

    /// Disables the trigger (bounded attempts).
    pub fn safe_state(&mut self) -> Result<(), DeviceError> {
        let state = self
            .client
            .request_with_attempts(&TriggerCommand::Disable, SAFE_STATE_ATTEMPTS)?;
        if state.enabled {
            return Err(DeviceError::NotVerified {
                device: Trigger::DEVICE,
                command: "DISABLE".into(),
                expected: "disabled".into(),
                found: format!("{state:?}"),
            });
        }
        self.armed = false;
        Ok(())
    }

    /// Leaves the board as it is when the driver is dropped (a one-shot
    /// command that should stay in effect).
    pub fn keep_state(&mut self) {
        self.armed = false;
    }

    fn verify(
        &mut self,
        command: &str,
        expected: &str,
        ok: impl Fn(&TriggerState) -> bool,
    ) -> Result<TriggerState, DeviceError> {
        let state = self.status()?;
        if ok(&state) {
            Ok(state)
        } else {
            Err(DeviceError::NotVerified {
                device: Trigger::DEVICE,
                command: command.into(),
                expected: expected.into(),
                found: format!("{state:?}"),
            })
        }
    }
}

impl Drop for TriggerBox {
    fn drop(&mut self) {
        if self.armed {
            if let Err(e) = self.safe_state() {
                tracing::error!("could not disable the trigger box: {e}");
            }
        }
    }
}
