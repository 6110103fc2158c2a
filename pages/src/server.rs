//! The one HTTP server every page runs on: axum on a tokio runtime of its
//! own thread (the tracker's and the experiment's loops are synchronous and
//! stay so), bound to localhost unless the user names another address, and
//! stopped when its handle is dropped.

use std::net::{IpAddr, Ipv4Addr, SocketAddr};
use std::thread::JoinHandle;

use axum::Router;
use tokio::sync::oneshot;

/// Why a page could not be served.
#[derive(Debug, thiserror::Error)]
pub enum PageError {
    /// The address given is neither `PORT`, `HOST:PORT` nor `[V6]:PORT`.
    #[error("view address '{given}': {reason} (give PORT, HOST:PORT or [IPV6]:PORT, e.g. 127.0.0.1:8080)")]
    Address {
        /// The address as given.
        given: String,
        /// What was wrong with it.
        reason: String,
    },
    /// The address could not be bound (in use, not this machine's, no
    /// permission).
    #[error("cannot serve pages on {address}: {reason}")]
    Bind {
        /// The address.
        address: SocketAddr,
        /// The system's reason.
        reason: String,
    },
}

/// The address of `--view ADDR`: a bare port binds localhost, so that a
/// page is never offered to the network by accident.
pub fn view_address(given: &str) -> Result<SocketAddr, PageError> {
    let failed = |reason: &str| PageError::Address {
        given: given.into(),
        reason: reason.into(),
    };
    let given_trimmed = given.trim();
    if given_trimmed.is_empty() {
        return Err(failed("empty"));
    }
    if let Ok(port) = given_trimmed.parse::<u16>() {
        return Ok(SocketAddr::new(IpAddr::V4(Ipv4Addr::LOCALHOST), port));
    }
    if let Ok(address) = given_trimmed.parse::<SocketAddr>() {
        return Ok(address);
    }
    let (host, port) = given_trimmed
        .rsplit_once(':')
        .ok_or_else(|| failed("no port"))?;
    let port: u16 = port
        .parse()
        .map_err(|_| failed("the port is not a number from 0 to 65535"))?;
    if host == "localhost" {
        return Ok(SocketAddr::new(IpAddr::V4(Ipv4Addr::LOCALHOST), port));
    }
    use std::net::ToSocketAddrs;
    (host, port)
        .to_socket_addrs()
        .map_err(|e| failed(&format!("unknown host: {e}")))?
        .next()
        .ok_or_else(|| failed("the host has no address"))
}

/// A running page server; dropping it (or [`PageServer::stop`]) shuts it
/// down and waits for its thread.
#[derive(Debug)]
pub struct PageServer {
    address: SocketAddr,
    shutdown: Option<oneshot::Sender<()>>,
    thread: Option<JoinHandle<()>>,
}

impl PageServer {
    /// Binds `address` (port 0: a free port, see [`PageServer::address`])
    /// and serves `router` on a thread of its own until stopped.
    pub fn start(address: SocketAddr, router: Router) -> Result<PageServer, PageError> {
        let bind_failed = |reason: String| PageError::Bind { address, reason };
        let runtime = tokio::runtime::Builder::new_current_thread()
            .enable_all()
            .build()
            .map_err(|e| bind_failed(e.to_string()))?;
        // Bound here, not on the thread, so that an address in use is the
        // caller's error before anything runs.
        let listener = std::net::TcpListener::bind(address).map_err(|e| bind_failed(e.to_string()))?;
        listener
            .set_nonblocking(true)
            .map_err(|e| bind_failed(e.to_string()))?;
        let bound = listener.local_addr().map_err(|e| bind_failed(e.to_string()))?;
        let (shutdown, stopped) = oneshot::channel::<()>();
        let thread = std::thread::Builder::new()
            .name(format!("pages {bound}"))
            .spawn(move || {
                runtime.block_on(async move {
                    let Ok(listener) = tokio::net::TcpListener::from_std(listener) else {
                        return;
                    };
                    let _ = axum::serve(listener, router)
                        .with_graceful_shutdown(async move {
                            let _ = stopped.await;
                        })
                        .await;
                });
            })
            .map_err(|e| bind_failed(e.to_string()))?;
        Ok(PageServer {
            address: bound,
            shutdown: Some(shutdown),
            thread: Some(thread),
        })
    }

    /// The address it listens on (the port chosen when 0 was asked).
    pub fn address(&self) -> SocketAddr {
        self.address
    }

    /// The page's URL, `http://ADDRESS/`.
    pub fn url(&self) -> String {
        format!("http://{}/", self.address)
    }

    /// Stops serving and waits for the server's thread.
    pub fn stop(mut self) {
        self.shut_down();
    }

    fn shut_down(&mut self) {
        if let Some(shutdown) = self.shutdown.take() {
            let _ = shutdown.send(());
        }
        if let Some(thread) = self.thread.take() {
            let _ = thread.join();
        }
    }
}

impl Drop for PageServer {
    fn drop(&mut self) {
        self.shut_down();
    }
}
