//! Ground routes between two cells: a straight (octile) route when the footprint allows one,
//! otherwise a shortest path by A*; and exact ground distances built on them, cached.
//!
//! Most moves a sweeping drone makes are between nearby cells of open ground, where the
//! straight route exists and the [octile distance](https://en.wikipedia.org/wiki/Chebyshev_distance)
//! is the exact shortest time; checking that route is far cheaper than a search, so the search
//! runs only where the footprint is in the way.

use std::collections::HashMap;

use crate::world::{Action, CardinalDir, Footprint, IntercardinalDir, Position, Time};

use super::ground_path;

/// Least time between two cells on open ground: 14 per diagonal step, 10 per straight one.
/// A lower bound on the ground distance over any footprint.
///
/// ```
/// use oprc::planning::octile;
/// assert_eq!(octile((0, 0), (2, 1)), 24);
/// assert_eq!(octile((3, 3), (3, 3)), 0);
/// ```
pub fn octile(a: Position, b: Position) -> Time {
    let (dx, dy) = ((a.0 - b.0).unsigned_abs(), (a.1 - b.1).unsigned_abs());
    Time::from(10 * dx.max(dy) + 4 * dx.min(dy))
}

/// Chebyshev distance: the number of moves between two cells on open ground.
pub fn chebyshev(a: Position, b: Position) -> u32 {
    (a.0 - b.0).unsigned_abs().max((a.1 - b.1).unsigned_abs())
}

/// The single move from `from` to the neighbouring cell `to`, if they are neighbours.
pub fn step_between(from: Position, to: Position) -> Option<Action> {
    let hop = (to.0 - from.0, to.1 - from.1);
    Action::ALL[..8].iter().copied().find(|a| a.hop() == hop)
}

fn diagonal(dx: i32, dy: i32) -> Action {
    Action::MoveIntercardinal(match (dx > 0, dy > 0) {
        (true, true) => IntercardinalDir::NE,
        (true, false) => IntercardinalDir::SE,
        (false, true) => IntercardinalDir::NW,
        (false, false) => IntercardinalDir::SW,
    })
}

fn straight(dx: i32, dy: i32) -> Action {
    Action::MoveCardinal(if dx.unsigned_abs() > dy.unsigned_abs() {
        if dx > 0 {
            CardinalDir::East
        } else {
            CardinalDir::West
        }
    } else if dy > 0 {
        CardinalDir::North
    } else {
        CardinalDir::South
    })
}

/// A straight route from `from` to `to` (its diagonal moves first or its straight moves first)
/// whose every cell is in bounds, or `None` when both are blocked. It takes
/// [`octile`]`(from, to)` steps, so it is a shortest route.
///
/// ```
/// use oprc::formats::env_file::parse;
/// use oprc::planning::straight_route;
/// let env = parse("LLL\nL L\nLLL").unwrap();
/// assert_eq!(straight_route(env.footprint(), (0, 0), (2, 1)).unwrap().len(), 2);
/// assert!(straight_route(env.footprint(), (1, 0), (1, 2)).is_none());
/// ```
pub fn straight_route(footprint: &Footprint, from: Position, to: Position) -> Option<Vec<Action>> {
    let (dx, dy) = (to.0 - from.0, to.1 - from.1);
    let diagonals = dx.unsigned_abs().min(dy.unsigned_abs());
    let straights = dx.unsigned_abs().max(dy.unsigned_abs()) - diagonals;
    let (d, s) = (diagonal(dx, dy), straight(dx, dy));
    let diagonal_first = std::iter::repeat_n(d, diagonals as usize)
        .chain(std::iter::repeat_n(s, straights as usize))
        .collect::<Vec<_>>();
    if clear(footprint, from, &diagonal_first) {
        return Some(diagonal_first);
    }
    let straight_first = std::iter::repeat_n(s, straights as usize)
        .chain(std::iter::repeat_n(d, diagonals as usize))
        .collect::<Vec<_>>();
    clear(footprint, from, &straight_first).then_some(straight_first)
}

/// Whether every cell the moves pass through is in bounds.
fn clear(footprint: &Footprint, from: Position, moves: &[Action]) -> bool {
    let mut at = from;
    moves.iter().all(|a| {
        let (dx, dy) = a.hop();
        at = (at.0 + dx, at.1 + dy);
        footprint.contains(at)
    })
}

/// Whether some straight route from `from` to `to` stays in bounds, without building it.
fn straight_route_is_clear(footprint: &Footprint, from: Position, to: Position) -> bool {
    let (dx, dy) = (to.0 - from.0, to.1 - from.1);
    let diagonals = dx.unsigned_abs().min(dy.unsigned_abs()) as i32;
    let straights = dx.unsigned_abs().max(dy.unsigned_abs()) as i32 - diagonals;
    let (d, s) = (diagonal(dx, dy).hop(), straight(dx, dy).hop());
    let walk = |first: (i32, i32), n1: i32, second: (i32, i32), n2: i32| {
        let mut at = from;
        (0..n1)
            .map(|_| first)
            .chain((0..n2).map(|_| second))
            .all(|(hx, hy)| {
                at = (at.0 + hx, at.1 + hy);
                footprint.contains(at)
            })
    };
    walk(d, diagonals, s, straights) || walk(s, straights, d, diagonals)
}

/// A shortest ground route from `from` to `to`: the straight route when it is clear, else A*.
/// `None` only when `to` cannot be reached.
pub fn route(footprint: &Footprint, from: Position, to: Position) -> Option<Vec<Action>> {
    straight_route(footprint, from, to).or_else(|| ground_path(footprint, from, to))
}

/// Exact ground distances (least time between two cells by ground moves), remembering the
/// ones that needed a search.
#[derive(Clone, Debug, Default)]
pub struct GroundDistance {
    searched: HashMap<(Position, Position), Time>,
}

impl GroundDistance {
    pub fn new() -> GroundDistance {
        GroundDistance::default()
    }

    /// Least time from `a` to `b` over `footprint` by ground moves; `Time::MAX` when `b`
    /// cannot be reached.
    ///
    /// ```
    /// use oprc::formats::env_file::parse;
    /// use oprc::planning::GroundDistance;
    /// let env = parse("LLL\nL L\nLLL").unwrap();
    /// let mut d = GroundDistance::new();
    /// assert_eq!(d.between(env.footprint(), (0, 0), (2, 2)), 34); // E, NE, N around the hole
    /// assert_eq!(d.between(env.footprint(), (0, 0), (2, 1)), 24);
    /// ```
    pub fn between(&mut self, footprint: &Footprint, a: Position, b: Position) -> Time {
        if straight_route_is_clear(footprint, a, b) {
            return octile(a, b);
        }
        let key = if a <= b { (a, b) } else { (b, a) };
        *self.searched.entry(key).or_insert_with(|| {
            ground_path(footprint, a, b).map_or(Time::MAX, |path| {
                path.iter().map(|m| Time::from(m.duration())).sum()
            })
        })
    }
}
