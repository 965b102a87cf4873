//! The world model and its rules: pure, deterministic, no I/O and no drawing.
//!
//! Names follow the thesis (chapter 2) so each concept has one home: [`Environment`] and
//! [`Patch`] are the truth, [`EnvironmentInfo`] is what the drones know, [`WorldState`] steps
//! the drones, [`Scenario`] runs a policy against it.

pub mod decide;
mod drone;
mod dropout;
mod ensemble;
mod environment;
mod knowledge;
pub mod rng;
mod scenario;
mod world_state;

pub use decide::{Annotation, HistoryPlayback, PersistentPolicy, Policy, PolicyParams, PolicySpec};
pub use drone::{
    Action, Altitude, CardinalDir, Drone, DronePosition, DroneStatus, IntercardinalDir, Time,
    UnknownAction, VerticalDir,
};
pub use dropout::{Failure, FailurePlan};
pub use ensemble::{EnsembleStatus, NextActions, find_drone};
pub use environment::{
    DetailReq, EnvError, Environment, Footprint, Grid, MAX_GRID_CELLS, NEIGHBOR_OFFSETS, Patch,
    Position, block_around,
};
pub use knowledge::{EnvironmentInfo, PatchInfo};
pub use scenario::{
    DEFAULT_TIME_LIMIT, HistoryEntry, MAX_DRONES, MAX_TIME_LIMIT, MoveHistory, Outcome, Scenario,
    ScenarioConfig, ScenarioError, Snapshot, Stepping,
};
pub use world_state::{CommandCount, WorldState, WorldView, is_valid};
