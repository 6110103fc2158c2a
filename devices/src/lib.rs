//! The lab's serial devices: the camera trigger box and the odor-source
//! pump, over the NMEA protocol of `PROTOCOL.md`, with emulators on
//! pseudo-terminals.
//!
//! - [`TriggerBox`]: the trigger box driver (enable, disable, interval,
//!   the camera synchronisation [`TriggerBox::sync`]).
//! - [`Pump`]: the pump driver (speed in percent, flow in l/min through a
//!   [`FlowCalibration`]).
//! - [`LinkOptions`]: the serial link's baud rate, timeouts and retries;
//!   [`SentenceLog`]: a hook that sees every sentence sent and received.
//! - [`SafeState`]: dropping a driver disables the trigger or stops the pump
//!   unless [`SafeState::keep_state`] was called.
//! - [`DeviceError`]: what went wrong, in words for the user.
//! - [`Emulator`]: either board's firmware on a pseudo-terminal, with
//!   injected [`Faults`], for tests and dry runs.
//!
//! ```
//! use devices::{EmulatedDevice, Emulator, Faults, LinkOptions, SafeState, TriggerBox};
//!
//! // An emulated trigger box on a pseudo-terminal; a real one is "/dev/ttyACM0".
//! let emulator = Emulator::spawn(EmulatedDevice::TriggerBox, Faults::default())?;
//! let port = emulator.path().to_str().unwrap().to_string();
//! let mut trigger = TriggerBox::open(&port, LinkOptions::default())?;
//! // Disable, wait for the cameras, set 66 ms, enable, verify.
//! let state = trigger.sync(66, || Ok(()))?;
//! assert!(state.enabled);
//! assert_eq!(state.interval_ms, 66);
//! // Leaving the driver puts the board in its safe state: disabled.
//! trigger.safe_state()?;
//! assert!(!trigger.status()?.enabled);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! Modules, for what the top level does not re-export:
//! - [`protocol`]: the sentences, shared by the drivers and the emulated firmware.
//! - [`link`]: the serial transport (timeouts, unplug detection, sentence log).
//! - [`client`]: one command reliably (ids, retries with backoff).
//! - [`trigger`], [`pump`]: the drivers, with verified end states and a safe state on drop.
//! - [`emulator`]: the boards on pseudo-terminals, with injected faults;
//!   [`emulator::firmware`] the boards as pure state machines.
//! - [`discovery`]: serial ports by USB vendor/product id and serial number.

#![deny(missing_docs)]

pub mod client;
pub mod discovery;
pub mod emulator;
mod error;
pub mod link;
pub mod protocol;
pub mod pump;
pub mod trigger;

pub use client::SafeState;
pub use discovery::{list_ports, PortFilter, PortInfo};
pub use emulator::{EmulatedDevice, Emulator, EmulatorError, EmulatorLog, Faults};
pub use error::DeviceError;
pub use link::{LinkOptions, SentenceLog};
pub use protocol::{PumpState, TriggerState};
pub use pump::{FlowCalibration, Pump};
pub use trigger::TriggerBox;
