//! Planning on the grid, shared by policies and bounds: shortest times between drone
//! positions under the action costs (10 cardinal, 14 diagonal, 10 vertical), sweep orders,
//! balanced splits of work, short tours, and spanning-tree coverage paths over the coarse
//! grid of 2×2 blocks.

mod boustrophedon;
mod distance;
mod partition;
mod route;
pub mod spanning_tree;
mod tour;

pub use boustrophedon::boustrophedon;
pub use distance::{DistanceField, ground_path};
pub use partition::balanced_split;
pub use route::{GroundDistance, chebyshev, octile, route, step_between, straight_route};
pub use tour::{
    Insertion, cheapest_insertion, improve_open_tour, iterated_open_tour, nearest_neighbour_tour,
};
