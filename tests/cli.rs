//! End-to-end: the `plumelab` binary on real files, and third-party readers
//! (pandas, pyarrow, DuckDB, the MCAP reference reader) on what it writes.

use std::path::{Path, PathBuf};
use std::process::Command;

use serde_json::Value;

mod common;
use common::{fails, ok_json, plumelab, s};

/// The runs of the file-format tests: one fixture, shared with the
/// `datasets` crate's own tests.
#[path = "../datasets/tests/common/fixture.rs"]
mod fixture;

/// Twelve fixture runs (three configurations) as run files, exported
/// to Parquet with `datasets export`: what the file-format tests read.
fn demo(dir: &Path) -> Value {
    let runs_dir = dir.join("demo/runs");
    std::fs::create_dir_all(&runs_dir).unwrap();
    let mut poses = 0;
    let mut runs = Vec::new();
    let campaign =
        (0..fixture::CONFIGURATIONS.len()).flat_map(|c| (0..4).map(move |i| fixture::run(c, i)));
    for run in campaign {
        let path = runs_dir.join(format!(
            "{}.{}",
            run.metadata.run_id,
            datasets::runlog::EXTENSION
        ));
        datasets::runlog::write_run(&path, &run, Default::default()).unwrap();
        poses += run.poses.len();
        runs.push(run);
    }
    let parquet = dir.join("demo/parquet");
    ok_json(&[
        "datasets",
        "export",
        s(&runs_dir),
        "--format",
        "parquet",
        "--out",
        s(&parquet),
        "--json",
    ]);
    // The export reads back as the runs, partition by partition.
    let mut back = datasets::tables::read_parquet_tables(&parquet).unwrap();
    let key = |r: &datasets::Run| (r.metadata.configuration.clone(), r.metadata.run_id.clone());
    back.sort_by_key(key);
    runs.sort_by_key(key);
    serde_json::json!({
        "runs": runs.len(),
        "run_files": runs_dir,
        "parquet": parquet,
        "samples": { "poses": poses },
        "parquet_round_trip_exact": back == runs,
    })
}

#[test]
fn help_lists_every_subcommand() {
    let out = plumelab(&["help"]);
    let text = String::from_utf8_lossy(&out.stdout);
    for cmd in [
        "demo",
        "datasets",
        "devices",
        "sim",
        "calib",
        "analyze",
        "track",
        "experiment",
    ] {
        assert!(text.contains(cmd), "{text}");
    }
    let out = plumelab(&["datasets", "--help"]);
    let text = String::from_utf8_lossy(&out.stdout);
    for cmd in ["info", "validate", "export", "import", "recover"] {
        assert!(
            text.lines().any(|l| l.trim_start().starts_with(cmd)),
            "{cmd} missing in {text}"
        );
    }
    for args in [
        &["datasets", "info", "--help"][..],
        &["datasets", "import", "swistrack", "--help"],
        &["demo", "--help"],
        &["track", "--help"],
        &["calib", "rose", "--help"],
        &["sim", "video", "--help"],
        &["sim", "rose", "--help"],
    ] {
        assert!(plumelab(args).status.success(), "{args:?}");
    }
}

#[test]
fn demo_info_validate_and_third_party_readers() {
    let dir = tempfile::tempdir().unwrap();
    let summary = demo(dir.path());
    assert_eq!(summary["parquet_round_trip_exact"], true);
    assert_eq!(summary["runs"], 12);
    let runs_dir = PathBuf::from(summary["run_files"].as_str().unwrap());
    let parquet = PathBuf::from(summary["parquet"].as_str().unwrap());

    let info = ok_json(&["datasets", "info", s(&runs_dir), "--json"]);
    assert_eq!(info["runs"], 12);
    assert_eq!(info["samples"]["poses"], summary["samples"]["poses"]);
    let rate = info["run_info"][0]["streams"][0]["rate_hz"]
        .as_f64()
        .unwrap();
    assert!((rate - 10.0).abs() < 1e-6, "pose rate {rate}");

    // The exported tables read as the same dataset.
    let from_tables = ok_json(&["datasets", "info", s(&parquet), "--json"]);
    assert_eq!(from_tables["samples"], info["samples"]);
    assert_eq!(
        plumelab(&["datasets", "validate", s(&runs_dir)])
            .status
            .code(),
        Some(0)
    );

    let mut messages = serde_json::Map::new();
    for r in info["run_info"].as_array().unwrap().iter().take(3) {
        let file = Path::new(r["source"].as_str().unwrap())
            .file_name()
            .unwrap()
            .to_str()
            .unwrap()
            .to_string();
        let mut topics = serde_json::Map::new();
        for st in r["streams"].as_array().unwrap() {
            if st["samples"].as_u64().unwrap() > 0 {
                topics.insert(
                    format!("/{}", st["stream"].as_str().unwrap()),
                    st["samples"].clone(),
                );
            }
        }
        messages.insert(file, Value::Object(topics));
    }
    let expected = serde_json::json!({
        "runs": 12,
        "poses": info["samples"]["poses"],
        "configurations": info["configurations"].as_object().unwrap().keys().collect::<Vec<_>>(),
        "messages_per_file": messages,
    });
    let expected_path = dir.path().join("expected.json");
    std::fs::write(&expected_path, expected.to_string()).unwrap();
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/interop/check_interop.py");
    let out = Command::new("python3")
        .args([s(&script), s(&parquet), s(&runs_dir), s(&expected_path)])
        .output()
        .expect("python3 runs");
    assert!(
        out.status.success(),
        "third-party readers failed (install them with `make test-deps`): {}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn parquet_back_to_mcap_gives_the_same_runs() {
    let dir = tempfile::tempdir().unwrap();
    let summary = demo(dir.path());
    let parquet = summary["parquet"].as_str().unwrap();
    let back = dir.path().join("back");
    let out = ok_json(&[
        "datasets",
        "export",
        parquet,
        "--format",
        "mcap",
        "--out",
        s(&back),
        "--json",
    ]);
    assert_eq!(out["runs"], 12);
    for file in std::fs::read_dir(summary["run_files"].as_str().unwrap()).unwrap() {
        let original = file.unwrap().path();
        let copy = back.join(original.file_name().unwrap());
        let a = datasets::runlog::read_run(&original, datasets::runlog::ReadMode::Strict).unwrap();
        let b = datasets::runlog::read_run(&copy, datasets::runlog::ReadMode::Strict).unwrap();
        assert_eq!(a.run, b.run, "{}", original.display());
    }
}

#[test]
fn validate_exits_1_and_locates_each_error() {
    let dir = tempfile::tempdir().unwrap();
    let mut run = fixture::run(0, 1);
    run.poses[17].x = f64::NAN;
    run.odor[30].t = -1.0;
    let path = dir.path().join("bad.mcap");
    datasets::runlog::write_run(&path, &run, Default::default()).unwrap();
    let out = plumelab(&["datasets", "validate", s(dir.path()), "--json"]);
    assert_eq!(
        out.status.code(),
        Some(1),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let report: Value = serde_json::from_slice(&out.stdout).unwrap();
    let findings = report["findings"].as_array().unwrap();
    let has = |check: &str, stream: &str, index: u64| {
        findings.iter().any(|f| {
            f["check"] == check
                && f["stream"] == stream
                && f["index"] == index
                && f["file"] == s(&path)
                && f["run_id"] == run.metadata.run_id.as_str()
        })
    };
    assert!(has("not_finite", "poses", 17), "{findings:#?}");
    assert!(has("negative_time", "odor", 30), "{findings:#?}");
    // Human output names the same place.
    let text =
        String::from_utf8_lossy(&plumelab(&["datasets", "validate", s(&path)]).stdout).to_string();
    assert!(
        text.contains(&format!(
            "error: {}: run {}: poses[17]: x is NaN",
            s(&path),
            run.metadata.run_id
        )),
        "{text}"
    );
}

#[test]
fn a_cut_recording_is_reported_and_recovered() {
    let dir = tempfile::tempdir().unwrap();
    let run = fixture::run(2, 0);
    let full = dir.path().join("full.mcap");
    // Small chunks, as a live recording closes one every second.
    let options = datasets::runlog::WriterOptions {
        chunk_size: 16 << 10,
        ..Default::default()
    };
    datasets::runlog::write_run(&full, &run, options).unwrap();
    let bytes = std::fs::read(&full).unwrap();
    let cut_dir = dir.path().join("cut");
    std::fs::create_dir(&cut_dir).unwrap();
    let cut = cut_dir.join("cut.mcap");
    std::fs::write(&cut, &bytes[..bytes.len() * 2 / 3]).unwrap();

    let info = ok_json(&["datasets", "info", s(&cut), "--json"]);
    let damage = info["run_info"][0]["damage"].as_str().unwrap();
    assert!(
        damage.contains("file is cut short") && damage.contains("samples recovered"),
        "{damage}"
    );
    assert_eq!(
        plumelab(&["datasets", "validate", s(&cut)]).status.code(),
        Some(1)
    );

    let fixed = dir.path().join("fixed.mcap");
    let report = ok_json(&["datasets", "recover", s(&cut), s(&fixed), "--json"]);
    assert_eq!(report["finished"], false);
    assert_eq!(report["outcome"]["kind"], "aborted");
    let back = datasets::runlog::read_run(&fixed, datasets::runlog::ReadMode::Strict).unwrap();
    assert!(back.finished && back.damage.is_none());
    let n = back.run.poses.len();
    assert!(n > 0 && n < run.poses.len());
    assert_eq!(back.run.poses, run.poses[..n]);
    assert!(back.run.metadata.outcome.reason.contains("recovered"));
    assert_eq!(
        plumelab(&["datasets", "validate", s(&fixed)]).status.code(),
        Some(0)
    );
    // Recover never overwrites its input.
    assert_eq!(
        plumelab(&["datasets", "recover", s(&cut), s(&cut)])
            .status
            .code(),
        Some(2)
    );
}

#[test]
fn swistrack_import_to_runs() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("trial-3.nmea");
    let mut text = String::new();
    for f in 0..50 {
        text += &nmea::Sentence::new("FRAMENUMBER", [f.to_string()]).encode();
        let x = format!("{:.4}", 14.0 - 0.01 * f as f64);
        text += &nmea::Sentence::new(
            "PARTICLE",
            ["1", "10", "20", x.as_str(), "2.0", "30", "3.14", "0.9"],
        )
        .encode();
    }
    std::fs::write(&log, text).unwrap();
    let out = dir.path().join("runs");
    let report = ok_json(&[
        "datasets",
        "import",
        "swistrack",
        s(&log),
        "--out",
        s(&out),
        "--frame-rate",
        "10",
        "--arena",
        "16x4",
        "--json",
    ]);
    assert_eq!(report[0]["particles"], 50);
    let run =
        datasets::runlog::read_run(out.join("trial-3.mcap"), datasets::runlog::ReadMode::Strict)
            .unwrap()
            .run;
    assert_eq!(run.poses.len(), 50);
    assert_eq!(run.metadata.arena.length_m, 16.0);
    assert!((run.metadata.duration_s - 4.9).abs() < 1e-12);
    // Bad input: exit 2 and the file and line in the message.
    std::fs::write(&log, "$FRAMENUMBER,1\n$PARTICLE,1,2\n").unwrap();
    let bad = plumelab(&["datasets", "import", "swistrack", s(&log), "--out", s(&out)]);
    assert_eq!(bad.status.code(), Some(2));
    let msg = String::from_utf8_lossy(&bad.stderr);
    assert!(msg.contains("trial-3.nmea:2"), "{msg}");

    // The lab's per-track files of one recording: one run, the tracks its robots.
    let header = "%Frame Number\tx (image)\ty (image)\tx (world)\ty (world)\tArea\tOrientation\tCompactness\tTimeStamp (ms)\n";
    for (track, y) in [(3, "1.5"), (7, "2.5")] {
        let mut text = String::from(header);
        for f in 0..20 {
            let x = format!("{}", 14.0 - 0.01 * f as f64);
            text += &format!(
                "{f}\t10\t20\t{x}\t{y}\t30\t3.14\t0.9\t{}\n",
                1_263_562_512_345i64 + 100 * f
            );
        }
        std::fs::write(dir.path().join(format!("run12_{track:08}.txt")), text).unwrap();
    }
    let report = ok_json(&[
        "datasets",
        "import",
        "swistrack",
        s(&dir.path().join("run12_00000003.txt")),
        s(&dir.path().join("run12_00000007.txt")),
        "--out",
        s(&out),
        "--json",
    ]);
    assert_eq!(report.as_array().unwrap().len(), 1, "{report}");
    assert_eq!(report[0]["robots"], serde_json::json!([3, 7]));
    let run =
        datasets::runlog::read_run(out.join("run12.mcap"), datasets::runlog::ReadMode::Strict)
            .unwrap()
            .run;
    assert_eq!(run.poses.len(), 40);
    assert!((run.metadata.duration_s - 1.9).abs() < 1e-9);
}

#[test]
fn unreadable_input_gives_a_plain_error() {
    let out = plumelab(&["datasets", "info", "/nonexistent/runs"]);
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(
        String::from_utf8_lossy(&out.stderr).trim(),
        "error: /nonexistent/runs does not exist"
    );
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("x.mcap");
    std::fs::write(&f, b"not mcap").unwrap();
    let out = plumelab(&["datasets", "info", s(&f)]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("is not an MCAP file"));
}

#[test]
fn devices_against_an_emulator_process() {
    use std::io::{BufRead, BufReader};
    use std::process::Stdio;
    let mut emulator = Command::new(env!("CARGO_BIN_EXE_plumelab"))
        .args([
            "devices",
            "emulate",
            "pump",
            "--json",
            "--faults",
            "drop=0.05,corrupt=0.05",
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut line = String::new();
    BufReader::new(emulator.stdout.take().unwrap())
        .read_line(&mut line)
        .unwrap();
    let started: Value = serde_json::from_str(&line).unwrap();
    let port = started["path"].as_str().unwrap().to_string();
    let dir = tempfile::tempdir().unwrap();
    let cal = dir.path().join("flow.toml");
    std::fs::write(&cal, "points = [[0, 0.0], [50, 1.0], [100, 2.4]]\n").unwrap();
    let state = ok_json(&[
        "devices",
        "pump",
        "--port",
        &port,
        "set",
        "1.2",
        "--calibration",
        s(&cal),
        "--json",
    ]);
    assert_eq!(state["running"], true);
    // 1.2 l/min lies 0.2/1.4 of the way from 50 % to 100 %.
    assert_eq!(state["speed_permille"], 571);
    let state = ok_json(&["devices", "pump", "--port", &port, "status", "--json"]);
    assert_eq!(state["speed_permille"], 571);
    // A refused value: exit 2, the pump is stopped, and the message says why.
    let out = plumelab(&["devices", "pump", "--port", &port, "set-speed", "140"]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("outside 0..100") && err.contains("safe state"),
        "{err}"
    );
    assert_eq!(
        ok_json(&["devices", "pump", "--port", &port, "status", "--json"])["running"],
        false
    );
    // Ctrl-C ends the emulator cleanly with a summary.
    nix_kill_int(emulator.id());
    let status = emulator.wait().unwrap();
    assert!(status.success());
    let mut summary = String::new();
    std::io::Read::read_to_string(&mut emulator.stderr.take().unwrap(), &mut summary).unwrap();
    assert!(summary.contains("commands"), "{summary}");
}

fn nix_kill_int(pid: u32) {
    let status = Command::new("kill")
        .args(["-INT", &pid.to_string()])
        .status()
        .unwrap();
    assert!(status.success());
}

#[test]
fn ctrl_c_during_sync_leaves_the_trigger_disabled() {
    use std::io::{BufRead, BufReader};
    use std::process::Stdio;
    let mut emulator = Command::new(env!("CARGO_BIN_EXE_plumelab"))
        .args(["devices", "emulate", "trigger-box"])
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let mut port = String::new();
    BufReader::new(emulator.stdout.take().unwrap())
        .read_line(&mut port)
        .unwrap();
    let port = port.trim().to_string();
    ok_json(&["devices", "trigger", "--port", &port, "enable", "--json"]);
    let mut sync = Command::new(env!("CARGO_BIN_EXE_plumelab"))
        .args([
            "devices",
            "trigger",
            "--port",
            &port,
            "sync",
            "--interval",
            "66",
            "--wait-ready",
            "30",
        ])
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Interrupt once it says it is waiting for the cameras.
    let mut stderr = BufReader::new(sync.stderr.take().unwrap());
    let mut line = String::new();
    while !line.contains("waiting") {
        line.clear();
        assert!(
            stderr.read_line(&mut line).unwrap() > 0,
            "sync ended before waiting"
        );
    }
    nix_kill_int(sync.id());
    let mut rest = String::new();
    std::io::Read::read_to_string(&mut stderr, &mut rest).unwrap();
    let status = sync.wait().unwrap();
    assert_eq!(status.code(), Some(130), "{rest}");
    assert!(rest.contains("safe state"), "{rest}");
    let state = ok_json(&["devices", "trigger", "--port", &port, "status", "--json"]);
    assert_eq!(state["enabled"], false);
    assert_eq!(state["interval_ms"], 100, "the interval was never set");
    nix_kill_int(emulator.id());
    assert!(emulator.wait().unwrap().success());
}

#[test]
fn sim_runs_to_a_dataset_then_info_validate_and_plots() {
    let dir = tempfile::tempdir().unwrap();
    let sweep = dir.path().join("sweep.toml");
    std::fs::write(
        &sweep,
        r#"
name = "cli"
seed = 4
runs_per_configuration = 3
[[configuration]]
label = "spiral"
algorithm = { kind = "surge-spiral", d_gap_m = 0.222, d_lost_m = 0.614 }
[[configuration]]
label = "cast"
algorithm = { kind = "surge-cast", d_cast_m = 0.4, d_lost_m = 0.614 }
"#,
    )
    .unwrap();
    let out = dir.path().join("runs");
    let plots = dir.path().join("plots");
    let summary = ok_json(&[
        "sim",
        "runs",
        "--config",
        s(&sweep),
        "--out",
        s(&out),
        "--jobs",
        "2",
        "--plot",
        s(&plots),
        "--json",
    ]);
    assert_eq!(summary["runs"], 6);
    assert_eq!(summary["configurations"].as_array().unwrap().len(), 2);
    assert!(out.join("spiral/spiral-001.mcap").is_file());
    assert!(plots.join("success-rate.svg").is_file() && plots.join("success-rate.png").is_file());
    let info = ok_json(&["datasets", "info", s(&out), "--json"]);
    assert_eq!(info["runs"], 6, "{info}");
    let report = ok_json(&["datasets", "validate", s(&out), "--json"]);
    assert_eq!(report["errors"], 0, "{report}");

    // One run replayed alone is the same file.
    let again = dir.path().join("again");
    ok_json(&[
        "sim",
        "runs",
        "--config",
        s(&sweep),
        "--out",
        s(&again),
        "--only",
        "cast-002",
        "--json",
    ]);
    assert_eq!(
        std::fs::read(out.join("cast/cast-002.mcap")).unwrap(),
        std::fs::read(again.join("cast/cast-002.mcap")).unwrap()
    );
    assert!(!again.join("cast/cast-001.mcap").exists());

    let plan = ok_json(&[
        "sim",
        "runs",
        "--config",
        s(&sweep),
        "--out",
        s(&again),
        "--plan",
        "--json",
    ]);
    assert_eq!(plan.as_array().unwrap().len(), 6);

    let profile = ok_json(&[
        "sim",
        "plume",
        "--config",
        s(&sweep),
        "--duration-s",
        "30",
        "--plot",
        s(&plots),
        "--json",
    ]);
    assert!(profile["width_m"].as_f64().unwrap() > 0.2);
    assert!(plots.join("concentration.png").is_file() && plots.join("plume-profile.svg").is_file());

    // Errors name the file and the field.
    std::fs::write(&sweep, "name = \"x\"\nseed = 1\n[[configuration]]\nlabel = \"a\"\nalgorithm = { kind = \"casting\", beta_deg = 5.0 }\n").unwrap();
    let bad = plumelab(&["sim", "runs", "--config", s(&sweep), "--out", s(&again)]);
    assert_eq!(bad.status.code(), Some(2));
    let err = String::from_utf8_lossy(&bad.stderr);
    assert!(
        err.contains("sweep.toml") && err.contains("d_lost_m"),
        "{err}"
    );
    let bad = plumelab(&[
        "sim",
        "runs",
        "--config",
        s(&dir.path().join("missing.toml")),
        "--out",
        s(&again),
    ]);
    assert_eq!(bad.status.code(), Some(2));
}

#[test]
fn calib_tsai_fits_a_points_file_and_exports_swistrack_xml() {
    let dir = tempfile::tempdir().unwrap();
    // A lens of one radial term: what SwisTrack's XML holds (the lab's
    // have two, `calib_tsai_fits_two_radial_terms_...`).
    let mut camera = synth::tilted_lab_camera();
    camera.params.kappa2 = 0.0;
    let height = format!("{}", camera.params.lens_height());
    let points = calib::synthetic::point_pairs(&camera, 600, 0.05, 0.5, 21);
    let mut text = String::from("x_image,y_image,x_world,y_world\n");
    for p in &points {
        text += &format!("{},{},{},{}\n", p.image.0, p.image.1, p.world.0, p.world.1);
    }
    let file = dir.path().join("points.csv");
    std::fs::write(&file, text).unwrap();
    let out = dir.path().join("camera.toml");
    let xml = dir.path().join("camera.xml");
    let plots = dir.path().join("plots");
    let summary = ok_json(&[
        "calib",
        "tsai",
        "--points",
        s(&file),
        "--image-size",
        "1024x768",
        "--pixel-size-mm",
        "0.0046",
        "--focal-mm",
        "1.8",
        "--camera-height-m",
        &height,
        "--marker-height-m",
        "0.05",
        "--seed",
        "3",
        "--plot",
        s(&plots),
        "--export-swistrack",
        s(&xml),
        "--out",
        s(&out),
        "--json",
    ]);
    for key in [
        "points",
        "mean_world_error_m",
        "rms_world_error_m",
        "max_world_error_m",
        "rms_reprojection_px",
        "seconds",
    ] {
        assert!(summary[key].is_number(), "{key}: {summary}");
    }
    assert_eq!(summary["points"], 600);
    assert!(summary["rms_reprojection_px"].as_f64().unwrap() < 1.0);
    assert!(summary["rms_world_error_m"].as_f64().unwrap() < 0.005);
    assert_eq!(summary["parameters"]["tz"]["fixed"], true);
    for name in [
        "rx", "ry", "rz", "tx", "ty", "f", "kappa1", "cx", "cy", "sx",
    ] {
        assert!(
            summary["parameters"][name]["sd"].as_f64().unwrap() > 0.0,
            "{name}"
        );
    }
    let f = summary["parameters"]["f"]["value"].as_f64().unwrap();
    assert!((f - 1.8).abs() < 0.02, "{f}");
    let saved = calib::tsai::CalibrationFile::read(&out).unwrap();
    assert_eq!(saved.parameters.f, f);
    let xml_text = std::fs::read_to_string(&xml).unwrap();
    assert!(xml_text.contains("<calibration>") && xml_text.contains("<aa>"));
    for stem in ["residuals", "error-histogram", "error-vs-radius"] {
        assert!(
            plots.join(format!("{stem}.svg")).is_file()
                && plots.join(format!("{stem}.png")).is_file()
        );
    }
    // The exported XML imports back to the same mapping.
    let imported = dir.path().join("imported.toml");
    ok_json(&[
        "calib",
        "import-swistrack",
        s(&xml),
        "--image-size",
        "1024x768",
        "--out",
        s(&imported),
        "--json",
    ]);
    let a = saved.camera();
    let b = calib::tsai::CalibrationFile::read(&imported)
        .unwrap()
        .camera();
    for (u, v) in [(0.0, 0.0), (512.0, 384.0), (1000.0, 700.0)] {
        let (pa, pb) = (
            a.image_to_world(u, v, 0.0).unwrap(),
            b.image_to_world(u, v, 0.0).unwrap(),
        );
        assert!(
            (pa.0 - pb.0).abs() < 1e-9 && (pa.1 - pb.1).abs() < 1e-9,
            "{pa:?} {pb:?}"
        );
    }
    // Without a scale the command explains what to state.
    let bad = plumelab(&["calib", "tsai", "--points", s(&file), "--out", s(&out)]);
    assert_eq!(bad.status.code(), Some(2));
    let err = String::from_utf8_lossy(&bad.stderr);
    assert!(
        err.contains("points.csv") && err.contains("--camera-height-m"),
        "{err}"
    );
    std::fs::write(&file, "1 2 3 4\n5 6 seven 8\n").unwrap();
    let bad = plumelab(&[
        "calib",
        "tsai",
        "--points",
        s(&file),
        "--focal-mm",
        "1.8",
        "--out",
        s(&out),
    ]);
    let err = String::from_utf8_lossy(&bad.stderr);
    assert!(
        err.contains("points.csv:2") && err.contains("x_world"),
        "{err}"
    );
}

#[test]
fn analyze_simulated_runs_to_tables_figures_and_report() {
    let dir = tempfile::tempdir().unwrap();
    let sweep = dir.path().join("sweep.toml");
    std::fs::write(
        &sweep,
        r#"
name = "analyze"
seed = 5
runs_per_configuration = 6
[defaults]
algorithm = { kind = "surge-cast", d_cast_m = 0.4, d_lost_m = 0.614 }
[[configuration]]
label = "single"
[[configuration]]
label = "pair"
team = { size = 2 }
[[configuration]]
label = "casting"
algorithm = { kind = "casting", beta_deg = 30.0, d_lost_m = 0.614 }
"#,
    )
    .unwrap();
    let runs = dir.path().join("runs");
    ok_json(&[
        "sim",
        "runs",
        "--config",
        s(&sweep),
        "--out",
        s(&runs),
        "--json",
    ]);
    let out = dir.path().join("analysis");
    let result = ok_json(&[
        "analyze",
        s(&runs),
        "--out",
        s(&out),
        "--resamples",
        "999",
        "--team-samples",
        "5000",
        "--seed",
        "2",
        "--json",
    ]);
    let configurations = result["configurations"].as_array().unwrap();
    assert_eq!(configurations.len(), 3);
    for c in configurations {
        for key in [
            "configuration",
            "runs",
            "successes",
            "success_rate",
            "success_rate_ci",
            "distance_overhead_mean",
            "distance_overhead_ci",
            "travelled_distance_mean_m",
            "time_to_target_mean_s",
            "ratio_in_plume_mean",
            "upwind_speed_mean_m_s",
            "mean_speed_m_s",
        ] {
            assert!(c.get(key).is_some(), "{key} missing in {c}");
        }
        assert_eq!(c["runs"], 6);
    }
    let casting = configurations
        .iter()
        .find(|c| c["configuration"] == "casting")
        .unwrap();
    let methods: Vec<&str> = casting["distance_overhead_ci"]
        .as_array()
        .unwrap()
        .iter()
        .map(|i| i["method"].as_str().unwrap())
        .collect();
    assert_eq!(
        methods,
        ["t", "exponential", "bootstrap-percentile", "bootstrap-bca"],
        "{casting}"
    );
    // The team of two is set against the single robot's expectation.
    let checks = result["team_checks"].as_array().unwrap();
    assert_eq!(checks.len(), 1, "{result}");
    assert_eq!(checks[0]["single"], "single");
    assert_eq!(checks[0]["team"], "pair");
    for f in [
        "report.html",
        "runs.csv",
        "configurations.csv",
        "comparisons.csv",
        "teams.csv",
        "analysis.json",
        "figures/distance-overhead.svg",
        "figures/success-rate.png",
        "figures/distance-overhead-boxes.svg",
        "figures/trajectories.png",
        "figures/teams.svg",
    ] {
        assert!(out.join(f).is_file(), "{f}");
    }
    let runs_csv = std::fs::read_to_string(out.join("runs.csv")).unwrap();
    assert_eq!(runs_csv.lines().count(), 1 + 18);
    // The Parquet tables hold what the CSVs hold, typed.
    use polars::prelude::*;
    let read = |name: &str| {
        ParquetReader::new(std::fs::File::open(out.join(name)).unwrap())
            .finish()
            .unwrap()
    };
    let runs_pq = read("runs.parquet");
    assert_eq!(runs_pq.height(), 18);
    let ids = runs_pq.column("run_id").unwrap().str().unwrap().clone();
    let d_o = runs_pq
        .column("distance_overhead")
        .unwrap()
        .f64()
        .unwrap()
        .clone();
    for (k, line) in runs_csv.lines().skip(1).enumerate() {
        let fields: Vec<&str> = line.split(',').collect();
        assert_eq!(Some(fields[0]), ids.get(k));
        assert_eq!(fields[7].parse::<f64>().ok(), d_o.get(k), "{line}");
    }
    assert_eq!(
        runs_pq.column("success").unwrap().dtype(),
        &DataType::Boolean
    );
    let configurations_pq = read("configurations.parquet");
    let csv_rows = std::fs::read_to_string(out.join("configurations.csv"))
        .unwrap()
        .lines()
        .count()
        - 1;
    assert_eq!(configurations_pq.height(), csv_rows);
    assert_eq!(
        configurations_pq.column("runs").unwrap().dtype(),
        &DataType::UInt64
    );
    // A subset of runs by any run column (polars SQL), from run files and
    // from the exported Parquet tables alike.
    let parquet = dir.path().join("parquet");
    ok_json(&[
        "datasets",
        "export",
        s(&runs),
        "--format",
        "parquet",
        "--out",
        s(&parquet),
        "--json",
    ]);
    for source in [&runs, &parquet] {
        let subset = ok_json(&[
            "analyze",
            s(source),
            "--out",
            s(&dir.path().join("subset")),
            "--where",
            "algorithm = 'casting' OR configuration = 'pair'",
            "--resamples",
            "999",
            "--team-samples",
            "5000",
            "--seed",
            "2",
            "--json",
        ]);
        let names: Vec<&str> = subset["configurations"]
            .as_array()
            .unwrap()
            .iter()
            .map(|c| c["configuration"].as_str().unwrap())
            .collect();
        assert_eq!(names, ["casting", "pair"], "{source:?}");
        assert_eq!(subset["runs"], 12);
        let full = configurations
            .iter()
            .find(|c| c["configuration"] == "casting")
            .unwrap();
        let part = subset["configurations"]
            .as_array()
            .unwrap()
            .iter()
            .find(|c| c["configuration"] == "casting")
            .unwrap();
        assert_eq!(
            full["distance_overhead_mean"],
            part["distance_overhead_mean"]
        );
    }
    let numeric = ok_json(&[
        "analyze",
        s(&runs),
        "--out",
        s(&dir.path().join("subset")),
        "--where",
        "param_d_lost > 0.6 AND success",
        "--json",
    ]);
    assert!(numeric["runs"].as_u64().unwrap() > 0);
    // A condition that cannot be evaluated names itself and why.
    let e = fails(&[
        "analyze",
        s(&runs),
        "--out",
        s(&out),
        "--where",
        "algorithm = = 'x'",
    ]);
    assert!(e.contains("--where 'algorithm = = 'x''"), "{e}");
    let e = fails(&[
        "analyze",
        s(&runs),
        "--out",
        s(&out),
        "--where",
        "no_such_column > 1",
    ]);
    assert!(
        e.contains("no_such_column") && e.contains("param_NAME"),
        "{e}"
    );
    // Bad options are refused.
    let bad = plumelab(&[
        "analyze",
        s(&runs),
        "--out",
        s(&out),
        "--smoothing",
        "median",
    ]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("moving-average:K"));
}

#[test]
fn calib_tsai_fits_two_radial_terms_and_swistrack_gets_one_only_when_forced() {
    let dir = tempfile::tempdir().unwrap();
    let mut camera = synth::tilted_lab_camera();
    camera.params.kappa2 = 0.002;
    let points = calib::synthetic::point_pairs(&camera, 800, 0.1, 0.3, 5);
    let mut text = String::from("x_image y_image x_world y_world\n");
    for p in &points {
        text += &format!("{} {} {} {}\n", p.image.0, p.image.1, p.world.0, p.world.1);
    }
    let file = dir.path().join("points.txt");
    std::fs::write(&file, text).unwrap();
    let (out, xml) = (
        dir.path().join("camera.toml"),
        dir.path().join("camera.xml"),
    );
    let height = format!("{}", camera.params.lens_height());
    let args = |extra: &[&str]| {
        let mut a = vec![
            "calib",
            "tsai",
            "--points",
            s(&file),
            "--focal-mm",
            "1.8",
            "--camera-height-m",
            &height,
            "--marker-height-m",
            "0.1",
            "--distortion",
            "k1k2",
            "--out",
            s(&out),
        ]
        .into_iter()
        .map(String::from)
        .collect::<Vec<_>>();
        a.extend(extra.iter().map(|e| e.to_string()));
        a
    };
    let refused = args(&["--export-swistrack", s(&xml)]);
    let e = fails(&refused.iter().map(String::as_str).collect::<Vec<_>>());
    assert!(
        e.contains("holds one radial term") && e.contains("--force"),
        "{e}"
    );
    assert!(!out.exists() && !xml.exists(), "refused before fitting");
    let forced = args(&["--export-swistrack", s(&xml), "--force", "--json"]);
    let summary = ok_json(&forced.iter().map(String::as_str).collect::<Vec<_>>());
    assert_eq!(summary["distortion"], "k1k2");
    let k2 = summary["parameters"]["kappa2"]["value"].as_f64().unwrap();
    assert!((k2 - 0.002).abs() < 1e-4, "{k2}");
    let off = summary["swistrack_approximation_max_m"].as_f64().unwrap();
    assert!(off > 0.005, "{off}");
    assert!(summary["warnings"]
        .to_string()
        .contains("single-term approximation"));
    let saved = std::fs::read_to_string(&out).unwrap();
    assert!(saved.contains("kappa2 = "), "{saved}");
    let swistrack = std::fs::read_to_string(&xml).unwrap();
    let approx = calib::tsai::from_swistrack_xml(&swistrack, &xml, 1024, 768).unwrap();
    assert_eq!(approx.params.kappa2, 0.0);
}

#[test]
fn datasets_import_reads_swistrack_simulation_particle_files_and_states_the_frame() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("Particles.txt");
    // As SwisTrack's SimulationParticles reads them: world millimetres.
    let mut text = String::new();
    for f in 1..=30u32 {
        let x = 15_500.0 - 10.6 * f as f64;
        text += &format!("$STEP_START\n$FRAMENUMBER, {f}\n");
        text += &format!("$PARTICLE, 2, 100.000000, 200.000000, 3.141593, {x:.6}, 2000.000000\n");
        text += "$STEP_STOP\n";
    }
    std::fs::write(&file, text).unwrap();
    let out = dir.path().join("runs");
    let report = ok_json(&[
        "datasets",
        "import",
        "swistrack",
        s(&file),
        "--world-unit",
        "mm",
        "--frame-rate",
        "10",
        "--out",
        s(&out),
        "--json",
    ]);
    assert_eq!(report[0]["particles"], 30, "{report}");
    let run = datasets::runlog::read_run(
        out.join("Particles.mcap"),
        datasets::runlog::ReadMode::Strict,
    )
    .unwrap()
    .run;
    assert_eq!(run.poses.len(), 30);
    assert_eq!(run.metadata.robots, vec![2]);
    assert!((run.poses[0].x - 15.4894).abs() < 1e-9 && (run.poses[0].y - 2.0).abs() < 1e-9);
    assert!((run.metadata.duration_s - 2.9).abs() < 1e-9);
    // Travelling towards x = 0: upwind in the frame the import assumes,
    // which the run's notes and the command's help state.
    assert!(
        run.metadata.notes.contains("Arena frame assumed"),
        "{}",
        run.metadata.notes
    );
    assert!((run.poses[0].heading - std::f64::consts::PI).abs() < 1e-9);
    let help = plumelab(&["datasets", "import", "swistrack", "--help"]);
    let help = String::from_utf8_lossy(&help.stdout);
    assert!(
        help.contains("Arena frame assumed") && help.contains("towards +x"),
        "{help}"
    );
    // A bad line: exit 2, the file and line named.
    std::fs::write(
        &file,
        "$STEP_START\n$FRAMENUMBER, 1\n$PARTICLE, 2, 1, 2, 0, 3\n$STEP_STOP\n",
    )
    .unwrap();
    let bad = plumelab(&[
        "datasets",
        "import",
        "swistrack",
        s(&file),
        "--layout",
        "simulation-particles",
        "--out",
        s(&out),
    ]);
    assert_eq!(bad.status.code(), Some(2));
    let msg = String::from_utf8_lossy(&bad.stderr);
    assert!(
        msg.contains("Particles.txt:3") && msg.contains("5 fields"),
        "{msg}"
    );
}
