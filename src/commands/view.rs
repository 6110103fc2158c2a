//! `--view ADDR` of `plumelab track` and `plumelab experiment run`: the
//! run's live page, and how long it stays up after the run.

use std::net::SocketAddr;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use anyhow::Context;
use clap::Args;
use pages::{LivePage, LiveScene};

#[derive(Debug, Args)]
pub struct ViewArgs {
    /// Serve the run's live page while it runs, at http://ADDR/ (printed
    /// on stderr): the arena with the robots, their ids and trails, the
    /// source and obstacles; each camera's latest frame with its LED pairs;
    /// the run's clock, frame rate, latency and dropped cameras; the
    /// devices' states and each robot's odor and wind readings (in an
    /// experiment run). A bare PORT (and 127.0.0.1:PORT) is this machine
    /// only; HOST:PORT, e.g. 0.0.0.0:8080, offers it to the network. Port
    /// 0: any free port.
    #[arg(long, value_name = "[HOST:]PORT", value_parser = pages::view_address)]
    pub view: Option<SocketAddr>,
    /// With --view: keep the page up this many seconds after the run ended
    /// (the last frames, trails and readings stay on it); Ctrl-C ends the
    /// wait.
    #[arg(long, value_name = "SECONDS", requires = "view")]
    pub view_hold: Option<f64>,
}

impl ViewArgs {
    /// The live page of `scene`, its URL on stderr, with --view.
    pub fn serve(&self, scene: LiveScene) -> anyhow::Result<Option<LivePage>> {
        let Some(address) = self.view else {
            return Ok(None);
        };
        let page = LivePage::start(address, scene).context("cannot serve the live page")?;
        eprintln!("live page: {}", page.url());
        Ok(Some(page))
    }

    /// Keeps `page` up for --view-hold seconds once the run has ended
    /// (`finished` says how), unless `stop` is set.
    pub fn hold(&self, page: Option<LivePage>, finished: &str, stop: &AtomicBool) {
        let Some(page) = page else { return };
        page.feed().ended(finished);
        let Some(hold) = self.view_hold.filter(|s| *s > 0.0) else {
            return;
        };
        eprintln!(
            "live page kept up {hold} s at {} (Ctrl-C ends it)",
            page.url()
        );
        let until = Instant::now() + Duration::from_secs_f64(hold);
        while Instant::now() < until && !stop.load(Ordering::SeqCst) {
            std::thread::sleep(Duration::from_millis(100));
        }
    }
}
