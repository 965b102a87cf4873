//! A map panel: the cells as one image (plus the gaps between large cells, the `?` of
//! Unseen cells and the grey half of Classified ones), then on the knowledge map the policy's
//! annotations, the drones' trails and the drones. Everything is clipped to the panel.

use std::collections::HashMap;
use std::sync::Arc;

use crate::world::Annotation;
use crate::world::{Altitude, DetailReq, Drone, Environment, Grid, PatchInfo, Position};

use super::frame::Frame;
use super::icons;
use super::layout::{GAP_FROM, MapArea, size};
use super::legend::{Mark, Marks};
use super::palette::{self, HALO, INK};
use super::record::RunRecord;
use super::scene::{Anchor, CellImage, Color, Command, Point, Rect, Scene};

/// Cells at least this many pixels wide show the `?` of an Unseen cell.
const MARK_FROM: f32 = 9.0;
/// Points on a trail: the origins of a drone's last moves.
pub const TRAIL_MOVES: usize = 40;

/// Whose trails are drawn.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Trails {
    None,
    Selected,
    All,
}

/// What to draw on a knowledge map besides its cells.
#[derive(Clone, Debug, PartialEq)]
pub struct DroneOptions {
    /// Fraction of a step past the frame's time, in [0, 1), for drawing drones in motion.
    pub sub_step: f32,
    pub selected: Option<Drone>,
    pub annotations: bool,
    pub trails: Trails,
    /// Drones waiting for the user's command (manual sessions).
    pub waiting: Vec<Drone>,
    pub labels: bool,
}

impl Default for DroneOptions {
    fn default() -> DroneOptions {
        DroneOptions {
            sub_step: 0.0,
            selected: None,
            annotations: false,
            trails: Trails::Selected,
            waiting: Vec::new(),
            labels: true,
        }
    }
}

/// The environment as one pixel a cell, north row first.
pub fn environment_image(env: &Environment, key: u32) -> CellImage {
    image(env.grid(), key, |p| {
        env.patch(p).map(|patch| detail_color(patch.detail()))
    })
}

/// The knowledge map as one pixel a cell (a Classified cell in its patch colour: its grey
/// half is drawn over it).
pub fn knowledge_image(frame: &Frame, key: u32) -> CellImage {
    image(frame.env.grid(), key, |p| {
        frame.known(p).map(|info| match info {
            PatchInfo::Unseen => palette::UNSEEN,
            PatchInfo::Classified(d) => detail_color(d),
            PatchInfo::FullyObserved(patch) => detail_color(patch.detail()),
        })
    })
}

fn image(grid: Grid, key: u32, color: impl Fn(Position) -> Option<Color>) -> CellImage {
    let (w, h) = (grid.width().max(0) as u32, grid.height().max(0) as u32);
    let (ox, oy) = grid.origin();
    let mut rgba = Vec::with_capacity(4 * (w * h) as usize);
    for row in 0..h as i32 {
        for col in 0..w as i32 {
            let c = color((ox + col, oy + grid.height() - 1 - row)).unwrap_or(palette::PANEL);
            rgba.extend_from_slice(&[c.r, c.g, c.b, 255]);
        }
    }
    CellImage {
        key,
        width: w,
        height: h,
        rgba,
        opaque: true,
    }
}

/// The policy's territories as one see-through image over the knowledge map: each cell
/// tinted with its drone's colour (one command however many cells they hold).
fn territory_image(grid: Grid, key: u32, items: &[Annotation]) -> Option<CellImage> {
    let (w, h) = (grid.width().max(0) as usize, grid.height().max(0) as usize);
    let (ox, oy) = grid.origin();
    let mut rgba = vec![0u8; 4 * w * h];
    let mut any = false;
    for item in items {
        if let Annotation::Territory { drone, cells } = item {
            let c = palette::drone_color(*drone);
            for &(x, y) in cells {
                let (col, row) = (x - ox, grid.height() - 1 - (y - oy));
                if col < 0 || row < 0 || col as usize >= w || row as usize >= h {
                    continue;
                }
                let i = 4 * (row as usize * w + col as usize);
                rgba[i..i + 4].copy_from_slice(&[c.r, c.g, c.b, palette::TERRITORY_ALPHA]);
                any = true;
            }
        }
    }
    any.then_some(CellImage {
        key,
        width: w as u32,
        height: h as u32,
        rgba,
        opaque: false,
    })
}

/// Key of a knowledge map's territory image: apart from every map's own key.
const TERRITORY_KEY: u32 = 1 << 16;

/// The colour of a detail requirement.
pub fn detail_color(detail: DetailReq) -> Color {
    match detail {
        DetailReq::Close => palette::CLOSE,
        DetailReq::Far => palette::FAR,
    }
}

/// The grey half above the diagonal from the south-west to the north-east corner of a
/// Classified cell: what is still unknown in detail.
pub fn classified_half(scene: &mut Scene, r: Rect) {
    scene.triangle(
        [
            Point::new(r.x, r.y),
            Point::new(r.right(), r.y),
            Point::new(r.x, r.bottom()),
        ],
        palette::UNSEEN,
    );
}

/// The cells of a map: the image, and the gaps when cells are large.
fn cells(scene: &mut Scene, map: &MapArea, image: Arc<CellImage>, marks: &mut Marks) {
    let (w, h) = (image.width as f32, image.height as f32);
    let has_outside = image
        .rgba
        .chunks_exact(4)
        .any(|p| p[..3] == [palette::PANEL.r, palette::PANEL.g, palette::PANEL.b]);
    if has_outside {
        marks.insert(Mark::OutOfBounds);
    }
    scene.commands.push(Command::Image {
        image,
        src: Rect::new(0.0, 0.0, w, h),
        dest: map.grid_rect(),
    });
    if map.cell < GAP_FROM {
        return;
    }
    let Some((cols, rows)) = map.visible() else {
        return;
    };
    let g = map.grid_rect();
    for c in cols {
        let x = map.left + (c + 1) as f32 * map.cell - 1.0;
        scene.rect(Rect::new(x, g.y, 1.0, g.h), palette::PANEL);
    }
    for r in rows {
        let y = map.top + (r + 1) as f32 * map.cell - 1.0;
        scene.rect(Rect::new(g.x, y, g.w, 1.0), palette::PANEL);
    }
}

/// The true environment.
pub fn environment(
    scene: &mut Scene,
    map: &MapArea,
    env: &Environment,
    image: Arc<CellImage>,
    marks: &mut Marks,
) {
    scene.clipped(map.clip, |scene| cells(scene, map, image, marks));
    if env.close_count() > 0 {
        marks.insert(Mark::Close);
    }
    if env.close_count() < env.footprint().len() {
        marks.insert(Mark::Far);
    }
}

/// The knowledge map with the drones on it.
#[allow(clippy::too_many_arguments)]
pub fn knowledge(
    scene: &mut Scene,
    map: &MapArea,
    frame: &Frame,
    record: &RunRecord,
    image: Arc<CellImage>,
    options: &DroneOptions,
    ui: f32,
    marks: &mut Marks,
) {
    let image_key = image.key;
    scene.clipped(map.clip, |scene| {
        cells(scene, map, image, marks);
        cell_marks(scene, map, frame, marks);
        if options.annotations {
            let key = TERRITORY_KEY + image_key;
            annotations(scene, map, &frame.annotations, key, ui, marks);
        }
        trails(scene, map, frame, record, options, ui, marks);
        drones(scene, map, frame, options, ui, marks);
    });
}

/// The `?` of Unseen cells and the grey half of Classified ones, on the visible cells.
fn cell_marks(scene: &mut Scene, map: &MapArea, frame: &Frame, marks: &mut Marks) {
    let c = &frame.coverage;
    if c.observed() < c.cells() {
        marks.insert(Mark::Unseen);
    }
    if c.close_observed > 0 {
        marks.insert(Mark::Close);
    }
    if c.far_observed > 0 {
        marks.insert(Mark::Far);
    }
    let Some((cols, rows)) = map.visible() else {
        return;
    };
    let unseen_left = frame.info.unseen_count() > 0 && map.cell >= MARK_FROM;
    let classified_left = frame.info.classified_count() > 0;
    if classified_left {
        marks.insert(Mark::Classified);
    }
    if !unseen_left && !classified_left {
        return;
    }
    let grid = map.grid;
    let (ox, oy) = grid.origin();
    for row in rows {
        for col in cols.clone() {
            let pos = (ox + col, oy + grid.height() - 1 - row);
            match frame.known(pos) {
                Some(PatchInfo::Unseen) if unseen_left => {
                    let r = map.cell_rect(pos);
                    scene.text(
                        "?",
                        r.center(),
                        Anchor::Center,
                        (map.cell * 0.7).round(),
                        palette::UNSEEN_MARK,
                    );
                }
                Some(PatchInfo::Classified(_)) => classified_half(scene, map.cell_rect(pos)),
                _ => {}
            }
        }
    }
}

/// Territories under the edges under the paths, so the thin lines stay visible.
fn annotations(
    scene: &mut Scene,
    map: &MapArea,
    items: &[Annotation],
    key: u32,
    ui: f32,
    marks: &mut Marks,
) {
    if let Some(tint) = territory_image(map.grid, key, items) {
        marks.insert(Mark::Territory);
        let (w, h) = (tint.width as f32, tint.height as f32);
        scene.commands.push(Command::Image {
            image: Arc::new(tint),
            src: Rect::new(0.0, 0.0, w, h),
            dest: map.grid_rect(),
        });
    }
    // Borders only where cells are large enough to show them.
    if map.cell >= 6.0 {
        for item in items {
            if let Annotation::Territory { drone, cells } = item {
                territory_outline(scene, map, cells, palette::drone_color(*drone));
            }
        }
    }
    for item in items {
        if let Annotation::Edges { pairs } = item {
            marks.insert(Mark::TreeEdge);
            let width = (map.cell * 0.12).max(1.5);
            let corner = |(x, y): Position| map.to_pixel(x as f32 - 0.5, y as f32 - 0.5);
            for &(a, b) in pairs {
                scene.line(corner(a), corner(b), width, palette::INK);
            }
        }
    }
    for item in items {
        if let Annotation::Path { drone, cells } = item {
            marks.insert(Mark::Path);
            let width = (map.cell * 0.15).clamp(1.5, 5.0 * ui);
            let color = palette::drone_color(*drone);
            let centre = |(x, y): Position| map.to_pixel(x as f32, y as f32);
            for (from, to) in straight_runs(cells) {
                scene.line(centre(from), centre(to), width + 1.5, INK);
            }
            for (from, to) in straight_runs(cells) {
                scene.line(centre(from), centre(to), width, color);
            }
        }
    }
}

/// The border of a set of cells: each side of a cell whose neighbour across it is not in
/// the set, drawn just inside the cell so neighbouring territories' borders sit side by
/// side.
fn territory_outline(scene: &mut Scene, map: &MapArea, cells: &[Position], color: Color) {
    let set: std::collections::HashSet<Position> = cells.iter().copied().collect();
    let width = (map.cell * 0.12).max(1.5);
    let inset = width / 2.0;
    for &(x, y) in cells {
        let r = map.cell_square((x, y));
        if r.intersect(&map.clip).is_none() {
            continue;
        }
        let (left, right) = (r.x + inset, r.right() - inset);
        let (top, bottom) = (r.y + inset, r.bottom() - inset);
        // North is up: (x, y + 1) is above.
        let sides = [
            ((x, y + 1), Point::new(r.x, top), Point::new(r.right(), top)),
            (
                (x, y - 1),
                Point::new(r.x, bottom),
                Point::new(r.right(), bottom),
            ),
            (
                (x - 1, y),
                Point::new(left, r.y),
                Point::new(left, r.bottom()),
            ),
            (
                (x + 1, y),
                Point::new(right, r.y),
                Point::new(right, r.bottom()),
            ),
        ];
        for (next, from, to) in sides {
            if !set.contains(&next) {
                scene.line(from, to, width, color);
            }
        }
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

/// Where each selected drone (or every drone) started its last moves, then where it is.
fn trails(
    scene: &mut Scene,
    map: &MapArea,
    frame: &Frame,
    record: &RunRecord,
    options: &DroneOptions,
    ui: f32,
    marks: &mut Marks,
) {
    let wanted = |d: Drone| match options.trails {
        Trails::None => false,
        Trails::Selected => options.selected == Some(d),
        Trails::All => true,
    };
    let width = (map.cell * 0.15).clamp(1.5, 3.0 * ui);
    let now: Vec<(Drone, (f32, f32))> = frame
        .drones
        .iter()
        .map(|d| {
            let (x, y, _) = d.drawn_at(options.sub_step);
            (d.drone, (x, y))
        })
        .chain(
            frame
                .failed
                .iter()
                .map(|f| (f.drone, (f.at.ground.0 as f32, f.at.ground.1 as f32))),
        )
        .collect();
    for (d, (x, y)) in now {
        if !wanted(d) {
            continue;
        }
        let Some(track) = record.drone(d) else {
            continue;
        };
        let mut points: Vec<Point> = track
            .recent_origins(frame.time, TRAIL_MOVES)
            .iter()
            .map(|p| map.to_pixel(p.ground.0 as f32, p.ground.1 as f32))
            .collect();
        points.push(map.to_pixel(x, y));
        if points.len() < 2 {
            continue;
        }
        marks.insert(Mark::Trail);
        let color = palette::with_alpha(palette::drone_color(d), palette::TRAIL_ALPHA);
        icons::cased_path(scene, &points, width, color, palette::with_alpha(HALO, 170));
    }
}

/// The on-screen span of a drone's icon: most of a cell, never below the minimum.
pub fn icon_span(cell: f32, ui: f32) -> f32 {
    (cell * 0.7).max(size::MIN_ICON * ui)
}

/// Where a drone's icon and its High outline are drawn.
struct Placed {
    drone: Drone,
    center: Point,
    /// The square it sees when above Low (`None` at Low).
    view: Option<Rect>,
    /// The icon's box.
    icon: Rect,
}

/// The drones: High outlines, failed markers, icons (one per cell, with a count), the
/// selection and the labels.
fn drones(
    scene: &mut Scene,
    map: &MapArea,
    frame: &Frame,
    options: &DroneOptions,
    ui: f32,
    marks: &mut Marks,
) {
    let span = icon_span(map.cell, ui);
    let placed: Vec<Placed> = frame
        .drones
        .iter()
        .map(|d| {
            let (x, y, h) = d.drawn_at(options.sub_step);
            let center = map.to_pixel(x, y);
            let view = (h > 0.0).then(|| {
                let side = (map.cell * (1.0 + 2.0 * h)).max(span * 1.5 * h.max(0.7));
                Rect::square(center, side)
            });
            Placed {
                drone: d.drone,
                center,
                view,
                icon: Rect::square(center, span),
            }
        })
        .collect();
    let line = (1.5 * ui).max(1.5);
    // What a High drone sees of the map: its view cut to the grid (beyond it is nothing).
    let grid = map.grid_rect();
    for p in placed.iter().filter(|p| p.view.is_some()) {
        marks.insert(Mark::DroneHigh);
        let view = p.view.expect("filtered on");
        let seen = view
            .intersect(&grid)
            .filter(|s| s.w >= span && s.h >= span)
            .unwrap_or(view);
        icons::view_outline(scene, seen, line, palette::drone_color(p.drone));
    }
    let mut boxes: Vec<Rect> = Vec::new();
    for f in &frame.failed {
        marks.insert(Mark::Failed);
        let c = map.to_pixel(f.at.ground.0 as f32, f.at.ground.1 as f32);
        icons::failed(scene, c, span * 0.9, palette::drone_color(f.drone));
        boxes.push(Rect::square(c, span));
    }
    // Drones drawn at the same spot share one icon: the selected one, else the lowest id.
    let mut groups: HashMap<(i64, i64), Vec<usize>> = HashMap::new();
    for (i, p) in placed.iter().enumerate() {
        let key = (
            (p.center.x * 4.0).round() as i64,
            (p.center.y * 4.0).round() as i64,
        );
        groups.entry(key).or_default().push(i);
    }
    let mut tops: Vec<(usize, usize)> = groups
        .values()
        .map(|members| {
            let top = members
                .iter()
                .copied()
                .find(|&i| Some(placed[i].drone) == options.selected)
                .unwrap_or(members[0]);
            (top, members.len())
        })
        .collect();
    tops.sort_unstable();
    let badge = (size::SMALL * ui * 0.9).round();
    for &(i, n) in &tops {
        let p = &placed[i];
        if p.view.is_none() {
            marks.insert(Mark::DroneLow);
        }
        icons::drone(scene, p.center, span, palette::drone_color(p.drone));
        boxes.push(p.icon);
        if n > 1 {
            marks.insert(Mark::Count);
            let at = Point::new(p.icon.right() - span * 0.25, p.icon.bottom() - span * 0.35);
            boxes.push(icons::count_badge(scene, at, n, badge));
        }
    }
    for p in &placed {
        if options.waiting.contains(&p.drone) {
            marks.insert(Mark::Waiting);
            icons::waiting(scene, p.icon.inset(-3.0 * ui), line);
        }
        if options.selected == Some(p.drone) {
            marks.insert(Mark::Selected);
            icons::selection(scene, p.icon.inset(-5.0 * ui), 2.0 * ui);
        }
    }
    if let Some(f) = frame
        .failed
        .iter()
        .find(|f| Some(f.drone) == options.selected)
    {
        marks.insert(Mark::Selected);
        let c = map.to_pixel(f.at.ground.0 as f32, f.at.ground.1 as f32);
        icons::selection(scene, Rect::square(c, span).inset(-5.0 * ui), 2.0 * ui);
    }
    if options.labels {
        let mut labelled: Vec<(Drone, Rect)> = tops
            .iter()
            .map(|&(i, _)| (placed[i].drone, placed[i].icon))
            .collect();
        labelled.extend(frame.failed.iter().map(|f| {
            let c = map.to_pixel(f.at.ground.0 as f32, f.at.ground.1 as f32);
            (f.drone, Rect::square(c, span))
        }));
        // The selected drone's label first, so it always finds a place.
        labelled.sort_by_key(|(d, _)| (Some(*d) != options.selected, *d));
        labels(scene, &labelled, &mut boxes, map.clip, ui);
    }
}

/// Each drone's number on a tag beside its icon, at the first corner where it covers no
/// other tag or icon; left out where none is free (the hover tooltip names every drone).
fn labels(
    scene: &mut Scene,
    drones: &[(Drone, Rect)],
    taken: &mut Vec<Rect>,
    panel: Rect,
    ui: f32,
) {
    let size = (size::SMALL * ui).round();
    for &(d, icon) in drones {
        let text = d.0.to_string();
        let (w, h) = label_dims(&text, size);
        let candidates = [
            Point::new(icon.right() - 1.0, icon.y - h + 1.0),
            Point::new(icon.x - w + 1.0, icon.y - h + 1.0),
            Point::new(icon.right() - 1.0, icon.bottom() - 1.0),
            Point::new(icon.x - w + 1.0, icon.bottom() - 1.0),
        ];
        let free = candidates
            .iter()
            .map(|p| Rect::new(p.x.round(), p.y.round(), w, h))
            .find(|r| {
                panel.encloses(r) && !taken.iter().any(|t| t.intersect(r).is_some() && *t != icon)
            });
        if let Some(r) = free {
            icons::label(scene, r, &text, size, palette::drone_color(d));
            taken.push(r);
        }
    }
}

fn label_dims(text: &str, size: f32) -> (f32, f32) {
    icons::label_size(text, size)
}

/// The drones at `pos` on the knowledge map of `frame` (operational ones by where they are
/// by the rules, failed ones where they failed).
pub fn drones_at(frame: &Frame, pos: Position) -> Vec<(Drone, Option<Altitude>)> {
    let mut here: Vec<(Drone, Option<Altitude>)> = frame
        .drones
        .iter()
        .filter(|d| d.position().ground == pos)
        .map(|d| (d.drone, Some(d.position().altitude)))
        .collect();
    here.extend(
        frame
            .failed
            .iter()
            .filter(|f| f.at.ground == pos)
            .map(|f| (f.drone, None)),
    );
    here
}
