//! Team tours: once every drone has scanned its rows, the Close cells still to cover are
//! shared out afresh among the drones, so that their tours end together. Each drone's own
//! tour holds the cells it classified, and the drones end their scans at different times;
//! left alone, the one that ends first later steals the tail of another's tour and flies
//! across the map to it.
//!
//! The split is a local search on the latest finish (a min-max
//! [vehicle routing](https://en.wikipedia.org/wiki/Vehicle_routing_problem) problem with open
//! routes from where each drone will be free): starting from each drone's own tour, it
//! moves a run of consecutive cells off the drone that finishes last into the route of
//! another, next to one of the run's nearest cells or at the route's end, while that ends the
//! work sooner; after each move, the two routes are shortened by 2-opt and Or-opt. Once no
//! move pays, each route gets [`KICKS`] kicks of iterated local search
//! ([`crate::planning::iterated_open_tour`]) and the moves are tried again.
//!
//! The split is planned once, when the last drone's scan ends (again after a failure); a
//! drone's work then ends when the plan says, and a drone that still runs out of work steals
//! as before ([`super::work`]).

use super::close_tour::SEED;
use crate::planning::{GroundDistance, improve_open_tour, iterated_open_tour, octile};
use crate::world::{Footprint, Position, Time};

/// One drone's part of the team's tours.
#[derive(Clone, Debug)]
pub(super) struct Part {
    /// Where the drone will be when it is free for its route.
    pub start: Position,
    /// When that is.
    pub ready: Time,
    /// The cells it covers, in order.
    pub path: Vec<Position>,
}

/// The longest run of cells one move takes.
const MAX_RUN: usize = 12;

/// How many nearest cells of a run's ends are tried as its new neighbours.
const NEAR: usize = 10;

/// Kicks of iterated local search for each route once the split settles.
const KICKS: usize = 250;

/// At most this many moves, so one split stays cheap.
const MAX_MOVES: usize = 400;

/// Exact ground distances between the cells and starts of one split, by index in `points`,
/// each looked up once: the search asks for the same ones again and again.
struct Table<'a> {
    footprint: &'a Footprint,
    distance: &'a mut GroundDistance,
    points: Vec<Position>,
    times: Vec<Time>,
}

impl Table<'_> {
    /// The time between points `i` and `j`; unreachable ones far but finite.
    fn d(&mut self, i: u32, j: u32) -> i64 {
        let n = self.points.len();
        let (i, j) = (i as usize, j as usize);
        if self.times[i * n + j] == Time::MAX {
            let t = self
                .distance
                .between(self.footprint, self.points[i], self.points[j])
                .min(1 << 40);
            self.times[i * n + j] = t;
            self.times[j * n + i] = t;
        }
        self.times[i * n + j] as i64
    }

    /// The octile distance between points `i` and `j`, a lower bound on [`Table::d`].
    fn octile(&self, i: u32, j: u32) -> i64 {
        octile(self.points[i as usize], self.points[j as usize]) as i64
    }

    fn id(&self, p: Position) -> u32 {
        self.points.binary_search(&p).unwrap_or(0) as u32
    }
}

/// A part while the search runs: its start and route as indices into [`Table::points`].
struct Route {
    start: u32,
    ready: i64,
    path: Vec<u32>,
}

/// Shares the cells of `parts` out among them again so that the latest `ready` plus route
/// time is as small as the local search finds; every cell stays in exactly one part. A
/// single part's route is only shortened (a lone drone's last tour gets the kicks too).
pub(super) fn balance(footprint: &Footprint, distance: &mut GroundDistance, parts: &mut [Part]) {
    let cells: Vec<Position> = parts.iter().flat_map(|p| p.path.iter().copied()).collect();
    if cells.is_empty() {
        return;
    }
    let mut points: Vec<Position> = cells
        .iter()
        .copied()
        .chain(parts.iter().map(|p| p.start))
        .collect();
    points.sort_unstable();
    points.dedup();
    let n = points.len();
    let mut table = Table {
        footprint,
        distance,
        times: vec![Time::MAX; n * n],
        points,
    };
    let mut routes: Vec<Route> = parts
        .iter()
        .map(|p| Route {
            start: table.id(p.start),
            ready: p.ready as i64,
            path: p.path.iter().map(|&c| table.id(c)).collect(),
        })
        .collect();
    // Each cell's nearest cells by octile distance, nearest first (ties to the lower).
    let mut ids: Vec<u32> = routes.iter().flat_map(|r| r.path.iter().copied()).collect();
    ids.sort_unstable();
    let mut near: Vec<Vec<u32>> = vec![Vec::new(); n];
    for &c in &ids {
        let mut others: Vec<(i64, u32)> = ids
            .iter()
            .filter(|&&q| q != c)
            .map(|&q| (table.octile(c, q), q))
            .collect();
        others.sort_unstable();
        others.truncate(NEAR);
        near[c as usize] = others.into_iter().map(|(_, q)| q).collect();
    }
    for route in &mut routes {
        polish(route, &mut table);
    }
    let mut finish: Vec<i64> = routes
        .iter()
        .map(|r| r.ready + length(r, &mut table))
        .collect();
    // Where each cell is: its route and its index there.
    let mut owner = vec![(usize::MAX, 0usize); n];
    for round in 0..2 {
        for _ in 0..MAX_MOVES {
            for (b, route) in routes.iter().enumerate() {
                for (k, &c) in route.path.iter().enumerate() {
                    owner[c as usize] = (b, k);
                }
            }
            let Some(a) = (0..routes.len()).max_by_key(|&a| (finish[a], std::cmp::Reverse(a)))
            else {
                break;
            };
            let Some(m) = best_move(&routes, a, &finish, &near, &owner, &mut table) else {
                break;
            };
            let mut run: Vec<u32> = routes[a].path.drain(m.from..m.from + m.len).collect();
            if m.reversed {
                run.reverse();
            }
            let b = m.to_route;
            routes[b].path.splice(m.to_index..m.to_index, run);
            for k in [a, b] {
                polish(&mut routes[k], &mut table);
                finish[k] = routes[k].ready + length(&routes[k], &mut table);
            }
        }
        if round == 0 {
            for (k, route) in routes.iter_mut().enumerate() {
                polish_kicked(route, &mut table, KICKS);
                finish[k] = route.ready + length(route, &mut table);
            }
        }
    }
    for (part, route) in parts.iter_mut().zip(&routes) {
        part.path = route
            .path
            .iter()
            .map(|&c| table.points[c as usize])
            .collect();
    }
}

/// A run of `len` cells from index `from` of the route that finishes last, to be inserted
/// (reversed or not) before index `to_index` of route `to_route`.
struct Move {
    from: usize,
    len: usize,
    to_route: usize,
    to_index: usize,
    reversed: bool,
}

/// The move off route `a` that lowers the later of its finish and the receiver's the most
/// (ties to the one adding the least time in all), if any ends the work sooner than
/// `finish[a]`. A run goes next to one of the nearest cells of its ends that another route
/// holds, or at the end of another route.
fn best_move(
    routes: &[Route],
    a: usize,
    finish: &[i64],
    near: &[Vec<u32>],
    owner: &[(usize, usize)],
    table: &mut Table<'_>,
) -> Option<Move> {
    let path = &routes[a].path;
    let n = path.len();
    // The places next to each cell's nearest cells in other routes.
    let places: Vec<Vec<(usize, usize)>> = path
        .iter()
        .map(|&c| {
            let mut list = Vec::new();
            for &q in &near[c as usize] {
                let (b, k) = owner[q as usize];
                if b != a && b != usize::MAX {
                    list.push((b, k));
                    list.push((b, k + 1));
                }
            }
            list.sort_unstable();
            list.dedup();
            list
        })
        .collect();
    let ends: Vec<(usize, usize)> = (0..routes.len())
        .filter(|&b| b != a)
        .map(|b| (b, routes[b].path.len()))
        .collect();
    // A run adds at least its inner time to the receiver (the triangle inequality).
    let floor = ends.iter().map(|&(b, _)| finish[b]).min()?;
    let mut best: Option<((i64, i64), Move)> = None;
    for from in 0..n {
        let prev = if from == 0 {
            routes[a].start
        } else {
            path[from - 1]
        };
        let mut inner = 0;
        for len in 1..=MAX_RUN.min(n - from) {
            let last = from + len - 1;
            if len > 1 {
                inner += table.d(path[last - 1], path[last]);
            }
            let limit = best.as_ref().map_or(finish[a], |(k, _)| k.0);
            if floor + inner > limit {
                break;
            }
            let (head, tail) = (path[from], path[last]);
            let after = path
                .get(last + 1)
                .map_or(0, |&x| table.d(tail, x) - table.d(prev, x));
            let removed = table.d(prev, head) + inner + after;
            let kept = finish[a] - removed;
            if kept > limit {
                continue;
            }
            let candidates = places[from].iter().chain(&places[last]).chain(&ends);
            for &(b, k) in candidates {
                let route = &routes[b];
                let p = if k == 0 {
                    route.start
                } else {
                    route.path[k - 1]
                };
                let q = route.path.get(k).copied();
                let pq = q.map_or(0, |q| table.d(p, q));
                for reversed in [false, true] {
                    let (first, end) = if reversed { (tail, head) } else { (head, tail) };
                    // Octile distances first: exact ones (a search round the footprint's
                    // gaps) only for places that might pay.
                    let limit = best.as_ref().map_or(finish[a], |(k, _)| k.0);
                    let bound =
                        table.octile(p, first) + inner + q.map_or(0, |q| table.octile(end, q)) - pq;
                    if kept.max(finish[b] + bound) > limit {
                        continue;
                    }
                    let added = table.d(p, first) + inner + q.map_or(0, |q| table.d(end, q)) - pq;
                    let later = kept.max(finish[b] + added);
                    let key = (later, added - removed);
                    if later < finish[a] && best.as_ref().is_none_or(|(k, _)| key < *k) {
                        let m = Move {
                            from,
                            len,
                            to_route: b,
                            to_index: k,
                            reversed,
                        };
                        best = Some((key, m));
                    }
                }
            }
        }
    }
    best.map(|(_, m)| m)
}

/// Shortens `route` by 2-opt and Or-opt, its start fixed.
fn polish(route: &mut Route, table: &mut Table<'_>) {
    polish_kicked(route, table, 0);
}

/// [`polish`], then `kicks` rounds of iterated local search ([`iterated_open_tour`]).
fn polish_kicked(route: &mut Route, table: &mut Table<'_>, kicks: usize) {
    if route.path.len() < 2 {
        return;
    }
    let mut tour: Vec<Position> = Vec::with_capacity(route.path.len() + 1);
    tour.push(table.points[route.start as usize]);
    let lead = route.path.contains(&route.start);
    tour.extend(
        route
            .path
            .iter()
            .filter(|&&c| c != route.start)
            .map(|&c| table.points[c as usize]),
    );
    let mut d = |p, q| {
        let (i, j) = (table.id(p), table.id(q));
        table.d(i, j) as Time
    };
    if kicks == 0 {
        improve_open_tour(&mut tour, &mut d);
    } else {
        iterated_open_tour(&mut tour, &mut d, kicks, SEED);
    }
    let mut path: Vec<u32> = tour.iter().map(|&p| table.id(p)).collect();
    if !lead {
        path.remove(0);
    }
    route.path = path;
}

/// The time to fly `route` from its start.
fn length(route: &Route, table: &mut Table<'_>) -> i64 {
    let mut here = route.start;
    let mut sum = 0;
    for &c in &route.path {
        sum += table.d(here, c);
        here = c;
    }
    sum
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::formats::env_file::parse;

    #[test]
    fn a_drone_left_without_cells_takes_the_far_end_of_anothers_route() {
        let row = "L".repeat(30);
        let env = parse(&[row.as_str(); 5].join("\n")).unwrap();
        let cells: Vec<Position> = (1..=20).map(|x| (x, 2)).collect();
        let mut parts = vec![
            Part {
                start: (0, 2),
                ready: 0,
                path: cells.clone(),
            },
            Part {
                start: (22, 2),
                ready: 30,
                path: Vec::new(),
            },
        ];
        let mut distance = GroundDistance::new();
        balance(env.footprint(), &mut distance, &mut parts);
        // 200 steps for the first drone alone; split after x = 12, both finish at 120 (the
        // second: 30 ready, 20 to x = 20, 70 on to x = 13).
        let mut all: Vec<Position> = parts.iter().flat_map(|p| p.path.clone()).collect();
        all.sort_unstable();
        assert_eq!(all, cells);
        assert_eq!(parts[0].path, (1..=12).map(|x| (x, 2)).collect::<Vec<_>>());
        assert_eq!(
            parts[1].path,
            (13..=20).rev().map(|x| (x, 2)).collect::<Vec<_>>()
        );
    }
}
