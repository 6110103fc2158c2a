//! Why failed runs failed. A run fails when its robot gives up, touches a
//! wall or runs out of time (thesis 3.2.1); the run file says which only in
//! words ([`datasets::Outcome::reason`]: the simulator writes `touched
//! wall`, `time limit` and the algorithm's `gave up: ...`, a session
//! `robot N touched a wall`, `time limit`, a team `every robot stopped
//! ...`), so the words are read here, in one place.

use datasets::OutcomeKind;
use serde::Serialize;

/// The cause of a failed run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum FailureCause {
    /// The run's time limit ran out.
    TimeLimit,
    /// A robot touched a wall (every robot of a team, if they all stopped).
    TouchedWall,
    /// The algorithm gave up (every robot of a team, if they all stopped).
    GaveUp,
    /// Anything else: an unstated reason, or a team whose robots stopped
    /// for different reasons.
    Other,
}

impl FailureCause {
    /// The cause of a failure whose outcome says `reason`.
    pub fn of(reason: &str) -> FailureCause {
        let reason = reason.to_lowercase();
        let wall = reason.contains("wall");
        let gave_up = reason.contains("gave up") || reason.contains("give up");
        if reason.contains("time limit") {
            FailureCause::TimeLimit
        } else if wall && !gave_up {
            FailureCause::TouchedWall
        } else if gave_up && !wall {
            FailureCause::GaveUp
        } else {
            FailureCause::Other
        }
    }

    /// The cause of a run that ended `kind` for `reason`; `None` unless it
    /// failed (an aborted run is not the algorithm's failure).
    pub fn of_run(kind: OutcomeKind, reason: &str) -> Option<FailureCause> {
        (kind == OutcomeKind::Failure).then(|| FailureCause::of(reason))
    }

    /// The cause as the tables name it.
    pub fn as_str(&self) -> &'static str {
        match self {
            FailureCause::TimeLimit => "time limit",
            FailureCause::TouchedWall => "touched wall",
            FailureCause::GaveUp => "gave up",
            FailureCause::Other => "other",
        }
    }
}

/// A configuration's runs that did not succeed, by why: the failures by
/// cause, and the aborted runs apart (the success rate counts every run).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
pub struct FailureCounts {
    /// Failures at the time limit.
    pub time_limit: usize,
    /// Failures at a wall.
    pub touched_wall: usize,
    /// Failures where the algorithm gave up.
    pub gave_up: usize,
    /// Other failures.
    pub other: usize,
    /// Runs stopped or cut (not a result of the algorithm).
    pub aborted: usize,
}
