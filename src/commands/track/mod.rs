//! `plumelab track`: the cameras of a session to a run file of robots.

use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Duration;

use anyhow::Context;
use clap::Args;
use datasets::{Arena, Outcome, Provenance, RunMetadata, Source, Wind};
use pages::{LiveCamera, LiveScene};
use tracker::{
    read_video_truth, record_tracking, CameraFiles, IdentityConfig, NewRunFile, NmeaOut,
    RecordConfig, RecordEvent, Tracker, TrackingOptions,
};

use super::view::ViewArgs;
use crate::output::Output;

mod setup;

/// Reads every camera of a capture manifest (plumelab.session/1:
/// frame rate, marker height, per camera its calibration and input: a
/// video file, an image sequence, v4l2:/dev/videoN or gst:<pipeline>),
/// finds the robots' red and green LEDs, pairs them, maps them to the
/// floor through each camera's calibration, merges cameras and keeps the
/// robots' identities; writes the run file (poses from the cameras) and
/// can stream SwisTrack's NMEA over TCP and positions to the robots over
/// UDP while it runs (tracker/PROTOCOL.md); with --view, a live page of
/// the run in a browser.
///
/// `plumelab track setup` serves the cameras' setup page instead.
#[derive(Debug, Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct TrackArgs {
    #[command(subcommand)]
    pub command: Option<TrackCommand>,
    /// The capture manifest.
    #[arg(long, required = true)]
    pub session: Option<PathBuf>,
    /// The run file to write (MCAP); optional with --image-only.
    #[arg(long, required_unless_present = "image_only")]
    pub out: Option<PathBuf>,
    /// Robot ids in order of first appearance (comma separated); others are numbered on.
    #[arg(long, value_delimiter = ',')]
    pub robots: Vec<u32>,
    /// Write, per camera, each particle's image position before any
    /// calibration (DIR/CAMERA.csv: t,frame,camera,particle,x_image,y_image,heading_image),
    /// what `calib rose` reads. Cameras need no calibration file then (a
    /// missing one gives image positions only).
    #[arg(long)]
    pub image_only: Option<PathBuf>,
    /// Serve SwisTrack's NMEA stream over TCP: PORT listens on localhost
    /// only (0: any free port, printed at start); ADDR:PORT on that address,
    /// e.g. 0.0.0.0:3000 for programs on other machines.
    #[arg(long, value_name = "[ADDR:]PORT", value_parser = tracker::nmea_listen_address)]
    pub nmea_tcp: Option<std::net::SocketAddr>,
    /// With --nmea-tcp: wait up to this many seconds for the first client before starting.
    #[arg(long, requires = "nmea_tcp")]
    pub nmea_wait_s: Option<f64>,
    /// Also write, per camera, video with the LEDs, pairs, robot ids and
    /// tracks drawn (DIR/CAMERA.annotated.mkv), for checking by eye.
    #[arg(long)]
    pub annotate: Option<PathBuf>,
    /// Send each frame's positions to the robots (HOST:PORT, UDP).
    #[arg(long)]
    pub udp: Option<String>,
    /// The arena, LENGTHxWIDTH metres: particles off it (wall reflections) are
    /// not robots, and it is the run's arena [default: the tunnel's usable
    /// floor]. The run's source and wind are the thesis's.
    #[arg(long, value_parser = str::parse::<Arena>)]
    pub arena: Option<Arena>,
    #[arg(long)]
    pub run_id: Option<String>,
    #[arg(long, default_value = "tracking")]
    pub campaign: String,
    #[arg(long, default_value = "tracked")]
    pub configuration: String,
    #[arg(long, default_value = "unknown")]
    pub algorithm: String,
    /// The truth of a rendered video (`truth.csv` of `plumelab sim video`):
    /// adds how far each true robot was tracked, frame by frame.
    #[arg(long)]
    pub truth: Option<PathBuf>,
    #[command(flatten)]
    pub view: ViewArgs,
}

/// What `plumelab track` does besides tracking.
#[derive(Debug, clap::Subcommand)]
pub enum TrackCommand {
    Setup(setup::SetupArgs),
}

pub fn run(args: TrackArgs, out: &Output) -> anyhow::Result<ExitCode> {
    if let Some(TrackCommand::Setup(setup)) = args.command {
        return setup::run(setup, out);
    }
    let session_path = args.session.clone().context("--session is required")?;
    let arena = args.arena.unwrap_or(Arena::LAB);
    // Read before tracking: a bad truth file should not cost a whole run.
    let truth = args.truth.as_deref().map(read_video_truth).transpose()?;
    let options = TrackingOptions {
        identity: IdentityConfig {
            robot_ids: args.robots.clone(),
            ..Default::default()
        },
        floor_m: Some((arena.length_m, arena.width_m)),
        // The live page's thumbnails are the frames kept.
        keep_images: args.annotate.is_some() || args.view.view.is_some(),
        calibrations_optional: args.image_only.is_some(),
        ..Default::default()
    };
    let mut session = Tracker::open(&session_path, options)
        .with_context(|| format!("{}: cannot start tracking", session_path.display()))?;
    for c in session.cameras.iter().filter(|c| c.camera.is_none()) {
        eprintln!(
            "note: camera {} has no calibration: image positions only",
            c.name
        );
    }
    let source = Source {
        y: arena.width_m / 2.0,
        ..Source::THESIS
    };
    let run_file = args.out.as_ref().map(|path| NewRunFile {
        path: path.clone(),
        metadata: RunMetadata {
            run_id: args.run_id.clone().unwrap_or_else(|| {
                path.file_stem()
                    .map_or_else(|| "tracked".into(), |s| s.to_string_lossy().into_owned())
            }),
            campaign: args.campaign.clone(),
            configuration: args.configuration.clone(),
            algorithm: args.algorithm.clone(),
            parameters: Default::default(),
            arena,
            source,
            wind: Wind::TUNNEL,
            robots: args.robots.clone(),
            start_time: chrono::Utc::now(),
            duration_s: 0.0,
            outcome: Outcome::unfinished(),
            provenance: Provenance {
                seed: None,
                hardware: Some(format!("plumelab track, {} cameras", session.cameras.len())),
            },
            notes: format!("tracked from {}", session_path.display()),
            odor_baselines: Vec::new(),
            obstacles: Vec::new(),
            source_motion: None,
        },
    });
    let page = args.view.serve(LiveScene {
        title: format!("tracking {}", session_path.display()),
        arena,
        source: Some(source),
        obstacles: Vec::new(),
        cameras: session
            .cameras
            .iter()
            .map(|c| LiveCamera {
                name: c.name.clone(),
                // A SwisTrack instance in world positions has no images.
                size: Some(c.size).filter(|&(w, h)| w > 0 && h > 0),
            })
            .collect(),
    })?;
    let config = RecordConfig {
        run_file,
        nmea: args.nmea_tcp.map(|address| NmeaOut {
            address,
            wait_for_client: args
                .nmea_wait_s
                .map(|s| Duration::from_secs_f64(s.max(0.0))),
        }),
        udp: args.udp.clone().into_iter().collect(),
        camera_files: CameraFiles::of(&session, args.image_only.clone(), args.annotate.clone()),
        truth,
        observer: page
            .as_ref()
            .map(|p| p.feed() as Arc<dyn tracker::FrameObserver>),
        ..RecordConfig::default()
    };
    // Ctrl-C ends the recording with its run file finished.
    let stop = Arc::new(AtomicBool::new(false));
    {
        let stop = stop.clone();
        ctrlc::set_handler(move || stop.store(true, Ordering::SeqCst))
            .context("cannot catch Ctrl-C")?;
    }
    let bar = out.progress(None, "tracking");
    let summary = record_tracking(&mut session, config, &stop, &mut |event| match event {
        RecordEvent::NmeaListening { port } => eprintln!("NMEA stream on TCP port {port}"),
        RecordEvent::NoNmeaClient { waited_s } => {
            eprintln!("warning: no NMEA client after {waited_s} s; tracking anyway")
        }
        RecordEvent::CameraDropped {
            camera,
            reason,
            frame,
        } => eprintln!("warning: camera {camera} dropped at frame {frame}: {reason}"),
        RecordEvent::FrameMissed { camera, frame } => {
            eprintln!("warning: camera {camera} has no frame of pulse {frame}")
        }
        RecordEvent::Frame { frame } => {
            bar.set_message(format!("frame {frame}"));
            bar.tick();
        }
        RecordEvent::Flushed { .. } => {}
    });
    bar.finish_and_clear();
    let finished = match &summary {
        Ok(s) => format!("finished: {} frames", s.frames),
        Err(e) => format!("failed: {e}"),
    };
    args.view.hold(page, &finished, &stop);
    let summary = summary?;
    out.result(&summary, || {
        println!(
            "{} frames of {} cameras, robots {:?}, {} poses in {:.1} s ({:.1} frames/s; decode {:.1} ms, detection {:.2} ms per camera frame) -> {}",
            summary.frames,
            summary.cameras,
            summary.robots,
            summary.poses,
            summary.seconds,
            summary.frames_per_second,
            summary.decode_ms_per_frame,
            summary.detect_ms_per_frame,
            summary.run_file.as_ref().map_or_else(|| "image positions only".into(), |p| p.display().to_string())
        );
        if let Some(a) = &summary.accuracy {
            println!(
                "against the truth: {} of {} true poses tracked, mean error {:.1} mm, max {:.1} mm",
                a.tracked,
                a.true_poses,
                1e3 * a.mean_error_m,
                1e3 * a.max_error_m
            );
        }
    })?;
    Ok(ExitCode::SUCCESS)
}
