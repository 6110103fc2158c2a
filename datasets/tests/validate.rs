//! validate: each check fires on a run built to break it, and only there.

use std::path::Path;

use datasets::inspect::{validate_run, Finding, Limits, Severity};
use datasets::*;

mod common;

fn clean() -> Run {
    common::fixture::run(0, 0)
}

fn check(run: &Run) -> Vec<Finding> {
    validate_run(run, Path::new("runs/r.mcap"), Limits::default())
}

fn errors(run: &Run) -> Vec<Finding> {
    check(run)
        .into_iter()
        .filter(|f| f.severity == Severity::Error)
        .collect()
}

#[test]
fn a_clean_run_has_no_findings() {
    assert_eq!(check(&clean()), vec![]);
}

#[test]
fn time_going_backwards_is_located() {
    let mut run = clean();
    run.poses[40].t = run.poses[38].t;
    let e = errors(&run);
    let f = e
        .iter()
        .find(|f| f.check == "non_monotonic_time")
        .expect("found");
    assert_eq!((f.stream, f.index), (Some(Stream::Poses), Some(40)));
    assert_eq!(f.file, Path::new("runs/r.mcap"));
    assert_eq!(f.run_id.as_deref(), Some(run.metadata.run_id.as_str()));
}

#[test]
fn non_finite_values_are_errors() {
    let mut run = clean();
    run.poses[5].x = f64::NAN;
    run.odor[7].value = f64::INFINITY;
    run.wind[2].raw.as_mut().unwrap()[3] = f64::NEG_INFINITY;
    let e = errors(&run);
    let at = |s, i| {
        e.iter()
            .any(|f| f.check == "not_finite" && f.stream == Some(s) && f.index == Some(i))
    };
    assert!(
        at(Stream::Poses, 5) && at(Stream::Odor, 7) && at(Stream::Wind, 2),
        "{e:#?}"
    );
}

#[test]
fn a_jump_faster_than_a_robot_can_drive_is_an_error() {
    let mut run = clean();
    // 0.1 s between samples: 20 cm would need 2 m/s.
    run.poses[60].y += 0.2;
    let e = errors(&run);
    let jumps: Vec<_> = e
        .iter()
        .filter(|f| f.check == "impossible_jump")
        .map(|f| f.index)
        .collect();
    // Into the bad sample and back out of it.
    assert_eq!(jumps, vec![Some(60), Some(61)]);
    // 3 cm is camera jitter, not a jump.
    let mut run = clean();
    run.poses[60].y += 0.03;
    assert!(errors(&run).is_empty());
}

#[test]
fn poses_outside_the_arena_and_unknown_robots() {
    let mut run = clean();
    run.poses[10].y = -0.5;
    run.poses[11].robot = 9;
    let e = errors(&run);
    assert!(e
        .iter()
        .any(|f| f.check == "outside_arena" && f.index == Some(10)));
    assert!(e
        .iter()
        .any(|f| f.check == "unknown_robot" && f.index == Some(11)));
}

#[test]
fn missing_streams() {
    let mut run = clean();
    run.odor.clear();
    let f = check(&run);
    assert!(f.iter().any(|f| f.check == "missing_stream"
        && f.stream == Some(Stream::Odor)
        && f.severity == Severity::Warning));
    run.poses.clear();
    assert!(errors(&run)
        .iter()
        .any(|f| f.check == "missing_stream" && f.stream == Some(Stream::Poses)));
}

#[test]
fn many_findings_of_one_kind_are_capped_and_counted() {
    let mut run = clean();
    for p in run.poses.iter_mut().take(100) {
        p.heading = f64::NAN;
    }
    let f = check(&run);
    let nan: Vec<_> = f.iter().filter(|f| f.check == "not_finite").collect();
    assert_eq!(nan.len(), Limits::default().max_findings_per_check + 1);
    assert!(nan.last().unwrap().message.starts_with("90 more"));
}

#[test]
fn bad_metadata() {
    let mut run = clean();
    run.metadata.source.x = 40.0;
    run.metadata.source.radius_m = 0.0;
    let checks: Vec<_> = errors(&run).into_iter().map(|f| f.check).collect();
    assert_eq!(
        checks.iter().filter(|c| **c == "bad_source").count(),
        2,
        "{checks:?}"
    );
}

#[test]
fn wind_readings_of_up_to_six_raw_values_and_no_more() {
    let mut run = clean();
    // The thesis's first board: four values, valid.
    run.wind[1].raw = Some(vec![1.0, 2.0, 3.0, 4.0]);
    assert_eq!(errors(&run), vec![]);
    run.wind[2].raw = Some(vec![1.0; 7]);
    let e = errors(&run);
    assert!(
        e.iter().any(|f| f.check == "too_many_raw"
            && f.stream == Some(Stream::Wind)
            && f.index == Some(2)),
        "{e:#?}"
    );
    // The run writer refuses it too, naming the stream.
    let mut w = datasets::runlog::RunWriter::new(
        std::io::Cursor::new(Vec::new()),
        "<memory>",
        run.metadata.clone(),
        datasets::runlog::WriterOptions::default(),
    )
    .unwrap();
    w.write_wind(&run.wind[1]).unwrap();
    let err = w.write_wind(&run.wind[2]).unwrap_err().to_string();
    assert!(
        err.contains("at most 6 raw sensor values, this one 7"),
        "{err}"
    );
}
