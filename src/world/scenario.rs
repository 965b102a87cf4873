//! One coverage scenario from deployment to completion (thesis section 2.1.5; docs/rules.md).
//!
//! The engine is event-driven: after a step in which every drone is in the middle of an action
//! and nothing else is due, it jumps straight to the step in which the next action completes,
//! the next failure happens or the policy asked to be woken. Those skipped steps could change
//! nothing, so every result is the one step-by-step stepping gives ([`Stepping::EveryStep`]
//! runs that way, and the tests compare the two).

use std::sync::Arc;

use serde::{Deserialize, Serialize};
use thiserror::Error;

use super::decide::Policy;
use super::drone::Time;
use super::dropout::{Failure, FailurePlan};
use super::ensemble::NextActions;
use super::environment::{EnvError, Environment, Position};
use super::world_state::WorldState;

/// Steps whose commands were non-empty, in time order, exactly as the policy returned them.
pub type MoveHistory = Vec<HistoryEntry>;

#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct HistoryEntry {
    pub t: Time,
    pub commands: NextActions,
}

/// Most drones a scenario may have: each costs memory up front, and a replay or flag asking for
/// billions must get an error, not exhaust memory.
pub const MAX_DRONES: u32 = 100_000;

/// Longest time limit a scenario may have: far beyond any coverage time, and short enough that
/// dropout's per-step draws up to it end in seconds.
pub const MAX_TIME_LIMIT: Time = 1_000_000_000;

/// Default time limit (docs/rules.md).
pub const DEFAULT_TIME_LIMIT: Time = 100_000;

/// How the engine visits time steps; both give the same results.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Stepping {
    /// Skip the steps in which nothing can change.
    #[default]
    EventDriven,
    /// Visit every step and ask the policy at each one.
    EveryStep,
}

/// Everything about a scenario except the environment and the policy.
#[derive(Clone, Debug, PartialEq)]
pub struct ScenarioConfig {
    pub drones: u32,
    /// `None`: the default start (docs/rules.md, *Drones and actions*).
    pub start: Option<Position>,
    pub seed: u64,
    /// Per-step failure probability.
    pub dropout: f64,
    pub scheduled_failures: Vec<Failure>,
    pub time_limit: Time,
    pub stepping: Stepping,
}

impl Default for ScenarioConfig {
    fn default() -> ScenarioConfig {
        ScenarioConfig {
            drones: 1,
            start: None,
            seed: 0,
            dropout: 0.0,
            scheduled_failures: Vec::new(),
            time_limit: DEFAULT_TIME_LIMIT,
            stepping: Stepping::EventDriven,
        }
    }
}

/// Why a scenario cannot start.
#[derive(Debug, Error, PartialEq)]
pub enum ScenarioError {
    #[error(transparent)]
    Environment(#[from] EnvError),
    #[error("a scenario needs at least one drone")]
    NoDrones,
    #[error("{0} drones is more than the {MAX_DRONES} a scenario may have")]
    TooManyDrones(u32),
    #[error("time limit {0} is more than the {MAX_TIME_LIMIT} a scenario may have")]
    TimeLimitTooLarge(Time),
    #[error("dropout probability {0} is not within [0, 1]")]
    BadDropout(f64),
    #[error("a failure is scheduled for drone {0}, but the drones are numbered 1 to {1}")]
    UnknownDrone(u32, u32),
}

/// How a scenario ended, with the counts a batch result reports (docs/result-line.md).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Outcome {
    /// Every cell was FullyObserved before the time limit.
    pub completed: bool,
    /// The coverage time when completed, else the time it stopped: the time limit, or just
    /// after the step at which the policy failed.
    pub time: Time,
    /// Commands that started an action.
    pub decisions: u64,
    /// Commands that were rejected (docs/rules.md, *One time step*).
    pub rejected: u64,
    pub history: MoveHistory,
    pub failures: Vec<Failure>,
    /// Why the policy could not go on ([`Policy::error`]): the scenario stopped there,
    /// incomplete.
    pub error: Option<String>,
}

/// A running scenario at one time, without its policy and history: enough to go on from there
/// exactly as the scenario would have (the failure plan keeps its random draws). Viewers keep
/// these as keyframes to seek in a replay.
#[derive(Clone, Debug)]
pub struct Snapshot {
    world: WorldState,
    time: Time,
    failures: Vec<Failure>,
    plan: FailurePlan,
    time_limit: Time,
    stepping: Stepping,
    decisions: u64,
    rejected: u64,
    error: Option<String>,
}

impl Snapshot {
    pub fn time(&self) -> Time {
        self.time
    }
    pub fn world(&self) -> &WorldState {
        &self.world
    }
}

/// A running scenario: a world, a policy, the clock and what has happened so far.
pub struct Scenario<P> {
    policy: P,
    world: WorldState,
    time: Time,
    history: MoveHistory,
    failures: Vec<Failure>,
    plan: FailurePlan,
    time_limit: Time,
    stepping: Stepping,
    decisions: u64,
    rejected: u64,
    /// Set when the policy reported that it cannot go on; the scenario is then over.
    error: Option<String>,
}

impl<P: Policy> Scenario<P> {
    /// Deploys the drones (they observe where they start) after checking the environment is
    /// valid from the start and the configuration makes sense.
    pub fn new(
        env: Arc<Environment>,
        policy: P,
        config: &ScenarioConfig,
    ) -> Result<Scenario<P>, ScenarioError> {
        let start = config
            .start
            .unwrap_or_else(|| env.footprint().default_start());
        env.validate(start)?;
        if config.drones == 0 {
            return Err(ScenarioError::NoDrones);
        }
        if config.drones > MAX_DRONES {
            return Err(ScenarioError::TooManyDrones(config.drones));
        }
        if config.time_limit > MAX_TIME_LIMIT {
            return Err(ScenarioError::TimeLimitTooLarge(config.time_limit));
        }
        if !(0.0..=1.0).contains(&config.dropout) {
            return Err(ScenarioError::BadDropout(config.dropout));
        }
        if let Some(f) = config
            .scheduled_failures
            .iter()
            .find(|f| f.drone.0 == 0 || f.drone.0 > config.drones)
        {
            return Err(ScenarioError::UnknownDrone(f.drone.0, config.drones));
        }
        Ok(Scenario {
            policy,
            world: WorldState::new(env, start, config.drones),
            time: 0,
            history: Vec::new(),
            failures: Vec::new(),
            plan: FailurePlan::new(
                config.scheduled_failures.clone(),
                config.dropout,
                config.seed,
            ),
            time_limit: config.time_limit,
            stepping: config.stepping,
            decisions: 0,
            rejected: 0,
            error: None,
        })
    }

    pub fn time(&self) -> Time {
        self.time
    }
    pub fn world(&self) -> &WorldState {
        &self.world
    }
    pub fn history(&self) -> &MoveHistory {
        &self.history
    }
    pub fn failures(&self) -> &[Failure] {
        &self.failures
    }
    pub fn policy(&self) -> &P {
        &self.policy
    }
    /// Commands that started an action so far.
    pub fn decisions(&self) -> u64 {
        self.decisions
    }
    /// Commands rejected so far.
    pub fn rejected(&self) -> u64 {
        self.rejected
    }

    /// The scenario's state now, without the policy and the history.
    pub fn snapshot(&self) -> Snapshot {
        Snapshot {
            world: self.world.clone(),
            time: self.time,
            failures: self.failures.clone(),
            plan: self.plan.clone(),
            time_limit: self.time_limit,
            stepping: self.stepping,
            decisions: self.decisions,
            rejected: self.rejected,
            error: self.error.clone(),
        }
    }

    /// Goes on from `snapshot` with `policy`, which must be the policy's state at the
    /// snapshot's time (for [`crate::world::HistoryPlayback`]: positioned at that time).
    /// The history then holds only the entries after the snapshot; failures and counts hold
    /// everything.
    pub fn resume(snapshot: Snapshot, policy: P) -> Scenario<P> {
        Scenario {
            policy,
            world: snapshot.world,
            time: snapshot.time,
            history: Vec::new(),
            failures: snapshot.failures,
            plan: snapshot.plan,
            time_limit: snapshot.time_limit,
            stepping: snapshot.stepping,
            decisions: snapshot.decisions,
            rejected: snapshot.rejected,
            error: snapshot.error,
        }
    }

    /// Complete, out of time, or stopped by the policy's error.
    pub fn is_over(&self) -> bool {
        self.world.is_complete() || self.time >= self.time_limit || self.error.is_some()
    }

    /// Why the policy could not go on, once it said so.
    pub fn error(&self) -> Option<&str> {
        self.error.as_deref()
    }

    /// Runs one visited time step, then skips the steps in which nothing can change.
    /// Does nothing once the scenario is over.
    pub fn advance(&mut self) {
        self.advance_capped(Time::MAX);
    }

    /// Advances until the time is `t` exactly (or the scenario is over), never skipping past
    /// it: visiting a quiet step changes nothing, so the results are the same.
    pub fn advance_to(&mut self, t: Time) {
        while self.time < t && !self.is_over() {
            self.advance_capped(t);
        }
    }

    /// [`Scenario::advance`], skipping no further than `cap`.
    fn advance_capped(&mut self, cap: Time) {
        if self.is_over() {
            return;
        }
        let t = self.time;
        let failed = self
            .plan
            .apply(t, &mut self.world, self.time_limit, &mut self.failures);
        let ask = match self.stepping {
            Stepping::EveryStep => true,
            Stepping::EventDriven => {
                failed
                    || (self.world.any_waiting() && self.policy.acts_when_drones_wait())
                    || self.policy.wake_time(t).is_some_and(|w| w <= t)
            }
        };
        let actions = if ask {
            let actions = self.policy.next_move(&self.world.view(t));
            self.error = self.policy.error();
            actions
        } else {
            NextActions::new()
        };
        let count = self.world.update_state(&actions);
        self.decisions += u64::from(count.accepted);
        self.rejected += u64::from(count.rejected);
        if !actions.is_empty() {
            self.history.push(HistoryEntry {
                t,
                commands: actions,
            });
        }
        self.time = t + 1;
        if self.stepping == Stepping::EventDriven && !self.is_over() {
            self.skip_quiet_steps(cap);
        }
    }

    /// Jumps to the next step in which something can happen: an action completes, a failure
    /// is due, or the policy is to be asked; never past `cap`.
    fn skip_quiet_steps(&mut self, cap: Time) {
        let now = self.time;
        if self.world.any_waiting() && self.policy.acts_when_drones_wait() {
            return;
        }
        // The step starting at `now + steps - 1` completes the soonest action.
        let mut target = match self.world.steps_to_next_completion() {
            Some(steps) => now + Time::from(steps) - 1,
            None => self.time_limit,
        };
        if let Some(f) = self.plan.next_time(now, &self.world, self.time_limit) {
            target = target.min(f);
        }
        if let Some(w) = self.policy.wake_time(now) {
            target = target.min(w.max(now));
        }
        target = target.min(self.time_limit).min(cap);
        if target > now {
            self.world.skip(target - now);
            self.time = target;
        }
    }

    /// Steps until the scenario is complete or out of time.
    pub fn run_to_end(&mut self) {
        while !self.is_over() {
            self.advance();
        }
    }

    /// Ends the scenario: how it went, and the policy to carry into the next one
    /// (see [`crate::world::PersistentPolicy`]).
    pub fn finish(self) -> (Outcome, P) {
        let outcome = Outcome {
            completed: self.world.is_complete(),
            time: self.time,
            decisions: self.decisions,
            rejected: self.rejected,
            history: self.history,
            failures: self.failures,
            error: self.error,
        };
        (outcome, self.policy)
    }

    /// Runs to completion or the time limit.
    pub fn run(mut self) -> (Outcome, P) {
        self.run_to_end();
        self.finish()
    }
}
