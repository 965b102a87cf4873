//! Planning on the grid, shared by policies and bounds: shortest times between drone
//! positions under the action costs (10 cardinal, 14 diagonal, 10 vertical), and spanning-tree
//! coverage paths over the coarse grid of 2×2 blocks.

mod distance;
pub mod spanning_tree;

pub use distance::{DistanceField, ground_path};
