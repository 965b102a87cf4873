//! The viewer window's GL path under a real display (Xvfb): `oprc export --renderer gl` draws
//! with macroquad into a render target and reads it back; its pixels must match the CPU
//! renderer's (RGB). One macroquad window per process, so each test launches the binary.
//! Run with `xvfb-run -a cargo test --test it window:: -- --include-ignored`.

use std::path::Path;
use std::process::Command;

use oprc::formats::replay;
use oprc::render::{Image, Layout, MapArea, Point, Timeline, decode_png, palette};
use oprc::world::Drone;

const BIN: &str = env!("CARGO_BIN_EXE_oprc");
const W: u32 = 640;
const H: u32 = 360;

fn rgb(c: oprc::render::Color) -> [u8; 3] {
    [c.r, c.g, c.b]
}

fn oprc(args: &[&str]) -> std::process::Output {
    Command::new(BIN).args(args).output().expect("oprc runs")
}

/// The thesis's High Sweep First on its 3×3 map, exported by `renderer` at t = 0, 10, 34.
fn export(dir: &Path, renderer: &str) -> (Vec<Image>, [MapArea; 2]) {
    let replay_path = dir.join("hsfp.json");
    let out = oprc(&[
        "run",
        "environments/thesis-fig3-1-3x3.env",
        "--script",
        "1:Ascend 1:NE 1:Descend",
        "--replay",
        replay_path.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let frames = dir.join(renderer);
    let out = oprc(&[
        "export",
        replay_path.to_str().unwrap(),
        "--out",
        frames.to_str().unwrap(),
        "--renderer",
        renderer,
        "--width",
        "640",
        "--height",
        "360",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let images = [0, 10, 34]
        .iter()
        .map(|t| {
            let png = std::fs::read(frames.join(format!("frame_{t:06}.png"))).unwrap();
            decode_png(&png).unwrap()
        })
        .collect();
    let r = replay::read(&replay_path).unwrap();
    let grid = Timeline::new(&r).unwrap().env().grid();
    (images, Layout::new(W, H).maps(grid))
}

fn px(image: &Image, p: Point) -> [u8; 3] {
    rgb(image.at(p).unwrap())
}

#[test]
#[ignore = "needs a display"]
fn gl_frames_have_the_cpu_frames_colours_at_cell_centres_and_on_the_drone() {
    if !cfg!(feature = "viewer") {
        // The headless build has no GL renderer (its refusal is a bad-input case).
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let (gl, [truth, known]) = export(dir.path(), "gl");
    let (cpu, _) = export(dir.path(), "cpu");
    // t = 0: the environment's Close centre and Far corner; the knowledge map Unseen; the
    // drone's cross at (0, 0) and a rotor, in drone 1's colour.
    let drone = rgb(palette::drone_color(Drone(1)));
    let c0 = known.cell_square((0, 0)).center();
    let arm = 0.34 * oprc::render::map::icon_span(known.cell, Layout::new(W, H).ui());
    let unseen = known.cell_rect((2, 2));
    let at0 = [
        (truth.cell_rect((1, 1)).center(), rgb(palette::CLOSE)),
        (truth.cell_rect((2, 0)).center(), rgb(palette::FAR)),
        (
            Point::new(unseen.x + 3.0, unseen.y + unseen.h - 3.0),
            rgb(palette::UNSEEN),
        ),
        (c0, drone),
        (Point::new(c0.x + arm, c0.y - arm), drone),
    ];
    for (p, want) in at0 {
        assert_eq!(px(&gl[0], p), want, "gl t = 0 at {p:?}");
        assert_eq!(px(&cpu[0], p), want, "cpu t = 0 at {p:?}");
    }
    // t = 34: everything FullyObserved, the drone Low on the centre.
    for p in [(0, 0), (2, 0), (0, 2), (2, 2), (1, 2)] {
        let c = known.cell_rect(p).center();
        assert_eq!(px(&gl[2], c), rgb(palette::FAR), "gl t = 34 {p:?}");
    }
    assert_eq!(px(&gl[2], known.cell_square((1, 1)).center()), drone);
    // The whole picture, text and anti-aliased edges aside, is the CPU's.
    for (g, c) in gl.iter().zip(&cpu) {
        let close = g
            .rgba
            .chunks_exact(4)
            .zip(c.rgba.chunks_exact(4))
            .filter(|(a, b)| (0..3).all(|k| a[k].abs_diff(b[k]) <= 12))
            .count();
        let share = close as f64 / (g.rgba.len() / 4) as f64;
        assert!(share > 0.95, "{share:.3} of the pixels agree");
    }
    // Opaque everywhere, as the CPU frames are.
    assert!(gl[1].rgba.chunks_exact(4).all(|p| p[3] == 255));
}

#[test]
fn with_no_display_the_window_commands_say_so_in_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let replay_path = dir.path().join("r.json");
    let out = oprc(&[
        "run",
        "environments/thesis-fig3-1-3x3.env",
        "--replay",
        replay_path.to_str().unwrap(),
    ]);
    assert!(out.status.success());
    // (`oprc` alone shows the terminal demo instead: `display::`.)
    let cases = [
        vec!["view", replay_path.to_str().unwrap()],
        vec!["play", "environments/thesis-fig3-1-3x3.env", "--manual"],
    ];
    for args in cases {
        let out = Command::new(BIN)
            .args(&args)
            .env_remove("DISPLAY")
            .env_remove("WAYLAND_DISPLAY")
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(1), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(err.lines().count(), 1, "{err}");
        assert!(err.contains("oprc export"), "{err}");
    }
}

/// Runs a helper program of the window tests, which CI installs (xdotool, ImageMagick).
fn tool(program: &str, args: &[&str]) -> std::process::Output {
    Command::new(program)
        .args(args)
        .output()
        .unwrap_or_else(|e| {
            panic!(
                "{program} is needed by the window tests ({e}); apt-get install xdotool imagemagick"
            )
        })
}

/// The id of the first window named `name`, waiting up to 60 s for it to appear.
fn find_window(name: &str) -> String {
    for _ in 0..120 {
        let out = tool("xdotool", &["search", "--name", name]);
        if let Some(id) = String::from_utf8_lossy(&out.stdout).lines().next() {
            return id.to_string();
        }
        std::thread::sleep(std::time::Duration::from_millis(500));
    }
    panic!("no window named {name} appeared");
}

/// The whole virtual screen as an image.
fn screenshot(path: &Path) -> Image {
    let target = format!("PNG24:{}", path.display());
    let out = tool("import", &["-window", "root", "-depth", "8", &target]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    decode_png(&std::fs::read(path).unwrap()).unwrap()
}

/// How many pixels of `r` have one of the map's cell colours.
fn cell_pixels(image: &Image, r: oprc::render::Rect) -> usize {
    let cells = [palette::CLOSE, palette::FAR, palette::UNSEEN].map(rgb);
    let mut n = 0;
    for y in r.y as u32..(r.y + r.h) as u32 {
        for x in r.x as u32..(r.x + r.w) as u32 {
            if image.pixel(x, y).is_some_and(|c| cells.contains(&rgb(c))) {
                n += 1;
            }
        }
    }
    n
}

fn sleep(ms: u64) {
    std::thread::sleep(std::time::Duration::from_millis(ms));
}

#[test]
#[ignore = "needs a display"]
fn the_window_opens_two_replays_zooms_plays_steps_back_and_stays_up() {
    if !cfg!(feature = "viewer") {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let a = "tests/golden/testMixed1-online.json";
    let b = "tests/golden/testMixed1-mstc.json";
    let mut viewer = Viewer(
        Command::new(BIN)
            .args(["view", a, b])
            .spawn()
            .expect("oprc starts"),
    );
    let child = &mut viewer.0;
    let id = find_window("oprc view");
    // The picture as laid out at the window's size: the environment and two knowledge maps,
    // there once the first frame is drawn.
    let r = replay::read(Path::new(a)).unwrap();
    let grid = Timeline::new(&r).unwrap().env().grid();
    let regions = Layout::new(1280, 720).regions(grid, 3, 2);
    let shows_maps = |image: &Image| regions.panels.iter().all(|p| cell_pixels(image, *p) > 2000);
    let mut before = screenshot(&dir.path().join("before.png"));
    for _ in 0..60 {
        if shows_maps(&before) {
            break;
        }
        sleep(500);
        before = screenshot(&dir.path().join("before.png"));
    }
    assert!(shows_maps(&before), "the three maps are drawn");
    // Zoom with the wheel over the first knowledge map, pause, step forward and back.
    let c = regions.panels[1].center();
    let (x, y) = (c.x.to_string(), c.y.to_string());
    tool("xdotool", &["mousemove", "--window", &id, &x, &y]);
    for _ in 0..3 {
        tool("xdotool", &["click", "4"]);
        sleep(150);
    }
    tool("xdotool", &["windowfocus", &id]);
    for key in ["space", "Right", "Right", "Left", "Home", "space"] {
        tool("xdotool", &["key", "--window", &id, key]);
        sleep(200);
    }
    // The mouse off the maps, so no tooltip covers them.
    tool("xdotool", &["mousemove", "--window", &id, "1200", "40"]);
    sleep(1000);
    assert!(
        child.try_wait().unwrap().is_none(),
        "the viewer is still running"
    );
    let after = screenshot(&dir.path().join("after.png"));
    // Both knowledge maps are still drawn (the policy's territories tint A's cells, so
    // count what is not the panel's white), and zoomed: their pixels changed.
    for panel in &regions.panels[1..] {
        let white = rgb(palette::PANEL);
        let drawn = (panel.y as u32..panel.bottom() as u32)
            .flat_map(|y| (panel.x as u32..panel.right() as u32).map(move |x| (x, y)))
            .filter(|&(x, y)| after.pixel(x, y).is_some_and(|c| rgb(c) != white))
            .count();
        assert!(drawn > 20_000, "a map in {panel:?}: {drawn} pixels");
        let changed = (panel.y as u32..panel.bottom() as u32)
            .flat_map(|y| (panel.x as u32..panel.right() as u32).map(move |x| (x, y)))
            .filter(|&(x, y)| before.pixel(x, y) != after.pixel(x, y))
            .count();
        assert!(
            changed > 5000,
            "the map in {panel:?} changed in {changed} pixels"
        );
    }
    tool("xdotool", &["key", "--window", &id, "q"]);
    for _ in 0..40 {
        if let Some(status) = child.try_wait().unwrap() {
            assert!(status.success());
            return;
        }
        sleep(250);
    }
    panic!("the viewer did not quit on q");
}

/// A viewer process, killed if a test fails before it quits.
struct Viewer(std::process::Child);

impl Drop for Viewer {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}
