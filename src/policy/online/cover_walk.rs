//! The shortest High walk that sees a few given cells: A* over (position, cells seen so far)
//! (<https://en.wikipedia.org/wiki/A*_search_algorithm>), a small instance of the covering
//! walk problem (every target within one cell of some position on the walk).
//!
//! A drone that visits its rows' sights one by one steps aside for a clipped row and back,
//! and crosses the five diagonals between two diagonal lanes without looking at what it
//! passes; planning the walk over the cells of its next few rows at once sees them from
//! wherever they are cheapest to see (the figures are in the module docs of `online`).

use std::cmp::Reverse;
use std::collections::BinaryHeap;

use rustc_hash::FxHashMap;

use crate::planning::octile;
use crate::world::{Footprint, Position};

/// How many targets a walk may be asked to see (the bits of a mask).
pub(super) const MAX_TARGETS: usize = 32;

/// How far (in cells) beyond the targets and the drone a walk may stray.
const MARGIN: i32 = 2;

/// The positions, after each move, of the shortest walk at High from `at` over the footprint
/// after which every one of `targets` has been within one cell of the drone, then on to
/// `end` (counted by octile distance, not walked); empty when `at` already sees them all.
/// The walk keeps within [`MARGIN`] cells of the box around `at` and the targets. `None`
/// when there are more than [`MAX_TARGETS`] targets, when some cannot be seen, or when
/// `budget` expansions do not find the walk. Ties go to the walk found first (moves in the
/// order of [`NEIGHBOR_OFFSETS`]).
pub(super) fn covering_walk(
    footprint: &Footprint,
    at: Position,
    targets: &[Position],
    end: Option<Position>,
    budget: usize,
) -> Option<Vec<Position>> {
    if targets.len() > MAX_TARGETS {
        return None;
    }
    let (mut x0, mut y0, mut x1, mut y1) = (at.0, at.1, at.0, at.1);
    for &(x, y) in targets {
        (x0, y0, x1, y1) = (x0.min(x), y0.min(y), x1.max(x), y1.max(y));
    }
    let (x0, y0) = (x0 - MARGIN, y0 - MARGIN);
    let (w, h) = (x1 + MARGIN - x0 + 1, y1 + MARGIN - y0 + 1);
    let n = (w * h) as usize;
    let local = |(x, y): Position| -> Option<usize> {
        let (dx, dy) = (x - x0, y - y0);
        (dx >= 0 && dy >= 0 && dx < w && dy < h && footprint.contains((x, y)))
            .then_some((dy * w + dx) as usize)
    };
    let place = |i: usize| -> Position { (x0 + i as i32 % w, y0 + i as i32 / w) };
    let end_cost = |p: Position| end.map_or(0, |e| octile(p, e));
    // What each place sees of the targets.
    let mut sees = vec![0u32; n];
    for (t, &(tx, ty)) in targets.iter().enumerate() {
        let mut seen = false;
        for s in (-1..=1)
            .flat_map(|dy| (-1..=1).map(move |dx| (tx + dx, ty + dy)))
            .filter_map(local)
        {
            sees[s] |= 1 << t;
            seen = true;
        }
        if !seen {
            return None;
        }
    }
    // From a place that sees a target, the end is at most one diagonal step nearer than
    // from the target itself.
    let on_from: Vec<u64> = targets
        .iter()
        .map(|&t| end_cost(t).saturating_sub(14))
        .collect();
    let full: u32 = if targets.len() == 32 {
        u32::MAX
    } else {
        (1 << targets.len()) - 1
    };
    // A lower bound on the rest: the farthest target still unseen, to the nearest place
    // that could see it, and on to the end from there.
    let estimate = |i: usize, mask: u32| -> u64 {
        let p = place(i);
        if mask == full {
            return end_cost(p);
        }
        let mut rest = full & !mask;
        let mut worst = 0;
        while rest != 0 {
            let t = rest.trailing_zeros() as usize;
            rest &= rest - 1;
            let (dx, dy) = (
                ((p.0 - targets[t].0).abs() - 1).max(0),
                ((p.1 - targets[t].1).abs() - 1).max(0),
            );
            worst = worst.max(octile((0, 0), (dx, dy)) + on_from[t]);
        }
        worst
    };
    let start = local(at)?;
    let start_mask = sees[start];
    // Nodes of the search tree: place, mask, parent.
    let mut nodes: Vec<(usize, u32, usize)> = vec![(start, start_mask, usize::MAX)];
    let mut best: FxHashMap<(usize, u32), u64> = FxHashMap::default();
    best.insert((start, start_mask), 0);
    // Least estimate first, then the deepest (most walked), then the first pushed.
    let mut open = BinaryHeap::new();
    open.push((Reverse(estimate(start, start_mask)), 0u64, Reverse(0usize)));
    let mut expansions = 0;
    while let Some((Reverse(_), g, Reverse(k))) = open.pop() {
        let (i, mask, _) = nodes[k];
        if best.get(&(i, mask)).is_some_and(|&b| b < g) {
            continue;
        }
        if mask == full {
            let mut walk = Vec::new();
            let mut k = k;
            while nodes[k].2 != usize::MAX {
                walk.push(place(nodes[k].0));
                k = nodes[k].2;
            }
            walk.reverse();
            return Some(walk);
        }
        expansions += 1;
        if expansions > budget {
            return None;
        }
        let p = place(i);
        for (dx, dy) in NEIGHBOR_OFFSETS {
            let q = (p.0 + dx, p.1 + dy);
            let Some(j) = local(q) else {
                continue;
            };
            let g2 = g + octile(p, q);
            let m2 = mask | sees[j];
            if best.get(&(j, m2)).is_some_and(|&b| b <= g2) {
                continue;
            }
            best.insert((j, m2), g2);
            nodes.push((j, m2, k));
            open.push((Reverse(g2 + estimate(j, m2)), g2, Reverse(nodes.len() - 1)));
        }
    }
    None
}

/// The eight moves, diagonal ones first (a diagonal step sees the most new cells).
const NEIGHBOR_OFFSETS: [(i32, i32); 8] = [
    (1, 1),
    (1, -1),
    (-1, 1),
    (-1, -1),
    (0, 1),
    (1, 0),
    (0, -1),
    (-1, 0),
];

#[cfg(test)]
mod tests {
    use super::*;
    use crate::formats::env_file::parse;

    #[test]
    fn a_row_ahead_is_seen_by_one_diagonal_step() {
        let env = parse(&"LLLLLLL\n".repeat(7)).unwrap();
        // The L a step from (2, 2) to (3, 3) newly sees.
        let row = [(2, 4), (3, 4), (4, 4), (4, 3), (4, 2)];
        let walk = covering_walk(env.footprint(), (2, 2), &row, None, 1000);
        assert_eq!(walk, Some(vec![(3, 3)]));
        // Already seen from where the drone is: no move.
        let walk = covering_walk(env.footprint(), (2, 2), &[(1, 1), (3, 3)], None, 1000);
        assert_eq!(walk, Some(vec![]));
    }

    #[test]
    fn cells_on_both_sides_are_seen_on_the_way_to_the_end() {
        let env = parse(&"LLLLLLLLLL\n".repeat(5)).unwrap();
        // (0, 0) and (8, 4): one diagonal step to (1, 1) sees the first, then (8, 3) the
        // second, 14 + 78 steps, and the end at (9, 2) is one diagonal step on.
        let walk = covering_walk(
            env.footprint(),
            (0, 2),
            &[(0, 0), (8, 4)],
            Some((9, 2)),
            10_000,
        )
        .unwrap();
        let cost: u64 = std::iter::once((0, 2))
            .chain(walk.iter().copied())
            .collect::<Vec<_>>()
            .windows(2)
            .map(|w| octile(w[0], w[1]))
            .sum();
        let last = *walk.last().unwrap();
        assert_eq!(cost + octile(last, (9, 2)), 106);
        assert!(walk.iter().any(|&p| octile(p, (0, 0)) <= 14));
        assert!(walk.iter().any(|&p| octile(p, (8, 4)) <= 14));
    }

    #[test]
    fn a_walk_goes_round_a_notch() {
        // A U: the target at the top of the right arm is reached down, across and up.
        let env = parse("LLL LLL\nLLL LLL\nLLLLLLL\n").unwrap();
        let walk = covering_walk(env.footprint(), (0, 0), &[(6, 0)], None, 1000).unwrap();
        assert!(walk.iter().all(|&p| env.footprint().contains(p)));
        assert_eq!(walk.last().map(|&p| octile(p, (6, 0)) <= 14), Some(true));
        assert_eq!(walk.len(), 5);
    }

    #[test]
    fn too_many_targets_or_too_small_a_budget_give_none() {
        let env = parse(&"LLLLLLLLLL\n".repeat(10)).unwrap();
        let all: Vec<Position> = env.footprint().positions().to_vec();
        assert_eq!(
            covering_walk(env.footprint(), (0, 0), &all, None, 1000),
            None
        );
        let corners = [(0, 9), (9, 9), (9, 0)];
        assert_eq!(
            covering_walk(env.footprint(), (0, 0), &corners, None, 1),
            None
        );
        assert!(covering_walk(env.footprint(), (0, 0), &corners, None, 100_000).is_some());
    }
}
