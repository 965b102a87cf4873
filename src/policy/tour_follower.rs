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

use super::crew::{Climb, Crew, Flight, Member, Paths, Share};
use super::{Annotation, PersistentPolicy, Policy};
use crate::planning::{chebyshev, octile};
use crate::world::{
    Altitude, Drone, DronePosition, NextActions, PatchInfo, Position, Time, WorldView,
    block_around, find_drone,
};

/// A drone's share of the work: the targets it flies to in turn.
#[derive(Clone, Debug)]
struct Targets {
    queue: VecDeque<DronePosition>,
    /// Where the drone was last seen waiting or acting from.
    at: Position,
}

/// How the spanning-tree family flies: up at once (a High flight sees more on the way), down
/// only over a Low target, by shortest ground paths.
const FLIGHT: Flight = Flight {
    ascend: Climb::AtOnce,
    descend: Climb::OnArrival,
    paths: Paths::Shortest,
};

/// The targets of every drone and what to do with a failed drone's.
#[derive(Clone, Debug)]
pub(crate) struct TourFollower {
    crew: Crew<Targets>,
    /// Whether a failed drone's unvisited targets are handed to another drone. Policies whose
    /// drones all carry the whole tour have nothing to hand over.
    takeover: bool,
    /// Whether a drone left without targets takes the far end of the longest queue.
    rebalance: bool,
    /// The spanning-tree edges the targets came from, for drawing only.
    edges: Vec<(Position, Position)>,
}

/// What the hand-over and the take-over read.
struct Ctx<'a, 'v> {
    view: &'a WorldView<'v>,
    takeover: bool,
}

impl Ctx<'_, '_> {
    fn observed(&self, target: DronePosition) -> bool {
        is_done(self.view, target)
    }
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
        let crew = Crew::new(assignments.into_iter().map(|(drone, targets)| {
            let share = Targets {
                queue: targets.into(),
                at: start,
            };
            (drone, share)
        }));
        TourFollower {
            crew,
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

    /// Estimated steps the live drones' tours still take, summed over the drones.
    pub(crate) fn time_left(&self) -> Time {
        self.crew
            .members
            .iter()
            .filter(|m| m.operational)
            .map(|m| m.share.queue_time())
            .sum()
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
            .crew
            .members
            .iter()
            .filter(|m| m.operational && !m.share.queue.is_empty())
            .map(|m| Annotation::Path {
                drone: m.drone,
                cells: m
                    .share
                    .queue
                    .front()
                    .filter(|t| chebyshev(m.share.at, t.ground) <= 1)
                    .map(|_| m.share.at)
                    .into_iter()
                    .chain(m.share.queue.iter().map(|t| t.ground))
                    .collect(),
            });
        edges.into_iter().chain(paths).collect()
    }

    /// The commands for the waiting drones of `view`, after handing over the targets of
    /// drones that have failed since the last call.
    pub(crate) fn next_move(&mut self, view: &WorldView<'_>) -> NextActions {
        for m in &mut self.crew.members {
            if let Some((_, status)) = view.ensemble.iter().find(|(d, _)| *d == m.drone) {
                m.share.at = status.position().ground;
            }
        }
        let mut ctx = Ctx {
            view,
            takeover: self.takeover,
        };
        self.crew.hand_over_failed(view, &mut ctx);
        let mut actions = NextActions::new();
        for (drone, at) in view.waiting_drones() {
            let Some(i) = self.crew.slot(drone) else {
                continue;
            };
            let queue = &mut self.crew.members[i].share.queue;
            while queue.front().is_some_and(|&t| t == at || ctx.observed(t)) {
                queue.pop_front();
            }
            if self.rebalance && queue.is_empty() {
                for m in &mut self.crew.members {
                    m.share.queue.retain(|&p| !ctx.observed(p));
                }
                self.crew.take_over(i, at, &mut ctx);
            }
            let member = &mut self.crew.members[i];
            let Some(&goal) = member.share.queue.front() else {
                member.route.clear();
                continue;
            };
            if let Some(action) = member.route.step(view.info.footprint(), at, goal, FLIGHT) {
                actions.push((drone, action));
            }
        }
        actions
    }
}

impl Targets {
    /// Estimated time to fly the whole queue from where the drone is.
    fn queue_time(&self) -> Time {
        let mut at = self.at;
        let mut time = 0;
        for &t in &self.queue {
            time += octile(at, t.ground);
            at = t.ground;
        }
        time
    }

    /// Where the queue ends: its last target, or where the drone is.
    fn end(&self) -> Position {
        self.queue.back().map_or(self.at, |t| t.ground)
    }
}

impl Share<Ctx<'_, '_>> for Targets {
    /// A run of targets, in its order.
    type Piece = Vec<DronePosition>;
    type Place = ();
    type Cut = ();
    /// When the heir would finish.
    type PlaceCost = Time;
    /// The victim's queue time, reversed: the longest queue is taken from.
    type ClaimCost = Reverse<Time>;

    fn orphan(&mut self, ctx: &mut Ctx<'_, '_>) -> Vec<Vec<DronePosition>> {
        let run: Vec<DronePosition> = std::mem::take(&mut self.queue)
            .into_iter()
            .filter(|&p| !ctx.observed(p))
            .collect();
        if ctx.takeover && !run.is_empty() {
            vec![run]
        } else {
            Vec::new()
        }
    }

    /// The heir's own queue, then a flight to the nearer end of the run, then the run itself.
    /// Only a drone still in the ensemble inherits.
    fn place(
        members: &[Member<Targets>],
        h: usize,
        run: &Vec<DronePosition>,
        ctx: &mut Ctx<'_, '_>,
    ) -> Option<(Time, ())> {
        let heir = &members[h];
        find_drone(ctx.view.ensemble, heir.drone)?;
        let run_length: Time = run.windows(2).map(|w| apart(w[0], w[1])).sum();
        let (first, last) = (run[0], run[run.len() - 1]);
        let end = heir.share.end();
        let reach = octile(end, first.ground).min(octile(end, last.ground));
        Some((heir.share.queue_time() + reach + run_length, ()))
    }

    /// The run is flown in the direction that starts at the end nearer the heir's queue end.
    fn receive(&mut self, run: Vec<DronePosition>, _: (), _: &mut Ctx<'_, '_>) {
        let end = self.end();
        let (first, last) = (run[0], run[run.len() - 1]);
        if octile(end, last.ground) < octile(end, first.ground) {
            self.queue.extend(run.into_iter().rev());
        } else {
            self.queue.extend(run);
        }
    }

    fn claim(
        members: &[Member<Targets>],
        v: usize,
        _thief: usize,
        _at: DronePosition,
        _: &mut Ctx<'_, '_>,
    ) -> Option<(Reverse<Time>, ())> {
        let victim = &members[v];
        (victim.operational && victim.share.queue.len() >= 2)
            .then(|| (Reverse(victim.share.queue_time()), ()))
    }

    /// The far end of the victim's queue, as much of it as lets both finish about together
    /// (the thief flies to that end first, then works back toward the owner).
    fn take(
        members: &mut [Member<Targets>],
        v: usize,
        thief: usize,
        _: (),
        _at: DronePosition,
        _: &mut Ctx<'_, '_>,
    ) -> bool {
        let total = members[v].share.queue_time();
        let targets = &members[v].share.queue;
        let n = targets.len();
        let travel = octile(members[thief].share.at, targets[n - 1].ground);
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
            return false;
        }
        let stolen: Vec<DronePosition> = members[v].share.queue.drain(n - take..).rev().collect();
        members[thief].share.queue.extend(stolen);
        true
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
