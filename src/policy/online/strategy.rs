//! Per region, whether to scan High first or sweep Low, from the Close density seen so far.
//!
//! Back of the envelope: walking a 3-wide lane at High reveals 3 cells per 10-step move
//! (≈ 3.3 steps a cell; a diagonal lane 5 per 14-step move, 2.8), but every Close cell then still needs a Low visit (≥ 10 steps, more
//! with the travel between them); sweeping Low covers a cell per 10 steps whatever it is. So
//! High first pays while the Close density stays below roughly one half.

use std::collections::VecDeque;

/// How a drone covers one row of its territory.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Mode {
    /// See the row from High; its Close cells join the drone's tour.
    High,
    /// Visit every cell of the row at Low.
    Low,
}

/// The Close density of the last rows one drone finished: its local window.
#[derive(Clone, Debug)]
pub(super) struct DensityWindow {
    rows: VecDeque<(u32, u32)>,
    capacity: usize,
    close: u32,
    seen: u32,
}

impl DensityWindow {
    pub fn new(capacity: usize) -> DensityWindow {
        DensityWindow {
            rows: VecDeque::with_capacity(capacity + 1),
            capacity,
            close: 0,
            seen: 0,
        }
    }

    /// Adds a finished row with `close` Close cells among `seen` cells.
    pub fn record(&mut self, close: u32, seen: u32) {
        self.rows.push_back((close, seen));
        self.close += close;
        self.seen += seen;
        if self.rows.len() > self.capacity
            && let Some((c, s)) = self.rows.pop_front()
        {
            self.close -= c;
            self.seen -= s;
        }
    }

    pub fn counts(&self) -> (u32, u32) {
        (self.close, self.seen)
    }
}

/// The thresholds of the choice.
#[derive(Clone, Copy, Debug)]
pub(super) struct Strategy {
    /// Sweep Low where at least this fraction of the cells seen is Close.
    pub close_density: f64,
    /// Fewer cells than this in the window: fall back on the density seen by all drones.
    pub min_seen: u32,
    /// Below this percentage of Close cells among those the team has seen, a drone scanning
    /// High covers isolated Close clusters on the spot ([`super::isolated`]).
    pub isolated_percent: u32,
}

impl Strategy {
    /// The mode for the next row, from the drone's window and the team's totals
    /// `(close, seen)`; `blind` when too little has been seen for either.
    pub fn choose(&self, window: &DensityWindow, team: (u64, u64), blind: Mode) -> Mode {
        let (close, seen) = window.counts();
        let density = if seen >= self.min_seen {
            f64::from(close) / f64::from(seen)
        } else if team.1 >= u64::from(self.min_seen) {
            team.0 as f64 / team.1 as f64
        } else {
            return blind;
        };
        if density >= self.close_density {
            Mode::Low
        } else {
            Mode::High
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dense_windows_sweep_low_and_sparse_ones_scan_high() {
        let strategy = Strategy {
            close_density: 0.5,
            min_seen: 6,
            isolated_percent: 13,
        };
        let mut window = DensityWindow::new(2);
        assert_eq!(strategy.choose(&window, (0, 0), Mode::High), Mode::High);
        assert_eq!(strategy.choose(&window, (0, 5), Mode::Low), Mode::Low);
        assert_eq!(strategy.choose(&window, (9, 10), Mode::High), Mode::Low);
        window.record(3, 3);
        window.record(3, 3);
        assert_eq!(strategy.choose(&window, (0, 10), Mode::High), Mode::Low);
        window.record(0, 3);
        window.record(0, 3);
        assert_eq!(window.counts(), (0, 6));
        assert_eq!(strategy.choose(&window, (10, 10), Mode::High), Mode::High);
    }
}
