//! Batch evaluation (docs/result-line.md, docs/cli.md): a policy over many environments, one
//! result line per scenario, each scenario guarded so that a broken one becomes a failed line
//! and the batch goes on.
//!
//! A scenario fails, with the reason in its line's `error`, when its environment cannot be
//! read or is invalid, when its policy panics, or when it stalls: no new cell becomes
//! FullyObserved for [`Settings::stall_limit`] steps of simulated time.
//!
//! This module runs scenarios and builds their lines and replays; reading the environment
//! files and writing the results is the caller's (`formats`, the command line).

mod guard;
mod plan;
pub mod plot;
pub mod summary;

use std::sync::Arc;
use std::time::Instant;

use crate::bound::lower_bound;
use crate::formats::replay::Replay;
use crate::formats::result_line::ResultLine;
use crate::policy::{PersistentPolicy, Policy, PolicyContext, PolicyError, PolicySpec, build};
use crate::world::{Environment, Outcome, Scenario, ScenarioConfig, Time, WorldState};

pub use guard::{catch, install_quiet_hook};
pub use plan::{Done, Matcher, Plan, Seeds, Shard};

/// Default for [`Settings::stall_limit`].
pub const DEFAULT_STALL_LIMIT: Time = 20_000;

/// What every scenario of a batch shares.
#[derive(Clone, Debug)]
pub struct Settings {
    pub policy: PolicySpec,
    pub drones: u32,
    pub dropout: f64,
    pub time_limit: Time,
    /// Stop a scenario, as failed, after this many steps without a new FullyObserved cell;
    /// `None` never stops one early.
    pub stall_limit: Option<Time>,
    /// Record a replay of every scenario that ran.
    pub record: bool,
}

impl Settings {
    fn config(&self, seed: u64) -> ScenarioConfig {
        ScenarioConfig {
            drones: self.drones,
            seed,
            dropout: self.dropout,
            time_limit: self.time_limit,
            ..ScenarioConfig::default()
        }
    }

    /// Builds the policy for one scenario (or one persistent sequence) with `seed`.
    pub fn build_policy(&self, seed: u64) -> Result<Box<dyn PersistentPolicy>, PolicyError> {
        build(
            &self.policy,
            &PolicyContext {
                drones: self.drones,
                seed,
            },
        )
    }
}

/// An environment of a batch: its name as given or found, and its contents or why it could
/// not be read.
#[derive(Clone, Debug)]
pub struct BatchEnv {
    pub name: String,
    pub env: Result<Arc<Environment>, String>,
}

/// One scenario's result line, and its replay when recorded.
#[derive(Clone, Debug)]
pub struct Evaluation {
    pub line: ResultLine,
    pub replay: Option<Replay>,
}

/// Runs one scenario with a policy of its own.
pub fn evaluate(env: &BatchEnv, seed: u64, settings: &Settings) -> Evaluation {
    let mut policy = None;
    evaluate_with(env, seed, settings, &mut policy, false)
}

/// Scenarios in the moving average of a persistent batch's learning curve.
pub const CURVE_WINDOW: usize = 10;

/// Runs one persistent sequence (thesis section 2.3): the environments in the order given,
/// the policy for each being the `cleanup` of the one before, starting from `initial` (say a
/// learned state) or a newly built one. A scenario that cannot start leaves the policy as it
/// was; after a panic the policy's state is unknown, so the next scenario gets a newly built
/// one. `each` receives every scenario's evaluation as it ends, with the learning curve
/// (`ratio`, `moving_average`) filled in. Returns the policy after the last scenario.
pub fn evaluate_sequence(
    envs: &[BatchEnv],
    seed: u64,
    settings: &Settings,
    initial: Option<Box<dyn PersistentPolicy>>,
    mut each: impl FnMut(Evaluation),
) -> Option<Box<dyn PersistentPolicy>> {
    let mut policy = initial;
    let mut recent: std::collections::VecDeque<f64> = std::collections::VecDeque::new();
    for env in envs {
        let mut evaluation = evaluate_with(env, seed, settings, &mut policy, true);
        let line = &mut evaluation.line;
        if let (true, Some(bound)) = (line.completed, line.lower_bound.filter(|&b| b > 0)) {
            let ratio = line.time as f64 / bound as f64;
            if recent.len() == CURVE_WINDOW {
                recent.pop_front();
            }
            recent.push_back(ratio);
            line.ratio = Some(round6(ratio));
            line.moving_average = Some(round6(recent.iter().sum::<f64>() / recent.len() as f64));
        }
        each(evaluation);
    }
    policy
}

fn round6(x: f64) -> f64 {
    (x * 1e6).round() / 1e6
}

/// Runs one scenario with the policy in `carried` (cleaned up for this scenario when
/// `persistent`), or a new one when there is none; leaves the policy in `carried` for the
/// next scenario, or `None` after a panic.
fn evaluate_with(
    env: &BatchEnv,
    seed: u64,
    settings: &Settings,
    carried: &mut Option<Box<dyn PersistentPolicy>>,
    persistent: bool,
) -> Evaluation {
    let mut line = ResultLine {
        env: env.name.clone(),
        policy: settings.policy.name.clone(),
        params: settings.policy.params.clone(),
        drones: settings.drones,
        seed,
        dropout: settings.dropout,
        ..ResultLine::default()
    };
    let fail = |mut line: ResultLine, error: String| Evaluation {
        line: {
            line.error = Some(error);
            line
        },
        replay: None,
    };
    let environment = match &env.env {
        Ok(e) => Arc::clone(e),
        Err(why) => return fail(line, why.clone()),
    };
    line.cells = environment.footprint().len();
    let config = settings.config(seed);
    let start = environment.footprint().default_start();
    if let Err(e) = environment.validate(start) {
        return fail(line, e.to_string());
    }
    line.lower_bound = Some(lower_bound(&environment, start, settings.drones).value());

    let mut policy = match carried.take() {
        Some(mut policy) => {
            if persistent {
                let world = WorldState::new(Arc::clone(&environment), start, settings.drones);
                let next = world.view(0);
                if let Err(why) = catch(|| policy.cleanup(&next)) {
                    return fail(line, format!("the policy panicked in cleanup: {why}"));
                }
            }
            policy
        }
        None => match settings.build_policy(seed) {
            Ok(p) => p,
            Err(e) => return fail(line, e.to_string()),
        },
    };
    let clock = Instant::now();
    let simulated = catch(|| {
        simulate(
            Arc::clone(&environment),
            &mut policy,
            &config,
            settings.stall_limit,
        )
    });
    let wall_ms = clock.elapsed().as_secs_f64() * 1e3;
    line.wall_ms = (wall_ms * 1000.0).round() / 1000.0;
    let (outcome, stalled) = match simulated {
        Ok(Ok(run)) => run,
        Ok(Err(e)) => return fail(line, e.to_string()),
        Err(why) => return fail(line, format!("the policy panicked: {why}")),
    };
    if persistent {
        *carried = Some(policy);
    }
    line.completed = outcome.completed;
    line.time = outcome.time;
    line.decisions = outcome.decisions;
    line.rejected = outcome.rejected;
    line.failures = outcome.failures.len();
    line.error = match &outcome.error {
        Some(error) => Some(format!("{error} (stopped at t = {})", outcome.time)),
        None => stalled,
    };
    let replay = settings.record.then(|| {
        // A stalled scenario stopped before its time limit; recording the time it stopped
        // at as the limit keeps the replay true to what ran (`oprc verify` accepts it).
        let config = ScenarioConfig {
            time_limit: outcome.time.min(config.time_limit),
            ..config
        };
        let mut replay = Replay::record(&environment, &config, settings.policy.clone(), &outcome);
        replay.map = std::path::Path::new(&env.name)
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned());
        replay
    });
    Evaluation { line, replay }
}

/// Runs a scenario to its end, or until it stalls: then the outcome is incomplete at the time
/// it stopped, with the reason.
fn simulate<P: Policy>(
    env: Arc<Environment>,
    policy: P,
    config: &ScenarioConfig,
    stall_limit: Option<Time>,
) -> Result<(Outcome, Option<String>), crate::world::ScenarioError> {
    let mut scenario = Scenario::new(env, policy, config)?;
    let mut last_progress = (scenario.world().info().fully_observed_count(), 0);
    let mut stalled = None;
    while !scenario.is_over() {
        scenario.advance();
        let (covered, t) = (
            scenario.world().info().fully_observed_count(),
            scenario.time(),
        );
        if covered > last_progress.0 {
            last_progress = (covered, t);
        } else if let Some(limit) = stall_limit
            && t - last_progress.1 >= limit
            && !scenario.is_over()
        {
            stalled = Some(format!(
                "no progress: no new cell covered from t = {} to t = {t} (stall limit {limit})",
                last_progress.1
            ));
            break;
        }
    }
    // The engine may jump straight to the time limit when nothing can happen (a policy with
    // nothing left to say): that is a stall too.
    if stalled.is_none()
        && !scenario.world().is_complete()
        && let Some(limit) = stall_limit
        && scenario.time() - last_progress.1 >= limit
    {
        stalled = Some(format!(
            "no progress: no new cell covered from t = {} to t = {} (stall limit {limit})",
            last_progress.1,
            scenario.time()
        ));
    }
    let (outcome, _) = scenario.finish();
    Ok((outcome, stalled))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::formats::env_file::parse;
    use crate::world::{NextActions, WorldView};

    /// A policy that breaks at its third decision.
    struct Breaks(u32);

    impl Policy for Breaks {
        fn next_move(&mut self, view: &WorldView<'_>) -> NextActions {
            self.0 += 1;
            assert!(self.0 < 3, "policy gave up at t = {}", view.time);
            view.waiting_drones()
                .map(|(d, _)| (d, crate::world::Action::Hover))
                .collect()
        }
    }

    #[test]
    fn a_panicking_policy_is_caught_with_its_message_and_place() {
        install_quiet_hook();
        let env = Arc::new(parse("LLL\nLHL\nLLL\n").unwrap());
        let caught = catch(|| simulate(env, Breaks(0), &ScenarioConfig::default(), None))
            .map(|_| ())
            .unwrap_err();
        assert!(
            caught.starts_with("policy gave up at t = 2 at src/batch/mod.rs:"),
            "{caught}"
        );
    }

    #[test]
    fn a_policy_that_only_hovers_stalls_at_the_limit() {
        let env = Arc::new(parse("LLL\nLHL\nLLL\n").unwrap());
        let hover = crate::policy::ScriptPolicy::parse("1:Hover*1000", 1).unwrap();
        let (outcome, stalled) =
            simulate(env, hover, &ScenarioConfig::default(), Some(50)).unwrap();
        assert_eq!((outcome.completed, outcome.time), (false, 50));
        assert_eq!(
            stalled.as_deref(),
            Some("no progress: no new cell covered from t = 0 to t = 50 (stall limit 50)")
        );
    }
}
