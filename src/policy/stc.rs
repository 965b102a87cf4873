//! The `stc` policy: Spanning Tree Coverage (Gabriely & Rimon; thesis section 1.1.1) at Low
//! altitude.
//!
//! A spanning tree over the coarse grid of 2×2 blocks is circumnavigated from the start cell
//! (see [`crate::planning::spanning_tree`] for partial blocks and 8-connected maps); the drone
//! flies the loop skipping cells already covered. On a map of whole blocks it visits every cell
//! exactly once: `10 × (cells − 1)` steps.
//!
//! STC is a single-robot algorithm. With k drones every drone carries the whole loop, the odd
//! ones flying it forward and the even ones backward, each skipping what is already covered.
//! Drone 1 alone would finish in the single-drone time and the others only cover cells sooner
//! (skipping a covered cell never lengthens a shortest-path walk), so k drones are never slower
//! than one; two finish in about half the time, where forward and backward meet. Further drones
//! only trail the first two: splitting the loop is `mstc`'s job. Because every drone carries
//! the whole loop, a failure needs no hand-over: coverage completes while one drone flies.
//!
//! `--param altitude=high` runs the same coverage over 3×3 squares at High and then visits
//! at Low what is left (see `high_cover.rs`).

use std::cell::RefCell;

use crate::planning::spanning_tree::{best_loop, tree_edges};
use crate::world::{Footprint, Position, WorldView};

use super::crew::deployment_cell;
use super::high_cover::{CoverAltitude, altitude_doc, plan_targets};
use super::tour_follower::{PlannedTours, TourFollower, TourPlan};
use super::{NamedPolicy, PolicyContext, PolicyError};

/// How `stc` plans; the policy is [`SpanningTreeCoverage`].
#[derive(Clone, Debug)]
pub struct StcPlan {
    altitude: CoverAltitude,
}

/// The `stc` policy: `StcPlan`'s tours, followed.
pub type SpanningTreeCoverage = PlannedTours<StcPlan>;

impl SpanningTreeCoverage {
    pub fn new(altitude: CoverAltitude) -> SpanningTreeCoverage {
        PlannedTours::with_plan(StcPlan { altitude })
    }
}

crate::policy_params! {
    /// The parameter of [`SpanningTreeCoverage`].
    pub struct StcParams {
        altitude: CoverAltitude = CoverAltitude::Low, shown "low"; altitude_doc!(),
    }
}

impl NamedPolicy for SpanningTreeCoverage {
    const NAME: &'static str = "stc";
    const SUMMARY: &'static str = "Spanning Tree Coverage: circumnavigate a tree of 2x2 blocks (k drones: half fly the loop forward, half backward)";
    type Params = StcParams;
    fn build(p: StcParams, _: &PolicyContext) -> Result<SpanningTreeCoverage, PolicyError> {
        Ok(SpanningTreeCoverage::new(p.altitude))
    }
}

impl TourPlan for StcPlan {
    fn plan(&self, view: &WorldView<'_>) -> TourFollower {
        let footprint = view.info.footprint();
        let start = deployment_cell(view);
        let edges = RefCell::new(Vec::new());
        let split = |f: &Footprint, s: Position, k: usize| both_ways(f, s, k, &edges);
        let shares = plan_targets(
            footprint,
            start,
            view.ensemble.len(),
            self.altitude,
            &split,
            true,
        );
        let drones = view.ensemble.iter().map(|&(drone, _)| drone);
        let follower = TourFollower::new(drones.zip(shares).collect(), start, false, false);
        // At High the tree is over the coarse map's cells: not drawn.
        match self.altitude {
            CoverAltitude::Low => follower.with_edges(edges.into_inner()),
            CoverAltitude::High => follower,
        }
    }
}

/// The whole STC loop for every drone: forward for the first, third, …, backward for the
/// others; the tree's edges go to `edges`.
fn both_ways(
    footprint: &Footprint,
    start: Position,
    k: usize,
    edges: &RefCell<Vec<(Position, Position)>>,
) -> Vec<Vec<Position>> {
    let (tour, grid, tree) = best_loop(footprint, start);
    *edges.borrow_mut() = tree_edges(&grid, &tree);
    let forward: Vec<Position> = tour.iter().skip(1).copied().collect();
    let backward: Vec<Position> = forward.iter().rev().copied().collect();
    (0..k)
        .map(|i| {
            if i % 2 == 0 {
                forward.clone()
            } else {
                backward.clone()
            }
        })
        .collect()
}
