//! The Low tour through a drone's Close cells: the shared open tour
//! ([`crate::planning::open_tour`]: nearest neighbour, 2-opt and Or-opt over exact ground
//! distances, then double-bridge kicks, each followed by the local search from the cells it
//! touched). Kicks that search only around what they touch are cheap enough to run many.

use crate::planning::{GroundDistance, open_tour};
use crate::world::{EnvironmentInfo, Position};

/// A short Low tour through `cells` from `from`: nearest neighbour, then iterated local
/// search with [`KICKS`] kicks.
pub(super) fn short_tour(
    info: &EnvironmentInfo,
    distance: &mut GroundDistance,
    from: Position,
    cells: &[Position],
) -> Vec<Position> {
    let footprint = info.footprint();
    let mut dist = |a, b| distance.between(footprint, a, b);
    open_tour(footprint, from, cells, &mut dist, KICKS, SEED)
}

/// Kicks of the iterated local search in [`short_tour`].
const KICKS: usize = 100;

/// Where the kicks' fixed pseudo-random sequence starts.
pub(super) const SEED: u64 = 0x9E37_79B9_7F4A_7C15;
