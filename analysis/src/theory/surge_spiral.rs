//! Surge-spiral (3.3.4): the ideal sensor's overhead (eq. 3.18) and one
//! iteration with a noisy sensor (eqs. 3.19-3.23), with the spiral
//! integrated numerically as the thesis did.

use super::{surge_length, wrong_side, Iteration};

/// The thesis's eq. 3.18: with an ideal wind sensor the robot surges
/// straight up the plume's centre and never leaves it, whatever the spiral
/// gap.
///
/// ```
/// assert_eq!(analysis::theory::ideal_surge_spiral_overhead(0.222), 1.0);
/// ```
pub fn ideal_surge_spiral_overhead(_d_gap_m: f64) -> f64 {
    1.0
}

/// Where an Archimedean spiral of gap `d_gap`, started upwind at the point
/// the plume was lost, first reaches the plume's near edge (the thesis's
/// `r_l` and `r_y`, eqs. 3.19-3.20).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpiralReacquisition {
    /// The spiral's length to that point, metres (`r_l`).
    pub length_m: f64,
    /// Its upwind component (negative: the spiral came back downwind), metres (`r_y`).
    pub upwind_m: f64,
}

/// The spiral `r = d_gap theta / 2 pi`, turning towards +y, against a
/// plume edge at cross-wind offset `x_m` (positive: on the side the spiral
/// turns to first; negative: behind it, reached after more than half a
/// turn). Arc length in closed form; the crossing by stepping and
/// bisection.
///
/// ```
/// use analysis::theory::spiral_reacquisition;
/// // An edge right beside the start is reached at once, straight upwind.
/// let near = spiral_reacquisition(0.2, 1e-9);
/// assert!(near.length_m < 1e-3 && near.upwind_m >= 0.0);
/// // On the other side, the spiral must first turn round: longer, downwind.
/// let behind = spiral_reacquisition(0.2, -0.05);
/// assert!(behind.length_m > 0.1 && behind.upwind_m < 0.0);
/// ```
pub fn spiral_reacquisition(d_gap_m: f64, x_m: f64) -> SpiralReacquisition {
    let a = d_gap_m / std::f64::consts::TAU;
    let lateral = |theta: f64| a * theta * theta.sin() - x_m;
    // Before the edge, `lateral` has the sign of -x.
    let before = |theta: f64| lateral(theta) * x_m.signum() < 0.0;
    let step = std::f64::consts::PI / 64.0;
    let (mut lo, mut hi) = (0.0, step);
    // The radius grows by d_gap per turn: |x| / d_gap + 2 turns always suffice.
    let limit = std::f64::consts::TAU * (x_m.abs() / d_gap_m + 2.0);
    while before(hi) && hi < limit {
        lo = hi;
        hi += step;
    }
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if before(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let theta = hi;
    SpiralReacquisition {
        length_m: 0.5 * a * (theta * (1.0 + theta * theta).sqrt() + theta.asinh()),
        upwind_m: a * theta * theta.cos(),
    }
}

/// One iteration (eqs. 3.19-3.23): the surge of length `l`, then the
/// spiral to the plume `d_lost sin|alpha1|` beside, on the side `b` the
/// wind reading chose. The spiral always reacquires (eq. 3.21).
pub(super) fn surge_spiral_iteration(
    d_gap: f64,
    d_lost: f64,
    w: f64,
    alpha1: f64,
    alpha2: f64,
) -> Iteration {
    let l = surge_length(d_lost, w, alpha1);
    let b = if wrong_side(alpha1, alpha2) {
        -1.0
    } else {
        1.0
    };
    let spiral = spiral_reacquisition(d_gap, d_lost * b * alpha1.abs().sin());
    Iteration {
        travelled_m: l + spiral.length_m,
        upwind_m: l * alpha1.cos() + spiral.upwind_m,
    }
}
