//! The MCAP run file: round trips, crash tolerance, damaged input.

mod common;

use std::io::Cursor;
use std::time::Duration;

use datasets::runlog::{
    self, read_run_bytes, DamageKind, ReadMode, RunReadError, RunWriter, WriterOptions,
};
use datasets::*;
use proptest::prelude::*;

fn to_bytes(run: &Run, options: WriterOptions) -> Vec<u8> {
    let mut w = RunWriter::new(
        Cursor::new(Vec::new()),
        "<memory>",
        run.metadata.clone(),
        options,
    )
    .unwrap();
    runlog::write_samples(&mut w, run).unwrap();
    w.finish(run.metadata.outcome.clone(), run.metadata.duration_s)
        .unwrap()
        .into_inner()
}

fn demo_run() -> Run {
    common::fixture::run(1, 3)
}

#[test]
fn a_run_round_trips_through_a_file() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.mcap");
    let run = demo_run();
    runlog::write_run(&path, &run, WriterOptions::default()).unwrap();
    let back = runlog::read_run(&path, ReadMode::Strict).unwrap();
    assert!(back.finished);
    assert!(back.damage.is_none());
    common::assert_same(&run, &back.run);
}

#[test]
fn standard_mcap_reader_sees_every_stream_as_a_json_channel_and_the_metadata() {
    let mut run = demo_run();
    // The fixture has no behaviour stream; give it two switches.
    run.behaviour = vec![
        BehaviourChange {
            t: 1.0,
            robot: run.metadata.robots[0],
            behaviour: "surge".into(),
            reason: "odor hit".into(),
        },
        BehaviourChange {
            t: 2.5,
            robot: run.metadata.robots[0],
            behaviour: "cast".into(),
            reason: "plume lost".into(),
        },
    ];
    let bytes = to_bytes(&run, WriterOptions::default());
    // The mcap crate's own reader, independent of ours.
    let mut counts = std::collections::BTreeMap::new();
    for message in mcap::MessageStream::new(&bytes).unwrap() {
        let message = message.unwrap();
        let schema = message.channel.schema.as_ref().unwrap();
        assert_eq!(schema.encoding, "jsonschema");
        assert_eq!(message.channel.message_encoding, "json");
        let _: serde_json::Value = serde_json::from_slice(&message.data).unwrap();
        *counts
            .entry(message.channel.topic.clone())
            .or_insert(0usize) += 1;
    }
    let count = |topic: &str| counts.get(topic).copied().unwrap_or(0);
    assert_eq!(count("/poses"), run.poses.len());
    assert_eq!(count("/odor"), run.odor.len());
    assert_eq!(count("/wind"), run.wind.len());
    assert_eq!(count("/device_events"), run.device_events.len());
    assert_eq!(count("/behaviour"), run.behaviour.len());
    assert!(
        run.sample_counts().iter().all(|(_, n)| *n > 0),
        "every stream has samples"
    );
    assert_eq!(counts.len(), 5, "no topic besides the five: {counts:?}");
    let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
    assert_eq!(summary.stats.unwrap().metadata_count, 2);
    // Chunks are zstd-compressed.
    assert!(summary
        .chunk_indexes
        .iter()
        .all(|c| c.compression == "zstd"));
}

#[test]
fn log_times_increase_through_the_file() {
    let run = demo_run();
    let bytes = to_bytes(&run, WriterOptions::default());
    let times: Vec<u64> = mcap::MessageStream::new(&bytes)
        .unwrap()
        .map(|m| m.unwrap().log_time)
        .collect();
    assert!(times.windows(2).all(|w| w[0] <= w[1]));
    let start = run.metadata.start_time.timestamp_nanos_opt().unwrap() as u64;
    assert_eq!(times[0], start);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    #[test]
    fn any_run_round_trips(run in common::run()) {
        let bytes = to_bytes(&run, WriterOptions::default());
        let back = read_run_bytes(&bytes, "mem", ReadMode::Strict).unwrap();
        prop_assert!(back.finished);
        prop_assert!(common::same(&run, &back.run), "{:?}\n{:?}", run, back.run);
    }
}

/// Writes `run`'s poses with a chunk closed after every `every` of them;
/// returns the bytes and, from the mcap crate's chunk index (an
/// independent view), each chunk's end offset and the poses up to there.
fn write_with_flushes(run: &Run, every: usize) -> (Vec<u8>, Vec<(usize, usize, usize)>) {
    let options = WriterOptions {
        flush_interval: Duration::from_secs(3600),
        ..WriterOptions::default()
    };
    let mut w = RunWriter::new(
        Cursor::new(Vec::new()),
        "<memory>",
        run.metadata.clone(),
        options,
    )
    .unwrap();
    for (i, p) in run.poses.iter().enumerate() {
        w.write_pose(p).unwrap();
        if (i + 1) % every == 0 {
            w.flush().unwrap();
        }
    }
    let bytes = w
        .finish(run.metadata.outcome.clone(), run.metadata.duration_s)
        .unwrap()
        .into_inner();
    let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
    let mut total = 0;
    let mut ends = vec![];
    for ci in &summary.chunk_indexes {
        let (start, end) = (
            ci.chunk_start_offset as usize,
            (ci.chunk_start_offset + ci.chunk_length) as usize,
        );
        let body = &bytes[start + 9..end];
        let Ok(mcap::records::Record::Chunk { header, data }) =
            mcap::parse_record(bytes[start], body)
        else {
            panic!("no chunk at {start}");
        };
        total += mcap::read::ChunkReader::new(header, &data)
            .unwrap()
            .filter(|r| matches!(r, Ok(mcap::records::Record::Message { .. })))
            .count();
        ends.push((start, end, total));
    }
    (bytes, ends)
}

#[test]
fn a_file_cut_anywhere_keeps_every_complete_chunk() {
    let mut run = demo_run();
    run.poses.truncate(200);
    run.odor.clear();
    run.wind.clear();
    run.device_events.clear();
    let (bytes, ends) = write_with_flushes(&run, 20);
    assert!(
        ends.len() >= 10,
        "expected one chunk per 20 poses, got {ends:?}"
    );
    // Header, schemas, channels and the initial metadata all precede the
    // first chunk that holds samples.
    let first_samples_at = ends.iter().find(|(_, _, n)| *n > 0).unwrap().0;
    let mut last_count = 0;
    for cut in (0..bytes.len()).step_by(7).chain([bytes.len() - 1]) {
        let result = read_run_bytes(&bytes[..cut], "cut", ReadMode::Strict);
        let expected = ends
            .iter()
            .filter(|(_, end, _)| *end <= cut)
            .map(|(_, _, n)| *n)
            .max()
            .unwrap_or(0);
        match result {
            Ok(file) => {
                assert_eq!(file.run.poses.len(), expected, "cut at {cut}");
                assert_eq!(&file.run.poses[..], &run.poses[..expected]);
                assert!(file.run.poses.len() >= last_count);
                last_count = file.run.poses.len();
                let damage = file.damage.expect("a cut file reports damage");
                assert_eq!(damage.kind, DamageKind::Truncated);
                assert_eq!(damage.file_len, cut as u64);
                assert_eq!(damage.samples_recovered, expected as u64);
                assert!(!file.finished || cut >= ends.last().unwrap().1);
                if cut < ends.last().unwrap().1 {
                    // Cut before the final metadata: the run reads as unfinished.
                    assert_eq!(file.run.metadata.outcome, Outcome::unfinished());
                }
            }
            Err(
                RunReadError::Empty { .. }
                | RunReadError::NotMcap { .. }
                | RunReadError::NoRunMetadata { .. },
            ) => {
                assert!(cut < first_samples_at, "cut at {cut} lost the metadata");
            }
            Err(e) => panic!("cut at {cut}: unexpected error {e}"),
        }
    }
    assert_eq!(last_count, 200);
}

#[test]
fn a_crash_loses_only_what_was_not_flushed() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("crash.mcap");
    let run = demo_run();
    let mut w = RunWriter::create_with(
        &path,
        run.metadata.clone(),
        WriterOptions {
            flush_interval: Duration::from_secs(3600),
            ..Default::default()
        },
    )
    .unwrap();
    for p in &run.poses[..100] {
        w.write_pose(p).unwrap();
    }
    w.flush().unwrap();
    for p in &run.poses[100..150] {
        w.write_pose(p).unwrap();
    }
    // The process dies here: nothing after the flush reaches the file.
    std::mem::forget(w);
    let file = runlog::read_run(&path, ReadMode::Strict).unwrap();
    assert_eq!(file.run.poses, run.poses[..100]);
    assert!(!file.finished);
    assert_eq!(file.run.metadata.duration_s, run.poses[99].t);
    assert_eq!(file.run.metadata.outcome, Outcome::unfinished());
}

#[test]
fn with_a_zero_flush_interval_every_sample_is_on_disk_at_once() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("live.mcap");
    let run = demo_run();
    let mut w = RunWriter::create_with(
        &path,
        run.metadata.clone(),
        WriterOptions {
            flush_interval: Duration::ZERO,
            ..Default::default()
        },
    )
    .unwrap();
    for (i, p) in run.poses[..30].iter().enumerate() {
        w.write_pose(p).unwrap();
        let on_disk = runlog::read_run(&path, ReadMode::Strict).unwrap();
        assert_eq!(on_disk.run.poses.len(), i + 1);
    }
    w.finish(run.metadata.outcome.clone(), 3.0).unwrap();
}

#[test]
fn bad_files_give_typed_errors() {
    assert!(matches!(
        read_run_bytes(b"", "e", ReadMode::Strict),
        Err(RunReadError::Empty { .. })
    ));
    assert!(matches!(
        read_run_bytes(b"PAR1....", "p", ReadMode::Strict),
        Err(RunReadError::NotMcap { .. })
    ));
    let msg = read_run_bytes(b"hello world", "x.mcap", ReadMode::Strict)
        .unwrap_err()
        .to_string();
    assert!(
        msg.contains("x.mcap") && msg.contains("not an MCAP file"),
        "{msg}"
    );
    // A valid MCAP file that is not a plumelab run.
    let mut other = mcap::Writer::new(Cursor::new(Vec::new())).unwrap();
    other.finish().unwrap();
    let bytes = other.into_inner().into_inner();
    assert!(matches!(
        read_run_bytes(&bytes, "o", ReadMode::Strict),
        Err(RunReadError::NoRunMetadata { .. })
    ));
}

#[test]
fn bit_flips_never_panic_and_corruption_is_reported() {
    let mut run = demo_run();
    run.poses.truncate(300);
    let bytes = to_bytes(&run, WriterOptions::default());
    let mut corrupt_errors = 0;
    let step = bytes.len() / 300;
    for (k, pos) in (8..bytes.len()).step_by(step).enumerate() {
        {
            let bit = (k % 8) as u8;
            let mut flipped = bytes.clone();
            flipped[pos] ^= 1 << bit;
            match read_run_bytes(&flipped, "flip", ReadMode::Strict) {
                Ok(_) => {}
                Err(RunReadError::Corrupt { damage, .. }) => {
                    corrupt_errors += 1;
                    assert!(damage.offset <= flipped.len() as u64);
                }
                Err(_) => {}
            }
            let salvaged = read_run_bytes(&flipped, "flip", ReadMode::Salvage);
            if let Ok(f) = salvaged {
                assert!(f.run.poses.len() <= run.poses.len());
            }
        }
    }
    assert!(corrupt_errors > 0, "no flip was detected as corruption");
}

#[test]
fn salvage_keeps_the_chunks_before_a_corrupt_one() {
    let mut run = demo_run();
    run.poses.truncate(200);
    run.odor.clear();
    run.wind.clear();
    run.device_events.clear();
    let (mut bytes, ends) = write_with_flushes(&run, 20);
    // Flip a byte in the middle of the fifth chunk's compressed data.
    let (start, end) = (ends[4].0, ends[4].1);
    bytes[(start + end) / 2] ^= 0xff;
    let err = read_run_bytes(&bytes, "c.mcap", ReadMode::Strict).unwrap_err();
    assert!(matches!(err, RunReadError::Corrupt { .. }), "{err}");
    let file = read_run_bytes(&bytes, "c.mcap", ReadMode::Salvage).unwrap();
    assert_eq!(file.run.poses, run.poses[..ends[3].2]);
    assert_eq!(file.damage.unwrap().kind, DamageKind::Corrupt);
}

#[test]
fn a_writer_dropped_on_an_error_leaves_a_readable_unfinished_run() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("dropped.mcap");
    let run = demo_run();
    {
        let mut w = RunWriter::create(&path, run.metadata.clone()).unwrap();
        for p in &run.poses[..80] {
            w.write_pose(p).unwrap();
        }
        // Dropped here without finish, as on an early return with `?`.
    }
    let file = runlog::read_run(&path, ReadMode::Strict).unwrap();
    assert!(file.damage.is_none());
    assert!(!file.finished);
    assert_eq!(file.run.poses, run.poses[..80]);
    assert_eq!(file.run.metadata.outcome, Outcome::unfinished());
    assert_eq!(file.run.metadata.duration_s, run.poses[79].t);
}

#[test]
fn an_undecodable_sample_is_located_and_salvage_keeps_those_before_it() {
    // Built with the mcap crate directly (uncompressed chunks), so one
    // message can carry bad JSON while the file structure is intact.
    let run = demo_run();
    let mut w = mcap::WriteOptions::new()
        .compression(None)
        .create(Cursor::new(Vec::new()))
        .unwrap();
    let schema = w.add_schema("plumelab.Pose", "jsonschema", b"{}").unwrap();
    let channel = w
        .add_channel(schema, "/poses", "json", &Default::default())
        .unwrap();
    let mut meta = std::collections::BTreeMap::new();
    meta.insert(
        "json".to_string(),
        serde_json::to_string(&run.metadata).unwrap(),
    );
    w.write_metadata(&mcap::records::Metadata {
        name: "plumelab.run".into(),
        metadata: meta,
    })
    .unwrap();
    for (i, p) in run.poses[..9].iter().enumerate() {
        let data = if i == 6 {
            b"{\"t\": oops}".to_vec()
        } else {
            serde_json::to_vec(p).unwrap()
        };
        let header = mcap::records::MessageHeader {
            channel_id: channel,
            sequence: i as u32,
            log_time: i as u64,
            publish_time: i as u64,
        };
        w.write_to_known_channel(&header, &data).unwrap();
        if i == 2 {
            w.flush().unwrap(); // poses 0..3 in a chunk of their own
        }
    }
    w.finish().unwrap();
    let bytes = w.into_inner().into_inner();
    let err = read_run_bytes(&bytes, "bad.mcap", ReadMode::Strict).unwrap_err();
    let msg = err.to_string();
    assert!(
        matches!(err, RunReadError::Corrupt { .. }) && msg.contains("poses sample 6"),
        "{msg}"
    );
    let file = read_run_bytes(&bytes, "bad.mcap", ReadMode::Salvage).unwrap();
    assert_eq!(file.run.poses, run.poses[..6]);
    assert!(!file.finished);
    assert_eq!(file.damage.unwrap().samples_recovered, 6);
}
