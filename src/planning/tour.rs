//! Short open tours through a set of cells from a fixed first cell: the
//! [nearest neighbour](https://en.wikipedia.org/wiki/Nearest_neighbour_algorithm) tour over
//! exact ground distances, then local search with [2-opt](https://en.wikipedia.org/wiki/2-opt)
//! and Or-opt (moving a run of up to three cells elsewhere) over each cell's nearest cells,
//! and iterated local search on top ([`iterated_open_tour`]).

use std::cmp::Reverse;
use std::collections::{BinaryHeap, VecDeque};

use rustc_hash::FxHashMap;

use crate::world::rng::{self, Stream};
use crate::world::{Footprint, NEIGHBOR_OFFSETS, Position, Time};

use super::route::octile;

/// A short open tour from `from` through `cells` (`from` itself left out): the
/// [`nearest_neighbour_tour`], then, with `from` fixed as its first stop, the local search of
/// [`improve_open_tour`] (`kicks` 0) or the iterated one of [`iterated_open_tour`] with
/// `kicks` kicks drawn from `seed`, over the travel times `dist`.
///
/// ```
/// use oprc::formats::env_file::parse;
/// use oprc::planning::{GroundDistance, open_tour};
/// let env = parse("LLLLLLL").unwrap();
/// let footprint = env.footprint();
/// let mut distance = GroundDistance::new();
/// let mut dist = |a, b| distance.between(footprint, a, b);
/// let tour = open_tour(footprint, (3, 0), &[(0, 0), (6, 0), (2, 0)], &mut dist, 0, 0);
/// assert_eq!(tour, vec![(2, 0), (0, 0), (6, 0)]);
/// ```
pub fn open_tour(
    footprint: &Footprint,
    from: Position,
    cells: &[Position],
    dist: &mut impl FnMut(Position, Position) -> Time,
    kicks: usize,
    seed: u64,
) -> Vec<Position> {
    let mut tour = nearest_neighbour_tour(footprint, from, cells);
    let lead = tour.first() != Some(&from);
    if lead {
        tour.insert(0, from);
    }
    if kicks == 0 {
        improve_open_tour(&mut tour, dist);
    } else {
        iterated_open_tour(&mut tour, dist, kicks, seed);
    }
    if lead {
        tour.remove(0);
    }
    tour
}

/// The cells of `targets` in the order a drone at `start` visits them when it always flies to
/// the nearest one left (by ground moves; ties to the lower grid index). `start` comes first
/// when it is a target. Targets that cannot be reached are left out.
///
/// ```
/// use oprc::formats::env_file::parse;
/// use oprc::planning::nearest_neighbour_tour;
/// let env = parse("HHHLHHH").unwrap();
/// let tour = nearest_neighbour_tour(env.footprint(), (3, 0), &[(0, 0), (6, 0), (2, 0)]);
/// assert_eq!(tour, vec![(2, 0), (0, 0), (6, 0)]);
/// ```
pub fn nearest_neighbour_tour(
    footprint: &Footprint,
    start: Position,
    targets: &[Position],
) -> Vec<Position> {
    let grid = footprint.grid();
    let mut wanted = vec![false; grid.len()];
    let mut left = 0;
    for &p in targets {
        if let Some(i) = grid.index(p)
            && footprint.contains(p)
            && !wanted[i]
        {
            wanted[i] = true;
            left += 1;
        }
    }
    let mut tour = Vec::with_capacity(left);
    // One Dijkstra per leg, stopped at the first target it settles; the arrays are reused,
    // told apart by a stamp per leg, so a leg costs only the area it explores.
    let mut time = vec![Time::MAX; grid.len()];
    let mut stamp = vec![0u32; grid.len()];
    let mut heap = BinaryHeap::new();
    let mut at = start;
    let mut leg = 0u32;
    while left > 0 {
        leg += 1;
        heap.clear();
        let Some(from) = grid.index(at) else { break };
        stamp[from] = leg;
        time[from] = 0;
        heap.push(Reverse((0, from)));
        let mut found = None;
        while let Some(Reverse((t, i))) = heap.pop() {
            if stamp[i] == leg && t > time[i] {
                continue;
            }
            if wanted[i] {
                found = Some(i);
                break;
            }
            let (x, y) = grid.position(i);
            for (k, &(dx, dy)) in NEIGHBOR_OFFSETS.iter().enumerate() {
                let next = (x + dx, y + dy);
                if !footprint.contains(next) {
                    continue;
                }
                let Some(j) = grid.index(next) else { continue };
                let nt = t + if k < 4 { 10 } else { 14 };
                if stamp[j] != leg || nt < time[j] {
                    stamp[j] = leg;
                    time[j] = nt;
                    heap.push(Reverse((nt, j)));
                }
            }
        }
        let Some(i) = found else { break };
        wanted[i] = false;
        left -= 1;
        at = grid.position(i);
        tour.push(at);
    }
    tour
}

/// How many nearby cells each cell's moves are tried with.
const NEIGHBOURS: usize = 10;
/// Tours this short try every pair.
const SMALL: usize = NEIGHBOURS + 2;
/// At most this many improving moves per cell of the tour, so one plan stays cheap.
const MOVES_PER_CELL: usize = 20;

/// Where a run of cells walked from `first` to `last` goes into a walk: `index` walk cells come
/// before it, `reversed` when it is walked from `last` to `first`, and `added` is the travel
/// it adds (negative when the run's own way from end to end is what saves).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Insertion {
    pub index: usize,
    pub reversed: bool,
    pub added: i64,
}

/// The cheapest insertion of a run from `first` to `last` into the walk `walk`, by travel
/// `dist`: between two of its cells or after its last, and before its first when `front`
/// (a walk that starts where a drone is cannot take anything before it), either way round.
/// Only the travel to and from the run counts, the run's own being the same anywhere. Ties
/// go to the earlier place, then the given way round; `None` for an empty walk.
///
/// ```
/// use oprc::planning::{Insertion, cheapest_insertion, octile};
/// let d = |a, b| octile(a, b) as i64;
/// // Between (3, 0) and (6, 0), walked from (4, 0), the run's own step replaces one of the walk.
/// let walk = [(0, 0), (3, 0), (6, 0)];
/// let at = cheapest_insertion(&walk, (5, 0), (4, 0), false, d);
/// assert_eq!(at, Some(Insertion { index: 2, reversed: true, added: -10 }));
/// // Beside the walk's first cell, the front is cheapest when the walk may start there.
/// let at = cheapest_insertion(&walk, (-1, 0), (-2, 0), true, d);
/// assert_eq!(at, Some(Insertion { index: 0, reversed: true, added: 10 }));
/// let at = cheapest_insertion(&walk, (-1, 0), (-2, 0), false, d);
/// assert_eq!(at, Some(Insertion { index: 1, reversed: false, added: 30 }));
/// assert_eq!(cheapest_insertion(&[], (0, 0), (0, 0), true, d), None);
/// ```
pub fn cheapest_insertion(
    walk: &[Position],
    first: Position,
    last: Position,
    front: bool,
    dist: impl Fn(Position, Position) -> i64,
) -> Option<Insertion> {
    let mut best: Option<Insertion> = None;
    for index in usize::from(!front)..=walk.len() {
        let before = index.checked_sub(1).map(|i| walk[i]);
        let after = walk.get(index).copied();
        for reversed in [false, true] {
            let (head, tail) = if reversed {
                (last, first)
            } else {
                (first, last)
            };
            let added = match (before, after) {
                (Some(a), Some(b)) => dist(a, head) + dist(tail, b) - dist(a, b),
                (Some(a), None) => dist(a, head),
                (None, Some(b)) => dist(tail, b),
                (None, None) => return None,
            };
            if best.is_none_or(|b| added < b.added) {
                best = Some(Insertion {
                    index,
                    reversed,
                    added,
                });
            }
        }
    }
    best
}

/// Shortens the open tour `tour` (its first cell stays first) by 2-opt and Or-opt moves until
/// neither finds an improvement; `dist` gives the time between two cells and is asked only
/// about cells near each other in the plane or in the tour, each pair once.
///
/// Each cell's moves are tried with its nearest cells; a cell is looked at again only when a
/// move changed one of its tour edges ("don't look bits").
///
/// ```
/// use oprc::planning::{improve_open_tour, octile};
/// // From (5, 0) on a strip: going to (6, 0) first saves going back across.
/// let mut tour = vec![(5, 0), (4, 0), (2, 0), (1, 0), (6, 0)];
/// improve_open_tour(&mut tour, &mut |a, b| octile(a, b));
/// assert_eq!(tour, vec![(5, 0), (6, 0), (4, 0), (2, 0), (1, 0)]);
/// ```
pub fn improve_open_tour(
    tour: &mut Vec<Position>,
    dist: &mut impl FnMut(Position, Position) -> Time,
) {
    if tour.len() < 3 {
        return;
    }
    let mut search = LocalSearch::new(tour.clone(), dist);
    search.run();
    *tour = search
        .tour
        .iter()
        .map(|&id| search.cells[id as usize])
        .collect();
}

/// [`improve_open_tour`], then iterated local search
/// (<https://en.wikipedia.org/wiki/Iterated_local_search>): `kicks` times, a double-bridge
/// move (two adjacent runs of the tour trade places, which 2-opt and Or-opt cannot undo;
/// runs of up to eight cells, every other time of any length), the local search
/// again from the cells whose edges changed only, and the result kept when the tour got no
/// longer. A kick costs only the area it touches, not a pass over the whole tour, so
/// hundreds stay cheap; the kicks are drawn from a fixed pseudo-random sequence started at
/// `seed`: the same tour every run.
///
/// ```
/// use oprc::planning::{iterated_open_tour, octile};
/// let mut tour = vec![(0, 0), (3, 0), (1, 0), (4, 0), (2, 0), (5, 0), (6, 0), (7, 0), (8, 0)];
/// iterated_open_tour(&mut tour, &mut |a, b| octile(a, b), 50, 1);
/// assert_eq!(tour, vec![(0, 0), (1, 0), (2, 0), (3, 0), (4, 0), (5, 0), (6, 0), (7, 0), (8, 0)]);
/// ```
pub fn iterated_open_tour(
    tour: &mut Vec<Position>,
    dist: &mut impl FnMut(Position, Position) -> Time,
    kicks: usize,
    seed: u64,
) {
    if tour.len() < 3 {
        return;
    }
    let mut search = LocalSearch::new(tour.clone(), dist);
    search.run();
    let n = search.tour.len();
    if n >= 4 {
        let mut length = search.length();
        let mut rng = rng::seeded(seed, Stream::Policy);
        let mut next = |m: usize| rng::uniform_below(&mut rng, m as u64) as usize;
        for kick in 0..kicks {
            // Every other kick trades runs of any length, for the tour's coarse shape.
            let span = if kick % 2 == 1 { n } else { KICK_SPAN };
            // tour[a..b] and tour[b..c] trade places; the first cell stays first.
            let a = 1 + next(n - 2);
            let b = a + 1 + next(span.min(n - 1 - a));
            if b >= n {
                continue;
            }
            let c = b + 1 + next(span.min(n - b));
            let saved = (search.tour.clone(), search.at.clone());
            let mut kicked = search.tour[..a].to_vec();
            kicked.extend_from_slice(&search.tour[b..c]);
            kicked.extend_from_slice(&search.tour[a..b]);
            kicked.extend_from_slice(&search.tour[c..]);
            search.tour = kicked;
            for (i, &id) in search.tour.iter().enumerate() {
                search.at[id as usize] = i as u32;
            }
            let mut ends = vec![search.tour[a - 1]];
            for i in [a, a + c - b - 1, a + c - b, c - 1] {
                ends.push(search.tour[i]);
            }
            ends.extend(search.tour.get(c).copied());
            search.wake(&ends);
            search.run();
            let kicked_length = search.length();
            if kicked_length <= length {
                length = kicked_length;
            } else {
                (search.tour, search.at) = saved;
            }
        }
    }
    *tour = search
        .tour
        .iter()
        .map(|&id| search.cells[id as usize])
        .collect();
}

/// The longest run a local kick of [`iterated_open_tour`] moves.
const KICK_SPAN: usize = 8;

/// A 2-opt move: the stretch `tour[lo..=hi]` to reverse, the two edges it adds and the two it
/// removes (a zero-length self-edge where the tour's end leaves only one).
type Reversal = (usize, usize, [(u32, u32); 2], [(u32, u32); 2]);

struct LocalSearch<'d, D> {
    /// Cells by id (their index in the first tour).
    cells: Vec<Position>,
    /// Ids in tour order.
    tour: Vec<u32>,
    /// Tour index of each id.
    at: Vec<u32>,
    /// Per id, the ids of its nearest cells in the plane, nearest first.
    near: Vec<Vec<u32>>,
    /// Ground times by cell pair; Fx hashing, far cheaper than SipHash for integer keys that
    /// are not attacker-chosen.
    memo: FxHashMap<u64, i64>,
    dist: &'d mut D,
    queue: VecDeque<u32>,
    queued: Vec<bool>,
}

impl<'d, D: FnMut(Position, Position) -> Time> LocalSearch<'d, D> {
    fn new(cells: Vec<Position>, dist: &'d mut D) -> LocalSearch<'d, D> {
        let n = cells.len();
        let mut search = LocalSearch {
            tour: (0..n as u32).collect(),
            at: (0..n as u32).collect(),
            near: Vec::new(),
            memo: FxHashMap::default(),
            dist,
            queue: (0..n as u32).collect(),
            queued: vec![true; n],
            cells,
        };
        search.near = nearest_cells(&search.cells);
        search
    }

    fn d(&mut self, a: u32, b: u32) -> i64 {
        if a == b {
            return 0;
        }
        let key = u64::from(a.min(b)) << 32 | u64::from(a.max(b));
        if let Some(&t) = self.memo.get(&key) {
            return t;
        }
        let t = (self.dist)(self.cells[a as usize], self.cells[b as usize]);
        let t = i64::try_from(t).unwrap_or(i64::MAX / 4).min(i64::MAX / 4);
        self.memo.insert(key, t);
        t
    }

    /// The length of the tour as it stands.
    fn length(&mut self) -> i64 {
        let mut sum = 0;
        for i in 1..self.tour.len() {
            sum += self.d(self.tour[i - 1], self.tour[i]);
        }
        sum
    }

    fn wake(&mut self, ids: &[u32]) {
        for &id in ids {
            if !self.queued[id as usize] {
                self.queued[id as usize] = true;
                self.queue.push_back(id);
            }
        }
    }

    fn run(&mut self) {
        let mut budget = MOVES_PER_CELL * self.tour.len();
        while let Some(a) = self.queue.pop_front() {
            self.queued[a as usize] = false;
            while budget > 0 && (self.two_opt(a) || self.or_opt(a)) {
                budget -= 1;
            }
        }
    }

    /// Reverses `tour[lo..=hi]` and wakes the ends of the edges that changed.
    fn reverse(&mut self, lo: usize, hi: usize) {
        let mut ends = vec![self.tour[lo], self.tour[hi]];
        ends.extend(lo.checked_sub(1).map(|i| self.tour[i]));
        ends.extend(self.tour.get(hi + 1).copied());
        self.tour[lo..=hi].reverse();
        for i in lo..=hi {
            self.at[self.tour[i] as usize] = i as u32;
        }
        self.wake(&ends);
    }

    /// How much replacing the `removed` tour edges by the `added` ones changes the tour's
    /// length, when it shortens it. Exact distances of new edges are looked up only when their
    /// octile lower bounds leave room for a gain: most candidate edges across an obstacle
    /// never need a search.
    fn gain(&mut self, added: &[(u32, u32)], removed: &[(u32, u32)]) -> Option<i64> {
        let removed: i64 = removed.iter().map(|&(a, b)| self.d(a, b)).sum();
        let bound: i64 = added
            .iter()
            .map(|&(a, b)| octile(self.cells[a as usize], self.cells[b as usize]) as i64)
            .sum();
        if bound >= removed {
            return None;
        }
        let delta = added.iter().map(|&(a, b)| self.d(a, b)).sum::<i64>() - removed;
        (delta < 0).then_some(delta)
    }

    /// A 2-opt move that gives the cell `a` one of its nearest cells as a tour neighbour,
    /// applied if it shortens the tour.
    fn two_opt(&mut self, a: u32) -> bool {
        let i = self.at[a as usize] as usize;
        // A move gives a a new edge to c; it can only pay when that edge is shorter than the
        // edge of a's it replaces, and the nearest cells come first, so the scan stops at the
        // first c as far as a's longer edge (the last cell's end move replaces c's edge and is
        // always tried).
        let succ = self.tour.get(i + 1).copied();
        let pred = i.checked_sub(1).map(|k| self.tour[k]);
        let succ_edge = succ.map(|x| self.d(a, x));
        let pred_edge = pred.map(|x| self.d(x, a));
        let reach = match (succ_edge, pred_edge) {
            (None, _) => i64::MAX,
            (Some(x), p) => x.max(p.unwrap_or(0)),
        };
        for k in 0..self.near[a as usize].len() {
            let c = self.near[a as usize][k];
            if octile(self.cells[a as usize], self.cells[c as usize]) as i64 >= reach {
                break;
            }
            let j = self.at[c as usize] as usize;
            let t = |k: usize| self.tour[k];
            let next = |k: usize| self.tour.get(k + 1).copied();
            // Each candidate: the stretch to reverse, the edges it adds and removes.
            let mut moves: [Option<Reversal>; 2] = [None, None];
            // Replace a's edge to its successor.
            if let Some(succ) = next(i) {
                if j > i + 1 {
                    moves[0] = Some(match next(j) {
                        Some(x) => (i + 1, j, [(a, c), (succ, x)], [(a, succ), (c, x)]),
                        None => (i + 1, j, [(a, c), (a, a)], [(a, succ), (a, a)]),
                    });
                } else if j + 1 < i {
                    let after_c = t(j + 1);
                    moves[0] = Some((
                        j + 1,
                        i,
                        [(c, a), (after_c, succ)],
                        [(c, after_c), (a, succ)],
                    ));
                }
            } else if j + 1 < i {
                // a is last: reverse the tour's end from just after c.
                let after_c = t(j + 1);
                moves[0] = Some((j + 1, i, [(c, a), (a, a)], [(c, after_c), (a, a)]));
            }
            // Replace a's edge to its predecessor (the first cell never moves).
            if i >= 1 {
                let pred = t(i - 1);
                if j > i + 1 {
                    let before_c = t(j - 1);
                    moves[1] = Some((
                        i,
                        j - 1,
                        [(a, c), (pred, before_c)],
                        [(pred, a), (before_c, c)],
                    ));
                } else if j + 2 <= i && j >= 1 {
                    let before_c = t(j - 1);
                    moves[1] = Some((
                        j,
                        i - 1,
                        [(c, a), (before_c, pred)],
                        [(before_c, c), (pred, a)],
                    ));
                }
            }
            for (lo, hi, added, removed) in moves.into_iter().flatten() {
                if self.gain(&added, &removed).is_some() {
                    self.reverse(lo, hi);
                    return true;
                }
            }
        }
        false
    }

    /// Moves a run of one to three cells that begins or ends at `a` (either way round) to the
    /// best place next to one of its ends' nearest cells, if that shortens the tour.
    fn or_opt(&mut self, a: u32) -> bool {
        let n = self.tour.len();
        let i = self.at[a as usize] as usize;
        for len in 1..=3usize {
            for s in [Some(i), (i + 1).checked_sub(len)] {
                let Some(s) = s.filter(|&s| s >= 1 && s + len <= n) else {
                    continue;
                };
                if self.move_run(s, len) {
                    return true;
                }
                if len == 1 {
                    break;
                }
            }
        }
        false
    }

    fn move_run(&mut self, s: usize, len: usize) -> bool {
        let n = self.tour.len();
        let (first, last) = (self.tour[s], self.tour[s + len - 1]);
        let prev = self.tour[s - 1];
        let next = self.tour.get(s + len).copied();
        // What taking the run out saves; a place for it must cost less, and one of its new
        // edges joins the run to a nearby cell, so only cells nearer than that are tried.
        let saved = self.d(prev, first)
            + match next {
                Some(x) => self.d(last, x) - self.d(prev, x),
                None => 0,
            };
        if saved <= 0 {
            return false;
        }
        let mut best: Option<(i64, usize, bool)> = None;
        let cells = &self.cells;
        let within = |end: u32| {
            self.near[end as usize]
                .iter()
                .copied()
                .take_while(move |&c| {
                    (octile(cells[end as usize], cells[c as usize]) as i64) < saved
                })
        };
        let candidates: Vec<u32> = within(first).chain(within(last)).collect();
        for c in candidates {
            let j = self.at[c as usize] as usize;
            // Edges (j - 1, j) and (j, j + 1), outside the run and not the run's own edges.
            for e in [j.wrapping_sub(1), j] {
                if e >= n || (e + 1 >= s && e < s + len) {
                    continue;
                }
                let (p, q) = (self.tour[e], self.tour.get(e + 1).copied());
                for reversed in [false, true] {
                    let (head, tail) = if reversed {
                        (last, first)
                    } else {
                        (first, last)
                    };
                    // Unused slots are zero-length self-edges.
                    let (added, removed) = match (next, q) {
                        (Some(x), Some(q)) => (
                            [(prev, x), (p, head), (tail, q)],
                            [(prev, first), (last, x), (p, q)],
                        ),
                        (Some(x), None) => (
                            [(prev, x), (p, head), (p, p)],
                            [(prev, first), (last, x), (p, p)],
                        ),
                        (None, Some(q)) => (
                            [(p, head), (tail, q), (p, p)],
                            [(prev, first), (p, q), (p, p)],
                        ),
                        (None, None) => continue,
                    };
                    if let Some(delta) = self.gain(&added, &removed)
                        && best.is_none_or(|(b, _, _)| delta < b)
                    {
                        best = Some((delta, e, reversed));
                    }
                }
            }
        }
        let Some((_, e, reversed)) = best else {
            return false;
        };
        let mut ends = vec![prev, first, last, self.tour[e]];
        ends.extend(next);
        ends.extend(self.tour.get(e + 1).copied());
        let mut run: Vec<u32> = self.tour.drain(s..s + len).collect();
        if reversed {
            run.reverse();
        }
        let to = if e < s { e + 1 } else { e + 1 - len };
        self.tour.splice(to..to, run);
        for k in s.min(to)..(s.max(to) + len).min(n) {
            self.at[self.tour[k] as usize] = k as u32;
        }
        self.wake(&ends);
        true
    }
}

/// For each cell (by index), the indices of the cells nearest it in the plane.
fn nearest_cells(cells: &[Position]) -> Vec<Vec<u32>> {
    let mut sorted: Vec<(Position, u32)> = cells
        .iter()
        .enumerate()
        .map(|(i, &p)| (p, i as u32))
        .collect();
    sorted.sort_unstable();
    cells
        .iter()
        .enumerate()
        .map(|(i, &p)| {
            let mut others: Vec<(Position, u32)> = if cells.len() <= SMALL {
                sorted.clone()
            } else {
                ring_search(&sorted, p)
            };
            others.retain(|&(_, id)| id != i as u32);
            others.sort_by_key(|&(q, id)| (octile(p, q), id));
            if cells.len() > SMALL {
                others.truncate(NEIGHBOURS);
            }
            others.into_iter().map(|(_, id)| id).collect()
        })
        .collect()
}

/// Cells of the sorted `cells` within a growing square around `p`, until enough are found.
fn ring_search(sorted: &[(Position, u32)], p: Position) -> Vec<(Position, u32)> {
    let mut found = Vec::new();
    for r in 1..=6i32 {
        found.clear();
        // `sorted` is ordered by x then y, so each column of the square is one slice.
        for x in p.0 - r..=p.0 + r {
            let from = sorted.partition_point(|&(q, _)| q < (x, p.1 - r));
            let to = sorted.partition_point(|&(q, _)| q <= (x, p.1 + r));
            found.extend_from_slice(&sorted[from..to]);
        }
        if found.len() > NEIGHBOURS {
            return found;
        }
    }
    if found.len() < 3 {
        // An isolated cell: its nearest ones, wherever they are.
        return sorted.to_vec();
    }
    found
}
