//! The checks of one run, one function per family. Each adds its findings
//! to the run's [`Collector`] (which caps them per check); [`super::validate_run`]
//! calls them in the order of this file, which is the order of the findings.

use std::collections::{BTreeMap, HashMap, HashSet};

use super::collector::Collector;
use super::Severity::{Error, Warning};
use crate::model::{OutcomeKind, Run, RunMetadata, Stream};

/// The run's own description: arena, source, duration, robots.
pub(super) fn metadata(c: &mut Collector, m: &RunMetadata) {
    let finite = |v: f64| v.is_finite();
    if !(finite(m.arena.length_m)
        && finite(m.arena.width_m)
        && m.arena.length_m > 0.0
        && m.arena.width_m > 0.0)
    {
        c.add(
            Error,
            "bad_arena",
            None,
            None,
            format!(
                "arena {} m x {} m is not a positive size",
                m.arena.length_m, m.arena.width_m
            ),
        );
    }
    if !(finite(m.source.radius_m) && m.source.radius_m > 0.0) {
        c.add(
            Error,
            "bad_source",
            None,
            None,
            format!("source radius {} m is not positive", m.source.radius_m),
        );
    }
    if !m.arena.contains(m.source.x, m.source.y, 0.0) {
        c.add(
            Error,
            "bad_source",
            None,
            None,
            format!(
                "source ({}, {}) lies outside the arena",
                m.source.x, m.source.y
            ),
        );
    }
    if !(finite(m.duration_s) && m.duration_s >= 0.0) {
        c.add(
            Error,
            "bad_duration",
            None,
            None,
            format!("duration {} s is not a non-negative number", m.duration_s),
        );
    }
    if m.robots.is_empty() {
        c.add(
            Error,
            "no_robots",
            None,
            None,
            "the run lists no robots".into(),
        );
    }
}

/// Streams that are missing: no poses at all or for a listed robot (an
/// error), no odor or wind readings (a warning).
pub(super) fn missing_streams(c: &mut Collector, run: &Run) {
    if run.poses.is_empty() {
        c.add(
            Error,
            "missing_stream",
            Some(Stream::Poses),
            None,
            "the run has no poses".into(),
        );
    }
    for (stream, n) in [
        (Stream::Odor, run.odor.len()),
        (Stream::Wind, run.wind.len()),
    ] {
        if n == 0 {
            c.add(
                Warning,
                "missing_stream",
                Some(stream),
                None,
                format!("the run has no {stream} readings"),
            );
        }
    }
    for robot in &run.metadata.robots {
        if !run.poses.is_empty() && !run.poses.iter().any(|p| p.robot == *robot) {
            c.add(
                Error,
                "missing_stream",
                Some(Stream::Poses),
                None,
                format!("robot {robot} has no poses"),
            );
        }
    }
}

/// Every stream's sample times (finite, within the run, increasing per
/// robot) and robots (listed in the metadata), stream by stream.
pub(super) fn times(c: &mut Collector, run: &Run) {
    let listed: HashSet<u32> = run.metadata.robots.iter().copied().collect();
    let duration_s = run.metadata.duration_s;
    let mut check = |stream: Stream, samples: &mut dyn Iterator<Item = (u32, f64)>| {
        let mut last: BTreeMap<u32, f64> = BTreeMap::new();
        for (i, (robot, t)) in samples.enumerate() {
            if stream != Stream::DeviceEvents && !listed.contains(&robot) {
                c.add(
                    Error,
                    "unknown_robot",
                    Some(stream),
                    Some(i),
                    format!("robot {robot} is not in the run's robot list"),
                );
            }
            if !finite(c, stream, i, "t", t) {
                continue;
            }
            if t < 0.0 {
                c.add(
                    Error,
                    "negative_time",
                    Some(stream),
                    Some(i),
                    format!("t = {t} s is before the run's start"),
                );
            }
            if duration_s.is_finite() && t > duration_s + 1.0 {
                c.add(
                    Warning,
                    "after_end",
                    Some(stream),
                    Some(i),
                    format!("t = {t} s is after the run's end ({duration_s} s)"),
                );
            }
            if let Some(prev) = last.insert(robot, t) {
                if t < prev {
                    c.add(
                        Error,
                        "non_monotonic_time",
                        Some(stream),
                        Some(i),
                        format!("t = {t} s comes after t = {prev} s (robot {robot})"),
                    );
                }
            }
        }
    };
    check(Stream::Poses, &mut run.poses.iter().map(|s| (s.robot, s.t)));
    check(Stream::Odor, &mut run.odor.iter().map(|s| (s.robot, s.t)));
    check(Stream::Wind, &mut run.wind.iter().map(|s| (s.robot, s.t)));
    // Device events belong to no robot.
    check(
        Stream::DeviceEvents,
        &mut run.device_events.iter().map(|s| (0, s.t)),
    );
    check(
        Stream::Behaviour,
        &mut run.behaviour.iter().map(|s| (s.robot, s.t)),
    );
}

/// The poses' values: finite, inside the arena (with its margin), and no
/// robot faster than it can move.
pub(super) fn poses(c: &mut Collector, run: &Run) {
    let m = &run.metadata;
    let limits = c.limits;
    let mut previous: HashMap<u32, (f64, f64, f64)> = HashMap::new();
    for (i, p) in run.poses.iter().enumerate() {
        for (name, v) in [("x", p.x), ("y", p.y), ("heading", p.heading)]
            .into_iter()
            .chain(p.quality.map(|q| ("quality", q)))
        {
            finite(c, Stream::Poses, i, name, v);
        }
        if !(p.t.is_finite() && p.x.is_finite() && p.y.is_finite()) {
            continue;
        }
        if !m.arena.contains(p.x, p.y, limits.arena_margin_m) {
            c.add(
                Error,
                "outside_arena",
                Some(Stream::Poses),
                Some(i),
                format!(
                    "robot {} at ({:.3}, {:.3}) m is outside the {} m x {} m arena",
                    p.robot, p.x, p.y, m.arena.length_m, m.arena.width_m
                ),
            );
        }
        if let Some((t0, x0, y0)) = previous.insert(p.robot, (p.t, p.x, p.y)) {
            let dt = (p.t - t0).max(0.0);
            let d = (p.x - x0).hypot(p.y - y0);
            if d > limits.max_speed_m_s * dt + limits.jump_tolerance_m {
                c.add(
                    Error,
                    "impossible_jump",
                    Some(Stream::Poses),
                    Some(i),
                    format!(
                        "robot {} moved {:.3} m in {:.3} s ({:.2} m/s; the limit is {} m/s)",
                        p.robot,
                        d,
                        dt,
                        if dt > 0.0 { d / dt } else { f64::INFINITY },
                        limits.max_speed_m_s
                    ),
                );
            }
        }
    }
}

/// The odor readings' values: finite.
pub(super) fn odor(c: &mut Collector, run: &Run) {
    for (i, o) in run.odor.iter().enumerate() {
        finite(c, Stream::Odor, i, "value", o.value);
    }
}

/// The wind readings' values (angle, confidence, raw sensor values): finite.
pub(super) fn wind(c: &mut Collector, run: &Run) {
    for (i, w) in run.wind.iter().enumerate() {
        if let Err(e) = w.check_raw() {
            c.add(
                Error,
                "too_many_raw",
                Some(Stream::Wind),
                Some(i),
                e.to_string(),
            );
        }
        let raw = w.raw.iter().flatten().copied();
        for (name, v) in [("angle", w.angle), ("confidence", w.confidence)]
            .into_iter()
            .chain(raw.map(|v| ("raw", v)))
        {
            finite(c, Stream::Wind, i, name, v);
        }
    }
}

/// The outcome against the poses: a successful run has a robot at the source.
pub(super) fn outcome(c: &mut Collector, run: &Run) {
    let m = &run.metadata;
    if m.outcome.kind != OutcomeKind::Success {
        return;
    }
    let reach = m.source.radius_m + c.limits.source_margin_m;
    let reached = run
        .poses
        .iter()
        .any(|p| (p.x - m.source.x).hypot(p.y - m.source.y) <= reach);
    if !run.poses.is_empty() && !reached {
        c.add(
            Warning,
            "success_not_reached",
            Some(Stream::Poses),
            None,
            "the outcome is success but no pose is within the source radius".into(),
        );
    }
}

/// Whether `value`, the field `name` of sample `index` of `stream`, is
/// finite; an error if not.
fn finite(c: &mut Collector, stream: Stream, index: usize, name: &str, value: f64) -> bool {
    let ok = value.is_finite();
    if !ok {
        c.add(
            Error,
            "not_finite",
            Some(stream),
            Some(index),
            format!("{name} is {value}"),
        );
    }
    ok
}
