//! The model's rules that are not a file format: why a failed run failed,
//! and how a fresh-air baseline becomes a plume threshold.

use datasets::{OdorBaseline, ThresholdRule};

#[test]
fn the_reasons_the_house_writes_have_their_cause() {
    use datasets::FailureCause::{self, *};
    use datasets::OutcomeKind;
    for (reason, cause) in [
        ("time limit", TimeLimit),
        ("touched wall", TouchedWall),
        ("robot 3 touched a wall", TouchedWall),
        ("gave up: no odor on either cast", GaveUp),
        (
            "every robot stopped: touched wall; touched wall",
            TouchedWall,
        ),
        (
            "every robot stopped (robot 1: gave up: x; robot 2: gave up: y)",
            GaveUp,
        ),
        ("every robot stopped: touched wall; gave up: no odor", Other),
        (
            "every robot stopped: robot 1: gave up: x; robot 2: touched wall",
            Other,
        ),
        (
            "every robot stopped: robot 1: touched wall; robot 2: touched wall",
            TouchedWall,
        ),
        ("told to stop", Other),
        (
            "every robot stopped (robot 1: touched wall; robot 2: gave up: y)",
            Other,
        ),
        ("", Other),
    ] {
        assert_eq!(FailureCause::of(reason), cause, "{reason}");
    }
    assert_eq!(
        FailureCause::of_run(OutcomeKind::Success, "robot 0 reached the source"),
        None
    );
    assert_eq!(
        FailureCause::of_run(OutcomeKind::Aborted, "time limit"),
        None
    );
}

#[test]
fn a_threshold_rule_is_the_baseline_plus_a_margin() {
    // Readings 1, 2, 3: mean 2, sample sd 1.
    let b = OdorBaseline::from_readings(4, &[1.0, 2.0, 3.0], ThresholdRule::Sd(5.0)).unwrap();
    assert_eq!((b.robot, b.mean, b.sd, b.samples), (4, 2.0, 1.0, 3));
    assert_eq!(b.threshold, 7.0);
    assert_eq!(ThresholdRule::THESIS.threshold(200.0, 3.0), 300.0);
    assert!(OdorBaseline::from_readings(4, &[], ThresholdRule::THESIS).is_none());
    assert_eq!("sd:5".parse::<ThresholdRule>(), Ok(ThresholdRule::Sd(5.0)));
    assert_eq!(
        "delta:30".parse::<ThresholdRule>(),
        Ok(ThresholdRule::Delta(30.0))
    );
    for bad in ["sd:-1", "delta:inf", "k:3", "30", "sd:NaN"] {
        assert!(bad.parse::<ThresholdRule>().is_err(), "{bad}");
    }
    assert!(ThresholdRule::Delta(f64::NAN).check().is_err());
}
