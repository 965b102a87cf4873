//! What the user can do, as the window reports it, and the playback speeds.

use crate::render::Point;
use crate::world::Action;

/// Playback speeds in time steps per second: 1/4 to 100 000, in steps of 1, 2 and 5.
pub const SPEEDS: [f64; 18] = [
    0.25, 0.5, 1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0, 200.0, 500.0, 1000.0, 2000.0, 5000.0,
    10_000.0, 20_000.0, 50_000.0, 100_000.0,
];
/// A replay opens playing at the speed that shows the whole run in about this many seconds.
pub const WHOLE_RUN_SECONDS: f64 = 60.0;

/// One thing the user did, as the window reports it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Input {
    TogglePlay,
    /// Play backwards (again: pause).
    ToggleReverse,
    StepForward,
    StepBack,
    NextEvent,
    PreviousEvent,
    Home,
    End,
    Faster,
    Slower,
    /// Live sessions: run to just after the next decision.
    NextDecision,
    Fit,
    /// Zoom by `factor` keeping the cell under `at` still, in every map.
    Zoom {
        factor: f32,
        at: Point,
    },
    /// Mouse wheel by `clicks` (up positive): zooms over a map, scrolls over a list.
    Wheel {
        clicks: f32,
        at: Point,
    },
    MouseDown(Point),
    MouseMove(Point),
    MouseUp(Point),
    CycleDrone,
    ToggleHelp,
    ToggleCoverage,
    ToggleAnnotations,
    ToggleLegend,
    ToggleEnvironment,
    /// Trails of the selected drone, of every drone, or none.
    CycleTrails,
    /// Open the "go to time" prompt.
    GoTo,
    /// A character typed into the prompt.
    Char(char),
    Backspace,
    Enter,
    /// Close the prompt or the help; with neither open, quit.
    Escape,
    /// Manual sessions: command the selected drone.
    Command(Action),
    SaveFrame,
    SaveReplay,
    Quit,
    Resize {
        width: u32,
        height: u32,
    },
}

/// What the window must do after an update.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Effect {
    SaveFrame,
    SaveReplay,
    Quit,
}

/// The index of the speed closest to `steps_per_second` (on a log scale), at least 1 step a
/// second.
pub fn nearest_speed(steps_per_second: f64) -> usize {
    let want = steps_per_second.max(1.0).ln();
    (0..SPEEDS.len())
        .min_by(|&a, &b| {
            let da = (SPEEDS[a].ln() - want).abs();
            let db = (SPEEDS[b].ln() - want).abs();
            da.total_cmp(&db)
        })
        .unwrap_or(0)
}
