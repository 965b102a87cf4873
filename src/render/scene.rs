//! A picture as a plain list of drawing commands in pixels. Both renderers (the CPU one in
//! [`super::cpu`] and the window) draw the same [`Scene`]; what goes where is decided in
//! [`super::screen`] and the modules it calls.
//!
//! Pixel coordinates: x grows right, y grows down, (0, 0) is the top-left corner of the
//! image. Map y grows North, so it is flipped in [`super::layout::MapArea`] and nowhere else.

use std::sync::Arc;

use super::font;

/// An sRGB colour with straight (not premultiplied) alpha.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Color {
    pub r: u8,
    pub g: u8,
    pub b: u8,
    pub a: u8,
}

impl Color {
    pub const fn rgb(r: u8, g: u8, b: u8) -> Color {
        Color { r, g, b, a: 255 }
    }
    pub const fn rgba(r: u8, g: u8, b: u8, a: u8) -> Color {
        Color { r, g, b, a }
    }
    pub const fn is_opaque(self) -> bool {
        self.a == 255
    }
}

/// A point in pixels.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Point {
    pub x: f32,
    pub y: f32,
}

impl Point {
    pub const fn new(x: f32, y: f32) -> Point {
        Point { x, y }
    }
}

/// An axis-aligned rectangle in pixels: top-left corner, width and height.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Rect {
    pub x: f32,
    pub y: f32,
    pub w: f32,
    pub h: f32,
}

impl Rect {
    pub const fn new(x: f32, y: f32, w: f32, h: f32) -> Rect {
        Rect { x, y, w, h }
    }
    pub fn right(&self) -> f32 {
        self.x + self.w
    }
    pub fn bottom(&self) -> f32 {
        self.y + self.h
    }
    pub fn center(&self) -> Point {
        Point::new(self.x + self.w / 2.0, self.y + self.h / 2.0)
    }
    /// Whether `p` lies inside (the left and top edges included).
    pub fn contains(&self, p: Point) -> bool {
        p.x >= self.x && p.y >= self.y && p.x < self.right() && p.y < self.bottom()
    }
    /// Whether `other` lies wholly inside (edges may touch).
    pub fn encloses(&self, other: &Rect) -> bool {
        const EPS: f32 = 1e-3;
        other.x >= self.x - EPS
            && other.y >= self.y - EPS
            && other.right() <= self.right() + EPS
            && other.bottom() <= self.bottom() + EPS
    }
    /// The overlap of two rectangles, `None` when they do not overlap.
    pub fn intersect(&self, other: &Rect) -> Option<Rect> {
        let x0 = self.x.max(other.x);
        let y0 = self.y.max(other.y);
        let x1 = self.right().min(other.right());
        let y1 = self.bottom().min(other.bottom());
        (x1 > x0 && y1 > y0).then(|| Rect::new(x0, y0, x1 - x0, y1 - y0))
    }
    /// Shrunk by `d` on every side (grown when `d` is negative).
    pub fn inset(&self, d: f32) -> Rect {
        Rect::new(
            self.x + d,
            self.y + d,
            (self.w - 2.0 * d).max(0.0),
            (self.h - 2.0 * d).max(0.0),
        )
    }
    /// The square of side `side` centred on `c`.
    pub fn square(c: Point, side: f32) -> Rect {
        Rect::new(c.x - side / 2.0, c.y - side / 2.0, side, side)
    }
}

/// Which point of a text's line box a [`Command::Text`] position names. The line box is
/// `size` pixels tall and as wide as the text's advance.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Anchor {
    TopLeft,
    Center,
    /// The top-right corner: right-aligned text.
    TopRight,
}

/// A small RGBA raster drawn scaled with nearest-neighbour sampling: one pixel per map cell,
/// so a whole map is one command (and one texture in the window) instead of one per cell.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct CellImage {
    /// Which picture this is across frames (the environment, a knowledge map): the window
    /// keeps one texture per key and uploads only the rows that changed.
    pub key: u32,
    pub width: u32,
    pub height: u32,
    /// Rows top to bottom, 4 bytes a pixel, straight alpha.
    pub rgba: Vec<u8>,
    /// Every pixel is opaque (a map's cells; a territory tint is not).
    pub opaque: bool,
}

/// One drawing command. Later commands draw over earlier ones; every shape is filled.
#[derive(Clone, Debug, PartialEq)]
pub enum Command {
    Rect {
        rect: Rect,
        color: Color,
    },
    Triangle {
        points: [Point; 3],
        color: Color,
    },
    /// A straight line with butt ends.
    Line {
        from: Point,
        to: Point,
        width: f32,
        color: Color,
    },
    Circle {
        center: Point,
        radius: f32,
        color: Color,
    },
    /// One line of text in the viewer's font (DejaVu Sans); `size` is the font size in pixels,
    /// and the line box `size` pixels tall.
    Text {
        text: String,
        at: Point,
        anchor: Anchor,
        size: f32,
        color: Color,
    },
    /// The part `src` (in image pixels) of `image`, scaled into `dest`.
    Image {
        image: Arc<CellImage>,
        src: Rect,
        dest: Rect,
    },
}

impl Command {
    /// The colours this command paints with.
    pub fn color(&self) -> Option<Color> {
        match self {
            Command::Rect { color, .. }
            | Command::Triangle { color, .. }
            | Command::Line { color, .. }
            | Command::Circle { color, .. }
            | Command::Text { color, .. } => Some(*color),
            Command::Image { .. } => None,
        }
    }

    /// A box around what the command covers.
    pub fn bounds(&self) -> Rect {
        let span = |x0: f32, y0: f32, x1: f32, y1: f32| Rect::new(x0, y0, x1 - x0, y1 - y0);
        match self {
            Command::Rect { rect, .. } => *rect,
            Command::Image { dest, .. } => *dest,
            Command::Triangle { points, .. } => {
                let xs = points.map(|p| p.x);
                let ys = points.map(|p| p.y);
                span(
                    xs.iter().copied().fold(f32::INFINITY, f32::min),
                    ys.iter().copied().fold(f32::INFINITY, f32::min),
                    xs.iter().copied().fold(f32::NEG_INFINITY, f32::max),
                    ys.iter().copied().fold(f32::NEG_INFINITY, f32::max),
                )
            }
            Command::Line {
                from, to, width, ..
            } => {
                let h = width / 2.0;
                span(
                    from.x.min(to.x) - h,
                    from.y.min(to.y) - h,
                    from.x.max(to.x) + h,
                    from.y.max(to.y) + h,
                )
            }
            Command::Circle { center, radius, .. } => Rect::square(*center, 2.0 * radius),
            Command::Text {
                text,
                at,
                anchor,
                size,
                ..
            } => text_box(text, *at, *anchor, *size),
        }
    }
}

/// The line box of a text command.
pub fn text_box(text: &str, at: Point, anchor: Anchor, size: f32) -> Rect {
    let w = font::text_width(text, size);
    let (x, y) = match anchor {
        Anchor::TopLeft => (at.x, at.y),
        Anchor::Center => (at.x - w / 2.0, at.y - size / 2.0),
        Anchor::TopRight => (at.x - w, at.y),
    };
    Rect::new(x, y, w, size)
}

/// A picture: its size, its background and what to draw on it.
#[derive(Clone, Debug, PartialEq)]
pub struct Scene {
    pub width: u32,
    pub height: u32,
    pub background: Color,
    pub commands: Vec<Command>,
}

impl Scene {
    /// The text of every text command, in drawing order.
    pub fn texts(&self) -> Vec<String> {
        self.commands
            .iter()
            .filter_map(|c| match c {
                Command::Text { text, .. } => Some(text.clone()),
                _ => None,
            })
            .collect()
    }
    pub fn new(width: u32, height: u32, background: Color) -> Scene {
        Scene {
            width,
            height,
            background,
            commands: Vec::new(),
        }
    }
    pub fn rect(&mut self, rect: Rect, color: Color) {
        self.commands.push(Command::Rect { rect, color });
    }
    pub fn line(&mut self, from: Point, to: Point, width: f32, color: Color) {
        self.commands.push(Command::Line {
            from,
            to,
            width,
            color,
        });
    }
    pub fn circle(&mut self, center: Point, radius: f32, color: Color) {
        self.commands.push(Command::Circle {
            center,
            radius,
            color,
        });
    }
    pub fn triangle(&mut self, points: [Point; 3], color: Color) {
        self.commands.push(Command::Triangle { points, color });
    }
    pub fn text(&mut self, text: &str, at: Point, anchor: Anchor, size: f32, color: Color) {
        self.commands.push(Command::Text {
            text: text.to_string(),
            at,
            anchor,
            size,
            color,
        });
    }
    /// The outline of `r`, `width` wide, drawn inside it.
    pub fn frame(&mut self, r: Rect, width: f32, color: Color) {
        let w = width.min(r.w / 2.0).min(r.h / 2.0);
        self.rect(Rect::new(r.x, r.y, r.w, w), color);
        self.rect(Rect::new(r.x, r.bottom() - w, r.w, w), color);
        self.rect(Rect::new(r.x, r.y + w, w, r.h - 2.0 * w), color);
        self.rect(Rect::new(r.right() - w, r.y + w, w, r.h - 2.0 * w), color);
    }
    /// A filled box with a one-pixel frame.
    pub fn boxed(&mut self, r: Rect, fill: Color, edge: Color) {
        self.rect(r, fill);
        self.frame(r, 1.0, edge);
    }

    /// Runs `draw`, then clips what it added to `clip`: nothing drawn there reaches outside.
    pub fn clipped(&mut self, clip: Rect, draw: impl FnOnce(&mut Scene)) {
        let start = self.commands.len();
        draw(self);
        let added: Vec<Command> = self.commands.drain(start..).collect();
        for c in added {
            super::clip::clip_into(c, &clip, &mut self.commands);
        }
    }
}
