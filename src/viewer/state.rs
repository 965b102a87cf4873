//! The viewer's playback and input logic, in plain Rust: it takes abstract inputs and the
//! time since the last frame, and says what to draw; the window only translates keys and
//! mouse events and draws (so this is tested without a display).
//!
//! One or two sessions play on one timeline: comparing, each is shown at the common time or
//! at its own end, if sooner.

use std::sync::Arc;

use crate::render::map::{environment_image, icon_span};
use crate::render::{CellImage, Frame, Hit, Layout, Point, Rect, RunInfo, Scrollable, Trails};
use crate::world::{Action, Drone, Time};

use super::session::Session;

pub use super::input::{Effect, Input, SPEEDS, WHOLE_RUN_SECONDS, nearest_speed};

/// Zoom limits around "fit".
const MIN_ZOOM: f32 = 0.25;
const MAX_ZOOM: f32 = 256.0;
/// Rows a wheel click scrolls a list by.
const SCROLL_ROWS: usize = 3;

/// What a mouse drag is doing.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Drag {
    None,
    Scrub(Time),
    Pan { last: Point, moved: bool },
}

/// Playback position, view and toggles of one viewer.
pub struct ViewerState {
    /// The runs shown: one, or two of the same map (compare mode).
    pub sessions: Vec<Session>,
    /// The time shown.
    pub(super) t: Time,
    /// Fraction of a step past `t` while playing, in [0, 1).
    pub(super) sub_step: f64,
    pub(super) playing: bool,
    pub(super) reverse: bool,
    pub(super) speed: usize,
    pub layout: Layout,
    pub(super) selected: Option<(usize, Drone)>,
    pub help: bool,
    pub coverage_plot: bool,
    pub annotations: bool,
    pub legend: bool,
    pub environment: bool,
    pub trails: Trails,
    drag: Drag,
    pub(super) hover: Option<Point>,
    /// The "go to time" prompt's text while it is open.
    pub(super) prompt: Option<String>,
    /// A line for the user (a refused command, a saved file), and how long it stays.
    pub(super) message: Option<(String, f64)>,
    pub(super) frames: Vec<Frame>,
    pub(super) infos: Vec<RunInfo>,
    pub(super) env_image: Arc<CellImage>,
    pub(super) drones_scroll: usize,
    pub(super) events_scroll: usize,
    /// Where clicks landed on the last picture drawn.
    pub(super) hits: Vec<(Rect, Hit)>,
}

impl ViewerState {
    /// A viewer on one session: a replay opens playing, a live policy run too, a manual
    /// session waits for the user.
    pub fn new(session: Session, width: u32, height: u32) -> ViewerState {
        ViewerState::of(vec![session], width, height)
    }

    /// Two replays of one map on one timeline.
    pub fn compare(a: Session, b: Session, width: u32, height: u32) -> ViewerState {
        ViewerState::of(vec![a, b], width, height)
    }

    fn of(mut sessions: Vec<Session>, width: u32, height: u32) -> ViewerState {
        let frames: Vec<Frame> = sessions.iter_mut().map(|s| s.frame_at(0)).collect();
        let infos = sessions.iter().map(Session::info).collect();
        let env_image = Arc::new(environment_image(sessions[0].env(), 0));
        let manual = sessions[0].is_manual();
        let live = sessions[0].can_extend();
        let end = sessions.iter().map(Session::end).max().unwrap_or(0);
        let speed = if live {
            nearest_speed(20.0)
        } else {
            nearest_speed(end as f64 / WHOLE_RUN_SECONDS)
        };
        ViewerState {
            sessions,
            t: 0,
            sub_step: 0.0,
            playing: !manual,
            reverse: false,
            speed,
            layout: Layout::new(width, height),
            selected: None,
            help: false,
            coverage_plot: true,
            annotations: true,
            legend: true,
            environment: true,
            trails: Trails::Selected,
            drag: Drag::None,
            hover: None,
            prompt: None,
            message: None,
            frames,
            infos,
            env_image,
            drones_scroll: 0,
            events_scroll: 0,
            hits: Vec::new(),
        }
    }

    /// The first (or only) session.
    pub fn session(&self) -> &Session {
        &self.sessions[0]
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
    pub fn reverse(&self) -> bool {
        self.reverse
    }
    /// Steps per second.
    pub fn speed(&self) -> f64 {
        SPEEDS[self.speed]
    }
    pub fn selected(&self) -> Option<Drone> {
        self.selected.map(|s| s.1)
    }
    /// The selected drone with the run it belongs to.
    pub fn selected_in_run(&self) -> Option<(usize, Drone)> {
        self.selected
    }
    /// The first run's frame at the time shown.
    pub fn frame(&self) -> &Frame {
        &self.frames[0]
    }
    /// Every run's frame at the time shown (or its end).
    pub fn frames(&self) -> &[Frame] {
        &self.frames
    }
    pub fn infos(&self) -> &[RunInfo] {
        &self.infos
    }
    pub fn message(&self) -> Option<&str> {
        self.message.as_ref().map(|(m, _)| m.as_str())
    }
    /// The "go to time" prompt's text, while it is open.
    pub fn prompt(&self) -> Option<&str> {
        self.prompt.as_deref()
    }
    pub fn hover(&self) -> Option<Point> {
        self.hover
    }
    /// Shows `text` for a few seconds.
    pub fn say(&mut self, text: impl Into<String>) {
        self.message = Some((text.into(), 4.0));
    }
    /// The last time of the longest run.
    pub fn end(&self) -> Time {
        self.sessions.iter().map(Session::end).max().unwrap_or(0)
    }
    pub(super) fn can_extend(&self) -> bool {
        self.sessions[0].can_extend()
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
        let passes = matches!(
            input,
            Input::Resize { .. } | Input::MouseMove(_) | Input::Quit
        );
        if self.prompt.is_some() && !passes {
            return self.type_into_prompt(input);
        }
        match input {
            Input::TogglePlay => self.toggle_play(false),
            Input::ToggleReverse => self.toggle_play(true),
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
                let next = self.event_times().into_iter().find(|&t| t > self.t);
                match next {
                    Some(t) => self.seek(t),
                    None if self.can_extend() => {
                        let t = self.sessions[0].extend_past_next_decision();
                        self.seek(t);
                    }
                    None => self.seek(self.end()),
                }
            }
            Input::PreviousEvent => {
                self.playing = false;
                let t = self.t;
                let prev = self.event_times().into_iter().rev().find(|&e| e < t);
                self.seek(prev.unwrap_or(0));
            }
            Input::Home => self.seek(0),
            Input::End => {
                self.playing = false;
                self.seek(self.end());
            }
            Input::Faster => self.speed = (self.speed + 1).min(SPEEDS.len() - 1),
            Input::Slower => self.speed = self.speed.saturating_sub(1),
            Input::NextDecision => {
                self.playing = false;
                if self.can_extend() && self.t >= self.end() {
                    let t = self.sessions[0].extend_past_next_decision();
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
            Input::Wheel { clicks, at } => match self.hit_at(at) {
                Some(Hit::Scroll(list)) => {
                    let by = (clicks.abs().round() as usize).max(1) * SCROLL_ROWS;
                    let rows = match list {
                        Scrollable::Drones => &mut self.drones_scroll,
                        Scrollable::Events => &mut self.events_scroll,
                    };
                    *rows = if clicks > 0.0 {
                        rows.saturating_sub(by)
                    } else {
                        *rows + by
                    };
                }
                _ => self.zoom(1.25f32.powf(clicks), at),
            },
            Input::MouseDown(p) => match self.hit_at(p) {
                Some(Hit::Timeline { span }) => {
                    self.drag = Drag::Scrub(span);
                    self.playing = false;
                    self.scrub(p, span);
                }
                _ => {
                    self.drag = Drag::Pan {
                        last: p,
                        moved: false,
                    }
                }
            },
            Input::MouseMove(p) => {
                self.hover = Some(p);
                match self.drag {
                    Drag::Scrub(span) => self.scrub(p, span),
                    Drag::Pan { last, .. } => {
                        self.layout.pan.x += p.x - last.x;
                        self.layout.pan.y += p.y - last.y;
                        self.drag = Drag::Pan {
                            last: p,
                            moved: true,
                        };
                    }
                    Drag::None => {}
                }
            }
            Input::MouseUp(p) => {
                if let Drag::Pan { moved: false, .. } = self.drag {
                    self.click(p);
                }
                self.drag = Drag::None;
            }
            Input::CycleDrone => self.cycle_drone(),
            Input::ToggleHelp => self.help = !self.help,
            Input::ToggleCoverage => self.coverage_plot = !self.coverage_plot,
            Input::ToggleLegend => self.legend = !self.legend,
            Input::ToggleEnvironment => self.environment = !self.environment,
            Input::CycleTrails => {
                self.trails = match self.trails {
                    Trails::Selected => Trails::All,
                    Trails::All => Trails::None,
                    Trails::None => Trails::Selected,
                };
                let which = match self.trails {
                    Trails::Selected => "the selected drone's",
                    Trails::All => "every drone's",
                    Trails::None => "no",
                };
                self.say(format!("trails: {which}"));
            }
            Input::ToggleAnnotations => {
                self.annotations = !self.annotations;
                let none = if self.frames.iter().all(|f| f.annotations.is_empty()) {
                    " (none at this time: record them with `oprc run --annotations`)"
                } else {
                    ""
                };
                let state = if self.annotations { "on" } else { "off" };
                self.say(format!("policy annotations {state}{none}"));
            }
            Input::GoTo => {
                self.playing = false;
                self.prompt = Some(String::new());
            }
            Input::Escape => {
                if self.help {
                    self.help = false;
                } else {
                    return Some(Effect::Quit);
                }
            }
            Input::Char(_) | Input::Backspace | Input::Enter => {}
            Input::Command(action) => self.command(action),
            Input::SaveFrame => return Some(Effect::SaveFrame),
            Input::SaveReplay => {
                if self.sessions[0].record().is_some() {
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

    /// Input while the "go to time" prompt is open: digits, Backspace, Enter, Escape.
    fn type_into_prompt(&mut self, input: Input) -> Option<Effect> {
        let text = self.prompt.as_mut().expect("the prompt is open");
        match input {
            Input::Char(c) if c.is_ascii_digit() && text.len() < 12 => text.push(c),
            Input::Backspace => {
                text.pop();
            }
            Input::Enter => {
                let typed = self.prompt.take().unwrap_or_default();
                match typed.parse::<Time>() {
                    Ok(t) => {
                        self.seek(t);
                        if t > self.end() {
                            self.say(format!("the run ends at t = {}", self.end()));
                        }
                    }
                    Err(_) => self.say("type a time step, e.g. 1200"),
                }
            }
            Input::Escape | Input::GoTo => self.prompt = None,
            _ => {}
        }
        None
    }

    fn toggle_play(&mut self, reverse: bool) {
        if self.playing && self.reverse == reverse {
            self.playing = false;
        } else {
            self.playing = true;
            self.reverse = reverse;
            let end = self.end();
            if !reverse && self.t >= end && !self.can_extend() {
                // Play from the start again, as players do at the end.
                self.seek(0);
            } else if reverse && self.t == 0 {
                self.seek(end);
            }
        }
        self.sub_step = 0.0;
    }

    /// The times of every run's events, in order, without repeats.
    fn event_times(&mut self) -> Vec<Time> {
        let mut times: Vec<Time> = self
            .sessions
            .iter_mut()
            .flat_map(|s| s.events().iter().map(|e| e.t).collect::<Vec<_>>())
            .collect();
        times.sort_unstable();
        times.dedup();
        times
    }

    /// Shows the frames at `t` (clamped to what exists; a live session is advanced to it).
    pub fn seek(&mut self, t: Time) {
        let session = &mut self.sessions[0];
        if t > session.end() && session.can_extend() {
            session.extend_to(t);
        }
        let t = t.min(self.end());
        self.sub_step = 0.0;
        let live = self
            .sessions
            .iter()
            .any(|s| s.can_extend() || s.is_manual());
        if t != self.t || live || self.frames.iter().all(|f| f.time != t) {
            self.t = t;
            self.frames = self.sessions.iter_mut().map(|s| s.frame_at(t)).collect();
            if self
                .sessions
                .iter()
                .any(|s| s.can_extend() || s.is_manual())
            {
                self.infos = self.sessions.iter().map(Session::info).collect();
            }
        }
    }

    fn step_forward(&mut self) {
        let want = self.t + 1;
        self.seek(want);
        let manual = self.sessions[0].is_manual();
        if self.t < want && manual && self.can_extend() {
            self.select_waiting();
        }
    }

    /// Selects the first drone waiting for a command, unless a waiting one is selected.
    fn select_waiting(&mut self) {
        let waiting = self.sessions[0].waiting_for_command();
        if let Some(&first) = waiting.first()
            && self.selected.is_none_or(|(_, s)| !waiting.contains(&s))
        {
            self.selected = Some((0, first));
        }
    }

    fn play_for(&mut self, dt: f64) {
        let step = dt * self.speed();
        if self.reverse {
            let clock = (self.t as f64 + self.sub_step - step).max(0.0);
            let target = clock.floor() as Time;
            if target != self.t {
                self.seek(target);
            }
            if clock <= 0.0 {
                self.playing = false;
                self.sub_step = 0.0;
            } else {
                self.sub_step = clock - target as f64;
            }
            return;
        }
        let clock = self.t as f64 + self.sub_step + step;
        let target = clock.floor() as Time;
        if target > self.t {
            self.seek(target);
        }
        if self.t >= self.end() && !self.can_extend() {
            self.playing = false;
            self.sub_step = 0.0;
        } else if self.t < target {
            // A manual session waits for the user.
            self.playing = false;
            self.sub_step = 0.0;
            self.select_waiting();
        } else {
            self.sub_step = clock - target as f64;
        }
    }

    fn hit_at(&self, p: Point) -> Option<Hit> {
        self.hits
            .iter()
            .rev()
            .find(|(r, _)| r.contains(p))
            .map(|(_, h)| *h)
    }

    fn scrub(&mut self, p: Point, span: Time) {
        let Some(bar) = self
            .hits
            .iter()
            .find(|(_, h)| matches!(h, Hit::Timeline { .. }))
            .map(|(r, _)| *r)
        else {
            return;
        };
        let bar = bar.inset(4.0 * self.layout.ui());
        let t = crate::render::timebar::time_at(bar, span, p.x);
        self.seek(t);
    }

    /// The regions of the picture as it is now laid out.
    pub fn regions(&self) -> crate::render::Regions {
        crate::render::screen::regions(
            &self.layout,
            self.sessions[0].env(),
            self.sessions.len(),
            self.environment,
        )
    }

    fn zoom(&mut self, factor: f32, at: Point) {
        let old = self.layout.zoom;
        let new = (old * factor).clamp(MIN_ZOOM, MAX_ZOOM);
        if new == old {
            return;
        }
        // Keep the map point under the cursor where it is: every map scales about its
        // panel's centre plus the shared pan, so scale the cursor's offset from that point.
        let regions = self.regions();
        let panels = &regions.panels;
        let Some(panel) = panels.iter().find(|p| p.contains(at)).or(panels.last()) else {
            return;
        };
        let c = panel.center();
        let k = new / old;
        let (ox, oy) = (c.x + self.layout.pan.x, c.y + self.layout.pan.y);
        self.layout.pan.x = at.x - c.x - (at.x - ox) * k;
        self.layout.pan.y = at.y - c.y - (at.y - oy) * k;
        self.layout.zoom = new;
    }

    /// Selects the drone under `p` (a map icon, a failed marker, a drone table row), jumps to
    /// an event of the list, or clears the selection.
    fn click(&mut self, p: Point) {
        match self.hit_at(p) {
            Some(Hit::Drone(run, d)) => {
                self.selected = Some((run, d));
                return;
            }
            Some(Hit::Seek(t)) => {
                self.playing = false;
                self.seek(t);
                return;
            }
            Some(Hit::Scroll(_)) | Some(Hit::Timeline { .. }) => return,
            None => {}
        }
        let regions = self.regions();
        let offset = usize::from(self.environment);
        let mut best: Option<(f32, (usize, Drone))> = None;
        for (i, map) in regions.maps.iter().enumerate() {
            let Some(run) = i.checked_sub(offset) else {
                continue;
            };
            if !map.clip.contains(p) {
                continue;
            }
            let frame = &self.frames[run];
            let half = icon_span(map.cell, self.layout.ui()) / 2.0;
            let live = frame.drones.iter().map(|d| {
                let (x, y, _) = d.drawn_at(self.sub_step as f32);
                (d.drone, x, y)
            });
            let failed = frame
                .failed
                .iter()
                .map(|f| (f.drone, f.at.ground.0 as f32, f.at.ground.1 as f32));
            for (d, x, y) in live.chain(failed) {
                let c = map.to_pixel(x, y);
                let dist = (p.x - c.x).abs().max((p.y - c.y).abs());
                if dist <= half.max(6.0) && best.is_none_or(|(b, _)| dist < b) {
                    best = Some((dist, (run, d)));
                }
            }
        }
        self.selected = best.map(|(_, s)| s);
    }

    /// Tab: the next drone, failed ones included, over every run; then none.
    fn cycle_drone(&mut self) {
        let all: Vec<(usize, Drone)> = self
            .infos
            .iter()
            .enumerate()
            .flat_map(|(k, info)| (1..=info.drones).map(move |d| (k, Drone(d))))
            .collect();
        self.selected = match self.selected.and_then(|s| all.iter().position(|&d| d == s)) {
            Some(i) if i + 1 < all.len() => Some(all[i + 1]),
            Some(_) => None,
            None => all.first().copied(),
        };
    }

    fn command(&mut self, action: Action) {
        if !self.sessions[0].is_manual() {
            self.say("commands need `oprc play ENV --manual`");
            return;
        }
        if self.t != self.sessions[0].end() {
            self.say(super::session::CommandError::NotNow.to_string());
            return;
        }
        if self.selected.is_none() {
            self.selected = self.sessions[0]
                .waiting_for_command()
                .first()
                .map(|&d| (0, d));
        }
        let Some((_, drone)) = self.selected else {
            self.say(super::session::CommandError::NoDrone.to_string());
            return;
        };
        match self.sessions[0].command(drone, action) {
            Err(e) => self.say(format!("refused: {e}")),
            Ok(()) => {
                let waiting = self.sessions[0].waiting_for_command();
                match waiting.first() {
                    // Select the next drone that needs a command.
                    Some(&next) => self.selected = Some((0, next)),
                    // Every waiting drone has its command: run the step.
                    None => {
                        self.say(format!("{drone}: {action}"));
                        self.step_forward();
                    }
                }
            }
        }
    }
}
