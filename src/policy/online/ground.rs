//! Ground travel estimates for ordering rows: the octile distance, raised where the
//! footprint's border is in the way, by landmark lower bounds (ALT: for any cell `l`,
//! `d(a, b) ≥ |d(l, a) − d(l, b)|` by the triangle inequality;
//! <https://en.wikipedia.org/wiki/A*_search_algorithm#Bounded_relaxation> and Goldberg &
//! Harrelson, "Computing the shortest path: A* search meets graph theory", 2005).
//!
//! A drone flies only over the footprint, so two rows whose anchors look near can lie on
//! either side of a notch in a ragged border; ordered by octile distance, the drones flew
//! around such notches seeing nothing new. An exact ground distance per pair (A*) for the
//! thousands of pairs the chaining compares is far too slow; a few distance fields from
//! landmarks spread over the footprint (farthest-point sampling) cost a few Dijkstra
//! searches per map and a table look-up per pair, and see the large detours: a landmark at
//! the tip of a nub tells cells on the nub from cells across the notch.

use std::cmp::Reverse;

use crate::planning::{DistanceField, octile};
use crate::world::{DronePosition, Footprint, Position, block_around};

/// How many landmarks a footprint gets: fewer miss detours, more add noise to the bound's
/// choices more than they add detours seen.
const LANDMARKS: usize = 16;

/// Ground distance fields from a few landmark cells of one footprint.
#[derive(Clone, Debug)]
pub(super) struct Ground {
    /// The grid grown by one cell on every side (anchors of clipped rows lie there).
    origin: Position,
    width: i32,
    height: i32,
    /// Per cell of that grid, the footprint cell it stands for ([`NONE`]: none around it).
    stands_for: Vec<u32>,
    /// Per footprint cell (in grid index order), its ground time from each landmark.
    fields: Vec<[u16; LANDMARKS]>,
}

/// No footprint cell.
const NONE: u32 = u32::MAX;

impl Ground {
    /// Landmarks chosen by farthest-point sampling from the footprint's first cell: each next
    /// one is the cell farthest (by ground) from those chosen so far.
    pub fn new(footprint: &Footprint) -> Ground {
        let grid = footprint.grid();
        let (x0, y0) = grid.origin();
        let (origin, width, height) = ((x0 - 1, y0 - 1), grid.width() + 2, grid.height() + 2);
        // A place in the footprint stands for itself, one outside for the first footprint
        // cell around it.
        let index = |q: Position| grid.index(q).filter(|_| footprint.contains(q));
        let stands_for = (0..height)
            .flat_map(|dy| (0..width).map(move |dx| (origin.0 + dx, origin.1 + dy)))
            .map(|p| {
                index(p)
                    .or_else(|| block_around(p).find_map(index))
                    .map_or(NONE, |i| i as u32)
            })
            .collect();
        let mut fields = vec![[0; LANDMARKS]; grid.len()];
        if let Some(&first) = footprint.positions().first() {
            let mut nearest = field(footprint, first);
            for k in 0..LANDMARKS {
                // Farthest reachable cell from the landmarks so far (ties to the lower index).
                let Some(l) = (0..grid.len())
                    .filter(|&i| nearest[i] != u32::MAX)
                    .max_by_key(|&i| (nearest[i], Reverse(i)))
                else {
                    break;
                };
                let f = field(footprint, grid.position(l));
                for ((cell, near), &t) in fields.iter_mut().zip(&mut nearest).zip(&f) {
                    // Unreachable cells (none on a valid map) get no bound.
                    cell[k] = u16::try_from(t).unwrap_or(0);
                    *near = (*near).min(t);
                }
            }
        }
        Ground {
            origin,
            width,
            height,
            stands_for,
            fields,
        }
    }

    /// Estimated ground time from `a` to `b`: at least their octile distance and at least
    /// every landmark bound. A place outside the footprint (a clipped row's anchor) stands
    /// for the first cell of the footprint around it.
    pub fn between(&self, a: Position, b: Position) -> u64 {
        let straight = octile(a, b);
        let (Some(i), Some(j)) = (self.cell(a), self.cell(b)) else {
            return straight;
        };
        let (fa, fb) = (&self.fields[i], &self.fields[j]);
        let bound = fa
            .iter()
            .zip(fb)
            .map(|(&x, &y)| x.abs_diff(y))
            .max()
            .unwrap_or(0);
        straight.max(u64::from(bound))
    }

    fn cell(&self, (x, y): Position) -> Option<usize> {
        let (dx, dy) = (x - self.origin.0, y - self.origin.1);
        if dx < 0 || dy < 0 || dx >= self.width || dy >= self.height {
            return None;
        }
        let i = self.stands_for[(dy * self.width + dx) as usize];
        (i != NONE).then_some(i as usize)
    }
}

/// Ground time from `from` to every cell by grid index (`u32::MAX`: unreachable), from the
/// ground-only [`DistanceField`] at Low.
fn field(footprint: &Footprint, from: Position) -> Vec<u32> {
    let grid = footprint.grid();
    let distances = DistanceField::new(footprint, DronePosition::low(from), false);
    (0..grid.len())
        .map(|i| {
            distances
                .time_to(DronePosition::low(grid.position(i)))
                .map_or(u32::MAX, |t| u32::try_from(t).unwrap_or(u32::MAX))
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::formats::env_file::parse;

    #[test]
    fn a_notch_in_the_border_is_walked_around() {
        // A U: the two arms' tips are 2 cells apart across the notch, 6 rows down and up.
        let env = parse("LLLLL\nL   L\nL   L\nL   L\nL   L\n").unwrap();
        let ground = Ground::new(env.footprint());
        assert_eq!(octile((0, 4), (4, 4)), 40);
        // Down one arm, across and up the other: 4 + 4 straight moves, two of them
        // diagonal at the corners, at least 96 steps.
        assert!(
            ground.between((0, 4), (4, 4)) >= 96,
            "{}",
            ground.between((0, 4), (4, 4))
        );
        // Along the open top the octile distance stands.
        assert_eq!(ground.between((0, 0), (4, 0)), 40);
    }
}
