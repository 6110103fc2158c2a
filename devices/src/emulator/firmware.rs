//! The boards' firmware as pure state machines: a sentence in, a reply
//! out. The PTY server feeds them; tests can call them directly.

use std::time::Instant;

use nmea::{ChecksumPolicy, NmeaError, Sentence};

use crate::protocol::*;

/// What a board did with a command, for the emulator's log.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Applied {
    /// A new command was executed; `changed` says whether the state changed.
    Executed {
        /// The command's id.
        id: u16,
        /// The command's name, e.g. `INTERVAL`.
        command: String,
        /// Whether the board's state differs from before.
        changed: bool,
    },
    /// A retry of the last command: the remembered reply was sent again.
    Repeated {
        /// The repeated id.
        id: u16,
    },
    /// Refused with an error reply.
    Refused {
        /// The command's id, 0 when it could not be read.
        id: u16,
        /// The error code sent.
        code: ErrorCode,
    },
}

/// A board as a pure state machine: the part common to both boards
/// (checksum handling, the remembered id and reply) around one board's
/// [`Firmware`].
pub struct EmulatedBoard<P: Protocol, F> {
    last: Option<(u16, Sentence)>,
    /// The board-specific state machine, public so tests can read its state.
    pub firmware: F,
    _protocol: std::marker::PhantomData<P>,
}

/// The behaviour specific to one board.
pub trait Firmware<P: Protocol> {
    /// Executes a command; returns the reply state and whether the state changed.
    fn execute(&mut self, command: &P::Command, now: Instant) -> (P::State, bool);
}

impl<P: Protocol, F: Firmware<P>> EmulatedBoard<P, F> {
    /// A freshly powered-on board: no remembered command.
    pub fn new(firmware: F) -> Self {
        EmulatedBoard {
            last: None,
            firmware,
            _protocol: std::marker::PhantomData,
        }
    }

    /// Handles one received line; returns the reply to send and what happened.
    pub fn handle(&mut self, line: &[u8], now: Instant) -> (Sentence, Applied) {
        let sentence =
            match Sentence::parse_bytes(line, ChecksumPolicy::Required, MAX_SENTENCE_LEN) {
                Ok(s) => s,
                Err(e) => {
                    let code = match e {
                        NmeaError::ChecksumMismatch { .. }
                        | NmeaError::MalformedChecksum { .. } => ErrorCode::Checksum,
                        _ => ErrorCode::Syntax,
                    };
                    let reply = Reply::Error {
                        code,
                        text: e.to_string(),
                    };
                    return (
                        P::reply_sentence(0, &reply),
                        Applied::Refused { id: 0, code },
                    );
                }
            };
        let (id, command) = match P::parse_command_sentence(&sentence) {
            Ok(x) => x,
            Err(r) => {
                let reply = P::reply_sentence(
                    r.id,
                    &Reply::Error {
                        code: r.code,
                        text: r.text,
                    },
                );
                return (
                    reply,
                    Applied::Refused {
                        id: r.id,
                        code: r.code,
                    },
                );
            }
        };
        if let Some((last_id, reply)) = &self.last {
            if *last_id == id {
                return (reply.clone(), Applied::Repeated { id });
            }
        }
        let (state, changed) = self.firmware.execute(&command, now);
        let name = P::command_fields(&command).remove(0);
        let reply = P::reply_sentence(
            id,
            &Reply::Ack {
                command: name.clone(),
                state,
            },
        );
        self.last = Some((id, reply.clone()));
        (
            reply,
            Applied::Executed {
                id,
                command: name,
                changed,
            },
        )
    }
}

/// Trigger-box firmware: pulses counted from the time enabled.
#[derive(Debug, Clone)]
pub struct TriggerFirmware {
    enabled: bool,
    interval_ms: u32,
    /// Pulses counted up to `since` (while enabled).
    frames_before: u64,
    since: Instant,
}

impl TriggerFirmware {
    /// The power-on state at `now`: disabled, 100 ms, no pulses.
    pub fn new(now: Instant) -> Self {
        TriggerFirmware {
            enabled: false,
            interval_ms: 100,
            frames_before: 0,
            since: now,
        }
    }

    /// The state at `now`: the pulse count follows the clock while enabled.
    pub fn state(&self, now: Instant) -> TriggerState {
        let running = if self.enabled {
            (now.saturating_duration_since(self.since).as_millis() / self.interval_ms as u128)
                as u64
        } else {
            0
        };
        TriggerState {
            enabled: self.enabled,
            interval_ms: self.interval_ms,
            frames: (self.frames_before + running) as u32,
        }
    }

    fn fold(&mut self, now: Instant) {
        self.frames_before = self.state(now).frames as u64;
        self.since = now;
    }
}

impl Firmware<TriggerProtocol> for TriggerFirmware {
    fn execute(&mut self, command: &TriggerCommand, now: Instant) -> (TriggerState, bool) {
        let before = (self.enabled, self.interval_ms);
        match command {
            TriggerCommand::Enable if !self.enabled => {
                self.enabled = true;
                self.frames_before = 0;
                self.since = now;
            }
            TriggerCommand::Disable if self.enabled => {
                self.fold(now);
                self.enabled = false;
            }
            TriggerCommand::Interval(ms) => {
                self.fold(now);
                self.interval_ms = *ms;
            }
            _ => {}
        }
        (self.state(now), before != (self.enabled, self.interval_ms))
    }
}

/// Pump firmware.
#[derive(Debug, Clone, Default)]
pub struct PumpFirmware {
    state: PumpState,
}

impl Default for PumpState {
    fn default() -> Self {
        PumpState {
            running: false,
            speed_permille: 0,
        }
    }
}

impl PumpFirmware {
    /// The current state.
    pub fn state(&self) -> PumpState {
        self.state
    }
}

impl Firmware<PumpProtocol> for PumpFirmware {
    fn execute(&mut self, command: &PumpCommand, _now: Instant) -> (PumpState, bool) {
        let before = self.state;
        match command {
            PumpCommand::Speed(p) => {
                self.state = PumpState {
                    running: *p > 0,
                    speed_permille: *p,
                }
            }
            PumpCommand::Stop => self.state = PumpState::default(),
            PumpCommand::Status => {}
        }
        (self.state, before != self.state)
    }
}

#[cfg(test)]
mod tests {
    use std::time::Duration;

    use super::*;

    fn line(s: Sentence) -> Vec<u8> {
        s.encode().into_bytes()
    }

    #[test]
    fn a_repeated_id_is_answered_without_acting_again() {
        let t0 = Instant::now();
        let mut board: EmulatedBoard<TriggerProtocol, _> =
            EmulatedBoard::new(TriggerFirmware::new(t0));
        let (_, a) = board.handle(
            &line(TriggerProtocol::command_sentence(
                1,
                &TriggerCommand::Enable,
            )),
            t0,
        );
        assert!(matches!(a, Applied::Executed { changed: true, .. }));
        let later = t0 + Duration::from_millis(1000);
        let (r1, a) = board.handle(
            &line(TriggerProtocol::command_sentence(
                2,
                &TriggerCommand::Interval(50),
            )),
            later,
        );
        assert!(matches!(a, Applied::Executed { changed: true, .. }));
        let (r2, a) = board.handle(
            &line(TriggerProtocol::command_sentence(
                2,
                &TriggerCommand::Interval(50),
            )),
            later,
        );
        assert_eq!(a, Applied::Repeated { id: 2 });
        assert_eq!(r1, r2);
        // Ten 100 ms pulses before the change, then 50 ms ones.
        let s = board.firmware.state(later + Duration::from_millis(500));
        assert_eq!((s.enabled, s.interval_ms, s.frames), (true, 50, 20));
    }

    #[test]
    fn bad_checksum_gets_an_id_zero_error() {
        let t0 = Instant::now();
        let mut board: EmulatedBoard<PumpProtocol, _> = EmulatedBoard::new(PumpFirmware::default());
        let (r, a) = board.handle(b"$PLPMP,1,STOP*00\r\n", t0);
        assert_eq!(
            a,
            Applied::Refused {
                id: 0,
                code: ErrorCode::Checksum
            }
        );
        assert_eq!(PumpProtocol::parse_reply(&r).unwrap().0, 0);
    }
}
