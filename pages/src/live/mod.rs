//! The live page of a run: what `plumelab track --view ADDR` and
//! `plumelab experiment run --view ADDR` serve while they record.
//!
//! - [`LivePage`]: the page's server (the arena with the robots, their ids
//!   and trails; each camera's latest frame as a JPEG thumbnail with its
//!   LED pairs drawn; the clock, frame rate, latency and dropped cameras;
//!   the devices' states; each robot's odor and wind readings as traces).
//! - [`LiveFeed`]: what the recording loop and the experiment tell the
//!   page. It watches the tracker's loop as its
//!   [`tracker::FrameObserver`], never blocking it: events to slow pages
//!   are dropped, a thumbnail is encoded on a thread of its own and
//!   skipped while eight frames already wait for it.
//! - [`LiveScene`], [`LiveCamera`]: the run's arena, source, obstacles and
//!   cameras, as the page draws them.
//! - [`DeviceStates`]: the pump and the trigger box as last read.

mod feed;
mod routes;
mod thumbnail;

use std::net::SocketAddr;
use std::sync::Arc;

pub use feed::{DeviceStates, LiveCamera, LiveFeed, LivePump, LiveScene, LiveTrigger};

use crate::{PageError, PageServer};

/// The live page, served until dropped.
#[derive(Debug)]
pub struct LivePage {
    server: PageServer,
    feed: Arc<LiveFeed>,
}

impl LivePage {
    /// Serves the live page of `scene` on `address` (see
    /// [`crate::view_address`]; port 0: any free port).
    pub fn start(address: SocketAddr, scene: LiveScene) -> Result<LivePage, PageError> {
        let feed = Arc::new(LiveFeed::new(scene));
        let server = PageServer::start(address, routes::router(feed.clone()))?;
        Ok(LivePage { server, feed })
    }

    /// What the run tells the page (give it to the recording as its
    /// observer).
    pub fn feed(&self) -> Arc<LiveFeed> {
        self.feed.clone()
    }

    /// The page's URL.
    pub fn url(&self) -> String {
        self.server.url()
    }

    /// Stops serving.
    pub fn stop(self) {
        self.server.stop();
    }
}
