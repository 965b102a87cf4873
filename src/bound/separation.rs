//! How far apart the Close cells lie: the minimum spanning forest of their 8-connected
//! components under walking distance (Kruskal, <https://en.wikipedia.org/wiki/Kruskal%27s_algorithm>,
//! over Mehlhorn's Voronoi edges, <https://doi.org/10.1016/0020-0190(88)90066-X>).
//!
//! A drone covers the cells of one Close component in a *run* of consecutive Low actions; to
//! go on to another component at walking distance d it lands on at least d − 1 cells that are
//! not new Close cells in between. The k cheapest edges of the minimum spanning tree, weighed
//! d − 1, are the fewest such landings that join the components into κ − k groups.

use crate::world::{DetailReq, Environment, Patch, Position};

/// The Close cells other than `start`, grouped into 8-connected components, and the weights
/// (walking distance − 1) of a minimum spanning tree of the components, ascending.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(super) struct CloseSeparation {
    /// κ, the number of components.
    pub components: usize,
    /// The κ − 1 tree weights, ascending (empty when κ ≤ 1).
    pub tree_weights: Vec<u64>,
}

/// Disjoint sets with path halving.
struct UnionFind(Vec<usize>);

impl UnionFind {
    fn find(&mut self, mut a: usize) -> usize {
        while self.0[a] != a {
            self.0[a] = self.0[self.0[a]];
            a = self.0[a];
        }
        a
    }
    /// Joins the sets of `a` and `b`; false when they were one already.
    fn union(&mut self, a: usize, b: usize) -> bool {
        let (a, b) = (self.find(a), self.find(b));
        self.0[a] = b;
        a != b
    }
}

/// Groups the Close cells of `env` other than `start` and weighs the tree that joins them.
///
/// The walking distance between two components is the fewest Low moves (8-connected, in
/// bounds) from a cell of one to a cell of the other. Computing it for every pair would be
/// quadratic; instead one breadth-first search from all Close cells at once labels each cell
/// with a nearest component, and every pair of neighbouring cells u, v with different labels
/// a, b offers the edge (a, b) of weight d(u) + 1 + d(v) moves. Mehlhorn's argument shows that
/// these edges join exactly the same groups as the full distance graph under every threshold
/// (each offered edge is a real walk, so no shorter than the distance; and a shortest walk
/// from a to b crosses labels through offered edges none longer than it), so Kruskal on them
/// gives the minimum spanning tree weights of the full graph.
pub(super) fn close_separation(env: &Environment, start: Position) -> CloseSeparation {
    let footprint = env.footprint();
    let grid = footprint.grid();
    let index = |p: Position| grid.index(p).expect("in-bounds cells are on the grid");
    let close: Vec<bool> = (0..grid.len())
        .map(|i| {
            let p = grid.position(i);
            p != start && env.patch(p) == Some(Patch(DetailReq::Close))
        })
        .collect();
    let is_close = |p: Position| close[index(p)];
    // Components of the Close cells, by depth-first search.
    let mut component = vec![usize::MAX; grid.len()];
    let mut components = 0;
    for &cell in footprint.positions() {
        if !is_close(cell) || component[index(cell)] != usize::MAX {
            continue;
        }
        component[index(cell)] = components;
        let mut stack = vec![cell];
        while let Some(p) = stack.pop() {
            for q in footprint.neighbors(p) {
                if is_close(q) && component[index(q)] == usize::MAX {
                    component[index(q)] = components;
                    stack.push(q);
                }
            }
        }
        components += 1;
    }
    if components <= 1 {
        return CloseSeparation {
            components,
            tree_weights: Vec::new(),
        };
    }
    // Multi-source breadth-first search: distance to and label of a nearest component.
    let mut distance = vec![u64::MAX; grid.len()];
    let mut queue = std::collections::VecDeque::new();
    for &cell in footprint.positions() {
        if component[index(cell)] != usize::MAX {
            distance[index(cell)] = 0;
            queue.push_back(cell);
        }
    }
    while let Some(p) = queue.pop_front() {
        let (dp, label) = (distance[index(p)], component[index(p)]);
        for q in footprint.neighbors(p) {
            if distance[index(q)] == u64::MAX {
                distance[index(q)] = dp + 1;
                component[index(q)] = label;
                queue.push_back(q);
            }
        }
    }
    // Mehlhorn's edges, each neighbour pair once, weighed in landings between the components.
    let mut edges = Vec::new();
    for &u in footprint.positions() {
        for (dx, dy) in [(1, 0), (0, 1), (1, 1), (1, -1)] {
            let v = (u.0 + dx, u.1 + dy);
            if !footprint.contains(v) {
                continue;
            }
            let (iu, iv) = (index(u), index(v));
            // Unreached cells (a map not connected from the start) offer nothing.
            if distance[iu] == u64::MAX || distance[iv] == u64::MAX {
                continue;
            }
            if component[iu] != component[iv] {
                edges.push((distance[iu] + distance[iv], component[iu], component[iv]));
            }
        }
    }
    edges.sort_unstable();
    let mut sets = UnionFind((0..components).collect());
    let tree_weights = edges
        .into_iter()
        .filter(|&(_, a, b)| sets.union(a, b))
        .map(|(weight, _, _)| weight)
        .collect();
    CloseSeparation {
        components,
        tree_weights,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::formats::env_file::parse;

    #[test]
    fn components_are_joined_by_their_walking_distance_less_one() {
        // Rows are y = 0, 1, 2. Close at (0,0) [the start: left out], (2,0), (3,1) (one
        // component with (2,0)), (6,0) and (6,2).
        let env = parse("HLHLLLH\nLLLHLLL\nLLLLLLH").unwrap();
        let separation = close_separation(&env, (0, 0));
        assert_eq!(separation.components, 3);
        // (3,1) to (6,0) or (6,2): 3 moves, 2 landings between; (6,0) to (6,2): 2 moves, 1.
        assert_eq!(separation.tree_weights, vec![1, 2]);
    }

    #[test]
    fn walking_goes_around_holes() {
        // Two Close cells 2 apart across a gap that must be walked around.
        let env = parse("HLH\nL L\nLLL").unwrap();
        let separation = close_separation(&env, (1, 0));
        assert_eq!(separation.components, 2);
        assert_eq!(separation.tree_weights, vec![1]);
        let around = parse("H H\nL L\nLLL").unwrap();
        let separation = close_separation(&around, (0, 1));
        // (0,0) → (0,1) → (1,2) → (2,1) → (2,0): 4 moves, 3 landings between.
        assert_eq!(separation.tree_weights, vec![3]);
    }
}
