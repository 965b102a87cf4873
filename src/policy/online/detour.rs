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
//! Measured on the nominal maps (3 drones, no dropout, mean coverage time; the scattered maps
//! in brackets, with the retuned lone groups of [`super::isolated`]: 3715.8 (4141.9)):
//! 3698.6 (4101.6). Charging nothing per Unseen cell, 3763.1 (4267.6): the cells covered
//! were mostly ones the next track's Close cells would have joined; charging 3, 6, 8, 12
//! or 20, 3710.1, 3706.2, 3700.9, 3699.9 and 3704.1 (with a 10-step margin on the cost for
//! the first four); counting Unseen cells within 1 or 3 instead of 2, 3714.7 and 3703.8; a
//! reach of 1, 3 or 4 instead of 2, 3701.1, 3702.3 and 3700.0; tour neighbours looked for
//! within 4 or 9 instead of 6, 3700.9 and 3701.3; demanding a margin of 5, 10 or 15 steps
//! over the cost, 3700.1, 3700.1 and 3700.2; pricing the detour as there and back from the
//! drone instead of by the way to the next row, 3700.6. Alone, with the lone groups as they
//! were, 3712.3 (4103.8). Counting as tour neighbours only cells no other drone holds (they
//! will not be on this drone's tour), 3738.4 (4198.1): a cell beside another drone's cells is
//! one the team's tours pass anyway, and their tails can be stolen.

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
/// here), which owes its Ascend anyway. (Pricing a Low drone's at 5, 10 or 20 steps: 3698.3,
/// 3698.6 and 3699.6 against 3698.3; a High drone's at 10 or 30: 3704.8 and 3700.4.)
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
