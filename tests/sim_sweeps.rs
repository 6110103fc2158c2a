//! `plumelab sim runs` as a cluster and a crash would use it: interrupted by
//! SIGKILL and resumed, split into shards, and the same files as the
//! simulator wrote before it moved into its own crate.

use std::collections::BTreeMap;
use std::os::unix::process::ExitStatusExt;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

mod common;
use common::{fails, ok_json, s};
use serde_json::Value;

/// Every file below `dir`, by path relative to it, with its bytes.
fn files(dir: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    let mut out = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else {
                out.insert(
                    p.strip_prefix(dir).unwrap().to_path_buf(),
                    std::fs::read(&p).unwrap(),
                );
            }
        }
    }
    out
}

/// Run files below `dir` while a sweep may still be writing there: names
/// only, and an entry that vanishes meanwhile (a temporary file renamed
/// into place) is skipped.
fn count_runs(dir: &Path) -> usize {
    let mut count = 0;
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        let Ok(entries) = std::fs::read_dir(&d) else {
            continue;
        };
        for p in entries.filter_map(Result::ok).map(|e| e.path()) {
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|e| e == "mcap") {
                count += 1;
            }
        }
    }
    count
}

const SWEEP: &str = r#"
name = "resume"
seed = 11
runs_per_configuration = 30
[[configuration]]
label = "spiral"
algorithm = { kind = "surge-spiral", d_gap_m = 0.222, d_lost_m = 0.614 }
[[configuration]]
label = "cast"
algorithm = { kind = "surge-cast", d_cast_m = 0.4, d_lost_m = 0.614 }
"#;

fn sweep_file(dir: &Path) -> PathBuf {
    let path = dir.join("sweep.toml");
    std::fs::write(&path, SWEEP).unwrap();
    path
}

/// The sweep file in `dir`, and the files of the sweep run uninterrupted.
fn whole_sweep(dir: &Path) -> (PathBuf, BTreeMap<PathBuf, Vec<u8>>) {
    let sweep = sweep_file(dir);
    let whole = dir.join("whole");
    sim_runs(&sweep, &whole, &[]);
    (sweep, files(&whole))
}

/// `plumelab sim runs --config SWEEP --out OUT EXTRA... --json`.
fn sim_runs(sweep: &Path, out: &Path, extra: &[&str]) -> Value {
    let mut args = vec!["sim", "runs", "--config", s(sweep), "--out", s(out)];
    args.extend_from_slice(extra);
    args.push("--json");
    ok_json(&args)
}

#[test]
fn a_sweep_killed_with_sigkill_resumes_to_the_same_files() {
    let dir = tempfile::tempdir().unwrap();
    let (sweep, expected) = whole_sweep(dir.path());
    assert_eq!(expected.len(), 60);

    // Kill the sweep once a few runs are on disk.
    let cut = dir.path().join("cut");
    let mut child = Command::new(env!("CARGO_BIN_EXE_plumelab"))
        .args([
            "sim",
            "runs",
            "--config",
            s(&sweep),
            "--out",
            s(&cut),
            "--jobs",
            "1",
        ])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    let started = Instant::now();
    while count_runs(&cut) < 3 && started.elapsed() < Duration::from_secs(120) {
        std::thread::sleep(Duration::from_millis(2));
    }
    child.kill().unwrap(); // SIGKILL
    let status = child.wait().unwrap();
    assert_eq!(
        status.signal(),
        Some(9),
        "the sweep ended before it was killed"
    );
    let left = count_runs(&cut);
    assert!((3..60).contains(&left), "{left} runs on disk");

    // What a crash can leave besides: a run cut short under its final name
    // (as a copy or a failing disk would) and a partial file.
    let complete: Vec<PathBuf> = files(&cut)
        .into_keys()
        .filter(|p| p.extension().is_some_and(|e| e == "mcap"))
        .collect();
    let victim = cut.join(&complete[0]);
    let bytes = std::fs::read(&victim).unwrap();
    std::fs::write(&victim, &bytes[..bytes.len() / 2]).unwrap();
    std::fs::create_dir_all(cut.join("cast")).unwrap();
    std::fs::write(cut.join("cast/cast-030.mcap.partial"), b"MCAP half").unwrap();

    let summary = sim_runs(&sweep, &cut, &["--resume"]);
    assert_eq!(summary["runs"], 60, "{summary}");
    assert_eq!(
        summary["kept"].as_u64().unwrap() as usize,
        complete.len() - 1,
        "{summary}"
    );
    assert!(summary["redone"].as_u64().unwrap() >= 2, "{summary}");
    assert_eq!(
        summary["simulated"].as_u64().unwrap() + summary["kept"].as_u64().unwrap(),
        60
    );
    let resumed = files(&cut);
    assert_eq!(
        resumed.keys().collect::<Vec<_>>(),
        expected.keys().collect::<Vec<_>>(),
        "no partial file is left"
    );
    for (path, bytes) in &expected {
        assert!(
            resumed[path] == *bytes,
            "{} differs after resume",
            path.display()
        );
    }
    // Resuming a finished sweep simulates nothing, and its per-configuration
    // figures, made from the kept files alone, are those of a fresh sweep.
    let again = sim_runs(&sweep, &cut, &["--resume"]);
    assert_eq!(again["kept"], 60);
    assert_eq!(again["simulated"], 0);
    let fresh = sim_runs(&sweep, &dir.path().join("fresh"), &[]);
    assert_eq!(again["configurations"], fresh["configurations"]);
}

#[test]
fn resume_refuses_a_folder_of_another_sweep() {
    let dir = tempfile::tempdir().unwrap();
    let sweep = sweep_file(dir.path());
    let out = dir.path().join("runs");
    sim_runs(&sweep, &out, &["--only", "spiral-001"]);
    std::fs::write(&sweep, SWEEP.replace("seed = 11", "seed = 12")).unwrap();
    let err = fails(&[
        "sim",
        "runs",
        "--config",
        s(&sweep),
        "--out",
        s(&out),
        "--resume",
    ]);
    assert!(
        err.contains("spiral-001.mcap") && err.contains("cannot resume"),
        "{err}"
    );
}

#[test]
fn shards_together_are_the_whole_sweep() {
    let dir = tempfile::tempdir().unwrap();
    let (sweep, expected) = whole_sweep(dir.path());
    let mut union = BTreeMap::new();
    for k in 1..=4 {
        let out = dir.path().join(format!("shard-{k}"));
        let shard = format!("{k}/4");
        let summary = sim_runs(&sweep, &out, &["--shard", &shard]);
        assert_eq!(summary["runs"], 15, "{summary}");
        for (path, bytes) in files(&out) {
            assert!(union.insert(path, bytes).is_none(), "a run in two shards");
        }
    }
    assert!(
        union == expected,
        "the shards' union differs from the whole sweep"
    );

    for bad in ["0/4", "5/4", "1/0", "two/4", "3"] {
        let err = fails(&[
            "sim",
            "runs",
            "--config",
            s(&sweep),
            "--out",
            s(&dir.path().join("bad")),
            "--shard",
            bad,
        ]);
        assert!(err.contains("K/N"), "--shard {bad}: {err}");
    }
}

/// The run files of a shipped sweep as the simulator wrote them inside
/// `datasets` (commit 45bdc1c, before it moved into `sim/`): CRC-32 and
/// length of each file. A change of behaviour that is meant must update
/// these knowingly and say so; any other change is a regression.
#[test]
fn shipped_sweep_files_are_unchanged_since_the_move() {
    let dir = tempfile::tempdir().unwrap();
    let sweep = Path::new(env!("CARGO_MANIFEST_DIR")).join("sim/sweeps/table-3-1.toml");
    let out = dir.path().join("t31");
    sim_runs(&sweep, &out, &["--only", PINNED_RUNS]);
    let got: Vec<(String, u32, usize)> = files(&out)
        .into_iter()
        .map(|(p, b)| (p.display().to_string(), crc32fast::hash(&b), b.len()))
        .collect();
    let expected: Vec<(String, u32, usize)> = PINNED
        .iter()
        .map(|(p, c, n)| (p.to_string(), *c, *n))
        .collect();
    assert_eq!(got, expected);
}

const PINNED_RUNS: &str = "A-001,B-007,C-020,D-001,E-013,F-005,G-020";
const PINNED: &[(&str, u32, usize)] = &[
    ("A/A-001.mcap", 0x09dfbd76, 50900),
    ("B/B-007.mcap", 0x8ec7fe98, 169836),
    ("C/C-020.mcap", 0xb5a39e28, 206140),
    ("D/D-001.mcap", 0x4b86c349, 142860),
    ("E/E-013.mcap", 0x9b1efe66, 156705),
    ("F/F-005.mcap", 0x989c7324, 138828),
    ("G/G-020.mcap", 0x1b2435cb, 136616),
];
