//! The true world: which cells are in bounds and how closely each must be seen
//! (thesis section 2.1.1).

use std::sync::Arc;

use serde::{Deserialize, Serialize};
use thiserror::Error;

/// A ground cell `(x, y)`: x grows East, y grows North.
pub type Position = (i32, i32);

/// The 8 offsets of a cell's neighbours: cardinal first, then intercardinal.
pub const NEIGHBOR_OFFSETS: [(i32, i32); 8] = [
    (0, 1),
    (0, -1),
    (1, 0),
    (-1, 0),
    (1, 1),
    (1, -1),
    (-1, 1),
    (-1, -1),
];

/// The 3×3 block centred on `p`, row by row (y, then x): what a drone High over `p` sees
/// (in bounds or not).
pub fn block_around((x, y): Position) -> impl Iterator<Item = Position> {
    (-1..=1).flat_map(move |dy| (-1..=1).map(move |dx| (x + dx, y + dy)))
}

/// How closely a cell must be seen before it counts as covered (`"close"` or `"far"` in a
/// generator spec).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DetailReq {
    /// Must be seen from Low altitude (`H`, "high scrutiny", in `.env` files).
    Close,
    /// Seeing it from either altitude covers it (`L` in `.env` files).
    Far,
}

/// One in-bounds cell of an [`Environment`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Patch(pub DetailReq);

impl Patch {
    pub fn detail(self) -> DetailReq {
        self.0
    }
}

/// The rectangle of positions a dense grid covers: the tight bounding box of a footprint.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Grid {
    origin: Position,
    width: i32,
    height: i32,
}

impl Grid {
    /// Minimum x and y of the grid.
    pub fn origin(&self) -> Position {
        self.origin
    }
    pub fn width(&self) -> i32 {
        self.width
    }
    pub fn height(&self) -> i32 {
        self.height
    }
    /// Number of grid slots (in bounds or not).
    pub fn len(&self) -> usize {
        (self.width as usize) * (self.height as usize)
    }
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// Dense index of `pos`, or `None` outside the rectangle.
    #[inline]
    pub fn index(&self, (x, y): Position) -> Option<usize> {
        let dx = x.wrapping_sub(self.origin.0);
        let dy = y.wrapping_sub(self.origin.1);
        if dx < 0 || dy < 0 || dx >= self.width || dy >= self.height {
            return None;
        }
        Some(dy as usize * self.width as usize + dx as usize)
    }
    /// Position of a dense index.
    pub fn position(&self, index: usize) -> Position {
        let w = self.width as usize;
        (
            self.origin.0 + (index % w) as i32,
            self.origin.1 + (index / w) as i32,
        )
    }
}

/// The set of in-bounds positions, known to policies from the start.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Footprint {
    grid: Grid,
    in_bounds: Vec<bool>,
    /// In-bounds positions ordered by x, then y (so the first is the default start).
    positions: Vec<Position>,
}

impl Footprint {
    pub fn grid(&self) -> Grid {
        self.grid
    }
    /// Number of in-bounds cells.
    pub fn len(&self) -> usize {
        self.positions.len()
    }
    pub fn is_empty(&self) -> bool {
        self.positions.is_empty()
    }
    #[inline]
    pub fn contains(&self, pos: Position) -> bool {
        self.grid.index(pos).is_some_and(|i| self.in_bounds[i])
    }
    /// In-bounds positions ordered by x, then y.
    pub fn positions(&self) -> &[Position] {
        &self.positions
    }
    /// oprc_env's start rule: the minimum in-bounds position ordered by x, then y.
    pub fn default_start(&self) -> Position {
        self.positions[0]
    }
    /// In-bounds neighbours of `pos` (8-connected, corners included).
    pub fn neighbors(&self, (x, y): Position) -> impl Iterator<Item = Position> + '_ {
        NEIGHBOR_OFFSETS
            .iter()
            .map(move |&(dx, dy)| (x + dx, y + dy))
            .filter(|&p| self.contains(p))
    }
    /// The cells of this footprint that `keep` accepts, on their own tight grid; `None` when
    /// it accepts none.
    ///
    /// ```
    /// use oprc::formats::env_file::parse;
    /// let env = parse("LLL\nLLL").unwrap();
    /// let left = env.footprint().restricted(|(x, _)| x == 0).unwrap();
    /// assert_eq!(left.positions(), &[(0, 0), (0, 1)]);
    /// assert_eq!((left.grid().width(), left.grid().height()), (1, 2));
    /// assert!(env.footprint().restricted(|_| false).is_none());
    /// ```
    pub fn restricted(&self, keep: impl Fn(Position) -> bool) -> Option<Footprint> {
        let positions: Vec<Position> = self
            .positions
            .iter()
            .copied()
            .filter(|&p| keep(p))
            .collect();
        let (min_x, max_x) = (positions.first()?.0, positions.last()?.0);
        let min_y = positions.iter().map(|p| p.1).min()?;
        let max_y = positions.iter().map(|p| p.1).max()?;
        let grid = Grid {
            origin: (min_x, min_y),
            width: max_x - min_x + 1,
            height: max_y - min_y + 1,
        };
        let mut in_bounds = vec![false; grid.len()];
        for &p in &positions {
            in_bounds[grid.index(p).expect("inside its own bounding box")] = true;
        }
        Some(Footprint {
            grid,
            in_bounds,
            positions,
        })
    }
    /// Number of in-bounds cells that 8-neighbour moves cannot reach from `start`.
    pub fn unreachable_from(&self, start: Position) -> usize {
        let Some(first) = self.grid.index(start).filter(|&i| self.in_bounds[i]) else {
            return self.len();
        };
        // A flood fill over dense indices: this runs for every scenario, so no allocation
        // per cell and no hashing.
        let mut seen = vec![false; self.grid.len()];
        let mut stack = vec![first];
        seen[first] = true;
        let mut reached = 0;
        while let Some(i) = stack.pop() {
            reached += 1;
            let (x, y) = self.grid.position(i);
            for (dx, dy) in NEIGHBOR_OFFSETS {
                if let Some(j) = self.grid.index((x + dx, y + dy))
                    && self.in_bounds[j]
                    && !seen[j]
                {
                    seen[j] = true;
                    stack.push(j);
                }
            }
        }
        self.len() - reached
    }
}

/// Most slots (in bounds or not) an environment's bounding box may hold: 10 000 × 10 000, the
/// largest map the generator draws.
pub const MAX_GRID_CELLS: usize = 100_000_000;

/// Why an environment cannot be used.
#[derive(Debug, Error, PartialEq, Eq)]
pub enum EnvError {
    #[error("the environment has no in-bounds cell")]
    NoCells,
    #[error(
        "the map's bounding box is {width} × {height} cells; at most {MAX_GRID_CELLS} are allowed"
    )]
    TooLarge { width: i64, height: i64 },
    #[error("start position ({}, {}) is out of bounds", .0.0, .0.1)]
    StartOutOfBounds(Position),
    #[error(
        "the environment is not connected: {unreachable} of its {cells} cells cannot be reached \
         from the start ({}, {}) by 8-neighbour moves",
        start.0,
        start.1
    )]
    Disconnected {
        unreachable: usize,
        cells: usize,
        start: Position,
    },
}

/// The true environment: a map from in-bounds positions to patches.
///
/// Stored densely over the tight bounding box of its footprint, so a lookup is an index.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Environment {
    footprint: Arc<Footprint>,
    /// Per grid slot; meaningless where out of bounds.
    details: Vec<DetailReq>,
}

impl Environment {
    /// Builds an environment from its patches; a position given twice keeps the last patch.
    ///
    /// ```
    /// use oprc::world::{DetailReq, Environment, Patch};
    /// let env = Environment::from_patches([((0, 0), Patch(DetailReq::Close)), ((1, 1), Patch(DetailReq::Far))]).unwrap();
    /// assert_eq!(env.footprint().len(), 2);
    /// assert_eq!(env.patch((1, 1)), Some(Patch(DetailReq::Far)));
    /// assert_eq!(env.patch((1, 0)), None);
    /// ```
    pub fn from_patches(
        patches: impl IntoIterator<Item = (Position, Patch)>,
    ) -> Result<Environment, EnvError> {
        let patches: Vec<(Position, Patch)> = patches.into_iter().collect();
        if patches.is_empty() {
            return Err(EnvError::NoCells);
        }
        let min_x = patches.iter().map(|(p, _)| p.0).min().unwrap_or(0);
        let max_x = patches.iter().map(|(p, _)| p.0).max().unwrap_or(0);
        let min_y = patches.iter().map(|(p, _)| p.1).min().unwrap_or(0);
        let max_y = patches.iter().map(|(p, _)| p.1).max().unwrap_or(0);
        let width = i64::from(max_x) - i64::from(min_x) + 1;
        let height = i64::from(max_y) - i64::from(min_y) + 1;
        // Stored densely: two far-apart cells would otherwise ask for width × height slots.
        if width * height > MAX_GRID_CELLS as i64 {
            return Err(EnvError::TooLarge { width, height });
        }
        let grid = Grid {
            origin: (min_x, min_y),
            width: width as i32,
            height: height as i32,
        };
        let mut in_bounds = vec![false; grid.len()];
        let mut details = vec![DetailReq::Far; grid.len()];
        for (pos, patch) in &patches {
            let i = grid.index(*pos).expect("inside its own bounding box");
            in_bounds[i] = true;
            details[i] = patch.0;
        }
        let mut positions: Vec<Position> = (0..grid.len())
            .filter(|&i| in_bounds[i])
            .map(|i| grid.position(i))
            .collect();
        positions.sort_unstable();
        Ok(Environment {
            footprint: Arc::new(Footprint {
                grid,
                in_bounds,
                positions,
            }),
            details,
        })
    }

    pub fn footprint(&self) -> &Footprint {
        &self.footprint
    }
    /// A shared handle on the footprint, for knowledge maps that must not see the patches.
    pub fn shared_footprint(&self) -> Arc<Footprint> {
        Arc::clone(&self.footprint)
    }
    pub fn grid(&self) -> Grid {
        self.footprint.grid
    }
    #[inline]
    pub fn patch(&self, pos: Position) -> Option<Patch> {
        let i = self.footprint.grid.index(pos)?;
        self.footprint.in_bounds[i].then(|| Patch(self.details[i]))
    }
    /// Detail requirement of a grid slot known to be in bounds.
    #[inline]
    pub(crate) fn detail_at(&self, index: usize) -> DetailReq {
        self.details[index]
    }
    /// Every in-bounds cell with its patch, ordered by x, then y.
    pub fn patches(&self) -> impl Iterator<Item = (Position, Patch)> + '_ {
        self.footprint
            .positions
            .iter()
            .map(|&p| (p, self.patch(p).expect("footprint positions are in bounds")))
    }
    /// Number of Close cells.
    pub fn close_count(&self) -> usize {
        self.patches()
            .filter(|(_, p)| p.0 == DetailReq::Close)
            .count()
    }
    /// Checks that `start` is in bounds and every cell is reachable from it (docs/rules.md,
    /// *The world*).
    pub fn validate(&self, start: Position) -> Result<(), EnvError> {
        if !self.footprint.contains(start) {
            return Err(EnvError::StartOutOfBounds(start));
        }
        match self.footprint.unreachable_from(start) {
            0 => Ok(()),
            unreachable => Err(EnvError::Disconnected {
                unreachable,
                cells: self.footprint.len(),
                start,
            }),
        }
    }
}
