//! One moment of a scenario, as a viewer draws it (thesis section 2.1.6): the true
//! environment, the knowledge map, the drones and the coverage so far.
//!
//! A frame is a plain value made from a [`WorldState`]; drawing code reads frames, never the
//! simulator's internals.

use std::sync::Arc;

use crate::world::Annotation;
use crate::world::{
    Action, Altitude, DetailReq, Drone, DronePosition, DroneStatus, Environment, EnvironmentInfo,
    Failure, PatchInfo, Time, WorldState,
};

/// Everything drawn at one time step: the world as the policy sees it at `time` (after the
/// failures of that time, before its decisions).
#[derive(Clone, Debug, PartialEq)]
pub struct Frame {
    /// The time step: the state after `time` steps (0 is deployment).
    pub time: Time,
    /// The true environment (shared by every frame of a replay).
    pub env: Arc<Environment>,
    /// What the drones know.
    pub info: EnvironmentInfo,
    /// The operational drones, ordered by id.
    pub drones: Vec<DroneFrame>,
    /// The failed drones, in order of failure, where each failed.
    pub failed: Vec<FailedDrone>,
    pub coverage: Coverage,
    /// Commands that started an action up to this time.
    pub decisions: u64,
    /// The policy's annotations in force at this time (none when not recorded).
    pub annotations: Arc<Vec<Annotation>>,
}

/// An operational drone in a frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DroneFrame {
    pub drone: Drone,
    /// As the rules give it: while acting, the drone is at its origin (docs/rules.md, *Drones
    /// and actions*).
    pub status: DroneStatus,
}

/// A failed drone: where it was when it failed, and when.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FailedDrone {
    pub drone: Drone,
    pub at: DronePosition,
    pub t: Time,
}

/// How much of the environment is FullyObserved, Close and Far cells counted apart.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Coverage {
    pub close_cells: usize,
    pub close_observed: usize,
    pub far_cells: usize,
    pub far_observed: usize,
    /// Close cells seen from High only.
    pub classified: usize,
}

impl Coverage {
    /// Counts the cells of `env` that `info` holds as FullyObserved.
    pub fn of(env: &Environment, info: &EnvironmentInfo) -> Coverage {
        let mut c = Coverage {
            classified: info.classified_count(),
            ..Coverage::default()
        };
        for ((_, patch), (_, known)) in env.patches().zip(info.cells()) {
            let observed = known.is_fully_observed() as usize;
            match patch.detail() {
                DetailReq::Close => {
                    c.close_cells += 1;
                    c.close_observed += observed;
                }
                DetailReq::Far => {
                    c.far_cells += 1;
                    c.far_observed += observed;
                }
            }
        }
        c
    }
    pub fn cells(&self) -> usize {
        self.close_cells + self.far_cells
    }
    pub fn observed(&self) -> usize {
        self.close_observed + self.far_observed
    }
    /// Percentages in [0, 100]; a kind with no cells counts as fully covered.
    pub fn close_percent(&self) -> f64 {
        percent(self.close_observed, self.close_cells)
    }
    pub fn far_percent(&self) -> f64 {
        percent(self.far_observed, self.far_cells)
    }
    pub fn total_percent(&self) -> f64 {
        percent(self.observed(), self.cells())
    }
}

fn percent(part: usize, whole: usize) -> f64 {
    if whole == 0 {
        100.0
    } else {
        100.0 * part as f64 / whole as f64
    }
}

impl DroneFrame {
    /// Where the drone is by the rules (its origin while acting).
    pub fn position(&self) -> DronePosition {
        self.status.position()
    }
    /// The action it is carrying out, if any.
    pub fn action(&self) -> Option<Action> {
        match self.status {
            DroneStatus::Acting(a, _, _) | DroneStatus::Assigned(a, _) => Some(a),
            DroneStatus::Unassigned(_) => None,
        }
    }
    /// The fraction of its action done, in [0, 1): `(duration − remaining) / duration`;
    /// 0 when waiting. A move commanded at t shows 1/duration at t + 1.
    pub fn progress(&self) -> f32 {
        match self.status {
            DroneStatus::Acting(a, r, _) => {
                let d = a.duration();
                (d - r.min(d)) as f32 / d as f32
            }
            _ => 0.0,
        }
    }
    /// Where to draw the drone, `sub_step` ∈ [0, 1) of a step after this frame's time:
    /// `(x, y, height)` in cell units, the ground position interpolated along the move and
    /// `height` from 0 (Low) to 1 (High), interpolated during Ascend and Descend.
    pub fn drawn_at(&self, sub_step: f32) -> (f32, f32, f32) {
        let at = self.position();
        let height = |a: Altitude| if a == Altitude::High { 1.0 } else { 0.0 };
        let (x0, y0, h0) = (at.ground.0 as f32, at.ground.1 as f32, height(at.altitude));
        let DroneStatus::Acting(action, _, _) = self.status else {
            return (x0, y0, h0);
        };
        let d = action.duration() as f32;
        let f = (self.progress() + sub_step.clamp(0.0, 1.0) / d).min(1.0);
        let to = action.destination(at);
        let (x1, y1, h1) = (to.ground.0 as f32, to.ground.1 as f32, height(to.altitude));
        (x0 + (x1 - x0) * f, y0 + (y1 - y0) * f, h0 + (h1 - h0) * f)
    }
}

impl Frame {
    /// The frame of `world` at `time`; `failures` are the failures that happened so far, in
    /// order (they give the failed drones their failure times).
    pub fn from_world(
        world: &WorldState,
        env: Arc<Environment>,
        time: Time,
        failures: &[Failure],
        decisions: u64,
    ) -> Frame {
        let info = world.info().clone();
        let coverage = Coverage::of(&env, &info);
        Frame {
            time,
            drones: world
                .ensemble()
                .iter()
                .map(|&(drone, status)| DroneFrame { drone, status })
                .collect(),
            failed: world
                .failed()
                .iter()
                .map(|&(drone, at)| FailedDrone {
                    drone,
                    at,
                    t: failures
                        .iter()
                        .find(|f| f.drone == drone)
                        .map_or(time, |f| f.t),
                })
                .collect(),
            coverage,
            decisions,
            annotations: Arc::default(),
            env,
            info,
        }
    }

    /// Moves the drones that `failures` (those that happened) fail at this frame's time to
    /// the failed ones: the engine applies them at the start of the step from `time`, so a
    /// world stopped at `time` still holds them, but they are failed from `time` on.
    pub fn apply_failures_due(&mut self, failures: &[Failure]) {
        for f in failures.iter().filter(|f| f.t == self.time) {
            if let Some(i) = self.drones.iter().position(|d| d.drone == f.drone) {
                let d = self.drones.remove(i);
                self.failed.push(FailedDrone {
                    drone: d.drone,
                    at: d.position(),
                    t: f.t,
                });
            }
        }
    }

    /// Whether every cell is FullyObserved.
    pub fn is_complete(&self) -> bool {
        self.info.is_complete()
    }
    /// Knowledge of a cell, `None` out of bounds.
    pub fn known(&self, pos: crate::world::Position) -> Option<PatchInfo> {
        self.info.get(pos)
    }
}
