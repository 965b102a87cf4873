//! Whether to hand the map over to one spanning-tree sweep at Low.
//!
//! Where nearly every cell is Close, scanning from High buys nothing: each cell needs its Low
//! visit anyway. The lanes' Low sweep then covers a cell per move like any other, but on the
//! ragged borders and thin arms of such maps its 3-cell rows leave pieces behind that cost
//! long jumps, where one shared spanning-tree loop ([`mstc`](crate::policy::mstc)) does not:
//! before this hand-over, `mstc` beat `online` on every dense nominal map.
//!
//! The judgement is first made as soon as the team knows the detail of `sample` cells (those round
//! the start): a map whose sample is at least `percent` Close is swept by the tree, any other stays
//! with the lanes, which choose per region. Until then a Close start sweeps the tree, and so does a
//! Far one as soon as the cells known, a High view's worth at least, are `percent` Close
//! ([`looks_dense_so_far`]): waiting for the whole sample costs dense maps with a Far start,
//! since the lanes' drones reveal little at first and are elsewhere when
//! the tree begins, which is then planned from where they are (`mstc::low_sweep_from`). The
//! settled judgement is taken up again each time the cells known have doubled ([`Review`]),
//! from the cells learned since the last one: a map dense round the start and sparse
//! elsewhere (a coast started on its Close side) turns to the lanes once the drones have seen
//! enough of the rest, where a judgement made once would sweep it Low throughout. The review
//! weighs what each plan would still take (`OnlinePolicy::next_move`) rather than the share
//! alone: a tree on a map cut up by walls is worth keeping at a lower share than on an open
//! one. `dense_percent=101` turns the hand-over off.
//!
//! Sweeping the tree from every start until the test says otherwise, or starting it at a
//! lower share of Close cells, did not pay (`docs/experiments.md`).

use crate::world::{DetailReq, EnvironmentInfo, PatchInfo, Time};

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

/// A settled judgement taken up again each time the cells known have doubled: the cells round
/// the start need not be like the rest (a coast whose Close side holds the start), and the
/// cells learned since the last judgement, farther out, are the better guess at the share of
/// Close cells among those still unseen. Doubling keeps the reviews, and the re-plans a turn
/// costs, to a logarithm of the map's size.
#[derive(Clone, Copy, Debug)]
pub(super) struct Review {
    /// Close cells and cells known at the last judgement.
    close: u64,
    known: u64,
    /// No sooner than this time can the cells known have doubled.
    due: Time,
}

/// What a review reads: the Close share of the cells learned since the last one, and how many
/// cells are not covered yet.
#[derive(Clone, Copy, Debug)]
pub(super) struct Sample {
    pub recent: f64,
    pub uncovered: u64,
}

/// The most cells one drone can come to know per time step: an Ascend shows 8 new ones in
/// 10 steps.
const MOST_SEEN_PER_STEP: f64 = 0.8;

impl Review {
    /// The review after a judgement at `now`.
    pub fn new(info: &EnvironmentInfo, now: Time, drones: usize) -> Review {
        let (close, known) = known_close(info);
        let mut review = Review {
            close,
            known: known.max(1),
            due: now,
        };
        review.schedule(known, now, drones);
        review
    }

    /// Once the cells known have doubled since the last judgement, what they show; `None`
    /// before, or with `percent` above 100 (no hand-over). Counting the cells known costs a
    /// pass over the map, so it is done only when they can have doubled.
    pub fn due(
        &mut self,
        info: &EnvironmentInfo,
        now: Time,
        drones: usize,
        percent: u32,
    ) -> Option<Sample> {
        if percent > 100 || now < self.due {
            return None;
        }
        let (close, known) = known_close(info);
        if known < 2 * self.known {
            self.schedule(known, now, drones);
            return None;
        }
        let recent = (close - self.close) as f64 / (known - self.known) as f64;
        (self.close, self.known) = (close, known);
        self.schedule(known, now, drones);
        let covered = info.cells().filter(|(_, p)| p.is_fully_observed()).count() as u64;
        Some(Sample {
            recent,
            uncovered: info.footprint().len() as u64 - covered,
        })
    }

    fn schedule(&mut self, known: u64, now: Time, drones: usize) {
        let missing = (2 * self.known).saturating_sub(known) as f64;
        let steps = missing / (MOST_SEEN_PER_STEP * drones.max(1) as f64);
        self.due = now + (steps as Time).max(1);
    }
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
    fn a_review_comes_once_the_cells_known_have_doubled_and_reads_the_cells_learned_since() {
        let row = "HHHHHHHHHHLLLLLLLLLLLLLLLLLLLL";
        let mut review = Review::new(&known(row, 10), 0, 1);
        // 10 cells known: 10 more cannot be learned by one drone in under 12 steps.
        assert_eq!(review.due, 12);
        assert!(review.due(&known(row, 20), 11, 1, 65).is_none());
        assert!(review.due(&known(row, 19), 12, 1, 65).is_none());
        let sample = review.due(&known(row, 20), 13, 1, 65).unwrap();
        // The 10 cells learned since are Far, though half of all known ones are Close.
        assert_eq!(sample.recent, 0.0);
        assert_eq!(sample.uncovered, 10);
        // The next one waits for 40 cells known.
        assert!(review.due(&known(row, 30), 1000, 1, 65).is_none());
        let mut off = Review::new(&known(row, 10), 0, 1);
        assert!(off.due(&known(row, 20), 100, 1, 101).is_none());
    }

    #[test]
    fn above_one_hundred_percent_no_map_is_dense() {
        assert_eq!(looks_dense(&known("HHHH", 0), 30, 101), Some(false));
        assert_eq!(looks_dense(&known("HHHH", 4), 30, 100), Some(true));
        assert_eq!(looks_dense(&known("HHHL", 4), 30, 100), Some(false));
    }
}
