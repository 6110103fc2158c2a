//! `plumelab track`: the cameras of a session to a run file of robots.

use std::io::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::{Duration, Instant};

use anyhow::{bail, Context};
use clap::Args;
use datasets::runlog::RunWriter;
use datasets::{Arena, Outcome, OutcomeKind, Provenance, RunMetadata, Source, Wind};
use serde::Serialize;
use tracker::{
    image_only_rows, nmea_frame, read_video_truth, tracking_accuracy, udp_datagram, Annotator,
    IdentityConfig, NmeaServer, TrackingOptions, TrackingSession, UdpSender, IMAGE_ONLY_HEADER,
};

use crate::output::Output;

/// Reads every camera of a camera session manifest (plumelab.session/1:
/// frame rate, marker height, per camera its calibration and input: a
/// video file, an image sequence, v4l2:/dev/videoN or gst:<pipeline>),
/// finds the robots' red and green LEDs, pairs them, maps them to the
/// floor through each camera's calibration, merges cameras and keeps the
/// robots' identities; writes the run file (poses from the cameras) and
/// can stream SwisTrack's NMEA over TCP and positions to the robots over
/// UDP while it runs (tracker/PROTOCOL.md).
#[derive(Debug, Args)]
pub struct TrackArgs {
    /// The camera session manifest.
    #[arg(long)]
    pub session: PathBuf,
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
    /// Serve SwisTrack's NMEA stream on this TCP port.
    #[arg(long)]
    pub nmea_tcp: Option<u16>,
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
    /// not robots, and it is the run's arena.
    #[arg(long, default_value = "18x4")]
    pub arena: String,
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
}

#[derive(Serialize)]
struct Dropped {
    camera: String,
    reason: String,
    frame: u64,
}

#[derive(Serialize)]
struct Latency {
    mean_ms: f64,
    max_ms: f64,
}

#[derive(Serialize)]
struct TrackSummary {
    out: Option<PathBuf>,
    frames: u64,
    cameras: usize,
    robots: Vec<u32>,
    poses: usize,
    seconds: f64,
    frames_per_second: f64,
    detect_ms_per_frame: f64,
    decode_ms_per_frame: f64,
    dropped_cameras: Vec<Dropped>,
    #[serde(skip_serializing_if = "Option::is_none")]
    live_latency: Option<Latency>,
    /// With --truth: the tracked poses against it.
    #[serde(skip_serializing_if = "Option::is_none")]
    accuracy: Option<tracker::TrackingAccuracy>,
    files: Vec<PathBuf>,
}

fn parse_arena(s: &str) -> anyhow::Result<(f64, f64)> {
    let (l, w) = s
        .split_once(['x', 'X'])
        .with_context(|| format!("--arena '{s}' is not LENGTHxWIDTH"))?;
    match (l.trim().parse::<f64>(), w.trim().parse::<f64>()) {
        (Ok(l), Ok(w)) if l > 0.0 && w > 0.0 && l.is_finite() && w.is_finite() => Ok((l, w)),
        _ => bail!("--arena '{s}' is not LENGTHxWIDTH in positive metres"),
    }
}

pub fn run(args: TrackArgs, out: &Output) -> anyhow::Result<ExitCode> {
    let started = Instant::now();
    let arena = parse_arena(&args.arena)?;
    let options = TrackingOptions {
        identity: IdentityConfig {
            robot_ids: args.robots.clone(),
            ..Default::default()
        },
        floor_m: Some(arena),
        keep_images: args.annotate.is_some(),
        calibrations_optional: args.image_only.is_some(),
        ..Default::default()
    };
    let mut session = TrackingSession::open(&args.session, options)
        .with_context(|| format!("{}: cannot start tracking", args.session.display()))?;
    let names: Vec<String> = session.cameras.iter().map(|c| c.name.clone()).collect();
    let mut annotator = match &args.annotate {
        Some(dir) => {
            let cameras: Vec<(String, u32, u32)> = session
                .cameras
                .iter()
                .map(|c| (c.name.clone(), c.size.0, c.size.1))
                .collect();
            Some(
                Annotator::create(dir, &cameras, session.manifest.frame_rate_hz).with_context(
                    || format!("cannot write annotated video into {}", dir.display()),
                )?,
            )
        }
        None => None,
    };
    let mut image_only = match &args.image_only {
        Some(dir) => {
            std::fs::create_dir_all(dir)
                .with_context(|| format!("cannot create {}", dir.display()))?;
            let mut files = Vec::new();
            for name in &names {
                let path = dir.join(format!("{name}.csv"));
                let mut f = std::io::BufWriter::new(
                    std::fs::File::create(&path)
                        .with_context(|| format!("cannot create {}", path.display()))?,
                );
                writeln!(f, "{IMAGE_ONLY_HEADER}")?;
                files.push((path, f));
            }
            Some(files)
        }
        None => None,
    };
    let nmea = match args.nmea_tcp {
        Some(port) => {
            let server = NmeaServer::bind(port)
                .with_context(|| format!("cannot listen on TCP port {port}"))?;
            eprintln!("NMEA stream on TCP port {}", server.port());
            if let Some(wait) = args.nmea_wait_s {
                if !server.wait_for_client(Duration::from_secs_f64(wait.max(0.0))) {
                    eprintln!("warning: no NMEA client after {wait} s; tracking anyway");
                }
            }
            Some(server)
        }
        None => None,
    };
    let udp = match &args.udp {
        Some(address) => Some(
            UdpSender::connect(address.as_str())
                .with_context(|| format!("cannot send UDP to {address}"))?,
        ),
        None => None,
    };
    for c in session.cameras.iter().filter(|c| c.camera.is_none()) {
        eprintln!(
            "note: camera {} has no calibration: image positions only",
            c.name
        );
    }
    let run_id = args.run_id.clone().unwrap_or_else(|| {
        args.out
            .as_ref()
            .and_then(|p| p.file_stem())
            .map_or_else(|| "tracked".into(), |s| s.to_string_lossy().into_owned())
    });
    let metadata = RunMetadata {
        run_id,
        campaign: args.campaign.clone(),
        configuration: args.configuration.clone(),
        algorithm: args.algorithm.clone(),
        parameters: Default::default(),
        arena: Arena {
            length_m: arena.0,
            width_m: arena.1,
        },
        source: Source {
            x: 1.0,
            y: arena.1 / 2.0,
            radius_m: 0.12,
        },
        wind: Wind {
            speed_m_s: 1.0,
            direction_rad: 0.0,
        },
        robots: args.robots.clone(),
        start_time: chrono::Utc::now(),
        duration_s: 0.0,
        outcome: Outcome {
            kind: OutcomeKind::Aborted,
            reason: "recording".into(),
            time_s: None,
        },
        provenance: Provenance {
            seed: None,
            hardware: Some(format!("plumelab track, {} cameras", names.len())),
        },
        notes: format!("tracked from {}", args.session.display()),
    };
    let mut writer = match &args.out {
        Some(path) => Some(RunWriter::create(path, metadata)?),
        None => None,
    };
    let bar = out.progress(None, "tracking");
    let (mut frames, mut poses, mut decode, mut detect, mut camera_frames) =
        (0u64, 0usize, Duration::ZERO, Duration::ZERO, 0u32);
    let (mut latency_sum, mut latency_max, mut live_frames) = (0.0f64, 0.0f64, 0u64);
    let mut robots = std::collections::BTreeSet::new();
    // Read before tracking: a bad truth file should not cost a whole run.
    let truth = args.truth.as_deref().map(read_video_truth).transpose()?;
    let mut tracked: Vec<(f64, f64, f64)> = Vec::new();
    let mut dropped = Vec::new();
    let mut last_t = 0.0;
    while let Some(frame) = session.next_frame() {
        frames += 1;
        last_t = frame.t;
        if nmea.is_some() || udp.is_some() {
            if let Some(server) = &nmea {
                server.broadcast(&nmea_frame(&frame));
            }
            if let Some(sender) = &udp {
                let _ = sender.send(&udp_datagram(&frame));
            }
            let ms = frame.arrived.elapsed().as_secs_f64() * 1e3;
            latency_sum += ms;
            latency_max = latency_max.max(ms);
            live_frames += 1;
        }
        for (name, reason) in &frame.dropped {
            eprintln!(
                "warning: camera {name} dropped at frame {}: {reason}",
                frame.frame
            );
            dropped.push(Dropped {
                camera: name.clone(),
                reason: reason.clone(),
                frame: frame.frame,
            });
        }
        for c in &frame.cameras {
            if !c.decode.is_zero() {
                decode += c.decode;
                detect += c.detect;
                camera_frames += 1;
            }
        }
        for r in &frame.robots {
            robots.insert(r.robot);
            if truth.is_some() {
                tracked.push((frame.t, r.x, r.y));
            }
            let Some(writer) = writer.as_mut() else {
                continue;
            };
            writer.write_pose(&r.pose(frame.t))?;
            poses += 1;
        }
        if let Some(files) = image_only.as_mut() {
            for (k, (_, f)) in files.iter_mut().enumerate() {
                f.write_all(image_only_rows(&frame, k, &names[k]).as_bytes())?;
            }
        }
        if let Some(a) = annotator.as_mut() {
            a.write(&frame).context("cannot write annotated video")?;
        }
        bar.set_message(format!("frame {}", frame.frame));
        bar.tick();
    }
    bar.finish_and_clear();
    let outcome = Outcome {
        kind: OutcomeKind::Aborted,
        reason: "tracked camera recording (no outcome known to the tracker)".into(),
        time_s: None,
    };
    let mut files = Vec::new();
    if let (Some(mut writer), Some(path)) = (writer, &args.out) {
        writer.set_robots(robots.iter().copied().collect());
        writer.finish(outcome, last_t)?;
        files.push(path.clone());
    }
    if let Some(a) = annotator {
        files.extend(a.finish().context("cannot finish annotated video")?);
    }
    if let Some(list) = image_only {
        for (path, mut f) in list {
            f.flush()
                .with_context(|| format!("cannot write {}", path.display()))?;
            files.push(path);
        }
    }
    let seconds = started.elapsed().as_secs_f64();
    let per = |d: Duration| {
        if camera_frames > 0 {
            d.as_secs_f64() * 1e3 / camera_frames as f64
        } else {
            0.0
        }
    };
    let summary = TrackSummary {
        out: args.out.clone(),
        frames,
        cameras: names.len(),
        robots: robots.into_iter().collect(),
        poses,
        seconds,
        frames_per_second: frames as f64 / seconds.max(1e-9),
        detect_ms_per_frame: per(detect),
        decode_ms_per_frame: per(decode),
        dropped_cameras: dropped,
        live_latency: (live_frames > 0).then(|| Latency {
            mean_ms: latency_sum / live_frames as f64,
            max_ms: latency_max,
        }),
        accuracy: match &truth {
            // A robot 20 cm from its true place is another robot, not an error.
            Some(truth) => Some(tracking_accuracy(&tracked, truth, 0.2).with_context(|| {
                "no tracked pose is near the truth (--truth of another video?)"
            })?),
            None => None,
        },
        files,
    };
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
            summary.out.as_ref().map_or_else(|| "image positions only".into(), |p| p.display().to_string())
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
