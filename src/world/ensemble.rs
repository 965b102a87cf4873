//! The state of all drones together (thesis section 2.1.2).

use super::drone::{Action, Drone, DroneStatus};

/// Every operational drone with what it is doing, ordered by drone id.
/// Failed drones are not in it (docs/rules.md, *Dropout*).
pub type EnsembleStatus = Vec<(Drone, DroneStatus)>;

/// Commands a policy issues at one time step: `(drone, action)` pairs. Only the first command
/// to an operational, waiting drone counts; every other one is rejected (docs/rules.md, *One
/// time step*).
pub type NextActions = Vec<(Drone, Action)>;

/// Position in `ensemble` of `drone`, if it is operational.
#[inline]
pub fn find_drone(ensemble: &EnsembleStatus, drone: Drone) -> Option<usize> {
    ensemble.binary_search_by_key(&drone, |&(d, _)| d).ok()
}
