//! Running a recorded scenario again under its policy (`oprc verify --rerun`): the replay
//! names the policy, and only this layer can build one from its name. A replay is data,
//! often someone else's: the program a `cmd:` policy names runs only when the caller allows
//! it ([`Programs::Allow`]).

use std::sync::Arc;

use thiserror::Error;

use crate::formats::replay::{Replay, ReplayError};
use crate::world::{Scenario, Time};

use super::{PolicyContext, PolicyError, build, external};

/// Why a recorded run could not be repeated.
#[derive(Debug, Error)]
pub enum RerunError {
    #[error(transparent)]
    Replay(#[from] ReplayError),
    #[error(transparent)]
    Policy(#[from] PolicyError),
    #[error(
        "its policy '{0}' is a program, which re-running would start; pass --allow-cmd if you \
         trust this replay and that program"
    )]
    ProgramNotAllowed(String),
}

/// Whether [`rerun`] may start the program an external policy (`cmd:…`) names.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Programs {
    Refuse,
    Allow,
}

/// A recorded run done again: its replay, and why the policy stopped it, if it did.
#[derive(Clone, Debug)]
pub struct Rerun {
    pub replay: Replay,
    /// The policy's error ([`crate::world::Outcome::error`]) and the time it stopped at.
    pub error: Option<(String, Time)>,
}

/// Runs the policy `replay` names again, with the recorded seed and options, and records that
/// run: for a deterministic policy it equals `replay`. An external policy's program is
/// started only with [`Programs::Allow`]. A policy that fails again (a program that crashes
/// or hangs) says why in [`Rerun::error`].
///
/// ```
/// use oprc::formats::replay::Replay;
/// use oprc::policy::{Programs, RerunError, rerun};
/// # let text = include_str!("../../fuzz/seeds/replay_reader/thesis-fig3-1-3x3-script.json");
/// let mut replay = Replay::from_json(text).unwrap();
/// assert_eq!(rerun(&replay, Programs::Refuse).unwrap().replay.to_json(), replay.to_json());
/// replay.policy.name = "cmd:touch pwned".into();
/// let refused = rerun(&replay, Programs::Refuse).unwrap_err();
/// assert!(matches!(refused, RerunError::ProgramNotAllowed(_)));
/// ```
pub fn rerun(replay: &Replay, programs: Programs) -> Result<Rerun, RerunError> {
    if programs == Programs::Refuse && replay.policy.name.starts_with(external::PREFIX) {
        return Err(RerunError::ProgramNotAllowed(replay.policy.name.clone()));
    }
    let env = replay.environment()?;
    let config = replay.config();
    let ctx = PolicyContext {
        drones: replay.drones,
        seed: replay.seed,
    };
    let policy = build(&replay.policy, &ctx)?;
    let (outcome, _) = Scenario::new(Arc::new(env.clone()), policy, &config)
        .map_err(ReplayError::from)?
        .run();
    let mut again = Replay::record(&env, &config, replay.policy.clone(), &outcome);
    // The name is the file's, not the run's: the rerun keeps it.
    again.map = replay.map.clone();
    Ok(Rerun {
        replay: again,
        error: outcome.error.clone().map(|e| (e, outcome.time)),
    })
}
