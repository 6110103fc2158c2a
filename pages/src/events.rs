//! Server-sent events: what a loop publishes (a named event with a JSON
//! body) reaches every open page; a page that falls behind loses the
//! oldest events, never slows the loop.

use std::convert::Infallible;
use std::time::Duration;

use axum::response::sse::{Event, KeepAlive, Sse};
use futures_util::stream::{self, Stream};
use tokio::sync::broadcast;

/// Events waiting per page before the oldest are dropped.
const QUEUED_EVENTS: usize = 256;

/// The channel from a synchronous loop to the pages' event streams.
/// Cloning it gives another publisher of the same channel.
#[derive(Debug, Clone)]
pub struct EventChannel {
    sender: broadcast::Sender<(String, String)>,
}

impl Default for EventChannel {
    fn default() -> Self {
        Self::new()
    }
}

impl EventChannel {
    /// A channel with no page listening yet.
    pub fn new() -> Self {
        EventChannel {
            sender: broadcast::channel(QUEUED_EVENTS).0,
        }
    }

    /// Sends `body` (JSON) as event `name` to every open page; with none
    /// open it is dropped. Never blocks.
    pub fn publish<T: serde::Serialize>(&self, name: &str, body: &T) {
        if self.sender.receiver_count() == 0 {
            return;
        }
        if let Ok(json) = serde_json::to_string(body) {
            let _ = self.sender.send((name.to_string(), json));
        }
    }

    /// Pages listening now.
    pub fn listeners(&self) -> usize {
        self.sender.receiver_count()
    }

    /// The response of an `EventSource` route: this channel's events from
    /// now on, with a keep-alive comment every 15 s.
    pub fn stream(&self) -> Sse<impl Stream<Item = Result<Event, Infallible>>> {
        let receiver = self.sender.subscribe();
        let events = stream::unfold(receiver, |mut receiver| async move {
            loop {
                match receiver.recv().await {
                    Ok((name, json)) => {
                        return Some((Ok(Event::default().event(name).data(json)), receiver))
                    }
                    // A page that fell behind skips what it missed.
                    Err(broadcast::error::RecvError::Lagged(_)) => continue,
                    Err(broadcast::error::RecvError::Closed) => return None,
                }
            }
        });
        Sse::new(events).keep_alive(KeepAlive::new().interval(Duration::from_secs(15)))
    }
}
