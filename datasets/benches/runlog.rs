//! Throughput of the run-log format: write and read back 10 million pose
//! samples as MCAP run files, export them to Parquet, and compare our MCAP
//! read with the raw `mcap` crate iteration (the ceiling: no JSON decoding).
//!
//! `cargo bench -p datasets --bench runlog [-- SAMPLES]` prints one line per
//! measurement. One pass each: at 10 million samples a pass takes seconds,
//! and the spread between runs is a few percent.

use std::time::Instant;

use datasets::runlog::{self, ReadMode, WriterOptions};
use datasets::tables::{self, TableFormat};
use datasets::{Pose, PoseOrigin, Run};

#[path = "../tests/common/fixture.rs"]
mod fixture;

fn main() {
    let total: usize = std::env::args()
        .skip(1)
        .find_map(|a| a.parse().ok())
        .unwrap_or(10_000_000);
    let runs_n = 20;
    let per_run = total / runs_n;
    let dir = tempfile::tempdir().expect("temp dir");
    let template = fixture::run(0, 0).metadata;
    let runs: Vec<Run> = (0..runs_n)
        .map(|r| {
            let mut metadata = template.clone();
            metadata.run_id = format!("bench-{r:02}");
            metadata.robots = (1..=5).collect();
            let mut run = Run::new(metadata);
            run.poses = (0..per_run)
                .map(|i| {
                    let t = (i / 5) as f64 * 0.1;
                    Pose {
                        t,
                        robot: (i % 5) as u32 + 1,
                        x: 14.5 - 0.0106 * t + 0.001 * (i as f64 * 0.37).sin(),
                        y: 2.0 + 0.3 * (t * 0.2).sin(),
                        heading: std::f64::consts::PI + 0.1 * (t * 0.3).cos(),
                        origin: PoseOrigin::Camera,
                        quality: Some(0.95),
                    }
                })
                .collect();
            run.metadata.duration_s = run.poses.last().map_or(0.0, |p| p.t);
            run
        })
        .collect();
    let samples = (runs_n * per_run) as f64;
    println!("samples: {}", runs_n * per_run);

    let paths: Vec<_> = (0..runs_n)
        .map(|r| dir.path().join(format!("bench-{r:02}.mcap")))
        .collect();
    let t0 = Instant::now();
    for (run, path) in runs.iter().zip(&paths) {
        runlog::write_run(path, run, WriterOptions::default()).expect("write");
    }
    let write_s = t0.elapsed().as_secs_f64();
    let bytes: u64 = paths
        .iter()
        .map(|p| std::fs::metadata(p).unwrap().len())
        .sum();
    println!(
        "mcap write (plumelab RunWriter): {write_s:.2} s, {:.2} M samples/s, {:.1} MB on disk ({:.1} bytes/sample)",
        samples / write_s / 1e6,
        bytes as f64 / 1e6,
        bytes as f64 / samples
    );

    let t0 = Instant::now();
    let mut read_back = 0;
    for path in &paths {
        read_back += runlog::read_run(path, ReadMode::Strict)
            .expect("read")
            .run
            .poses
            .len();
    }
    let read_s = t0.elapsed().as_secs_f64();
    assert_eq!(read_back, runs_n * per_run);
    println!(
        "mcap read (plumelab read_run, decoded to Pose): {read_s:.2} s, {:.2} M samples/s",
        samples / read_s / 1e6
    );

    let t0 = Instant::now();
    let mut raw = 0;
    for path in &paths {
        let data = std::fs::read(path).unwrap();
        for message in mcap::MessageStream::new(&data).unwrap() {
            raw += message.unwrap().data.len().min(1);
        }
    }
    let raw_s = t0.elapsed().as_secs_f64();
    println!("mcap read (raw mcap::MessageStream, no decoding; ceiling): {raw_s:.2} s, {:.2} M messages/s", raw as f64 / raw_s / 1e6);

    let t0 = Instant::now();
    let mut decoded = 0;
    for path in &paths {
        let data = std::fs::read(path).unwrap();
        for message in mcap::MessageStream::new(&data).unwrap() {
            let message = message.unwrap();
            if message.channel.topic == "/poses" {
                let _p: Pose = serde_json::from_slice(&message.data).unwrap();
                decoded += 1;
            }
        }
    }
    let dec_s = t0.elapsed().as_secs_f64();
    println!(
        "mcap read (raw mcap::MessageStream + serde_json to Pose): {dec_s:.2} s, {:.2} M samples/s",
        decoded as f64 / dec_s / 1e6
    );

    let out = dir.path().join("parquet");
    let t0 = Instant::now();
    tables::export_runs(&runs, TableFormat::Parquet, &out).expect("export");
    let export_s = t0.elapsed().as_secs_f64();
    println!(
        "parquet export: {export_s:.2} s, {:.2} M samples/s",
        samples / export_s / 1e6
    );

    let t0 = Instant::now();
    let back = tables::read_parquet_tables(&out).expect("read parquet");
    let pq_read_s = t0.elapsed().as_secs_f64();
    assert_eq!(
        back.iter().map(|r| r.poses.len()).sum::<usize>(),
        runs_n * per_run
    );
    println!(
        "parquet read back to runs: {pq_read_s:.2} s, {:.2} M samples/s",
        samples / pq_read_s / 1e6
    );
}
