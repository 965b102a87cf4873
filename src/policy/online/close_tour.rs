//! The Low tour through a drone's Close cells: the shared [`nearest_neighbour_tour`], then
//! [`iterated_open_tour`] over exact ground distances (2-opt and Or-opt, then double-bridge
//! kicks, each followed by the local search from the cells it touched).
//!
//! Measured on the 99 valid nominal maps (3 drones, no dropout), before the tours were
//! shared out at the end ([`super::team_tours`]): 8 kicks (each then a full 2-opt/Or-opt
//! pass) shortened the mean coverage time from 4063.8 to 4052.2 and took the whole batch
//! from 0.27 s to 0.59 s of wall time (median of 5); with the Close cells covered on the
//! spot, 0, 8, 16, 32, 64 and 150 such kicks gave 3712.3, 3698.6, 3694.6, 3693.4, 3690.4 and
//! 3691.1, and 32 were kept (the batch 0.99 s on a quiet machine). With the shared tours,
//! most of a drone's own tour is planned again at the end, and those 32 full kicks were
//! about half of the batch's CPU time (`oprc batch … --drones 3`: 2.61 s user against 1.64 s
//! without them, on a loaded machine): 100 kicks that each search only around the cells they
//! touch give 3615.6 against 3621.7 (with 250 for the shared tours) in 2.01 s user.

use crate::planning::{GroundDistance, iterated_open_tour, nearest_neighbour_tour};
use crate::world::{EnvironmentInfo, Position};

/// A short Low tour through `cells` from `from`: nearest neighbour, then iterated local
/// search with [`KICKS`] kicks ([`iterated_open_tour`]).
pub(super) fn short_tour(
    info: &EnvironmentInfo,
    distance: &mut GroundDistance,
    from: Position,
    cells: &[Position],
) -> Vec<Position> {
    let footprint = info.footprint();
    let mut tour = nearest_neighbour_tour(footprint, from, cells);
    let lead = tour.first() != Some(&from);
    if lead {
        tour.insert(0, from);
    }
    let mut dist = |a, b| distance.between(footprint, a, b);
    iterated_open_tour(&mut tour, &mut dist, KICKS, SEED);
    if lead {
        tour.remove(0);
    }
    tour
}

/// Kicks of the iterated local search in [`short_tour`].
const KICKS: usize = 100;

/// Where the kicks' fixed pseudo-random sequence starts.
pub(super) const SEED: u64 = 0x9E37_79B9_7F4A_7C15;
