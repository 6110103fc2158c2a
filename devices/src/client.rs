//! One command, reliably: ids, retries with backoff, stale and corrupt
//! replies (PROTOCOL.md, "Commands and replies").

use crate::error::DeviceError;
use crate::link::{Link, Received};
use crate::protocol::{ErrorCode, Protocol, Reply};

/// Sends one board's commands over a [`Link`] and waits for their replies:
/// a new id per command, the same id on every retry, stale replies skipped.
pub(crate) struct Client<P: Protocol> {
    pub(crate) link: Link,
    next_id: u16,
    _protocol: std::marker::PhantomData<P>,
}

impl<P: Protocol> Client<P> {
    /// A client on an open link; ids start from a clock-derived value.
    pub fn new(link: Link) -> Self {
        // Start from a clock-derived id so a restarted host does not repeat
        // the board's remembered id by chance.
        let seed = std::time::SystemTime::now()
            .duration_since(std::time::UNIX_EPOCH)
            .map_or(1, |d| d.subsec_nanos());
        Client {
            link,
            next_id: (seed % 65_000) as u16 + 1,
            _protocol: std::marker::PhantomData,
        }
    }

    fn take_id(&mut self) -> u16 {
        let id = self.next_id;
        self.next_id = if id == u16::MAX { 1 } else { id + 1 };
        id
    }

    /// Sends `command` until it is acknowledged; returns the board's state.
    pub fn request(&mut self, command: &P::Command) -> Result<P::State, DeviceError> {
        self.request_with_attempts(command, self.link.options.attempts)
    }

    /// As [`Client::request`], with `attempts` instead of the link's
    /// [`LinkOptions::attempts`](crate::LinkOptions::attempts) (at least one).
    pub fn request_with_attempts(
        &mut self,
        command: &P::Command,
        attempts: u32,
    ) -> Result<P::State, DeviceError> {
        let id = self.take_id();
        let sentence = P::command_sentence(id, command);
        let mut pause = self.link.options.backoff_initial;
        for attempt in 1..=attempts.max(1) {
            if attempt > 1 {
                std::thread::sleep(pause);
                pause = (pause * 2).min(self.link.options.backoff_max);
                tracing::debug!(device = P::DEVICE, attempt, "retrying {command:?}");
            }
            self.link.send(&sentence)?;
            match self.await_reply(id)? {
                Some(Reply::Ack { state, .. }) => return Ok(state),
                Some(Reply::Error {
                    code: ErrorCode::Checksum,
                    ..
                })
                | None => continue,
                Some(Reply::Error { code, text }) => {
                    return Err(DeviceError::Rejected {
                        port: self.link.name.clone(),
                        device: P::DEVICE,
                        command: format!("{command:?}"),
                        code,
                        text,
                    })
                }
            }
        }
        Err(DeviceError::NoReply {
            port: self.link.name.clone(),
            device: P::DEVICE,
            command: format!("{command:?}"),
            attempts: attempts.max(1),
            timeout: self.link.options.reply_timeout,
        })
    }

    /// The reply to command `id`, or `None` when this attempt failed
    /// (timeout, corrupt reply) and should be retried.
    fn await_reply(&mut self, id: u16) -> Result<Option<Reply<P::State>>, DeviceError> {
        loop {
            match self.link.receive()? {
                Received::TimedOut | Received::Corrupt => return Ok(None),
                Received::Sentence(s) => match P::parse_reply(&s) {
                    Ok((rid, reply)) if rid == id => return Ok(Some(reply)),
                    // The board could not read our sentence's checksum.
                    Ok((
                        0,
                        reply @ Reply::Error {
                            code: ErrorCode::Checksum,
                            ..
                        },
                    )) => return Ok(Some(reply)),
                    // A late reply to an earlier command: not ours.
                    Ok(_) => continue,
                    Err(e) => {
                        tracing::debug!(device = P::DEVICE, "{e}");
                        return Ok(None);
                    }
                },
            }
        }
    }
}

/// Attempts spent on reaching the safe state: bounded, so an unplugged
/// board cannot hold up an exit.
const SAFE_STATE_ATTEMPTS: u32 = 3;

/// A device that must be left safe (trigger disabled, pump stopped) unless
/// told otherwise.
pub trait SafeState {
    /// Puts the device in its safe state, with a bounded number of attempts.
    fn safe_state(&mut self) -> Result<(), DeviceError>;
    /// Leaves the device as it is when the driver is dropped (a one-shot
    /// command that should stay in effect).
    fn keep_state(&mut self);
}

/// A client that puts its board in the safe state when dropped, unless
/// [`SafeState::keep_state`] was called. The drivers are built on it.
pub(crate) struct Guarded<P: Protocol> {
    pub(crate) client: Client<P>,
    armed: bool,
}

impl<P: Protocol> Guarded<P> {
    pub(crate) fn new(client: Client<P>) -> Self {
        Guarded {
            client,
            armed: true,
        }
    }

    pub(crate) fn status(&mut self) -> Result<P::State, DeviceError> {
        self.client.request(&P::STATUS)
    }

    /// Sends `command`, then checks with a status query that `ok` holds.
    pub(crate) fn set_verified(
        &mut self,
        command: &P::Command,
        expected: &str,
        ok: impl Fn(&P::State) -> bool,
    ) -> Result<P::State, DeviceError> {
        self.client.request(command)?;
        let state = self.status()?;
        if ok(&state) {
            Ok(state)
        } else {
            Err(DeviceError::NotVerified {
                device: P::DEVICE,
                command: format!("{command:?}"),
                expected: expected.into(),
                found: format!("{state:?}"),
            })
        }
    }
}

impl<P: Protocol> SafeState for Guarded<P> {
    fn safe_state(&mut self) -> Result<(), DeviceError> {
        let state = self
            .client
            .request_with_attempts(&P::SAFE, SAFE_STATE_ATTEMPTS)?;
        if !P::is_safe(&state) {
            return Err(DeviceError::NotVerified {
                device: P::DEVICE,
                command: format!("{:?}", P::SAFE),
                expected: P::SAFE_STATE.into(),
                found: format!("{state:?}"),
            });
        }
        self.armed = false;
        Ok(())
    }

    fn keep_state(&mut self) {
        self.armed = false;
    }
}

impl<P: Protocol> Drop for Guarded<P> {
    fn drop(&mut self) {
        if self.armed {
            if let Err(e) = self.safe_state() {
                tracing::error!("could not leave the {} {}: {e}", P::DEVICE, P::SAFE_STATE);
            }
        }
    }
}
