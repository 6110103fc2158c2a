//! Running the `plumelab` binary from the end-to-end tests.
#![allow(dead_code)]

use std::path::Path;
use std::path::PathBuf;
use std::process::{Child, Command, Output};

use serde_json::Value;

pub mod chromium;
pub mod http;

/// Runs `plumelab ARGS` to completion.
pub fn plumelab(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_plumelab"))
        .args(args)
        .output()
        .expect("plumelab runs")
}

/// `plumelab analyze RUNS --out OUT --json EXTRA...` with few bootstrap
/// resamples and team samples (the tests check what is found, not the
/// intervals' last digit), which must succeed.
pub fn analyze_quickly(runs: &Path, out: &Path, extra: &[&str]) -> Value {
    let mut args = vec![
        "analyze",
        s(runs),
        "--out",
        s(out),
        "--resamples",
        "199",
        "--team-samples",
        "1000",
        "--json",
    ];
    args.extend_from_slice(extra);
    ok_json(&args)
}

/// Runs `plumelab ARGS`, which must succeed and print JSON on stdout.
pub fn ok_json(args: &[&str]) -> Value {
    json_output(plumelab(args), &format!("plumelab {args:?}"))
}

/// What a command that succeeded printed on stdout, as JSON; `what` names
/// the command (and how to fix a failure) in the panic message.
fn json_output(out: Output, what: &str) -> Value {
    assert!(
        out.status.success(),
        "{what} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).unwrap_or_else(|e| {
        panic!(
            "{what}: not JSON ({e}): {}",
            String::from_utf8_lossy(&out.stdout)
        )
    })
}

/// Runs `plumelab ARGS`, which must fail as a command that could not do
/// its work (exit code 2); returns what it said on stderr.
pub fn fails(args: &[&str]) -> String {
    let out = plumelab(args);
    assert_eq!(out.status.code(), Some(2), "plumelab {args:?}");
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// Simulates the sweep file `config` into `out` (`sim runs`); its summary.
pub fn simulate(config: &Path, out: &Path) -> Value {
    ok_json(&[
        "sim",
        "runs",
        "--config",
        s(config),
        "--out",
        s(out),
        "--json",
    ])
}

/// Two shards of a run folder by configuration: its configuration folders,
/// in name order, moved alternately into `a` and `b`; how many there were.
pub fn split_configurations(runs: &Path, a: &Path, b: &Path) -> usize {
    let mut configurations: Vec<_> = std::fs::read_dir(runs)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_dir())
        .collect();
    configurations.sort();
    for (i, dir) in configurations.iter().enumerate() {
        let to = if i % 2 == 0 { a } else { b };
        std::fs::create_dir_all(to).unwrap();
        std::fs::rename(dir, to.join(dir.file_name().unwrap())).unwrap();
    }
    configurations.len()
}

/// A rehearsal's lab in `dir`: the lab's six cameras (true calibrations,
/// `cameras/session.toml`) and a pump calibration (`pump.toml`), as the
/// shipped experiment example names them.
pub fn rehearsal_lab(dir: &Path) {
    let cameras = dir.join("cameras");
    synth::write_capture_manifest(&cameras, &synth::lab_cameras(), 10.0, 0.1, |name| {
        format!("/dev/null/{name}")
    })
    .unwrap();
    std::fs::write(
        dir.join("pump.toml"),
        "points = [[0.0, 0.0], [50.0, 1.0], [100.0, 2.1]]\n",
    )
    .unwrap();
}

/// A path as an argument.
pub fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// Runs `python3 tests/interop/SCRIPT ARGS`, which must succeed and print
/// JSON on stdout; a failure names `make test-deps`, which installs the
/// third-party readers (pandas, pyarrow, DuckDB, pyspark, a Java runtime).
pub fn interop_json(script: &str, args: &[&Path]) -> Value {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let out = Command::new("python3")
        .arg(root.join("tests/interop").join(script))
        .args(args)
        .output()
        .expect("python3 runs");
    json_output(
        out,
        &format!("{script} (its readers come with `make test-deps`)"),
    )
}

/// `analyze`'s runs.csv as run id -> column -> text (the last column,
/// `problems`, may hold commas; it is not read).
pub fn runs_csv(
    path: &Path,
) -> std::collections::BTreeMap<String, std::collections::BTreeMap<String, String>> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    lines
        .map(|l| {
            let row: std::collections::BTreeMap<String, String> = header
                .iter()
                .zip(l.split(','))
                .map(|(h, v)| (h.to_string(), v.to_string()))
                .collect();
            (row["run_id"].clone(), row)
        })
        .collect()
}

/// Asserts that a query's rows (JSON objects with run_id and the
/// metric columns of runs.csv, null for a metric a run does not have) give
/// `analyze`'s runs.csv to 1e-9 relative; returns how many rows it checked.
pub fn assert_query_rows_agree(engine: &str, rows: &[Value], runs_csv_path: &Path) -> usize {
    let ours = runs_csv(runs_csv_path);
    for row in rows {
        let id = row["run_id"].as_str().unwrap();
        let mine = &ours[id];
        // The metric columns of runs.csv: all but the ids, group and problems.
        for name in &analysis::RUN_METRIC_COLUMNS[5..12] {
            let want: Option<f64> = mine[*name].parse().ok();
            match (row[*name].as_f64(), want) {
                (Some(g), Some(w)) => assert!(
                    (g - w).abs() <= 1e-9 * w.abs().max(1.0),
                    "{id} {name}: {engine} {g}, analyze {w}"
                ),
                (g, w) => assert_eq!(g, w, "{id} {name}"),
            }
        }
    }
    rows.len()
}

/// The runs of `configuration` a sweep wrote into `out`, in file order.
pub fn sweep_runs(out: &Path, configuration: &str) -> Vec<datasets::Run> {
    let mut paths: Vec<_> = std::fs::read_dir(out.join(configuration))
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    paths.sort();
    paths
        .iter()
        .map(|p| {
            datasets::runlog::read_run(p, datasets::runlog::ReadMode::Strict)
                .unwrap()
                .run
        })
        .collect()
}

/// A rehearsal's files: the lab's six cameras (true calibrations), a pump
/// calibration, and `EXPERIMENT.toml` with a straight plume and one robot
/// released `start_m` downwind of the source.
pub fn rehearsal_fixture(dir: &Path, start_m: f64, time_limit_s: Option<f64>) -> PathBuf {
    rehearsal_lab(dir);
    // The shipped example, rehearsal-sized: the robot `start_m` downwind,
    // half a second of settling, loopback addresses.
    let table: toml::Table = toml::from_str(experiment::EXAMPLE_CONFIG).unwrap();
    let mut config = toml::Value::Table(table);
    let x = 1.0 + start_m;
    if let Some(limit) = time_limit_s {
        let run = config["run"].as_table_mut().unwrap();
        run.insert("time_limit_s".into(), toml::Value::Float(limit));
    }
    config["pump"]["settle_s"] = toml::Value::Float(0.5);
    config["baseline"]["duration_s"] = toml::Value::Float(1.0);
    config["telemetry"]["listen"] = toml::Value::String("127.0.0.1:0".into());
    config["robot"][0]["address"] = toml::Value::String("127.0.0.1:9".into());
    config["simulate"]["seed"] = toml::Value::Integer(5);
    config["simulate"]["world"]["team"]["start_x_m"] =
        toml::Value::Array(vec![toml::Value::Float(x), toml::Value::Float(x)]);
    let config = toml::to_string(&config).unwrap();
    let path = dir.join("EXPERIMENT.toml");
    std::fs::write(&path, config).unwrap();
    path
}

/// Sends `signal` (INT, KILL) to the child by its pid.
pub fn send_signal(child: &Child, signal: &str) {
    let status = Command::new("kill")
        .args([format!("-{signal}"), child.id().to_string()])
        .status()
        .unwrap();
    assert!(status.success());
}
