//! Casting (3.3.3): the ideal sensor's closed form (eq. 3.5) and one
//! iteration with a noisy sensor (eqs. 3.7-3.11).

use super::Iteration;

/// The thesis's eq. 3.5: the distance overhead of casting at upwind angle
/// `beta_rad` with an ideal wind sensor in a straight plume of width
/// `plume_width_m`, `f = d_lost / w` (eq. 3.6). At least `1 / cos(beta)`.
///
/// ```
/// // f = 0.614 / 0.354 = 1.734, the thesis's simulation (Table 3.2).
/// let d_o = analysis::theory::ideal_casting_overhead(30f64.to_radians(), 0.614, 0.354);
/// assert!((d_o - 1.423).abs() < 5e-4);
/// assert!(d_o >= 1.0 / 30f64.to_radians().cos());
/// ```
pub fn ideal_casting_overhead(beta_rad: f64, d_lost_m: f64, plume_width_m: f64) -> f64 {
    let f = d_lost_m / plume_width_m;
    let s = beta_rad.sin();
    (1.0 / s + f * (1.0 + s)) / ((1.0 / s + f) * beta_rad.cos())
}

/// One iteration (eqs. 3.7-3.11): upwind at `beta - alpha1` from the edge
/// the robot reacquired the plume at (across the plume, width `w'`, when
/// that angle is positive), lost after `d_lost`, then cross-wind at
/// `alpha2` back; `None` where eq. 3.9 says the robot turns away.
pub(super) fn casting_iteration(
    beta: f64,
    d_lost: f64,
    w: f64,
    alpha1: f64,
    alpha2: f64,
) -> Option<Iteration> {
    let gamma = beta - alpha1;
    if alpha2 >= gamma {
        return None;
    }
    let w_prime = if alpha1 < beta { w } else { 0.0 };
    let across = if w_prime > 0.0 {
        w_prime / gamma.abs().sin()
    } else {
        0.0
    };
    let l = across + d_lost;
    let off = d_lost * gamma.abs().sin();
    Some(Iteration {
        travelled_m: l + off / alpha2.cos(),
        upwind_m: l * gamma.cos() + off * alpha2.tan(),
    })
}
