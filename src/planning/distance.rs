//! Dijkstra over drone positions (ground cell × altitude) of a footprint
//! (<https://en.wikipedia.org/wiki/Dijkstra%27s_algorithm>), dense so it is fast on 50×50 maps.

use std::cmp::Reverse;
use std::collections::BinaryHeap;

use crate::world::{
    Action, Altitude, DronePosition, Footprint, Grid, Position, Time, VerticalDir, is_valid,
};

/// The least time from one drone position to every other, and the actions that achieve it.
#[derive(Clone, Debug)]
pub struct DistanceField {
    grid: Grid,
    /// Per grid slot and altitude (Low = 0, High = 1); `Time::MAX` when unreachable.
    time: Vec<[Time; 2]>,
    /// The last action of a shortest path into each state.
    last: Vec<[Option<Action>; 2]>,
    from: DronePosition,
}

fn level(a: Altitude) -> usize {
    match a {
        Altitude::Low => 0,
        Altitude::High => 1,
    }
}

impl DistanceField {
    /// Shortest times from `from` to every drone position over `footprint`. With
    /// `vertical = false` the drone keeps its altitude (ground moves only).
    ///
    /// ```
    /// use oprc::formats::env_file::parse;
    /// use oprc::planning::DistanceField;
    /// use oprc::world::{Altitude, DronePosition};
    /// let env = parse("LLL\nLHL\nLLL").unwrap();
    /// let low = |x, y| DronePosition { ground: (x, y), altitude: Altitude::Low };
    /// let field = DistanceField::new(env.footprint(), low(0, 0), true);
    /// assert_eq!(field.time_to(low(2, 2)), Some(28));
    /// assert_eq!(field.time_to(DronePosition { ground: (1, 0), altitude: Altitude::High }), Some(20));
    /// assert_eq!(field.path_to(low(2, 1)).unwrap().len(), 2);
    /// ```
    pub fn new(footprint: &Footprint, from: DronePosition, vertical: bool) -> DistanceField {
        let grid = footprint.grid();
        let mut time = vec![[Time::MAX; 2]; grid.len()];
        let mut last = vec![[None; 2]; grid.len()];
        let mut heap = BinaryHeap::new();
        if let Some(i) = grid.index(from.ground)
            && footprint.contains(from.ground)
        {
            time[i][level(from.altitude)] = 0;
            heap.push(Reverse((0, i, level(from.altitude))));
        }
        while let Some(Reverse((t, i, l))) = heap.pop() {
            if t > time[i][l] {
                continue;
            }
            let here = DronePosition {
                ground: grid.position(i),
                altitude: if l == 0 {
                    Altitude::Low
                } else {
                    Altitude::High
                },
            };
            for action in Action::ALL {
                let vertical_move = matches!(action, Action::MoveVertical(_));
                if action == Action::Hover
                    || (vertical_move && !vertical)
                    || !is_valid(footprint, here, action)
                {
                    continue;
                }
                let next = action.destination(here);
                let Some(j) = grid.index(next.ground) else {
                    continue;
                };
                let (m, nt) = (level(next.altitude), t + Time::from(action.duration()));
                if nt < time[j][m] {
                    time[j][m] = nt;
                    last[j][m] = Some(action);
                    heap.push(Reverse((nt, j, m)));
                }
            }
        }
        DistanceField {
            grid,
            time,
            last,
            from,
        }
    }

    /// Least time to reach `to`, or `None` when it cannot be reached.
    pub fn time_to(&self, to: DronePosition) -> Option<Time> {
        let i = self.grid.index(to.ground)?;
        let t = self.time[i][level(to.altitude)];
        (t != Time::MAX).then_some(t)
    }

    /// The actions of a shortest path to `to`, in order.
    pub fn path_to(&self, to: DronePosition) -> Option<Vec<Action>> {
        self.time_to(to)?;
        let mut path = Vec::new();
        let mut at = to;
        while at != self.from {
            let i = self.grid.index(at.ground)?;
            let action = self.last[i][level(at.altitude)]?;
            path.push(action);
            at = undo(action, at);
        }
        path.reverse();
        Some(path)
    }
}

/// Where a drone was before `action` brought it to `at`.
fn undo(action: Action, at: DronePosition) -> DronePosition {
    let (dx, dy) = action.hop();
    let altitude = match action {
        Action::MoveVertical(VerticalDir::Ascend) => Altitude::Low,
        Action::MoveVertical(VerticalDir::Descend) => Altitude::High,
        _ => at.altitude,
    };
    DronePosition {
        ground: (at.ground.0 - dx, at.ground.1 - dy),
        altitude,
    }
}

/// A shortest sequence of ground moves from `from` to `to` at one altitude
/// (A* with the octile distance, which never overestimates).
pub fn ground_path(footprint: &Footprint, from: Position, to: Position) -> Option<Vec<Action>> {
    let at = |ground| DronePosition {
        ground,
        altitude: Altitude::Low,
    };
    let octile = |&(x, y): &Position| {
        let (dx, dy) = ((x - to.0).unsigned_abs(), (y - to.1).unsigned_abs());
        10 * dx.max(dy) + 4 * dx.min(dy)
    };
    let (cells, _) = pathfinding::directed::astar::astar(
        &from,
        |&p| {
            Action::ALL[..8]
                .iter()
                .filter(move |&&a| is_valid(footprint, at(p), a))
                .map(move |&a| (a.destination(at(p)).ground, a.duration()))
                .collect::<Vec<_>>()
        },
        octile,
        |&p| p == to,
    )?;
    let moves = cells
        .windows(2)
        .map(|w| {
            let hop = (w[1].0 - w[0].0, w[1].1 - w[0].1);
            *Action::ALL[..8]
                .iter()
                .find(|a| a.hop() == hop)
                .expect("consecutive path cells are neighbours")
        })
        .collect();
    Some(moves)
}

/// The cells of `footprint` a drone at `from` can reach by ground moves within `limit` time
/// steps, nearest first (Dijkstra, stopped at the limit, so the search costs what it finds
/// rather than the map).
///
/// ```
/// use oprc::formats::env_file::parse;
/// use oprc::planning::ground_within;
/// let env = parse("LLLL\nLLLL").unwrap();
/// // One cardinal (10) or diagonal (14) move away, and the start itself.
/// let mut near = ground_within(env.footprint(), (0, 0), 14);
/// near.sort();
/// assert_eq!(near, vec![(0, 0), (0, 1), (1, 0), (1, 1)]);
/// assert_eq!(ground_within(env.footprint(), (0, 0), 9), vec![(0, 0)]);
/// assert!(ground_within(env.footprint(), (9, 9), 100).is_empty());
/// ```
pub fn ground_within(footprint: &Footprint, from: Position, limit: Time) -> Vec<Position> {
    if !footprint.contains(from) {
        return Vec::new();
    }
    let moves = |&p: &Position| {
        footprint.neighbors(p).map(move |q| {
            (
                q,
                Time::from(if q.0 != p.0 && q.1 != p.1 { 14u8 } else { 10 }),
            )
        })
    };
    pathfinding::directed::dijkstra::dijkstra_reach(&from, moves)
        .take_while(|item| item.total_cost <= limit)
        .map(|item| item.node)
        .collect()
}
