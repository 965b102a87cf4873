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
mod tests;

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
