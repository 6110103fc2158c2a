//! The one HTTP server every page runs on: axum on a tokio runtime of its
//! own thread (the tracker's and the experiment's loops are synchronous and
//! stay so), bound to localhost unless the user names another address, and
//! stopped when its handle is dropped.

use std::future::IntoFuture;
use std::net::{IpAddr, Ipv4Addr, SocketAddr};
use std::thread::JoinHandle;

use axum::response::IntoResponse;
use axum::Router;
use tokio::sync::watch;

/// How long open connections (a page's event stream never ends by itself)
/// get to finish once the server is told to stop; then they are cut, so a
/// forgotten browser tab cannot hold a finished run open.
const GRACE: std::time::Duration = std::time::Duration::from_secs(1);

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

/// Why a request is turned away, if it is: a page served on this
/// machine only answers requests addressed to this machine (a web page
/// elsewhere that renames itself to 127.0.0.1, DNS rebinding, reads
/// nothing), and a request that changes something (a save) must come from
/// the page's own origin (a form on another site, posted through the
/// user's browser, changes nothing).
fn refused(bound: SocketAddr, request: &axum::extract::Request) -> Option<&'static str> {
    let headers = request.headers();
    let host = headers
        .get(axum::http::header::HOST)
        .and_then(|h| h.to_str().ok())
        .unwrap_or("");
    if bound.ip().is_loopback() {
        let name = match host.rsplit_once(':') {
            Some((name, port)) if port.parse::<u16>().is_ok() => name,
            _ => host,
        };
        if !matches!(name, "localhost" | "127.0.0.1" | "[::1]") {
            return Some("this page answers only requests to this machine (localhost)");
        }
    }
    let changes = !matches!(
        *request.method(),
        axum::http::Method::GET | axum::http::Method::HEAD
    );
    if changes {
        if let Some(origin) = headers.get(axum::http::header::ORIGIN) {
            let origin = origin.to_str().unwrap_or("");
            let authority = origin.split_once("://").map_or(origin, |(_, a)| a);
            if authority != host {
                return Some("a change from another site's page is refused");
            }
        }
    }
    None
}

/// A running page server; dropping it (or [`PageServer::stop`]) shuts it
/// down and waits for its thread.
#[derive(Debug)]
pub struct PageServer {
    address: SocketAddr,
    shutdown: Option<watch::Sender<bool>>,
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
        let listener =
            std::net::TcpListener::bind(address).map_err(|e| bind_failed(e.to_string()))?;
        listener
            .set_nonblocking(true)
            .map_err(|e| bind_failed(e.to_string()))?;
        let bound = listener
            .local_addr()
            .map_err(|e| bind_failed(e.to_string()))?;
        let router = router.layer(axum::middleware::from_fn(
            move |request: axum::extract::Request, next: axum::middleware::Next| async move {
                match refused(bound, &request) {
                    Some(why) => (axum::http::StatusCode::FORBIDDEN, why).into_response(),
                    None => next.run(request).await,
                }
            },
        ));
        let (shutdown, stopped) = watch::channel(false);
        let thread = std::thread::Builder::new()
            .name(format!("pages {bound}"))
            .spawn(move || {
                runtime.block_on(async move {
                    let Ok(listener) = tokio::net::TcpListener::from_std(listener) else {
                        return;
                    };
                    let (mut told, mut cut) = (stopped.clone(), stopped);
                    let serving = axum::serve(listener, router)
                        .with_graceful_shutdown(async move {
                            let _ = told.changed().await;
                        })
                        .into_future();
                    let grace_over = async move {
                        let _ = cut.changed().await;
                        tokio::time::sleep(GRACE).await;
                    };
                    // Whichever first: every connection closed, or the
                    // grace over (the runtime's drop then cuts the rest).
                    let _ =
                        futures_util::future::select(Box::pin(serving), Box::pin(grace_over)).await;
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
            let _ = shutdown.send(true);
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
