//! The sentences of PROTOCOL.md, for both sides: the host drivers encode
//! commands and decode replies, the emulated firmware does the reverse. One
//! definition, so the two cannot drift apart.

use nmea::Sentence;

/// Longest sentence either side sends or accepts (PROTOCOL.md, Framing).
pub const MAX_SENTENCE_LEN: usize = 82;

/// Why a board refused a command.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ErrorCode {
    /// `CHECKSUM`: the board could not verify the command's checksum (the
    /// reply's id is then 0); the host retries.
    Checksum,
    /// `SYNTAX`: a missing or malformed field.
    Syntax,
    /// `RANGE`: a value outside its allowed range.
    Range,
    /// `UNKNOWN`: a command this board does not have.
    Unknown,
}

impl ErrorCode {
    /// The code as written on the wire, e.g. `RANGE`.
    pub fn as_str(&self) -> &'static str {
        match self {
            ErrorCode::Checksum => "CHECKSUM",
            ErrorCode::Syntax => "SYNTAX",
            ErrorCode::Range => "RANGE",
            ErrorCode::Unknown => "UNKNOWN",
        }
    }

    /// The code of its wire text; `None` for a code the protocol does not define.
    pub fn parse(text: &str) -> Option<Self> {
        Some(match text {
            "CHECKSUM" => ErrorCode::Checksum,
            "SYNTAX" => ErrorCode::Syntax,
            "RANGE" => ErrorCode::Range,
            "UNKNOWN" => ErrorCode::Unknown,
            _ => return None,
        })
    }
}

/// A board's answer to one command.
#[derive(Debug, Clone, PartialEq)]
pub enum Reply<S> {
    /// `ACK`: the command was executed (or was a repeat of the last one).
    Ack {
        /// The command's name, e.g. `ENABLE`.
        command: String,
        /// The board's full state after the command.
        state: S,
    },
    /// `ERR`: the command was refused and changed nothing.
    Error {
        /// Why it was refused.
        code: ErrorCode,
        /// A short explanation for logs.
        text: String,
    },
}

/// A reply that does not follow the protocol.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("malformed reply '{sentence}': {reason}")]
pub struct MalformedReply {
    /// The sentence as received.
    pub sentence: String,
    /// What does not follow the protocol: wrong talker, no id, unknown code, ...
    pub reason: String,
}

/// A command the firmware could not accept, with the reply it sends.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Refusal {
    /// The command's id, or 0 when it could not be read.
    pub id: u16,
    /// The error code of the reply.
    pub code: ErrorCode,
    /// The explanation sent with it.
    pub text: String,
}

/// One board's half of the protocol.
pub trait Protocol {
    /// The talker (first word) of every sentence.
    const TALKER: &'static str;
    /// Device name in logs and run files.
    const DEVICE: &'static str;
    /// The commands the board accepts.
    type Command: Clone + std::fmt::Debug + PartialEq;
    /// The board's full state, carried by every `ACK`.
    type State: Clone + Copy + std::fmt::Debug + PartialEq;
    /// The status query.
    const STATUS: Self::Command;
    /// The command that puts the board in its safe state (PROTOCOL.md, Safety).
    const SAFE: Self::Command;
    /// The safe state in words, and whether `state` is it.
    const SAFE_STATE: &'static str;
    /// Whether `state` is the safe state.
    fn is_safe(state: &Self::State) -> bool;

    /// The command's fields after the id: its name, then its arguments.
    fn command_fields(command: &Self::Command) -> Vec<String>;
    /// Firmware side: a command from its name and arguments, or the refusal to send.
    fn parse_command(name: &str, args: &[String]) -> Result<Self::Command, (ErrorCode, String)>;
    /// The state's fields in an `ACK`.
    fn state_fields(state: &Self::State) -> Vec<String>;
    /// The state from an `ACK`'s fields after the command name; `None` if malformed.
    fn parse_state(fields: &[String]) -> Option<Self::State>;

    /// Host side: the sentence that sends `command` with id `id`.
    fn command_sentence(id: u16, command: &Self::Command) -> Sentence {
        let mut fields = vec![id.to_string()];
        fields.extend(Self::command_fields(command));
        Sentence::new(Self::TALKER, fields)
    }

    /// Firmware side: the sentence that answers command `id` with `reply`
    /// (framing characters in an error text become spaces).
    fn reply_sentence(id: u16, reply: &Reply<Self::State>) -> Sentence {
        let mut fields = vec![id.to_string()];
        match reply {
            Reply::Ack { command, state } => {
                fields.push("ACK".into());
                fields.push(command.clone());
                fields.extend(Self::state_fields(state));
            }
            Reply::Error { code, text } => {
                fields.push("ERR".into());
                fields.push(code.as_str().into());
                fields.push(text.replace([',', '*', '$'], " "));
            }
        }
        Sentence::new(Self::TALKER, fields)
    }

    /// Host side: the id and content of a reply sentence.
    fn parse_reply(sentence: &Sentence) -> Result<(u16, Reply<Self::State>), MalformedReply> {
        let bad = |reason: &str| MalformedReply {
            sentence: sentence.to_string(),
            reason: reason.into(),
        };
        if sentence.name != Self::TALKER {
            return Err(bad(&format!("expected talker {}", Self::TALKER)));
        }
        let f = &sentence.fields;
        let id: u16 = f
            .first()
            .and_then(|s| s.parse().ok())
            .ok_or_else(|| bad("no command id"))?;
        match f.get(1).map(String::as_str) {
            Some("ACK") => {
                let command = f.get(2).ok_or_else(|| bad("ACK without command"))?.clone();
                let state = Self::parse_state(&f[3..]).ok_or_else(|| bad("malformed state"))?;
                Ok((id, Reply::Ack { command, state }))
            }
            Some("ERR") => {
                let code = f
                    .get(2)
                    .and_then(|c| ErrorCode::parse(c))
                    .ok_or_else(|| bad("unknown error code"))?;
                Ok((
                    id,
                    Reply::Error {
                        code,
                        text: f.get(3).cloned().unwrap_or_default(),
                    },
                ))
            }
            _ => Err(bad("neither ACK nor ERR")),
        }
    }

    /// Firmware side: the id and command of a host sentence.
    fn parse_command_sentence(sentence: &Sentence) -> Result<(u16, Self::Command), Refusal> {
        let f = &sentence.fields;
        let id: u16 = match f.first().and_then(|s| s.parse().ok()) {
            Some(id) if id > 0 => id,
            _ => {
                return Err(Refusal {
                    id: 0,
                    code: ErrorCode::Syntax,
                    text: "missing command id".into(),
                })
            }
        };
        let refuse = |(code, text)| Refusal { id, code, text };
        if sentence.name != Self::TALKER {
            return Err(refuse((
                ErrorCode::Unknown,
                format!("this board is {}", Self::TALKER),
            )));
        }
        let name = f
            .get(1)
            .ok_or_else(|| refuse((ErrorCode::Syntax, "missing command".into())))?;
        Self::parse_command(name, &f[2..])
            .map(|c| (id, c))
            .map_err(refuse)
    }
}

/// A command that takes no arguments, or a SYNTAX refusal.
fn without_args<C>(name: &str, args: &[String], command: C) -> Result<C, (ErrorCode, String)> {
    if args.is_empty() {
        Ok(command)
    } else {
        Err((ErrorCode::Syntax, format!("{name} takes no arguments")))
    }
}

fn parse_flag(text: &str) -> Option<bool> {
    match text {
        "0" => Some(false),
        "1" => Some(true),
        _ => None,
    }
}

fn flag(b: bool) -> String {
    if b { "1" } else { "0" }.to_string()
}

/// The camera trigger box's half of the protocol (talker `PLTRG`).
pub struct TriggerProtocol;

/// A command to the trigger box (PROTOCOL.md, "Trigger box").
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum TriggerCommand {
    /// `ENABLE`: start the pulses; the frame counter restarts if it was disabled.
    Enable,
    /// `DISABLE`: stop the pulses.
    Disable,
    /// Interval between pulses, ms.
    Interval(u32),
    /// `STATUS`: change nothing, report the state.
    Status,
}

/// The trigger box's state, as every `ACK` reports it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub struct TriggerState {
    /// Whether pulses are being sent.
    pub enabled: bool,
    /// Time between pulses, ms (10..=60000; 100 at power-on).
    pub interval_ms: u32,
    /// Pulses since the last enable.
    pub frames: u32,
}

/// Allowed trigger intervals, ms.
pub const TRIGGER_INTERVAL_MS: std::ops::RangeInclusive<u32> = 10..=60_000;

impl Protocol for TriggerProtocol {
    const TALKER: &'static str = "PLTRG";
    const DEVICE: &'static str = "trigger-box";
    type Command = TriggerCommand;
    type State = TriggerState;
    const STATUS: TriggerCommand = TriggerCommand::Status;
    const SAFE: TriggerCommand = TriggerCommand::Disable;
    const SAFE_STATE: &'static str = "disabled";

    fn is_safe(state: &TriggerState) -> bool {
        !state.enabled
    }

    fn command_fields(command: &TriggerCommand) -> Vec<String> {
        match command {
            TriggerCommand::Enable => vec!["ENABLE".into()],
            TriggerCommand::Disable => vec!["DISABLE".into()],
            TriggerCommand::Interval(ms) => vec!["INTERVAL".into(), ms.to_string()],
            TriggerCommand::Status => vec!["STATUS".into()],
        }
    }

    fn parse_command(name: &str, args: &[String]) -> Result<TriggerCommand, (ErrorCode, String)> {
        match name {
            "ENABLE" => without_args(name, args, TriggerCommand::Enable),
            "DISABLE" => without_args(name, args, TriggerCommand::Disable),
            "STATUS" => without_args(name, args, TriggerCommand::Status),
            "INTERVAL" => {
                let [ms] = args else {
                    return Err((ErrorCode::Syntax, "INTERVAL takes one argument".into()));
                };
                let ms: u32 = ms.parse().map_err(|_| {
                    (
                        ErrorCode::Syntax,
                        format!("interval '{ms}' is not a whole number"),
                    )
                })?;
                if !TRIGGER_INTERVAL_MS.contains(&ms) {
                    return Err((
                        ErrorCode::Range,
                        format!("interval {ms} ms outside 10..60000"),
                    ));
                }
                Ok(TriggerCommand::Interval(ms))
            }
            other => Err((ErrorCode::Unknown, format!("unknown command {other}"))),
        }
    }

    fn state_fields(s: &TriggerState) -> Vec<String> {
        vec![
            flag(s.enabled),
            s.interval_ms.to_string(),
            s.frames.to_string(),
        ]
    }

    fn parse_state(f: &[String]) -> Option<TriggerState> {
        let [enabled, interval, frames] = f else {
            return None;
        };
        Some(TriggerState {
            enabled: parse_flag(enabled)?,
            interval_ms: interval.parse().ok()?,
            frames: frames.parse().ok()?,
        })
    }
}

/// The odor-source pump board's half of the protocol (talker `PLPMP`).
pub struct PumpProtocol;

/// A command to the pump (PROTOCOL.md, "Pump").
#[derive(Debug, Clone, PartialEq)]
pub enum PumpCommand {
    /// Speed in tenths of a percent (0..=1000): the protocol's one decimal.
    Speed(u16),
    /// `STOP`: stop the pump.
    Stop,
    /// `STATUS`: change nothing, report the state.
    Status,
}

/// The pump's state, as every `ACK` reports it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub struct PumpState {
    /// Whether the pump turns (speed above zero).
    pub running: bool,
    /// Tenths of a percent of full speed.
    pub speed_permille: u16,
}

impl PumpState {
    /// The speed in percent of full speed.
    pub fn speed_percent(&self) -> f64 {
        self.speed_permille as f64 / 10.0
    }
}

/// Percent (0..=100, rounded to one decimal) as the protocol's tenths.
pub fn speed_to_permille(percent: f64) -> Option<u16> {
    (percent.is_finite() && (0.0..=100.0).contains(&percent))
        .then(|| (percent * 10.0).round() as u16)
}

fn permille_text(p: u16) -> String {
    format!("{}.{}", p / 10, p % 10)
}

impl Protocol for PumpProtocol {
    const TALKER: &'static str = "PLPMP";
    const DEVICE: &'static str = "pump";
    type Command = PumpCommand;
    type State = PumpState;
    const STATUS: PumpCommand = PumpCommand::Status;
    const SAFE: PumpCommand = PumpCommand::Stop;
    const SAFE_STATE: &'static str = "stopped";

    fn is_safe(state: &PumpState) -> bool {
        !state.running
    }

    fn command_fields(command: &PumpCommand) -> Vec<String> {
        match command {
            PumpCommand::Speed(p) => vec!["SPEED".into(), permille_text(*p)],
            PumpCommand::Stop => vec!["STOP".into()],
            PumpCommand::Status => vec!["STATUS".into()],
        }
    }

    fn parse_command(name: &str, args: &[String]) -> Result<PumpCommand, (ErrorCode, String)> {
        match name {
            "STOP" => without_args(name, args, PumpCommand::Stop),
            "STATUS" => without_args(name, args, PumpCommand::Status),
            "SPEED" => {
                let [p] = args else {
                    return Err((ErrorCode::Syntax, "SPEED takes one argument".into()));
                };
                let v: f64 = p
                    .parse()
                    .map_err(|_| (ErrorCode::Syntax, format!("speed '{p}' is not a number")))?;
                speed_to_permille(v)
                    .map(PumpCommand::Speed)
                    .ok_or((ErrorCode::Range, format!("speed {p} outside 0..100")))
            }
            other => Err((ErrorCode::Unknown, format!("unknown command {other}"))),
        }
    }

    fn state_fields(s: &PumpState) -> Vec<String> {
        vec![flag(s.running), permille_text(s.speed_permille)]
    }

    fn parse_state(f: &[String]) -> Option<PumpState> {
        let [running, speed] = f else { return None };
        let v: f64 = speed.parse().ok()?;
        Some(PumpState {
            running: parse_flag(running)?,
            speed_permille: speed_to_permille(v)?,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nmea::ChecksumPolicy;

    #[test]
    fn the_protocol_document_example_checksum() {
        let s = TriggerProtocol::command_sentence(7, &TriggerCommand::Enable);
        assert_eq!(s.encode(), "$PLTRG,7,ENABLE*6B\r\n");
    }

    #[test]
    fn commands_and_replies_round_trip() {
        for c in [
            TriggerCommand::Enable,
            TriggerCommand::Disable,
            TriggerCommand::Interval(50),
            TriggerCommand::Status,
        ] {
            let s = Sentence::parse(
                &TriggerProtocol::command_sentence(9, &c).encode(),
                ChecksumPolicy::Required,
            )
            .unwrap();
            assert_eq!(TriggerProtocol::parse_command_sentence(&s).unwrap(), (9, c));
        }
        for c in [
            PumpCommand::Speed(123),
            PumpCommand::Stop,
            PumpCommand::Status,
        ] {
            let s = PumpProtocol::command_sentence(65535, &c);
            assert_eq!(
                PumpProtocol::parse_command_sentence(&s).unwrap(),
                (65535, c)
            );
        }
        let state = TriggerState {
            enabled: true,
            interval_ms: 66,
            frames: 4_000_000_000,
        };
        let r = Reply::Ack {
            command: "STATUS".into(),
            state,
        };
        let s = TriggerProtocol::reply_sentence(3, &r);
        assert!(s.encode().len() <= MAX_SENTENCE_LEN + 2);
        assert_eq!(TriggerProtocol::parse_reply(&s).unwrap(), (3, r));
        let e = Reply::Error {
            code: ErrorCode::Range,
            text: "interval 5 ms outside 10..60000".into(),
        };
        assert_eq!(
            PumpProtocol::parse_reply(&PumpProtocol::reply_sentence(4, &e))
                .unwrap()
                .1,
            Reply::Error {
                code: ErrorCode::Range,
                text: "interval 5 ms outside 10..60000".into()
            }
        );
    }

    #[test]
    fn firmware_refusals() {
        let parse = |line: &str| {
            TriggerProtocol::parse_command_sentence(
                &Sentence::parse(line, ChecksumPolicy::Optional).unwrap(),
            )
        };
        assert_eq!(
            parse("$PLTRG,5,INTERVAL,5").unwrap_err().code,
            ErrorCode::Range
        );
        assert_eq!(
            parse("$PLTRG,5,INTERVAL,x").unwrap_err().code,
            ErrorCode::Syntax
        );
        assert_eq!(parse("$PLTRG,5,FIRE").unwrap_err().code, ErrorCode::Unknown);
        assert_eq!(parse("$PLTRG,0,STATUS").unwrap_err().id, 0);
        assert_eq!(speed_to_permille(12.34), Some(123));
        assert_eq!(speed_to_permille(100.01), None);
    }
}
