//! The marks drawn over map cells, each in one function so the map and its legend draw
//! them alike. Every mark has a dark outline and a white halo, so it reads on Close (dark),
//! Far (light) and Unseen (grey) cells alike.

use super::palette::{self, HALO, INK};
use super::scene::{Color, Point, Rect, Scene};

/// The thesis's pictograph in a drone's colour: a cross of two bars with a circle at each
/// end, `span` pixels across.
pub fn drone(scene: &mut Scene, c: Point, span: f32, color: Color) {
    let arm = span * 0.34;
    let bar = (span * 0.13).max(1.5);
    let radius = (span * 0.17).max(1.5);
    let ends = [
        (
            Point::new(c.x - arm, c.y - arm),
            Point::new(c.x + arm, c.y + arm),
        ),
        (
            Point::new(c.x + arm, c.y - arm),
            Point::new(c.x - arm, c.y + arm),
        ),
    ];
    // Halo, outline, colour: three passes of the same shape, each narrower.
    for (grow, paint) in [(2.5, HALO), (1.25, INK), (0.0, color)] {
        for (a, b) in ends {
            scene.line(a, b, bar + 2.0 * grow, paint);
        }
        for (a, b) in ends {
            scene.circle(a, radius + grow, paint);
            scene.circle(b, radius + grow, paint);
        }
    }
}

/// The square outline of what a High drone sees: in its colour between two dark edges, so
/// the cells inside stay visible.
pub fn view_outline(scene: &mut Scene, r: Rect, width: f32, color: Color) {
    outline(scene, r, width + 2.0, INK);
    outline(scene, r.inset(1.0), width, color);
}

/// A failed drone: a white disc ringed in its colour, crossed out in black.
pub fn failed(scene: &mut Scene, c: Point, span: f32, color: Color) {
    let r = (span * 0.5).max(5.0);
    scene.circle(c, r + 1.5, INK);
    scene.circle(c, r, color);
    scene.circle(c, r * 0.68, HALO);
    let m = r * 0.45;
    let w = (r * 0.26).max(1.5);
    scene.line(
        Point::new(c.x - m, c.y - m),
        Point::new(c.x + m, c.y + m),
        w,
        INK,
    );
    scene.line(
        Point::new(c.x + m, c.y - m),
        Point::new(c.x - m, c.y + m),
        w,
        INK,
    );
}

/// How many drones share a cell: a dark badge with the number, its top-left corner at `at`.
pub fn count_badge(scene: &mut Scene, at: Point, n: usize, size: f32) -> Rect {
    let text = format!("×{n}");
    let w = super::font::text_width(&text, size) + size * 0.5;
    let r = Rect::new(at.x.round(), at.y.round(), w.ceil(), (size * 1.15).ceil());
    scene.rect(r.inset(-1.0), HALO);
    scene.rect(r, INK);
    scene.text(&text, r.center(), super::scene::Anchor::Center, size, HALO);
    r
}

/// A drone's number on a tag of its colour.
pub fn label(scene: &mut Scene, r: Rect, text: &str, size: f32, color: Color) {
    scene.rect(r, INK);
    scene.rect(r.inset(1.0), color);
    scene.text(
        text,
        r.center(),
        super::scene::Anchor::Center,
        size,
        palette::ink_on(color),
    );
}

/// The size of a drone's tag for `text`.
pub fn label_size(text: &str, size: f32) -> (f32, f32) {
    (
        (super::font::text_width(text, size) + size * 0.6).ceil(),
        (size * 1.2).ceil(),
    )
}

/// The selected drone: four corner brackets around `r`.
pub fn selection(scene: &mut Scene, r: Rect, width: f32) {
    let arm = (r.w.min(r.h) * 0.32).max(4.0);
    for (paint, w) in [(HALO, width + 2.0), (INK, width)] {
        for (cx, cy, dx, dy) in [
            (r.x, r.y, 1.0, 1.0),
            (r.right(), r.y, -1.0, 1.0),
            (r.x, r.bottom(), 1.0, -1.0),
            (r.right(), r.bottom(), -1.0, -1.0),
        ] {
            let corner = Point::new(cx, cy);
            scene.line(
                Point::new(cx - dx * w / 2.0, cy),
                Point::new(cx + dx * arm, cy),
                w,
                paint,
            );
            scene.line(corner, Point::new(cx, cy + dy * arm), w, paint);
        }
    }
}

/// A drone waiting for the user's command: a dashed square around `r`.
pub fn waiting(scene: &mut Scene, r: Rect, width: f32) {
    let corners = [
        Point::new(r.x, r.y),
        Point::new(r.right(), r.y),
        Point::new(r.right(), r.bottom()),
        Point::new(r.x, r.bottom()),
    ];
    for i in 0..4 {
        let (a, b) = (corners[i], corners[(i + 1) % 4]);
        let dashes = 3;
        for k in 0..dashes {
            let f0 = k as f32 / dashes as f32;
            let f1 = f0 + 0.55 / dashes as f32;
            let p = |f: f32| Point::new(a.x + (b.x - a.x) * f, a.y + (b.y - a.y) * f);
            scene.line(p(f0), p(f1), width + 2.0, HALO);
            scene.line(p(f0), p(f1), width, INK);
        }
    }
}

/// The outline of `r`, `width` wide, centred on its edges.
pub fn outline(scene: &mut Scene, r: Rect, width: f32, color: Color) {
    let h = width / 2.0;
    let (x0, y0, x1, y1) = (r.x, r.y, r.right(), r.bottom());
    scene.line(Point::new(x0 - h, y0), Point::new(x1 + h, y0), width, color);
    scene.line(Point::new(x0 - h, y1), Point::new(x1 + h, y1), width, color);
    scene.line(Point::new(x0, y0 + h), Point::new(x0, y1 - h), width, color);
    scene.line(Point::new(x1, y0 + h), Point::new(x1, y1 - h), width, color);
}

/// A polyline with a light casing under it, so it reads on every cell colour.
pub fn cased_path(scene: &mut Scene, points: &[Point], width: f32, color: Color, casing: Color) {
    for pair in points.windows(2) {
        scene.line(pair[0], pair[1], width + 2.0, casing);
    }
    for pair in points.windows(2) {
        scene.line(pair[0], pair[1], width, color);
    }
}
