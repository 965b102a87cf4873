//! The same picture with less paint: the window's renderer (llvmpipe under Xvfb) pays for
//! every pixel every command covers, and the panels under the maps, the header and the side
//! panel are one whole extra layer. [`flatten`] makes the panels' colour the background and
//! paints the old background only in the gaps between them.

use super::scene::{Color, Command, Rect, Scene};

/// Panels smaller than this share of the window are not worth a pass over the commands.
const MIN_SHARE: f32 = 0.01;

/// `scene` with its panels folded into the background: the opaque rectangles with whole-pixel
/// edges that nothing drawn before them overlaps and that share the colour covering the most
/// area are dropped, the background becomes their colour, and the old background is drawn
/// first where no panel lies. Every pixel comes out the same; the scene is returned as it is
/// when the panels would not cover half the window.
pub fn flatten(scene: &Scene) -> Scene {
    let (width, height) = (scene.width as f32, scene.height as f32);
    let window = Rect::new(0.0, 0.0, width, height);
    let mut panels: Vec<(usize, Rect, Color)> = Vec::new();
    for (i, c) in scene.commands.iter().enumerate() {
        let Command::Rect { rect, color } = c else {
            continue;
        };
        let whole = [rect.x, rect.y, rect.w, rect.h]
            .iter()
            .all(|v| v.fract() == 0.0);
        if !color.is_opaque()
            || !whole
            || !window.encloses(rect)
            || rect.w * rect.h < MIN_SHARE * width * height
        {
            continue;
        }
        let on_background = scene.commands[..i]
            .iter()
            .all(|earlier| earlier.bounds().intersect(rect).is_none());
        if on_background {
            panels.push((i, *rect, *color));
        }
    }
    let mut area_by_color: Vec<(Color, f32)> = Vec::new();
    for (_, r, c) in &panels {
        match area_by_color.iter_mut().find(|(k, _)| k == c) {
            Some((_, a)) => *a += r.w * r.h,
            None => area_by_color.push((*c, r.w * r.h)),
        }
    }
    let Some(&(color, area)) = area_by_color
        .iter()
        .max_by(|a, b| a.1.total_cmp(&b.1).then(b.0.cmp(&a.0)))
    else {
        return scene.clone();
    };
    // Panels on bare background do not overlap one another (a later one would overlap an
    // earlier command), so their areas add up.
    if area < 0.5 * width * height {
        return scene.clone();
    }
    let (dropped, kept): (Vec<usize>, Vec<Rect>) = panels
        .iter()
        .filter(|p| p.2 == color)
        .map(|p| (p.0, p.1))
        .unzip();
    let mut commands: Vec<Command> = uncovered(&window, &kept)
        .into_iter()
        .map(|rect| Command::Rect {
            rect,
            color: scene.background,
        })
        .collect();
    commands.extend(
        scene
            .commands
            .iter()
            .enumerate()
            .filter(|(i, _)| dropped.binary_search(i).is_err())
            .map(|(_, c)| c.clone()),
    );
    Scene {
        width: scene.width,
        height: scene.height,
        background: color,
        commands,
    }
}

/// The part of `window` outside every one of `rects`, as rectangles: one band per pair of
/// consecutive horizontal edges, cut where the rectangles crossing the band lie.
pub fn uncovered(window: &Rect, rects: &[Rect]) -> Vec<Rect> {
    let mut ys: Vec<f32> = vec![window.y, window.bottom()];
    for r in rects {
        ys.extend([r.y, r.bottom()]);
    }
    ys.sort_by(f32::total_cmp);
    ys.dedup();
    let mut out = Vec::new();
    for band in ys.windows(2) {
        let (y0, y1) = (band[0], band[1]);
        let mut spans: Vec<(f32, f32)> = rects
            .iter()
            .filter(|r| r.y <= y0 && r.bottom() >= y1)
            .map(|r| (r.x, r.right()))
            .collect();
        spans.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut x = window.x;
        for (x0, x1) in spans {
            if x0 > x {
                out.push(Rect::new(x, y0, x0 - x, y1 - y0));
            }
            x = x.max(x1);
        }
        if x < window.right() {
            out.push(Rect::new(x, y0, window.right() - x, y1 - y0));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::CpuRenderer;

    const GREY: Color = Color::rgb(200, 200, 200);
    const WHITE: Color = Color::rgb(255, 255, 255);
    const RED: Color = Color::rgb(200, 0, 0);

    fn scene(commands: Vec<Command>) -> Scene {
        Scene {
            width: 40,
            height: 30,
            background: GREY,
            commands,
        }
    }

    fn rect(x: f32, y: f32, w: f32, h: f32, color: Color) -> Command {
        Command::Rect {
            rect: Rect::new(x, y, w, h),
            color,
        }
    }

    fn same_pixels(a: &Scene, b: &Scene) -> bool {
        let mut cpu = CpuRenderer::new();
        cpu.render(a).rgba == cpu.render(b).rgba
    }

    #[test]
    fn panels_become_the_background_and_the_gaps_keep_the_old_one() {
        let s = scene(vec![
            rect(1.0, 1.0, 25.0, 28.0, WHITE),
            rect(27.0, 1.0, 12.0, 28.0, WHITE),
            rect(5.0, 5.0, 3.0, 3.0, RED),
        ]);
        let f = flatten(&s);
        assert_eq!(f.background, WHITE);
        assert!(
            f.commands
                .iter()
                .all(|c| !matches!(c, Command::Rect { color, .. } if *color == WHITE)),
            "the panels are not drawn"
        );
        assert!(same_pixels(&s, &f));
    }

    #[test]
    fn a_panel_over_something_drawn_earlier_is_kept() {
        let s = scene(vec![
            rect(0.0, 0.0, 4.0, 4.0, RED),
            rect(2.0, 2.0, 38.0, 28.0, WHITE),
        ]);
        let f = flatten(&s);
        assert_eq!(
            f, s,
            "the panel covers the red square, so it must still be painted"
        );
    }

    #[test]
    fn small_or_fractional_panels_leave_the_scene_alone() {
        let small = scene(vec![rect(1.0, 1.0, 10.0, 10.0, WHITE)]);
        assert_eq!(flatten(&small), small);
        let fractional = scene(vec![rect(0.5, 0.0, 39.0, 30.0, WHITE)]);
        assert_eq!(flatten(&fractional), fractional);
    }

    #[test]
    fn the_uncovered_part_is_the_window_minus_the_rectangles() {
        let window = Rect::new(0.0, 0.0, 10.0, 10.0);
        let rects = [
            Rect::new(0.0, 0.0, 4.0, 10.0),
            Rect::new(6.0, 2.0, 4.0, 4.0),
        ];
        let gaps = uncovered(&window, &rects);
        let area: f32 = gaps.iter().map(|r| r.w * r.h).sum();
        assert_eq!(area, 100.0 - 40.0 - 16.0);
        for g in &gaps {
            assert!(rects.iter().all(|r| r.intersect(g).is_none()), "{g:?}");
        }
    }
}
