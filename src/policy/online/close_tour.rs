//! The Low tour through a drone's Close cells: the shared [`nearest_neighbour_tour`] and
//! [`improve_open_tour`] (2-opt, Or-opt) over exact ground distances, then a few rounds of
//! [iterated local search](https://en.wikipedia.org/wiki/Iterated_local_search): a
//! double-bridge move, which those local moves cannot undo, and the local search again.
//!
//! Measured on the 99 valid nominal maps (3 drones, no dropout), 8 kicks shorten the mean
//! coverage time from 4063.8 to 4052.2 and take the whole batch from 0.27 s to 0.59 s of
//! wall time (median of 5); 150 kicks give 4037.2 but about 200 ms a scenario; kicks that
//! move only nearby segments (up to 10 cells) gave 4054.8. With the Close cells covered on
//! the spot (shorter tours, so cheaper kicks): 0, 8, 16, 32, 64 and 150 kicks give 3712.3,
//! 3698.6, 3694.6, 3693.4, 3690.4 and 3691.1 (the scattered maps 4135.7, 4101.6, 4091.0,
//! 4087.8, 4079.7, 4081.5), the batch (`oprc batch … --drones 3`, median of 3) 1.12 s with
//! 8, 1.87 s with 32, 2.79 s with 64 and 5.1 s with 150, on a machine shared with other
//! builds: 32 kept (on a quiet machine the final build's batch takes 0.99 s, median of 3).

use crate::planning::{GroundDistance, improve_open_tour, nearest_neighbour_tour};
use crate::world::{EnvironmentInfo, Position};

/// A short Low tour through `cells` from `from`: nearest neighbour, then 2-opt and Or-opt
/// over exact ground distances, then iterated local search: [`KICKS`] times, a
/// double-bridge move (which 2-opt and Or-opt cannot undo) and the local search again,
/// kept when shorter.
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
    improve_open_tour(&mut tour, &mut dist);
    let mut best = open_length(&tour, &mut dist);
    // A fixed pseudo-random sequence (an LCG): the same tour every run.
    let mut state: u64 = 0x9E37_79B9_7F4A_7C15;
    let mut next = |n: usize| {
        state = state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (state >> 33) as usize % n
    };
    if tour.len() >= 8 {
        for _ in 0..KICKS {
            let n = tour.len();
            let mut cut = [1 + next(n - 1), 1 + next(n - 1), 1 + next(n - 1)];
            cut.sort_unstable();
            let [a, b, c] = cut;
            if a == b || b == c {
                continue;
            }
            // A B C D -> A C B D, the first cell staying first.
            let mut kicked = tour[..a].to_vec();
            kicked.extend_from_slice(&tour[b..c]);
            kicked.extend_from_slice(&tour[a..b]);
            kicked.extend_from_slice(&tour[c..]);
            improve_open_tour(&mut kicked, &mut dist);
            let length = open_length(&kicked, &mut dist);
            if length < best {
                (best, tour) = (length, kicked);
            }
        }
    }
    if lead {
        tour.remove(0);
    }
    tour
}

/// Kicks of the iterated local search in [`short_tour`].
const KICKS: usize = 32;

/// The time to fly the open tour `tour` from its first cell.
fn open_length(tour: &[Position], dist: &mut impl FnMut(Position, Position) -> u64) -> u64 {
    tour.windows(2)
        .fold(0, |sum: u64, w| sum.saturating_add(dist(w[0], w[1])))
}
