//! Close clusters covered on the spot: a drone scanning High on a sparse map that passes a
//! cluster of Close cells with no other Close cell known around it descends, covers it and
//! climbs back, instead of leaving it to the tour at the end, whose detour to a lone cluster
//! costs more than the Descend and Ascend.

use crate::planning::octile;
use crate::world::{EnvironmentInfo, PatchInfo, Position};

/// Chebyshev distance from the drone within which a group's cells are looked for.
const NEAR: i32 = 2;

/// Chebyshev distance within which Classified cells join one group: every other Classified
/// cell is further than this from the group.
const ISOLATION: i32 = 4;

/// The most cells a group covered on the spot may hold.
const MAX_GROUP: usize = 6;

/// The cell nearest `at` of an isolated group: Classified cells chained at most
/// [`ISOLATION`] apart (so no other Classified cell lies within [`ISOLATION`] of any of
/// them), one of them at most [`NEAR`] from `at`, at most [`MAX_GROUP`] of them; ties to the
/// lower position. Each call looks afresh from where the drone is, so a drone that has
/// covered part of a group and sees no more of it within [`NEAR`] leaves the rest to the tour.
///
///
/// Waiting until the group's surroundings are seen would find the drone further away by
/// then. The reach is small because a diagonal lane's view band is five diagonals wide, so a
/// group further from the drone often reaches into the next track, still unseen.
pub(super) fn isolated_cell(info: &EnvironmentInfo, at: Position) -> Option<Position> {
    let classified = |p: Position| matches!(info.get(p), Some(PatchInfo::Classified(_)));
    let mut done: Vec<Position> = Vec::new();
    let mut best: Option<(u64, Position)> = None;
    for dx in -NEAR..=NEAR {
        for dy in -NEAR..=NEAR {
            let c = (at.0 + dx, at.1 + dy);
            if !classified(c) || done.contains(&c) {
                continue;
            }
            // The group of `c`, looked at no further than one cell past the cap.
            let mut group = vec![c];
            let mut i = 0;
            while let Some(&p) = group.get(i) {
                i += 1;
                for (ex, ey) in around(ISOLATION) {
                    let q = (p.0 + ex, p.1 + ey);
                    if group.len() <= MAX_GROUP && classified(q) && !group.contains(&q) {
                        group.push(q);
                    }
                }
            }
            done.extend_from_slice(&group);
            if group.len() > MAX_GROUP {
                continue;
            }
            for &p in &group {
                let d = (octile(at, p), p);
                if best.is_none_or(|b| d < b) {
                    best = Some(d);
                }
            }
        }
    }
    best.map(|(_, p)| p)
}

/// The offsets within Chebyshev distance `r`, but (0, 0).
fn around(r: i32) -> impl Iterator<Item = (i32, i32)> {
    (-r..=r)
        .flat_map(move |x| (-r..=r).map(move |y| (x, y)))
        .filter(|&o| o != (0, 0))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::formats::env_file::parse;
    use crate::world::DronePosition;

    #[test]
    fn a_lone_pair_is_covered_on_the_spot_and_a_chain_past_the_cap_is_not() {
        // Seen from High along y = 2: a pair of Close cells, then, 9 cells further, a row of
        // Close cells 3 apart, more than a group may hold.
        let blank = "LLLLLLLLLLLLLLLLLLLLLLLLLLLLLLLLLLLLLLLLLLLLLLLLLLLLLLLL";
        let row = "LHHLLLLLLLLHLLHLLHLLHLLHLLHLLHLLHLLHLLHLLHLLHLLHLLHLLHLL";
        let env = parse(&[blank, blank, row, blank, blank].join("\n")).unwrap();
        let mut info = EnvironmentInfo::unseen(env.shared_footprint());
        for x in 1..=54 {
            info.observe(&env, DronePosition::high((x, 2)));
        }
        assert_eq!(isolated_cell(&info, (3, 2)), Some((2, 2)));
        assert_eq!(isolated_cell(&info, (12, 2)), None);
    }
}
