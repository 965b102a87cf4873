//! Draws a [`Scene`] into an RGBA buffer on the CPU (tiny-skia for shapes, fontdue for text),
//! and encodes it as PNG: frame export that needs no display.

use std::collections::HashMap;
use std::io::Write;

use tiny_skia::{FillRule, Paint, PathBuilder, Pixmap, Stroke, Transform};

use super::font;
use super::scene::{Anchor, CellImage, Color, Command, Point, Rect, Scene};

/// An image: `width × height` pixels, RGBA, 8 bits a channel, rows top to bottom.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Image {
    pub width: u32,
    pub height: u32,
    pub rgba: Vec<u8>,
}

impl Image {
    /// The colour of pixel `(x, y)`, `None` outside.
    pub fn pixel(&self, x: u32, y: u32) -> Option<Color> {
        if x >= self.width || y >= self.height {
            return None;
        }
        let i = 4 * (y as usize * self.width as usize + x as usize);
        let p = &self.rgba[i..i + 4];
        Some(Color::rgba(p[0], p[1], p[2], p[3]))
    }
    /// The colour at a point, rounded down to its pixel.
    pub fn at(&self, p: Point) -> Option<Color> {
        if p.x < 0.0 || p.y < 0.0 {
            return None;
        }
        self.pixel(p.x as u32, p.y as u32)
    }
}

/// A rasterised glyph at one size.
struct Glyph {
    metrics: fontdue::Metrics,
    coverage: Vec<u8>,
}

/// Draws scenes; keeps the glyphs drawn so far. One per thread.
pub struct CpuRenderer {
    glyphs: HashMap<(char, u32), Glyph>,
}

impl Default for CpuRenderer {
    fn default() -> CpuRenderer {
        CpuRenderer::new()
    }
}

impl CpuRenderer {
    pub fn new() -> CpuRenderer {
        CpuRenderer {
            glyphs: HashMap::new(),
        }
    }

    /// Draws `scene` into a new image.
    pub fn render(&mut self, scene: &Scene) -> Image {
        let width = scene.width.max(1);
        let height = scene.height.max(1);
        let mut pixmap = Pixmap::new(width, height).expect("the size is at least 1×1");
        let bg = scene.background;
        pixmap.fill(tiny_skia::Color::from_rgba8(bg.r, bg.g, bg.b, bg.a));
        for command in &scene.commands {
            self.draw(&mut pixmap, command);
        }
        let mut rgba = pixmap.take();
        // tiny-skia stores premultiplied alpha; straight alpha only differs where a pixel is
        // not opaque, which only a translucent background gives.
        if !bg.is_opaque() {
            for p in rgba.chunks_exact_mut(4) {
                let a = p[3] as u32;
                if a != 0 && a != 255 {
                    for c in &mut p[..3] {
                        *c = ((*c as u32 * 255 + a / 2) / a).min(255) as u8;
                    }
                }
            }
        }
        Image {
            width,
            height,
            rgba,
        }
    }

    fn draw(&mut self, pixmap: &mut Pixmap, command: &Command) {
        match command {
            Command::Rect { rect, color } => fill_rect(pixmap, *rect, *color),
            Command::Triangle { points, color } => {
                let mut pb = PathBuilder::new();
                pb.move_to(points[0].x, points[0].y);
                pb.line_to(points[1].x, points[1].y);
                pb.line_to(points[2].x, points[2].y);
                pb.close();
                if let Some(path) = pb.finish() {
                    pixmap.fill_path(
                        &path,
                        &paint(*color),
                        FillRule::Winding,
                        Transform::identity(),
                        None,
                    );
                }
            }
            Command::Line {
                from,
                to,
                width,
                color,
            } => {
                let mut pb = PathBuilder::new();
                pb.move_to(from.x, from.y);
                pb.line_to(to.x, to.y);
                if let Some(path) = pb.finish() {
                    let stroke = Stroke {
                        width: *width,
                        ..Stroke::default()
                    };
                    pixmap.stroke_path(&path, &paint(*color), &stroke, Transform::identity(), None);
                }
            }
            Command::Circle {
                center,
                radius,
                color,
            } => {
                if let Some(path) = PathBuilder::from_circle(center.x, center.y, *radius) {
                    pixmap.fill_path(
                        &path,
                        &paint(*color),
                        FillRule::Winding,
                        Transform::identity(),
                        None,
                    );
                }
            }
            Command::Text {
                text,
                at,
                anchor,
                size,
                color,
            } => self.text(pixmap, text, *at, *anchor, *size, *color),
            Command::Image { image, src, dest } => draw_image(pixmap, image, *src, *dest),
        }
    }

    fn glyph(&mut self, ch: char, size: f32) -> &Glyph {
        let font = font::font();
        self.glyphs.entry((ch, size.to_bits())).or_insert_with(|| {
            let (metrics, coverage) = font.rasterize(ch, size);
            Glyph { metrics, coverage }
        })
    }

    fn text(
        &mut self,
        pixmap: &mut Pixmap,
        text: &str,
        at: Point,
        anchor: Anchor,
        size: f32,
        color: Color,
    ) {
        if size <= 0.0 {
            return;
        }
        let bx = super::scene::text_box(text, at, anchor, size);
        let mut x = bx.x;
        let baseline = (bx.y + font::baseline(size)).round();
        let (w, h) = (pixmap.width() as i32, pixmap.height() as i32);
        let data = pixmap.data_mut();
        for ch in text.chars() {
            let glyph = self.glyph(ch, size);
            let m = glyph.metrics;
            let gx = x.round() as i32 + m.xmin;
            let gy = baseline as i32 - (m.ymin + m.height as i32);
            for row in 0..m.height as i32 {
                let py = gy + row;
                if py < 0 || py >= h {
                    continue;
                }
                for col in 0..m.width as i32 {
                    let px = gx + col;
                    if px < 0 || px >= w {
                        continue;
                    }
                    let cov = glyph.coverage[(row * m.width as i32 + col) as usize] as u32;
                    let a = cov * color.a as u32 / 255;
                    if a == 0 {
                        continue;
                    }
                    let i = 4 * (py * w + px) as usize;
                    blend(&mut data[i..i + 4], color, a);
                }
            }
            x += m.advance_width;
        }
    }
}

/// Source-over of `color` with coverage `a` (0–255) on one premultiplied pixel.
#[inline]
fn blend(dst: &mut [u8], color: Color, a: u32) {
    let inv = 255 - a;
    let src = [color.r, color.g, color.b];
    for k in 0..3 {
        dst[k] = ((src[k] as u32 * a + dst[k] as u32 * inv + 127) / 255) as u8;
    }
    dst[3] = (a + (dst[3] as u32 * inv + 127) / 255) as u8;
}

fn paint(color: Color) -> Paint<'static> {
    let mut paint = Paint::default();
    paint.set_color_rgba8(color.r, color.g, color.b, color.a);
    paint.anti_alias = true;
    paint
}

/// Fills a rectangle; whole-pixel opaque ones (every map cell) are written directly, which is
/// several times faster than the general path.
fn fill_rect(pixmap: &mut Pixmap, rect: Rect, color: Color) {
    let whole = |v: f32| v.fract() == 0.0;
    if color.is_opaque() && whole(rect.x) && whole(rect.y) && whole(rect.w) && whole(rect.h) {
        let (w, h) = (pixmap.width() as i64, pixmap.height() as i64);
        let x0 = (rect.x as i64).clamp(0, w);
        let x1 = (rect.x as i64 + rect.w as i64).clamp(0, w);
        let y0 = (rect.y as i64).clamp(0, h);
        let y1 = (rect.y as i64 + rect.h as i64).clamp(0, h);
        if x0 >= x1 || y0 >= y1 {
            return;
        }
        let px = [color.r, color.g, color.b, 255];
        let data = pixmap.data_mut();
        for y in y0..y1 {
            let row = &mut data[4 * (y * w + x0) as usize..4 * (y * w + x1) as usize];
            for p in row.chunks_exact_mut(4) {
                p.copy_from_slice(&px);
            }
        }
        return;
    }
    if let Some(r) = tiny_skia::Rect::from_xywh(rect.x, rect.y, rect.w, rect.h) {
        pixmap.fill_rect(r, &paint(color), Transform::identity(), None);
    }
}

/// Nearest-neighbour scaling of the part `src` of `image` into `dest`: each pixel takes the
/// image pixel under its centre.
fn draw_image(pixmap: &mut Pixmap, image: &CellImage, src: Rect, dest: Rect) {
    if image.width == 0 || image.height == 0 || dest.w <= 0.0 || dest.h <= 0.0 {
        return;
    }
    let (w, h) = (pixmap.width() as i64, pixmap.height() as i64);
    let x0 = (dest.x.round() as i64).clamp(0, w);
    let x1 = (dest.right().round() as i64).clamp(0, w);
    let y0 = (dest.y.round() as i64).clamp(0, h);
    let y1 = (dest.bottom().round() as i64).clamp(0, h);
    let (sx, sy) = (src.w / dest.w, src.h / dest.h);
    let (iw, ih) = (image.width as i64, image.height as i64);
    let cols: Vec<usize> = (x0..x1)
        .map(|x| {
            let u = src.x + (x as f32 + 0.5 - dest.x) * sx;
            (u.floor() as i64).clamp(0, iw - 1) as usize
        })
        .collect();
    let data = pixmap.data_mut();
    for y in y0..y1 {
        let v = src.y + (y as f32 + 0.5 - dest.y) * sy;
        let row = (v.floor() as i64).clamp(0, ih - 1) as usize;
        let src_row = &image.rgba[4 * row * iw as usize..4 * (row + 1) * iw as usize];
        let out = &mut data[4 * (y * w + x0) as usize..4 * (y * w + x1) as usize];
        for (p, &col) in out.chunks_exact_mut(4).zip(&cols) {
            let s = &src_row[4 * col..4 * col + 4];
            if image.opaque || s[3] == 255 {
                p.copy_from_slice(s);
            } else if s[3] > 0 {
                blend(p, Color::rgb(s[0], s[1], s[2]), s[3] as u32);
            }
        }
    }
}

/// PNG bytes of `image`, at a fast compression setting (export speed matters more than size).
pub fn encode_png(image: &Image) -> Vec<u8> {
    let mut out = Vec::with_capacity(image.rgba.len() / 8);
    {
        let mut encoder = png::Encoder::new(&mut out, image.width, image.height);
        encoder.set_color(png::ColorType::Rgba);
        encoder.set_depth(png::BitDepth::Eight);
        // Rows inside a cell repeat the row above, so the Up filter turns most of a frame
        // into zeros, which deflate at level 1 packs small (measured on a 1 276-cell map at
        // 1280x720: 1.7 ms and 42 KB a frame; the adaptive filter took 6.4 ms and 139 KB).
        encoder.set_filter(png::Filter::Up);
        encoder.set_deflate_compression(png::DeflateCompression::Level(1));
        let mut writer = encoder
            .write_header()
            .expect("writing a PNG header to memory cannot fail");
        writer
            .write_image_data(&image.rgba)
            .expect("the buffer holds width × height RGBA pixels");
        writer
            .finish()
            .expect("finishing a PNG in memory cannot fail");
    }
    let _ = out.flush();
    out
}

/// Decodes PNG bytes into an RGBA image (for tests and tools that read exported frames).
/// The error is a sentence.
pub fn decode_png(bytes: &[u8]) -> Result<Image, String> {
    let decoder = png::Decoder::new(std::io::Cursor::new(bytes));
    let mut reader = decoder.read_info().map_err(|e| e.to_string())?;
    let mut buf = vec![0; reader.output_buffer_size().unwrap_or(0)];
    let info = reader.next_frame(&mut buf).map_err(|e| e.to_string())?;
    buf.truncate(info.buffer_size());
    let rgba = match info.color_type {
        png::ColorType::Rgba => buf,
        png::ColorType::Rgb => buf
            .chunks_exact(3)
            .flat_map(|p| [p[0], p[1], p[2], 255])
            .collect(),
        other => return Err(format!("unexpected PNG colour type {other:?}")),
    };
    Ok(Image {
        width: info.width,
        height: info.height,
        rgba,
    })
}
