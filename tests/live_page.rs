//! The live page (`--view`) through the real binary and its real server,
//! read in headless Chromium: `plumelab track` on a rendered session
//! shows the robots on the arena with their ids and each camera's
//! thumbnail; `plumelab experiment run --simulate` shows the devices'
//! states and the robot's odor trace. Both keep the page up after the run
//! (`--view-hold`) so that the page read is the whole run's, then Ctrl-C
//! ends the wait.

use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Child, Command, Stdio};

use opencv::core::{Mat, Vector};
use opencv::imgcodecs;
use opencv::prelude::*;
use serde_json::Value;

mod common;
use common::chromium::{find_chromium, open_url_in_chromium};
use common::{ok_json, rehearsal_fixture, s, send_signal};

fn chromium() -> Option<&'static str> {
    let found = find_chromium();
    if found.is_none() {
        eprintln!("skipped: headless Chromium is not installed here; `make test` installs it (apt-get install chromium)");
    }
    found
}

/// The page at `url` once its script has drawn `drawn`: headless
/// Chromium's virtual time can run out before the page's first fetch
/// returns on a loaded machine, so up to three reads; the last is returned
/// whatever it shows, for the assertions to judge.
fn page_once_drawn(url: &str, drawn: &str) -> (String, Vec<String>) {
    for _ in 0..2 {
        let (dom, console) = open_url_in_chromium(url);
        if dom.contains(drawn) {
            return (dom, console);
        }
    }
    open_url_in_chromium(url)
}

/// `plumelab ARGS --view 127.0.0.1:0 --view-hold 600 --json` started,
/// its stderr read line by line.
fn spawn_viewed(args: &[&str]) -> (Child, impl Iterator<Item = String>) {
    let mut child = Command::new(env!("CARGO_BIN_EXE_plumelab"))
        .args(args)
        .args(["--view", "127.0.0.1:0", "--view-hold", "600", "--json"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("plumelab runs");
    let lines = BufReader::new(child.stderr.take().unwrap())
        .lines()
        .map_while(Result::ok);
    (child, lines)
}

/// The page's URL from its line on stderr, then the lines up to the
/// run's end (the page kept up); the lines read.
fn url_and_run_end(lines: &mut impl Iterator<Item = String>) -> (String, Vec<String>) {
    let mut read = Vec::new();
    let mut url = None;
    for line in lines.by_ref() {
        if let Some(u) = line.strip_prefix("live page: ") {
            url = Some(u.trim().to_string());
        }
        let kept = line.starts_with("live page kept up");
        read.push(line);
        if kept {
            break;
        }
    }
    let url = url.unwrap_or_else(|| panic!("no URL printed: {read:#?}"));
    assert!(
        read.iter().any(|l| l.starts_with("live page kept up")),
        "the run did not end with its page kept up: {read:#?}"
    );
    assert!(url.starts_with("http://127.0.0.1:"), "{url}");
    (url, read)
}

/// Ctrl-C ends the page's wait: the command ends as it would have, with
/// its summary on stdout.
fn end_with_ctrl_c(child: Child, lines: impl Iterator<Item = String>) -> Value {
    send_signal(&child, "INT");
    let rest: Vec<String> = lines.collect();
    let out = child.wait_with_output().unwrap();
    assert!(out.status.success(), "{rest:#?}");
    serde_json::from_slice(&out.stdout).unwrap_or_else(|e| panic!("{e}: {rest:#?}"))
}

/// The page's screenshot, read back.
fn screenshot_of(browser: &str, url: &str, dir: &Path) -> Mat {
    let profile = tempfile::tempdir().unwrap();
    let png = dir.join("live.png");
    let out = Command::new(browser)
        .args([
            "--headless=new",
            "--no-sandbox",
            "--disable-gpu",
            "--hide-scrollbars",
            "--virtual-time-budget=10000",
            "--window-size=1280,900",
            &format!("--user-data-dir={}", profile.path().display()),
            &format!("--screenshot={}", png.display()),
            url,
        ])
        .output()
        .expect("chromium runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let image = imgcodecs::imread(s(&png), imgcodecs::IMREAD_COLOR).unwrap();
    assert!(image.cols() >= 1000 && image.rows() >= 800, "{png:?}");
    image
}

/// `(r, g, b)` of an element's inline `background: rgb(R, G, B)`.
fn rgb_after(dom: &str, marker: &str) -> (u8, u8, u8) {
    let rest = &dom[dom.find(marker).unwrap_or_else(|| panic!("no {marker}"))..];
    let rgb = rest
        .split("rgb(")
        .nth(1)
        .and_then(|r| r.split(')').next())
        .unwrap_or_else(|| panic!("no colour after {marker}"));
    let v: Vec<u8> = rgb.split(',').map(|c| c.trim().parse().unwrap()).collect();
    (v[0], v[1], v[2])
}

/// Pixels of `image` (BGR) within 2 of `rgb`, inside `area` (x0, y0, x1, y1).
fn pixels_of(image: &Mat, rgb: (u8, u8, u8), area: (i32, i32, i32, i32)) -> usize {
    let mut n = 0;
    for y in area.1..=area.3 {
        for x in area.0..=area.2 {
            let p = image.at_2d::<opencv::core::Vec3b>(y, x).unwrap();
            let close = |a: u8, b: u8| a.abs_diff(b) <= 2;
            if close(p[2], rgb.0) && close(p[1], rgb.1) && close(p[0], rgb.2) {
                n += 1;
            }
        }
    }
    n
}

/// The bounding box of the pixels of exactly `rgb`.
fn box_of(image: &Mat, rgb: (u8, u8, u8)) -> Option<(i32, i32, i32, i32)> {
    let mut b: Option<(i32, i32, i32, i32)> = None;
    for y in 0..image.rows() {
        for x in 0..image.cols() {
            let p = image.at_2d::<opencv::core::Vec3b>(y, x).unwrap();
            if (p[2], p[1], p[0]) == rgb {
                b = Some(b.map_or((x, y, x, y), |(x0, y0, x1, y1)| {
                    (x0.min(x), y0.min(y), x1.max(x), y1.max(y))
                }));
            }
        }
    }
    b
}

/// How many distinct colours a screenshot has (a blank page has one or two).
fn colours(image: &Mat) -> usize {
    let mut seen = std::collections::BTreeSet::new();
    for y in (0..image.rows()).step_by(3) {
        for x in (0..image.cols()).step_by(3) {
            let p = image.at_2d::<opencv::core::Vec3b>(y, x).unwrap();
            seen.insert((p[0] / 16, p[1] / 16, p[2] / 16));
        }
    }
    seen.len()
}

/// The arena's outline colour on the page (live.css's and live.js's #455a64).
const ARENA_OUTLINE: (u8, u8, u8) = (0x45, 0x5a, 0x64);

#[test]
fn tracking_shows_the_robots_on_the_arena_and_each_cameras_thumbnail() {
    let Some(browser) = chromium() else { return };
    let tmp = tempfile::tempdir().unwrap();
    let video = tmp.path().join("video");
    // Three robots on random walks under the lab's six cameras, 3 s.
    ok_json(&[
        "sim",
        "video",
        "--robots",
        "3",
        "--seconds",
        "3",
        "--fps",
        "10",
        "--seed",
        "4",
        "--out",
        s(&video),
        "--json",
    ]);
    let run = tmp.path().join("tracked.mcap");
    let (child, mut lines) = spawn_viewed(&[
        "track",
        "--session",
        s(&video.join("session.toml")),
        "--out",
        s(&run),
        "--robots",
        "11,12,13",
    ]);
    let (url, _) = url_and_run_end(&mut lines);

    // The page's thumbnails are JPEGs of the cameras' frames.
    let (_, head, body) = common::http::request(&url, "GET", "/camera/0", "");
    assert!(head.starts_with("HTTP/1.1 200"), "{head}");
    assert!(head.to_ascii_lowercase().contains("image/jpeg"), "{head}");
    let thumbnail =
        imgcodecs::imdecode(&Vector::<u8>::from_slice(&body), imgcodecs::IMREAD_COLOR).unwrap();
    // The lab's 1024x768 cameras, shrunk to 320 pixels across.
    assert_eq!((thumbnail.cols(), thumbnail.rows()), (320, 240));

    let (dom, console) = open_url_in_chromium(&url);
    assert!(console.is_empty(), "console: {console:?}");
    for id in [11, 12, 13] {
        assert!(
            dom.contains(&format!("data-robot=\"{id}\"")),
            "robot {id} is not on the page: {dom}"
        );
    }
    // Six cameras, each with a thumbnail that loaded.
    let loaded = dom.matches("data-loaded=\"true\"").count();
    assert_eq!(loaded, 6, "{dom}");
    assert!(dom.contains("cam1"), "{dom}");
    assert!(dom.contains("frames/s"), "{dom}");

    // The screenshot: the arena drawn, each robot's colour (the legend's)
    // inside it.
    let image = screenshot_of(browser, &url, tmp.path());
    assert!(colours(&image) > 20, "the page looks blank");
    let arena = box_of(&image, ARENA_OUTLINE).expect("the arena's outline is drawn");
    assert!(
        arena.2 - arena.0 > 400 && arena.3 - arena.1 > 80,
        "{arena:?}"
    );
    for id in [11, 12, 13] {
        let colour = rgb_after(&dom, &format!("data-robot=\"{id}\""));
        let n = pixels_of(&image, colour, arena);
        assert!(n > 60, "robot {id} ({colour:?}): {n} pixels on the arena");
    }

    let summary = end_with_ctrl_c(child, lines);
    // Every frame of the video was recorded (the page watched, never drove).
    let truth = std::fs::read_to_string(video.join("truth.csv")).unwrap();
    let frames: std::collections::BTreeSet<&str> = truth
        .lines()
        .skip(1)
        .filter_map(|l| l.split(',').next())
        .collect();
    assert_eq!(summary["frames"], frames.len(), "{summary}");
    assert_eq!(summary["cameras"], 6, "{summary}");
}

#[test]
fn an_experiment_run_shows_the_devices_and_the_robots_odor_trace() {
    if chromium().is_none() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let config = rehearsal_fixture(dir.path(), 2.0, Some(3.0));
    let (child, mut lines) =
        spawn_viewed(&["experiment", "run", "--config", s(&config), "--simulate"]);
    let (url, _) = url_and_run_end(&mut lines);
    let (dom, console) = page_once_drawn(&url, "id=\"pump\" data-running=");
    assert!(console.is_empty(), "console: {console:?}");
    // The devices after the run: the pump left as configured (stopped),
    // the trigger disabled after its pulses.
    assert!(dom.contains("id=\"pump\" data-running=\"false\""), "{dom}");
    assert!(
        dom.contains("id=\"trigger\" data-enabled=\"false\""),
        "{dom}"
    );
    let pulses: u64 = dom
        .split(" pulses")
        .next()
        .and_then(|d| d.rsplit(", ").next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("no pulse count: {dom}"));
    // The robot's odor trace: its readings from the fresh-air baseline on.
    let odor_points: usize = dom
        .split("class=\"trace\" data-robot=\"1\" data-odor-points=\"")
        .nth(1)
        .and_then(|r| r.split('"').next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("no odor trace of robot 1: {dom}"));
    assert!(dom.contains("data-robot=\"1\""), "{dom}");
    assert!(dom.contains("finished: "), "{dom}");

    assert!(pulses > 0, "{dom}");
    let summary = end_with_ctrl_c(child, lines);
    let run = datasets::runlog::read_run(
        summary["run_file"].as_str().unwrap(),
        datasets::runlog::ReadMode::Strict,
    )
    .unwrap()
    .run;
    // Every odor reading of the run is on the trace (fewer than it keeps).
    assert_eq!(odor_points, run.odor.len(), "{summary}");
}
