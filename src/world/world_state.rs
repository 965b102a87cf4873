//! The environment dynamics: steps 3 to 5 of one time step (docs/rules.md)
//! (thesis section 2.1.5, `updateState`).

use std::sync::Arc;

use super::drone::{Action, Altitude, Drone, DronePosition, DroneStatus, Time, VerticalDir};
use super::ensemble::{EnsembleStatus, NextActions, find_drone};
use super::environment::{Environment, Footprint, Position};
use super::knowledge::EnvironmentInfo;

/// All a policy may know at one time: the shared knowledge map and the operational drones.
#[derive(Clone, Copy, Debug)]
pub struct WorldView<'a> {
    pub time: Time,
    pub info: &'a EnvironmentInfo,
    pub ensemble: &'a EnsembleStatus,
}

impl WorldView<'_> {
    /// The operational drones waiting for a command.
    pub fn waiting_drones(&self) -> impl Iterator<Item = (Drone, DronePosition)> + '_ {
        self.ensemble.iter().filter_map(|&(d, s)| match s {
            DroneStatus::Unassigned(p) => Some((d, p)),
            _ => None,
        })
    }
}

/// Whether `action` may start from `at`: a horizontal move must land in bounds, Ascend
/// needs Low, Descend needs High, Hover is always allowed.
pub fn is_valid(footprint: &Footprint, at: DronePosition, action: Action) -> bool {
    match action {
        Action::MoveVertical(VerticalDir::Ascend) => at.altitude == Altitude::Low,
        Action::MoveVertical(VerticalDir::Descend) => at.altitude == Altitude::High,
        Action::Hover => true,
        _ => footprint.contains(action.destination(at).ground),
    }
}

/// How many commands of one step were taken and how many rejected.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct CommandCount {
    pub accepted: u32,
    pub rejected: u32,
}

/// The instantaneous state of the world, independent of any policy.
#[derive(Clone, Debug)]
pub struct WorldState {
    env: Arc<Environment>,
    info: EnvironmentInfo,
    ensemble: EnsembleStatus,
    failed: Vec<(Drone, DronePosition)>,
    /// Scratch for one step: which ensemble slots already took a command.
    commanded: Vec<bool>,
}

impl WorldState {
    /// `drones` drones Unassigned at Low over `start`, which they observe (the time-0
    /// observation of docs/rules.md). The caller has checked that `start` is in bounds.
    pub fn new(env: Arc<Environment>, start: Position, drones: u32) -> WorldState {
        let at = DronePosition {
            ground: start,
            altitude: Altitude::Low,
        };
        let ensemble: EnsembleStatus = (1..=drones)
            .map(|d| (Drone(d), DroneStatus::Unassigned(at)))
            .collect();
        let mut info = EnvironmentInfo::unseen(env.shared_footprint());
        if drones > 0 {
            info.observe(&env, at);
        }
        WorldState {
            commanded: vec![false; ensemble.len()],
            env,
            info,
            ensemble,
            failed: Vec::new(),
        }
    }

    pub fn env(&self) -> &Environment {
        &self.env
    }
    pub fn info(&self) -> &EnvironmentInfo {
        &self.info
    }
    pub fn ensemble(&self) -> &EnsembleStatus {
        &self.ensemble
    }
    /// Failed drones with the position where each failed, in order of failure.
    pub fn failed(&self) -> &[(Drone, DronePosition)] {
        &self.failed
    }
    pub fn view(&self, time: Time) -> WorldView<'_> {
        WorldView {
            time,
            info: &self.info,
            ensemble: &self.ensemble,
        }
    }
    pub fn is_complete(&self) -> bool {
        self.info.is_complete()
    }
    pub fn any_waiting(&self) -> bool {
        self.ensemble.iter().any(|(_, s)| s.is_unassigned())
    }
    /// Steps until the soonest action in progress completes; `None` when no drone is acting.
    pub fn steps_to_next_completion(&self) -> Option<u32> {
        self.ensemble
            .iter()
            .filter_map(|(_, s)| match *s {
                DroneStatus::Acting(_, r, _) => Some(r),
                _ => None,
            })
            .min()
    }

    /// Fails `drone`: it abandons its action and leaves the ensemble. Refused (false) when it
    /// is not operational or is the last operational drone.
    pub fn fail(&mut self, drone: Drone) -> bool {
        if self.ensemble.len() < 2 {
            return false;
        }
        let Some(i) = find_drone(&self.ensemble, drone) else {
            return false;
        };
        let (d, status) = self.ensemble.remove(i);
        self.commanded.pop();
        self.failed.push((d, status.position()));
        true
    }

    /// One time step after the decision: take the commands, step every drone, observe.
    pub fn update_state(&mut self, actions: &NextActions) -> CommandCount {
        let count = self.assign(actions);
        self.step_drones();
        count
    }

    /// Takes the first command of each operational, waiting drone; rejects every other one
    /// and every invalid one.
    fn assign(&mut self, actions: &NextActions) -> CommandCount {
        let mut count = CommandCount::default();
        for &(drone, action) in actions {
            let slot = find_drone(&self.ensemble, drone).filter(|&i| !self.commanded[i]);
            let Some(i) = slot else {
                count.rejected += 1;
                continue;
            };
            let DroneStatus::Unassigned(at) = self.ensemble[i].1 else {
                count.rejected += 1;
                continue;
            };
            // The first command counts even when invalid: a second one is a duplicate.
            self.commanded[i] = true;
            if is_valid(self.env.footprint(), at, action) {
                self.ensemble[i].1 = DroneStatus::Assigned(action, at);
                count.accepted += 1;
            } else {
                count.rejected += 1;
            }
        }
        self.commanded.fill(false);
        count
    }

    /// Every drone steps; a drone whose action completes observes from where it arrives.
    /// The others cannot learn anything new: they already observed where they are.
    fn step_drones(&mut self) {
        for (_, status) in self.ensemble.iter_mut() {
            let (action, remaining, at) = match *status {
                DroneStatus::Unassigned(_) => continue,
                DroneStatus::Assigned(a, at) => (a, a.duration() - 1, at),
                DroneStatus::Acting(a, r, at) => (a, r - 1, at),
            };
            if remaining > 0 {
                *status = DroneStatus::Acting(action, remaining, at);
            } else {
                let arrived = action.destination(at);
                *status = DroneStatus::Unassigned(arrived);
                self.info.observe(&self.env, arrived);
            }
        }
    }

    /// Advances `steps` steps in which no command is given and no action completes: only the
    /// counters move. The caller guarantees `steps < steps_to_next_completion()`.
    pub(crate) fn skip(&mut self, steps: Time) {
        for (_, status) in self.ensemble.iter_mut() {
            if let DroneStatus::Acting(_, r, _) = status {
                debug_assert!(Time::from(*r) > steps);
                *r -= steps as u32; // less than r, which fits in u32
            }
        }
    }
}
