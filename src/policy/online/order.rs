//! The order a drone walks its rows in: the runs of neighbouring rows kept whole, the runs
//! themselves ordered for short jumps between them, each walked from either end.
//!
//! The walk the territories are cut from is chained greedily (nearest next run), so a
//! piece can hold runs a greedy walk left behind, and walking a piece in that order the
//! drones jump back and forth between rows of their own pieces.
//!
//! Distances are the ground travel estimates `d` of [`super::ground`] (a notch in the
//! border can put rows whose anchors look near far apart by the ways a drone can fly).

use std::collections::VecDeque;

use crate::planning::{chain_jumps, chain_nearest_end, or_opt_runs};
use crate::world::Position;

use super::rows::Row;

/// Rows further apart than this (a lane's turn is 30: three cells across) start a new run.
pub(super) const RUN_GAP: u64 = 30;

/// Passes of run moves (Or-opt over runs) at most; each pass that shortens nothing ends it.
const PASSES: usize = 8;

/// `ids` (rows of `rows`, in walking order) reordered for a drone at `from`, distances by
/// `d`: runs of rows at most [`RUN_GAP`] apart are kept in order, and the runs are chained
/// nearest-end first from `from` and then improved by moving single runs (either way round)
/// to wherever they shorten the jumps most; the given order, improved the same way, when
/// that is shorter.
pub(super) fn walk_order(
    rows: &[Row],
    ids: &[usize],
    from: Position,
    d: &impl Fn(Position, Position) -> u64,
) -> VecDeque<usize> {
    let mut runs: Vec<Vec<usize>> = Vec::new();
    for &r in ids {
        let near = runs
            .last()
            .and_then(|run| run.last())
            .is_some_and(|&p| d(rows[p].anchor(), rows[r].anchor()) <= RUN_GAP);
        match runs.last_mut() {
            Some(run) if near => run.push(r),
            _ => runs.push(vec![r]),
        }
    }
    let at = |&r: &usize| rows[r].anchor();
    let mut ordered = chain_nearest_end(runs.clone(), from, at, d);
    or_opt_runs(&mut ordered, from, at, d, PASSES);
    // The order given, improved the same way, when it comes out shorter: a greedy chain
    // can be worse than the one the territories were cut from.
    let mut given = runs;
    or_opt_runs(&mut given, from, at, d, PASSES);
    if chain_jumps(&given, from, at, d) <= chain_jumps(&ordered, from, at, d) {
        ordered = given;
    }
    ordered.into_iter().flatten().collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planning::octile;

    #[test]
    fn a_run_left_behind_is_walked_last_not_in_between() {
        // A lane y = 0..=4 at x = 1 with a lone row at (10, 0) chained into its middle.
        let rows: Vec<Row> = [(1, 0), (1, 1), (1, 2), (10, 0), (1, 3), (1, 4)]
            .into_iter()
            .map(Row::lone)
            .collect();
        let order = walk_order(&rows, &[0, 1, 2, 3, 4, 5], (1, 0), &octile);
        assert_eq!(order, [0, 1, 2, 4, 5, 3]);
        // From beside the lone row it comes first, and the lane is walked from its near end.
        let order = walk_order(&rows, &[0, 1, 2, 3, 4, 5], (10, 1), &octile);
        assert_eq!(order, [3, 0, 1, 2, 4, 5]);
    }
}
