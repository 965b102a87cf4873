//! Flying assigned sequences of cells at Low altitude, shared by the spanning-tree policies
//! (`stc`, `mstc`, `mfc`).
//!
//! Each drone has a queue of target cells. When it waits, targets already FullyObserved (by any
//! drone, or by itself on the way) are dropped, and it takes the next move of a shortest ground
//! path to the first target left. Between side-neighbour cells that is one move; where the plan
//! dropped an out-of-bounds cell or skipped covered ones, the path cuts across diagonally or
//! routes around, so skipping never costs time (shortest times obey the triangle inequality).

use std::collections::VecDeque;

use crate::planning::ground_path;
use crate::world::{Action, Drone, NextActions, Position, Time, WorldView};

/// One drone's share of the work.
#[derive(Clone, Debug)]
struct Leg {
    drone: Drone,
    alive: bool,
    targets: VecDeque<Position>,
    /// The rest of the path to `goal`.
    route: VecDeque<Action>,
    goal: Option<Position>,
    /// Where the drone was last seen waiting or acting from.
    at: Position,
}

/// The targets of every drone and what to do with a failed drone's.
#[derive(Clone, Debug)]
pub(crate) struct TourFollower {
    legs: Vec<Leg>,
    /// Whether a failed drone's unvisited targets are handed to another drone. Policies whose
    /// drones all carry the whole tour have nothing to hand over.
    takeover: bool,
}

/// Octile distance: the time of a shortest path when nothing is in the way, a lower bound
/// otherwise. Cheap enough to estimate the length of whole queues.
fn octile(a: Position, b: Position) -> Time {
    let (dx, dy) = ((a.0 - b.0).unsigned_abs(), (a.1 - b.1).unsigned_abs());
    Time::from(10 * dx.max(dy) + 4 * dx.min(dy))
}

/// The move from a cell to the side or corner neighbour `to`.
fn step_to(from: Position, to: Position) -> Option<Action> {
    let hop = (to.0 - from.0, to.1 - from.1);
    Action::ALL[..8].iter().copied().find(|a| a.hop() == hop)
}

impl TourFollower {
    /// Drone `d` flies `targets[d]` in order, starting from `start`.
    pub(crate) fn new(
        assignments: Vec<(Drone, Vec<Position>)>,
        start: Position,
        takeover: bool,
    ) -> TourFollower {
        let legs = assignments
            .into_iter()
            .map(|(drone, targets)| Leg {
                drone,
                alive: true,
                targets: targets.into(),
                route: VecDeque::new(),
                goal: None,
                at: start,
            })
            .collect();
        TourFollower { legs, takeover }
    }

    /// The commands for the waiting drones of `view`, after handing over the targets of
    /// drones that have failed since the last call.
    pub(crate) fn next_move(&mut self, view: &WorldView<'_>) -> NextActions {
        let observed = |p: Position| view.info.get(p).is_none_or(|info| info.is_fully_observed());
        for leg in &mut self.legs {
            match view.ensemble.iter().find(|(d, _)| *d == leg.drone) {
                Some((_, status)) => leg.at = status.position().ground,
                None => leg.alive = false,
            }
        }
        self.hand_over_failed(&observed);
        let mut actions = NextActions::new();
        for (drone, at) in view.waiting_drones() {
            let Some(leg) = self.legs.iter_mut().find(|l| l.drone == drone) else {
                continue;
            };
            if let Some(action) = leg.next_action(at.ground, &observed, view) {
                actions.push((drone, action));
            }
        }
        actions
    }

    /// Gives each failed drone's unvisited targets to the operational drone that would finish
    /// them soonest: its own queue, then a flight to the nearer end of the orphaned run, then
    /// the run itself (in the direction that starts at that end).
    fn hand_over_failed(&mut self, observed: &impl Fn(Position) -> bool) {
        for i in 0..self.legs.len() {
            if self.legs[i].alive || self.legs[i].targets.is_empty() {
                continue;
            }
            let orphan: Vec<Position> = std::mem::take(&mut self.legs[i].targets)
                .into_iter()
                .filter(|&p| !observed(p))
                .collect();
            if !self.takeover || orphan.is_empty() {
                continue;
            }
            let run_length: Time = orphan.windows(2).map(|w| octile(w[0], w[1])).sum();
            let (first, last) = (orphan[0], orphan[orphan.len() - 1]);
            let best = self
                .legs
                .iter()
                .enumerate()
                .filter(|(_, l)| l.alive)
                .map(|(j, l)| {
                    let end = l.targets.back().copied().unwrap_or(l.at);
                    let reach = octile(end, first).min(octile(end, last));
                    (l.queue_time() + reach + run_length, j)
                })
                .min();
            if let Some((_, j)) = best {
                let leg = &mut self.legs[j];
                let end = leg.targets.back().copied().unwrap_or(leg.at);
                if octile(end, last) < octile(end, first) {
                    leg.targets.extend(orphan.into_iter().rev());
                } else {
                    leg.targets.extend(orphan);
                }
            }
        }
    }
}

impl Leg {
    /// Estimated time to fly the whole queue from where the drone is.
    fn queue_time(&self) -> Time {
        let mut at = self.at;
        let mut time = 0;
        for &t in &self.targets {
            time += octile(at, t);
            at = t;
        }
        time
    }

    fn next_action(
        &mut self,
        at: Position,
        observed: &impl Fn(Position) -> bool,
        view: &WorldView<'_>,
    ) -> Option<Action> {
        while self
            .targets
            .front()
            .is_some_and(|&t| t == at || observed(t))
        {
            self.targets.pop_front();
        }
        let Some(&goal) = self.targets.front() else {
            self.route.clear();
            self.goal = None;
            return None;
        };
        if self.goal != Some(goal) || self.route.is_empty() {
            self.goal = Some(goal);
            self.route = match step_to(at, goal) {
                Some(action) => VecDeque::from([action]),
                None => ground_path(view.info.footprint(), at, goal)
                    .unwrap_or_default()
                    .into(),
            };
        }
        self.route.pop_front()
    }
}
