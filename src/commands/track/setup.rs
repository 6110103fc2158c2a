//! `plumelab track setup`: the cameras' setup page, served until Ctrl-C.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context;
use clap::Args;

use crate::output::Output;

/// Serves the cameras' setup page: each camera's image with its blobs, the
/// detector's settings and masks edited and saved into the manifest.
///
/// What SwisTrack's GUI gave: per camera
/// of the capture manifest its image (a recording frame by frame with a
/// slider and step buttons; a v4l2:/gst: device live) with the red and
/// green LEDs circled and every blob turned away boxed with why (area
/// below the minimum or above the maximum, not compact enough, outside the
/// ROI, under the mask); the threshold, area and compactness limits and
/// the ROI edited with the effect shown at once; rectangles and polygons
/// painted on the image as mask. "Save" writes the manifest (its comments
/// are not kept: it is written from its fields) with each camera's
/// threshold, min_area_px, max_area_px, min_compactness and roi, and a
/// painted mask as a PNG (black = ignored; the camera's mask file, or
/// CAMERA.mask.png beside the manifest). Every file replaced is kept first
/// as FILE.bak beside it, or FILE.1.bak, FILE.2.bak, ... when that exists:
/// a backup is never overwritten, so session.toml.bak is the manifest as
/// it was before the first save. No calibration is needed. Runs until
/// Ctrl-C.
#[derive(Debug, Args)]
pub struct SetupArgs {
    /// The capture manifest (plumelab.session/1).
    #[arg(long)]
    pub session: PathBuf,
    /// Where to serve the page: PORT on localhost, or HOST:PORT (port 0: any
    /// free port; the page's address is printed at start).
    #[arg(long, value_name = "[HOST:]PORT", default_value = "127.0.0.1:8080", value_parser = pages::view_address)]
    pub view: std::net::SocketAddr,
}

#[derive(serde::Serialize)]
struct Serving {
    url: String,
    manifest: PathBuf,
    cameras: usize,
}

pub fn run(args: SetupArgs, out: &Output) -> anyhow::Result<ExitCode> {
    let session = pages::SetupSession::open(&args.session)
        .with_context(|| format!("{}: cannot open the cameras", args.session.display()))?;
    let cameras = session.cameras().len();
    let server = pages::PageServer::start(args.view, pages::setup_router(session))?;
    let (stop, stopped) = std::sync::mpsc::channel::<()>();
    ctrlc::set_handler(move || {
        let _ = stop.send(());
    })
    .context("cannot catch Ctrl-C")?;
    let serving = Serving {
        url: server.url(),
        manifest: args.session.clone(),
        cameras,
    };
    out.result(&serving, || {
        println!(
            "setup page of {} ({} cameras) on {} (Ctrl-C ends)",
            serving.manifest.display(),
            serving.cameras,
            serving.url
        )
    })?;
    let _ = stopped.recv();
    server.stop();
    Ok(ExitCode::SUCCESS)
}
