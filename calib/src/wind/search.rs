//! The board's search, written once for both arithmetics: successive
//! approximation around the previous estimate, a parabola through the last
//! three costs, and a full-circle search for the first sample and whenever
//! the fit is poor. Steps are counted in search units of 1/1024 of the
//! circle (0.3515625 degrees), which both the degrees of the floating-point
//! estimator and the binary angles of the fixed-point one hold exactly, so
//! that the two take the very same steps and differ only in arithmetic.
//!
//! The last step is 0.3515625 degrees: the one before, 0.703125, would leave
//! estimates on a lattice just coarser than the 0.7 degrees asked for. The
//! parabola through the costs at the last point and its two neighbours
//! costs two evaluations and one division, and it is what makes the two
//! arithmetics agree: without it, where the cost has two nearly equal grid
//! points (a flat minimum), their last-digit differences picked different
//! ones, two steps (0.70 degrees) apart. An estimate costs about 20
//! evaluations, about 95 with a full-circle search.

use super::table::TABLE_ANGLES;

/// First step of the windowed search: 64 units, 22.5 degrees (the window
/// reaches about +-45 degrees).
pub(crate) const WINDOW_UNITS: i32 = 64;
/// Table angles are 16 units apart.
const TABLE_UNITS: i32 = 16;

/// One sample's cost over the circle, in some arithmetic.
pub(crate) trait Landscape {
    /// An angle.
    type Angle: Copy;
    /// A cost (smaller is better).
    type Cost: Copy + PartialOrd;
    /// The angle 0.
    fn zero(&self) -> Self::Angle;
    /// `a` moved by `units` of 1/1024 of the circle.
    fn moved(&self, a: Self::Angle, units: i32) -> Self::Angle;
    /// The sensor term plus, with a previous angle, the prior term.
    fn cost(&self, a: Self::Angle, prior: Option<Self::Angle>) -> Self::Cost;
    /// True if the sensor term at `a` says the search lost the wind.
    fn poor(&self, a: Self::Angle) -> bool;
    /// The minimum of the parabola through the costs one unit left of,
    /// at, and one unit right of `centre` (within a unit of `centre`).
    fn vertex(
        &self,
        centre: Self::Angle,
        left: Self::Cost,
        at: Self::Cost,
        right: Self::Cost,
    ) -> Self::Angle;
}

/// Successive approximation from `centre` with a first step of `units`,
/// halved down to one unit, then the parabola; the estimate and its cost.
fn refine<L: Landscape>(
    l: &L,
    mut centre: L::Angle,
    mut units: i32,
    prior: Option<L::Angle>,
) -> (L::Angle, L::Cost) {
    let mut best = l.cost(centre, prior);
    while units >= 1 {
        for candidate in [l.moved(centre, -units), l.moved(centre, units)] {
            let c = l.cost(candidate, prior);
            if c < best {
                best = c;
                centre = candidate;
            }
        }
        units /= 2;
    }
    let left = l.cost(l.moved(centre, -1), prior);
    let right = l.cost(l.moved(centre, 1), prior);
    let angle = l.vertex(centre, left, best, right);
    (angle, l.cost(angle, prior))
}

/// The best of the 64 table angles (no prior), refined.
fn full_circle<L: Landscape>(l: &L) -> (L::Angle, L::Cost) {
    let mut start = (l.zero(), l.cost(l.zero(), None));
    for k in 1..TABLE_ANGLES as i32 {
        let a = l.moved(l.zero(), k * TABLE_UNITS);
        let c = l.cost(a, None);
        if c < start.1 {
            start = (a, c);
        }
    }
    refine(l, start.0, TABLE_UNITS / 2, None)
}

/// One estimate given the previous one.
pub(crate) fn search<L: Landscape>(l: &L, previous: Option<L::Angle>) -> (L::Angle, L::Cost) {
    match previous {
        None => full_circle(l),
        Some(prev) => {
            let (a, c) = refine(l, prev, WINDOW_UNITS, Some(prev));
            if l.poor(a) {
                let (fa, fc) = full_circle(l);
                if fc < c {
                    return (fa, fc);
                }
            }
            (a, c)
        }
    }
}
