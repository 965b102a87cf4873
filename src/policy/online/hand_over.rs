//! Hand-over of a far last run: a drone whose rows left all lie far from where it is gives
//! them to another drone whose own walk passes near them, where that drone's detour to them
//! is much shorter than the flight out.
//!
//! The territories are contiguous pieces of one walk chained greedily across gaps, so a
//! piece can end in a few short segments the chain left behind, beside another drone's
//! piece, and its drone flies across rows already seen to reach them and back again. The
//! drones re-order their own rows before each jump ([`super::order`]), which cannot help when
//! the rows are nearer someone else's walk than anything of their own. The rows go, in their
//! order or reversed, to the place in another live drone's walk (after the row it is on,
//! between two of its rows, or after its last) where they add the least ground travel,
//! when that saves more than [`MIN_GAIN`] steps and the receiver's estimated work does not
//! pass the team's latest by more than [`SLACK`]: the team tours even out the ends later
//! ([`super::team_tours`]).
//!
//! A drone that has taken work from another ([`super::work`]) hands nothing over: the
//! rows it took are far by nature, and it would give them back.
//!
//! With the territories' short end segments already moved into the piece beside them
//! ([`super::territory`]'s `hand_ends`), the hand-over still pays: it catches what the plan
//! could not foresee.

use crate::planning::cheapest_insertion;
use crate::world::Position;

use super::rows::Row;
use super::work::{Work, work_left};
use crate::policy::crew::Member;

/// A hand-over must save more than this many steps: smaller ones mostly moved the end of
/// the scan around.
pub(super) const MIN_GAIN: u64 = 100;

/// How far (steps) the receiver's estimated work may end past the team's latest.
pub(super) const SLACK: u64 = 300;

/// Where the rows go: the receiving agent, the index in its rows to insert them at, whether
/// they are reversed, and the travel they add there.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct Placement {
    pub agent: usize,
    pub index: usize,
    pub reversed: bool,
    pub added: u64,
}

/// Where agent `giver` (at `at`) should hand all its rows over to, by ground travel `d`;
/// `None` when the hand-over saves no more than [`MIN_GAIN`] or would leave the receiver's
/// work [`SLACK`] past the team's latest.
pub(super) fn hand_over(
    rows: &[Row],
    agents: &[Member<Work>],
    giver: usize,
    at: Position,
    cell_cost: u64,
    d: &impl Fn(Position, Position) -> u64,
) -> Option<Placement> {
    let given: Vec<usize> = agents[giver].share.rows.iter().copied().collect();
    let (first, last) = (
        rows[*given.first()?].anchor(),
        rows[*given.last()?].anchor(),
    );
    // The giver would fly out to the rows and through them; the receiver's way through them
    // is the same, so only the flights to and from them count.
    let out = d(at, first);
    let place = cheapest_placement(rows, agents, giver, first, last, d)?;
    let work: u64 = given
        .iter()
        .map(|&r| cell_cost * rows[r].cells.len() as u64)
        .sum();
    let inner: u64 = given
        .iter()
        .zip(given.iter().skip(1))
        .map(|(&a, &b)| d(rows[a].anchor(), rows[b].anchor()))
        .sum();
    let latest = agents
        .iter()
        .filter(|a| a.operational)
        .map(|a| work_left(rows, &a.share, cell_cost))
        .max()
        .unwrap_or(0);
    let receiver =
        work_left(rows, &agents[place.agent].share, cell_cost) + place.added + inner + work;
    (out > place.added + MIN_GAIN && receiver <= latest + SLACK).then_some(place)
}

/// The cheapest place for rows running from `first` to `last` in the walk of a live agent
/// other than `giver`: after the row it is on (if any) or any of its rows, either way round
/// ([`cheapest_insertion`], its saving from the rows' own way counted as none). Ties go to
/// the lower agent, then the earlier place, then the given way round.
fn cheapest_placement(
    rows: &[Row],
    agents: &[Member<Work>],
    giver: usize,
    first: Position,
    last: Position,
    d: &impl Fn(Position, Position) -> u64,
) -> Option<Placement> {
    let mut best: Option<Placement> = None;
    for (j, agent) in agents.iter().enumerate() {
        if j == giver || !agent.operational {
            continue;
        }
        // The walk the rows can join: the row it is on, then its rows.
        let current = agent.share.current.map(|(r, _)| r);
        let walk: Vec<Position> = current
            .into_iter()
            .chain(agent.share.rows.iter().copied())
            .map(|r| rows[r].anchor())
            .collect();
        let dist = |a, b| d(a, b) as i64;
        let Some(at) = cheapest_insertion(&walk, first, last, false, dist) else {
            continue;
        };
        let added = at.added.max(0) as u64;
        if best.is_none_or(|b| added < b.added) {
            best = Some(Placement {
                agent: j,
                // Walk index `i` is index `i - 1` of its rows when it is on a row.
                index: at.index - usize::from(current.is_some()),
                reversed: at.reversed,
                added,
            });
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planning::octile;
    use crate::policy::crew::Crew;
    use crate::policy::online::strategy::Mode;
    use crate::world::Drone;

    fn agent(rows: &[usize], current: Option<usize>, close: usize) -> Member<Work> {
        let mut work = Work::new(rows.iter().copied().collect(), 16);
        work.current = current.map(|r| (r, Mode::High));
        work.close = std::iter::repeat_n((0, 0), close).collect();
        Crew::new([(Drone(1), work)]).members.remove(0)
    }

    /// Rows 0..=2 a lane at x = 0 (y = 0, 1, 2), 3..=5 a lane at x = 30 (y = 0, 1, 2), and
    /// 6..=7 two rows at x = 3 (y = 1, 2) beside the first lane.
    fn map() -> Vec<Row> {
        [
            (0, 0),
            (0, 1),
            (0, 2),
            (30, 0),
            (30, 1),
            (30, 2),
            (3, 1),
            (3, 2),
        ]
        .into_iter()
        .map(Row::lone)
        .collect()
    }

    #[test]
    fn far_rows_go_beside_the_walk_that_passes_them() {
        let rows = map();
        // Drone 0 walks the first lane (on row 0, then 1 and 2); drone 1 is at the second
        // lane with only rows 7 and 6 left, 27 cells away.
        let agents = vec![agent(&[1, 2], Some(0), 10), agent(&[7, 6], None, 10)];
        let place = hand_over(&rows, &agents, 1, (30, 2), 6, &octile);
        // After row 2 at (0, 2), (3, 2) first: 30 steps added against 270 out.
        assert_eq!(
            place,
            Some(Placement {
                agent: 0,
                index: 2,
                reversed: false,
                added: 30,
            })
        );
        // Given the other way round, they are reversed to start at (3, 2).
        let agents = vec![agent(&[1, 2], Some(0), 10), agent(&[6, 7], None, 10)];
        let place = hand_over(&rows, &agents, 1, (30, 2), 6, &octile);
        assert_eq!(place.map(|p| (p.index, p.reversed)), Some((2, true)));
        // A receiver between rows (not on one) takes them after its last row: index 3.
        let agents = vec![agent(&[0, 1, 2], None, 10), agent(&[7, 6], None, 10)];
        let place = hand_over(&rows, &agents, 1, (30, 2), 6, &octile);
        assert_eq!(place.map(|p| (p.index, p.added)), Some((3, 30)));
    }

    #[test]
    fn a_short_way_out_is_kept() {
        let rows = map();
        let agents = vec![agent(&[1, 2], Some(0), 10), agent(&[7, 6], None, 10)];
        // The way out must beat the 30 steps added by more than MIN_GAIN (100).
        assert_eq!(hand_over(&rows, &agents, 1, (12, 2), 6, &octile), None);
        assert_eq!(hand_over(&rows, &agents, 1, (16, 2), 6, &octile), None);
        assert!(hand_over(&rows, &agents, 1, (17, 2), 6, &octile).is_some());
    }

    #[test]
    fn a_receiver_ending_past_the_team_by_more_than_the_slack_gets_nothing() {
        // Drone 0's lane at x = 40, drone 1's rows left at x = 3, drone 1 at x = 90.
        let rows: Vec<Row> = [(40, 0), (40, 1), (40, 2), (3, 1), (3, 2)]
            .into_iter()
            .map(Row::lone)
            .collect();
        let two = vec![agent(&[1, 2], Some(0), 0), agent(&[4, 3], None, 0)];
        // 870 out against 370 added, but drone 0 would end at 12 + 370 + 10 + 12 = 404,
        // past the team's latest (12) by more than SLACK (300).
        assert_eq!(hand_over(&rows, &two, 1, (90, 2), 6, &octile), None);
        // A third drone with 10 Close cells left ends at 150: 404 is within 450.
        let mut three = two.clone();
        three.push(agent(&[], None, 10));
        let place = hand_over(&rows, &three, 1, (90, 2), 6, &octile);
        assert_eq!(place.map(|p| (p.agent, p.added)), Some((0, 370)));
    }

    #[test]
    fn dead_drones_and_the_giver_are_never_receivers() {
        let rows = map();
        let mut dead = agent(&[1, 2], Some(0), 0);
        dead.operational = false;
        let agents = vec![dead, agent(&[7, 6], None, 0)];
        assert_eq!(hand_over(&rows, &agents, 1, (30, 2), 6, &octile), None);
        // A receiver that is idle (no row, no rows) has no walk to join.
        let agents = vec![agent(&[], None, 0), agent(&[7, 6], None, 0)];
        assert_eq!(hand_over(&rows, &agents, 1, (30, 2), 6, &octile), None);
    }
}
