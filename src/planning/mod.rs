//! Planning on the grid, shared by policies and bounds: shortest times between drone
//! positions under the action costs (10 cardinal, 14 diagonal, 10 vertical).

mod distance;

pub use distance::{DistanceField, ground_path};
