//! Global search: argmin's particle swarm within the stated bounds, on
//! the chosen objective (RMS or maximum world error), seeded.

use argmin::core::{CostFunction, Error, Executor, State};
use argmin::solver::particleswarm::ParticleSwarm;
// argmin 0.10 draws particles with rand 0.8's traits: seed its generator with them.
use rand_xoshiro::rand_core::SeedableRng;
use rand_xoshiro::Xoshiro256PlusPlus;

use super::problem::WorldPlaneProblem;
use super::Objective;

pub struct ObjectiveCost<'a, 'p> {
    pub problem: &'a WorldPlaneProblem<'p>,
    pub objective: Objective,
}

impl ObjectiveCost<'_, '_> {
    pub fn value(&self, free: &[f64]) -> f64 {
        let errors = self.problem.errors(free);
        match self.objective {
            Objective::Rms => super::problem::rms(&errors),
            Objective::Max => errors.iter().cloned().fold(0.0, f64::max),
        }
    }
}

impl CostFunction for ObjectiveCost<'_, '_> {
    type Param = Vec<f64>;
    type Output = f64;

    fn cost(&self, p: &Vec<f64>) -> Result<f64, Error> {
        Ok(self.value(p))
    }
}

/// Runs the swarm; returns the best free parameters and their cost.
pub fn search(
    cost: ObjectiveCost,
    bounds: (Vec<f64>, Vec<f64>),
    particles: usize,
    iterations: u64,
    seed: u64,
) -> Result<(Vec<f64>, f64), Error> {
    let solver = ParticleSwarm::new(bounds, particles)
        .with_rng_generator(Xoshiro256PlusPlus::seed_from_u64(seed));
    let result = Executor::new(cost, solver)
        .configure(|state| state.max_iters(iterations))
        .run()?;
    let state = result.state();
    let best = state
        .get_best_param()
        .map(|p| p.position.clone())
        .ok_or_else(|| Error::msg("particle swarm found no particle"))?;
    Ok((best, state.get_best_cost()))
}
