//! What the window draws over the composed picture: the hover tooltip, the selected drone's
//! line, the "go to time" prompt, messages and the help. All of it is scene commands, so a
//! saved PNG shows what the window shows.

use crate::render::font;
use crate::render::header::run_letter;
use crate::render::layout::size;
use crate::render::map::drones_at;
use crate::render::palette::{self, INK, MUTED};
use crate::render::{Anchor, Point, Rect, Regions, Scene};
use crate::world::{DetailReq, Drone, PatchInfo, Position, Time};

use super::state::ViewerState;

/// Adds the overlays of `state` to `scene`, laid out in `regions`.
pub fn add(state: &ViewerState, regions: &Regions, scene: &mut Scene) {
    status_right(state, regions, scene);
    if let Some(p) = state.hover()
        && state.prompt().is_none()
        && !state.help
    {
        let lines = tooltip_lines(state, regions, p);
        if !lines.is_empty() {
            tooltip(state, scene, p, &lines);
        }
    }
    if let Some(m) = state.message() {
        message(state, regions, scene, m);
    }
    if let Some(typed) = state.prompt() {
        prompt(state, scene, typed);
    }
    if state.help {
        help(state, scene);
    }
}

fn text_size(state: &ViewerState) -> f32 {
    (size::TEXT * state.layout.ui()).round()
}

/// The right end of the status line: the selected drone, who waits, and the help key.
fn status_right(state: &ViewerState, regions: &Regions, scene: &mut Scene) {
    let ui = state.layout.ui();
    let size = text_size(state);
    let mut parts = Vec::new();
    if let Some((run, d)) = state.selected_in_run() {
        parts.push(selected_text(state, run, d));
    }
    let waiting = state.session().waiting_for_command();
    if !waiting.is_empty() && state.time() == state.session().end() {
        let ids: Vec<String> = waiting.iter().map(|d| d.0.to_string()).collect();
        parts.push(format!("waiting for a command: drone {}", ids.join(", ")));
    }
    parts.push("h: help".to_string());
    let line = parts.join("   ");
    let pad = (size::PAD * ui).round();
    let y = regions.bottom.y + pad * 0.5 + (state.layout.line() - size) / 2.0;
    let width = font::text_width(&line, size);
    let x = regions.bottom.right() - 2.0 * pad;
    let bg = Rect::new(x - width - 6.0 * ui, y - 2.0, width + 6.0 * ui, size + 4.0);
    scene.rect(bg, palette::PANEL);
    scene.text(&line, Point::new(x, y.round()), Anchor::TopRight, size, INK);
}

/// "drone 2 (A) at (3, 4) High: NE 40%" or "drone 2 failed at t = 800 at (3, 4) High".
fn selected_text(state: &ViewerState, run: usize, d: Drone) -> String {
    let frame = &state.frames()[run];
    let tag = if state.sessions.len() > 1 {
        format!(" ({})", run_letter(run))
    } else {
        String::new()
    };
    if let Some(f) = frame.failed.iter().find(|f| f.drone == d) {
        return format!(
            "{d}{tag} failed at t = {} at ({}, {}) {:?}",
            f.t, f.at.ground.0, f.at.ground.1, f.at.altitude
        );
    }
    match frame.drones.iter().find(|f| f.drone == d) {
        Some(f) => {
            let p = f.position();
            let action = match f.action() {
                Some(a) => format!("{a} ({:.0}% done)", 100.0 * f.progress()),
                None => match state.session().queued(d) {
                    Some(a) => format!("waiting, next: {a}"),
                    None => "waiting".to_string(),
                },
            };
            format!(
                "{d}{tag} at ({}, {}) {:?}: {action}",
                p.ground.0, p.ground.1, p.altitude
            )
        }
        None => format!("{d}{tag}: not deployed"),
    }
}

/// When an event happened, said against the time shown.
fn when(t: Time, now: Time, what: &str, who: Drone) -> String {
    if t <= now {
        format!("{what} at t = {t} by {who}")
    } else {
        format!("{what} later, at t = {t} by {who}")
    }
}

/// The tooltip for the cell under `p`: coordinates, class, what is known, and when it was
/// first seen, classified and covered, and by whom; the drones on it.
pub fn tooltip_lines(state: &ViewerState, regions: &Regions, p: Point) -> Vec<String> {
    let Some(i) = regions.panels.iter().position(|r| r.contains(p)) else {
        return Vec::new();
    };
    let Some(pos) = regions.maps[i].cell_at(p) else {
        return Vec::new();
    };
    let env = state.session().env();
    let Some(patch) = env.patch(pos) else {
        return vec![format!("({}, {}) out of bounds", pos.0, pos.1)];
    };
    let class = match patch.detail() {
        DetailReq::Close => "Close (must be seen from Low)",
        DetailReq::Far => "Far (seen from either altitude)",
    };
    let mut lines = vec![format!("({}, {}) · {class}", pos.0, pos.1)];
    // The environment panel speaks of every run; a knowledge map of its own.
    let runs: Vec<usize> = match i.checked_sub(usize::from(state.environment)) {
        Some(run) => vec![run],
        None => (0..state.sessions.len()).collect(),
    };
    for run in runs {
        let tag = if state.sessions.len() > 1 {
            format!("{}: ", run_letter(run))
        } else {
            String::new()
        };
        lines.extend(
            cell_lines(state, run, pos)
                .into_iter()
                .map(|l| format!("{tag}{l}")),
        );
    }
    lines
}

fn cell_lines(state: &ViewerState, run: usize, pos: Position) -> Vec<String> {
    let frame = &state.frames()[run];
    let now = frame.time;
    let events = state.sessions[run].run_record().cell(pos);
    let known = match frame.known(pos) {
        Some(PatchInfo::Unseen) | None => "known: nothing (Unseen)".to_string(),
        Some(PatchInfo::Classified(_)) => "known: Close, not covered yet (Classified)".to_string(),
        Some(PatchInfo::FullyObserved(_)) => "known: covered (FullyObserved)".to_string(),
    };
    let mut lines = vec![known];
    match events.first_seen() {
        Some((t, d)) => lines.push(when(t, now, "first seen", d)),
        None => lines.push("never seen in this run".to_string()),
    }
    if let Some((t, d)) = events.classified {
        lines.push(when(t, now, "classified from High", d));
    }
    match events.covered {
        Some((t, d)) => lines.push(when(t, now, "covered", d)),
        None => lines.push("never covered in this run".to_string()),
    }
    let here = drones_at(frame, pos);
    if !here.is_empty() {
        let names: Vec<String> = here
            .iter()
            .map(|(d, alt)| match alt {
                Some(a) => format!("{} ({a:?})", d.0),
                None => format!("{} (failed)", d.0),
            })
            .collect();
        lines.push(format!("drones here: {}", names.join(", ")));
    }
    lines
}

fn tooltip(state: &ViewerState, scene: &mut Scene, p: Point, lines: &[String]) {
    let ui = state.layout.ui();
    let size = (size::SMALL * ui).round();
    let row = (size::SMALL * size::LEADING * ui).round();
    let pad = (6.0 * ui).round();
    let w = lines
        .iter()
        .map(|l| font::text_width(l, size))
        .fold(0.0, f32::max)
        + 2.0 * pad;
    let h = lines.len() as f32 * row + 2.0 * pad;
    let (sw, sh) = (state.layout.width as f32, state.layout.height as f32);
    // Below and right of the cursor, flipped to stay on screen.
    let mut x = p.x + 16.0 * ui;
    let mut y = p.y + 16.0 * ui;
    if x + w > sw {
        x = (p.x - 12.0 * ui - w).max(0.0);
    }
    if y + h > sh {
        y = (p.y - 12.0 * ui - h).max(0.0);
    }
    let r = Rect::new(x.round(), y.round(), w.ceil(), h.ceil());
    scene.boxed(r, palette::OVERLAY, palette::FRAME);
    for (i, l) in lines.iter().enumerate() {
        let color = if i == 0 { INK } else { MUTED };
        scene.text(
            l,
            Point::new(r.x + pad, r.y + pad + i as f32 * row),
            Anchor::TopLeft,
            size,
            color,
        );
    }
}

fn message(state: &ViewerState, regions: &Regions, scene: &mut Scene, m: &str) {
    let ui = state.layout.ui();
    let size = text_size(state);
    let w = font::text_width(m, size) + 12.0 * ui;
    let h = size * 1.5;
    let r = Rect::new(
        (12.0 * ui).round(),
        (regions.bottom.y - h - 6.0 * ui).round(),
        w.ceil(),
        h.round(),
    );
    scene.boxed(r, palette::OVERLAY, palette::FRAME);
    scene.text(
        m,
        Point::new(r.x + 6.0 * ui, r.y + (h - size) / 2.0),
        Anchor::TopLeft,
        size,
        palette::ALERT,
    );
}

fn prompt(state: &ViewerState, scene: &mut Scene, typed: &str) {
    let ui = state.layout.ui();
    let size = (size::TITLE * ui).round();
    let text = format!("go to t = {typed}▏");
    let hint = format!("0 to {}; Enter: go, Esc: cancel", state.end());
    let small = text_size(state);
    let w = font::text_width(&text, size).max(font::text_width(&hint, small)) + 32.0 * ui;
    let h = size * 1.4 + small * 1.4 + 16.0 * ui;
    let r = Rect::new(
        ((state.layout.width as f32 - w) / 2.0).round(),
        ((state.layout.height as f32 - h) / 2.0).round(),
        w.ceil(),
        h.ceil(),
    );
    scene.boxed(r, palette::OVERLAY, INK);
    scene.text(
        &text,
        Point::new(r.x + 16.0 * ui, r.y + 8.0 * ui),
        Anchor::TopLeft,
        size,
        INK,
    );
    scene.text(
        &hint,
        Point::new(r.x + 16.0 * ui, r.y + 8.0 * ui + size * 1.4),
        Anchor::TopLeft,
        small,
        MUTED,
    );
}

/// The help overlay lines (the window's key map): `(keys, what they do)`.
pub fn help_lines(manual: bool, live: bool) -> Vec<(&'static str, &'static str)> {
    let mut lines = vec![
        ("Space", "play / pause"),
        ("b", "play backwards / pause"),
        (
            "Right / Left",
            "one time step (Shift: next / previous event)",
        ),
        ("n", "next decision (live: run the policy to it)"),
        ("Home / End", "first / last step"),
        ("+ / -", "speed (1/4 to 100 000 steps per second)"),
        ("g", "go to a time step (type it, Enter)"),
        ("time line", "click or drag to scrub"),
        (
            "wheel",
            "zoom every map at the cursor (over a list: scroll)",
        ),
        ("drag", "pan every map"),
        ("Tab, click", "select a drone (failed ones too)"),
        (
            "hover",
            "a cell's history: seen, classified, covered, by whom",
        ),
        ("click an event", "go to its time"),
        ("t", "trails: selected drone / every drone / none"),
        ("c", "coverage over time (dashed: lower bound)"),
        ("a", "policy annotations (paths, territories, tree edges)"),
        ("l", "legend"),
        ("m", "the true environment beside the knowledge map"),
    ];
    if manual || live {
        lines.push(("W", "save the session as a replay"));
    }
    if manual {
        lines.extend([
            ("q w e / a d / z x c", "command NW N NE / W E / SW S SE"),
            ("numpad 1-9", "the same; 5 or s: Hover"),
            ("r / PgUp, v / PgDn", "Ascend, Descend"),
            ("0, p", "fit, save PNG"),
        ]);
    } else {
        lines.push(("f, s", "fit, save PNG"));
    }
    lines.push(("h or ?", "this help; Esc closes it, then quits"));
    lines
}

fn help(state: &ViewerState, scene: &mut Scene) {
    let ui = state.layout.ui();
    let size = text_size(state);
    let row = (size::TEXT * size::LEADING * ui).round();
    let lines = help_lines(state.session().is_manual(), state.session().can_extend());
    let keys_w = lines
        .iter()
        .map(|(k, _)| font::text_width(k, size))
        .fold(0.0, f32::max);
    let what_w = lines
        .iter()
        .map(|(_, w)| font::text_width(w, size))
        .fold(0.0, f32::max);
    let pad = (14.0 * ui).round();
    let w = keys_w + what_w + 3.0 * pad;
    let h = lines.len() as f32 * row + 2.0 * pad;
    let r = Rect::new(
        ((state.layout.width as f32 - w) / 2.0).max(0.0).round(),
        ((state.layout.height as f32 - h) / 2.0).max(0.0).round(),
        w.ceil(),
        h.ceil(),
    );
    scene.boxed(r, palette::OVERLAY, INK);
    for (i, (k, what)) in lines.iter().enumerate() {
        let y = r.y + pad + i as f32 * row;
        scene.text(k, Point::new(r.x + pad, y), Anchor::TopLeft, size, INK);
        scene.text(
            what,
            Point::new(r.x + 2.0 * pad + keys_w, y),
            Anchor::TopLeft,
            size,
            MUTED,
        );
    }
}
