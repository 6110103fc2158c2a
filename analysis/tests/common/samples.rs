//! Samples with known answers, shared by the analysis tests and the
//! binary's (`tests/analyze.rs`).

use datasets::{OdorReading, Pose, PoseOrigin, Run};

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
