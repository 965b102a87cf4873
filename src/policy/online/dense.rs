//! Whether to hand the map over to one spanning-tree sweep at Low.
//!
//! Where nearly every cell is Close, scanning from High buys nothing: each cell needs its Low
//! visit anyway. The lanes' Low sweep then covers a cell per move like any other, but on the
//! ragged borders and thin arms of such maps its 3-cell rows leave pieces behind that cost
//! long jumps, where one shared spanning-tree loop ([`mstc`](crate::policy::mstc)) does not:
//! before this hand-over, `mstc` beat `online` on every dense nominal map.
//!
//! The judgement is made once, as soon as the team knows the detail of `sample` cells (those round
//! the start): a map whose sample is at least `percent` Close is swept by the tree, any other stays
//! with the lanes, which choose per region. Until then a Close start sweeps the tree, and so does a
//! Far one as soon as the cells known, a High view's worth at least, are `percent` Close
//! ([`looks_dense_so_far`]): waiting for the whole sample costs dense maps with a Far start,
//! since the lanes' drones reveal little at first and are elsewhere when
//! the tree begins, which is then planned from where they are (`mstc::low_sweep_from`). A map dense
//! round the start and sparse elsewhere is therefore swept Low throughout; the nominal maps are not
//! like that (their generators are uniform over the map), and `dense_percent=101` turns the
//! hand-over off.
//!
//! Sweeping the tree from every start until the test says otherwise, or starting it at a
//! lower share of Close cells, did not pay (`docs/experiments.md`).

use crate::world::{DetailReq, EnvironmentInfo, PatchInfo};

/// Deviations (in standard deviations of a sample of that size) from `percent` Close that
/// settle the judgement before the whole sample is known.
const DECISIVE: f64 = 2.5;

/// Whether the map looks dense: `None` while the cells known so far leave it open, then
/// whether at least `percent` of them are Close. It is settled once `sample` cells are known,
/// or earlier when the known cells' Close count is [`DECISIVE`] standard deviations off
/// `percent` (a sequential test: on a map with a fifth Close, about 7 cells settle it, and
/// a Close start that was swept Low turns to the lanes sooner).
pub(super) fn looks_dense(info: &EnvironmentInfo, sample: u32, percent: u32) -> Option<bool> {
    if percent > 100 {
        return Some(false);
    }
    let (close, known) = known_close(info);
    let dense = 100 * close >= u64::from(percent) * known;
    let share = f64::from(percent) / 100.0;
    let spread = (known as f64 * share * (1.0 - share)).sqrt();
    let off = (close as f64 - share * known as f64).abs();
    let settled = known >= u64::from(sample).max(1) || (known > 0 && off >= DECISIVE * spread);
    settled.then_some(dense)
}

/// How many cells must be known before [`looks_dense_so_far`] trusts them: a High view's.
const FIRST_LOOK: u64 = 9;

/// Whether the cells known so far, before the judgement, are enough to start the tree sweep
/// anyway: at least [`FIRST_LOOK`] of them, and at least `percent` of those Close. On a dense
/// map with a Far start the lanes' drones otherwise fly High or Low for a hundred steps or
/// more until the sample is known, and the tree then begins where they no longer are; a
/// sparse map almost never looks like this (its sequential test settles it within a few
/// cells).
pub(super) fn looks_dense_so_far(info: &EnvironmentInfo, percent: u32) -> bool {
    let (close, known) = known_close(info);
    percent <= 100 && known >= FIRST_LOOK && 100 * close >= u64::from(percent) * known
}

/// How many of the cells known (seen from High or covered) are Close, and how many are known.
fn known_close(info: &EnvironmentInfo) -> (u64, u64) {
    let (mut close, mut known) = (0u64, 0u64);
    for (_, patch) in info.cells() {
        match patch {
            PatchInfo::Unseen => continue,
            PatchInfo::Classified(_) => close += 1,
            PatchInfo::FullyObserved(p) => close += u64::from(p.detail() == DetailReq::Close),
        }
        known += 1;
    }
    (close, known)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::formats::env_file::parse;
    use crate::world::DronePosition;

    /// What the drones know after visiting the first `visited` cells of the map's only row
    /// at Low.
    fn known(row: &str, visited: i32) -> EnvironmentInfo {
        let env = parse(row).unwrap();
        let mut info = EnvironmentInfo::unseen(env.shared_footprint());
        for x in 0..visited {
            info.observe(&env, DronePosition::low((x, 0)));
        }
        info
    }

    #[test]
    fn a_sparse_start_settles_the_judgement_early_and_a_dense_one_waits_for_the_sample() {
        let sparse = "LLLLLLHLLLLHLLLLLHLLLLLLLLLLLLLLLLLLLL";
        // 65 % of 3 cells is 1.95 Close, 2.5 standard deviations 2.07: no Close cell among 3
        // is not yet decisive; among 4 it is (2.6 off, 2.38 needed).
        assert_eq!(looks_dense(&known(sparse, 3), 30, 65), None);
        assert_eq!(looks_dense(&known(sparse, 4), 30, 65), Some(false));
        let dense = "HHHHLHHHHLHHHHHLHHHHHHLHHHHLHHHHHLHHHHHHHH";
        assert_eq!(looks_dense(&known(dense, 29), 30, 65), None);
        assert_eq!(looks_dense(&known(dense, 30), 30, 65), Some(true));
        // Exactly at the threshold counts as dense: 13 Close of 20 is 65 %.
        let even = "HHHHHHHHHHHHHLLLLLLL";
        assert_eq!(looks_dense(&known(even, 20), 20, 65), Some(true));
        assert_eq!(looks_dense(&known(even, 20), 20, 66), Some(false));
    }

    #[test]
    fn the_tree_starts_early_only_on_a_high_views_worth_of_mostly_close_cells() {
        let row = "LHHHHHLHHHLLLLLLLL";
        // 6 Close of 8 known: too few cells, however Close.
        assert!(!looks_dense_so_far(&known(row, 8), 65));
        // 7 Close of 9 (78 %), 8 of 11 (73 %), 8 of 12 (67 %), 8 of 13 (62 %).
        assert!(looks_dense_so_far(&known(row, 9), 65));
        assert!(looks_dense_so_far(&known(row, 11), 65));
        assert!(looks_dense_so_far(&known(row, 12), 65));
        assert!(!looks_dense_so_far(&known(row, 13), 65));
        assert!(!looks_dense_so_far(&known(row, 9), 101));
    }

    #[test]
    fn above_one_hundred_percent_no_map_is_dense() {
        assert_eq!(looks_dense(&known("HHHH", 0), 30, 101), Some(false));
        assert_eq!(looks_dense(&known("HHHH", 4), 30, 100), Some(true));
        assert_eq!(looks_dense(&known("HHHL", 4), 30, 100), Some(false));
    }
}
