//! Samples with known answers, shared by the analysis tests and the
//! binary's (`tests/analyze.rs`).
// Each test file uses some of them.
#![allow(dead_code)]

use std::collections::BTreeMap;

use chrono::TimeZone;
use datasets::*;

/// `n` camera poses 0.5 s apart of robot 0 along a straight line upwind
/// from x = 15 m, y = 2 m (0.1 m a step: d_t = (n - 1) * 0.1 m), and an
/// odor reading at each: 0, 1, ..., 9, 0, 1, ... (so the share above a
/// threshold between k and k + 1 is (9 - k) / 10 for n a multiple of 10).
pub fn straight_with_odor_ramp(run: &mut Run, n: usize) {
    for i in 0..n {
        let t = i as f64 * 0.5;
        run.poses.push(Pose {
            t,
            robot: 0,
            x: 15.0 - 0.1 * i as f64,
            y: 2.0,
            heading: 0.0,
            origin: PoseOrigin::Camera,
            quality: None,
        });
        run.odor.push(OdorReading {
            t,
            robot: 0,
            value: (i % 10) as f64,
        });
    }
}

/// A single robot's (robot 0) casting run in the thesis's arena with the
/// source at (1, 2), threshold parameter 0.5, ending at `time` seconds in
/// a success or a failure, no samples.
pub fn metadata(id: &str, configuration: &str, success: bool, time: f64) -> RunMetadata {
    RunMetadata {
        run_id: id.into(),
        campaign: "test".into(),
        configuration: configuration.into(),
        algorithm: "casting".into(),
        parameters: BTreeMap::from([("threshold".to_string(), ParameterValue::Number(0.5))]),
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
        duration_s: time,
        outcome: Outcome {
            kind: if success {
                OutcomeKind::Success
            } else {
                OutcomeKind::Failure
            },
            reason: "test".into(),
            time_s: Some(time),
        },
        provenance: Provenance {
            seed: None,
            hardware: None,
        },
        notes: String::new(),
        odor_baselines: Vec::new(),
        obstacles: Vec::new(),
        source_motion: None,
    }
}
