//! The lab's serial devices: the camera trigger box and the odor-source
//! pump, over the NMEA protocol of `PROTOCOL.md`, with emulators on
//! pseudo-terminals.
//!
//! ```no_run
//! use devices::{LinkOptions, Pump, SafeState, TriggerBox};
//!
//! let mut trigger = TriggerBox::open("/dev/ttyACM0", LinkOptions::default())?;
//! // Disable, wait for the cameras, set 66 ms, enable, verify.
//! trigger.sync(66, || Ok(()))?;
//! let mut pump = Pump::open("/dev/ttyACM1", LinkOptions::default())?;
//! pump.set_speed(40.0)?;
//! // Dropping the drivers now disables the trigger and stops the pump;
//! // call keep_state() to leave them running instead.
//! # Ok::<(), devices::DeviceError>(())
//! ```
//!
//! - [`protocol`]: the sentences, shared by the drivers and the emulated firmware.
//! - [`link`]: the serial transport (timeouts, unplug detection, sentence log).
//! - [`client`]: one command reliably (ids, retries with backoff).
//! - [`trigger`], [`pump`]: the drivers, with verified end states and a safe state on drop.
//! - [`emulator`]: the boards on pseudo-terminals, with injected faults.
//! - [`discovery`]: serial ports by USB vendor/product id and serial number.

pub mod client;
pub mod discovery;
pub mod emulator;
mod error;
pub mod link;
pub mod protocol;
pub mod pump;
pub mod trigger;

pub use client::SafeState;
pub use error::DeviceError;
pub use link::{LinkOptions, SentenceLog};
pub use pump::{FlowCalibration, Pump};
pub use trigger::TriggerBox;
