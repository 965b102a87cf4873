//! The legend: an entry for every colour and mark on screen, each with a sample drawn by the
//! same code that draws the mark on the map.

use std::collections::BTreeSet;

use super::icons;
use super::palette::{self, INK};
use super::scene::{Color, Point, Rect, Scene};

/// Something a map or the timeline draws that needs explaining.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Mark {
    Close,
    Far,
    Unseen,
    Classified,
    OutOfBounds,
    DroneLow,
    DroneHigh,
    Failed,
    Count,
    Selected,
    Waiting,
    Trail,
    Path,
    Territory,
    TreeEdge,
    TimelineDecision,
    TimelineFailure,
    TimelineCompletion,
    LowerBound,
}

impl Mark {
    /// What the entry says.
    pub fn label(self) -> &'static str {
        match self {
            Mark::Close => "Close (needs Low)",
            Mark::Far => "Far",
            Mark::Unseen => "Unseen",
            Mark::Classified => "Classified: seen High",
            Mark::OutOfBounds => "out of bounds",
            Mark::DroneLow => "Low drone",
            Mark::DroneHigh => "High drone + its view",
            Mark::Failed => "failed drone",
            Mark::Count => "drones on one cell",
            Mark::Selected => "selected drone",
            Mark::Waiting => "waits for a command",
            Mark::Trail => "trail (last moves)",
            Mark::Path => "planned path",
            Mark::Territory => "territory",
            Mark::TreeEdge => "spanning-tree edge",
            Mark::TimelineDecision => "time line: decision",
            Mark::TimelineFailure => "time line: failure",
            Mark::TimelineCompletion => "time line: covered",
            Mark::LowerBound => "plot: lower bound",
        }
    }
}

/// The marks in use, collected while drawing.
pub type Marks = BTreeSet<Mark>;

/// Draws the sample of `mark` in the square `r`; `color` is the drone colour samples of
/// drone marks use.
pub fn sample(scene: &mut Scene, mark: Mark, r: Rect, color: Color) {
    let c = r.center();
    let cell = r.inset(r.w * 0.1);
    let span = r.w * 0.85;
    match mark {
        Mark::Close => scene.rect(cell, palette::CLOSE),
        Mark::Far => scene.rect(cell, palette::FAR),
        Mark::Unseen => {
            scene.rect(cell, palette::UNSEEN);
            scene.text(
                "?",
                c,
                super::scene::Anchor::Center,
                cell.h * 0.8,
                palette::UNSEEN_MARK,
            );
        }
        Mark::Classified => {
            scene.rect(cell, palette::CLOSE);
            super::map::classified_half(scene, cell);
        }
        Mark::OutOfBounds => {
            scene.rect(cell, palette::PANEL);
            scene.frame(cell, 1.0, palette::FRAME);
        }
        Mark::DroneLow => {
            scene.rect(cell, palette::FAR);
            icons::drone(scene, c, span * 0.8, color);
        }
        Mark::DroneHigh => {
            scene.rect(cell, palette::FAR);
            icons::view_outline(scene, cell, 1.5, color);
            icons::drone(scene, c, span * 0.55, color);
        }
        Mark::Failed => {
            scene.rect(cell, palette::CLOSE);
            icons::failed(scene, c, span * 0.8, color);
        }
        Mark::Count => {
            scene.rect(cell, palette::FAR);
            icons::drone(
                scene,
                Point::new(c.x - span * 0.15, c.y - span * 0.1),
                span * 0.6,
                color,
            );
            let size = (r.h * 0.36).max(6.0);
            let w = super::font::text_width("×3", size) + size * 0.5;
            icons::count_badge(
                scene,
                Point::new(cell.right() - w, cell.bottom() - size * 1.15),
                3,
                size,
            );
        }
        Mark::Selected => {
            scene.rect(cell, palette::FAR);
            icons::drone(scene, c, span * 0.6, color);
            icons::selection(scene, cell, 1.5);
        }
        Mark::Waiting => {
            scene.rect(cell, palette::FAR);
            icons::drone(scene, c, span * 0.6, color);
            icons::waiting(scene, cell, 1.2);
        }
        Mark::Trail => {
            scene.rect(cell, palette::FAR);
            let trail = palette::with_alpha(color, palette::TRAIL_ALPHA);
            let pts = [
                Point::new(cell.x + 2.0, cell.bottom() - 3.0),
                Point::new(c.x, cell.y + 4.0),
                Point::new(cell.right() - 2.0, cell.bottom() - 5.0),
            ];
            icons::cased_path(scene, &pts, 2.0, trail, palette::HALO);
        }
        Mark::Path => {
            scene.rect(cell, palette::FAR);
            let pts = [
                Point::new(cell.x + 1.0, c.y),
                Point::new(cell.right() - 1.0, c.y),
            ];
            icons::cased_path(scene, &pts, 3.0, color, INK);
        }
        Mark::Territory => {
            scene.rect(cell, palette::FAR);
            scene.rect(cell, palette::with_alpha(color, palette::TERRITORY_ALPHA));
            icons::outline(scene, cell.inset(1.0), 2.0, color);
        }
        Mark::TreeEdge => {
            scene.rect(cell, palette::FAR);
            scene.line(
                Point::new(cell.x, c.y),
                Point::new(cell.right(), c.y),
                1.5,
                palette::INK,
            );
        }
        Mark::TimelineDecision => {
            scene.rect(
                Rect::new(cell.x, c.y - 2.0, cell.w, 4.0),
                palette::TIMELINE_TRACK,
            );
            scene.rect(Rect::new(c.x - 0.5, c.y - 2.0, 1.0, 4.0), palette::TICK);
        }
        Mark::TimelineFailure => super::timebar::failure_marker(scene, c, r.h * 0.7, color),
        Mark::LowerBound => {
            let mut y = cell.y;
            while y < cell.bottom() {
                scene.line(
                    Point::new(c.x, y),
                    Point::new(c.x, (y + 3.0).min(cell.bottom())),
                    1.5,
                    palette::RUN_COLORS[0],
                );
                y += 6.0;
            }
        }
        Mark::TimelineCompletion => {
            super::timebar::completion_marker(scene, Point::new(c.x, cell.bottom()), r.h * 0.8)
        }
    }
}
