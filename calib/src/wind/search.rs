//! The board's search, written once for both arithmetics: successive
//! approximation around the previous estimate, a parabola through the last
//! three costs, and a full-circle search for the first sample, whenever
//! the fit is poor, and for every sample of a board without the prior
//! term. Steps are counted in search units, 1/1024 of the circle
//! (0.3515625 degrees) for the second board's 0.7 degrees (in general the
//! [`EstimatorOptions::units_per_circle`]), which both the degrees of the
//! floating-point estimator and the binary angles of the fixed-point one
//! hold exactly, so that the two take the very same steps and differ only
//! in arithmetic. A resolution at least the table's spacing (the first
//! board's 10 degrees) evaluates every angle of its lattice instead, with
//! no refinement: what that board's main CPU did.
//!
//! The last step is 0.3515625 degrees: the one before, 0.703125, would leave
//! estimates on a lattice just coarser than the 0.7 degrees asked for. The
//! parabola through the costs at the last point and its two neighbours
//! costs two evaluations and one division, and it is what makes the two
//! arithmetics agree: without it, where the cost has two nearly equal grid
//! points (a flat minimum), their last-digit differences picked different
//! ones, two steps (0.70 degrees) apart. An estimate costs about 20
//! evaluations, about 95 with a full-circle search.

use super::board::EstimatorOptions;
use super::board::TABLE_ANGLES;

/// The lattice and the kind of search an estimator's options make.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Grid {
    /// Search units per circle.
    units: i32,
    /// Evaluate the whole lattice (no refinement).
    exhaustive: bool,
    /// With the prior term (and the window around the previous estimate).
    prior: bool,
}

impl Grid {
    pub(crate) fn new(options: &EstimatorOptions) -> Self {
        Grid {
            units: options.units_per_circle() as i32,
            exhaustive: options.exhaustive(),
            prior: options.prior,
        }
    }

    /// First step of the windowed search: 22.5 degrees (64 units of
    /// 1024), so that the window reaches about +-45 degrees.
    fn window_units(&self) -> i32 {
        self.units / 16
    }

    /// Units between table angles (16 of 1024).
    fn table_units(&self) -> i32 {
        self.units / TABLE_ANGLES as i32
    }
}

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

/// The best of `count` angles `every` units apart from 0.
fn best_of<L: Landscape>(
    l: &L,
    count: i32,
    every: i32,
    prior: Option<L::Angle>,
) -> (L::Angle, L::Cost) {
    let mut best = (l.zero(), l.cost(l.zero(), prior));
    for k in 1..count {
        let a = l.moved(l.zero(), k * every);
        let c = l.cost(a, prior);
        if c < best.1 {
            best = (a, c);
        }
    }
    best
}

/// The best of the 64 table angles (no prior), refined.
fn full_circle<L: Landscape>(l: &L, grid: &Grid) -> (L::Angle, L::Cost) {
    let start = best_of(l, TABLE_ANGLES as i32, grid.table_units(), None);
    refine(l, start.0, grid.table_units() / 2, None)
}

/// One estimate given the previous one.
pub(crate) fn search<L: Landscape>(
    l: &L,
    grid: &Grid,
    previous: Option<L::Angle>,
) -> (L::Angle, L::Cost) {
    let previous = previous.filter(|_| grid.prior);
    if grid.exhaustive {
        return best_of(l, grid.units, 1, previous);
    }
    match previous {
        None => full_circle(l, grid),
        Some(prev) => {
            let (a, c) = refine(l, prev, grid.window_units(), Some(prev));
            if l.poor(a) {
                let (fa, fc) = full_circle(l, grid);
                if fc < c {
                    return (fa, fc);
                }
            }
            (a, c)
        }
    }
}
