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

/// The last tour [`short_tour`] gave for one drone's Close cells and what it was asked:
/// the idle drones weighing a busy drone's tour ask for it again and again while it has rows
/// left (and the tour is not kept), each time through the same cells from the same place.
#[derive(Clone, Debug, Default)]
pub(super) struct TourMemo {
    asked: Option<(Position, Vec<Position>)>,
    tour: Vec<Position>,
}

impl TourMemo {
    /// [`short_tour`], or the tour it gave last when asked the same.
    pub(super) fn short_tour(
        &mut self,
        info: &EnvironmentInfo,
        distance: &mut GroundDistance,
        from: Position,
        cells: &[Position],
    ) -> Vec<Position> {
        if self
            .asked
            .as_ref()
            .is_none_or(|(f, c)| *f != from || c != cells)
        {
            self.tour = short_tour(info, distance, from, cells);
            self.asked = Some((from, cells.to_vec()));
        }
        self.tour.clone()
    }
}

/// Kicks of the iterated local search in [`short_tour`].
const KICKS: usize = 100;

/// Where the kicks' fixed pseudo-random sequence starts.
pub(super) const SEED: u64 = 0x9E37_79B9_7F4A_7C15;
