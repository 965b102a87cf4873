//! Where things go on a picture of a given size: the header along the top, the map panels,
//! the side panel on the right and the time bar along the bottom, all scaled with the
//! picture so text stays legible from 1280×720 to 4K.
//!
//! The maps are arranged side by side, stacked, or in a grid, whichever gives the largest
//! cells for the map's shape. Every map panel shares one zoom and one pan, relative to the
//! panel's centre: the same cell sits at the same place in each (linked views).

use crate::world::{Grid, Position};

use super::scene::{Point, Rect};

/// Which parts besides the maps a picture has.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Chrome {
    /// The header: map, policy, drones, seed, dropout, result, lower bound.
    pub header: bool,
    /// The side panel: drones, coverage plot, events, legend.
    pub side: bool,
    /// The timeline with its time axis (without it, one line with the time and coverage).
    pub timeline: bool,
}

impl Chrome {
    /// Everything: the window, and exported frames by default.
    pub const FULL: Chrome = Chrome {
        header: true,
        side: true,
        timeline: true,
    };
    /// The maps and the time only (`oprc export --maps-only`).
    pub const MAPS_ONLY: Chrome = Chrome {
        header: false,
        side: false,
        timeline: false,
    };
}

/// The size of a picture and how its maps are viewed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Layout {
    pub width: u32,
    pub height: u32,
    /// Magnification of every map around its panel's centre (1: the maps fit).
    pub zoom: f32,
    /// Shift of every map in pixels, after zooming.
    pub pan: Point,
    pub chrome: Chrome,
}

/// Sizes in pixels at scale 1 (a 1280×720 picture).
pub mod size {
    pub const PAD: f32 = 8.0;
    pub const TITLE: f32 = 17.0;
    pub const TEXT: f32 = 14.0;
    pub const SMALL: f32 = 12.0;
    /// Line height over font size.
    pub const LEADING: f32 = 1.3;
    pub const SIDE_WIDTH: f32 = 340.0;
    /// The smallest a drone's icon is drawn, however small the cells.
    pub const MIN_ICON: f32 = 13.0;
}

/// The rectangles of one picture.
#[derive(Clone, Debug, PartialEq)]
pub struct Regions {
    pub header: Option<Rect>,
    pub side: Option<Rect>,
    /// The time line (and the coverage line) along the bottom.
    pub bottom: Rect,
    /// Each map panel's title area, above it.
    pub titles: Vec<Rect>,
    /// Each map panel: everything its map draws stays inside.
    pub panels: Vec<Rect>,
    /// Each panel's map.
    pub maps: Vec<MapArea>,
}

/// Cells at least this many pixels wide are drawn with a one-pixel gap between them.
pub const GAP_FROM: f32 = 8.0;

impl Layout {
    /// The maps fit their panels, unzoomed, with every part of the picture.
    pub fn new(width: u32, height: u32) -> Layout {
        Layout {
            width,
            height,
            zoom: 1.0,
            pan: Point::new(0.0, 0.0),
            chrome: Chrome::FULL,
        }
    }

    /// How much larger than at 1280×720 text and marks are drawn.
    pub fn ui(&self) -> f32 {
        (self.width as f32 / 1280.0)
            .min(self.height as f32 / 720.0)
            .clamp(0.75, 4.0)
    }

    /// Height of a line of body text.
    pub fn line(&self) -> f32 {
        (size::TEXT * size::LEADING * self.ui()).round()
    }

    /// The two maps of one run, the environment and the knowledge map, as
    /// [`Layout::regions`] places them.
    pub fn maps(&self, grid: Grid) -> [MapArea; 2] {
        let m = self.regions(grid, 2, 1).maps;
        [m[0], m[1]]
    }

    /// The regions for `panels` maps of `grid`, each with `title_lines` lines of title.
    pub fn regions(&self, grid: Grid, panels: usize, title_lines: usize) -> Regions {
        let ui = self.ui();
        let pad = (size::PAD * ui).round();
        let (w, h) = (self.width as f32, self.height as f32);
        let mut top = 0.0;
        let header = self.chrome.header.then(|| {
            let height = (pad * 2.0 + (size::TITLE + size::TEXT) * size::LEADING * ui).round();
            top = height;
            Rect::new(0.0, 0.0, w, height)
        });
        let bottom_h = if self.chrome.timeline {
            (pad * 2.5 + (size::TEXT + size::SMALL) * size::LEADING * ui + 10.0 * ui).round()
        } else {
            (pad * 2.0 + size::TEXT * size::LEADING * ui).round()
        };
        let bottom = Rect::new(0.0, h - bottom_h, w, bottom_h);
        let side = self.chrome.side.then(|| {
            let sw = (size::SIDE_WIDTH * ui).min(w * 0.38).round();
            Rect::new(w - sw, top, sw, (h - bottom_h - top).max(1.0))
        });
        let maps_w = side.map_or(w, |s| s.x);
        let area = Rect::new(
            pad,
            top + pad,
            (maps_w - 2.0 * pad).max(1.0),
            (h - bottom_h - top - 2.0 * pad).max(1.0),
        );
        let title_h = title_lines as f32 * self.line();
        let (cols, rows) = arrangement(area, grid, panels.max(1), pad, title_h, ui);
        let pw = ((area.w - (cols - 1) as f32 * pad) / cols as f32).max(1.0);
        let ph = ((area.h - (rows - 1) as f32 * pad) / rows as f32 - title_h).max(1.0);
        let mut titles = Vec::new();
        let mut rects = Vec::new();
        for i in 0..panels {
            let (col, row) = (i % cols, i / cols);
            let x = (area.x + col as f32 * (pw + pad)).round();
            let y = (area.y + row as f32 * (ph + title_h + pad)).round();
            titles.push(Rect::new(x, y, pw.floor(), title_h));
            rects.push(Rect::new(x, y + title_h, pw.floor(), ph.floor()));
        }
        let cell = fit_cell(pw, ph, grid, ui) * self.zoom;
        let maps = rects
            .iter()
            .map(|p| {
                let c = p.center();
                let (gw, gh) = (grid.width().max(1) as f32, grid.height().max(1) as f32);
                MapArea {
                    left: (c.x - gw * cell / 2.0 + self.pan.x).round(),
                    top: (c.y - gh * cell / 2.0 + self.pan.y).round(),
                    cell,
                    grid,
                    clip: *p,
                }
            })
            .collect();
        Regions {
            header,
            side,
            bottom,
            titles,
            panels: rects,
            maps,
        }
    }
}

/// The cell side that fits `grid` in a `w × h` panel, with half a cell of room on every side
/// (a High drone on a border cell sees beyond it), and at least room for half an icon, so
/// a drone on a border cell is not cut by the panel's edge. Whole pixels keep cell edges
/// crisp; tiny cells stay fractional so big maps fit.
fn fit_cell(w: f32, h: f32, grid: Grid, ui: f32) -> f32 {
    let gw = grid.width().max(1) as f32;
    let gh = grid.height().max(1) as f32;
    let icon = (size::MIN_ICON * ui * 0.75).ceil();
    let fit = (w / (gw + 1.0))
        .min(h / (gh + 1.0))
        .min((w - 2.0 * icon).max(1.0) / gw)
        .min((h - 2.0 * icon).max(1.0) / gh);
    if fit >= 2.0 { fit.floor() } else { fit }
}

/// Columns and rows for `n` panels in `area` giving the largest cells.
fn arrangement(
    area: Rect,
    grid: Grid,
    n: usize,
    pad: f32,
    title_h: f32,
    ui: f32,
) -> (usize, usize) {
    (1..=n)
        .map(|rows| {
            let cols = n.div_ceil(rows);
            let pw = (area.w - (cols - 1) as f32 * pad) / cols as f32;
            let ph = (area.h - (rows - 1) as f32 * pad) / rows as f32 - title_h;
            ((cols, rows), fit_cell(pw.max(1.0), ph.max(1.0), grid, ui))
        })
        // The first of equals: side by side before stacked.
        .fold(
            ((n, 1), f32::MIN),
            |best, c| if c.1 > best.1 { c } else { best },
        )
        .0
}

/// One map on the picture: where each cell of a grid is drawn, and the panel it stays in.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MapArea {
    /// Pixel position of the grid's north-west corner.
    pub left: f32,
    pub top: f32,
    /// Side of a cell in pixels.
    pub cell: f32,
    pub grid: Grid,
    /// The panel: nothing of this map is drawn outside it.
    pub clip: Rect,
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
    /// The whole grid in pixels.
    pub fn grid_rect(&self) -> Rect {
        Rect::new(
            self.left,
            self.top,
            self.grid.width() as f32 * self.cell,
            self.grid.height() as f32 * self.cell,
        )
    }
    /// The cell under a pixel, if the pixel is in the panel and inside the grid (in bounds
    /// or not).
    pub fn cell_at(&self, p: Point) -> Option<Position> {
        if !self.clip.contains(p) {
            return None;
        }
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
    /// The range of columns and rows (grid offsets) with some part inside the panel.
    pub fn visible(&self) -> Option<(std::ops::Range<i32>, std::ops::Range<i32>)> {
        let r = self.grid_rect().intersect(&self.clip)?;
        let c0 = ((r.x - self.left) / self.cell).floor().max(0.0) as i32;
        let c1 = (((r.right() - self.left) / self.cell).ceil() as i32).min(self.grid.width());
        let r0 = ((r.y - self.top) / self.cell).floor().max(0.0) as i32;
        let r1 = (((r.bottom() - self.top) / self.cell).ceil() as i32).min(self.grid.height());
        (c0 < c1 && r0 < r1).then_some((c0..c1, r0..r1))
    }
}
