//! Where a drone of the lanes goes next for its own work: an ordered list of small goal
//! sources ([`SOURCES`]), each of which finds a goal, passes to the next, or changes the work
//! and asks again from the first.
//!
//! A drone finishes the row it is on (scanning it High, [`super::scan`], or sweeping it Low);
//! before a jump to a far row it orders its rows afresh and may hand far ones over; before
//! starting its next row it may cover a Close cell on the spot (near ones when it turns to
//! Low, a lone group or a detour cell while it stays High); with no rows left it flies its
//! Close tour.

use crate::planning::octile;
use crate::world::{DetailReq, DronePosition, EnvironmentInfo, PatchInfo, Position};

use super::close_tour::short_tour;
use super::lanes::Lanes;
use super::order::{RUN_GAP, walk_order};
use super::rows::Row;
use super::scan::{LOOK_AHEAD, scan_goal};
use super::strategy::{Mode, Strategy};
use super::{detour, hand_over, isolated};

/// How near (in steps) a Close cell left by High rows must be for a drone turning to Low to
/// cover it before its next row.
const NEAR_CLOSE: u64 = 30;

/// What a goal source found.
enum Found {
    /// Fly there.
    Goal(DronePosition),
    /// Nothing: ask the next source.
    Pass,
    /// The work changed: ask again from the first source.
    Again,
}

/// What the sources read: the drone, where it is, what is known, how it chooses.
struct Seek<'a> {
    k: usize,
    at: DronePosition,
    info: &'a EnvironmentInfo,
    strategy: &'a Strategy,
    /// The team's Close and seen cells of finished rows when the search began.
    team: (u64, u64),
}

type Source = fn(&mut Lanes, &Seek<'_>) -> Found;

/// The goal sources, in the order they are asked.
const SOURCES: [Source; 7] = [
    row_in_hand,
    reorder_before_jump,
    near_close_on_turning_low,
    lone_group,
    detour_cell,
    next_row,
    own_tour,
];

impl Lanes {
    /// Where drone `k` must go next for its own work, or `None` when it has none left.
    pub(super) fn goal(
        &mut self,
        k: usize,
        at: DronePosition,
        info: &EnvironmentInfo,
        strategy: &Strategy,
    ) -> Option<DronePosition> {
        let seek = Seek {
            k,
            at,
            info,
            strategy,
            team: self.team,
        };
        'again: loop {
            for source in SOURCES {
                match source(self, &seek) {
                    Found::Goal(goal) => return Some(goal),
                    Found::Pass => {}
                    Found::Again => continue 'again,
                }
            }
            return None;
        }
    }

    /// How drone `k` would cover its next row now: from its density window, or before any
    /// row is seen from its own cell (a Close start sweeps Low, a Far one scans High).
    fn mode(&self, seek: &Seek<'_>) -> Mode {
        let blind = match seek.info.get(seek.at.ground) {
            Some(PatchInfo::FullyObserved(p)) if p.detail() == DetailReq::Close => Mode::Low,
            _ => Mode::High,
        };
        let work = &self.crew.members[seek.k].share;
        seek.strategy.choose(&work.window, seek.team, blind)
    }
}

/// The row the drone is on: the next position that scans or sweeps it; once it is done, its
/// density is learned and its Close cells kept for the tour.
fn row_in_hand(lanes: &mut Lanes, seek: &Seek<'_>) -> Found {
    let (info, at) = (seek.info, seek.at);
    let work = &mut lanes.crew.members[seek.k].share;
    let Some((r, mode)) = work.current else {
        return Found::Pass;
    };
    let row = &lanes.rows[r];
    let goal = match mode {
        Mode::High => {
            let ahead: Vec<&Row> = work
                .rows
                .iter()
                .take(LOOK_AHEAD)
                .map(|&n| &lanes.rows[n])
                .collect();
            scan_goal(row, at, &ahead, info, &mut work.scan)
        }
        Mode::Low => {
            let next = work.rows.front().map(|&n| lanes.rows[n].anchor());
            low_goal(row, at, next, info)
        }
    };
    if let Some(goal) = goal {
        return Found::Goal(goal);
    }
    let (mut close, mut seen) = (0, 0);
    for &c in &row.cells {
        match info.get(c) {
            Some(PatchInfo::Classified(_)) => {
                close += 1;
                seen += 1;
                work.close.push_back(c);
                work.toured = false;
            }
            Some(PatchInfo::FullyObserved(p)) => {
                close += u32::from(p.detail() == DetailReq::Close);
                seen += 1;
            }
            _ => {}
        }
    }
    work.window.record(close, seen);
    lanes.team.0 += u64::from(close);
    lanes.team.1 += u64::from(seen);
    work.current = None;
    Found::Again
}

/// About to jump to a row away from this one: the rows left are ordered afresh from here
/// ([`walk_order`]), since the walk they were cut from left runs behind, and rows left all
/// far from here may go to a drone whose walk passes them ([`hand_over`]).
fn reorder_before_jump(lanes: &mut Lanes, seek: &Seek<'_>) -> Found {
    let (k, at, info) = (seek.k, seek.at, seek.info);
    let work = &mut lanes.crew.members[k].share;
    while work
        .close
        .front()
        .is_some_and(|&c| info.get(c).is_some_and(PatchInfo::is_fully_observed))
    {
        work.close.pop_front();
    }
    let ground = &lanes.ground;
    let far = |r: usize| ground.between(at.ground, lanes.rows[r].anchor()) > RUN_GAP;
    if !work.rows.front().is_some_and(|&r| far(r)) {
        return Found::Pass;
    }
    let ids: Vec<usize> = work.rows.iter().copied().collect();
    work.rows = walk_order(&lanes.rows, &ids, at.ground, &|a, b| ground.between(a, b));
    if work.took_over {
        return Found::Pass;
    }
    let members = &lanes.crew.members;
    let d = |a, b| ground.between(a, b);
    if let Some(place) =
        hand_over::hand_over(&lanes.rows, members, k, at.ground, lanes.cell_cost, &d)
    {
        let mut given: Vec<usize> = lanes.crew.members[k].share.rows.drain(..).collect();
        if place.reversed {
            given.reverse();
        }
        let receiver = &mut lanes.crew.members[place.agent].share.rows;
        for (i, r) in given.into_iter().enumerate() {
            receiver.insert(place.index + i, r);
        }
    }
    Found::Pass
}

/// Turning to Low, the Close cells left by the High rows just behind come first: a Low drone
/// is near them now, and would come back for them at the end.
fn near_close_on_turning_low(lanes: &mut Lanes, seek: &Seek<'_>) -> Found {
    let work = &lanes.crew.members[seek.k].share;
    if work.rows.is_empty() || lanes.mode(seek) != Mode::Low {
        return Found::Pass;
    }
    let info = seek.info;
    let near = work
        .close
        .iter()
        .enumerate()
        .filter(|&(_, &c)| !info.get(c).is_some_and(PatchInfo::is_fully_observed))
        .map(|(i, &c)| (octile(seek.at.ground, c), i))
        .filter(|&(d, _)| d <= NEAR_CLOSE)
        .min();
    match near.and_then(|(_, i)| work.close.get(i)) {
        Some(&c) => Found::Goal(DronePosition::low(c)),
        None => Found::Pass,
    }
}

/// On a sparse map (by the team's density), a lone group of Close cells the High drone is
/// passing is covered now: the tour's detour to it would cost more than the Descend and
/// Ascend ([`isolated`]).
fn lone_group(lanes: &mut Lanes, seek: &Seek<'_>) -> Found {
    let work = &lanes.crew.members[seek.k].share;
    let (close, seen) = seek.team;
    let sparse = close * 100 < seen * u64::from(seek.strategy.isolated_percent);
    if work.rows.is_empty() || lanes.mode(seek) != Mode::High || !sparse {
        return Found::Pass;
    }
    match isolated::isolated_cell(seek.info, seek.at.ground) {
        Some(c) => Found::Goal(DronePosition::low(c)),
        None => Found::Pass,
    }
}

/// A Close cell beside the High drone that its tour would reach only by a detour costing more
/// than Descend, Ascend and the step aside is covered now ([`detour`]).
fn detour_cell(lanes: &mut Lanes, seek: &Seek<'_>) -> Found {
    let work = &lanes.crew.members[seek.k].share;
    let Some(&r) = work.rows.front() else {
        return Found::Pass;
    };
    if lanes.mode(seek) != Mode::High {
        return Found::Pass;
    }
    match detour::detour_cell(seek.info, seek.at, lanes.rows[r].anchor()) {
        Some(c) => Found::Goal(DronePosition::low(c)),
        None => Found::Pass,
    }
}

/// The next row becomes the one in hand, covered as the strategy says now.
fn next_row(lanes: &mut Lanes, seek: &Seek<'_>) -> Found {
    if lanes.crew.members[seek.k].share.rows.is_empty() {
        return Found::Pass;
    }
    let mode = lanes.mode(seek);
    let work = &mut lanes.crew.members[seek.k].share;
    let r = work.rows.pop_front().expect("checked above");
    work.current = Some((r, mode));
    Found::Again
}

/// With no rows left, the drone's own Close cells, in tour order ([`short_tour`]) from where
/// it is when it starts them.
fn own_tour(lanes: &mut Lanes, seek: &Seek<'_>) -> Found {
    let info = seek.info;
    let work = &mut lanes.crew.members[seek.k].share;
    while let Some(&c) = work.close.front() {
        if info.get(c).is_some_and(PatchInfo::is_fully_observed) {
            work.close.pop_front();
            continue;
        }
        if !work.toured {
            let cells: Vec<Position> = work.close.drain(..).collect();
            work.close = short_tour(info, &mut lanes.distance, seek.at.ground, &cells).into();
            work.toured = true;
            continue;
        }
        return Found::Goal(DronePosition::low(c));
    }
    Found::Pass
}

/// The first cell of the shortest Low path from `at` through the cells of `row` not yet
/// covered, counting the step from its last cell to `next` (the next row's anchor). A row
/// has at most five cells, so every order is tried (120 at most). Nearest-cell-first would
/// start a row in its middle and cross it again, and would pick a lane's last row's exit
/// side blindly.
fn low_goal(
    row: &Row,
    at: DronePosition,
    next: Option<Position>,
    info: &EnvironmentInfo,
) -> Option<DronePosition> {
    let mut left: Vec<Position> = row
        .cells
        .iter()
        .copied()
        .filter(|&c| !info.get(c).is_some_and(PatchInfo::is_fully_observed))
        .collect();
    let mut best = (u64::MAX, *left.first()?);
    for i in 0..left.len() {
        let first = left.swap_remove(i);
        let length = shortest_path(first, &mut left, next) + octile(at.ground, first);
        if length < best.0 {
            best = (length, first);
        }
        left.push(first);
        let last = left.len() - 1;
        left.swap(i, last);
    }
    Some(DronePosition::low(best.1))
}

/// The length of the shortest path from `from` through every cell of `left` (reordered
/// and restored), then to `end`.
fn shortest_path(from: Position, left: &mut Vec<Position>, end: Option<Position>) -> u64 {
    if left.is_empty() {
        return end.map_or(0, |e| octile(from, e));
    }
    let mut best = u64::MAX;
    for i in 0..left.len() {
        let c = left.swap_remove(i);
        best = best.min(octile(from, c) + shortest_path(c, left, end));
        left.push(c);
        let last = left.len() - 1;
        left.swap(i, last);
    }
    best
}
