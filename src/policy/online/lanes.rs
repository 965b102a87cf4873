//! The lanes: the team plan `online` flies on any map not handed to the spanning-tree sweep.
//! The footprint is cut into rows of lanes ([`territories`]), each drone gets a contiguous
//! piece of their walk, and each drone's goals come from [`super::goal`]; the crew hands a
//! failed drone's work over and lets an idle one take work ([`super::work`]), and once every
//! drone has scanned its rows the Close cells left are shared out afresh ([`team_tours`]).

use std::collections::VecDeque;

use crate::planning::{GroundDistance, ground_within, octile};
use crate::policy::crew::{Climb, Crew, Flight, Paths};
use crate::world::{
    Action, Altitude, Drone, DronePosition, DroneStatus, EnvironmentInfo, Footprint, NextActions,
    PatchInfo, Position, Time, WorldView, block_around, find_drone,
};

use super::OnlineParams;
use super::ground::Ground;
use super::rows::{Row, jump};
use super::strategy::Strategy;
use super::team_tours;
use super::territory::territories;
use super::work::{CLOSE_COST, Ctx, LOW_CELL_COST, Work};

/// How `online`'s drones fly: at their altitude, changing it over the goal (a High drone
/// keeps revealing cells on the way; a Low one covers the cells beneath it, where at High it
/// would reveal a band across rows that other drones walk anyway), by greedy octile hops.
const FLIGHT: Flight = Flight {
    ascend: Climb::OnArrival,
    descend: Climb::OnArrival,
    paths: Paths::Greedy,
};

/// Everything planned for one scenario on the lanes.
#[derive(Clone, Debug)]
pub(super) struct Lanes {
    /// Where the drones were deployed.
    pub start: Position,
    pub rows: Vec<Row>,
    /// Drone `k + 1` in slot `k`.
    pub crew: Crew<Work>,
    /// Close and seen cells of every finished row, for windows that have too little.
    pub team: (u64, u64),
    /// Ground distances between cells, cached for the tours.
    pub distance: GroundDistance,
    /// How many drones were live when the Close cells left were last shared out among them
    /// ([`team_tours`]); 0 before.
    shared: usize,
    /// Ground travel estimates for ordering rows.
    pub ground: Ground,
    /// Estimated steps per cell of a row ([`OnlineParams::cell_cost`]).
    pub cell_cost: u64,
    /// The cells not covered when an idle drone last looked for one ([`nearest_uncovered`]),
    /// in footprint order; listed the first time.
    uncovered: Option<Vec<Position>>,
}

impl Lanes {
    /// The plan for the drones of `view`, of the part of the map they can reach by `horizon`
    /// (the scenario's time limit): a short run does not pay for planning a large map.
    pub(super) fn new(view: &WorldView<'_>, params: &OnlineParams, horizon: Time) -> Lanes {
        let footprint = view.info.footprint();
        let drones = view.ensemble.iter().map(|&(d, _)| d.0).max().unwrap_or(1) as usize;
        let start = view
            .ensemble
            .first()
            .map(|(_, s)| s.position().ground)
            .unwrap_or_else(|| footprint.default_start());
        let part = reachable_part(footprint, start, horizon);
        let planned = part.as_ref().unwrap_or(footprint);
        let ground = Ground::new(planned);
        let (rows, ends) = territories(planned, start, drones, params.cell_cost, &ground);
        let mut begin = 0;
        let crew = Crew::new(ends.iter().enumerate().map(|(k, &end)| {
            let work = Work::new(piece_order(&rows, begin..end, start), params.window);
            begin = end;
            (Drone(k as u32 + 1), work)
        }));
        let mut lanes = Lanes {
            start,
            rows,
            crew,
            team: (0, 0),
            distance: GroundDistance::new(),
            shared: 0,
            ground,
            cell_cost: params.cell_cost,
            uncovered: None,
        };
        // Drones absent from the first view (a persistent run's earlier failures) leave
        // their pieces to the others.
        for member in &mut lanes.crew.members {
            member.operational = find_drone(view.ensemble, member.drone).is_some();
        }
        lanes
    }

    /// Estimated steps the lanes still take, summed over the live drones, if a `density`
    /// share of the cells not yet seen is Close: the flight to and the [`jump`]s between the
    /// rows that still have a cell not covered, and per such row the cheaper of a High move
    /// with [`CLOSE_COST`] per Close cell expected in it (classified, and the share of the
    /// unseen ones) and a Low move per cell left; [`CLOSE_COST`] per Close cell already in a
    /// drone's list. A footprint that walls cut into short, clipped rows asks for more per
    /// cell.
    pub(super) fn time_left(&self, view: &WorldView<'_>, density: f64) -> u64 {
        let info = view.info;
        let mut steps = 0;
        let mut cost = 0.0;
        for member in self.crew.members.iter().filter(|m| m.operational) {
            let work = &member.share;
            let at = find_drone(view.ensemble, member.drone)
                .map(|i| view.ensemble[i].1.position().ground);
            let mut last: Option<&Row> = None;
            cost += (CLOSE_COST * work.close.len() as u64) as f64;
            let open = work
                .current
                .map(|(r, _)| r)
                .into_iter()
                .chain(work.rows.iter().copied());
            for row in open.map(|r| &self.rows[r]) {
                let (mut classified, mut unseen) = (0u32, 0u32);
                for &c in &row.cells {
                    match info.get(c) {
                        Some(PatchInfo::Classified(_)) => classified += 1,
                        Some(PatchInfo::Unseen) => unseen += 1,
                        _ => {}
                    }
                }
                if classified + unseen == 0 {
                    continue;
                }
                steps += match last {
                    Some(last) => jump(last, row),
                    None => at.map_or(0, |a| octile(a, row.anchor())),
                };
                // Scanned High, then toured; or swept Low, as the strategy picks per row.
                let expected = f64::from(classified) + density * f64::from(unseen);
                let high = octile((0, 0), row.along) as f64 + CLOSE_COST as f64 * expected;
                let low = (LOW_CELL_COST * u64::from(classified + unseen)) as f64;
                cost += high.min(low);
                last = Some(row);
            }
        }
        steps + cost as u64
    }

    /// The commands for the waiting drones, after handing over the work of drones that
    /// failed since the last call.
    pub(super) fn next_move(
        &mut self,
        view: &WorldView<'_>,
        params: &OnlineParams,
        strategy: &Strategy,
    ) -> NextActions {
        let mut ctx = Ctx {
            rows: &self.rows,
            distance: &mut self.distance,
            view,
            params,
        };
        self.crew.hand_over_failed(view, &mut ctx);
        let mut actions = NextActions::new();
        for (drone, at) in view.waiting_drones() {
            let k = drone.0 as usize - 1;
            if k >= self.crew.members.len() {
                continue;
            }
            self.share_tours(view, &actions);
            if let Some(action) = self.decide(k, at, view, params, strategy) {
                actions.push((drone, action));
            }
            // The drone may just have finished the team's last row.
            self.share_tours(view, &actions);
        }
        actions
    }

    /// Once every live drone has scanned its rows, shares the Close cells left out among
    /// them afresh so that their tours end together ([`team_tours`]); again after a failure.
    /// `issued` holds the commands given so far at this step.
    fn share_tours(&mut self, view: &WorldView<'_>, issued: &NextActions) {
        let members = &mut self.crew.members;
        let live = members.iter().filter(|m| m.operational).count();
        let scanned = |w: &Work| w.rows.is_empty() && w.current.is_none();
        if live == self.shared || !members.iter().all(|m| !m.operational || scanned(&m.share)) {
            return;
        }
        self.shared = live;
        let info = view.info;
        let mut owners = Vec::new();
        let mut parts = Vec::new();
        for (k, member) in members.iter_mut().enumerate() {
            let drone = member.drone;
            let Some(i) = find_drone(view.ensemble, drone).filter(|_| member.operational) else {
                continue;
            };
            let status = view.ensemble[i].1;
            let at = status.position();
            // Where and when the drone is next free: after the action it is carrying out
            // or was just given.
            let (free, busy) = match (issued.iter().find(|(d, _)| *d == drone), status) {
                (Some(&(_, a)), _) => (a.destination(at), a.duration()),
                (None, DroneStatus::Acting(a, ..) | DroneStatus::Assigned(a, _)) => {
                    (a.destination(at), status.steps_remaining())
                }
                (None, DroneStatus::Unassigned(_)) => (at, 0),
            };
            // A Low drone covers the cell it is moving onto when it arrives.
            let arriving = (free.altitude == Altitude::Low).then_some(free.ground);
            let work = &mut member.share;
            work.close.retain(|&c| {
                Some(c) != arriving && !info.get(c).is_some_and(PatchInfo::is_fully_observed)
            });
            parts.push(team_tours::Part {
                start: free.ground,
                // A High drone descends before it covers its first cell.
                ready: u64::from(busy)
                    + if free.altitude == Altitude::High {
                        10
                    } else {
                        0
                    },
                path: work.close.drain(..).collect(),
            });
            owners.push(k);
        }
        team_tours::balance(info.footprint(), &mut self.distance, &mut parts);
        for (k, part) in owners.into_iter().zip(parts) {
            let work = &mut self.crew.members[k].share;
            work.close = part.path.into();
            work.toured = true;
        }
    }

    /// The next action of waiting drone `k` at `at`.
    fn decide(
        &mut self,
        k: usize,
        at: DronePosition,
        view: &WorldView<'_>,
        params: &OnlineParams,
        strategy: &Strategy,
    ) -> Option<Action> {
        let info = view.info;
        let footprint = info.footprint();
        // Each round either finds a goal or takes work from another drone; work only moves
        // towards idle drones, so this ends.
        for _ in 0..=self.crew.members.len() {
            let goal = match self.goal(k, at, info, strategy) {
                Some(goal) => goal,
                None => {
                    let mut ctx = Ctx {
                        rows: &self.rows,
                        distance: &mut self.distance,
                        view,
                        params,
                    };
                    if self.crew.take_over(k, at, &mut ctx) {
                        self.crew.members[k].share.took_over = true;
                        continue;
                    }
                    // Nothing left worth splitting: help with the endgame by covering the
                    // nearest cell not yet covered (whoever planned it skips it later), which
                    // beats waiting.
                    DronePosition::low(nearest_uncovered(info, &mut self.uncovered, at.ground)?)
                }
            };
            let member = &mut self.crew.members[k];
            // At the goal without covering it cannot happen; hover rather than loop.
            return Some(
                member
                    .route
                    .step(footprint, at, goal, FLIGHT)
                    .unwrap_or(Action::Hover),
            );
        }
        None
    }
}

/// The cells of `footprint` a drone starting at `start` can see by `horizon`: those it can
/// reach by ground moves in that time and their neighbours. `None` when that is every cell,
/// as on any map a scenario can complete within `horizon`, so such a plan is the same.
fn reachable_part(footprint: &Footprint, start: Position, horizon: Time) -> Option<Footprint> {
    // No shortest walk to a cell is longer than a diagonal move per cell.
    if horizon >= 14 * footprint.len() as u64 {
        return None;
    }
    let grid = footprint.grid();
    let mut seen = vec![false; grid.len()];
    for p in ground_within(footprint, start, horizon) {
        for q in block_around(p) {
            if let Some(i) = grid.index(q) {
                seen[i] = true;
            }
        }
    }
    let part = footprint.restricted(|p| grid.index(p).is_some_and(|i| seen[i]))?;
    (part.len() < footprint.len()).then_some(part)
}

/// The rows `piece` of `rows` in walking order, walked from whichever end is nearer `start`.
fn piece_order(rows: &[Row], piece: std::ops::Range<usize>, start: Position) -> VecDeque<usize> {
    let mut order: VecDeque<usize> = piece.collect();
    if let (Some(&first), Some(&last)) = (order.front(), order.back())
        && octile(start, rows[last].anchor()) < octile(start, rows[first].anchor())
    {
        order.make_contiguous().reverse();
    }
    order
}

/// The nearest cell anywhere that is not covered yet (ties to the first in footprint
/// order). `listed` holds the cells left uncovered at the last call, so that the idle drones
/// of an endgame look through what is left rather than through the whole map.
fn nearest_uncovered(
    info: &EnvironmentInfo,
    listed: &mut Option<Vec<Position>>,
    from: Position,
) -> Option<Position> {
    let uncovered = listed.get_or_insert_with(|| {
        info.cells()
            .filter(|(_, i)| !i.is_fully_observed())
            .map(|(p, _)| p)
            .collect()
    });
    uncovered.retain(|&p| !info.get(p).is_some_and(PatchInfo::is_fully_observed));
    uncovered.iter().copied().min_by_key(|&p| octile(from, p))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::formats::env_file::parse;

    #[test]
    fn a_short_horizon_plans_only_what_the_drones_can_see_by_then() {
        let env = parse(&format!("{}\n", "L".repeat(100))).unwrap();
        let footprint = env.footprint();
        // Two moves East reach x = 2, from where x = 3 is seen.
        let part = reachable_part(footprint, (0, 0), 20).expect("a part of the strip");
        assert_eq!(part.positions(), &[(0, 0), (1, 0), (2, 0), (3, 0)]);
        // From x = 98 the far end is seen: the whole strip, as when the horizon is unknown.
        assert!(reachable_part(footprint, (0, 0), 980).is_none());
        assert_eq!(
            reachable_part(footprint, (0, 0), 970).map(|p| p.len()),
            Some(99)
        );
        assert!(reachable_part(footprint, (0, 0), Time::MAX).is_none());
    }
}
