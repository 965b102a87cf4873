//! Drone failures: scheduled ones and random dropout (docs/rules.md, *Dropout*).
//!
//! Dropout is one Bernoulli draw per time step while at least two drones are operational, and
//! on a hit one uniform draw for the victim. The draws are made ahead of time (the next hit is
//! looked up when the engine wants to skip steps), in exactly the order step-by-step stepping
//! would make them, so skipping steps never changes which drone fails when.

use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use super::drone::{Drone, Time};
use super::rng::{Bernoulli, Stream, seeded, uniform_below};
use super::world_state::WorldState;

/// A drone failing at a time step (applied at the start of step `t`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct Failure {
    pub t: Time,
    pub drone: Drone,
}

/// Every failure a scenario will attempt: the scheduled ones and the dropout draws.
#[derive(Clone, Debug)]
pub struct FailurePlan {
    /// Ordered by time; same-time failures keep the order they were given in.
    scheduled: Vec<Failure>,
    next_scheduled: usize,
    dropout: Option<DropoutDraws>,
}

#[derive(Clone, Debug)]
struct DropoutDraws {
    trial: Bernoulli,
    rng: ChaCha8Rng,
    /// The steps before this one have had their draw.
    drawn_to: Time,
    /// A drawn hit not yet applied.
    hit: Option<Time>,
}

impl FailurePlan {
    /// `dropout` is the per-step failure probability, within [0, 1].
    pub fn new(mut scheduled: Vec<Failure>, dropout: f64, seed: u64) -> FailurePlan {
        scheduled.sort_by_key(|f| f.t);
        let trial = Bernoulli::new(dropout);
        let dropout = (!trial.is_never()).then(|| DropoutDraws {
            trial,
            rng: seeded(seed, Stream::Dropout),
            drawn_to: 0,
            hit: None,
        });
        FailurePlan {
            scheduled,
            next_scheduled: 0,
            dropout,
        }
    }

    /// The earliest time in `now..limit` at which a failure may happen.
    pub fn next_time(&mut self, now: Time, world: &WorldState, limit: Time) -> Option<Time> {
        if world.ensemble().len() < 2 {
            return None;
        }
        let scheduled = self.scheduled.get(self.next_scheduled).map(|f| f.t);
        let drawn = self.dropout.as_mut().and_then(|d| d.next_hit(limit));
        let next = match (scheduled, drawn) {
            (Some(a), Some(b)) => Some(a.min(b)),
            (a, b) => a.or(b),
        };
        debug_assert!(next.is_none_or(|t| t >= now));
        next
    }

    /// Applies the failures of time `now` to `world`, appending those that happened to
    /// `happened`. Returns whether any did.
    pub fn apply(
        &mut self,
        now: Time,
        world: &mut WorldState,
        limit: Time,
        happened: &mut Vec<Failure>,
    ) -> bool {
        if self.dropout.is_none() && self.next_scheduled == self.scheduled.len() {
            return false; // nothing left that could fail
        }
        let before = happened.len();
        while let Some(&f) = self.scheduled.get(self.next_scheduled) {
            if f.t > now {
                break;
            }
            self.next_scheduled += 1;
            if f.t == now && world.fail(f.drone) {
                happened.push(f);
            }
        }
        let operational = world.ensemble().len();
        if operational >= 2
            && let Some(d) = self.dropout.as_mut()
            && d.next_hit(limit) == Some(now)
        {
            d.hit = None;
            let victim = world.ensemble()[uniform_below(&mut d.rng, operational as u64) as usize].0;
            world.fail(victim);
            happened.push(Failure {
                t: now,
                drone: victim,
            });
        }
        happened.len() > before
    }
}

impl DropoutDraws {
    /// The next step (below `limit`) whose draw is a hit, drawing as far as needed.
    fn next_hit(&mut self, limit: Time) -> Option<Time> {
        while self.hit.is_none() && self.drawn_to < limit {
            let t = self.drawn_to;
            self.drawn_to += 1;
            if self.trial.sample(&mut self.rng) {
                self.hit = Some(t);
            }
        }
        self.hit
    }
}
