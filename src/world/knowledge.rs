//! What the drones know of the environment (thesis section 2.1.3; docs/rules.md, *Knowledge*).

use std::sync::Arc;

use super::drone::{Altitude, DronePosition};
use super::environment::{DetailReq, Environment, Footprint, Patch, Position, block_around};

/// The state of knowledge about one footprint cell. Knowledge only moves forward:
/// `Unseen` → `Classified(Close)` → `FullyObserved`, or straight to `FullyObserved`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum PatchInfo {
    Unseen,
    /// Its requirement is known but it is not covered yet: a Close cell seen only from High.
    Classified(DetailReq),
    FullyObserved(Patch),
}

impl PatchInfo {
    pub fn is_fully_observed(self) -> bool {
        matches!(self, PatchInfo::FullyObserved(_))
    }
}

/// The partial map shared by all drones: the footprint with a [`PatchInfo`] per cell.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct EnvironmentInfo {
    footprint: Arc<Footprint>,
    /// Per grid slot; `Unseen` where out of bounds.
    cells: Vec<PatchInfo>,
    fully_observed: usize,
    classified: usize,
}

impl EnvironmentInfo {
    /// Nothing seen yet.
    pub fn unseen(footprint: Arc<Footprint>) -> EnvironmentInfo {
        let cells = vec![PatchInfo::Unseen; footprint.grid().len()];
        EnvironmentInfo {
            footprint,
            cells,
            fully_observed: 0,
            classified: 0,
        }
    }
    pub fn footprint(&self) -> &Footprint {
        &self.footprint
    }
    /// Knowledge of `pos`, or `None` when it is out of bounds.
    #[inline]
    pub fn get(&self, pos: Position) -> Option<PatchInfo> {
        let i = self.footprint.grid().index(pos)?;
        self.footprint.contains(pos).then_some(self.cells[i])
    }
    /// Every footprint cell with its knowledge, ordered by x, then y.
    pub fn cells(&self) -> impl Iterator<Item = (Position, PatchInfo)> + '_ {
        self.footprint
            .positions()
            .iter()
            .map(|&p| (p, self.cells[self.footprint.grid().index(p).unwrap_or(0)]))
    }
    pub fn fully_observed_count(&self) -> usize {
        self.fully_observed
    }
    /// Close cells seen from High but not yet covered.
    pub fn classified_count(&self) -> usize {
        self.classified
    }
    pub fn unseen_count(&self) -> usize {
        self.footprint.len() - self.fully_observed - self.classified
    }
    /// Whether every cell is FullyObserved: the coverage task is complete.
    pub fn is_complete(&self) -> bool {
        self.fully_observed == self.footprint.len()
    }

    /// Adds what a drone at `at` sees of `env`; returns how many cells became FullyObserved.
    pub fn observe(&mut self, env: &Environment, at: DronePosition) -> usize {
        let before = self.fully_observed;
        let grid = self.footprint.grid();
        match at.altitude {
            Altitude::Low => {
                if let Some(i) = grid.index(at.ground)
                    && self.footprint.contains(at.ground)
                {
                    self.see(i, env.detail_at(i), true);
                }
            }
            Altitude::High => {
                for p in block_around(at.ground) {
                    if let Some(i) = grid.index(p)
                        && self.footprint.contains(p)
                    {
                        self.see(i, env.detail_at(i), false);
                    }
                }
            }
        }
        self.fully_observed - before
    }

    #[inline]
    fn see(&mut self, i: usize, detail: DetailReq, low: bool) {
        let old = self.cells[i];
        let new = match (old, detail, low) {
            (PatchInfo::FullyObserved(_), _, _) => return,
            (_, _, true) | (_, DetailReq::Far, false) => PatchInfo::FullyObserved(Patch(detail)),
            (PatchInfo::Classified(_), DetailReq::Close, false) => return,
            (PatchInfo::Unseen, DetailReq::Close, false) => PatchInfo::Classified(DetailReq::Close),
        };
        if matches!(old, PatchInfo::Classified(_)) {
            self.classified -= 1;
        }
        match new {
            PatchInfo::FullyObserved(_) => self.fully_observed += 1,
            PatchInfo::Classified(_) => self.classified += 1,
            PatchInfo::Unseen => {}
        }
        self.cells[i] = new;
    }
}
