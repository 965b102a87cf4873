//! The time line along the bottom: one track per run with its decisions, failures and
//! completion marked, the play head, and a labelled time axis.

use crate::world::Time;

use super::layout::{Layout, size};
use super::legend::{Mark, Marks};
use super::palette::{self, HALO, INK};
use super::scene::{Anchor, Color, Point, Rect, Scene};
use super::timeline::{Event, EventKind};

/// The tracks' area inside the bottom region (what a click or drag scrubs).
pub fn bar_rect(layout: &Layout, bottom: Rect, runs: usize) -> Rect {
    let ui = layout.ui();
    let pad = (size::PAD * ui).round();
    let status = layout.line();
    let track = (7.0 * ui).round();
    let h = track * runs.max(1) as f32 + 2.0 * ui * (runs.max(1) - 1) as f32;
    Rect::new(
        pad * 2.0,
        (bottom.y + pad * 0.5 + status + 6.0 * ui).round(),
        (bottom.w - 4.0 * pad).max(1.0),
        h.round(),
    )
}

/// The time at pixel column `x` of the bar.
pub fn time_at(bar: Rect, span: Time, x: f32) -> Time {
    let f = ((x - bar.x) / bar.w).clamp(0.0, 1.0) as f64;
    (f * span as f64).round() as Time
}

/// A failure on the time line: a downward triangle in the drone's colour, outlined.
pub fn failure_marker(scene: &mut Scene, tip: Point, h: f32, color: Color) {
    let w = h * 0.6;
    let tri = |d: f32| {
        [
            Point::new(tip.x - w - d, tip.y - h - d),
            Point::new(tip.x + w + d, tip.y - h - d),
            Point::new(tip.x, tip.y + d * 1.5),
        ]
    };
    scene.triangle(tri(1.5), INK);
    scene.triangle(tri(0.0), color);
}

/// The completion on the time line: a flag on a pole whose foot is at `foot`.
pub fn completion_marker(scene: &mut Scene, foot: Point, h: f32) {
    scene.rect(Rect::new(foot.x - 1.0, foot.y - h, 2.0, h), INK);
    scene.triangle(
        [
            Point::new(foot.x + 1.0, foot.y - h),
            Point::new(foot.x + 1.0 + h * 0.6, foot.y - h * 0.78),
            Point::new(foot.x + 1.0, foot.y - h * 0.56),
        ],
        palette::COMPLETION,
    );
}

/// One run's track: its done part, its end, and its events.
pub struct Track<'a> {
    pub end: Time,
    pub events: &'a [Event],
    /// The run's colour in compare mode (`None` for a single run).
    pub color: Option<Color>,
}

/// Draws the tracks, the head at `now` and the axis from 0 to `span`.
pub fn draw(
    scene: &mut Scene,
    layout: &Layout,
    bar: Rect,
    span: Time,
    now: f64,
    tracks: &[Track<'_>],
    marks: &mut Marks,
) {
    let ui = layout.ui();
    let span_f = span.max(1) as f32;
    let x_of = |t: f64| bar.x + bar.w * (t as f32 / span_f).min(1.0);
    let track_h = (7.0 * ui).round();
    for (i, track) in tracks.iter().enumerate() {
        let y = bar.y + i as f32 * (track_h + 2.0 * ui);
        let row = Rect::new(bar.x, y, bar.w, track_h);
        scene.rect(row, palette::TIMELINE_TRACK);
        let done = palette::TIMELINE_DONE;
        let reach = x_of(now.min(track.end as f64)) - bar.x;
        scene.rect(Rect::new(bar.x, y, reach.max(0.0), track_h), done);
        if let Some(c) = track.color {
            scene.rect(Rect::new(bar.x - 5.0 * ui, y, 3.0 * ui, track_h), c);
        }
        // After its end a shorter run has nothing: hatch-free, just the bare track ends.
        let end_x = x_of(track.end as f64);
        if track.end < span {
            scene.rect(
                Rect::new(end_x, y, bar.right() - end_x, track_h),
                palette::PANEL,
            );
        }
        // One decision tick per pixel column at most: thousands stay cheap to draw.
        let tick = (1.5 * ui).round().max(1.0);
        let mut last_x = f32::NEG_INFINITY;
        for e in track
            .events
            .iter()
            .filter(|e| e.kind == EventKind::Decision)
        {
            let x = x_of(e.t as f64).round();
            if x >= last_x + tick {
                marks.insert(Mark::TimelineDecision);
                scene.rect(
                    Rect::new(x, y + track_h * 0.45, tick, track_h * 0.55),
                    palette::TICK,
                );
                last_x = x;
            }
        }
        for e in track.events {
            match e.kind {
                EventKind::Failure(d) => {
                    marks.insert(Mark::TimelineFailure);
                    let tip = Point::new(x_of(e.t as f64), y + track_h * 0.5);
                    failure_marker(scene, tip, track_h * 0.9, palette::drone_color(d));
                }
                EventKind::Completion => {
                    marks.insert(Mark::TimelineCompletion);
                    completion_marker(
                        scene,
                        Point::new(x_of(e.t as f64), y + track_h),
                        track_h * 1.6,
                    );
                }
                EventKind::Decision => {}
            }
        }
    }
    // The head across every track.
    let x = x_of(now);
    let head = Rect::new(
        (x - 1.5 * ui).round(),
        bar.y - 3.0 * ui,
        (3.0 * ui).round(),
        bar.h + 6.0 * ui,
    );
    scene.rect(head.inset(-1.0), HALO);
    scene.rect(head, INK);
    axis(scene, layout, bar, span);
}

/// Ticks at a round step with their times under the bar.
fn axis(scene: &mut Scene, layout: &Layout, bar: Rect, span: Time) {
    let ui = layout.ui();
    let text = (size::SMALL * ui).round();
    let label_w = super::font::text_width(&span.to_string(), text) + 24.0 * ui;
    let most = (bar.w / label_w).floor().max(1.0) as Time;
    let step = nice_step(span.max(1), most);
    let y = bar.bottom() + 2.0 * ui;
    let mut t = 0;
    while t <= span {
        let x = bar.x + bar.w * t as f32 / span.max(1) as f32;
        scene.rect(Rect::new(x.round(), y, 1.0, 4.0 * ui), palette::MUTED);
        scene.text(
            &t.to_string(),
            Point::new(x, y + 4.0 * ui + text / 2.0),
            Anchor::Center,
            text,
            palette::MUTED,
        );
        t += step;
    }
}

/// The smallest step of 1, 2 or 5 times a power of ten that puts at most `most` ticks on
/// `0..=span`.
pub fn nice_step(span: Time, most: Time) -> Time {
    let mut power = 1;
    loop {
        for m in [1, 2, 5] {
            let step = m * power;
            if span / step < most {
                return step;
            }
        }
        power *= 10;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_come_at_round_steps() {
        assert_eq!(nice_step(3348, 10), 500);
        assert_eq!(nice_step(34, 10), 5);
        assert_eq!(nice_step(100_000, 8), 20_000);
        assert_eq!(nice_step(1, 10), 1);
    }
}
