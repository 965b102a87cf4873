//! The exact optimum coverage time of one drone that knows the true environment: A* search
//! (<https://en.wikipedia.org/wiki/A*_search_algorithm>) over (drone position, covered set).
//!
//! With the map known, coverage is a pure routing question. A search state is the drone
//! waiting for a command — its ground cell, its altitude and the set of cells FullyObserved so
//! far (a bitset) — and an edge is one action, costing its duration. The covered set grows
//! exactly as the rules say (docs/rules.md): the start cell is covered at t = 0 from Low;
//! completing an action that ends Low covers that cell; one that ends High covers the Far
//! cells of the 3×3 block around it (a Close cell seen from High is only Classified, which a
//! drone that knows the map does not need). Observations made while an action is under way
//! are from its origin, which saw all of that already, so only completions matter. Hover is
//! never explored: it costs time and changes nothing, and nobody else acts meanwhile.
//!
//! The heuristic is the largest of four times no route from the current state can beat:
//!
//! - **one cell** (the distance argument of [`super::lower_bound`]): every uncovered cell still
//!   needs the drone at a position that covers it, at least the shortest time to one away;
//! - **two cells**: for every two uncovered cells a and b, the drone must cover both, one
//!   first: at least the least time to cover a and then b, or b and then a, whichever is less;
//! - **actions** (the first work argument): every action covers at most one Close cell or at
//!   most 8 Far cells, so `A = C + ⌈F / 8⌉` more actions must complete for C Close and F Far
//!   cells uncovered; the first of them ends no sooner than the nearest position that covers
//!   an uncovered cell, and each other takes at least 10 steps;
//! - **Ascends** (the second work argument): a Descend covers at most one Close cell, and the
//!   drone makes at most one Ascend more than Descends from now on if it is Low (none more if
//!   High), so only `8 · (C + 1)` (or `8 · C`) Far cells can cost 10/8 steps each; every other
//!   one costs at least 20/8.
//!
//! Each is consistent: an action of duration d from state s to s′ lowers it by at most d.
//! For the distances: a cell (or pair) the action leaves uncovered is reached from s through
//! s′, so its time from s is at most d plus its time from s′; a cell the action covers was
//! within d; for a pair of which the action covers one, the other is within d plus its
//! one-cell time from s′. For the action count: an action that covers nothing leaves A and
//! lowers the nearest cover time by at most d; one that covers something was itself within d
//! of s and lowers A by at most one, while the nearest cover time from s′ is at least 10. For
//! the Ascend count (`10 C + 10/8 · min(F, 8k) + 20/8 · max(0, F − 8k)`, k as above): a Low
//! or Descend arrival that covers a Close cell lowers it by 10 (k falls with C or stays); an
//! Ascend covers at most 8 Far cells and makes k one less, lowering it by at most 10; an idle
//! Descend raises k by one, lowering it by at most 10; a Low arrival on a Far cell or a High
//! move (at most 3 cells in 10 steps, 5 in 14) by at most 20/8 per cell covered. The maximum
//! of consistent heuristics is consistent (and rounding up keeps it so, the costs being
//! whole), so the first goal state A* takes from its queue is optimal.

use pathfinding::directed::astar::astar;
use thiserror::Error;

use crate::world::{
    Action, Altitude, DetailReq, DronePosition, EnvError, Environment, Position, Time,
    block_around, is_valid,
};

/// The largest environment the search accepts. The number of covered sets grows as 2^cells:
/// on random maps of 24 cells the search takes at most a few seconds (release build), on 30
/// cells up to a minute and gigabytes; all-Close maps are easier (`12.env`, 30 cells: 0.4 s).
pub const MAX_EXACT_CELLS: usize = 24;

/// Bits of a search state that hold the drone's position (cell × altitude, below 2^6); the
/// covered set takes the bits above.
const NODE_BITS: u32 = 6;

/// The fastest coverage of an environment by one drone, and how.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ExactOptimum {
    /// The coverage time: the first t at which every cell is FullyObserved.
    pub time: Time,
    /// The actions of one optimal route, in order (empty when the start alone covers the map).
    pub actions: Vec<Action>,
}

impl ExactOptimum {
    /// The route as a `script` policy text for drone 1, e.g. `1:NE 1:Ascend`.
    pub fn script(&self) -> String {
        let tokens: Vec<String> = self.actions.iter().map(|a| format!("1:{a}")).collect();
        tokens.join(" ")
    }
}

/// Why the exact optimum cannot be computed.
#[derive(Debug, Error, PartialEq, Eq)]
pub enum ExactError {
    #[error("the exact search handles maps up to {limit} cells; this one has {cells}")]
    TooManyCells { limit: usize, cells: usize },
    #[error(transparent)]
    Environment(#[from] EnvError),
}

/// The exact optimum coverage time of `env` by one drone deployed Low at `start`, with an
/// optimal action sequence.
///
/// ```
/// use oprc::bound::exact_optimum;
/// use oprc::formats::env_file::parse;
/// // examples/14.env: the thesis's East, then NW, or as fast, North, then SE.
/// let env = parse("HH\nH \n").unwrap();
/// let best = exact_optimum(&env, (0, 0)).unwrap();
/// assert_eq!(best.time, 24);
/// assert_eq!(best.script(), "1:N 1:SE");
/// ```
pub fn exact_optimum(env: &Environment, start: Position) -> Result<ExactOptimum, ExactError> {
    let footprint = env.footprint();
    let cells = footprint.positions();
    if cells.len() > MAX_EXACT_CELLS {
        return Err(ExactError::TooManyCells {
            limit: MAX_EXACT_CELLS,
            cells: cells.len(),
        });
    }
    // A disconnected map would make the search exhaust every state before giving up.
    env.validate(start)?;
    let routes = Routes::new(env);
    Ok(search(&routes, start, |state| routes.heuristic(state)))
}

/// A* from the drone Low at `start` to full coverage, with `heuristic` (which must never
/// overestimate; the tests compare the real one with none at all, which is Dijkstra).
fn search(routes: &Routes, start: Position, heuristic: impl Fn(u64) -> Time) -> ExactOptimum {
    let start_node = routes.node(start, Altitude::Low);
    let everything = (1u64 << routes.cells) - 1;
    let initial = pack(routes.arrival[start_node], start_node);
    let (states, time) = astar(
        &initial,
        |&state| {
            let (covered, node) = unpack(state);
            routes.edges[node]
                .iter()
                .map(move |&(_, next, cost)| (pack(covered | routes.arrival[next], next), cost))
        },
        |&state| heuristic(state),
        |&state| unpack(state).0 == everything,
    )
    .expect("a connected map can always be covered");
    let actions = states
        .windows(2)
        .map(|pair| routes.action_between(pair[0], pair[1]))
        .collect();
    ExactOptimum { time, actions }
}

fn pack(covered: u64, node: usize) -> u64 {
    (covered << NODE_BITS) | node as u64
}

fn unpack(state: u64) -> (u64, usize) {
    (
        state >> NODE_BITS,
        (state & ((1 << NODE_BITS) - 1)) as usize,
    )
}

/// The map as a small graph: a node is a cell (in footprint order) × altitude.
struct Routes {
    /// Per node: every action other than Hover that may start there, its destination, its cost.
    edges: Vec<Vec<(Action, usize, Time)>>,
    /// Per node: the cells that arriving there covers.
    arrival: Vec<u64>,
    /// Per node and cell: the least time from the node to a position that covers the cell.
    cover_time: Vec<Vec<Time>>,
    /// Per node and ordered pair of cells `a * cells + b`: the least time from the node to
    /// cover `a` and then `b` (zero more when one position covers both).
    pair_time: Vec<Vec<Time>>,
    /// The Close cells.
    close: u64,
    /// The cells, in footprint order (by x, then y).
    positions: Vec<Position>,
    cells: usize,
}

impl Routes {
    fn new(env: &Environment) -> Routes {
        let footprint = env.footprint();
        let cells = footprint.positions();
        let n = cells.len();
        let node_of = |p: Position, altitude| {
            let cell = cells.binary_search(&p).ok()?;
            Some(2 * cell + usize::from(altitude == Altitude::High))
        };
        let position_of = |node: usize| DronePosition {
            ground: cells[node / 2],
            altitude: if node.is_multiple_of(2) {
                Altitude::Low
            } else {
                Altitude::High
            },
        };
        let detail = |cell: usize| env.patch(cells[cell]).map(|p| p.detail());
        let close = (0..n)
            .filter(|&c| detail(c) == Some(DetailReq::Close))
            .fold(0, |set, c| set | 1 << c);

        let mut edges = vec![Vec::new(); 2 * n];
        let mut arrival = vec![0u64; 2 * n];
        for (node, out) in edges.iter_mut().enumerate() {
            let here = position_of(node);
            for action in Action::ALL {
                if action == Action::Hover || !is_valid(footprint, here, action) {
                    continue;
                }
                let next = action.destination(here);
                if let Some(to) = node_of(next.ground, next.altitude) {
                    out.push((action, to, Time::from(action.duration())));
                }
            }
            let (x, y) = here.ground;
            arrival[node] = match here.altitude {
                Altitude::Low => 1 << (node / 2),
                Altitude::High => block_around((x, y))
                    .filter_map(|p| cells.binary_search(&p).ok())
                    .filter(|&c| detail(c) == Some(DetailReq::Far))
                    .fold(0, |set, c| set | 1 << c),
            };
        }

        // All-pairs shortest times between nodes (Floyd–Warshall: at most 60 nodes).
        let mut time = vec![vec![Time::MAX; 2 * n]; 2 * n];
        for (node, out) in edges.iter().enumerate() {
            time[node][node] = 0;
            for &(_, to, cost) in out {
                time[node][to] = time[node][to].min(cost);
            }
        }
        for k in 0..2 * n {
            for i in 0..2 * n {
                for j in 0..2 * n {
                    let via = time[i][k].saturating_add(time[k][j]);
                    if via < time[i][j] {
                        time[i][j] = via;
                    }
                }
            }
        }
        let cover_time: Vec<Vec<Time>> = (0..2 * n)
            .map(|from| {
                (0..n)
                    .map(|cell| {
                        (0..2 * n)
                            .filter(|&m| arrival[m] & (1 << cell) != 0)
                            .map(|m| time[from][m])
                            .min()
                            .unwrap_or(Time::MAX)
                    })
                    .collect()
            })
            .collect();
        // Per node and ordered pair (a, b): the least time to cover a, then b.
        let mut pair_time = vec![vec![Time::MAX; n * n]; 2 * n];
        for (from, row) in pair_time.iter_mut().enumerate() {
            for a in 0..n {
                for b in 0..n {
                    row[a * n + b] = (0..2 * n)
                        .filter(|&m| arrival[m] & (1 << a) != 0)
                        .map(|m| time[from][m].saturating_add(cover_time[m][b]))
                        .min()
                        .unwrap_or(Time::MAX);
                }
            }
        }
        Routes {
            edges,
            arrival,
            cover_time,
            pair_time,
            close,
            positions: cells.to_vec(),
            cells: n,
        }
    }

    /// The node of the drone at `p` (which must be in bounds) and `altitude`.
    fn node(&self, p: Position, altitude: Altitude) -> usize {
        let cell = self
            .positions
            .binary_search(&p)
            .expect("the validated start is in bounds");
        2 * cell + usize::from(altitude == Altitude::High)
    }

    /// A time no route from `state` to full coverage can beat (see the module doc).
    fn heuristic(&self, state: u64) -> Time {
        let (covered, node) = unpack(state);
        let uncovered = !covered & ((1u64 << self.cells) - 1);
        if uncovered == 0 {
            return 0;
        }
        let (pairs, n) = (&self.pair_time[node], self.cells);
        let (mut distance, mut first) = (0, Time::MAX);
        let mut rest = uncovered;
        while rest != 0 {
            let a = rest.trailing_zeros() as usize;
            rest &= rest - 1;
            let single = self.cover_time[node][a];
            distance = distance.max(single);
            first = first.min(single);
            let mut others = rest;
            while others != 0 {
                let b = others.trailing_zeros() as usize;
                others &= others - 1;
                distance = distance.max(pairs[a * n + b].min(pairs[b * n + a]));
            }
        }
        let close = u64::from((uncovered & self.close).count_ones());
        let far = u64::from((uncovered & !self.close).count_ones());
        let actions = first + 10 * (close + far.div_ceil(8) - 1);
        // Quarter steps: 5 per cheap Far cell (an eighth of an Ascend), 10 per other one.
        let low = u64::from(node.is_multiple_of(2));
        let cheap = far.min(8 * (close + low));
        let ascends = (40 * close + 5 * cheap + 10 * (far - cheap)).div_ceil(4);
        distance.max(actions).max(ascends)
    }

    /// The action that leads from one state to the next on the route A* found.
    fn action_between(&self, from: u64, to: u64) -> Action {
        let ((_, a), (_, b)) = (unpack(from), unpack(to));
        self.edges[a]
            .iter()
            .find(|&&(_, next, _)| next == b)
            .map(|&(action, _, _)| action)
            .expect("consecutive states of a route are joined by an action")
    }
}

#[cfg(test)]
mod tests {
    use proptest::prelude::*;

    use super::*;
    use crate::world::{NEIGHBOR_OFFSETS, Patch};

    /// A connected map grown cell by cell, mostly Far when `far_bias` (where the Ascend count
    /// matters), with a start among its cells.
    fn arb_map() -> impl Strategy<Value = (Environment, Position)> {
        (
            prop::collection::vec((any::<prop::sample::Index>(), 0..8usize, 0..4u8), 0..14),
            any::<prop::sample::Index>(),
            any::<bool>(),
        )
            .prop_map(|(growth, start, far_bias)| {
                let detail = |roll: u8| {
                    let close = if far_bias { roll == 0 } else { roll < 2 };
                    Patch(if close {
                        DetailReq::Close
                    } else {
                        DetailReq::Far
                    })
                };
                let mut cells = vec![((0, 0), detail(1))];
                for (from, offset, roll) in growth {
                    let (x, y) = from.get(&cells).0;
                    let (dx, dy) = NEIGHBOR_OFFSETS[offset];
                    let p = (x + dx, y + dy);
                    if cells.iter().all(|(q, _)| *q != p) {
                        cells.push((p, detail(roll)));
                    }
                }
                let start = start.get(&cells).0;
                (Environment::from_patches(cells).unwrap(), start)
            })
    }

    proptest! {
        #![proptest_config(ProptestConfig {
            cases: 300,
            failure_persistence: None,
            ..ProptestConfig::default()
        })]

        /// The heuristic never overestimates: A* finds what Dijkstra (no heuristic) finds, and
        /// from the start it is at most the optimum.
        #[test]
        fn heuristic_search_finds_the_dijkstra_optimum((env, start) in arb_map()) {
            let routes = Routes::new(&env);
            let best = search(&routes, start, |state| routes.heuristic(state));
            let dijkstra = search(&routes, start, |_| 0);
            prop_assert_eq!(best.time, dijkstra.time);
            let node = routes.node(start, Altitude::Low);
            prop_assert!(routes.heuristic(pack(routes.arrival[node], node)) <= best.time);
        }
    }
}
