//! Running a recorded scenario again under its policy (`oprc verify --rerun`): the replay
//! names the policy, and only this layer can build one from its name.

use std::sync::Arc;

use thiserror::Error;

use crate::formats::replay::{Replay, ReplayError};
use crate::world::Scenario;

use super::{PolicyContext, PolicyError, build};

/// Why a recorded run could not be repeated.
#[derive(Debug, Error)]
pub enum RerunError {
    #[error(transparent)]
    Replay(#[from] ReplayError),
    #[error(transparent)]
    Policy(#[from] PolicyError),
}

/// Runs the policy `replay` names again, with the recorded seed and options, and records that
/// run: for a deterministic policy it equals `replay`.
pub fn rerun(replay: &Replay) -> Result<Replay, RerunError> {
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
    Ok(Replay::record(
        &env,
        &config,
        replay.policy.clone(),
        &outcome,
    ))
}
