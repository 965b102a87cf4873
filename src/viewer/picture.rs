//! The picture of a viewer's state: the composed screen of its runs, then its overlays.

use std::sync::Arc;

use crate::render::{RunView, Scene, Screen, ScreenOptions, compose};

use super::overlay;
use super::state::ViewerState;

impl ViewerState {
    /// The play state for the status line.
    fn transport(&self) -> String {
        let speed = self.speed();
        let speed = if speed < 1.0 {
            format!("1/{:.0}", 1.0 / speed)
        } else {
            format!("{speed:.0}")
        };
        let state = match (self.playing, self.reverse) {
            (false, _) => "‖ paused",
            (true, false) => "▶ playing",
            (true, true) => "◀ backwards",
        };
        let mode = if self.sessions[0].is_manual() {
            " · manual"
        } else if self.can_extend() {
            " · live"
        } else {
            ""
        };
        let unit = if self.speed() == 1.0 { "step" } else { "steps" };
        format!("{state} · {speed} {unit}/s{mode}")
    }

    /// The picture of the current state, composed, with where clicks land.
    pub fn screen(&mut self) -> Screen {
        let waiting = if self.t == self.sessions[0].end() {
            self.sessions[0].waiting_for_command()
        } else {
            Vec::new()
        };
        let options = ScreenOptions {
            time: self.t,
            sub_step: self.sub_step as f32,
            selected: self.selected,
            annotations: self.annotations,
            trails: self.trails,
            environment: self.environment,
            legend: self.legend,
            plot: self.coverage_plot,
            hover: self.hover,
            transport: Some(self.transport()),
            drones_scroll: self.drones_scroll,
            events_scroll: self.events_scroll,
            waiting,
        };
        // Each session's events are brought up to date before the views borrow them.
        for s in self.sessions.iter_mut() {
            s.events();
        }
        let runs: Vec<RunView<'_>> = self
            .sessions
            .iter()
            .enumerate()
            .map(|(k, s)| RunView {
                info: &self.infos[k],
                frame: &self.frames[k],
                record: s.run_record(),
                events: s.listed_events(),
                history: s.history(),
            })
            .collect();
        let screen = compose(&self.layout, &runs, Arc::clone(&self.env_image), &options);
        drop(runs);
        self.hits = screen.hits.clone();
        screen
    }

    /// The picture of the current state: the composed screen plus the viewer's overlays.
    pub fn scene(&mut self) -> Scene {
        let screen = self.screen();
        let mut scene = screen.scene;
        overlay::add(self, &screen.regions, &mut scene);
        scene
    }
}
