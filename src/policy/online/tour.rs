//! Short tours over cells: nearest neighbour, then 2-opt
//! (<https://en.wikipedia.org/wiki/2-opt>) and Or-opt (moving runs of up to three cells),
//! with the octile distance as the travel time.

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
        for _ in 0..3 {
            two_opt(from, &mut order);
            if !or_opt(from, &mut order) {
                break;
            }
        }
    }
    order
}

/// Moves runs of 1 to 3 consecutive cells to the place (either way round) where they
/// shorten the open path most; true when anything moved.
fn or_opt(from: Position, path: &mut Vec<Position>) -> bool {
    let d = |a: Option<Position>, b: Option<Position>| match (a, b) {
        (Some(a), Some(b)) => octile(a, b) as i64,
        _ => 0,
    };
    let mut moved = false;
    for len in 1..=3usize {
        let mut i = 0;
        while i + len <= path.len() {
            let n = path.len();
            let get = |p: &Vec<Position>, k: isize| {
                if k < 0 {
                    Some(from)
                } else {
                    p.get(k as usize).copied()
                }
            };
            let (ii, jj) = (i as isize, (i + len) as isize);
            let (prev, first, last, next) =
                (get(path, ii - 1), path[i], path[i + len - 1], get(path, jj));
            let removed = d(prev, Some(first)) + d(Some(last), next) - d(prev, next);
            // Best insertion between a and b elsewhere (gap k: between path[k-1] and path[k]).
            let mut best: Option<(i64, usize, bool)> = None;
            for k in 0..=n {
                if k >= i && k <= i + len {
                    continue;
                }
                let a = get(path, k as isize - 1);
                let b = get(path, k as isize);
                let plain = d(a, Some(first)) + d(Some(last), b) - d(a, b);
                let flipped = d(a, Some(last)) + d(Some(first), b) - d(a, b);
                for (cost, flip) in [(plain, false), (flipped, true)] {
                    if cost < removed && best.is_none_or(|(c, _, _)| cost < c) {
                        best = Some((cost, k, flip));
                    }
                }
            }
            if let Some((_, k, flip)) = best {
                let mut run: Vec<Position> = path.drain(i..i + len).collect();
                if flip {
                    run.reverse();
                }
                let at = if k > i { k - len } else { k };
                path.splice(at..at, run);
                moved = true;
            } else {
                i += 1;
            }
        }
    }
    moved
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
    fn or_opt_moves_a_stray_cell_into_place() {
        let mut path = vec![(1, 0), (5, 0), (2, 0), (3, 0), (4, 0)];
        assert!(or_opt((0, 0), &mut path));
        assert_eq!(path, vec![(1, 0), (2, 0), (3, 0), (4, 0), (5, 0)]);
    }

    #[test]
    fn a_line_of_cells_is_walked_in_order() {
        let tour = short_tour((0, 0), vec![(3, 0), (1, 0), (5, 0), (2, 0), (4, 0)]);
        assert_eq!(tour, vec![(1, 0), (2, 0), (3, 0), (4, 0), (5, 0)]);
    }
}
