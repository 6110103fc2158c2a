//! The analysis of 10 000 runs x 3 000 pose samples (30 million rows; plus
//! 300 odor readings per run) from a Parquet export to the full
//! per-configuration table with all intervals and team expectations,
//! against the equivalent pandas script (`analyze_pandas.py`) on the same
//! files in the same run.
//!
//! `cargo bench -p analysis --bench analyze [-- RUNS]`. The data is
//! generated once (seeded) into `$PLUMELAB_BENCH_DATA` (default
//! /var/tmp/plumelab-bench-data) and reused.

use std::collections::BTreeMap;
use std::path::PathBuf;
use std::process::Command;
use std::time::Instant;

use analysis::{analyze, AnalysisOptions};
use chrono::TimeZone;
use datasets::tables::{TableExporter, TableFormat};
use datasets::*;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn generate(root: &PathBuf, runs: usize, poses_per_run: usize) {
    let mut exporter = TableExporter::new(TableFormat::Parquet);
    let mut rng = ChaCha8Rng::seed_from_u64(42);
    for i in 0..runs {
        let configuration = format!("C{:02}", i % 10);
        let success = rng.random::<f64>() < 0.8;
        let dt = 0.1;
        let duration = dt * (poses_per_run - 1) as f64;
        let metadata = RunMetadata {
            run_id: format!("run-{i:05}"),
            campaign: "bench".into(),
            configuration,
            algorithm: "casting".into(),
            parameters: BTreeMap::from([("threshold".to_string(), ParameterValue::Number(100.0))]),
            arena: Arena::THESIS,
            source: Source {
                x: 1.0,
                y: 2.0,
                radius_m: 0.12,
            },
            wind: Wind {
                speed_m_s: 1.0,
                direction_rad: 0.0,
            },
            robots: vec![0],
            start_time: chrono::Utc.with_ymd_and_hms(2010, 1, 1, 0, 0, 0).unwrap(),
            duration_s: duration,
            outcome: Outcome {
                kind: if success {
                    OutcomeKind::Success
                } else {
                    OutcomeKind::Failure
                },
                reason: String::new(),
                time_s: Some(duration),
            },
            provenance: Provenance {
                seed: Some(i as u64),
                hardware: None,
            },
            notes: String::new(),
        };
        let mut run = Run::new(metadata);
        let (mut x, mut y) = (15.0, 2.0);
        let beta: f64 = 0.2 + 0.05 * (i % 10) as f64;
        for k in 0..poses_per_run {
            let side = if (k / 100) % 2 == 0 { 1.0 } else { -1.0 };
            x -= 14.0 / poses_per_run as f64;
            y += side * beta.tan() * 14.0 / poses_per_run as f64
                + 0.002 * (rng.random::<f64>() - 0.5);
            run.poses.push(Pose {
                t: k as f64 * dt,
                robot: 0,
                x,
                y,
                heading: 0.0,
                origin: PoseOrigin::Simulation,
                quality: None,
            });
            if k % 10 == 0 {
                run.odor.push(OdorReading {
                    t: k as f64 * dt,
                    robot: 0,
                    value: 200.0 * rng.random::<f64>(),
                });
            }
        }
        exporter.add(&run);
    }
    exporter.write(root).expect("export");
}

fn main() {
    let runs: usize = std::env::args()
        .skip(1)
        .find_map(|a| a.parse().ok())
        .unwrap_or(10_000);
    let root = PathBuf::from(
        std::env::var("PLUMELAB_BENCH_DATA")
            .unwrap_or_else(|_| "/var/tmp/plumelab-bench-data".into()),
    )
    .join(format!("runs-{runs}"));
    if !root.join("plumelab-tables.json").is_file() {
        let t = Instant::now();
        generate(&root, runs, 3000);
        println!(
            "generated {runs} runs x 3000 poses into {} in {:.1} s",
            root.display(),
            t.elapsed().as_secs_f64()
        );
    }
    let t = Instant::now();
    let frames = datasets::tables::read_stream_columns(
        &root,
        Stream::Poses,
        &["run_id", "robot", "t", "x", "y"],
    )
    .expect("read");
    println!(
        "parquet read of the pose columns alone: {:.2} s ({} frames)",
        t.elapsed().as_secs_f64(),
        frames.len()
    );
    drop(frames);
    // The stages alone, then the whole (which is what is compared).
    let t = Instant::now();
    let input = analysis::input::load(&root, None, None).expect("load");
    let load_s = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let metrics = analysis::metrics::compute_metrics(&input, &Default::default());
    let metrics_s = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let table = analysis::summary::summarise(&metrics, &Default::default(), &Default::default());
    let summary_s = t.elapsed().as_secs_f64();
    println!("stages: read {load_s:.2} s, per-run metrics {metrics_s:.2} s, table with intervals and teams {summary_s:.2} s ({} rows)", table.len());
    drop((input, metrics, table));
    let t = Instant::now();
    let result = analyze(&root, &AnalysisOptions::default()).expect("analyze");
    let ours = t.elapsed().as_secs_f64();
    let rows = result.input.poses.t.len();
    println!(
        "plumelab analyze: {} runs, {rows} pose rows -> {} configurations with all intervals and teams: {ours:.2} s",
        result.runs,
        result.configurations.len()
    );
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/benches/analyze_pandas.py");
    match Command::new("python3").arg(script).arg(&root).output() {
        Ok(out) if out.status.success() => {
            let text = String::from_utf8_lossy(&out.stdout);
            let pandas: f64 = text
                .lines()
                .last()
                .and_then(|l| l.trim().parse().ok())
                .unwrap_or(f64::NAN);
            println!(
                "pandas script (same files, same table): {pandas:.2} s -> plumelab {:.1}x faster",
                pandas / ours
            );
        }
        Ok(out) => println!(
            "pandas script failed: {}",
            String::from_utf8_lossy(&out.stderr)
        ),
        Err(e) => println!("cannot run python3: {e}"),
    }
}
