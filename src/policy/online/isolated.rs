//! Close clusters covered on the spot: a drone scanning High on a sparse map that passes a
//! cluster of Close cells with no other Close cell known around it descends, covers it and
//! climbs back, instead of leaving it to the tour at the end, whose detour to a lone cluster
//! costs more than the Descend and Ascend.

use crate::planning::octile;
use crate::world::{EnvironmentInfo, PatchInfo, Position};

/// Chebyshev distance from the drone within which a cluster's cells are looked for.
const NEAR: i32 = 3;

/// Chebyshev distance from a cluster within which no other Classified cell may lie.
const ISOLATION: i32 = 4;

/// The cell nearest `at` of an isolated cluster: 8-connected Classified cells, one of them
/// at most [`NEAR`] from `at`, with no other Classified cell within [`ISOLATION`] of any of
/// them; ties to the lower position. Unseen cells do not count against isolation: waiting
/// until the cluster's surroundings are seen (the next lane) made the clustered nominal maps
/// slower (3 drones 2430 -> 2497 mean coverage time), the drone being further away by then.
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
            let mut cluster = vec![c];
            let mut i = 0;
            while let Some(&p) = cluster.get(i) {
                i += 1;
                for (ex, ey) in around(1) {
                    let q = (p.0 + ex, p.1 + ey);
                    if classified(q) && !cluster.contains(&q) {
                        cluster.push(q);
                    }
                }
            }
            done.extend_from_slice(&cluster);
            let alone = cluster.iter().all(|&p| {
                around(ISOLATION).all(|(ex, ey)| {
                    let q = (p.0 + ex, p.1 + ey);
                    !classified(q) || cluster.contains(&q)
                })
            });
            if alone {
                for &p in &cluster {
                    let d = (octile(at, p), p);
                    if best.is_none_or(|b| d < b) {
                        best = Some(d);
                    }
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
    fn a_lone_cluster_is_covered_on_the_spot_and_a_crowded_one_is_not() {
        // Seen from High over (2, 2) and (12, 2): a pair of Close cells alone, and one with
        // another Close cell three cells away.
        let text = "\
LLLLLLLLLLLLLLLL
LLLLLLLLLLLLLLLL
LHHLLLLLLLLHLLHL
LLLLLLLLLLLLLLLL
LLLLLLLLLLLLLLLL
";
        let env = parse(text).unwrap();
        let mut info = EnvironmentInfo::unseen(env.shared_footprint());
        for x in 1..=14 {
            info.observe(&env, DronePosition::high((x, 2)));
        }
        assert_eq!(isolated_cell(&info, (3, 2)), Some((2, 2)));
        assert_eq!(isolated_cell(&info, (12, 2)), None);
    }
}
