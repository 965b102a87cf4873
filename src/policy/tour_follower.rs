//! Flying assigned sequences of cells at Low altitude, shared by the spanning-tree policies
//! (`stc`, `mstc`, `mfc`).
//!
//! Each drone has a queue of target cells. When it waits, targets already FullyObserved (by any
//! drone, or by itself on the way) are dropped, and it takes the next move of a shortest ground
//! path to the first target left. Between side-neighbour cells that is one move; where the plan
//! dropped an out-of-bounds cell or skipped covered ones, the path cuts across diagonally or
//! routes around, so skipping never costs time (shortest times obey the triangle inequality).

use std::cmp::Reverse;
use std::collections::VecDeque;

use super::{Annotation, PersistentPolicy, Policy};
use crate::planning::{chebyshev, ground_path, octile, step_between};
use crate::world::{
    Action, Altitude, Drone, DronePosition, NextActions, PatchInfo, Position, Time, VerticalDir,
    WorldView, block_around,
};

/// One drone's share of the work.
#[derive(Clone, Debug)]
struct Leg {
    drone: Drone,
    alive: bool,
    targets: VecDeque<DronePosition>,
    /// The rest of the ground path to `goal`.
    route: VecDeque<Action>,
    goal: Option<DronePosition>,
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
    /// Whether a drone left without targets takes the far end of the longest queue.
    rebalance: bool,
    /// The spanning-tree edges the targets came from, for drawing only.
    edges: Vec<(Position, Position)>,
}

/// Octile distance between the ground cells of two targets: the time of a shortest path when
/// nothing is in the way, a lower bound otherwise. Cheap enough to estimate whole queues.
fn apart(a: DronePosition, b: DronePosition) -> Time {
    octile(a.ground, b.ground)
}

/// Whether there is nothing left to see from `target`: its cell is FullyObserved (Low), or no
/// cell of its 3×3 view is still Unseen (High).
fn is_done(view: &WorldView<'_>, target: DronePosition) -> bool {
    let (x, y) = target.ground;
    match target.altitude {
        Altitude::Low => view
            .info
            .get(target.ground)
            .is_none_or(PatchInfo::is_fully_observed),
        Altitude::High => block_around((x, y)).all(|p| view.info.get(p) != Some(PatchInfo::Unseen)),
    }
}

impl TourFollower {
    /// Drone `d` flies to the positions `targets[d]` in order, starting from `start`.
    pub(crate) fn new(
        assignments: Vec<(Drone, Vec<DronePosition>)>,
        start: Position,
        takeover: bool,
        rebalance: bool,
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
        TourFollower {
            legs,
            takeover,
            rebalance,
            edges: Vec::new(),
        }
    }

    /// The same follower, showing `edges` (corner to corner) among its annotations.
    pub(crate) fn with_edges(mut self, edges: Vec<(Position, Position)>) -> TourFollower {
        self.edges = edges;
        self
    }

    /// The tree edges (when known), then each operational drone's remaining tour (targets
    /// already covered but not yet dropped included: they are dropped when the drone next
    /// waits), from where the drone was last seen when that is beside the first target. A
    /// drone still flying to a far first target gets no straight line across the map: its
    /// route there is not a straight line.
    pub(crate) fn annotations(&self) -> Vec<Annotation> {
        let edges = (!self.edges.is_empty()).then(|| Annotation::Edges {
            pairs: self.edges.clone(),
        });
        let paths = self
            .legs
            .iter()
            .filter(|l| l.alive && !l.targets.is_empty())
            .map(|l| Annotation::Path {
                drone: l.drone,
                cells: l
                    .targets
                    .front()
                    .filter(|t| chebyshev(l.at, t.ground) <= 1)
                    .map(|_| l.at)
                    .into_iter()
                    .chain(l.targets.iter().map(|t| t.ground))
                    .collect(),
            });
        edges.into_iter().chain(paths).collect()
    }

    /// The commands for the waiting drones of `view`, after handing over the targets of
    /// drones that have failed since the last call.
    pub(crate) fn next_move(&mut self, view: &WorldView<'_>) -> NextActions {
        let observed = |p: DronePosition| is_done(view, p);
        for leg in &mut self.legs {
            match view.ensemble.iter().find(|(d, _)| *d == leg.drone) {
                Some((_, status)) => leg.at = status.position().ground,
                None => leg.alive = false,
            }
        }
        self.hand_over_failed(&observed);
        let mut actions = NextActions::new();
        for (drone, at) in view.waiting_drones() {
            let Some(i) = self.legs.iter().position(|l| l.drone == drone) else {
                continue;
            };
            self.legs[i].drop_reached(at, &observed);
            if self.rebalance && self.legs[i].targets.is_empty() {
                self.steal_for(i, &observed);
            }
            if let Some(action) = self.legs[i].next_action(at, view) {
                actions.push((drone, action));
            }
        }
        actions
    }

    /// Gives each failed drone's unvisited targets to the operational drone that would finish
    /// them soonest: its own queue, then a flight to the nearer end of the orphaned run, then
    /// the run itself (in the direction that starts at that end).
    fn hand_over_failed(&mut self, observed: &impl Fn(DronePosition) -> bool) {
        for i in 0..self.legs.len() {
            if self.legs[i].alive || self.legs[i].targets.is_empty() {
                continue;
            }
            let orphan: Vec<DronePosition> = std::mem::take(&mut self.legs[i].targets)
                .into_iter()
                .filter(|&p| !observed(p))
                .collect();
            if !self.takeover || orphan.is_empty() {
                continue;
            }
            let run_length: Time = orphan.windows(2).map(|w| apart(w[0], w[1])).sum();
            let (first, last) = (orphan[0], orphan[orphan.len() - 1]);
            let best = self
                .legs
                .iter()
                .enumerate()
                .filter(|(_, l)| l.alive)
                .map(|(j, l)| {
                    let end = l.targets.back().map_or(l.at, |t| t.ground);
                    let reach = octile(end, first.ground).min(octile(end, last.ground));
                    (l.queue_time() + reach + run_length, j)
                })
                .min();
            if let Some((_, j)) = best {
                let leg = &mut self.legs[j];
                let end = leg.targets.back().map_or(leg.at, |t| t.ground);
                if octile(end, last.ground) < octile(end, first.ground) {
                    leg.targets.extend(orphan.into_iter().rev());
                } else {
                    leg.targets.extend(orphan);
                }
            }
        }
    }

    /// Gives the idle drone `thief` the far end of the longest queue, as much of it as lets both
    /// finish about together (the thief flies to that end first, then works back toward the
    /// owner).
    fn steal_for(&mut self, thief: usize, observed: &impl Fn(DronePosition) -> bool) {
        for leg in &mut self.legs {
            leg.targets.retain(|&p| !observed(p));
        }
        let victim = self
            .legs
            .iter()
            .enumerate()
            .filter(|&(j, l)| j != thief && l.alive && l.targets.len() >= 2)
            .map(|(j, l)| (l.queue_time(), Reverse(j)))
            .max();
        let Some((total, Reverse(v))) = victim else {
            return;
        };
        let targets = &self.legs[v].targets;
        let n = targets.len();
        let travel = octile(self.legs[thief].at, targets[n - 1].ground);
        // Take the last k targets while the thief's share stays no longer than the owner's.
        let (mut share, mut take) = (0, 0);
        for k in 1..n {
            if k > 1 {
                share += apart(targets[n - k], targets[n - k + 1]);
            }
            let rest = total.saturating_sub(share + apart(targets[n - k - 1], targets[n - k]));
            if travel + share > rest {
                break;
            }
            take = k;
        }
        if take == 0 {
            return;
        }
        let stolen: Vec<DronePosition> = self.legs[v].targets.drain(n - take..).rev().collect();
        self.legs[thief].targets.extend(stolen);
    }
}

impl Leg {
    /// Estimated time to fly the whole queue from where the drone is.
    fn queue_time(&self) -> Time {
        let mut at = self.at;
        let mut time = 0;
        for &t in &self.targets {
            time += octile(at, t.ground);
            at = t.ground;
        }
        time
    }

    /// Drops the leading targets that are already covered.
    fn drop_reached(&mut self, at: DronePosition, observed: &impl Fn(DronePosition) -> bool) {
        while self
            .targets
            .front()
            .is_some_and(|&t| t == at || observed(t))
        {
            self.targets.pop_front();
        }
    }

    /// The next move toward the first target: up first when it is High (a High flight sees
    /// more on the way), down only over it when it is Low, and a shortest ground path between,
    /// planned again when the target changed.
    fn next_action(&mut self, at: DronePosition, view: &WorldView<'_>) -> Option<Action> {
        let Some(&goal) = self.targets.front() else {
            self.route.clear();
            self.goal = None;
            return None;
        };
        let vertical = match (at.altitude, goal.altitude) {
            (Altitude::Low, Altitude::High) => Some(VerticalDir::Ascend),
            (Altitude::High, Altitude::Low) if at.ground == goal.ground => {
                Some(VerticalDir::Descend)
            }
            _ => None,
        };
        if let Some(dir) = vertical {
            return Some(Action::MoveVertical(dir));
        }
        if self.goal != Some(goal) || self.route.is_empty() {
            self.goal = Some(goal);
            self.route = match step_between(at.ground, goal.ground) {
                Some(action) => VecDeque::from([action]),
                None => ground_path(view.info.footprint(), at.ground, goal.ground)
                    .unwrap_or_default()
                    .into(),
            };
        }
        self.route.pop_front()
    }
}

/// How a tour-following policy (stc, mstc, mfc) plans, at the first decision of a scenario.
pub(crate) trait TourPlan {
    fn plan(&self, view: &WorldView<'_>) -> TourFollower;
}

/// A tour-following policy: plans with `P` at the first decision, when the footprint and the
/// start are known, then follows the tours; after `cleanup` it plans afresh for the next map.
#[derive(Clone, Debug)]
pub struct PlannedTours<P> {
    plan: P,
    follower: Option<TourFollower>,
}

impl<P> PlannedTours<P> {
    pub(super) fn with_plan(plan: P) -> PlannedTours<P> {
        PlannedTours {
            plan,
            follower: None,
        }
    }
}

impl<P: TourPlan> Policy for PlannedTours<P> {
    fn next_move(&mut self, view: &WorldView<'_>) -> NextActions {
        let plan = &self.plan;
        self.follower
            .get_or_insert_with(|| plan.plan(view))
            .next_move(view)
    }

    /// The spanning tree (at Low) and each drone's remaining tour.
    fn annotations(&self) -> Vec<Annotation> {
        self.follower
            .as_ref()
            .map_or_else(Vec::new, TourFollower::annotations)
    }
}

impl<P: TourPlan> PersistentPolicy for PlannedTours<P> {
    /// The next scenario may have another map: plan afresh at its first decision.
    fn cleanup(&mut self, _next: &WorldView<'_>) {
        self.follower = None;
    }
}
