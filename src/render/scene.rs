//! A drawing of one frame as a plain list of commands (after thesis section
//! 2.1.6): the true environment on the left, the knowledge map with the drones on the right,
//! North up, a timer and the coverage in the lower left. Both renderers (the CPU one in
//! [`super::cpu`] and the window) draw the same [`Scene`].
//!
//! Pixel coordinates: x grows right, y grows down, (0, 0) is the top-left corner of the
//! image. Map y grows North, so it is flipped here and nowhere else.

use crate::world::Annotation;
use crate::world::{DetailReq, Drone, Grid, Patch, PatchInfo, Position};

use super::frame::{DroneFrame, Frame};

/// An sRGB colour with straight (not premultiplied) alpha.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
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

/// Every colour the viewer uses, in one place.
pub mod palette {
    use super::Color;

    /// Out of bounds and the space around the maps (thesis: white).
    pub const BACKGROUND: Color = Color::rgb(255, 255, 255);
    /// A Close cell ("high scrutiny", `H`).
    pub const CLOSE: Color = Color::rgb(205, 92, 70);
    /// A Far cell ("low scrutiny", `L`).
    pub const FAR: Color = Color::rgb(120, 180, 95);
    /// An Unseen cell, and the half of a Classified cell not yet covered.
    pub const UNSEEN: Color = Color::rgb(165, 165, 165);
    /// The `?` on an Unseen cell.
    pub const UNSEEN_MARK: Color = Color::rgb(95, 95, 95);
    /// The light square under a drone: its field of view.
    pub const DRONE_VIEW: Color = Color::rgba(255, 255, 255, 120);
    /// The bars of a drone's cross.
    pub const DRONE_BODY: Color = Color::rgb(30, 40, 85);
    /// The circles at the ends of the bars.
    pub const DRONE_ROTOR: Color = Color::rgb(65, 115, 205);
    /// Outline of the selected drone's view.
    pub const SELECTED: Color = Color::rgb(250, 200, 20);
    /// A failed drone's body and rotors: greyed.
    pub const FAILED_BODY: Color = Color::rgb(120, 120, 120);
    pub const FAILED_ROTOR: Color = Color::rgb(170, 170, 170);
    /// The X over a failed drone.
    pub const FAILED_MARK: Color = Color::rgb(140, 0, 0);
    /// Timer, labels and drone ids.
    pub const TEXT: Color = Color::rgb(0, 0, 0);
    /// Policy annotations: spanning-tree edges (thin and dark: they run along the white gaps
    /// between cells, where anything lighter vanishes).
    pub const ANNOTATION_EDGE: Color = Color::rgb(20, 20, 20);
    /// Opacity of a territory's tint over the knowledge map: light, so the knowledge colours
    /// still read; the territory's outline, opaque, shows whose it is.
    pub const TERRITORY_ALPHA: u8 = 50;
    /// One colour per drone for annotations, cycled by id: strong hues that read on the
    /// green, red and grey cells (none of them those cells' own colours).
    pub const DRONE_COLORS: [Color; 8] = [
        Color::rgb(20, 90, 230),
        Color::rgb(250, 170, 0),
        Color::rgb(170, 30, 200),
        Color::rgb(0, 200, 220),
        Color::rgb(255, 240, 40),
        Color::rgb(240, 60, 160),
        Color::rgb(10, 60, 40),
        Color::rgb(255, 255, 255),
    ];

    /// The annotation colour of drone `id` (ids from 1).
    pub fn drone_color(id: crate::world::Drone) -> Color {
        DRONE_COLORS[(id.0.max(1) as usize - 1) % DRONE_COLORS.len()]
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
    pub fn center(&self) -> Point {
        Point::new(self.x + self.w / 2.0, self.y + self.h / 2.0)
    }
    /// Whether `p` lies inside (the left and top edges included).
    pub fn contains(&self, p: Point) -> bool {
        p.x >= self.x && p.y >= self.y && p.x < self.x + self.w && p.y < self.y + self.h
    }
}

/// Which point of a text's line box a [`Command::Text`] position names. The line box is
/// `size` pixels tall and as wide as the text's advance.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Anchor {
    TopLeft,
    Center,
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
    /// One line of text in the viewer's font (ProggyClean); `size` is the line height in
    /// pixels.
    Text {
        text: String,
        at: Point,
        anchor: Anchor,
        size: f32,
        color: Color,
    },
}

/// A picture: its size, its background and what to draw on it.
#[derive(Clone, Debug, PartialEq)]
pub struct Scene {
    pub width: u32,
    pub height: u32,
    pub background: Color,
    pub commands: Vec<Command>,
}

/// Where things go in a picture of a given size.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Layout {
    pub width: u32,
    pub height: u32,
    /// Magnification of both maps around their panels' centres (1: the maps fit).
    pub zoom: f32,
    /// Shift of both maps in pixels, after zooming.
    pub pan: Point,
}

/// Space around and between the panels, in pixels.
const MARGIN: f32 = 12.0;
/// Height of the label line above each map.
const HEADER: f32 = 22.0;
/// Height of the timer line below the maps.
const FOOTER: f32 = 30.0;
/// Cells at least this many pixels wide are drawn with a one-pixel gap between them.
const GAP_FROM: f32 = 8.0;
/// Cells at least this many pixels wide show the `?` of an Unseen cell.
const MARK_FROM: f32 = 9.0;

impl Layout {
    /// The maps fit their panels, unzoomed.
    pub fn new(width: u32, height: u32) -> Layout {
        Layout {
            width,
            height,
            zoom: 1.0,
            pan: Point::new(0.0, 0.0),
        }
    }

    /// The two panels: the environment (left) and the knowledge map (right).
    pub fn panels(&self) -> [Rect; 2] {
        let w = self.width as f32;
        let h = self.height as f32;
        let panel_w = ((w - 3.0 * MARGIN) / 2.0).max(1.0);
        let panel_h = (h - 2.0 * MARGIN - HEADER - FOOTER).max(1.0);
        let top = MARGIN + HEADER;
        [
            Rect::new(MARGIN, top, panel_w, panel_h),
            Rect::new(2.0 * MARGIN + panel_w, top, panel_w, panel_h),
        ]
    }

    /// Where the cells of `grid` go in each panel: `[environment, knowledge]`.
    pub fn maps(&self, grid: Grid) -> [MapArea; 2] {
        let panels = self.panels();
        let gw = grid.width().max(1) as f32;
        let gh = grid.height().max(1) as f32;
        // One cell of room on every side: a High drone over a border cell sees (and is
        // drawn) one cell beyond it.
        let fit = (panels[0].w / (gw + 2.0)).min(panels[0].h / (gh + 2.0));
        // Whole pixels keep cell edges crisp; tiny cells stay fractional so big maps fit.
        let fit = if fit >= 2.0 { fit.floor() } else { fit };
        let cell = fit * self.zoom;
        panels.map(|p| {
            let c = p.center();
            let left = (c.x - gw * cell / 2.0 + self.pan.x).round();
            let top = (c.y - gh * cell / 2.0 + self.pan.y).round();
            MapArea {
                left,
                top,
                cell,
                grid,
            }
        })
    }
}

/// One map on the picture: where each cell of a grid is drawn.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MapArea {
    /// Pixel position of the grid's north-west corner.
    pub left: f32,
    pub top: f32,
    /// Side of a cell in pixels.
    pub cell: f32,
    pub grid: Grid,
}

impl MapArea {
    /// The whole square of a cell.
    pub fn cell_square(&self, pos: Position) -> Rect {
        let p = self.to_pixel(pos.0 as f32 - 0.5, pos.1 as f32 + 0.5);
        Rect::new(p.x, p.y, self.cell, self.cell)
    }
    /// The part of a cell's square that is painted (less the gap between cells).
    pub fn cell_rect(&self, pos: Position) -> Rect {
        let mut r = self.cell_square(pos);
        if self.cell >= GAP_FROM {
            r.w -= 1.0;
            r.h -= 1.0;
        }
        r
    }
    /// The pixel of map coordinates `(x, y)` in cell units, where cell `(x, y)`'s centre is at
    /// integer coordinates (so a drone between two cells can be drawn).
    pub fn to_pixel(&self, x: f32, y: f32) -> Point {
        let (ox, oy) = self.grid.origin();
        let col = x - ox as f32 + 0.5;
        let row = (self.grid.height() - 1) as f32 - (y - oy as f32) + 0.5;
        Point::new(self.left + col * self.cell, self.top + row * self.cell)
    }
    /// The cell under a pixel, if it is inside the grid (in bounds or not).
    pub fn cell_at(&self, p: Point) -> Option<Position> {
        let col = ((p.x - self.left) / self.cell).floor();
        let row = ((p.y - self.top) / self.cell).floor();
        if col < 0.0
            || row < 0.0
            || col >= self.grid.width() as f32
            || row >= self.grid.height() as f32
        {
            return None;
        }
        let (ox, oy) = self.grid.origin();
        Some((ox + col as i32, oy + (self.grid.height() - 1 - row as i32)))
    }
}

/// What to draw besides the frame itself.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SceneOptions {
    /// Fraction of a step past the frame's time, in [0, 1), for drawing drones in motion.
    pub sub_step: f32,
    /// The drone to highlight.
    pub selected: Option<Drone>,
    /// Draw each drone's id beside it.
    pub drone_ids: bool,
    /// Draw the frame's policy annotations on the knowledge map.
    pub annotations: bool,
}

impl Default for SceneOptions {
    fn default() -> SceneOptions {
        SceneOptions {
            sub_step: 0.0,
            selected: None,
            drone_ids: true,
            annotations: false,
        }
    }
}

/// The colour of a patch.
pub fn patch_color(patch: Patch) -> Color {
    detail_color(patch.detail())
}

/// The colour of a detail requirement.
pub fn detail_color(detail: DetailReq) -> Color {
    match detail {
        DetailReq::Close => palette::CLOSE,
        DetailReq::Far => palette::FAR,
    }
}

/// The text of the timer in the lower left.
pub fn timer_text(frame: &Frame) -> String {
    format!("t = {}", frame.time)
}

/// The coverage line after the timer: Close and Far apart, then the total.
pub fn coverage_text(frame: &Frame) -> String {
    let c = &frame.coverage;
    format!(
        "Close {:.1}% ({}/{})   Far {:.1}% ({}/{})   all {:.1}%",
        c.close_percent(),
        c.close_observed,
        c.close_cells,
        c.far_percent(),
        c.far_observed,
        c.far_cells,
        c.total_percent()
    )
}

impl Scene {
    /// Draws `frame` laid out by `layout`.
    pub fn of(frame: &Frame, layout: &Layout, options: &SceneOptions) -> Scene {
        let mut scene = Scene {
            width: layout.width,
            height: layout.height,
            background: palette::BACKGROUND,
            commands: Vec::with_capacity(3 * frame.env.footprint().len() + 64),
        };
        let [truth, known] = layout.maps(frame.env.grid());
        let panels = layout.panels();
        let label = (HEADER - 6.0).max(8.0);
        scene.text("Environment", Point::new(panels[0].x, MARGIN), label);
        scene.text("Knowledge map", Point::new(panels[1].x, MARGIN), label);
        for (pos, patch) in frame.env.patches() {
            scene.rect(truth.cell_rect(pos), patch_color(patch));
        }
        for (pos, info) in frame.info.cells() {
            scene.knowledge_cell(&known, pos, info);
        }
        if options.annotations {
            scene.annotations(&known, &frame.annotations);
        }
        for failed in &frame.failed {
            let (x, y) = (failed.at.ground.0 as f32, failed.at.ground.1 as f32);
            let height = if failed.at.altitude == crate::world::Altitude::High {
                1.0
            } else {
                0.0
            };
            scene.drone(&known, (x, y, height), failed.drone, true, options);
        }
        for drone in &frame.drones {
            scene.live_drone(&known, drone, options);
        }
        let footer = layout.height as f32 - MARGIN - FOOTER + 6.0;
        let size = FOOTER - 10.0;
        let timer = timer_text(frame);
        scene.text(&timer, Point::new(MARGIN, footer), size);
        // ProggyClean is monospaced: its advance is half its line height.
        let after = MARGIN + (timer.len() as f32 + 3.0) * size * 0.5;
        scene.coverage(frame, Point::new(after, footer), size);
        scene
    }

    fn rect(&mut self, rect: Rect, color: Color) {
        self.commands.push(Command::Rect { rect, color });
    }
    fn text(&mut self, text: &str, at: Point, size: f32) {
        self.commands.push(Command::Text {
            text: text.to_string(),
            at,
            anchor: Anchor::TopLeft,
            size,
            color: palette::TEXT,
        });
    }

    fn knowledge_cell(&mut self, map: &MapArea, pos: Position, info: PatchInfo) {
        let r = map.cell_rect(pos);
        match info {
            PatchInfo::Unseen => {
                self.rect(r, palette::UNSEEN);
                if map.cell >= MARK_FROM {
                    self.commands.push(Command::Text {
                        text: "?".to_string(),
                        at: r.center(),
                        anchor: Anchor::Center,
                        size: (map.cell * 0.9).round(),
                        color: palette::UNSEEN_MARK,
                    });
                }
            }
            PatchInfo::Classified(detail) => {
                self.rect(r, detail_color(detail));
                // The grey half above the diagonal from the south-west to the north-east
                // corner: what is still unknown in detail.
                self.commands.push(Command::Triangle {
                    points: [
                        Point::new(r.x, r.y),
                        Point::new(r.x + r.w, r.y),
                        Point::new(r.x, r.y + r.h),
                    ],
                    color: palette::UNSEEN,
                });
            }
            PatchInfo::FullyObserved(patch) => self.rect(r, patch_color(patch)),
        }
    }

    fn coverage(&mut self, frame: &Frame, at: Point, size: f32) {
        let c = &frame.coverage;
        let swatch = size * 0.7;
        let mut x = at.x;
        let items = [
            (
                Some(palette::CLOSE),
                format!("Close {:.1}%", c.close_percent()),
            ),
            (Some(palette::FAR), format!("Far {:.1}%", c.far_percent())),
            (None, format!("all {:.1}%", c.total_percent())),
        ];
        for (color, text) in items {
            if let Some(color) = color {
                let top = at.y + (size - swatch) / 2.0;
                self.rect(Rect::new(x, top.round(), swatch, swatch), color);
                x += swatch + size * 0.3;
            }
            let n = text.len() as f32;
            self.text(&text, Point::new(x.round(), at.y), size);
            x += (n + 2.0) * size * 0.5;
        }
    }

    fn live_drone(&mut self, map: &MapArea, drone: &DroneFrame, options: &SceneOptions) {
        let at = drone.drawn_at(options.sub_step);
        self.drone(map, at, drone.drone, false, options);
    }

    /// The thesis's pictograph: a light square (the field of view: 1 cell Low, 3×3 High)
    /// under a cross of two bars with a circle at each end.
    fn drone(
        &mut self,
        map: &MapArea,
        (x, y, height): (f32, f32, f32),
        id: Drone,
        failed: bool,
        options: &SceneOptions,
    ) {
        let side = drone_side(map.cell, height);
        let c = map.to_pixel(x, y);
        let view = Rect::new(c.x - side / 2.0, c.y - side / 2.0, side, side);
        if !failed {
            self.rect(view, palette::DRONE_VIEW);
        }
        if options.selected == Some(id) {
            let w = (map.cell * 0.12).max(2.0);
            let [a, b, cc, d] = corners(view);
            for (from, to) in [(a, b), (b, cc), (cc, d), (d, a)] {
                self.line(from, to, w, palette::SELECTED);
            }
        }
        let (body, rotor) = if failed {
            (palette::FAILED_BODY, palette::FAILED_ROTOR)
        } else {
            (palette::DRONE_BODY, palette::DRONE_ROTOR)
        };
        // The icon spans 70% of a cell at Low; it grows with the view.
        let arm = side * 0.3;
        let bar = (side * 0.08).max(1.0);
        let ends = [
            Point::new(c.x - arm, c.y - arm),
            Point::new(c.x + arm, c.y + arm),
            Point::new(c.x + arm, c.y - arm),
            Point::new(c.x - arm, c.y + arm),
        ];
        self.line(ends[0], ends[1], bar, body);
        self.line(ends[2], ends[3], bar, body);
        let radius = (side * 0.11).max(1.0);
        for e in ends {
            self.commands.push(Command::Circle {
                center: e,
                radius,
                color: rotor,
            });
        }
        if failed {
            let m = side * 0.4;
            let w = (side * 0.1).max(1.5);
            let mark = palette::FAILED_MARK;
            self.line(
                Point::new(c.x - m, c.y - m),
                Point::new(c.x + m, c.y + m),
                w,
                mark,
            );
            self.line(
                Point::new(c.x + m, c.y - m),
                Point::new(c.x - m, c.y + m),
                w,
                mark,
            );
        }
        if options.drone_ids {
            let size = (map.cell * 0.6).clamp(10.0, 20.0).round();
            self.text(
                &id.0.to_string(),
                Point::new((view.x + view.w).round(), (view.y - size * 0.6).round()),
                size,
            );
        }
    }

    /// Territories under the edges under the paths, so the thin lines stay visible.
    fn annotations(&mut self, map: &MapArea, items: &[Annotation]) {
        for item in items {
            if let Annotation::Territory { drone, cells } = item {
                let color = palette::drone_color(*drone);
                let Color { r, g, b, .. } = color;
                let tint = Color::rgba(r, g, b, palette::TERRITORY_ALPHA);
                for &cell in cells {
                    self.rect(map.cell_rect(cell), tint);
                }
                self.outline(map, cells, color);
            }
        }
        for item in items {
            if let Annotation::Edges { pairs } = item {
                let width = (map.cell * 0.12).max(1.5);
                let corner = |(x, y): Position| map.to_pixel(x as f32 - 0.5, y as f32 - 0.5);
                for &(a, b) in pairs {
                    self.line(corner(a), corner(b), width, palette::ANNOTATION_EDGE);
                }
            }
        }
        for item in items {
            if let Annotation::Path { drone, cells } = item {
                let width = (map.cell * 0.2).max(2.0);
                let color = palette::drone_color(*drone);
                let centre = |(x, y): Position| map.to_pixel(x as f32, y as f32);
                for (from, to) in straight_runs(cells) {
                    self.line(centre(from), centre(to), width, color);
                }
            }
        }
    }

    /// The border of a set of cells: each side of a cell whose neighbour across it is not in
    /// the set, drawn just inside the cell so neighbouring territories' borders sit side by
    /// side.
    fn outline(&mut self, map: &MapArea, cells: &[Position], color: Color) {
        let set: std::collections::HashSet<Position> = cells.iter().copied().collect();
        let width = (map.cell * 0.12).max(1.5);
        let inset = width / 2.0;
        for &(x, y) in cells {
            let r = map.cell_square((x, y));
            let (left, right) = (r.x + inset, r.x + r.w - inset);
            let (top, bottom) = (r.y + inset, r.y + r.h - inset);
            // North is up: (x, y + 1) is above.
            let sides = [
                ((x, y + 1), Point::new(r.x, top), Point::new(r.x + r.w, top)),
                (
                    (x, y - 1),
                    Point::new(r.x, bottom),
                    Point::new(r.x + r.w, bottom),
                ),
                (
                    (x - 1, y),
                    Point::new(left, r.y),
                    Point::new(left, r.y + r.h),
                ),
                (
                    (x + 1, y),
                    Point::new(right, r.y),
                    Point::new(right, r.y + r.h),
                ),
            ];
            for (next, from, to) in sides {
                if !set.contains(&next) {
                    self.line(from, to, width, color);
                }
            }
        }
    }

    fn line(&mut self, from: Point, to: Point, width: f32, color: Color) {
        self.commands.push(Command::Line {
            from,
            to,
            width,
            color,
        });
    }
}

/// The polyline through `cells` as its straight runs: consecutive steps in the same
/// direction make one segment (a sweep's column is one line, not one per cell: fewer
/// commands to draw, and no joints along the way).
pub fn straight_runs(cells: &[Position]) -> Vec<(Position, Position)> {
    let step = |a: Position, b: Position| (b.0 - a.0, b.1 - a.1);
    // Same direction: parallel (no cross product) and not reversed (positive dot product).
    let ahead =
        |(ux, uy): (i32, i32), (vx, vy): (i32, i32)| ux * vy == uy * vx && ux * vx + uy * vy > 0;
    let mut runs: Vec<(Position, Position)> = Vec::new();
    for pair in cells.windows(2) {
        let (a, b) = (pair[0], pair[1]);
        match runs.last_mut() {
            Some(run) if run.1 == a && ahead(step(run.0, a), step(a, b)) => run.1 = b,
            _ => runs.push((a, b)),
        }
    }
    runs
}

/// The side in pixels of a drone's view square at `height` (0 Low, 1 High): one cell at
/// Low, three at High.
pub fn drone_side(cell: f32, height: f32) -> f32 {
    cell * (1.0 + 2.0 * height.clamp(0.0, 1.0))
}

fn corners(r: Rect) -> [Point; 4] {
    [
        Point::new(r.x, r.y),
        Point::new(r.x + r.w, r.y),
        Point::new(r.x + r.w, r.y + r.h),
        Point::new(r.x, r.y + r.h),
    ]
}
