//! The `mfc` policy: Multi-robot Forest Coverage in the manner of Zheng et al. (thesis section
//! 1.1.2) at Low altitude: one tree of 2×2 blocks per drone, each drone circumnavigating its own.
//!
//! MFC roots one tree at each robot's start and balances the trees with the tree cover of
//! Even et al.; here every drone starts on one cell, so the forest is cut from the `stc`
//! spanning tree instead (same alignment, connector blocks included). A piece costs the flight
//! from the start to its root plus 10 steps per cell it holds (its circumnavigation time on
//! whole blocks). Going from the leaves up, a block keeps its children's pieces while the sum
//! fits a limit and cuts off the heaviest otherwise; a binary search finds the least limit
//! that needs at most k pieces. The piece holding the start is flown from the start cell, the
//! others from their root's cell nearest the start. A failed drone's unvisited cells go to the
//! drone that would finish them soonest.
//!
//! `--param altitude=high` runs the same coverage over 3×3 squares at High and then visits
//! at Low what is left (see `high_cover.rs`).

use crate::planning::DistanceField;
use std::cell::RefCell;

use crate::planning::spanning_tree::{
    BlockForest, BlockGrid, best_loop, circumnavigate, tree_edges,
};
use crate::world::{Altitude, Drone, DronePosition, Footprint, Position, Time, WorldView};

use super::crew::deployment_cell;
use super::high_cover::{CoverAltitude, SplitTreeParams, plan_targets};
use super::tour_follower::{PlannedTours, TourFollower, TourPlan};
use super::{NamedPolicy, PolicyContext, PolicyError};

/// How `mfc` plans; the policy is [`MultiRobotForestCoverage`].
#[derive(Clone, Debug)]
pub struct MfcPlan {
    /// Whether a drone that runs out of cells takes the far end of the longest queue.
    rebalance: bool,
    altitude: CoverAltitude,
}

/// The `mfc` policy: `MfcPlan`'s tours, followed.
pub type MultiRobotForestCoverage = PlannedTours<MfcPlan>;

impl NamedPolicy for MultiRobotForestCoverage {
    const NAME: &'static str = "mfc";
    const SUMMARY: &'static str = "Multi-robot Forest Coverage: the STC tree cut into one balanced subtree per drone, flight from the start included";
    type Params = SplitTreeParams;
    fn build(
        p: SplitTreeParams,
        _: &PolicyContext,
    ) -> Result<MultiRobotForestCoverage, PolicyError> {
        Ok(MultiRobotForestCoverage::new(p.rebalance, p.altitude))
    }
}

impl MultiRobotForestCoverage {
    /// `rebalance`: whether a drone that runs out of cells takes over the far end of the
    /// longest remaining queue (off: the plain algorithm, where it stays idle).
    pub fn new(rebalance: bool, altitude: CoverAltitude) -> MultiRobotForestCoverage {
        PlannedTours::with_plan(MfcPlan {
            rebalance,
            altitude,
        })
    }
}

impl TourPlan for MfcPlan {
    fn plan(&self, view: &WorldView<'_>) -> TourFollower {
        let footprint = view.info.footprint();
        let start = deployment_cell(view);
        let drones: Vec<Drone> = view.ensemble.iter().map(|&(d, _)| d).collect();
        let edges = RefCell::new(Vec::new());
        let split = |f: &Footprint, s: Position, k: usize| forest_tours(f, s, k, &edges);
        let shares = plan_targets(footprint, start, drones.len(), self.altitude, &split, false);
        let follower = TourFollower::new(
            drones.into_iter().zip(shares).collect(),
            start,
            true,
            self.rebalance,
        );
        // At High the forest is over the coarse map's cells: not drawn.
        match self.altitude {
            CoverAltitude::Low => follower.with_edges(edges.into_inner()),
            CoverAltitude::High => follower,
        }
    }
}

/// The circumnavigation of each of at most `k` subtrees cut from the `stc` spanning tree, the
/// piece holding the start first and flown from the start cell, the others each from their
/// root's cell nearest the start. The forest's edges go to `edges`.
pub(crate) fn forest_tours(
    footprint: &Footprint,
    start: Position,
    k: usize,
    edges: &RefCell<Vec<(Position, Position)>>,
) -> Vec<Vec<Position>> {
    let (_, grid, tree) = best_loop(footprint, start);
    let root = grid.block_of(start);
    let low = |ground| DronePosition {
        ground,
        altitude: Altitude::Low,
    };
    let field = DistanceField::new(footprint, low(start), false);
    // The in-bounds sub-cell of a block nearest the start, and the flight there. A connector
    // block (no cell) counts no flight: a piece rooted there is entered at its first cell.
    let entry = |b: usize| -> (usize, Time) {
        (0..4)
            .filter_map(|s| Some((field.time_to(low(grid.sub_cell(b, s)))?, s)))
            .min()
            .map_or((0, Time::MAX / 4), |(t, s)| (s, t))
    };
    let order = preorder(&tree, root);
    let travel: Vec<Time> = (0..grid.len())
        .map(|b| {
            if b == root || grid.cells_in(b) == 0 {
                0
            } else {
                entry(b).1
            }
        })
        .collect();
    let total: Time = order
        .iter()
        .map(|&b| 10 * Time::from(grid.cells_in(b)))
        .sum();
    let max_travel = order.iter().map(|&b| travel[b]).max().unwrap_or(0);
    let (mut lo, mut hi) = (0, total + max_travel);
    while lo < hi {
        let mid = lo + (hi - lo) / 2;
        if cut_tree(&grid, &tree, &order, &travel, mid).is_some_and(|cuts| cuts.len() < k) {
            hi = mid;
        } else {
            lo = mid + 1;
        }
    }
    let cuts = cut_tree(&grid, &tree, &order, &travel, hi).unwrap_or_default();
    let mut forest = tree.clone();
    for &(parent, side) in &cuts {
        forest.children[parent][side] = None;
    }
    *edges.borrow_mut() = tree_edges(&grid, &forest);
    let mut tours = vec![
        circumnavigate(footprint, &grid, &forest, root, grid.sub_index(start))
            .into_iter()
            .skip(1)
            .collect::<Vec<_>>(),
    ];
    for &(parent, side) in &cuts {
        if let Some(piece) = tree.children[parent][side] {
            tours.push(circumnavigate(
                footprint,
                &grid,
                &forest,
                piece,
                entry(piece).0,
            ));
        }
    }
    tours.resize(k, Vec::new());
    tours
}

/// The blocks of the tree from `root`, every parent before its children.
fn preorder(tree: &BlockForest, root: usize) -> Vec<usize> {
    let mut order = vec![root];
    let mut i = 0;
    while i < order.len() {
        order.extend(tree.children[order[i]].iter().flatten());
        i += 1;
    }
    order
}

/// The edges (parent, side) to cut so that every piece costs at most `limit`: the flight from
/// the start to its root plus 10 steps per cell. Leaves first, a block keeps the pieces of its
/// children while they fit and cuts off the heaviest otherwise. `None` when a block alone does
/// not fit.
fn cut_tree(
    grid: &BlockGrid,
    tree: &BlockForest,
    order: &[usize],
    travel: &[Time],
    limit: Time,
) -> Option<Vec<(usize, usize)>> {
    let mut weight = vec![0; grid.len()];
    let mut cuts = Vec::new();
    for &b in order.iter().rev() {
        let mut kids: Vec<(Time, usize)> = (0..4)
            .filter_map(|side| tree.children[b][side].map(|c| (weight[c], side)))
            .collect();
        kids.sort_unstable();
        let mut sum = 10 * Time::from(grid.cells_in(b)) + kids.iter().map(|k| k.0).sum::<Time>();
        while sum + travel[b] > limit {
            let (w, side) = kids.pop()?;
            sum -= w;
            cuts.push((b, side));
        }
        weight[b] = sum;
    }
    Some(cuts)
}
