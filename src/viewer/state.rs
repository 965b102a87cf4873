//! The viewer's playback and input logic, in plain Rust: it takes abstract inputs and the
//! time since the last frame, and says what to draw; the window only translates keys and
//! mouse events and draws (so this is tested without a display).

use crate::render::{Command, Frame, Layout, Point, Rect, Scene, SceneOptions};
use crate::world::{Action, Drone, Time};

use super::overlay;
use super::session::Session;

/// Playback speeds in time steps per second: 1/4 to 1024, doubling.
pub const SPEEDS: [f64; 13] = [
    0.25, 0.5, 1.0, 2.0, 4.0, 8.0, 16.0, 32.0, 64.0, 128.0, 256.0, 512.0, 1024.0,
];
/// The speed a viewer starts at (8 steps per second: a Low move of 10 steps in ~1 s).
const START_SPEED: usize = 5;
/// Zoom limits around "fit".
const MIN_ZOOM: f32 = 0.25;
const MAX_ZOOM: f32 = 64.0;
/// Points on the trail of the selected drone (its positions at its latest decisions).
const TRAIL_POINTS: usize = 48;
/// Samples of the coverage-over-time plot.
const PLOT_SAMPLES: usize = 160;

/// One thing the user did, as the window reports it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Input {
    TogglePlay,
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
    /// Mouse wheel: zoom by `factor` keeping the point under the cursor still.
    Zoom {
        factor: f32,
        at: Point,
    },
    MouseDown(Point),
    MouseMove(Point),
    MouseUp(Point),
    CycleDrone,
    ToggleHelp,
    ToggleCoverage,
    ToggleAnnotations,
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

/// What a mouse drag is doing.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Drag {
    None,
    Scrub,
    Pan { last: Point, moved: bool },
}

/// Playback position, view and toggles of one viewer.
pub struct ViewerState {
    pub session: Session,
    /// The time shown.
    t: Time,
    /// Fraction of a step past `t` while playing, in [0, 1).
    sub_step: f64,
    playing: bool,
    speed: usize,
    pub layout: Layout,
    selected: Option<Drone>,
    pub help: bool,
    pub coverage_plot: bool,
    pub annotations: bool,
    drag: Drag,
    /// A line for the user (a refused command, a saved file), and how long it stays.
    message: Option<(String, f64)>,
    frame: Frame,
    trail: (Time, Option<Drone>, Vec<Point>),
    plot: Option<(Time, Vec<(Time, f64)>)>,
}

impl ViewerState {
    pub fn new(mut session: Session, width: u32, height: u32) -> ViewerState {
        let frame = session.frame_at(0);
        ViewerState {
            session,
            t: 0,
            sub_step: 0.0,
            playing: false,
            speed: START_SPEED,
            layout: Layout::new(width, height),
            selected: None,
            help: false,
            coverage_plot: false,
            annotations: true,
            drag: Drag::None,
            message: None,
            frame,
            trail: (Time::MAX, None, Vec::new()),
            plot: None,
        }
    }

    pub fn time(&self) -> Time {
        self.t
    }
    pub fn sub_step(&self) -> f64 {
        self.sub_step
    }
    pub fn playing(&self) -> bool {
        self.playing
    }
    /// Steps per second.
    pub fn speed(&self) -> f64 {
        SPEEDS[self.speed]
    }
    pub fn selected(&self) -> Option<Drone> {
        self.selected
    }
    pub fn frame(&self) -> &Frame {
        &self.frame
    }
    pub fn message(&self) -> Option<&str> {
        self.message.as_ref().map(|(m, _)| m.as_str())
    }
    /// Shows `text` for a few seconds.
    pub fn say(&mut self, text: impl Into<String>) {
        self.message = Some((text.into(), 4.0));
    }

    /// Applies `inputs`, then plays on for `dt` seconds.
    pub fn update(&mut self, inputs: &[Input], dt: f64) -> Vec<Effect> {
        let mut effects = Vec::new();
        for &input in inputs {
            if let Some(e) = self.apply(input) {
                effects.push(e);
            }
        }
        if self.playing {
            self.play_for(dt);
        }
        if let Some((_, left)) = &mut self.message {
            *left -= dt;
            if *left <= 0.0 {
                self.message = None;
            }
        }
        effects
    }

    fn apply(&mut self, input: Input) -> Option<Effect> {
        match input {
            Input::TogglePlay => {
                self.playing = !self.playing;
                if self.playing && self.t >= self.session.end() && !self.session.can_extend() {
                    // Play from the start again, as players do at the end.
                    self.seek(0);
                }
                self.sub_step = 0.0;
            }
            Input::StepForward => {
                self.playing = false;
                self.step_forward();
            }
            Input::StepBack => {
                self.playing = false;
                self.seek(self.t.saturating_sub(1));
            }
            Input::NextEvent => {
                self.playing = false;
                let next = self
                    .session
                    .events()
                    .iter()
                    .find(|e| e.t > self.t)
                    .map(|e| e.t);
                match next {
                    Some(t) => self.seek(t),
                    None if self.session.can_extend() => {
                        let t = self.session.extend_past_next_decision();
                        self.seek(t);
                    }
                    None => self.seek(self.session.end()),
                }
            }
            Input::PreviousEvent => {
                self.playing = false;
                let t = self.t;
                let prev = self
                    .session
                    .events()
                    .iter()
                    .rev()
                    .find(|e| e.t < t)
                    .map(|e| e.t);
                self.seek(prev.unwrap_or(0));
            }
            Input::Home => self.seek(0),
            Input::End => {
                self.playing = false;
                self.seek(self.session.end());
            }
            Input::Faster => self.speed = (self.speed + 1).min(SPEEDS.len() - 1),
            Input::Slower => self.speed = self.speed.saturating_sub(1),
            Input::NextDecision => {
                self.playing = false;
                if self.session.can_extend() && self.t >= self.session.end() {
                    let t = self.session.extend_past_next_decision();
                    self.seek(t);
                } else {
                    return self.apply(Input::NextEvent);
                }
            }
            Input::Fit => {
                self.layout.zoom = 1.0;
                self.layout.pan = Point::new(0.0, 0.0);
            }
            Input::Zoom { factor, at } => self.zoom(factor, at),
            Input::MouseDown(p) => {
                if overlay::timeline_bar(&self.layout).contains(p) {
                    self.drag = Drag::Scrub;
                    self.playing = false;
                    self.scrub(p);
                } else {
                    self.drag = Drag::Pan {
                        last: p,
                        moved: false,
                    };
                }
            }
            Input::MouseMove(p) => match self.drag {
                Drag::Scrub => self.scrub(p),
                Drag::Pan { last, .. } => {
                    self.layout.pan.x += p.x - last.x;
                    self.layout.pan.y += p.y - last.y;
                    self.drag = Drag::Pan {
                        last: p,
                        moved: true,
                    };
                }
                Drag::None => {}
            },
            Input::MouseUp(p) => {
                if let Drag::Pan { moved: false, .. } = self.drag {
                    self.click(p);
                }
                self.drag = Drag::None;
            }
            Input::CycleDrone => self.cycle_drone(),
            Input::ToggleHelp => self.help = !self.help,
            Input::ToggleCoverage => self.coverage_plot = !self.coverage_plot,
            Input::ToggleAnnotations => {
                self.annotations = !self.annotations;
                let none = if self.frame.annotations.is_empty() {
                    " (none at this time: record them with `oprc run --annotations`)"
                } else {
                    ""
                };
                let state = if self.annotations { "on" } else { "off" };
                self.say(format!("policy annotations {state}{none}"));
            }
            Input::Command(action) => self.command(action),
            Input::SaveFrame => return Some(Effect::SaveFrame),
            Input::SaveReplay => {
                if self.session.record().is_some() {
                    return Some(Effect::SaveReplay);
                }
                self.say("this is already a replay file; nothing to save");
            }
            Input::Quit => return Some(Effect::Quit),
            Input::Resize { width, height } => {
                self.layout.width = width.max(1);
                self.layout.height = height.max(1);
            }
        }
        None
    }

    /// Shows the frame at `t` (clamped to what exists; a live session is advanced to it).
    pub fn seek(&mut self, t: Time) {
        let end = if t > self.session.end() && self.session.can_extend() {
            self.session.extend_to(t)
        } else {
            self.session.end()
        };
        let t = t.min(end);
        self.sub_step = 0.0;
        if t != self.t || self.frame.time != t || self.session.can_extend() {
            self.t = t;
            self.frame = self.session.frame_at(t);
        }
    }

    fn step_forward(&mut self) {
        let want = self.t + 1;
        self.seek(want);
        if self.t < want && self.session.is_manual() && self.session.can_extend() {
            self.say_waiting();
        }
    }

    fn say_waiting(&mut self) {
        let waiting = self.session.waiting_for_command();
        if let Some(&first) = waiting.first() {
            let ids: Vec<String> = waiting.iter().map(|d| d.0.to_string()).collect();
            self.say(format!("waiting for a command: drone {}", ids.join(", ")));
            if self.selected.is_none_or(|s| !waiting.contains(&s)) {
                self.selected = Some(first);
            }
        }
    }

    fn play_for(&mut self, dt: f64) {
        let clock = self.t as f64 + self.sub_step + dt * self.speed();
        let target = clock.floor() as Time;
        if target > self.t {
            self.seek(target);
        }
        let end = self.session.end();
        if self.t >= end && !self.session.can_extend() {
            self.playing = false;
            self.sub_step = 0.0;
        } else if self.t < target {
            // A manual session waits for the user.
            self.playing = false;
            self.sub_step = 0.0;
            self.say_waiting();
        } else {
            self.sub_step = clock - target as f64;
        }
    }

    fn scrub(&mut self, p: Point) {
        let bar = overlay::timeline_bar(&self.layout);
        let f = ((p.x - bar.x) / bar.w).clamp(0.0, 1.0) as f64;
        let t = (f * self.session.end() as f64).round() as Time;
        self.seek(t);
    }

    fn zoom(&mut self, factor: f32, at: Point) {
        let old = self.layout.zoom;
        let new = (old * factor).clamp(MIN_ZOOM, MAX_ZOOM);
        if new == old {
            return;
        }
        // Keep the map point under the cursor where it is: both maps scale about their
        // panel's centre plus the pan, so scale the cursor's offset from that point.
        let panels = self.layout.panels();
        let panel = panels.iter().find(|p| p.contains(at)).unwrap_or(&panels[1]);
        let c = panel.center();
        let k = new / old;
        let (ox, oy) = (c.x + self.layout.pan.x, c.y + self.layout.pan.y);
        self.layout.pan.x = at.x - c.x - (at.x - ox) * k;
        self.layout.pan.y = at.y - c.y - (at.y - oy) * k;
        self.layout.zoom = new;
    }

    /// Selects the drone drawn under `p` on either map, or clears the selection.
    fn click(&mut self, p: Point) {
        let maps = self.layout.maps(self.frame.env.grid());
        let mut best: Option<(f32, Drone)> = None;
        for map in maps {
            for d in &self.frame.drones {
                let (x, y, h) = d.drawn_at(self.sub_step as f32);
                let c = map.to_pixel(x, y);
                let half = crate::render::scene::drone_side(map.cell, h) / 2.0;
                let dist = (p.x - c.x).abs().max((p.y - c.y).abs());
                if dist <= half.max(6.0) && best.is_none_or(|(b, _)| dist < b) {
                    best = Some((dist, d.drone));
                }
            }
        }
        self.selected = best.map(|(_, d)| d);
    }

    fn cycle_drone(&mut self) {
        let ids: Vec<Drone> = self.frame.drones.iter().map(|d| d.drone).collect();
        self.selected = match self.selected.and_then(|s| ids.iter().position(|&d| d == s)) {
            Some(i) if i + 1 < ids.len() => Some(ids[i + 1]),
            Some(_) => None,
            None => ids.first().copied(),
        };
    }

    fn command(&mut self, action: Action) {
        if !self.session.is_manual() {
            self.say("commands need `oprc play ENV --manual`");
            return;
        }
        if self.t != self.session.end() {
            self.say(super::session::CommandError::NotNow.to_string());
            return;
        }
        if self.selected.is_none() {
            self.selected = self.session.waiting_for_command().first().copied();
        }
        let Some(drone) = self.selected else {
            self.say(super::session::CommandError::NoDrone.to_string());
            return;
        };
        match self.session.command(drone, action) {
            Err(e) => self.say(format!("refused: {e}")),
            Ok(()) => {
                let waiting = self.session.waiting_for_command();
                match waiting.first() {
                    // Select the next drone that needs a command.
                    Some(&next) => {
                        self.selected = Some(next);
                        self.say(format!("{drone}: {action}; now {next}"));
                    }
                    // Every waiting drone has its command: run the step.
                    None => {
                        self.say(format!("{drone}: {action}"));
                        self.step_forward();
                    }
                }
            }
        }
    }

    /// The selected drone's recent path (its positions at the latest decisions, then now),
    /// in map cell units.
    pub fn trail(&mut self) -> &[Point] {
        let key = (self.t, self.selected);
        if (self.trail.0, self.trail.1) != key {
            let mut points = Vec::new();
            if let Some(drone) = self.selected {
                let t = self.t;
                let mut times: Vec<Time> = self
                    .session
                    .events()
                    .iter()
                    .filter(|e| e.t <= t)
                    .map(|e| e.t)
                    .collect();
                times.dedup();
                let skip = times.len().saturating_sub(TRAIL_POINTS);
                let times: Vec<Time> = times[skip..].to_vec();
                for f in self.session.frames_at(&times) {
                    if let Some(d) = f.drones.iter().find(|d| d.drone == drone) {
                        let g = d.position().ground;
                        points.push(Point::new(g.0 as f32, g.1 as f32));
                    }
                }
                if let Some(d) = self.frame.drones.iter().find(|d| d.drone == drone) {
                    let (x, y, _) = d.drawn_at(self.sub_step as f32);
                    points.push(Point::new(x, y));
                }
            }
            self.trail = (key.0, key.1, points);
        }
        &self.trail.2
    }

    /// Coverage (fraction of cells FullyObserved) at evenly spaced times up to the end.
    pub fn coverage_series(&mut self) -> &[(Time, f64)] {
        let end = self.session.end();
        if self.plot.as_ref().is_none_or(|(e, _)| *e != end) {
            let n = (PLOT_SAMPLES as Time).min(end + 1).max(1);
            let times: Vec<Time> = (0..=n).map(|i| i * end / n).collect();
            let series = self
                .session
                .frames_at(&times)
                .iter()
                .map(|f| (f.time, f.coverage.total_percent() / 100.0))
                .collect();
            self.plot = Some((end, series));
        }
        &self.plot.as_ref().expect("set just above").1
    }

    /// The picture of the current state: the frame's scene plus the viewer's overlays.
    pub fn scene(&mut self) -> Scene {
        let options = SceneOptions {
            sub_step: self.sub_step as f32,
            selected: self.selected,
            drone_ids: true,
            annotations: self.annotations,
        };
        let mut scene = Scene::of(&self.frame, &self.layout, &options);
        overlay::add(self, &mut scene);
        scene
    }

    /// The map rectangle of the knowledge panel (for tests and the window).
    pub fn knowledge_panel(&self) -> Rect {
        self.layout.panels()[1]
    }

    /// Commands for the scene at the current frame without the viewer's overlays.
    pub fn frame_scene(&self) -> Vec<Command> {
        Scene::of(&self.frame, &self.layout, &SceneOptions::default()).commands
    }
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use super::*;
    use crate::formats::env_file;
    use crate::formats::replay::Replay;
    use crate::policy::{Annotation, PolicySpec, ScriptPolicy};
    use crate::world::{
        Altitude, CardinalDir, Failure, IntercardinalDir, Scenario, ScenarioConfig, VerticalDir,
    };

    const THESIS_3X3: &str = include_str!("../../environments/thesis-fig3-1-3x3.env");
    const HSFP: &str = "1:Ascend 1:NE 1:Descend";

    fn replay(script: &str, config: &ScenarioConfig) -> Replay {
        let env = env_file::parse(THESIS_3X3).unwrap();
        let policy = ScriptPolicy::parse(script, config.drones).unwrap();
        let (outcome, _) = Scenario::new(Arc::new(env.clone()), policy, config)
            .unwrap()
            .run();
        let mut spec = PolicySpec::named("script");
        spec.params.insert("script".into(), script.into());
        Replay::record(&env, config, spec, &outcome)
    }

    fn hsfp() -> ViewerState {
        let r = replay(HSFP, &ScenarioConfig::default());
        ViewerState::new(Session::from_replay(&r).unwrap(), 640, 360)
    }

    fn manual(drones: u32) -> ViewerState {
        let env = Arc::new(env_file::parse(THESIS_3X3).unwrap());
        let config = ScenarioConfig {
            drones,
            ..ScenarioConfig::default()
        };
        ViewerState::new(Session::manual(env, config).unwrap(), 640, 360)
    }

    #[test]
    fn seeking_shows_the_frame_at_that_time_and_clamps_to_the_end() {
        let mut s = hsfp();
        assert_eq!(s.session.end(), 34);
        s.seek(10);
        assert_eq!(s.frame().time, 10);
        assert_eq!(s.frame().drones[0].position().altitude, Altitude::High);
        s.seek(1000);
        assert_eq!(s.time(), 34);
        assert!(s.frame().is_complete());
    }

    #[test]
    fn stepping_back_and_forth_returns_the_same_frames() {
        let mut s = hsfp();
        let mut forward = vec![s.frame().clone()];
        for _ in 0..34 {
            s.update(&[Input::StepForward], 0.0);
            forward.push(s.frame().clone());
        }
        assert_eq!(s.time(), 34);
        s.update(&[Input::StepForward], 0.0);
        assert_eq!(s.time(), 34, "no step past the end");
        for t in (0..34).rev() {
            s.update(&[Input::StepBack], 0.0);
            assert_eq!(s.time(), t);
            assert_eq!(s.frame(), &forward[t as usize], "t = {t}");
        }
        s.update(&[Input::StepBack], 0.0);
        assert_eq!(s.time(), 0);
    }

    #[test]
    fn speed_goes_from_a_quarter_to_1024_steps_per_second_and_no_further() {
        let mut s = hsfp();
        assert_eq!(s.speed(), 8.0);
        s.update(&[Input::Slower; 20], 0.0);
        assert_eq!(s.speed(), 0.25);
        s.update(&[Input::Faster; 20], 0.0);
        assert_eq!(s.speed(), 1024.0);
        s.update(&[Input::Faster], 0.0);
        assert_eq!(s.speed(), 1024.0);
    }

    #[test]
    fn playing_advances_speed_times_dt_with_the_fraction_for_drawing() {
        let mut s = hsfp();
        s.update(&[Input::TogglePlay], 0.0);
        // 8 steps per second for 0.6 s: 4.8 steps.
        s.update(&[], 0.6);
        assert_eq!(s.time(), 4);
        assert!((s.sub_step() - 0.8).abs() < 1e-9, "{}", s.sub_step());
        assert!(s.playing());
        // Playing stops at the end.
        s.update(&[], 100.0);
        assert_eq!(s.time(), 34);
        assert!(!s.playing());
        assert_eq!(s.sub_step(), 0.0);
        // Space at the end plays from the start again.
        s.update(&[Input::TogglePlay], 0.0);
        assert_eq!(s.time(), 0);
        assert!(s.playing());
    }

    #[test]
    fn shift_arrows_go_to_the_decisions_and_the_completion() {
        // Decisions at 0, 10, 24; completion at 34.
        let mut s = hsfp();
        let mut seen = Vec::new();
        for _ in 0..5 {
            s.update(&[Input::NextEvent], 0.0);
            seen.push(s.time());
        }
        assert_eq!(seen, vec![10, 24, 34, 34, 34]);
        let mut back = Vec::new();
        for _ in 0..4 {
            s.update(&[Input::PreviousEvent], 0.0);
            back.push(s.time());
        }
        assert_eq!(back, vec![24, 10, 0, 0]);
        s.update(&[Input::End], 0.0);
        assert_eq!(s.time(), 34);
        s.update(&[Input::Home], 0.0);
        assert_eq!(s.time(), 0);
    }

    #[test]
    fn failures_are_events_too() {
        let config = ScenarioConfig {
            drones: 2,
            scheduled_failures: vec![Failure {
                t: 5,
                drone: Drone(2),
            }],
            ..ScenarioConfig::default()
        };
        let r = replay("1:Ascend 1:NE 1:Descend", &config);
        let mut s = ViewerState::new(Session::from_replay(&r).unwrap(), 640, 360);
        s.update(&[Input::NextEvent], 0.0);
        assert_eq!(s.time(), 5);
        assert_eq!(s.frame().failed.len(), 1);
    }

    #[test]
    fn clicking_and_dragging_the_timeline_bar_scrubs() {
        let mut s = hsfp();
        let bar = overlay::timeline_bar(&s.layout);
        let at = |f: f32| Point::new(bar.x + bar.w * f, bar.y + bar.h / 2.0);
        s.update(&[Input::MouseDown(at(0.5))], 0.0);
        assert_eq!(s.time(), 17);
        s.update(&[Input::MouseMove(at(1.0))], 0.0);
        assert_eq!(s.time(), 34);
        s.update(&[Input::MouseMove(at(-3.0)), Input::MouseUp(at(-3.0))], 0.0);
        assert_eq!(s.time(), 0);
        // After release, moving does nothing.
        s.update(&[Input::MouseMove(at(0.5))], 0.0);
        assert_eq!(s.time(), 0);
    }

    #[test]
    fn clicking_a_drone_selects_it_and_tab_cycles() {
        let mut s = manual(2);
        let known = s.layout.maps(s.frame().env.grid())[1];
        let c = known.cell_square((0, 0)).center();
        s.update(&[Input::MouseDown(c), Input::MouseUp(c)], 0.0);
        // Both drones start on (0, 0): either one is under the cursor.
        assert!(s.selected().is_some());
        let empty = Point::new(2.0, 2.0);
        s.update(&[Input::MouseDown(empty), Input::MouseUp(empty)], 0.0);
        assert_eq!(s.selected(), None);
        let mut cycle = Vec::new();
        for _ in 0..3 {
            s.update(&[Input::CycleDrone], 0.0);
            cycle.push(s.selected());
        }
        assert_eq!(cycle, vec![Some(Drone(1)), Some(Drone(2)), None]);
    }

    #[test]
    fn dragging_off_the_bar_pans_and_fit_resets() {
        let mut s = hsfp();
        let p = Point::new(300.0, 150.0);
        s.update(
            &[
                Input::MouseDown(p),
                Input::MouseMove(Point::new(310.0, 145.0)),
                Input::MouseUp(Point::new(310.0, 145.0)),
            ],
            0.0,
        );
        assert_eq!(s.layout.pan, Point::new(10.0, -5.0));
        s.update(&[Input::Zoom { factor: 2.0, at: p }], 0.0);
        assert_eq!(s.layout.zoom, 2.0);
        s.update(&[Input::Fit], 0.0);
        assert_eq!((s.layout.zoom, s.layout.pan), (1.0, Point::new(0.0, 0.0)));
        s.update(&[Input::Zoom { factor: 1e9, at: p }], 0.0);
        assert_eq!(s.layout.zoom, MAX_ZOOM);
    }

    #[test]
    fn zooming_keeps_the_point_under_the_cursor() {
        let mut s = hsfp();
        let map = s.layout.maps(s.frame().env.grid())[1];
        let cursor = map.cell_rect((2, 2)).center();
        let cell = map.cell_at(cursor);
        s.update(
            &[Input::Zoom {
                factor: 1.25,
                at: cursor,
            }],
            0.0,
        );
        let after = s.layout.maps(s.frame().env.grid())[1];
        assert_eq!(after.cell_at(cursor), cell);
        let before = map.to_pixel(2.0, 2.0);
        let now = after.to_pixel(2.0, 2.0);
        // Only the rounding of the map's corner to whole pixels moves it.
        assert!((before.x - now.x).abs() <= 1.0 && (before.y - now.y).abs() <= 1.0);
    }

    #[test]
    fn manual_commands_are_checked_and_the_step_runs_once_every_drone_has_one() {
        let mut s = manual(2);
        assert_eq!(s.session.waiting_for_command(), vec![Drone(1), Drone(2)]);
        // Stepping waits for the commands.
        s.update(&[Input::StepForward], 0.0);
        assert_eq!(s.time(), 0);
        assert_eq!(
            s.message(),
            Some("waiting for a command: drone 1, 2"),
            "the user is told who waits"
        );
        assert_eq!(s.selected(), Some(Drone(1)));
        // At the start (0, 0) West leaves the map, Descend needs High.
        s.update(
            &[Input::Command(Action::MoveCardinal(CardinalDir::West))],
            0.0,
        );
        assert_eq!(
            s.message(),
            Some("refused: drone 1 cannot move W: it would leave the map")
        );
        s.update(
            &[Input::Command(Action::MoveVertical(VerticalDir::Descend))],
            0.0,
        );
        assert_eq!(s.message(), Some("refused: drone 1 is already Low"));
        assert_eq!(s.time(), 0);
        // A valid command for drone 1 selects drone 2 next.
        s.update(
            &[Input::Command(Action::MoveVertical(VerticalDir::Ascend))],
            0.0,
        );
        assert_eq!(s.selected(), Some(Drone(2)));
        assert_eq!(s.time(), 0);
        assert_eq!(s.session.waiting_for_command(), vec![Drone(2)]);
        // The last one runs the step.
        s.update(
            &[Input::Command(Action::MoveIntercardinal(
                IntercardinalDir::NE,
            ))],
            0.0,
        );
        assert_eq!(s.time(), 1);
        assert_eq!(s.frame().decisions, 2);
        // Now both are busy: commands are refused.
        s.update(&[Input::Command(Action::Hover)], 0.0);
        assert!(
            s.message()
                .is_some_and(|m| m.starts_with("refused: drone 2 is busy")),
            "{:?}",
            s.message()
        );
        // Playing runs until a drone waits again: the Ascend (10 steps) finishes first.
        s.update(&[Input::Faster; 12], 0.0);
        s.update(&[Input::TogglePlay], 0.0);
        s.update(&[], 1.0);
        assert_eq!(s.time(), 10);
        assert!(!s.playing());
        assert_eq!(s.session.waiting_for_command(), vec![Drone(1)]);
        let d1 = s.frame().drones[0];
        assert_eq!(d1.position().altitude, Altitude::High);
        // Back in time: commands only at the newest step; the past is exact.
        s.update(&[Input::StepBack], 0.0);
        assert_eq!(s.time(), 9);
        s.update(&[Input::Command(Action::Hover)], 0.0);
        assert_eq!(
            s.message(),
            Some("go back to the newest step (End) to command the drones")
        );
        assert_eq!(s.frame().drones[0].position().altitude, Altitude::Low);
    }

    #[test]
    fn a_manual_session_saves_as_a_replay_that_re_simulates_to_what_was_shown() {
        let mut s = manual(1);
        for a in [
            Action::MoveVertical(VerticalDir::Ascend),
            Action::MoveIntercardinal(IntercardinalDir::NE),
            Action::MoveVertical(VerticalDir::Descend),
        ] {
            s.update(&[Input::Command(a)], 0.0);
            s.update(&[Input::Faster; 12], 0.0);
            s.update(&[Input::TogglePlay], 0.0);
            s.update(&[], 10.0);
        }
        assert_eq!(s.time(), 34);
        assert!(s.frame().is_complete());
        assert_eq!(
            s.update(&[Input::SaveReplay], 0.0),
            vec![Effect::SaveReplay]
        );
        let saved = s.session.record().unwrap();
        assert_eq!(saved.policy.name, "manual");
        assert!(saved.result.completed);
        assert_eq!(saved.result.time, 34);
        assert!(saved.verify().unwrap().is_empty());
        let again = Replay::from_json(&saved.to_json()).unwrap();
        assert_eq!(Session::from_replay(&again).unwrap().end(), 34);
    }

    #[test]
    fn a_live_policy_runs_as_far_as_the_viewer_goes_and_its_replay_stops_there() {
        let env = Arc::new(env_file::parse(THESIS_3X3).unwrap());
        let policy = ScriptPolicy::parse(HSFP, 1).unwrap();
        let mut spec = PolicySpec::named("script");
        spec.params.insert("script".into(), HSFP.into());
        let session =
            Session::live(env, ScenarioConfig::default(), spec, Box::new(policy)).unwrap();
        let mut s = ViewerState::new(session, 640, 360);
        assert_eq!(s.session.end(), 0);
        assert!(s.session.can_extend());
        // One decision at a time: Ascend commanded at 0, NE at 10, Descend at 24.
        s.update(&[Input::NextDecision], 0.0);
        assert_eq!(s.time(), 10);
        s.update(&[Input::NextDecision], 0.0);
        assert_eq!(s.time(), 24);
        let stopped = s.session.record().unwrap();
        assert_eq!((stopped.result.time, stopped.time_limit), (24, 24));
        assert!(!stopped.result.completed);
        assert!(stopped.verify().unwrap().is_empty());
        s.update(&[Input::End], 0.0);
        assert_eq!(s.time(), 24);
        // Continuous play runs the policy to the end; the frames match the replay's.
        s.update(&[Input::Faster; 12], 0.0);
        s.update(&[Input::TogglePlay], 0.0);
        s.update(&[], 10.0);
        assert_eq!(s.time(), 34);
        assert!(!s.session.can_extend());
        let mut recorded = hsfp();
        for t in [0, 5, 10, 17, 33] {
            s.seek(t);
            recorded.seek(t);
            assert_eq!(s.frame(), recorded.frame(), "t = {t}");
        }
    }

    #[test]
    fn the_help_and_the_coverage_plot_draw_over_the_scene() {
        let mut s = hsfp();
        let plain = s.scene().commands.len();
        s.update(&[Input::ToggleHelp, Input::ToggleCoverage], 0.0);
        let with = s.scene();
        assert!(with.commands.len() > plain);
        let texts: Vec<&str> = with
            .commands
            .iter()
            .filter_map(|c| match c {
                Command::Text { text, .. } => Some(text.as_str()),
                _ => None,
            })
            .collect();
        assert!(texts.contains(&"Space      play / pause"));
        assert!(texts.iter().any(|t| t.contains("lower bound")));
        assert!(texts.iter().any(|t| t.contains("8 steps/s")));
        let series = s.coverage_series().to_vec();
        // The start cell is seen at deployment: 1 of 9.
        assert_eq!(series.first(), Some(&(0, 1.0 / 9.0)));
        assert_eq!(series.last(), Some(&(34, 1.0)));
    }

    /// The lines of the current scene drawn in drone 1's annotation colour.
    fn path_lines(s: &mut ViewerState) -> usize {
        let color = crate::render::palette::drone_color(Drone(1));
        s.scene()
            .commands
            .iter()
            .filter(|c| matches!(c, Command::Line { color: k, .. } if *k == color))
            .count()
    }

    #[test]
    fn a_toggles_the_running_policys_annotations_and_past_frames_keep_theirs() {
        let env = Arc::new(env_file::parse(THESIS_3X3).unwrap());
        let spec = PolicySpec::named("mstc");
        let ctx = crate::policy::PolicyContext { drones: 1, seed: 0 };
        let policy = crate::policy::build(&spec, &ctx).unwrap();
        let session = Session::live(env, ScenarioConfig::default(), spec, policy).unwrap();
        let mut s = ViewerState::new(session, 640, 360);
        assert!(s.annotations, "on by default");
        s.update(&[Input::NextDecision], 0.0);
        assert_eq!(s.time(), 10);
        // Live: the policy's plan now, made at its last decision (at 0; the one at 10 comes
        // with the next step): the rest of the loop from where the drone was then, one line
        // per straight run.
        let now = s.frame().annotations.clone();
        let Some(Annotation::Path { drone, cells }) = now.last() else {
            panic!("mstc shows a path: {now:?}");
        };
        assert_eq!(*drone, Drone(1));
        assert_eq!(cells[..2], [(0, 0), (1, 0)]);
        assert_eq!(s.frame().drones[0].position().ground, (1, 0));
        let runs = crate::render::scene::straight_runs(cells).len();
        assert!(runs >= 2, "{cells:?}");
        assert_eq!(path_lines(&mut s), runs);
        s.update(&[Input::ToggleAnnotations], 0.0);
        assert!(!s.annotations);
        assert_eq!(s.message(), Some("policy annotations off"));
        assert_eq!(path_lines(&mut s), 0);
        s.update(&[Input::ToggleAnnotations], 0.0);
        assert_eq!(s.message(), Some("policy annotations on"));
        assert_eq!(path_lines(&mut s), runs);
        // Back at 0 the frame comes from what the session recorded: the same plan. Saved, the
        // session keeps it.
        s.seek(0);
        assert_eq!(s.frame().annotations, now);
        let saved = s.session.record().unwrap();
        assert_eq!(saved.annotations.len(), 1);
        assert_eq!(
            (saved.annotations[0].t, &saved.annotations[0].items),
            (0, &*now)
        );
    }

    #[test]
    fn a_says_so_when_there_is_nothing_to_draw() {
        let mut s = hsfp();
        s.update(&[Input::ToggleAnnotations], 0.0);
        assert_eq!(
            s.message(),
            Some(
                "policy annotations off (none at this time: record them with `oprc run --annotations`)"
            )
        );
    }
}

#[cfg(test)]
mod timing {
    use super::*;
    use crate::formats::replay;

    /// Prints the median time of `ViewerState::seek` to random times in a replay named by
    /// `OPRC_SEEK_REPLAY` (e.g. a 100 000-step `oprc run --replay`).
    #[test]
    #[ignore = "timing; run in release with OPRC_SEEK_REPLAY=FILE"]
    fn seek_time() {
        let Some(path) = std::env::var_os("OPRC_SEEK_REPLAY") else {
            return;
        };
        let r = replay::read(std::path::Path::new(&path)).unwrap();
        let mut s = ViewerState::new(Session::from_replay(&r).unwrap(), 1280, 720);
        let end = s.session.end();
        let mut x: u64 = 12345;
        let mut times = Vec::new();
        for _ in 0..200 {
            x = x
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let t = (x >> 33) % (end + 1);
            let clock = std::time::Instant::now();
            s.seek(t);
            times.push(clock.elapsed().as_secs_f64() * 1e3);
        }
        times.sort_by(f64::total_cmp);
        let clock = std::time::Instant::now();
        let scene = s.scene();
        let scene_ms = clock.elapsed().as_secs_f64() * 1e3;
        println!(
            "seek in {end} steps: median {:.3} ms, max {:.3} ms; scene {scene_ms:.2} ms ({} commands)",
            times[100],
            times[199],
            scene.commands.len()
        );
    }
}
