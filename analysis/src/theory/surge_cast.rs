//! Surge-cast (3.3.5): the ideal sensor's overhead (eq. 3.24) and one
//! iteration with a noisy sensor (eqs. 3.25-3.30).

use super::{surge_length, wrong_side, Iteration};

/// The thesis's eq. 3.24: with an ideal wind sensor the robot surges
/// straight up the plume's centre and never casts, whatever the cast
/// distance.
///
/// ```
/// assert_eq!(analysis::theory::ideal_surge_cast_overhead(0.27), 1.0);
/// ```
pub fn ideal_surge_cast_overhead(_d_cast_m: f64) -> f64 {
    1.0
}

/// One iteration (eqs. 3.25-3.30): the surge of length `l`, then the cast
/// at `alpha2` to the plume `d_lost sin|alpha1|` beside; a cast to the
/// wrong side first (eq. 3.23's sides) adds its way out and back, `2
/// d_cast`; `None` where the plume is farther than `d_cast` (eq. 3.27).
///
/// Two readings differ from the printed equations, whose own ideal case
/// (eq. 3.24) and 3.1.3's algorithm they contradict: eq. 3.29's term
/// `d_lost cos(alpha1)` is left out (it would count the surge's last
/// `d_lost` twice, and give `d_o = 1/2` at `alpha1 = alpha2 = 0`), and
/// eq. 3.30's `b = d_cast` is the cast out and back (`2 d_cast`: "first on
/// one side and then on the other", as the simulator drives it).
pub(super) fn surge_cast_iteration(
    d_cast: f64,
    d_lost: f64,
    w: f64,
    alpha1: f64,
    alpha2: f64,
) -> Option<Iteration> {
    let off = d_lost * alpha1.abs().sin();
    let cast = off / alpha2.cos();
    if cast >= d_cast {
        return None;
    }
    let l = surge_length(d_lost, w, alpha1);
    let detour = if wrong_side(alpha1, alpha2) {
        2.0 * d_cast
    } else {
        0.0
    };
    Some(Iteration {
        travelled_m: l + cast + detour,
        upwind_m: l * alpha1.cos() + off * alpha2.tan(),
    })
}
