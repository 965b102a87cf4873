//! What happened to each cell and each drone over a run, for inspection: when a cell was
//! first classified and covered and by which drone, and each drone's moves (its trail, its
//! busy and idle time, the cells it covered). Built alongside the re-simulation that makes
//! a [`Timeline`](super::Timeline), or step by step in a live session.
//!
//! Knowledge changes only when a drone observes: at deployment, and where a drone arrives
//! after an action (docs/rules.md). So after each visited step the [`Recorder`]
//! replays the observations of the drones waiting there, in the order the rules make them,
//! and notes whose observation changed a cell.

use std::sync::Arc;

use crate::world::{
    Action, Altitude, DetailReq, Drone, DronePosition, DroneStatus, Environment, Failure, Grid,
    Position, Time, WorldState, block_around,
};

/// When a cell was classified and covered, and by whom.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct CellEvents {
    /// A Close cell seen from High (before it was covered).
    pub classified: Option<(Time, Drone)>,
    /// FullyObserved from then on.
    pub covered: Option<(Time, Drone)>,
}

impl CellEvents {
    /// When the cell was first seen at all, and by whom.
    pub fn first_seen(&self) -> Option<(Time, Drone)> {
        match (self.classified, self.covered) {
            (Some(c), _) => Some(c),
            (None, covered) => covered,
        }
    }
}

/// One action a drone carried out: from `start` to `end` (the time it completed, or failed).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Move {
    pub start: Time,
    pub end: Time,
    pub from: DronePosition,
    pub action: Action,
}

/// One drone's run.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct DroneTrack {
    /// Its actions in time order (Hover, which takes one step, is not one of them).
    pub moves: Vec<Move>,
    /// `busy[i]`: the steps spent in `moves[..=i]`.
    busy: Vec<Time>,
    /// The times at which it covered a cell, in order.
    pub covered: Vec<Time>,
    pub failed: Option<Time>,
}

impl DroneTrack {
    /// Steps spent moving (horizontally or vertically) before `t`.
    pub fn busy(&self, t: Time) -> Time {
        let done = self.moves.partition_point(|m| m.end <= t);
        let before = done.checked_sub(1).map_or(0, |i| self.busy[i]);
        let partial = self
            .moves
            .get(done)
            .filter(|m| m.start < t)
            .map_or(0, |m| t - m.start);
        before + partial
    }
    /// Steps spent waiting or hovering before `t` (while operational).
    pub fn idle(&self, t: Time) -> Time {
        let alive = self.failed.map_or(t, |f| f.min(t));
        alive.saturating_sub(self.busy(alive))
    }
    /// Cells it covered up to and including `t`.
    pub fn covered_by(&self, t: Time) -> usize {
        self.covered.partition_point(|&c| c <= t)
    }
    /// Where it started its last `n` actions begun at or before `t`.
    pub fn recent_origins(&self, t: Time, n: usize) -> Vec<DronePosition> {
        let upto = self.moves.partition_point(|m| m.start <= t);
        self.moves[upto.saturating_sub(n)..upto]
            .iter()
            .map(|m| m.from)
            .collect()
    }
}

/// The per-cell and per-drone record of a run up to some time.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RunRecord {
    grid: Grid,
    cells: Vec<CellEvents>,
    /// Every time a cell was covered, in order.
    covered: Vec<Time>,
    drones: Vec<DroneTrack>,
}

impl RunRecord {
    /// The events of cell `pos` (none out of the grid).
    pub fn cell(&self, pos: Position) -> CellEvents {
        self.grid
            .index(pos)
            .map_or_else(CellEvents::default, |i| self.cells[i])
    }
    /// The track of drone `d`.
    pub fn drone(&self, d: Drone) -> Option<&DroneTrack> {
        self.drones.get((d.0 as usize).checked_sub(1)?)
    }
    /// How many cells were covered at or before `t`.
    pub fn covered_at(&self, t: Time) -> usize {
        self.covered.partition_point(|&c| c <= t)
    }
    /// The times cells were covered, in order.
    pub fn covered_times(&self) -> &[Time] {
        &self.covered
    }
}

/// Builds a [`RunRecord`] as a scenario advances.
#[derive(Clone, Debug)]
pub struct Recorder {
    env: Arc<Environment>,
    record: RunRecord,
    /// Per grid slot: 0 unseen, 1 classified, 2 covered, as the rules have made it so far.
    state: Vec<u8>,
    /// The operational drones after the last step.
    operational: Vec<Drone>,
}

impl Recorder {
    /// Starts at deployment: every drone has seen its start cell.
    pub fn new(env: Arc<Environment>, world: &WorldState) -> Recorder {
        let grid = env.grid();
        let drones = world.ensemble().len() + world.failed().len();
        let mut recorder = Recorder {
            record: RunRecord {
                grid,
                cells: vec![CellEvents::default(); grid.len()],
                covered: Vec::new(),
                drones: vec![DroneTrack::default(); drones],
            },
            state: vec![0; grid.len()],
            operational: world.ensemble().iter().map(|(d, _)| *d).collect(),
            env,
        };
        for &(d, status) in world.ensemble() {
            recorder.see(0, d, status.position());
        }
        recorder
    }

    /// Notes what changed in the step that ended at `time`: failures, actions begun, and
    /// the observations of the drones that arrived.
    pub fn observe(&mut self, time: Time, world: &WorldState, failures: &[Failure]) {
        let ensemble = world.ensemble();
        if ensemble.len() != self.operational.len() {
            for f in failures {
                let Some(track) = self.record.drones.get_mut(f.drone.0 as usize - 1) else {
                    continue;
                };
                if track.failed.is_none() {
                    track.failed = Some(f.t);
                    // An action under way is abandoned.
                    if let Some(m) = track.moves.last_mut()
                        && m.end > f.t
                    {
                        let cut = m.end - f.t.max(m.start);
                        m.end = f.t.max(m.start);
                        if let Some(b) = track.busy.last_mut() {
                            *b -= cut;
                        }
                    }
                }
            }
            self.operational = ensemble.iter().map(|(d, _)| *d).collect();
        }
        for &(d, status) in ensemble {
            match status {
                DroneStatus::Acting(action, remaining, from) => {
                    let start = time + Time::from(remaining) - Time::from(action.duration());
                    let track = &mut self.record.drones[d.0 as usize - 1];
                    if track.moves.last().is_none_or(|m| m.start != start) {
                        let end = start + Time::from(action.duration());
                        let before = track.busy.last().copied().unwrap_or(0);
                        track.moves.push(Move {
                            start,
                            end,
                            from,
                            action,
                        });
                        track.busy.push(before + (end - start));
                    }
                }
                // Only an arrival can change knowledge; a drone waiting where it already was
                // sees nothing new, so seeing again is harmless.
                DroneStatus::Unassigned(at) => self.see(time, d, at),
                DroneStatus::Assigned(..) => {}
            }
        }
    }

    /// The record so far.
    pub fn record(&self) -> &RunRecord {
        &self.record
    }
    pub fn finish(self) -> RunRecord {
        self.record
    }

    /// What `d` at `at` sees at `time`, as `EnvironmentInfo::observe` makes it.
    fn see(&mut self, time: Time, d: Drone, at: DronePosition) {
        let low = at.altitude == Altitude::Low;
        let cells: Vec<Position> = if low {
            vec![at.ground]
        } else {
            block_around(at.ground).collect()
        };
        for p in cells {
            let (Some(i), Some(patch)) = (self.record.grid.index(p), self.env.patch(p)) else {
                continue;
            };
            let covers = low || patch.detail() == DetailReq::Far;
            let record = &mut self.record;
            match (self.state[i], covers) {
                (2, _) => {}
                (_, true) => {
                    self.state[i] = 2;
                    record.cells[i].covered = Some((time, d));
                    record.covered.push(time);
                    if let Some(track) = record.drones.get_mut(d.0 as usize - 1) {
                        track.covered.push(time);
                    }
                }
                (0, false) => {
                    self.state[i] = 1;
                    record.cells[i].classified = Some((time, d));
                }
                _ => {}
            }
        }
    }
}
