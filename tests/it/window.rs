//! The viewer window's GL path under a real display (Xvfb): `oprc export --renderer gl` draws
//! with macroquad into a render target and reads it back; its pixels must match the CPU
//! renderer's (RGB). One macroquad window per process, so each test launches the binary.
//! Run with `xvfb-run -a cargo test --test it window:: -- --include-ignored`.

use std::path::Path;
use std::process::Command;

use oprc::formats::replay;
use oprc::render::{Image, Layout, MapArea, Point, Timeline, decode_png, palette};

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
    // drone's cross at (0, 0) and a rotor.
    let at0 = [
        (truth.cell_rect((1, 1)).center(), rgb(palette::CLOSE)),
        (truth.cell_rect((2, 0)).center(), rgb(palette::FAR)),
        (
            Point::new(
                known.cell_rect((2, 2)).x + 3.0,
                known.cell_rect((2, 2)).y + 50.0,
            ),
            rgb(palette::UNSEEN),
        ),
        (known.cell_square((0, 0)).center(), rgb(palette::DRONE_BODY)),
        (
            Point::new(
                known.cell_square((0, 0)).center().x + 0.3 * 56.0,
                known.cell_square((0, 0)).center().y - 0.3 * 56.0,
            ),
            rgb(palette::DRONE_ROTOR),
        ),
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
    assert_eq!(
        px(&gl[2], known.cell_square((1, 1)).center()),
        rgb(palette::DRONE_BODY)
    );
    // Translucent shapes (the drone's light square) blend within one unit of the CPU's.
    let under = known.cell_rect((0, 0));
    let p = Point::new(under.x + under.w * 0.5, under.y + under.h * 0.1);
    for (g, c) in px(&gl[1], p).iter().zip(px(&cpu[1], p)) {
        assert!(
            g.abs_diff(c) <= 1,
            "gl {:?} cpu {:?}",
            px(&gl[1], p),
            px(&cpu[1], p)
        );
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
