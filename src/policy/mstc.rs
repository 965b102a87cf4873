//! The `mstc` policy: Multi-robot Spanning-Tree Coverage (Hazon & Kaminka; thesis section
//! 1.1.2) at Low altitude: one shared STC loop split into one contiguous segment per drone.
//!
//! All drones start on one cell, where plain MSTC performs near its worst case (each drone
//! follows the loop from where it stands, so the first drone does almost everything). Here each
//! segment costs the flight from the start to its nearer end plus its length along the loop,
//! and the cut points minimise the largest such cost (binary search on it, filling segments
//! greedily from the start along the loop). A drone enters its segment at the nearer end. A
//! failed drone's unvisited cells go to the drone that would finish them soonest.
//!
//! `--param altitude=high` runs the same coverage over 3×3 squares at High and then visits
//! at Low what is left (see `high_cover.rs`).

use crate::planning::DistanceField;
use std::cell::RefCell;

use crate::planning::octile;
use crate::planning::spanning_tree::{best_loop, ground_time, tree_edges};
use crate::world::{
    Altitude, Drone, DronePosition, EnvironmentInfo, Footprint, PatchInfo, Position, Time,
    WorldView,
};

use super::crew::deployment_cell;
use super::high_cover::{CoverAltitude, SplitTreeParams, plan_targets};
use super::tour_follower::{PlannedTours, TourFollower, TourPlan};
use super::{NamedPolicy, PolicyContext, PolicyError};

/// How `mstc` plans; the policy is [`MultiRobotSpanningTreeCoverage`].
#[derive(Clone, Debug)]
pub struct MstcPlan {
    /// Whether a drone that runs out of cells takes the far end of the longest queue.
    rebalance: bool,
    altitude: CoverAltitude,
}

/// The `mstc` policy: `MstcPlan`'s tours, followed.
pub type MultiRobotSpanningTreeCoverage = PlannedTours<MstcPlan>;

impl NamedPolicy for MultiRobotSpanningTreeCoverage {
    const NAME: &'static str = "mstc";
    const SUMMARY: &'static str = "Multi-robot STC: one shared loop cut into balanced segments, flight from the start included";
    type Params = SplitTreeParams;
    fn build(
        p: SplitTreeParams,
        _: &PolicyContext,
    ) -> Result<MultiRobotSpanningTreeCoverage, PolicyError> {
        Ok(MultiRobotSpanningTreeCoverage::new(p.rebalance, p.altitude))
    }
}

impl MultiRobotSpanningTreeCoverage {
    /// `rebalance`: whether a drone that runs out of cells takes over the far end of the
    /// longest remaining queue (off: the plain algorithm, where it stays idle).
    pub fn new(rebalance: bool, altitude: CoverAltitude) -> MultiRobotSpanningTreeCoverage {
        PlannedTours::with_plan(MstcPlan {
            rebalance,
            altitude,
        })
    }
}

impl TourPlan for MstcPlan {
    fn plan(&self, view: &WorldView<'_>) -> TourFollower {
        let drones: Vec<Drone> = view.ensemble.iter().map(|&(d, _)| d).collect();
        self.follower(view.info.footprint(), deployment_cell(view), drones)
    }
}

impl MstcPlan {
    /// The tours of `drones`, all deployed at `start`, ready to follow.
    fn follower(&self, footprint: &Footprint, start: Position, drones: Vec<Drone>) -> TourFollower {
        let edges = RefCell::new(Vec::new());
        let split = |f: &Footprint, s: Position, k: usize| loop_segments(f, s, k, &edges);
        let shares = plan_targets(footprint, start, drones.len(), self.altitude, &split, false);
        let assignments = drones.into_iter().zip(shares).collect();
        let follower = TourFollower::new(assignments, start, true, self.rebalance);
        // At High the tree is over the coarse map's cells: not drawn.
        match self.altitude {
            CoverAltitude::Low => follower.with_edges(edges.into_inner()),
            CoverAltitude::High => follower,
        }
    }
}

/// The plain Low `mstc` sweep of `footprint` for `drones` deployed at `start`, idle drones
/// taking over the far ends of the longest queues: what `online` turns to on a dense map.
pub(crate) fn low_sweep(
    footprint: &Footprint,
    start: Position,
    drones: Vec<Drone>,
) -> TourFollower {
    let plan = MstcPlan {
        rebalance: true,
        altitude: CoverAltitude::Low,
    };
    plan.follower(footprint, start, drones)
}

/// The Low `mstc` sweep for `drones` that may have left `start` (where they were deployed),
/// as `online` plans it when a map it began with lanes turns out dense: the loop from
/// `start`, without the cells `info` already holds FullyObserved, cut into balanced segments
/// as for `mstc`, each given to a drone so that the last to finish (flight to the nearer end,
/// then the segment: [`segment_cost`]) finishes soonest ([`bottleneck_assignment`]) and
/// walked from the end nearer it. The drones have walked the lanes for a while, so the loop
/// is also opened elsewhere than at the start, up to [`OPENINGS`] cells along it either
/// way, and the opening whose last drone finishes soonest is kept. Drones all still Low on
/// `start` fly exactly [`low_sweep`]'s tours. (Giving the segments in drone order was slower;
/// more openings cost planning time for no gain.)
pub(crate) fn low_sweep_from(
    info: &EnvironmentInfo,
    start: Position,
    drones: &[(Drone, DronePosition)],
) -> TourFollower {
    let footprint = info.footprint();
    if drones.iter().all(|(_, p)| *p == DronePosition::low(start)) {
        return low_sweep(footprint, start, drones.iter().map(|&(d, _)| d).collect());
    }
    let (tour, grid, tree) = best_loop(footprint, start);
    let cells: Vec<Position> = tour[1..]
        .iter()
        .copied()
        .filter(|&c| !info.get(c).is_some_and(PatchInfo::is_fully_observed))
        .collect();
    let n = cells.len();
    let k = drones.len();
    // Where the loop is opened: at the start as `mstc` does first (ties keep it), then
    // [`OPENINGS`] cells either way along it.
    let near = (1..OPENINGS.min(n)).chain(n.saturating_sub(OPENINGS).max(OPENINGS)..n);
    let mut best: Option<(Time, Vec<Vec<Position>>)> = None;
    for r in std::iter::once(0).chain(near) {
        let opened: Vec<Position> = cells[r..].iter().chain(&cells[..r]).copied().collect();
        let segments = balanced_segments(footprint, start, &opened, k);
        let cost: Vec<Vec<Time>> = drones
            .iter()
            .map(|&(_, at)| segments.iter().map(|s| segment_cost(at, s)).collect())
            .collect();
        let of = bottleneck_assignment(&cost);
        let worst = of.iter().enumerate().map(|(i, &j)| cost[i][j]).max();
        if best.as_ref().is_none_or(|b| worst.unwrap_or(0) < b.0) {
            let given = of.iter().map(|&j| segments[j].clone()).collect();
            best = Some((worst.unwrap_or(0), given));
        }
    }
    let segments = best.map(|b| b.1).unwrap_or_default();
    let assignments = drones
        .iter()
        .zip(segments)
        .map(|(&(d, at), mut s)| {
            if let (Some(&a), Some(&b)) = (s.first(), s.last())
                && octile(at.ground, b) < octile(at.ground, a)
            {
                s.reverse();
            }
            (d, s.into_iter().map(DronePosition::low).collect())
        })
        .collect();
    TourFollower::new(assignments, start, true, true).with_edges(tree_edges(&grid, &tree))
}

/// How many cells either way along the loop from the start [`low_sweep_from`] tries opening it.
const OPENINGS: usize = 16;

/// The time a drone at `at` needs for segment `s`: its flight to the nearer end (a Descend
/// first if it is High), then the segment.
fn segment_cost(at: DronePosition, s: &[Position]) -> Time {
    let (Some(&a), Some(&b)) = (s.first(), s.last()) else {
        return 0;
    };
    let descend = if at.altitude == Altitude::High { 10 } else { 0 };
    let length: Time = s.windows(2).map(|w| octile(w[0], w[1])).sum();
    descend + octile(at.ground, a).min(octile(at.ground, b)) + length
}

/// For a square matrix `cost[i][j]` (drone i taking segment j), a segment for each drone,
/// all different, with the largest cost as small as possible: binary search over the costs
/// that occur, each tried with Kuhn's augmenting paths (drones and segments in index order,
/// so the answer is deterministic); then pairs are swapped while that lowers the total
/// within the bound.
fn bottleneck_assignment(cost: &[Vec<Time>]) -> Vec<usize> {
    let n = cost.len();
    let mut values: Vec<Time> = cost.iter().flatten().copied().collect();
    values.sort_unstable();
    values.dedup();
    fn augment(
        i: usize,
        limit: Time,
        cost: &[Vec<Time>],
        seen: &mut [bool],
        owner: &mut [Option<usize>],
    ) -> bool {
        for j in 0..cost.len() {
            if cost[i][j] > limit || seen[j] {
                continue;
            }
            seen[j] = true;
            if owner[j].is_none_or(|o| augment(o, limit, cost, seen, owner)) {
                owner[j] = Some(i);
                return true;
            }
        }
        false
    }
    let matching = |limit: Time| -> Option<Vec<usize>> {
        // owner[j]: the drone holding segment j.
        let mut owner: Vec<Option<usize>> = vec![None; n];
        for i in 0..n {
            let mut seen = vec![false; n];
            if !augment(i, limit, cost, &mut seen, &mut owner) {
                return None;
            }
        }
        let mut of = vec![0; n];
        for (j, o) in owner.iter().enumerate() {
            if let Some(i) = *o {
                of[i] = j;
            }
        }
        Some(of)
    };
    let (mut lo, mut hi) = (0, values.len().saturating_sub(1));
    while lo < hi {
        let mid = lo + (hi - lo) / 2;
        if matching(values[mid]).is_some() {
            hi = mid;
        } else {
            lo = mid + 1;
        }
    }
    let Some(limit) = values.get(lo).copied() else {
        return (0..n).collect();
    };
    let mut of = matching(limit).unwrap_or_else(|| (0..n).collect());
    let mut improved = true;
    while improved {
        improved = false;
        for a in 0..n {
            for b in a + 1..n {
                let (x, y) = (of[a], of[b]);
                let swapped = cost[a][y] + cost[b][x];
                if swapped < cost[a][x] + cost[b][y] && cost[a][y] <= limit && cost[b][x] <= limit {
                    of.swap(a, b);
                    improved = true;
                }
            }
        }
    }
    of
}

/// The STC loop from `start` cut into `k` balanced segments; the tree's edges go to `edges`.
fn loop_segments(
    footprint: &Footprint,
    start: Position,
    k: usize,
    edges: &RefCell<Vec<(Position, Position)>>,
) -> Vec<Vec<Position>> {
    let (tour, grid, tree) = best_loop(footprint, start);
    *edges.borrow_mut() = tree_edges(&grid, &tree);
    balanced_segments(footprint, start, &tour[1..], k)
}

/// Splits `cells` (the loop after the start cell) into at most `k` contiguous segments, each
/// ordered from the end nearer `start`, minimising the largest flight-plus-segment time.
pub(crate) fn balanced_segments(
    footprint: &Footprint,
    start: Position,
    cells: &[Position],
    k: usize,
) -> Vec<Vec<Position>> {
    if cells.is_empty() || k == 0 {
        return vec![Vec::new(); k];
    }
    let low = |ground| DronePosition {
        ground,
        altitude: Altitude::Low,
    };
    let field = DistanceField::new(footprint, low(start), false);
    let travel: Vec<Time> = cells
        .iter()
        .map(|&c| field.time_to(low(c)).unwrap_or(Time::MAX / 4))
        .collect();
    // along[i]: loop time from cells[0] to cells[i].
    let mut along = vec![0; cells.len()];
    for i in 1..cells.len() {
        let step = ground_time(footprint, cells[i - 1], cells[i]).unwrap_or(Time::MAX / 4);
        along[i] = along[i - 1] + step;
    }
    let cost = |i: usize, j: usize| travel[i].min(travel[j]) + along[j] - along[i];
    // The furthest end of each segment, filling greedily, when no segment may cost more than
    // `limit`; `None` when k segments do not suffice.
    let cuts = |limit: Time| -> Option<Vec<(usize, usize)>> {
        let mut segments = Vec::with_capacity(k);
        let mut i = 0;
        while i < cells.len() {
            if segments.len() == k {
                return None;
            }
            let mut end = None;
            let mut j = i;
            while j < cells.len() && along[j] - along[i] <= limit {
                if cost(i, j) <= limit {
                    end = Some(j);
                }
                j += 1;
            }
            let end = end?;
            segments.push((i, end));
            i = end + 1;
        }
        Some(segments)
    };
    let (mut lo, mut hi) = (0, cost(0, cells.len() - 1));
    while lo < hi {
        let mid = lo + (hi - lo) / 2;
        if cuts(mid).is_some() {
            hi = mid;
        } else {
            lo = mid + 1;
        }
    }
    let mut segments: Vec<Vec<Position>> = cuts(hi)
        .unwrap_or_else(|| vec![(0, cells.len() - 1)])
        .into_iter()
        .map(|(i, j)| {
            let run = cells[i..=j].iter().copied();
            if travel[j] < travel[i] {
                run.rev().collect()
            } else {
                run.collect()
            }
        })
        .collect();
    segments.resize(k, Vec::new());
    segments
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_assignment_minimises_the_largest_cost_then_the_total() {
        // In index order drone 1 would take 9; crossed over, neither takes more than 2.
        assert_eq!(bottleneck_assignment(&[vec![5, 1], vec![2, 9]]), vec![1, 0]);
        // No assignment keeps every cost to 3; of the two that keep it to 4, the swaps find
        // the one with the least total, 4 + 4 + 1 against 3 + 3 + 4.
        let cost = [vec![4, 3, 9], vec![3, 9, 4], vec![9, 1, 4]];
        let of = bottleneck_assignment(&cost);
        assert_eq!(of, vec![0, 2, 1]);
        assert_eq!(bottleneck_assignment(&[]), Vec::<usize>::new());
    }
}
