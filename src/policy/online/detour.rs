//! Close cells covered on the spot where the tour at the end would detour for them: a drone
//! about to scan its next row High covers a Classified cell beside it when the cell's share
//! of a tour (what inserting it between its two nearest Classified cells costs) is more than
//! covering it now costs (Descend, the detour at Low, Ascend). Unlike [`super::isolated`]
//! this looks at single cells and needs no density gate: on the scattered maps (about 20 %
//! Close) most cells have tour neighbours within a step or two, and the few that have none
//! are the ones the tour would fetch by a long detour.
//!
//! What is not seen yet may still hold Close cells that would put the cell on the tour's
//! way, so each Unseen cell around it takes [`UNSEEN_CHARGE`] off its share: in effect a
//! cell qualifies once the cells around it are seen, which on diagonal lanes happens while
//! the drone walks the next track back beside it, still within [`REACH`].
//!
//! Charging nothing per Unseen cell covered mostly cells the next track's Close cells would
//! have joined. Cells beside another drone's cells count as tour neighbours too: the team's
//! tours pass them anyway, and their tails can be taken over.

use crate::planning::octile;
use crate::world::{Altitude, DronePosition, EnvironmentInfo, PatchInfo, Position};

/// Chebyshev distance from the drone within which cells are considered.
const REACH: i32 = 2;

/// Chebyshev distance from a cell within which its tour neighbours are looked for.
const LOOK: i32 = 6;

/// Chebyshev distance from a cell within which Unseen cells are charged.
const UNSEEN_REACH: i32 = 2;

/// Steps taken off a cell's share of the tour for each Unseen cell within [`UNSEEN_REACH`].
const UNSEEN_CHARGE: i64 = 10;

/// Descend and Ascend for a High drone; nothing for a Low one (that has just covered a cell
/// here), which owes its Ascend anyway.
const ALTITUDE_CHANGE: [i64; 2] = [20, 0];

/// The Classified cell within [`REACH`] of a drone at `at`, bound next for `next`, that
/// gains most by being covered now: its share of a tour less its Unseen charge, over the
/// altitude changes and the detour `at` → cell → `next`; `None` when none gains. Ties to
/// the first found (lower x, then lower y).
pub(super) fn detour_cell(
    info: &EnvironmentInfo,
    at: DronePosition,
    next: Position,
) -> Option<Position> {
    let classified = |p: Position| matches!(info.get(p), Some(PatchInfo::Classified(_)));
    let base = ALTITUDE_CHANGE[usize::from(at.altitude == Altitude::Low)];
    let at = at.ground;
    // A cell with no neighbour within LOOK: as if its nearest were just beyond, both ways.
    let far = 2 * octile((0, 0), (LOOK + 1, 0)) as i64;
    let mut best: Option<(i64, Position)> = None;
    for dx in -REACH..=REACH {
        for dy in -REACH..=REACH {
            let c = (at.0 + dx, at.1 + dy);
            if !classified(c) {
                continue;
            }
            let mut neighbours: Vec<(u64, Position)> = Vec::new();
            let mut unseen = 0;
            for ex in -LOOK..=LOOK {
                for ey in -LOOK..=LOOK {
                    let q = (c.0 + ex, c.1 + ey);
                    if q == c {
                        continue;
                    }
                    if classified(q) {
                        neighbours.push((octile(c, q), q));
                    } else if ex.abs() <= UNSEEN_REACH
                        && ey.abs() <= UNSEEN_REACH
                        && info.get(q) == Some(PatchInfo::Unseen)
                    {
                        unseen += 1;
                    }
                }
            }
            neighbours.sort_unstable();
            let share = match neighbours.as_slice() {
                [] => far,
                [(d, _)] => (2 * *d as i64).min(far),
                [(da, a), (db, b), ..] => (da + db) as i64 - octile(*a, *b) as i64,
            };
            let detour = octile(at, c) + octile(c, next);
            let cost = base + detour as i64 - octile(at, next) as i64;
            let gain = share - UNSEEN_CHARGE * unseen - cost;
            if gain > 0 && best.is_none_or(|(g, _)| gain > g) {
                best = Some((gain, c));
            }
        }
    }
    best.map(|(_, c)| c)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::formats::env_file::parse;

    #[test]
    fn a_far_cell_is_covered_on_the_spot_and_one_beside_others_is_not() {
        // Seen from High along y = 2: a lone Close cell at x = 2, and at x = 20 one with two
        // Close neighbours (x = 21, 22) the tour passes anyway.
        let blank = "LLLLLLLLLLLLLLLLLLLLLLLLLLLLLL";
        let row = "LLHLLLLLLLLLLLLLLLLLHHHLLLLLLL";
        let env = parse(&[blank, blank, row, blank, blank].join("\n")).unwrap();
        let mut info = EnvironmentInfo::unseen(env.shared_footprint());
        for x in 1..=28 {
            for y in 1..=3 {
                info.observe(&env, DronePosition::high((x, y)));
            }
        }
        let at = DronePosition::high((2, 2));
        assert_eq!(detour_cell(&info, at, (6, 2)), Some((2, 2)));
        let at = DronePosition::high((20, 2));
        assert_eq!(detour_cell(&info, at, (24, 2)), None);
    }
}
