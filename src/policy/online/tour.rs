//! Short tours over cells: nearest neighbour, then 2-opt
//! (<https://en.wikipedia.org/wiki/2-opt>), with the octile distance as the travel time.

use crate::world::Position;

/// Least time between two cells on an open grid: 10 per cardinal and 14 per diagonal move.
/// Exact when nothing is in the way, a lower bound otherwise.
pub(super) fn octile(a: Position, b: Position) -> u64 {
    let dx = u64::from((a.0 - b.0).unsigned_abs());
    let dy = u64::from((a.1 - b.1).unsigned_abs());
    10 * dx.max(dy) + 4 * dx.min(dy)
}

/// Tours longer than this skip 2-opt: it is quadratic per pass, and nearest neighbour alone
/// is within a few tens of percent on such clouds of cells.
const TWO_OPT_LIMIT: usize = 1500;

/// Orders `cells` into a short open path starting from `from`.
pub(super) fn short_tour(from: Position, mut cells: Vec<Position>) -> Vec<Position> {
    // Nearest neighbour; ties go to the earlier cell, so the result is deterministic.
    let mut order = Vec::with_capacity(cells.len());
    let mut here = from;
    while !cells.is_empty() {
        let (k, _) = cells
            .iter()
            .enumerate()
            .min_by_key(|&(_, &c)| octile(here, c))
            .expect("not empty");
        here = cells.swap_remove(k);
        order.push(here);
    }
    if order.len() <= TWO_OPT_LIMIT {
        two_opt(from, &mut order);
    }
    order
}

/// Reverses segments while that shortens the open path `from → path[0] → … → path[n-1]`.
fn two_opt(from: Position, path: &mut [Position]) {
    let n = path.len();
    let at = |path: &[Position], i: usize| if i == 0 { from } else { path[i - 1] };
    let mut improved = true;
    let mut passes = 0;
    while improved && passes < 20 {
        improved = false;
        passes += 1;
        // Reversing path[i..=j] replaces edges (i-1, i) and (j, j+1) by (i-1, j) and (i, j+1).
        for i in 0..n {
            let a = at(path, i);
            for j in i + 1..n {
                let (b, c) = (path[i], path[j]);
                let old_tail = if j + 1 < n { octile(c, path[j + 1]) } else { 0 };
                let new_tail = if j + 1 < n { octile(b, path[j + 1]) } else { 0 };
                if octile(a, c) + new_tail < octile(a, b) + old_tail {
                    path[i..=j].reverse();
                    improved = true;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn octile_counts_diagonals_at_fourteen() {
        assert_eq!(octile((0, 0), (3, 1)), 34);
    }

    #[test]
    fn a_line_of_cells_is_walked_in_order() {
        let tour = short_tour((0, 0), vec![(3, 0), (1, 0), (5, 0), (2, 0), (4, 0)]);
        assert_eq!(tour, vec![(1, 0), (2, 0), (3, 0), (4, 0), (5, 0)]);
    }
}
