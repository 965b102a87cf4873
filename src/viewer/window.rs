//! The macroquad window: key and mouse events in, the viewer's scene drawn out. Everything
//! it decides is in [`ViewerState`]; this file only translates.

use std::cell::RefCell;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::rc::Rc;
use std::sync::Arc;

use macroquad::prelude::{
    Camera2D, Color as MqColor, DrawTextureParams, FilterMode, KeyCode, MouseButton, Texture2D,
    Vec2, WHITE, draw_line, draw_poly, draw_rectangle, draw_text_ex, draw_texture_ex,
    draw_triangle, get_char_pressed, is_key_down, is_key_pressed, is_mouse_button_pressed,
    is_mouse_button_released, mouse_position, mouse_wheel, next_frame, render_target,
    screen_height, screen_width, set_camera, set_default_camera,
};
use macroquad::text::{Font, TextParams, load_ttf_font_from_bytes};

use crate::formats::atomic::write_atomically;
use crate::render::font::{self, DEJAVU_SANS_TTF};
use crate::render::scene::text_box;
use crate::render::{
    CellImage, Color, Command, CpuRenderer, Image, Point, Rect, Scene, encode_png,
};
use crate::world::{Action, CardinalDir, IntercardinalDir, VerticalDir};

use super::state::{Effect, Input, ViewerState};

/// Why the window cannot open, checked before macroquad (which panics without a display).
pub fn check_display() -> anyhow::Result<()> {
    super::display::check().map_err(Into::into)
}

fn conf(title: &str, width: u32, height: u32, visible: bool) -> macroquad::conf::Conf {
    macroquad::conf::Conf {
        miniquad_conf: macroquad::miniquad::conf::Conf {
            window_title: title.to_string(),
            window_width: width as i32,
            window_height: height as i32,
            window_resizable: visible,
            ..Default::default()
        },
        // macroquad's default batch size: each batch preallocates its full capacity, so
        // larger ones cost memory for every texture switch.
        ..Default::default()
    }
}

/// Draws scene commands with macroquad, keeping the text apart from the shapes where the
/// order allows, so the shapes go in one batch (a texture switch ends a batch). A map's
/// cells are one texture, kept from frame to frame: only the rows that changed are uploaded.
pub struct GlDrawer {
    font: Font,
    textures: RefCell<HashMap<u32, (Texture2D, Arc<CellImage>)>>,
}

/// Side of the squares pending texts are bucketed by, in pixels.
const BUCKET: f32 = 64.0;

fn mq(c: Color) -> MqColor {
    MqColor::from_rgba(c.r, c.g, c.b, c.a)
}

fn v(p: Point) -> Vec2 {
    Vec2::new(p.x, p.y)
}

impl GlDrawer {
    pub fn new() -> anyhow::Result<GlDrawer> {
        let font = load_ttf_font_from_bytes(DEJAVU_SANS_TTF)
            .map_err(|e| anyhow::anyhow!("cannot load the viewer font: {e:?}"))?;
        Ok(GlDrawer {
            font,
            textures: RefCell::new(HashMap::new()),
        })
    }

    /// The texture of `image`, created or brought up to date (the rows that differ from
    /// what was uploaded last).
    fn texture(&self, image: &Arc<CellImage>) -> Texture2D {
        let mut textures = self.textures.borrow_mut();
        let (w, h) = (image.width as u16, image.height as u16);
        let entry = textures.entry(image.key);
        let fresh = |image: &Arc<CellImage>| {
            let t = Texture2D::from_rgba8(w, h, &image.rgba);
            t.set_filter(FilterMode::Nearest);
            (t, Arc::clone(image))
        };
        let slot = entry.or_insert_with(|| fresh(image));
        if slot.1.width != image.width || slot.1.height != image.height {
            *slot = fresh(image);
        } else if !Arc::ptr_eq(&slot.1, image) && slot.1.rgba != image.rgba {
            let row = 4 * image.width as usize;
            let differs = |r: &usize| {
                slot.1.rgba[r * row..(r + 1) * row] != image.rgba[r * row..(r + 1) * row]
            };
            let rows = 0..image.height as usize;
            if let (Some(first), Some(last)) =
                (rows.clone().find(differs), rows.rev().find(differs))
            {
                let part = macroquad::texture::Image {
                    bytes: image.rgba[first * row..(last + 1) * row].to_vec(),
                    width: w,
                    height: (last + 1 - first) as u16,
                };
                slot.0
                    .update_part(&part, 0, first as i32, w as i32, part.height as i32);
            }
            slot.1 = Arc::clone(image);
        }
        slot.0.clone()
    }

    fn image(&self, image: &Arc<CellImage>, src: Rect, dest: Rect) {
        if image.width == 0 || image.height == 0 {
            return;
        }
        let texture = self.texture(image);
        draw_texture_ex(
            &texture,
            dest.x,
            dest.y,
            WHITE,
            DrawTextureParams {
                dest_size: Some(Vec2::new(dest.w, dest.h)),
                source: Some(macroquad::math::Rect::new(src.x, src.y, src.w, src.h)),
                ..Default::default()
            },
        );
    }

    /// Draws `scene` over whatever is there (the caller clears).
    pub fn draw(&self, scene: &Scene) {
        // Texts wait until a later shape would cover one of them; then all pending texts
        // are drawn (one batch). Pending texts are bucketed by area so the overlap check
        // stays cheap with thousands of `?` marks.
        let mut pending: Vec<&Command> = Vec::new();
        let mut buckets: HashMap<(i32, i32), Vec<[f32; 4]>> = HashMap::new();
        let cells = |b: &[f32; 4]| {
            let (x0, y0) = (
                (b[0] / BUCKET).floor() as i32,
                (b[1] / BUCKET).floor() as i32,
            );
            let (x1, y1) = (
                (b[2] / BUCKET).floor() as i32,
                (b[3] / BUCKET).floor() as i32,
            );
            (x0..=x1).flat_map(move |x| (y0..=y1).map(move |y| (x, y)))
        };
        for c in &scene.commands {
            let r = c.bounds();
            let b = [r.x, r.y, r.right(), r.bottom()];
            if let Command::Text { .. } = c {
                pending.push(c);
                for k in cells(&b) {
                    buckets.entry(k).or_default().push(b);
                }
                continue;
            }
            let covered = !pending.is_empty()
                && cells(&b).any(|k| {
                    buckets
                        .get(&k)
                        .is_some_and(|v| v.iter().any(|t| overlaps(t, &b)))
                });
            if covered {
                for t in pending.drain(..) {
                    self.text(t);
                }
                buckets.clear();
            }
            match c {
                Command::Image { image, src, dest } => self.image(image, *src, *dest),
                _ => shape(c),
            }
        }
        for t in pending {
            self.text(t);
        }
    }

    fn text(&self, c: &Command) {
        let Command::Text {
            text,
            at,
            anchor,
            size,
            color,
        } = c
        else {
            return;
        };
        if *size <= 0.0 {
            return;
        }
        // The same box and baseline as the CPU renderer.
        let bx = text_box(text, *at, *anchor, *size);
        let (x, baseline) = (bx.x, (bx.y + font::baseline(*size)).round());
        draw_text_ex(
            text,
            x.round(),
            baseline,
            TextParams {
                font: Some(&self.font),
                font_size: size.round() as u16,
                color: mq(*color),
                ..Default::default()
            },
        );
    }
}

fn shape(c: &Command) {
    match c {
        Command::Rect { rect, color } => draw_rectangle(rect.x, rect.y, rect.w, rect.h, mq(*color)),
        Command::Triangle { points, color } => {
            draw_triangle(v(points[0]), v(points[1]), v(points[2]), mq(*color))
        }
        Command::Line {
            from,
            to,
            width,
            color,
        } => draw_line(from.x, from.y, to.x, to.y, *width, mq(*color)),
        Command::Circle {
            center,
            radius,
            color,
        } => {
            // Few sides for the small circles of drone icons: a third of the triangles.
            let sides = (radius * 1.5).clamp(8.0, 40.0) as u8;
            draw_poly(center.x, center.y, sides, *radius, 0.0, mq(*color))
        }
        Command::Text { .. } | Command::Image { .. } => {}
    }
}

fn overlaps(a: &[f32; 4], b: &[f32; 4]) -> bool {
    a[0] < b[2] && b[0] < a[2] && a[1] < b[3] && b[1] < a[3]
}

/// The inputs of this frame, from macroquad's key and mouse state. `typing`: the "go to
/// time" prompt is open, so letters are text, not commands.
fn inputs(manual: bool, typing: bool, last_mouse: &mut Point) -> Vec<Input> {
    let mut out = Vec::new();
    let shift = is_key_down(KeyCode::LeftShift) || is_key_down(KeyCode::RightShift);
    let key = |k| is_key_pressed(k);
    let keys = [
        (KeyCode::Home, Input::Home),
        (KeyCode::End, Input::End),
        (KeyCode::Tab, Input::CycleDrone),
        (KeyCode::Escape, Input::Escape),
        (KeyCode::KpAdd, Input::Faster),
        (KeyCode::KpSubtract, Input::Slower),
        (KeyCode::Enter, Input::Enter),
        (KeyCode::KpEnter, Input::Enter),
        (KeyCode::Backspace, Input::Backspace),
    ];
    for (k, input) in keys {
        if key(k) {
            out.push(input);
        }
    }
    if key(KeyCode::Space) {
        out.push(if shift {
            Input::ToggleReverse
        } else {
            Input::TogglePlay
        });
    }
    if key(KeyCode::Right) {
        out.push(if shift {
            Input::NextEvent
        } else {
            Input::StepForward
        });
    }
    if key(KeyCode::Left) {
        out.push(if shift {
            Input::PreviousEvent
        } else {
            Input::StepBack
        });
    }
    use Action::*;
    let dirs = [
        (KeyCode::Kp7, MoveIntercardinal(IntercardinalDir::NW)),
        (KeyCode::Kp8, MoveCardinal(CardinalDir::North)),
        (KeyCode::Kp9, MoveIntercardinal(IntercardinalDir::NE)),
        (KeyCode::Kp4, MoveCardinal(CardinalDir::West)),
        (KeyCode::Kp5, Hover),
        (KeyCode::Kp6, MoveCardinal(CardinalDir::East)),
        (KeyCode::Kp1, MoveIntercardinal(IntercardinalDir::SW)),
        (KeyCode::Kp2, MoveCardinal(CardinalDir::South)),
        (KeyCode::Kp3, MoveIntercardinal(IntercardinalDir::SE)),
        (KeyCode::PageUp, MoveVertical(VerticalDir::Ascend)),
        (KeyCode::PageDown, MoveVertical(VerticalDir::Descend)),
    ];
    if manual && !typing {
        for (k, a) in dirs {
            if key(k) {
                out.push(Input::Command(a));
            }
        }
    }
    // Letters as typed characters, so the keyboard layout and Shift are respected.
    while let Some(ch) = get_char_pressed() {
        if typing {
            out.push(Input::Char(ch));
            continue;
        }
        out.extend(letter(manual, ch));
    }
    let (mx, my) = mouse_position();
    let m = Point::new(mx, my);
    if is_mouse_button_pressed(MouseButton::Left) {
        out.push(Input::MouseDown(m));
    }
    if m != *last_mouse {
        out.push(Input::MouseMove(m));
        *last_mouse = m;
    }
    if is_mouse_button_released(MouseButton::Left) {
        out.push(Input::MouseUp(m));
    }
    let (_, wheel) = mouse_wheel();
    if wheel != 0.0 {
        out.push(Input::Wheel {
            clicks: wheel.signum(),
            at: m,
        });
    }
    out
}

/// What a typed letter does: in a manual session the command letters command the selected
/// drone, and the toggles they would shadow take the capital letter.
fn letter(manual: bool, ch: char) -> Option<Input> {
    use Action::*;
    let command = |a| Some(Input::Command(a));
    match (manual, ch) {
        (true, 'q') => command(MoveIntercardinal(IntercardinalDir::NW)),
        (true, 'w') => command(MoveCardinal(CardinalDir::North)),
        (true, 'e') => command(MoveIntercardinal(IntercardinalDir::NE)),
        (true, 'a') => command(MoveCardinal(CardinalDir::West)),
        (true, 's') => command(Hover),
        (true, 'd') => command(MoveCardinal(CardinalDir::East)),
        (true, 'z') => command(MoveIntercardinal(IntercardinalDir::SW)),
        (true, 'x') => command(MoveCardinal(CardinalDir::South)),
        (true, 'c') => command(MoveIntercardinal(IntercardinalDir::SE)),
        (true, 'r') => command(MoveVertical(VerticalDir::Ascend)),
        (true, 'v') => command(MoveVertical(VerticalDir::Descend)),
        (true, '0') => Some(Input::Fit),
        (true, 'p') => Some(Input::SaveFrame),
        (false, 'q') => Some(Input::Quit),
        (false, 'f') => Some(Input::Fit),
        (false, 's') => Some(Input::SaveFrame),
        (false, 'c') | (_, 'C') => Some(Input::ToggleCoverage),
        (false, 'a') | (_, 'A') => Some(Input::ToggleAnnotations),
        (_, '+') | (_, '=') => Some(Input::Faster),
        (_, '-') => Some(Input::Slower),
        (_, 'h') | (_, '?') => Some(Input::ToggleHelp),
        (_, 'b') => Some(Input::ToggleReverse),
        (_, 'g') => Some(Input::GoTo),
        (_, 'l') => Some(Input::ToggleLegend),
        (_, 'm') => Some(Input::ToggleEnvironment),
        (_, 't') => Some(Input::CycleTrails),
        (_, 'W') => Some(Input::SaveReplay),
        _ => None,
    }
}

/// Where `s` and `w` save: the first name not taken in the current folder.
fn free_name(stem: &str, ext: &str) -> PathBuf {
    (1..)
        .map(|i| PathBuf::from(format!("{stem}-{i:03}.{ext}")))
        .find(|p| !p.exists())
        .expect("some name is free")
}

fn save_frame(state: &mut ViewerState, path: &Path) -> anyhow::Result<()> {
    let scene = state.scene();
    let image = CpuRenderer::new().render(&scene);
    write_atomically(path, &encode_png(&image))?;
    Ok(())
}

/// Opens the window on `state` until the user quits. Returns an error only when the window
/// cannot open.
pub fn run(state: ViewerState, title: &str) -> anyhow::Result<()> {
    check_display()?;
    let (w, h) = (state.layout.width, state.layout.height);
    let error: Rc<RefCell<Option<anyhow::Error>>> = Rc::new(RefCell::new(None));
    let failed = Rc::clone(&error);
    let opening = std::time::Instant::now();
    macroquad::Window::from_config(conf(title, w, h, true), async move {
        if let Err(e) = main_loop(state, opening).await {
            *failed.borrow_mut() = Some(e);
        }
    });
    match error.borrow_mut().take() {
        Some(e) => Err(e),
        None => Ok(()),
    }
}

/// `opening`: when the window was asked for, to report the time to the first frame.
async fn main_loop(mut state: ViewerState, opening: std::time::Instant) -> anyhow::Result<()> {
    let drawer = GlDrawer::new()?;
    let mut last_mouse = Point::new(-1.0, -1.0);
    let timing = std::env::var_os("OPRC_FRAME_TIMES").is_some();
    let mut times: Vec<f64> = Vec::new();
    let mut intervals: Vec<f64> = Vec::new();
    let mut first_frame = true;
    let mut last_start: Option<std::time::Instant> = None;
    loop {
        let clock = std::time::Instant::now();
        if let Some(last) = last_start.replace(clock) {
            intervals.push((clock - last).as_secs_f64() * 1e3);
        }
        let (sw, sh) = (screen_width() as u32, screen_height() as u32);
        let mut inputs = inputs(
            state.session().is_manual(),
            state.prompt().is_some(),
            &mut last_mouse,
        );
        if (sw, sh) != (state.layout.width, state.layout.height) {
            inputs.insert(
                0,
                Input::Resize {
                    width: sw,
                    height: sh,
                },
            );
        }
        let dt = macroquad::time::get_frame_time() as f64;
        for effect in state.update(&inputs, dt.min(0.25)) {
            match effect {
                Effect::Quit => return Ok(()),
                Effect::SaveFrame => {
                    let path = free_name("oprc-frame", "png");
                    match save_frame(&mut state, &path) {
                        Ok(()) => state.say(format!("saved {}", path.display())),
                        Err(e) => state.say(format!("cannot save {}: {e}", path.display())),
                    }
                }
                Effect::SaveReplay => {
                    let path = free_name("oprc-session", "json");
                    let saved = state
                        .session()
                        .record()
                        .map(|r| crate::formats::replay::write(&path, &r));
                    match saved {
                        Some(Ok(())) => state.say(format!("saved {}", path.display())),
                        Some(Err(e)) => state.say(format!("cannot save {}: {e}", path.display())),
                        None => state.say("nothing to save"),
                    }
                }
            }
        }
        let scene = crate::render::flatten::flatten(&state.scene());
        macroquad::prelude::clear_background(mq(scene.background));
        drawer.draw(&scene);
        if timing {
            // The frame's own work; next_frame then waits for the swap.
            unsafe { macroquad::window::get_internal_gl() }.flush();
            times.push(clock.elapsed().as_secs_f64() * 1e3);
            if first_frame {
                first_frame = false;
                eprintln!(
                    "oprc: first frame drawn {:.0} ms after the window was asked for ({:.0} ms of it drawing)",
                    opening.elapsed().as_secs_f64() * 1e3,
                    times[0]
                );
            }
            if times.len() == 120 {
                times.sort_by(f64::total_cmp);
                intervals.sort_by(f64::total_cmp);
                let n = intervals.len();
                eprintln!(
                    "oprc: frame time median {:.2} ms, 90th percentile {:.2} ms (frame to frame: \
                     median {:.2} ms, 90th percentile {:.2} ms; {} commands)",
                    times[60],
                    times[108],
                    intervals[n / 2],
                    intervals[n * 9 / 10],
                    scene.commands.len()
                );
                times.clear();
                intervals.clear();
            }
        }
        next_frame().await;
    }
}

/// Draws scenes offscreen with macroquad and reads them back: `oprc export --renderer gl`.
/// `make(i)` gives the i-th scene (or `None` when done); `done(i, image)` takes its pixels.
pub fn render_offscreen(
    width: u32,
    height: u32,
    mut make: impl FnMut(usize) -> Option<Scene> + 'static,
    mut done: impl FnMut(usize, Image) -> anyhow::Result<()> + 'static,
) -> anyhow::Result<()> {
    check_display()?;
    let error: Rc<RefCell<Option<anyhow::Error>>> = Rc::new(RefCell::new(None));
    let failed = Rc::clone(&error);
    macroquad::Window::from_config(conf("oprc export", width, height, false), async move {
        let result: anyhow::Result<()> = async {
            let drawer = GlDrawer::new()?;
            let target = render_target(width, height);
            let mut camera = Camera2D::from_display_rect(macroquad::math::Rect::new(
                0.0,
                0.0,
                width as f32,
                height as f32,
            ));
            camera.render_target = Some(target.clone());
            let mut i = 0;
            while let Some(scene) = make(i) {
                let scene = crate::render::flatten::flatten(&scene);
                set_camera(&camera);
                macroquad::prelude::clear_background(mq(scene.background));
                drawer.draw(&scene);
                // The batched draws reach the render target only when flushed.
                unsafe { macroquad::window::get_internal_gl() }.flush();
                let data = target.texture.get_texture_data();
                set_default_camera();
                done(i, top_down(width, height, data.bytes))?;
                i += 1;
                if i % 16 == 0 {
                    // Let the window system breathe on long exports.
                    next_frame().await;
                }
            }
            Ok(())
        }
        .await;
        if let Err(e) = result {
            *failed.borrow_mut() = Some(e);
        }
    });
    match error.borrow_mut().take() {
        Some(e) => Err(e),
        None => Ok(()),
    }
}

/// GL reads rows bottom-up; images go top-down (the window tests check the orientation by
/// pixel). Alpha is set opaque: blending translucent shapes into the target also blends its
/// alpha channel, which a picture on an opaque background must not show.
fn top_down(width: u32, height: u32, mut rgba: Vec<u8>) -> Image {
    for p in rgba.chunks_exact_mut(4) {
        p[3] = 255;
    }
    let row = 4 * width as usize;
    let h = height as usize;
    for y in 0..h / 2 {
        let (a, b) = rgba.split_at_mut((h - 1 - y) * row);
        a[y * row..(y + 1) * row].swap_with_slice(&mut b[..row]);
    }
    Image {
        width,
        height,
        rgba,
    }
}
