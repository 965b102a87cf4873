//! Clipping drawing commands to a rectangle, so that what a panel draws never lands on
//! another one, whatever the zoom and pan. Done on the commands themselves, so both
//! renderers get the same result and a test can check it without drawing.

use super::scene::{Command, Point, Rect};

/// Pushes the part of `c` inside `clip` to `out` (nothing when none is).
pub fn clip_into(c: Command, clip: &Rect, out: &mut Vec<Command>) {
    if clip.encloses(&c.bounds()) {
        out.push(c);
        return;
    }
    match c {
        Command::Rect { rect, color } => {
            if let Some(rect) = rect.intersect(clip) {
                out.push(Command::Rect { rect, color });
            }
        }
        Command::Image { image, src, dest } => {
            let Some(cut) = dest.intersect(clip) else {
                return;
            };
            let (sx, sy) = (src.w / dest.w, src.h / dest.h);
            let src = Rect::new(
                src.x + (cut.x - dest.x) * sx,
                src.y + (cut.y - dest.y) * sy,
                cut.w * sx,
                cut.h * sy,
            );
            out.push(Command::Image {
                image,
                src,
                dest: cut,
            });
        }
        Command::Line {
            from,
            to,
            width,
            color,
        } => {
            // The stroke reaches half its width beyond the segment, so the segment is cut to
            // the rectangle shrunk by that much.
            let inner = clip.inset(width / 2.0);
            if let Some((from, to)) = clip_segment(from, to, &inner) {
                out.push(Command::Line {
                    from,
                    to,
                    width,
                    color,
                });
            }
        }
        Command::Triangle { points, color } => {
            let poly = clip_polygon(&points, clip);
            for i in 1..poly.len().saturating_sub(1) {
                out.push(Command::Triangle {
                    points: [poly[0], poly[i], poly[i + 1]],
                    color,
                });
            }
        }
        // A circle or a text partly outside is left out whole: a rotor or a label cut in
        // half reads worse than none, and the mark it belongs to is clipped anyway.
        Command::Circle { .. } | Command::Text { .. } => {}
    }
}

/// The part of segment `a`–`b` inside `r` (Liang–Barsky).
pub fn clip_segment(a: Point, b: Point, r: &Rect) -> Option<(Point, Point)> {
    let (dx, dy) = (b.x - a.x, b.y - a.y);
    let mut t0: f32 = 0.0;
    let mut t1: f32 = 1.0;
    for (p, q) in [
        (-dx, a.x - r.x),
        (dx, r.right() - a.x),
        (-dy, a.y - r.y),
        (dy, r.bottom() - a.y),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return None;
            }
        } else {
            let t = q / p;
            if p < 0.0 {
                t0 = t0.max(t);
            } else {
                t1 = t1.min(t);
            }
        }
    }
    (t0 < t1).then(|| {
        (
            Point::new(a.x + t0 * dx, a.y + t0 * dy),
            Point::new(a.x + t1 * dx, a.y + t1 * dy),
        )
    })
}

/// The part of a convex polygon inside `r` (Sutherland–Hodgman), as a convex polygon.
fn clip_polygon(points: &[Point], r: &Rect) -> Vec<Point> {
    let mut poly = points.to_vec();
    type Edge = (fn(Point, &Rect) -> bool, fn(Point, Point, &Rect) -> Point);
    let edges: [Edge; 4] = [
        (|p, r| p.x >= r.x, |a, b, r| at_x(a, b, r.x)),
        (|p, r| p.x <= r.right(), |a, b, r| at_x(a, b, r.right())),
        (|p, r| p.y >= r.y, |a, b, r| at_y(a, b, r.y)),
        (|p, r| p.y <= r.bottom(), |a, b, r| at_y(a, b, r.bottom())),
    ];
    for (inside, cross) in edges {
        let input = std::mem::take(&mut poly);
        for (i, &cur) in input.iter().enumerate() {
            let prev = input[(i + input.len() - 1) % input.len()];
            match (inside(prev, r), inside(cur, r)) {
                (true, true) => poly.push(cur),
                (true, false) => poly.push(cross(prev, cur, r)),
                (false, true) => {
                    poly.push(cross(prev, cur, r));
                    poly.push(cur);
                }
                (false, false) => {}
            }
        }
        if poly.is_empty() {
            break;
        }
    }
    poly
}

fn at_x(a: Point, b: Point, x: f32) -> Point {
    let t = (x - a.x) / (b.x - a.x);
    Point::new(x, a.y + t * (b.y - a.y))
}

fn at_y(a: Point, b: Point, y: f32) -> Point {
    let t = (y - a.y) / (b.y - a.y);
    Point::new(a.x + t * (b.x - a.x), y)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::scene::Color;

    const R: Rect = Rect::new(0.0, 0.0, 10.0, 10.0);

    #[test]
    fn a_segment_crossing_the_rectangle_is_cut_at_its_edges() {
        let (a, b) = clip_segment(Point::new(-5.0, 5.0), Point::new(15.0, 5.0), &R).unwrap();
        assert_eq!((a, b), (Point::new(0.0, 5.0), Point::new(10.0, 5.0)));
        assert!(clip_segment(Point::new(-5.0, -1.0), Point::new(15.0, -1.0), &R).is_none());
    }

    #[test]
    fn a_triangle_half_outside_keeps_the_half_inside() {
        let mut out = Vec::new();
        let t = Command::Triangle {
            points: [
                Point::new(5.0, 5.0),
                Point::new(15.0, 5.0),
                Point::new(5.0, 9.0),
            ],
            color: Color::rgb(0, 0, 0),
        };
        clip_into(t, &R, &mut out);
        assert!(!out.is_empty());
        assert!(out.iter().all(|c| R.encloses(&c.bounds())));
    }
}
