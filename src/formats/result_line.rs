//! One scenario's result, shaped like a batch result line (SPEC section 8).

use serde::{Deserialize, Serialize};

use crate::world::Time;

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ResultLine {
    /// The environment file as given.
    pub env: String,
    pub policy: String,
    pub drones: u32,
    pub seed: u64,
    pub dropout: f64,
    pub completed: bool,
    /// Coverage time when completed, else the time the scenario stopped at.
    pub time: Time,
    /// A lower bound on the coverage time (`crate::bound`); `null` when not computed.
    pub lower_bound: Option<Time>,
    pub cells: usize,
    /// Commands that started an action.
    pub decisions: u64,
    pub rejected: u64,
    pub failures: usize,
    /// Wall-clock time of the simulation, policy included, in milliseconds.
    pub wall_ms: f64,
    /// The replay written for this scenario, if any.
    pub replay: Option<String>,
}
