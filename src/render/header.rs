//! What a picture says about the run it shows: the header (map, policy and its parameters,
//! drones, seed, dropout, result, lower bound and ratio) and the map panels' titles.

use crate::bound::lower_bound;
use crate::formats::replay::Replay;
use crate::world::PolicySpec;
use crate::world::Time;

use super::font;
use super::layout::{Layout, size};
use super::palette::{self, INK};
use super::scene::{Anchor, Point, Rect, Scene};
use super::timeline::Timeline;

/// The facts of one run the header shows.
#[derive(Clone, Debug, PartialEq)]
pub struct RunInfo {
    /// The map's name (its file's stem).
    pub map: String,
    pub width: i32,
    pub height: i32,
    pub cells: usize,
    pub close_cells: usize,
    pub policy: PolicySpec,
    pub drones: u32,
    pub seed: u64,
    pub dropout: f64,
    /// The last time step: the coverage time when completed.
    pub end: Time,
    pub completed: bool,
    /// A live scenario whose end is still to come.
    pub live: bool,
    pub lower_bound: Option<Time>,
}

impl RunInfo {
    /// The facts of a recorded run; `map` names it when the replay does not.
    pub fn of_replay(replay: &Replay, timeline: &Timeline, map: &str) -> RunInfo {
        let env = timeline.env();
        let start = replay
            .config()
            .start
            .unwrap_or_else(|| env.footprint().default_start());
        RunInfo {
            map: replay.map.clone().unwrap_or_else(|| map.to_string()),
            width: env.grid().width(),
            height: env.grid().height(),
            cells: env.footprint().len(),
            close_cells: env.close_count(),
            policy: replay.policy.clone(),
            drones: replay.drones,
            seed: replay.seed,
            dropout: replay.dropout,
            end: timeline.end(),
            completed: timeline.completed(),
            live: false,
            lower_bound: Some(lower_bound(env, start, replay.drones).value()),
        }
    }

    /// Coverage time over the lower bound, for a completed run.
    pub fn ratio(&self) -> Option<f64> {
        let b = self.lower_bound.filter(|&b| b > 0)?;
        self.completed.then(|| self.end as f64 / b as f64)
    }

    /// The policy with its parameters: `online` or `script(script="1:Ascend")`.
    pub fn policy_text(&self) -> String {
        if self.policy.params.is_empty() {
            return self.policy.name.clone();
        }
        let params: Vec<String> = self
            .policy
            .params
            .iter()
            .map(|(k, v)| match v {
                serde_json::Value::String(s) => format!("{k}=\"{s}\""),
                other => format!("{k}={other}"),
            })
            .collect();
        format!("{}({})", self.policy.name, params.join(", "))
    }

    /// Drones, seed and dropout.
    pub fn setup_text(&self) -> String {
        format!(
            "{} drone{} · seed {} · dropout {}",
            self.drones,
            if self.drones == 1 { "" } else { "s" },
            self.seed,
            self.dropout
        )
    }

    /// How it ended, the lower bound and the ratio.
    pub fn result_text(&self) -> String {
        let mut s = if self.live {
            format!("live, now t = {}", self.end)
        } else if self.completed {
            format!("completed at t = {}", self.end)
        } else {
            format!("not completed by t = {}", self.end)
        };
        if let Some(b) = self.lower_bound {
            s.push_str(&format!(" · lower bound {b}"));
        }
        if let Some(r) = self.ratio() {
            s.push_str(&format!(" · ratio {r:.3}"));
        }
        s
    }

    /// How it ended, in few words (a compare panel's title).
    pub fn short_result_text(&self) -> String {
        let mut s = if self.live {
            format!("live, t = {}", self.end)
        } else if self.completed {
            format!("covered at {}", self.end)
        } else {
            format!("uncovered at {}", self.end)
        };
        if let Some(b) = self.lower_bound {
            s.push_str(&format!(" · bound {b}"));
        }
        if let Some(r) = self.ratio() {
            s.push_str(&format!(" · ratio {r:.3}"));
        }
        s
    }

    /// The map line: name, size and cells.
    pub fn map_text(&self) -> String {
        format!(
            "{} · {}×{}, {} cells ({} Close)",
            self.map, self.width, self.height, self.cells, self.close_cells
        )
    }
}

/// The header along the top: the map, then the run (or, comparing, what is compared).
pub fn draw(scene: &mut Scene, layout: &Layout, r: Rect, runs: &[&RunInfo]) {
    let ui = layout.ui();
    let pad = (size::PAD * ui).round();
    scene.rect(r, palette::PANEL);
    scene.rect(Rect::new(r.x, r.bottom() - 1.0, r.w, 1.0), palette::FRAME);
    let title = (size::TITLE * ui).round();
    let text = (size::TEXT * ui).round();
    let width = r.w - 2.0 * pad;
    let Some(first) = runs.first() else {
        return;
    };
    scene.text(
        &font::fit(&first.map_text(), title, width),
        Point::new(r.x + pad, r.y + pad),
        Anchor::TopLeft,
        title,
        INK,
    );
    let second = if runs.len() == 1 {
        format!(
            "{} · {} · {}",
            first.policy_text(),
            first.setup_text(),
            first.result_text()
        )
    } else {
        let names: Vec<String> = runs
            .iter()
            .enumerate()
            .map(|(i, run)| format!("{} = {}", run_letter(i), run.policy_text()))
            .collect();
        format!(
            "comparing {} runs on one timeline: {}",
            runs.len(),
            names.join(", ")
        )
    };
    scene.text(
        &font::fit(&second, text, width),
        Point::new(r.x + pad, r.y + pad + title * size::LEADING),
        Anchor::TopLeft,
        text,
        palette::MUTED,
    );
}

/// The letter naming run `i` in compare mode.
pub fn run_letter(i: usize) -> char {
    (b'A' + (i % 26) as u8) as char
}

/// A map panel's title: one line, or two (the run's own header in compare mode).
pub fn panel_title(
    scene: &mut Scene,
    layout: &Layout,
    r: Rect,
    lines: &[String],
    accent: Option<super::scene::Color>,
) {
    let ui = layout.ui();
    let text = (size::TEXT * ui).round();
    let mut x = r.x;
    if let Some(c) = accent {
        let s = (text * 0.8).round();
        scene.rect(Rect::new(x, r.y + (layout.line() - s) / 2.0, s, s), c);
        x += s + 4.0 * ui;
    }
    for (i, line) in lines.iter().enumerate() {
        // The first line names the panel; the second (a run's result) is smaller.
        let (color, text) = if i == 0 {
            (INK, text)
        } else {
            (palette::MUTED, (size::SMALL * ui).round())
        };
        scene.text(
            &font::fit(line, text, r.right() - x),
            Point::new(
                x,
                r.y + i as f32 * layout.line() + (layout.line() - text) / 2.0,
            ),
            Anchor::TopLeft,
            text,
            color,
        );
    }
}
