//! The `mfc` policy: Multi-robot Forest Coverage in the manner of Zheng et al. (thesis section
//! 1.1.2) at Low altitude: one tree of 2×2 blocks per drone, each drone circumnavigating its own.
//!
//! MFC roots one tree at each robot's start; here every drone starts on one cell, so the trees
//! are grown together outward from the start block. Each tree weighs the flight from the start
//! to its root plus 10 steps per cell it holds (its circumnavigation time on whole blocks). The
//! lightest tree that can still grow takes the unclaimed side-neighbour block nearest the start
//! (in block steps); a tree not yet rooted takes the unclaimed block next to the claimed ones
//! nearest the start as its root. That is a balanced breadth-first growth, a greedy stand-in
//! for the tree cover of Even et al. that MFC builds on. The blocks are those of the `stc`
//! spanning tree (the same alignment, connector blocks included). A failed drone's unvisited
//! cells go to the drone that would finish them soonest.

use std::cmp::Reverse;
use std::collections::{BinaryHeap, VecDeque};

use crate::planning::DistanceField;
use crate::planning::spanning_tree::{BlockForest, BlockGrid, best_loop, circumnavigate};
use crate::world::{
    Altitude, Drone, DronePosition, Footprint, NextActions, Position, Time, WorldView,
};

use super::tour_follower::TourFollower;
use super::{PersistentPolicy, Policy};

/// MFC-style forest coverage; see the module documentation.
#[derive(Clone, Debug, Default)]
pub struct MultiRobotForestCoverage {
    follower: Option<TourFollower>,
}

impl MultiRobotForestCoverage {
    pub fn new() -> MultiRobotForestCoverage {
        MultiRobotForestCoverage::default()
    }

    fn plan(view: &WorldView<'_>) -> TourFollower {
        let footprint = view.info.footprint();
        let start = view
            .ensemble
            .first()
            .map_or(footprint.default_start(), |(_, s)| s.position().ground);
        let drones: Vec<Drone> = view.ensemble.iter().map(|&(d, _)| d).collect();
        let tours = forest_tours(footprint, start, drones.len());
        TourFollower::new(drones.into_iter().zip(tours).collect(), start, true)
    }
}

/// One tree under construction.
struct Growing {
    root: Option<usize>,
    weight: Time,
    /// Unclaimed side neighbours of the tree, nearest the start first (stale entries are
    /// skipped when popped).
    frontier: BinaryHeap<Reverse<(u32, usize)>>,
}

/// The circumnavigation of each of `k` balanced trees grown from the start's block, each from
/// its root's cell nearest the start.
pub(crate) fn forest_tours(footprint: &Footprint, start: Position, k: usize) -> Vec<Vec<Position>> {
    let (_, grid, tree) = best_loop(footprint, start);
    let n = grid.len();
    let root = grid.block_of(start);
    let mut member = vec![false; n];
    member[root] = true;
    for children in &tree.children {
        for &c in children.iter().flatten() {
            member[c] = true;
        }
    }
    let hops = block_hops(&grid, &member, root);
    let low = |ground| DronePosition {
        ground,
        altitude: Altitude::Low,
    };
    let field = DistanceField::new(footprint, low(start), false);
    // The in-bounds sub-cell of a block nearest the start, and the flight there.
    let entry = |b: usize| -> Option<(usize, Time)> {
        (0..4)
            .filter_map(|s| Some((field.time_to(low(grid.sub_cell(b, s)))?, s)))
            .min()
            .map(|(t, s)| (s, t))
    };

    let mut owner: Vec<Option<usize>> = vec![None; n];
    let mut forest = BlockForest::empty(n);
    let mut trees: Vec<Growing> = (0..k)
        .map(|_| Growing {
            root: None,
            weight: 0,
            frontier: BinaryHeap::new(),
        })
        .collect();
    let mut seeds: BinaryHeap<Reverse<(u32, usize)>> = BinaryHeap::new();
    let claim = |t: usize,
                 b: usize,
                 owner: &mut Vec<Option<usize>>,
                 trees: &mut Vec<Growing>,
                 seeds: &mut BinaryHeap<Reverse<(u32, usize)>>| {
        owner[b] = Some(t);
        trees[t].weight += 10 * Time::from(grid.cells_in(b));
        for side in 0..4 {
            if let Some(c) = grid.across(b, side)
                && member[c]
                && owner[c].is_none()
            {
                trees[t].frontier.push(Reverse((hops[c], c)));
                if grid.cells_in(c) > 0 {
                    seeds.push(Reverse((hops[c], c)));
                }
            }
        }
    };
    if k == 0 {
        return Vec::new();
    }
    trees[0].root = Some(root);
    claim(0, root, &mut owner, &mut trees, &mut seeds);
    loop {
        // The lightest tree that can grow, by (weight, index).
        let mut pick = None;
        for (t, tree) in trees.iter_mut().enumerate() {
            let heap = if tree.root.is_some() {
                &mut tree.frontier
            } else {
                &mut seeds
            };
            while heap
                .peek()
                .is_some_and(|Reverse((_, b))| owner[*b].is_some())
            {
                heap.pop();
            }
            if heap.peek().is_some() && pick.is_none_or(|(w, _)| tree.weight < w) {
                pick = Some((tree.weight, t));
            }
        }
        let Some((_, t)) = pick else { break };
        if trees[t].root.is_none() {
            let Some(Reverse((_, b))) = seeds.pop() else {
                break;
            };
            trees[t].root = Some(b);
            trees[t].weight = entry(b).map_or(0, |(_, time)| time);
            claim(t, b, &mut owner, &mut trees, &mut seeds);
        } else {
            let Some(Reverse((_, b))) = trees[t].frontier.pop() else {
                break;
            };
            let parent = (0..4)
                .filter_map(|side| grid.across(b, side))
                .find(|&p| owner[p] == Some(t));
            if let Some(p) = parent {
                forest.attach(&grid, p, b);
            }
            claim(t, b, &mut owner, &mut trees, &mut seeds);
        }
    }
    trees
        .iter()
        .map(|tree| match tree.root {
            None => Vec::new(),
            Some(r) if r == root => {
                circumnavigate(footprint, &grid, &forest, r, grid.sub_index(start))
                    .into_iter()
                    .skip(1)
                    .collect()
            }
            Some(r) => {
                let first = entry(r).map_or(0, |(s, _)| s);
                circumnavigate(footprint, &grid, &forest, r, first)
            }
        })
        .collect()
}

/// Side-neighbour steps from `root` to every member block (breadth-first).
fn block_hops(grid: &BlockGrid, member: &[bool], root: usize) -> Vec<u32> {
    let mut hops = vec![u32::MAX; grid.len()];
    hops[root] = 0;
    let mut queue = VecDeque::from([root]);
    while let Some(b) = queue.pop_front() {
        for side in 0..4 {
            if let Some(c) = grid.across(b, side)
                && member[c]
                && hops[c] == u32::MAX
            {
                hops[c] = hops[b] + 1;
                queue.push_back(c);
            }
        }
    }
    hops
}

impl Policy for MultiRobotForestCoverage {
    fn next_move(&mut self, view: &WorldView<'_>) -> NextActions {
        self.follower
            .get_or_insert_with(|| MultiRobotForestCoverage::plan(view))
            .next_move(view)
    }
}

impl PersistentPolicy for MultiRobotForestCoverage {
    /// The next scenario may have another map: plan afresh at its first decision.
    fn cleanup(&mut self, _next: &WorldView<'_>) {
        self.follower = None;
    }
}
