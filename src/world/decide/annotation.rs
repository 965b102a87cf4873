//! What a policy may show of its plans (the thesis's AnimateReplay drew them): routes,
//! territories and spanning-tree edges. Drawn by the viewer and `oprc export --annotations`,
//! recorded in replays by `oprc run --annotations`; never read by the rules.

use serde::{Deserialize, Serialize};

use crate::world::{Drone, Position};

/// One drawable piece of a policy's plan, in map coordinates.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(tag = "kind")]
pub enum Annotation {
    /// The cells a drone is still to fly through, in order (drawn as a polyline through the
    /// cell centres in the drone's colour).
    Path { drone: Drone, cells: Vec<Position> },
    /// The cells a drone is responsible for (drawn as a light tint in the drone's colour).
    Territory { drone: Drone, cells: Vec<Position> },
    /// Segments between cell corners, e.g. the edges of a spanning tree over 2×2 blocks
    /// (drawn as thin dark lines). Corner `(x, y)` is the south-west corner of cell `(x, y)`,
    /// so the centre of the block whose south-west cell is `(x, y)` is corner `(x + 1, y + 1)`.
    Edges { pairs: Vec<(Position, Position)> },
}
