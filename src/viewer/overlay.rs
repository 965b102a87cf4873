//! What the viewer draws over a frame's scene: the timeline bar with its event markers, the
//! speed and status line, the selected drone's trail, messages, the coverage plot and the
//! help. All of it is scene commands, so a saved PNG shows what the window shows.

use crate::render::{Anchor, Color, Command, EventKind, Layout, Point, Rect, Scene};

use super::state::ViewerState;

const BAR_BG: Color = Color::rgb(220, 220, 220);
const BAR_DONE: Color = Color::rgb(120, 140, 190);
const BAR_HEAD: Color = Color::rgb(20, 30, 80);
const MARK_DECISION: Color = Color::rgb(90, 90, 90);
const MARK_FAILURE: Color = Color::rgb(200, 0, 0);
const MARK_COMPLETION: Color = Color::rgb(0, 150, 0);
const TRAIL: Color = Color::rgba(250, 200, 20, 220);
const PANEL: Color = Color::rgba(255, 255, 255, 235);
const PANEL_EDGE: Color = Color::rgb(60, 60, 60);
const PLOT_LINE: Color = Color::rgb(20, 60, 160);
const BOUND_LINE: Color = Color::rgb(200, 0, 0);
const TEXT: Color = Color::rgb(0, 0, 0);
const MESSAGE: Color = Color::rgb(150, 0, 0);
const WAITING: Color = Color::rgb(0, 110, 0);

/// Text size of the status line and overlays.
const SIZE: f32 = 16.0;

/// The timeline bar along the bottom edge, under the timer.
pub fn timeline_bar(layout: &Layout) -> Rect {
    let w = layout.width as f32;
    let h = layout.height as f32;
    Rect::new(12.0, h - 11.0, (w - 24.0).max(1.0), 8.0)
}

/// Adds the overlays of `state` to `scene`.
pub fn add(state: &mut ViewerState, scene: &mut Scene) {
    trail(state, scene);
    bar(state, scene);
    status(state, scene);
    if state.coverage_plot {
        plot(state, scene);
    }
    if state.help {
        help(state, scene);
    }
}

fn text(scene: &mut Scene, s: &str, at: Point, color: Color) {
    scene.commands.push(Command::Text {
        text: s.to_string(),
        at,
        anchor: Anchor::TopLeft,
        size: SIZE,
        color,
    });
}

/// ProggyClean is monospaced: a character advances half the line height.
fn width_of(s: &str) -> f32 {
    s.chars().count() as f32 * SIZE * 0.5
}

fn rect(scene: &mut Scene, r: Rect, color: Color) {
    scene.commands.push(Command::Rect { rect: r, color });
}

fn line(scene: &mut Scene, from: Point, to: Point, width: f32, color: Color) {
    scene.commands.push(Command::Line {
        from,
        to,
        width,
        color,
    });
}

fn trail(state: &mut ViewerState, scene: &mut Scene) {
    if state.selected().is_none() {
        return;
    }
    let map = state.layout.maps(state.frame().env.grid())[1];
    let points: Vec<Point> = state
        .trail()
        .iter()
        .map(|p| map.to_pixel(p.x, p.y))
        .collect();
    let w = (map.cell * 0.15).clamp(1.5, 4.0);
    for pair in points.windows(2) {
        line(scene, pair[0], pair[1], w, TRAIL);
    }
}

fn bar(state: &mut ViewerState, scene: &mut Scene) {
    let r = timeline_bar(&state.layout);
    let end = state.session.end().max(1) as f32;
    rect(scene, r, BAR_BG);
    let now = (state.time() as f32 + state.sub_step() as f32) / end;
    rect(
        scene,
        Rect::new(r.x, r.y, r.w * now.min(1.0), r.h),
        BAR_DONE,
    );
    // One marker per pixel column at most: thousands of decisions stay cheap to draw.
    let mut last_x = f32::NEG_INFINITY;
    let events: Vec<_> = state.session.events().to_vec();
    for e in events {
        let x = (r.x + r.w * e.t as f32 / end).round();
        let (color, h) = match e.kind {
            EventKind::Decision => (MARK_DECISION, r.h / 2.0),
            EventKind::Failure(_) => (MARK_FAILURE, r.h),
            EventKind::Completion => (MARK_COMPLETION, r.h),
        };
        if e.kind == EventKind::Decision && x == last_x {
            continue;
        }
        last_x = x;
        rect(scene, Rect::new(x, r.y + r.h - h, 1.0, h), color);
    }
    let x = r.x + r.w * now.min(1.0);
    rect(
        scene,
        Rect::new((x - 1.5).round(), r.y - 2.0, 3.0, r.h + 4.0),
        BAR_HEAD,
    );
}

fn status(state: &mut ViewerState, scene: &mut Scene) {
    let speed = state.speed();
    let speed = if speed < 1.0 {
        format!("1/{:.0}", 1.0 / speed)
    } else {
        format!("{speed:.0}")
    };
    let mode = if state.playing() { "playing" } else { "paused" };
    let live = if state.session.is_manual() {
        " | manual"
    } else if state.session.can_extend() {
        " | live"
    } else {
        ""
    };
    let top = format!(
        "{mode} | {speed} steps/s | end {}{live} | h: help",
        state.session.end()
    );
    let right = state.layout.width as f32 - 12.0;
    text(scene, &top, Point::new(right - width_of(&top), 2.0), TEXT);

    // The selected drone and its action, just above the timer line.
    let y = state.layout.height as f32 - 12.0 - 30.0 - SIZE;
    let mut x = 12.0;
    if let Some(id) = state.selected() {
        let frame = state.frame();
        let what = match frame.drones.iter().find(|d| d.drone == id) {
            Some(d) => {
                let p = d.position();
                let action = match d.action() {
                    Some(a) => format!("{a} ({:.0}% done)", 100.0 * d.progress()),
                    None => match state.session.queued(id) {
                        Some(a) => format!("waiting, next: {a}"),
                        None => "waiting".to_string(),
                    },
                };
                format!(
                    "{id} at ({}, {}) {:?}: {action}",
                    p.ground.0, p.ground.1, p.altitude
                )
            }
            None => format!("{id}: failed"),
        };
        text(scene, &what, Point::new(x, y), TEXT);
        x += width_of(&what) + SIZE;
    }
    let waiting = state.session.waiting_for_command();
    if !waiting.is_empty() && state.time() == state.session.end() {
        let ids: Vec<String> = waiting.iter().map(|d| d.0.to_string()).collect();
        let s = format!("waiting for a command: {}", ids.join(" "));
        text(scene, &s, Point::new(x, y), WAITING);
        // Mark each waiting drone with a green outline on the knowledge map.
        let map = state.layout.maps(state.frame().env.grid())[1];
        let frame = state.frame().clone();
        for d in frame.drones.iter().filter(|d| waiting.contains(&d.drone)) {
            let (dx, dy, h) = d.drawn_at(0.0);
            let c = map.to_pixel(dx, dy);
            let half = crate::render::scene::drone_side(map.cell, h) / 2.0 + 2.0;
            let w = 2.0;
            let corners = [
                Point::new(c.x - half, c.y - half),
                Point::new(c.x + half, c.y - half),
                Point::new(c.x + half, c.y + half),
                Point::new(c.x - half, c.y + half),
            ];
            for i in 0..4 {
                line(scene, corners[i], corners[(i + 1) % 4], w, WAITING);
            }
        }
    }
    if let Some(m) = state.message().map(str::to_string) {
        let y = y - SIZE - 2.0;
        let w = width_of(&m);
        rect(scene, Rect::new(10.0, y - 1.0, w + 4.0, SIZE + 2.0), PANEL);
        text(scene, &m, Point::new(12.0, y), MESSAGE);
    }
}

fn boxed(scene: &mut Scene, r: Rect) {
    rect(scene, r, PANEL);
    let c = [
        Point::new(r.x, r.y),
        Point::new(r.x + r.w, r.y),
        Point::new(r.x + r.w, r.y + r.h),
        Point::new(r.x, r.y + r.h),
    ];
    for i in 0..4 {
        line(scene, c[i], c[(i + 1) % 4], 1.0, PANEL_EDGE);
    }
}

fn plot(state: &mut ViewerState, scene: &mut Scene) {
    let (w, h) = (300.0, 150.0);
    let r = Rect::new(
        state.layout.width as f32 - w - 16.0,
        state.layout.height as f32 - h - 60.0,
        w,
        h,
    );
    boxed(scene, r);
    text(
        scene,
        "coverage over time",
        Point::new(r.x + 6.0, r.y + 4.0),
        TEXT,
    );
    let inner = Rect::new(r.x + 8.0, r.y + 24.0, r.w - 16.0, r.h - 40.0);
    let end = state.session.end().max(1);
    let bound = state.session.lower_bound();
    // The time axis reaches the lower bound when it is later than the end.
    let span = bound.map_or(end, |b| b.max(end)).max(1) as f32;
    let series = state.coverage_series().to_vec();
    let px = |t: f32, c: f64| {
        Point::new(
            inner.x + inner.w * t / span,
            inner.y + inner.h * (1.0 - c as f32),
        )
    };
    line(
        scene,
        px(0.0, 0.0),
        px(span, 0.0),
        1.0,
        Color::rgb(150, 150, 150),
    );
    for pair in series.windows(2) {
        let a = px(pair[0].0 as f32, pair[0].1);
        let b = px(pair[1].0 as f32, pair[1].1);
        line(scene, a, b, 2.0, PLOT_LINE);
    }
    let now = px(state.time() as f32, 0.0);
    line(
        scene,
        Point::new(now.x, inner.y),
        now,
        1.0,
        Color::rgb(20, 30, 80),
    );
    let mut label = format!("t = 0..{end}");
    if let Some(b) = bound {
        let x = px(b as f32, 0.0).x;
        line(
            scene,
            Point::new(x, inner.y),
            Point::new(x, inner.y + inner.h),
            2.0,
            BOUND_LINE,
        );
        label.push_str(&format!("   lower bound {b}"));
    }
    text(
        scene,
        &label,
        Point::new(r.x + 6.0, r.y + r.h - SIZE - 2.0),
        TEXT,
    );
}

/// The help overlay lines (the window's key map).
pub fn help_lines(manual: bool) -> Vec<&'static str> {
    let mut lines = vec![
        "Space      play / pause",
        "Right/Left one time step (Shift: next/previous event)",
        "n          next decision (live: run the policy to it)",
        "Home/End   first / last step",
        "+ / -      speed (1/4 to 1024 steps per second)",
        "bar        click or drag the timeline bar to scrub",
        "wheel, drag zoom / pan",
        "Tab, click select a drone (trail and action shown)",
        "c          coverage over time (lower bound in red)",
        "a          policy annotations (paths, territories, tree edges)",
        "w          save the session as a replay",
        "h or ?     this help",
    ];
    if manual {
        lines.extend([
            "-- manual commands for the selected drone --",
            "q w e / a d / z x c   NW N NE / W E / SW S SE",
            "numpad 7 8 9 4 6 1 2 3 as well",
            "s or numpad 5: Hover   r / PgUp: Ascend   v / PgDn: Descend",
            "0 fit   p save PNG   Esc quit",
        ]);
    } else {
        lines.extend(["f fit   s save PNG   Esc or q quit"]);
    }
    lines
}

fn help(state: &mut ViewerState, scene: &mut Scene) {
    let lines = help_lines(state.session.is_manual());
    let w = lines.iter().map(|l| width_of(l)).fold(0.0, f32::max) + 24.0;
    let h = lines.len() as f32 * (SIZE + 2.0) + 20.0;
    let r = Rect::new(
        ((state.layout.width as f32 - w) / 2.0).round(),
        ((state.layout.height as f32 - h) / 2.0).round(),
        w,
        h,
    );
    boxed(scene, r);
    for (i, l) in lines.iter().enumerate() {
        text(
            scene,
            l,
            Point::new(r.x + 12.0, r.y + 10.0 + i as f32 * (SIZE + 2.0)),
            TEXT,
        );
    }
}
