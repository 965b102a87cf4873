//! The side panel: the drones (status, altitude, action, cells covered, busy and idle time),
//! the coverage over time, the events to jump to and the legend.

use crate::world::{Action, Altitude, Drone, MoveHistory, Time};

use super::font;
use super::frame::Frame;
use super::header::{RunInfo, run_letter};
use super::icons;
use super::layout::{Layout, size};
use super::legend::{self, Mark, Marks};
use super::palette::{self, INK, MUTED};
use super::record::RunRecord;
use super::scene::{Anchor, Point, Rect, Scene};
use super::timeline::{Event, EventKind};

/// What a click on part of the picture does.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Hit {
    /// Go to this time (an event in the list).
    Seek(Time),
    /// Select drone `.1` of run `.0` (a row of the drone table).
    Drone(usize, Drone),
    /// The time line: scrub over `0..=span`.
    Timeline { span: Time },
    /// The drone table or the event list: the wheel scrolls it.
    Scroll(Scrollable),
}

/// The lists that scroll.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Scrollable {
    Drones,
    Events,
}

/// One run as the side panel shows it.
pub struct SideRun<'a> {
    pub info: &'a RunInfo,
    pub frame: &'a Frame,
    pub record: &'a RunRecord,
    pub events: &'a [Event],
    pub history: &'a MoveHistory,
}

/// What the side panel shows.
pub struct SideOptions {
    pub plot: bool,
    pub legend: bool,
    pub selected: Option<(usize, Drone)>,
    /// First row shown of the drone table and of the event list.
    pub drones_scroll: usize,
    pub events_scroll: usize,
    /// The time shown (each run's frame is at this time or its end).
    pub now: f64,
}

/// Draws the side panel in `r`; `marks` are the map's marks, for the legend.
pub fn draw(
    scene: &mut Scene,
    layout: &Layout,
    r: Rect,
    runs: &[SideRun<'_>],
    options: &SideOptions,
    marks: &Marks,
    hits: &mut Vec<(Rect, Hit)>,
) {
    let mut marks = marks.clone();
    if options.plot && runs.iter().any(|r| r.info.lower_bound.is_some()) {
        marks.insert(Mark::LowerBound);
    }
    let marks = &marks;
    let ui = layout.ui();
    let pad = (size::PAD * ui).round();
    scene.rect(r, palette::PANEL);
    scene.rect(Rect::new(r.x, r.y, 1.0, r.h), palette::FRAME);
    let inner = Rect::new(r.x + pad, r.y + pad * 0.5, r.w - 2.0 * pad, r.h - pad);
    let row = (size::SMALL * size::LEADING * ui).round();
    let title_h = layout.line();
    let legend_h = if options.legend {
        title_h + legend_height(layout, inner.w, marks)
    } else {
        0.0
    };
    let plot_h = if options.plot {
        title_h + (110.0 * ui).round()
    } else {
        0.0
    };
    let rest = (inner.h - legend_h - plot_h).max(0.0);
    let drone_rows: usize = runs
        .iter()
        .map(|run| run.info.drones as usize + 1)
        .sum::<usize>();
    let drones_h = (title_h + row * drone_rows as f32)
        .min((rest * 0.55).max(title_h + 3.0 * row))
        .min(rest);
    let mut y = inner.y;
    scene.clipped(Rect::new(inner.x, y, inner.w, drones_h), |scene| {
        drone_table(
            scene,
            layout,
            Rect::new(inner.x, y, inner.w, drones_h),
            runs,
            options,
            hits,
        );
    });
    y += drones_h;
    if options.plot {
        let pr = Rect::new(inner.x, y, inner.w, plot_h);
        scene.clipped(pr, |scene| {
            coverage_plot(scene, layout, pr, runs, options.now)
        });
        y += plot_h;
    }
    let events_h = (inner.bottom() - legend_h - y).max(0.0);
    if events_h > title_h + row {
        let er = Rect::new(inner.x, y, inner.w, events_h);
        scene.clipped(er, |scene| {
            event_list(scene, layout, er, runs, options, hits)
        });
    }
    if options.legend {
        let lr = Rect::new(inner.x, inner.bottom() - legend_h, inner.w, legend_h);
        scene.clipped(lr, |scene| draw_legend(scene, layout, lr, marks));
    }
}

fn section_title(scene: &mut Scene, layout: &Layout, r: Rect, text: &str) {
    let ui = layout.ui();
    let size = (size::TEXT * ui).round();
    scene.text(
        text,
        Point::new(r.x, r.y + (layout.line() - size) / 2.0 + 1.0),
        Anchor::TopLeft,
        size,
        INK,
    );
    scene.rect(
        Rect::new(r.x, r.y + layout.line() - 1.0, r.w, 1.0),
        palette::FRAME,
    );
}

/// What a drone is doing, in a few words: its action and how far it is.
fn action_text(frame: &Frame, d: Drone) -> String {
    match frame.drones.iter().find(|f| f.drone == d) {
        Some(f) => match f.action() {
            Some(a) => format!("{} {:.0}%", a.short_name(), 100.0 * f.progress()),
            None => "waiting".to_string(),
        },
        None => "—".to_string(),
    }
}

fn state_text(frame: &Frame, d: Drone) -> String {
    if let Some(f) = frame.failed.iter().find(|f| f.drone == d) {
        return format!("failed {}", f.t);
    }
    match frame.drones.iter().find(|f| f.drone == d) {
        Some(f) => match (f.position().altitude, f.action()) {
            (Altitude::Low, Some(Action::MoveVertical(_))) => "Low ↑".to_string(),
            (Altitude::High, Some(Action::MoveVertical(_))) => "High ↓".to_string(),
            (Altitude::Low, _) => "Low".to_string(),
            (Altitude::High, _) => "High".to_string(),
        },
        None => "—".to_string(),
    }
}

fn drone_table(
    scene: &mut Scene,
    layout: &Layout,
    r: Rect,
    runs: &[SideRun<'_>],
    options: &SideOptions,
    hits: &mut Vec<(Rect, Hit)>,
) {
    let ui = layout.ui();
    let text = (size::SMALL * ui).round();
    let row = (size::SMALL * size::LEADING * ui).round();
    let total: u32 = runs.iter().map(|run| run.info.drones).sum();
    section_title(scene, layout, r, &format!("Drones ({total})"));
    hits.push((r, Hit::Scroll(Scrollable::Drones)));
    // Columns: tag, state and action from their left edges, then three numbers aligned
    // at their right edges.
    let w = r.w;
    let lefts = [0.0, 0.10, 0.31].map(|f| r.x + f * w);
    let rights = [0.70, 0.85, 1.0].map(|f| r.x + f * w);
    let number_w = font::text_width("00000", text);
    let room = [
        lefts[2] - lefts[1] - 4.0 * ui,
        rights[0] - number_w - lefts[2],
    ];
    let mut y = r.y + layout.line();
    let head = |scene: &mut Scene, y: f32, first: &str| {
        for (i, h) in [first, "state", "action"].iter().enumerate() {
            scene.text(h, Point::new(lefts[i], y), Anchor::TopLeft, text, MUTED);
        }
        for (i, h) in ["cells", "busy", "idle"].iter().enumerate() {
            scene.text(h, Point::new(rights[i], y), Anchor::TopRight, text, MUTED);
        }
    };
    let mut rows: Vec<(usize, Drone)> = Vec::new();
    for (k, run) in runs.iter().enumerate() {
        rows.extend((1..=run.info.drones).map(|d| (k, Drone(d))));
    }
    let fits = (((r.bottom() - y) / row).floor() as usize).saturating_sub(1);
    let skip = options
        .drones_scroll
        .min(rows.len().saturating_sub(fits.max(1)));
    head(scene, y, if runs.len() > 1 { "run" } else { "" });
    y += row;
    let mut last_run = None;
    let shown = rows.iter().skip(skip).take(fits);
    for &(k, d) in shown {
        let run = &runs[k];
        let t = run.frame.time;
        let rr = Rect::new(r.x, y, r.w, row);
        if options.selected == Some((k, d)) {
            scene.rect(rr, palette::TIMELINE_TRACK);
        }
        hits.push((rr, Hit::Drone(k, d)));
        let color = palette::drone_color(d);
        let label = if runs.len() > 1 && last_run != Some(k) {
            format!("{}{}", run_letter(k), d.0)
        } else {
            d.0.to_string()
        };
        last_run = Some(k);
        let (lw, lh) = icons::label_size(&label, text * 0.9);
        icons::label(
            scene,
            Rect::new(lefts[0], y + (row - lh) / 2.0, lw, lh),
            &label,
            text * 0.9,
            color,
        );
        let track = run.record.drone(d);
        let busy = track.map_or(0, |tr| tr.busy(t));
        let idle = track.map_or(0, |tr| tr.idle(t));
        let covered = track.map_or(0, |tr| tr.covered_by(t));
        let words = [state_text(run.frame, d), action_text(run.frame, d)];
        for (i, c) in words.iter().enumerate() {
            let at = Point::new(lefts[i + 1], y);
            scene.text(&font::fit(c, text, room[i]), at, Anchor::TopLeft, text, INK);
        }
        for (i, n) in [covered as u64, busy, idle].iter().enumerate() {
            let at = Point::new(rights[i], y);
            scene.text(&n.to_string(), at, Anchor::TopRight, text, INK);
        }
        y += row;
    }
    if rows.len() > fits {
        let more = format!(
            "rows {}–{} of {} (wheel scrolls)",
            skip + 1,
            (skip + fits).min(rows.len()),
            rows.len()
        );
        scene.text(
            &more,
            Point::new(r.right(), r.y + 2.0),
            Anchor::TopRight,
            text,
            MUTED,
        );
    }
}

/// Coverage over time of every run, with the lower bound.
fn coverage_plot(scene: &mut Scene, layout: &Layout, r: Rect, runs: &[SideRun<'_>], now: f64) {
    let ui = layout.ui();
    let text = (size::SMALL * ui).round();
    section_title(scene, layout, r, "Coverage over time");
    let left = font::text_width("100%", text) + 6.0 * ui;
    let plot = Rect::new(
        r.x + left,
        r.y + layout.line() + 6.0 * ui,
        r.w - left - 6.0 * ui,
        r.h - layout.line() - 6.0 * ui - text * 1.6,
    );
    if plot.w < 10.0 || plot.h < 10.0 {
        return;
    }
    let span = runs
        .iter()
        .map(|run| run.info.end.max(run.info.lower_bound.unwrap_or(0)))
        .max()
        .unwrap_or(1)
        .max(1);
    let px = |t: f64, f: f64| {
        Point::new(
            plot.x + plot.w * (t / span as f64) as f32,
            plot.bottom() - plot.h * f as f32,
        )
    };
    for (f, label) in [(0.0, "0%"), (0.5, "50%"), (1.0, "100%")] {
        let y = px(0.0, f).y;
        scene.rect(
            Rect::new(plot.x, y.round(), plot.w, 1.0),
            palette::TIMELINE_TRACK,
        );
        scene.text(
            label,
            Point::new(plot.x - 4.0 * ui, y - text / 2.0),
            Anchor::TopRight,
            text,
            MUTED,
        );
    }
    scene.rect(Rect::new(plot.x, plot.y, 1.0, plot.h), palette::FRAME);
    let step = super::timebar::nice_step(span, 4);
    let mut t = 0;
    while t <= span {
        let p = px(t as f64, 0.0);
        scene.text(
            &t.to_string(),
            Point::new(p.x, p.y + 2.0 * ui + text / 2.0),
            Anchor::Center,
            text,
            MUTED,
        );
        t += step;
    }
    for (k, run) in runs.iter().enumerate() {
        let color = palette::RUN_COLORS[k % 2];
        let cells = run.info.cells.max(1) as f64;
        let samples = (plot.w / 2.0).max(2.0) as u64;
        let end = run.info.end;
        // Coverage moves in steps: each sample holds until the next.
        let mut points: Vec<Point> = Vec::new();
        let mut last: Option<f64> = None;
        for i in 0..=samples {
            let t = end * i / samples;
            let f = run.record.covered_at(t) as f64 / cells;
            if let Some(prev) = last {
                points.push(px(t as f64, prev));
            }
            points.push(px(t as f64, f));
            last = Some(f);
        }
        for pair in points.windows(2) {
            scene.line(pair[0], pair[1], 2.0 * ui, color);
        }
        if let Some(b) = run.info.lower_bound {
            let x = px(b as f64, 0.0).x;
            dashed_vline(scene, x, plot.y, plot.bottom(), 1.5 * ui, color);
        }
    }
    let x = px(now.min(span as f64), 0.0).x;
    scene.rect(Rect::new(x.round(), plot.y, 1.0, plot.h), INK);
    if runs.len() > 1 {
        // Which line is which run: the letters in their colours, as in the panel titles.
        let mut x = r.right();
        for k in (0..runs.len()).rev() {
            let letter = run_letter(k).to_string();
            scene.text(
                &letter,
                Point::new(x, r.y + (layout.line() - text) / 2.0),
                Anchor::TopRight,
                text,
                palette::RUN_COLORS[k % 2],
            );
            x -= font::text_width(&letter, text) + 6.0 * ui;
        }
    }
}

fn dashed_vline(scene: &mut Scene, x: f32, y0: f32, y1: f32, w: f32, color: super::scene::Color) {
    let dash = 4.0 * w;
    let mut y = y0;
    while y < y1 {
        scene.line(
            Point::new(x, y),
            Point::new(x, (y + dash).min(y1)),
            w,
            color,
        );
        y += 2.0 * dash;
    }
}

/// The rows of the event list: failures first, then completion, coverage milestones and
/// the policy's decisions. Decisions, which may be many thousands, are only named, by
/// `(time, run, index in its history)`, and written out when shown.
pub struct EventRows {
    pub first: Vec<(Time, String)>,
    pub decisions: Vec<(Time, usize, usize)>,
}

impl EventRows {
    pub fn len(&self) -> usize {
        self.first.len() + self.decisions.len()
    }
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// Row `i`: its time and text.
    pub fn row(&self, i: usize, runs: &[SideRun<'_>]) -> (Time, String) {
        if let Some(r) = self.first.get(i) {
            return r.clone();
        }
        let (t, k, e) = self.decisions[i - self.first.len()];
        let cmds: Vec<String> = runs[k].history[e]
            .commands
            .iter()
            .map(|(d, a)| format!("{}:{}", d.0, a.short_name()))
            .collect();
        (t, format!("{}{}", run_tag(runs, k), cmds.join(" ")))
    }
}

fn run_tag(runs: &[SideRun<'_>], k: usize) -> String {
    if runs.len() > 1 {
        format!("{}: ", run_letter(k))
    } else {
        String::new()
    }
}

/// The event list's rows (see [`EventRows`]).
pub fn event_rows(runs: &[SideRun<'_>]) -> EventRows {
    let tag = |k: usize| run_tag(runs, k);
    let mut failures = Vec::new();
    let mut ends = Vec::new();
    let mut milestones = Vec::new();
    let mut decisions = Vec::new();
    for (k, run) in runs.iter().enumerate() {
        for e in run.events {
            match e.kind {
                EventKind::Failure(d) => {
                    let at = run
                        .frame
                        .failed
                        .iter()
                        .find(|f| f.drone == d)
                        .map(|f| format!(" at ({}, {})", f.at.ground.0, f.at.ground.1))
                        .unwrap_or_default();
                    failures.push((e.t, format!("{}{d} failed{at}", tag(k))));
                }
                EventKind::Completion => ends.push((e.t, format!("{}every cell covered", tag(k)))),
                EventKind::Decision => {}
            }
        }
        if !run.info.completed && !run.info.live {
            ends.push((
                run.info.end,
                format!("{}stopped uncovered (time limit)", tag(k)),
            ));
        }
        let covered = run.record.covered_times();
        let cells = run.info.cells.max(1);
        for pct in [25, 50, 75, 90] {
            let need = (cells * pct).div_ceil(100);
            if let Some(&t) = covered.get(need.saturating_sub(1)) {
                milestones.push((t, format!("{}{pct}% covered", tag(k))));
            }
        }
        decisions.extend(run.history.iter().enumerate().map(|(i, e)| (e.t, k, i)));
    }
    milestones.sort();
    // Each history is in time order already; a stable sort merges the runs'.
    if runs.len() > 1 {
        decisions.sort_by_key(|&(t, _, _)| t);
    }
    EventRows {
        first: failures.into_iter().chain(ends).chain(milestones).collect(),
        decisions,
    }
}

fn event_list(
    scene: &mut Scene,
    layout: &Layout,
    r: Rect,
    runs: &[SideRun<'_>],
    options: &SideOptions,
    hits: &mut Vec<(Rect, Hit)>,
) {
    let ui = layout.ui();
    let text = (size::SMALL * ui).round();
    let row = (size::SMALL * size::LEADING * ui).round();
    let rows = event_rows(runs);
    section_title(
        scene,
        layout,
        r,
        &format!("Events ({}; click to go)", rows.len()),
    );
    hits.push((r, Hit::Scroll(Scrollable::Events)));
    let mut y = r.y + layout.line();
    let fits = ((r.bottom() - y) / row).floor().max(0.0) as usize;
    let skip = options
        .events_scroll
        .min(rows.len().saturating_sub(fits.max(1)));
    let time_w = font::text_width("t = 000000", text);
    for i in skip..(skip + fits).min(rows.len()) {
        let (t, what) = rows.row(i, runs);
        let rr = Rect::new(r.x, y, r.w, row);
        if (options.now - t as f64).abs() < 0.5 {
            scene.rect(rr, palette::TIMELINE_TRACK);
        }
        hits.push((rr, Hit::Seek(t)));
        scene.text(
            &format!("t = {t}"),
            Point::new(r.x, y),
            Anchor::TopLeft,
            text,
            MUTED,
        );
        scene.text(
            &font::fit(&what, text, r.w - time_w - 4.0 * ui),
            Point::new(r.x + time_w + 4.0 * ui, y),
            Anchor::TopLeft,
            text,
            INK,
        );
        y += row;
    }
}

/// The legend's entries in the order drawn.
pub fn legend_marks(marks: &Marks) -> Vec<Mark> {
    marks.iter().copied().collect()
}

fn legend_columns(layout: &Layout, width: f32) -> usize {
    if width >= 300.0 * layout.ui() { 2 } else { 1 }
}

fn legend_height(layout: &Layout, width: f32, marks: &Marks) -> f32 {
    let ui = layout.ui();
    let row = (size::SMALL * 1.55 * ui).round();
    let cols = legend_columns(layout, width);
    marks.len().div_ceil(cols) as f32 * row + 4.0 * ui
}

fn draw_legend(scene: &mut Scene, layout: &Layout, r: Rect, marks: &Marks) {
    let ui = layout.ui();
    section_title(scene, layout, r, "Legend (l hides)");
    let text = (size::SMALL * ui).round();
    let row = (size::SMALL * 1.55 * ui).round();
    let cols = legend_columns(layout, r.w);
    let col_w = r.w / cols as f32;
    let sample = (row - 2.0 * ui).round();
    let entries = legend_marks(marks);
    let per_col = entries.len().div_ceil(cols);
    for (i, mark) in entries.iter().enumerate() {
        let (col, line) = (i / per_col.max(1), i % per_col.max(1));
        let x = r.x + col as f32 * col_w;
        let y = r.y + layout.line() + 4.0 * ui + line as f32 * row;
        let s = Rect::new(x, y, sample, sample);
        legend::sample(scene, *mark, s, palette::DRONE_COLORS[0]);
        scene.text(
            &font::fit(mark.label(), text, col_w - sample - 8.0 * ui),
            Point::new(x + sample + 4.0 * ui, y + (sample - text) / 2.0),
            Anchor::TopLeft,
            text,
            INK,
        );
    }
}
