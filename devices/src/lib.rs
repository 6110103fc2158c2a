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
//! The layers beneath, at the top level as well:
//! - [`Protocol`]: one board's half of the sentences of `PROTOCOL.md`
//!   ([`TriggerProtocol`], [`PumpProtocol`]: commands, states, [`Reply`],
//!   [`ErrorCode`]), shared by the drivers and the emulated firmware so the
//!   two cannot drift apart.
//! - [`EmulatedBoard`]: a board's firmware as a pure state machine (a line
//!   in, a reply and what was [`Applied`] out) around its [`Firmware`]
//!   ([`TriggerFirmware`], [`PumpFirmware`]); [`Emulator`] serves one on a
//!   pseudo-terminal.
//! - [`list_ports`]: serial ports by USB vendor/product id and serial number.
//!
//! Inside (private): the serial transport (timeouts, unplug detection, the
//! sentence log) and the client that sends one command reliably (ids,
//! retries with backoff), on which both drivers are built.

#![deny(missing_docs)]

mod client;
mod discovery;
mod emulator;
mod error;
mod link;
mod protocol;
mod pump;
mod trigger;

pub use client::SafeState;
pub use discovery::{list_ports, PortFilter, PortInfo};
pub use emulator::{
    Applied, EmulatedBoard, EmulatedDevice, Emulator, EmulatorError, EmulatorLog, Faults, Firmware,
    PumpFirmware, TriggerFirmware,
};
pub use error::DeviceError;
pub use link::{LinkOptions, SentenceLog};
pub use protocol::{
    speed_to_permille, ErrorCode, MalformedReply, Protocol, PumpCommand, PumpProtocol, PumpState,
    Refusal, Reply, TriggerCommand, TriggerProtocol, TriggerState, MAX_SENTENCE_LEN,
    TRIGGER_INTERVAL_MS,
};
pub use pump::{FlowCalibration, Pump};
pub use trigger::TriggerBox;
