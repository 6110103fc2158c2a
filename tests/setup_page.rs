//! The cameras' setup page through the real binary and its real server:
//! a short rendered session, `plumelab track setup --view 127.0.0.1:0` in
//! the background, the page in headless Chromium (a camera image with its
//! blobs), a threshold and a mask changed through the page's own routes
//! (the requests its script makes), the blobs drawn changing, and "save"
//! writing the manifest and the mask with the old manifest kept.
//! The blobs the page reports are checked against the detector run here
//! on the same frame read through OpenCV.

use std::io::{BufRead, BufReader};
use std::net::SocketAddr;
use std::path::Path;
use std::process::{Child, Command, Stdio};

use lab::CaptureManifest;
use serde_json::{json, Value};
use tracker::{camera_detector, detect_blobs, Blob, FrameSource};

mod common;
use common::{ok_json, plumelab, s};
#[path = "common/scripted.rs"]
mod scripted;
use scripted::scripted_run;

/// The frame the test looks at.
const FRAME: u64 = 2;

/// One HTTP/1.1 request: the status and the body.
fn http(address: SocketAddr, method: &str, path: &str, body: Option<&Value>) -> (u16, Vec<u8>) {
    let body = body.map(|b| b.to_string()).unwrap_or_default();
    let (status, _, content) = common::http::request(&address.to_string(), method, path, &body);
    (status, content)
}

fn json_of(address: SocketAddr, method: &str, path: &str, body: Option<&Value>) -> Value {
    let (status, content) = http(address, method, path, body);
    let text = String::from_utf8_lossy(&content);
    assert_eq!(status, 200, "{method} {path}: {text}");
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{method} {path}: {e}: {text}"))
}

/// The setup page's process, ended when dropped.
struct Served {
    child: Child,
    address: SocketAddr,
}

impl Drop for Served {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

fn serve(session: &Path) -> Served {
    let mut child = Command::new(env!("CARGO_BIN_EXE_plumelab"))
        .args([
            "track",
            "setup",
            "--session",
            s(session),
            "--view",
            "127.0.0.1:0",
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::inherit())
        .spawn()
        .expect("plumelab runs");
    let mut line = String::new();
    BufReader::new(child.stdout.take().unwrap())
        .read_line(&mut line)
        .unwrap();
    // "setup page of S (6 cameras) on http://127.0.0.1:PORT/ (Ctrl-C ends)"
    let url = line
        .split_whitespace()
        .find(|w| w.starts_with("http://"))
        .unwrap_or_else(|| panic!("no address in {line:?}"));
    let address = url
        .trim_start_matches("http://")
        .trim_end_matches('/')
        .parse()
        .unwrap();
    Served { child, address }
}

/// The blobs of frame `frame` of camera `name`'s input, read here.
fn blobs_here(session: &Path, name: &str, frame: u64, threshold: Option<f64>) -> Vec<Blob> {
    let manifest = CaptureManifest::read(session).unwrap();
    let dir = session.parent().unwrap();
    let mut camera = manifest
        .camera
        .iter()
        .find(|c| c.name == name)
        .unwrap()
        .clone();
    if threshold.is_some() {
        camera.threshold = threshold;
    }
    let mut source = FrameSource::open(&camera.name, &camera.input, dir).unwrap();
    let size = source.size();
    let detector = camera_detector(&camera, dir, size).unwrap();
    for _ in 0..frame {
        source.next_frame().unwrap().unwrap();
    }
    let image = source.next_frame().unwrap().unwrap();
    detect_blobs(&image, &detector)
}

/// The page's LEDs as (colour, x, y, area), against the detector's.
fn same_blobs(page: &Value, here: &[Blob]) {
    let page: Vec<(String, f64, f64, u64)> = page["accepted"]
        .as_array()
        .unwrap()
        .iter()
        .map(|b| {
            (
                b["colour"].as_str().unwrap().to_string(),
                b["x"].as_f64().unwrap(),
                b["y"].as_f64().unwrap(),
                b["area"].as_u64().unwrap(),
            )
        })
        .collect();
    assert_eq!(page.len(), here.len(), "{page:?} against {here:?}");
    for (p, h) in page.iter().zip(here) {
        let colour = format!("{:?}", h.colour).to_lowercase();
        assert_eq!((&p.0, p.3), (&colour, h.area as u64));
        assert!(
            (p.1 - h.x).abs() < 1e-9 && (p.2 - h.y).abs() < 1e-9,
            "{p:?} {h:?}"
        );
    }
}

/// The page at `url` in headless Chromium: its DOM after its script ran
/// (or, with `screenshot`, a PNG of it).
fn chromium_page(browser: &str, url: &str, screenshot: Option<&Path>) -> String {
    let profile = tempfile::tempdir().unwrap();
    let mut args = vec![
        "--headless=new".to_string(),
        "--no-sandbox".into(),
        "--disable-gpu".into(),
        "--hide-scrollbars".into(),
        "--virtual-time-budget=15000".into(),
        "--window-size=1280,900".into(),
        format!("--user-data-dir={}", profile.path().display()),
    ];
    match screenshot {
        Some(file) => args.push(format!("--screenshot={}", file.display())),
        None => args.push("--dump-dom".into()),
    }
    args.push(url.into());
    let run = Command::new(browser)
        .args(&args)
        .output()
        .expect("chromium runs");
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    String::from_utf8_lossy(&run.stdout).into_owned()
}

/// The section of camera `k` in the page's DOM.
fn camera_section(dom: &str, k: usize) -> &str {
    let start = dom
        .find(&format!("id=\"camera-{k}\""))
        .unwrap_or_else(|| panic!("no camera {k} on the page: {dom}"));
    let end = dom[start..].find("</section>").unwrap() + start;
    &dom[start..end]
}

#[test]
fn the_setup_page_shows_the_blobs_changes_them_and_saves_the_manifest() {
    let tmp = tempfile::tempdir().unwrap();
    let script = tmp.path().join("scripted.mcap");
    scripted_run(&script);
    let dir = tmp.path().join("video");
    ok_json(&[
        "sim",
        "video",
        "--run",
        s(&script),
        "--seconds",
        "0.5",
        "--seed",
        "4",
        "--out",
        s(&dir),
        "--json",
    ]);
    let session = dir.join("session.toml");
    let original = std::fs::read_to_string(&session).unwrap();
    let served = serve(&session);
    let address = served.address;

    let summary = json_of(address, "GET", "/api/session", None);
    let cameras = summary["cameras"].as_array().unwrap();
    assert_eq!(cameras.len(), 6);
    assert_eq!(cameras[0]["width"], 1024);
    assert_eq!(cameras[0]["settings"]["threshold"], 60);
    // The camera with the most LEDs in the frame (robots 0 and 1 start
    // under cam2).
    let (k, blobs) = (0..cameras.len())
        .map(|k| {
            (
                k,
                json_of(
                    address,
                    "GET",
                    &format!("/api/cameras/{k}/blobs?frame={FRAME}"),
                    None,
                ),
            )
        })
        .max_by_key(|(_, b)| b["accepted"].as_array().unwrap().len())
        .unwrap();
    let name = cameras[k]["name"].as_str().unwrap().to_string();
    assert_eq!(blobs["frame"], FRAME);
    assert!(
        blobs["red"].as_u64().unwrap() >= 2 && blobs["green"].as_u64().unwrap() >= 2,
        "{blobs}"
    );
    same_blobs(&blobs, &blobs_here(&session, &name, FRAME, None));
    let (status, before_jpeg) = http(
        address,
        "GET",
        &format!("/api/cameras/{k}/image.jpg?frame={FRAME}"),
        None,
    );
    assert_eq!(status, 200);
    assert_eq!(&before_jpeg[..2], &[0xff, 0xd8], "a JPEG");

    let browser = common::chromium::find_chromium();
    let page = format!("http://{address}/?frame={FRAME}");
    match browser {
        Some(browser) => {
            let dom = chromium_page(browser, &page, None);
            let section = camera_section(&dom, k);
            assert!(section.contains(&format!("data-red=\"{}\"", blobs["red"])), "{section}");
            assert!(section.contains(&format!("data-green=\"{}\"", blobs["green"])), "{section}");
            assert!(section.contains("data-loaded=\"1024x768\""), "the camera image shown: {section}");
            let shot = tmp.path().join("setup.png");
            chromium_page(browser, &page, Some(&shot));
            let png = std::fs::read(&shot).unwrap();
            assert!(png.starts_with(b"\x89PNG") && png.len() > 10_000, "a screenshot");
            if let Ok(keep) = std::env::var("PLUMELAB_KEEP_SCREENSHOT") {
                std::fs::copy(&shot, keep).unwrap();
            }
        }
        None => eprintln!("skipped the page in Chromium: chromium is not installed here; `make test` installs it (apt-get install chromium)"),
    }

    // A threshold changed as the page's script changes it.
    let mut settings = cameras[k]["settings"].clone();
    settings["threshold"] = json!(200);
    let changed = json_of(
        address,
        "POST",
        &format!("/api/cameras/{k}/settings?frame={FRAME}"),
        Some(&settings),
    );
    let here = blobs_here(&session, &name, FRAME, Some(200.0));
    same_blobs(&changed, &here);
    assert_ne!(
        changed["accepted"], blobs["accepted"],
        "threshold 200 finds other LEDs than 60"
    );
    let (_, after_jpeg) = http(
        address,
        "GET",
        &format!("/api/cameras/{k}/image.jpg?frame={FRAME}"),
        None,
    );
    assert_ne!(
        after_jpeg, before_jpeg,
        "the image is drawn with the new blobs"
    );
    if let Some(browser) = browser {
        let dom = chromium_page(browser, &page, None);
        let section = camera_section(&dom, k);
        assert!(
            section.contains(&format!("data-red=\"{}\"", changed["red"])),
            "{section}"
        );
        assert!(
            section.contains("data-threshold=\"200\""),
            "the page shows the threshold: {section}"
        );
    }
    // Bad settings are refused by name.
    let mut bad = settings.clone();
    bad["min_area_px"] = json!(9000);
    let (status, said) = http(
        address,
        "POST",
        &format!("/api/cameras/{k}/settings?frame={FRAME}"),
        Some(&bad),
    );
    assert_eq!(status, 400);
    assert!(String::from_utf8_lossy(&said).contains("min_area_px"));

    // A mask over the first LED: it is turned away as masked.
    settings["threshold"] = json!(60);
    json_of(
        address,
        "POST",
        &format!("/api/cameras/{k}/settings?frame={FRAME}"),
        Some(&settings),
    );
    let first = &blobs["accepted"][0];
    let (x, y) = (first["x"].as_f64().unwrap(), first["y"].as_f64().unwrap());
    let masked = json_of(
        address,
        "POST",
        &format!("/api/cameras/{k}/mask?frame={FRAME}"),
        Some(
            &json!({"shapes": [{"kind": "rectangle", "x": x - 6.0, "y": y - 6.0, "width": 12.0, "height": 12.0}]}),
        ),
    );
    assert_eq!(
        masked["accepted"].as_array().unwrap().len() + 1,
        blobs["accepted"].as_array().unwrap().len(),
        "{masked}"
    );
    assert!(masked["rejected"]
        .as_array()
        .unwrap()
        .iter()
        .any(|b| b["reason"] == "masked" && (b["x"].as_f64().unwrap() - x).abs() < 1.0));
    let mut saved_settings = settings.clone();
    saved_settings["threshold"] = json!(200);
    json_of(
        address,
        "POST",
        &format!("/api/cameras/{k}/settings?frame={FRAME}"),
        Some(&saved_settings),
    );

    // Save: the manifest with threshold 200 and the mask, the old one kept.
    let saved = json_of(address, "POST", "/api/save", Some(&json!({})));
    let backup = dir.join("session.toml.bak");
    assert_eq!(saved["backup"].as_str(), Some(s(&backup)));
    assert_eq!(std::fs::read_to_string(&backup).unwrap(), original);
    let manifest = CaptureManifest::read(&session).unwrap();
    let camera = &manifest.camera[k];
    assert_eq!(camera.threshold, Some(200.0));
    assert_eq!(
        camera.mask.as_deref(),
        Some(Path::new(&format!("{name}.mask.png")))
    );
    assert!(manifest
        .camera
        .iter()
        .enumerate()
        .all(|(i, c)| i == k || c.mask.is_none()));
    // The tracker reads the saved settings and mask back: the page's last
    // blobs are the detector's with them.
    let last = json_of(
        address,
        "GET",
        &format!("/api/cameras/{k}/blobs?frame={FRAME}"),
        None,
    );
    same_blobs(&last, &blobs_here(&session, &name, FRAME, None));
    drop(served);

    // `plumelab track` keeps its arguments beside the new subcommand.
    let run = tmp.path().join("run.mcap");
    let tracked = ok_json(&["track", "--session", s(&backup), "--out", s(&run), "--json"]);
    assert_eq!(tracked["frames"], 5);
}

#[test]
fn track_and_track_setup_keep_apart() {
    let missing = plumelab(&["track", "--out", "x.mcap"]);
    assert_eq!(missing.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&missing.stderr).contains("--session <SESSION>"));
    // Tracking's arguments are not setup's, nor the other way round.
    let mixed = plumelab(&["track", "--session", "s.toml", "--out", "x.mcap", "setup"]);
    assert_eq!(
        mixed.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&mixed.stderr)
    );
    let mixed = plumelab(&["track", "setup", "--session", "s.toml", "--out", "x.mcap"]);
    assert_eq!(mixed.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&mixed.stderr).contains("--out"));
    // A manifest that is not there is named.
    let absent = plumelab(&[
        "track",
        "setup",
        "--session",
        "no-such.toml",
        "--view",
        "127.0.0.1:0",
    ]);
    assert_eq!(absent.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&absent.stderr).contains("no-such.toml"));
    let help = plumelab(&["track", "setup", "--help"]);
    let help = String::from_utf8_lossy(&help.stdout);
    assert!(
        help.contains("session.toml.bak") && help.contains("--view"),
        "{help}"
    );
}
