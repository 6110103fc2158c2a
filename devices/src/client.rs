//! One command, reliably: ids, retries with backoff, stale and corrupt
//! replies (PROTOCOL.md, "Commands and replies").

use crate::error::DeviceError;
use crate::link::{Link, Received};
use crate::protocol::{ErrorCode, Protocol, Reply};

pub struct Client<P: Protocol> {
    pub(crate) link: Link,
    next_id: u16,
    _protocol: std::marker::PhantomData<P>,
}

impl<P: Protocol> Client<P> {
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
