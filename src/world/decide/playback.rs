//! Replays a recorded MoveHistory: the "policy" that re-simulation runs.

use std::sync::Arc;

use crate::world::{MoveHistory, NextActions, Time, WorldView};

use super::Policy;

/// Returns each recorded entry at its recorded time, and nothing else.
#[derive(Clone, Debug)]
pub struct HistoryPlayback {
    /// Shared, so that a viewer can start many playbacks of one replay cheaply.
    history: Arc<MoveHistory>,
    next: usize,
    /// Entries whose time passed without the engine asking (the history is inconsistent).
    missed: usize,
}

impl HistoryPlayback {
    /// `history` must be in strictly increasing time order.
    pub fn new(history: MoveHistory) -> HistoryPlayback {
        HistoryPlayback::starting_at(Arc::new(history), 0)
    }
    /// A playback whose first entry is the first at or after `time`: the playback's state
    /// at `time` when the entries before it were played (to resume a
    /// [`crate::world::Snapshot`]).
    pub fn starting_at(history: Arc<MoveHistory>, time: Time) -> HistoryPlayback {
        let next = history.partition_point(|e| e.t < time);
        HistoryPlayback {
            history,
            next,
            missed: 0,
        }
    }
    /// Entries not played back at their time: missed, or after the scenario ended.
    pub fn unplayed(&self) -> usize {
        self.missed + (self.history.len() - self.next)
    }
}

impl Policy for HistoryPlayback {
    fn next_move(&mut self, view: &WorldView<'_>) -> NextActions {
        while let Some(entry) = self.history.get(self.next) {
            if entry.t > view.time {
                break;
            }
            self.next += 1;
            if entry.t == view.time {
                return entry.commands.clone();
            }
            self.missed += 1;
        }
        NextActions::new()
    }

    fn wake_time(&self, _now: Time) -> Option<Time> {
        self.history.get(self.next).map(|e| e.t)
    }

    /// A recorded command is given at its recorded time, never because a drone waits.
    fn acts_when_drones_wait(&self) -> bool {
        false
    }
}
