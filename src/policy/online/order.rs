//! The order a drone walks its rows in: the runs of neighbouring rows kept whole, the runs
//! themselves ordered for short jumps between them, each walked from either end.
//!
//! The walk the territories are cut from is chained greedily (nearest next run), so a
//! piece can hold runs a greedy walk left behind; walking a piece in that order, the drones
//! of the dense nominal maps (3 drones) jumped 29408 steps between rows of their own pieces
//! besides the flights to them.
//!
//! Distances are the ground travel estimates `d` of [`super::ground`] (a notch in the
//! border can put rows whose anchors look near far apart by the ways a drone can fly).

use std::collections::VecDeque;

use crate::world::Position;

use super::territory::Row;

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
    let ends = |run: &[usize]| (rows[run[0]].anchor(), rows[run[run.len() - 1]].anchor());
    // Nearest end first.
    let mut ordered: Vec<Vec<usize>> = Vec::with_capacity(runs.len());
    let mut here = from;
    let mut left: Vec<Option<Vec<usize>>> = runs.iter().cloned().map(Some).collect();
    while let Some((k, reverse)) = left
        .iter()
        .enumerate()
        .filter_map(|(k, run)| run.as_ref().map(|run| (k, ends(run))))
        .flat_map(|(k, (head, tail))| [(d(here, head), k, false), (d(here, tail), k, true)])
        .min()
        .map(|(_, k, reverse)| (k, reverse))
    {
        let Some(mut run) = left[k].take() else {
            break;
        };
        if reverse {
            run.reverse();
        }
        here = ends(&run).1;
        ordered.push(run);
    }
    improve(&mut ordered, from, &ends, d);
    // The order given, improved the same way, when it comes out shorter: a greedy chain
    // can be worse than the one the territories were cut from.
    let mut given = runs;
    improve(&mut given, from, &ends, d);
    if jumps(&given, from, &ends, d) <= jumps(&ordered, from, &ends, d) {
        ordered = given;
    }
    ordered.into_iter().flatten().collect()
}

/// The jumps of walking `runs` in order from `from`.
fn jumps(
    runs: &[Vec<usize>],
    from: Position,
    ends: &impl Fn(&[usize]) -> (Position, Position),
    d: &impl Fn(Position, Position) -> u64,
) -> u64 {
    let mut here = from;
    let mut sum = 0;
    for run in runs {
        let (head, tail) = ends(run);
        sum += d(here, head);
        here = tail;
    }
    sum
}

/// Moves single runs, either way round, to the place that shortens the walk most, until a
/// pass finds nothing or after [`PASSES`] passes. Each move is priced by the jumps it
/// removes and adds, so a pass costs a product of the number of runs with itself.
fn improve(
    runs: &mut Vec<Vec<usize>>,
    from: Position,
    ends: &impl Fn(&[usize]) -> (Position, Position),
    d: &impl Fn(Position, Position) -> u64,
) {
    // The jump from `a` (a run's tail or the drone) to `b` (a run's head), none past the end.
    // Signed: taking a run out can lengthen the walk (its ends may bridge a gap).
    let jump = |a: Position, b: Option<Position>| b.map_or(0, |b| d(a, b) as i64);
    for _ in 0..PASSES {
        let mut better = false;
        let mut i = 0;
        while i < runs.len() {
            let tail_before = |runs: &[Vec<usize>], k: usize| {
                if k == 0 { from } else { ends(&runs[k - 1]).1 }
            };
            let head_at = |runs: &[Vec<usize>], k: usize| runs.get(k).map(|r| ends(r).0);
            let (head, tail) = ends(&runs[i]);
            let (p, q) = (tail_before(runs, i), head_at(runs, i + 1));
            let saving = jump(p, Some(head)) + jump(tail, q) - jump(p, q);
            let run = runs.remove(i);
            // The cheapest place and way round, in the walk without the run.
            let mut pick: Option<(i64, usize, bool)> = None;
            for j in 0..=runs.len() {
                let (a, b) = (tail_before(runs, j), head_at(runs, j));
                for (flip, (h, t)) in [(false, (head, tail)), (true, (tail, head))] {
                    let cost = jump(a, Some(h)) + jump(t, b) - jump(a, b);
                    if pick.is_none_or(|(c, _, _)| cost < c) {
                        pick = Some((cost, j, flip));
                    }
                }
            }
            match pick {
                Some((cost, j, flip)) if cost < saving => {
                    let mut run = run;
                    if flip {
                        run.reverse();
                    }
                    runs.insert(j, run);
                    better = true;
                }
                _ => runs.insert(i, run),
            }
            i += 1;
        }
        if !better {
            break;
        }
    }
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
