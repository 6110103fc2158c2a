//! The lab's web pages for plumelab, served while it works: the live page
//! of a tracking session or an experiment run, and the cameras' setup page.
//! Plain HTML and JavaScript with no build step, fed by server-sent events.
//!
//! - [`PageServer`]: one HTTP server (axum) on a thread of its own, so the
//!   tracker's and the experiment's synchronous loops stay synchronous;
//!   stopped when dropped.
//! - [`view_address`]: the user's `--view ADDR`; a bare port binds
//!   localhost.
//! - [`EventChannel`]: events published by a loop (never blocking it) to
//!   every open page.
//! - [`SetupSession`] and [`setup_router`]: the cameras' setup page
//!   (`plumelab track setup`): each camera's frames with the LEDs and the
//!   blobs turned away drawn, the detector's settings and masks edited,
//!   the manifest saved with a backup.
//! - [`LivePage`]: the live page of a run (`--view ADDR` of
//!   `plumelab track` and `plumelab experiment run`), fed by a
//!   [`LiveFeed`] that watches the recording loop.
//!
//! ```
//! use std::io::{Read, Write};
//! use pages::{view_address, PageServer};
//!
//! let router = axum::Router::new().route("/", axum::routing::get(|| async { "arena" }));
//! let address = view_address("0").unwrap(); // localhost, any free port
//! assert!(address.ip().is_loopback());
//! let server = PageServer::start(address, router).unwrap();
//! let mut stream = std::net::TcpStream::connect(server.address()).unwrap();
//! stream.write_all(b"GET / HTTP/1.1\r\nHost: localhost\r\nConnection: close\r\n\r\n").unwrap();
//! let mut reply = String::new();
//! stream.read_to_string(&mut reply).unwrap();
//! assert!(reply.starts_with("HTTP/1.1 200") && reply.ends_with("arena"));
//! server.stop();
//! ```
#![deny(missing_docs)]

mod events;
mod live;
mod server;
mod setup;

pub use events::EventChannel;
pub use live::{DeviceStates, LiveCamera, LiveFeed, LivePage, LivePump, LiveScene, LiveTrigger};
pub use server::{view_address, PageError, PageServer};
pub use setup::{
    setup_router, BlobView, CameraSummary, DetectorSettings, FrameBlobs, MaskShape, Saved,
    SetupError, SetupSession,
};
