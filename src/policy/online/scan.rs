//! The High scan of a drone's rows: where a High drone flies next to see the Unseen cells of
//! the row it is on.
//!
//! A whole diagonal row in front of the drone (five Unseen cells, its centre a move away) is
//! seen from its sight ([`high_goal`]). Elsewhere (a row clipped by the border or partly
//! seen, a lane's turn, a cardinal lane) the drone plans the shortest walk that sees every
//! Unseen cell of the row and of its next few rows ([`cover_walk`]), counting the way on to
//! the first row after them, and flies the first half of it before planning again: planned
//! afresh after every move the walk changed its mind and drones went back and forth, and
//! flown to its end it went stale as the others saw cells.

use crate::planning::{chebyshev, octile};
use crate::world::{Altitude, DronePosition, EnvironmentInfo, PatchInfo, Position};

use super::cover_walk;
use super::rows::Row;

/// How many of its next rows a High drone's choice of sight looks through ([`high_goal`]).
pub(super) const LOOK_AHEAD: usize = 8;

/// Rows further apart than this end the stretch of rows a High drone plans its walk over:
/// beyond it the walk's search is cut short more often than it helps.
const SCAN_GAP: u64 = 80;

/// At most this many rows in the stretch a High drone plans its walk over.
const SCAN_ROWS: usize = 6;

/// Expansions of a walk's search before the drone falls back on its row's sight (far more
/// than a plan usually takes on the nominal maps).
const SCAN_BUDGET: usize = 3000;

/// A drone whose targets all lie further than this (in steps) flies to its row's sight;
/// the walk's search would cover the whole way there.
const SCAN_REACH: u64 = 60;

/// A High position that sees every Unseen cell of `row` ([`Row::sight`]), chosen with the
/// way on through `ahead` (the drone's next rows) counted: a row clipped by the border or
/// partly seen can often be seen from a position on the way to the next one, or from one
/// that sees the next rows too.
pub(super) fn high_goal(
    row: &Row,
    at: DronePosition,
    ahead: &[&Row],
    info: &EnvironmentInfo,
) -> Option<DronePosition> {
    row.sight(info.footprint(), at.ground, ahead, |q| {
        info.get(q) == Some(PatchInfo::Unseen)
    })
    .map(DronePosition::high)
}

/// A High walk planned over a drone's next rows, followed move by move ([`scan_goal`]).
#[derive(Clone, Debug, Default)]
pub(super) struct ScanWalk {
    /// Positions still to fly to, last first.
    moves: Vec<Position>,
    /// The cells it was planned to see.
    targets: Vec<Position>,
}

/// The next High position of a drone scanning `row`, its next rows being `ahead` (see the
/// module documentation). At Low, far from its rows, or where the search gives up, it flies
/// to the row's sight. `None` when the row has nothing left to see.
pub(super) fn scan_goal(
    row: &Row,
    at: DronePosition,
    ahead: &[&Row],
    info: &EnvironmentInfo,
    walk: &mut ScanWalk,
) -> Option<DronePosition> {
    let unseen = |q: Position| info.get(q) == Some(PatchInfo::Unseen);
    let mut targets: Vec<Position> = row.cells.iter().copied().filter(|&q| unseen(q)).collect();
    if targets.is_empty() {
        return None;
    }
    if at.altitude != Altitude::High {
        walk.moves.clear();
        return high_goal(row, at, ahead, info);
    }
    // The walk planned goes on while the drone is on it and it is still to see this row.
    if let Some(&next) = walk.moves.last()
        && chebyshev(at.ground, next) == 1
        && targets.iter().all(|q| walk.targets.contains(q))
    {
        walk.moves.pop();
        return Some(DronePosition::high(next));
    }
    walk.moves.clear();
    // A whole diagonal row in front: the step onto its centre sees its five cells.
    let diagonal = row.along.0 != 0 && row.along.1 != 0;
    if diagonal && targets.len() == 5 && chebyshev(at.ground, row.centre) <= 1 {
        return high_goal(row, at, ahead, info);
    }
    let mut last = row.anchor();
    let mut end = None;
    for (n, next) in ahead.iter().enumerate() {
        let cells: Vec<Position> = next.cells.iter().copied().filter(|&q| unseen(q)).collect();
        if cells.is_empty() {
            continue;
        }
        if n + 1 >= SCAN_ROWS
            || octile(last, next.anchor()) > SCAN_GAP
            || targets.len() + cells.len() > cover_walk::MAX_TARGETS
        {
            end = Some(next.anchor());
            break;
        }
        last = next.anchor();
        targets.extend(cells);
    }
    if targets.iter().all(|&q| octile(at.ground, q) > SCAN_REACH) {
        return high_goal(row, at, ahead, info);
    }
    match cover_walk::covering_walk(info.footprint(), at.ground, &targets, end, SCAN_BUDGET) {
        Some(mut moves) if !moves.is_empty() => {
            let first = moves.remove(0);
            // The second half is planned again from where the first ends, with the rows
            // after the stretch in view.
            moves.truncate(moves.len().div_ceil(2));
            moves.reverse();
            *walk = ScanWalk { moves, targets };
            Some(DronePosition::high(first))
        }
        _ => high_goal(row, at, ahead, info),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::formats::env_file::parse;

    /// The column of a 3-tall strip at `x`: a row of an East–West lane.
    fn column(x: i32) -> Row {
        Row {
            cells: vec![(x, 0), (x, 1), (x, 2)],
            centre: (x, 1),
            along: (1, 0),
        }
    }

    #[test]
    fn a_high_drone_flies_the_first_half_of_its_walk_then_plans_again() {
        let env = parse(&"LLLLLLLLLL\n".repeat(3)).unwrap();
        let mut info = EnvironmentInfo::unseen(env.shared_footprint());
        let at = DronePosition::high((0, 1));
        info.observe(&env, at);
        let rows: Vec<Row> = (2..10).map(column).collect();
        let ahead: Vec<&Row> = rows[1..].iter().collect();
        let mut walk = ScanWalk::default();
        // Six rows (x = 2..=7) are planned: six moves East, the last over x = 6, with the
        // way on to x = 8 counted. The first is flown now, the next three kept.
        let goal = scan_goal(&rows[0], at, &ahead, &info, &mut walk);
        assert_eq!(goal, Some(DronePosition::high((1, 1))));
        assert_eq!(walk.moves, vec![(4, 1), (3, 1), (2, 1)]);
        assert_eq!(walk.targets.len(), 18);
        // Over (1, 1) the row x = 2 is seen; the next row follows the walk.
        let at = DronePosition::high((1, 1));
        info.observe(&env, at);
        assert_eq!(scan_goal(&rows[0], at, &ahead, &info, &mut walk), None);
        let goal = scan_goal(&rows[1], at, &ahead[1..], &info, &mut walk);
        assert_eq!(goal, Some(DronePosition::high((2, 1))));
        assert_eq!(walk.moves, vec![(4, 1), (3, 1)]);
        // A drone that is not where the walk goes plans afresh (here at Low: the row's
        // own sight, and the walk is dropped).
        let low = DronePosition::low((1, 1));
        let goal = scan_goal(&rows[1], low, &ahead[1..], &info, &mut walk);
        assert_eq!(goal, high_goal(&rows[1], low, &ahead[1..], &info));
        assert!(walk.moves.is_empty());
    }

    #[test]
    fn a_whole_diagonal_row_in_front_is_seen_from_its_centre() {
        let env = parse(&"LLLLLLL\n".repeat(7)).unwrap();
        let mut info = EnvironmentInfo::unseen(env.shared_footprint());
        let at = DronePosition::high((2, 2));
        info.observe(&env, at);
        let row = Row {
            cells: vec![(2, 4), (3, 4), (4, 4), (4, 3), (4, 2)],
            centre: (3, 3),
            along: (1, 1),
        };
        let mut walk = ScanWalk::default();
        let goal = scan_goal(&row, at, &[], &info, &mut walk);
        assert_eq!(goal, Some(DronePosition::high((3, 3))));
        assert!(
            walk.moves.is_empty() && walk.targets.is_empty(),
            "no walk planned"
        );
    }
}
