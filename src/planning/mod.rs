//! Planning on the grid, shared by policies and bounds: shortest times between drone
//! positions under the action costs (10 cardinal, 14 diagonal, 10 vertical), sweep orders,
//! balanced splits of work, short tours, chains of reversible runs, and spanning-tree coverage paths over the coarse
//! grid of 2×2 blocks.

mod boustrophedon;
mod chain;
mod distance;
mod partition;
mod route;
pub mod spanning_tree;
mod tour;

pub use boustrophedon::boustrophedon;
pub use chain::{chain_jumps, chain_nearest_end, or_opt_into_runs, or_opt_runs, two_opt_runs};
pub use distance::{DistanceField, ground_path};
pub use partition::{balanced_split, balanced_split_either_end};
pub use route::{GroundDistance, chebyshev, octile, route, step_between, straight_route};
pub use tour::{
    Insertion, cheapest_insertion, improve_open_tour, iterated_open_tour, nearest_neighbour_tour,
    open_tour,
};
