//! Spanning Tree Coverage paths (Gabriely & Rimon, thesis section 1.1.1): a spanning tree over
//! the coarse grid of 2×2 blocks, circumnavigated counter-clockwise so that every cell of every
//! block is visited in turn.
//!
//! Two adaptations to this world:
//!
//! - **Partial blocks.** A map is rarely made of whole 2×2 blocks. Every block with at least one
//!   in-bounds cell is a node; the circumnavigation is computed over all four sub-cells of each
//!   block as if they were free, and the out-of-bounds ones are then dropped from the sequence.
//!   Whoever follows the sequence moves between consecutive cells by a shortest ground path
//!   ([`ground_time`]), which routes around what was dropped.
//! - **8-connected maps.** Two in-bounds cells that touch only at a corner keep a map connected
//!   but may leave its blocks 4-disconnected. Empty blocks (no in-bounds cell) are therefore
//!   nodes too, at a high edge weight, so Kruskal's algorithm uses them only to join parts that
//!   no non-empty block joins; empty blocks left as leaves are pruned. They contribute no cell to
//!   the sequence, only an order.

use pathfinding::undirected::kruskal::kruskal_indices;

use super::distance::ground_path;
use crate::world::{Footprint, Position, Time};

/// The sides of a block, each named by the sub-cell it starts from when going
/// counter-clockwise: South (SW→SE), East (SE→NE), North (NE→NW), West (NW→SW).
const SIDE_OFFSETS: [(i32, i32); 4] = [(0, -1), (1, 0), (0, 1), (-1, 0)];
/// Sub-cells of a block counter-clockwise from South-West: SW, SE, NE, NW.
const SUB_OFFSETS: [(i32, i32); 4] = [(0, 0), (1, 0), (1, 1), (0, 1)];

/// The coarse grid of 2×2 blocks laid over a footprint.
#[derive(Clone, Debug)]
pub struct BlockGrid {
    /// The South-West cell of block 0.
    origin: Position,
    width: i32,
    height: i32,
    /// In-bounds cells of each block (0 to 4).
    cells: Vec<u8>,
}

impl BlockGrid {
    /// Blocks over `footprint`, shifted by `alignment` (each 0 or 1) cells West and South of the
    /// footprint's bounding box, so that the four alignments give the four ways of pairing cells.
    pub fn new(footprint: &Footprint, alignment: (i32, i32)) -> BlockGrid {
        let grid = footprint.grid();
        let origin = (grid.origin().0 - alignment.0, grid.origin().1 - alignment.1);
        let width = (grid.width() + alignment.0 + 1) / 2;
        let height = (grid.height() + alignment.1 + 1) / 2;
        let mut blocks = BlockGrid {
            origin,
            width,
            height,
            cells: vec![0; (width * height) as usize],
        };
        for &p in footprint.positions() {
            let b = blocks.block_of(p);
            blocks.cells[b] += 1;
        }
        blocks
    }

    /// Number of blocks (empty ones included).
    pub fn len(&self) -> usize {
        self.cells.len()
    }
    pub fn is_empty(&self) -> bool {
        self.cells.is_empty()
    }
    /// In-bounds cells of `block`.
    pub fn cells_in(&self, block: usize) -> u32 {
        u32::from(self.cells[block])
    }

    /// The block holding `pos`, which must lie inside the footprint's bounding box.
    pub fn block_of(&self, (x, y): Position) -> usize {
        let bx = (x - self.origin.0).div_euclid(2);
        let by = (y - self.origin.1).div_euclid(2);
        (by * self.width + bx) as usize
    }

    /// Which sub-cell (0 SW, 1 SE, 2 NE, 3 NW) of its block `pos` is.
    pub fn sub_index(&self, (x, y): Position) -> usize {
        let sx = (x - self.origin.0).rem_euclid(2);
        let sy = (y - self.origin.1).rem_euclid(2);
        match (sx, sy) {
            (0, 0) => 0,
            (1, 0) => 1,
            (1, _) => 2,
            _ => 3,
        }
    }

    /// Sub-cell `k` (0 SW, 1 SE, 2 NE, 3 NW) of `block`.
    pub fn sub_cell(&self, block: usize, k: usize) -> Position {
        let (bx, by) = (block as i32 % self.width, block as i32 / self.width);
        let (dx, dy) = SUB_OFFSETS[k % 4];
        (self.origin.0 + 2 * bx + dx, self.origin.1 + 2 * by + dy)
    }

    /// The block across side `side` (0 S, 1 E, 2 N, 3 W) of `block`, if inside the grid.
    pub fn across(&self, block: usize, side: usize) -> Option<usize> {
        let (bx, by) = (block as i32 % self.width, block as i32 / self.width);
        let (dx, dy) = SIDE_OFFSETS[side];
        let (nx, ny) = (bx + dx, by + dy);
        (nx >= 0 && ny >= 0 && nx < self.width && ny < self.height)
            .then(|| (ny * self.width + nx) as usize)
    }
}

/// A rooted forest over the blocks: each block's children, by the side they lie across.
#[derive(Clone, Debug)]
pub struct BlockForest {
    pub children: Vec<[Option<usize>; 4]>,
}

impl BlockForest {
    /// No edges at all.
    pub fn empty(blocks: usize) -> BlockForest {
        BlockForest {
            children: vec![[None; 4]; blocks],
        }
    }

    /// Makes `child` a child of `parent`; they must be side neighbours.
    pub fn attach(&mut self, grid: &BlockGrid, parent: usize, child: usize) {
        if let Some(side) = (0..4).find(|&s| grid.across(parent, s) == Some(child)) {
            self.children[parent][side] = Some(child);
        }
    }
}

/// How cheaply the drones cross between two side-neighbour blocks: both facing pairs of
/// sub-cells in bounds is best; a block without any cell is worst (used only to connect).
fn edge_class(footprint: &Footprint, grid: &BlockGrid, a: usize, side: usize, b: usize) -> u32 {
    match (grid.cells_in(a), grid.cells_in(b)) {
        (0, 0) => return 5,
        (0, _) | (_, 0) => return 4,
        _ => {}
    }
    // Facing pairs across `side`: (a's sub `side`, b's sub opposite it) and the next pair.
    let pairs = [(side, (side + 3) % 4), ((side + 1) % 4, (side + 2) % 4)];
    let open = pairs
        .iter()
        .filter(|&&(sa, sb)| {
            footprint.contains(grid.sub_cell(a, sa)) && footprint.contains(grid.sub_cell(b, sb))
        })
        .count();
    3 - open as u32
}

/// The STC spanning tree over `grid`, rooted at the block of `root_cell`: Kruskal's minimum
/// spanning tree (pathfinding's `kruskal_indices`) under `edge_class` weights (crossings
/// where both facing pairs of sub-cells are in bounds first), with North–South edges
/// preferred on ties (long straight runs, thesis section 1.1.1), oriented
/// from the root, with subtrees that hold no in-bounds cell pruned.
///
/// ```
/// use oprc::formats::env_file::parse;
/// use oprc::planning::spanning_tree::{BlockGrid, spanning_tree};
/// let env = parse("LLLL\nLLLL\nLLLL\nLLLL").unwrap();
/// let grid = BlockGrid::new(env.footprint(), (0, 0));
/// let tree = spanning_tree(env.footprint(), &grid, (0, 0));
/// let edges: usize = tree.children.iter().map(|c| c.iter().flatten().count()).sum();
/// assert_eq!(edges, 3); // four blocks
/// ```
pub fn spanning_tree(footprint: &Footprint, grid: &BlockGrid, root_cell: Position) -> BlockForest {
    let n = grid.len();
    let mut edges = Vec::with_capacity(2 * n);
    for a in 0..n {
        // East (side 1) and North (side 2) neighbours give every edge once.
        for (side, tie) in [(2, 0u32), (1, 1)] {
            if let Some(b) = grid.across(a, side) {
                let class = edge_class(footprint, grid, a, side, b);
                edges.push((a, b, (class, tie, a)));
            }
        }
    }
    let mut adjacent = vec![Vec::new(); n];
    for (a, b, _) in kruskal_indices(n, &edges) {
        adjacent[a].push(b);
        adjacent[b].push(a);
    }
    let root = grid.block_of(root_cell);
    // Orient from the root (depth-first order, so children come after their parents).
    let mut order = vec![root];
    let mut parent = vec![usize::MAX; n];
    parent[root] = root;
    let mut i = 0;
    while i < order.len() {
        let a = order[i];
        i += 1;
        for &b in &adjacent[a] {
            if parent[b] == usize::MAX {
                parent[b] = a;
                order.push(b);
            }
        }
    }
    // Cells held by each subtree, leaves first, so empty subtrees can be dropped.
    let mut held: Vec<u32> = (0..n).map(|b| grid.cells_in(b)).collect();
    for &b in order.iter().rev() {
        if b != root {
            held[parent[b]] += held[b];
        }
    }
    let mut tree = BlockForest::empty(n);
    for &b in &order {
        if b != root && held[b] > 0 {
            tree.attach(grid, parent[b], b);
        }
    }
    tree
}

/// The in-bounds cells met when circumnavigating the tree of `forest` rooted at `root`
/// counter-clockwise, starting at sub-cell `start` (0 SW, 1 SE, 2 NE, 3 NW) of the root. On
/// whole blocks consecutive cells are side neighbours and every cell of the tree comes once;
/// the sequence ends beside where it started.
///
/// ```
/// use oprc::formats::env_file::parse;
/// use oprc::planning::spanning_tree::{BlockGrid, circumnavigate, spanning_tree};
/// let env = parse("LLLL\nLLLL").unwrap();
/// let grid = BlockGrid::new(env.footprint(), (0, 0));
/// let tree = spanning_tree(env.footprint(), &grid, (0, 0));
/// let tour = circumnavigate(env.footprint(), &grid, &tree, 0, 0);
/// assert_eq!(tour, [(0, 0), (1, 0), (2, 0), (3, 0), (3, 1), (2, 1), (1, 1), (0, 1)]);
/// ```
pub fn circumnavigate(
    footprint: &Footprint,
    grid: &BlockGrid,
    forest: &BlockForest,
    root: usize,
    start: usize,
) -> Vec<Position> {
    struct Frame {
        block: usize,
        /// The sub-cell the frame entered at.
        first: usize,
        /// Sides done so far.
        done: usize,
        /// Sides to go around: 4 at the root, 3 elsewhere (the fourth faces the parent).
        sides: usize,
    }
    let mut out = Vec::new();
    let mut emit = |p: Position| {
        if footprint.contains(p) {
            out.push(p);
        }
    };
    emit(grid.sub_cell(root, start));
    let mut stack = vec![Frame {
        block: root,
        first: start,
        done: 0,
        sides: 4,
    }];
    while let Some(top) = stack.last_mut() {
        if top.done == top.sides {
            stack.pop();
            if let Some(parent) = stack.last_mut() {
                // Back from the child across the parent's current side: on to its next sub-cell.
                if parent.done < 3 {
                    emit(grid.sub_cell(parent.block, parent.first + parent.done + 1));
                }
                parent.done += 1;
            }
            continue;
        }
        let side = (top.first + top.done) % 4;
        if let Some(child) = forest.children[top.block][side] {
            // Across side k the first sub-cell met is the child's (k + 3) mod 4.
            let first = (side + 3) % 4;
            emit(grid.sub_cell(child, first));
            stack.push(Frame {
                block: child,
                first,
                done: 0,
                sides: 3,
            });
        } else {
            if top.done < 3 {
                emit(grid.sub_cell(top.block, top.first + top.done + 1));
            }
            top.done += 1;
        }
    }
    out
}

/// Least time to fly at one altitude from `a` to `b` (10 per side step, 14 per corner step,
/// around out-of-bounds cells); `None` when `b` cannot be reached.
pub fn ground_time(footprint: &Footprint, a: Position, b: Position) -> Option<Time> {
    let (dx, dy) = ((a.0 - b.0).abs(), (a.1 - b.1).abs());
    match (dx.max(dy), dx.min(dy)) {
        (0, _) => Some(0),
        (1, 0) => Some(10),
        (1, 1) => Some(14),
        _ => ground_path(footprint, a, b)
            .map(|path| path.iter().map(|a| Time::from(a.duration())).sum()),
    }
}

/// The time one drone at `from` takes to visit `targets` in order at Low altitude, skipping
/// those it has already flown over (each path covers the cells it passes).
pub fn walk_time(footprint: &Footprint, from: Position, targets: &[Position]) -> Time {
    let grid = footprint.grid();
    let mut seen = vec![false; grid.len()];
    let mark = |seen: &mut Vec<bool>, p: Position| {
        if let Some(i) = grid.index(p) {
            seen[i] = true;
        }
    };
    mark(&mut seen, from);
    let (mut at, mut time) = (from, 0);
    for &t in targets {
        if grid.index(t).is_none_or(|i| seen[i]) {
            continue;
        }
        let (dx, dy) = ((at.0 - t.0).abs(), (at.1 - t.1).abs());
        if dx.max(dy) <= 1 {
            time += if dx + dy == 2 { 14 } else { 10 };
        } else if let Some(path) = ground_path(footprint, at, t) {
            let mut p = at;
            for action in path {
                let (hx, hy) = action.hop();
                p = (p.0 + hx, p.1 + hy);
                mark(&mut seen, p);
                time += Time::from(action.duration());
            }
        }
        mark(&mut seen, t);
        at = t;
    }
    time
}

/// The edges of `forest` as segments between block centres, each block's centre named by the
/// south-west corner of its north-east sub-cell (see `policy::Annotation::Edges`), parents
/// before children in block order.
pub fn tree_edges(grid: &BlockGrid, forest: &BlockForest) -> Vec<(Position, Position)> {
    let centre = |b: usize| grid.sub_cell(b, 2);
    forest
        .children
        .iter()
        .enumerate()
        .flat_map(|(parent, children)| {
            children
                .iter()
                .flatten()
                .map(move |&child| (centre(parent), centre(child)))
        })
        .collect()
}

/// The STC loop of `footprint` from `start` (its first cell), with the block alignment that
/// makes a single drone's walk of it shortest, and that alignment's grid and tree.
pub fn best_loop(
    footprint: &Footprint,
    start: Position,
) -> (Vec<Position>, BlockGrid, BlockForest) {
    let mut best: Option<(Time, Vec<Position>, BlockGrid, BlockForest)> = None;
    for alignment in [(0, 0), (1, 0), (0, 1), (1, 1)] {
        let grid = BlockGrid::new(footprint, alignment);
        let tree = spanning_tree(footprint, &grid, start);
        let tour = circumnavigate(
            footprint,
            &grid,
            &tree,
            grid.block_of(start),
            grid.sub_index(start),
        );
        let time = walk_time(footprint, start, &tour);
        if best.as_ref().is_none_or(|b| time < b.0) {
            best = Some((time, tour, grid, tree));
        }
    }
    let (_, tour, grid, tree) = best.expect("four alignments were tried");
    (tour, grid, tree)
}
