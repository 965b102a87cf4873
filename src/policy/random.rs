//! The `random` policy: every waiting drone gets a uniformly random valid action. The floor any
//! real policy must beat.

use rand_chacha::ChaCha8Rng;

use crate::world::rng::{Stream, seeded, uniform_below};
use crate::world::{Action, NextActions, WorldView, is_valid};

use super::{NamedPolicy, PersistentPolicy, Policy, PolicyContext, PolicyError};

#[derive(Clone, Debug)]
pub struct RandomPolicy {
    rng: ChaCha8Rng,
    /// Whether Hover is among the choices (it wastes a step, so off by default).
    hover: bool,
}

impl RandomPolicy {
    pub fn new(rng: ChaCha8Rng, hover: bool) -> RandomPolicy {
        RandomPolicy { rng, hover }
    }
}

crate::policy_params! {
    /// The parameters of [`RandomPolicy`].
    pub struct RandomParams {
        seed: Option<u64> = None, shown "the scenario's seed";
            "seed of the policy's own random stream",
        hover: bool = false; "whether Hover is among the choices",
    }
}

impl NamedPolicy for RandomPolicy {
    const NAME: &'static str = "random";
    const SUMMARY: &'static str =
        "every waiting drone takes a uniformly random valid action (the floor)";
    type Params = RandomParams;
    fn build(p: RandomParams, ctx: &PolicyContext) -> Result<RandomPolicy, PolicyError> {
        let seed = p.seed.unwrap_or(ctx.seed);
        Ok(RandomPolicy::new(seeded(seed, Stream::Policy), p.hover))
    }
}

impl Policy for RandomPolicy {
    fn next_move(&mut self, view: &WorldView<'_>) -> NextActions {
        let footprint = view.info.footprint();
        let mut actions = NextActions::new();
        for (drone, at) in view.waiting_drones() {
            let mut choices = [Action::Hover; 11];
            let mut n = 0;
            for action in Action::ALL {
                if (action != Action::Hover || self.hover) && is_valid(footprint, at, action) {
                    choices[n] = action;
                    n += 1;
                }
            }
            // A vertical move is always valid, so there is at least one choice.
            let pick = uniform_below(&mut self.rng, n as u64) as usize;
            actions.push((drone, choices[pick]));
        }
        actions
    }
}

impl PersistentPolicy for RandomPolicy {
    /// Nothing to learn; the generator simply carries on, so a sequence of scenarios is one
    /// reproducible stream.
    fn cleanup(&mut self, _next: &WorldView<'_>) {}
}
