//! Golden frames: exported pictures compared with stored PNGs, so a change to how anything
//! is drawn shows up as a failing test with the new picture beside the old one. The replays
//! are stored too (`tests/golden/*.json`), so a change to a policy does not move them.
//!
//! A pixel matches when no channel differs by more than [`CHANNEL`]; a frame matches when
//! at most [`SHARE`] of its pixels do not (anti-aliasing may round differently on another
//! machine). After a deliberate change to the drawing, regenerate them all with
//!
//!     OPRC_BLESS=1 cargo test --test it golden::
//!
//! and look at every changed picture before committing it.

use std::path::{Path, PathBuf};

use oprc::formats::replay;
use oprc::render::flatten::flatten;
use oprc::render::{
    CpuRenderer, Image, Layout, Rect, RunInfo, Scene, ScreenOptions, Timeline, decode_png,
    encode_png,
};

/// The largest difference in a channel that still matches.
const CHANNEL: u8 = 3;
/// The share of pixels allowed not to match.
const SHARE: f64 = 0.002;

fn golden(name: &str) -> PathBuf {
    Path::new("tests/golden").join(name)
}

/// The picture of the stored replays `names` at `t`, as `oprc export` draws it.
fn draw(names: &[&str], t: u64, width: u32, height: u32, annotations: bool) -> Image {
    CpuRenderer::new().render(&scene(names, t, width, height, annotations))
}

/// The scene of the stored replays `names` at `t`.
fn scene(names: &[&str], t: u64, width: u32, height: u32, annotations: bool) -> Scene {
    let replays: Vec<replay::Replay> = names
        .iter()
        .map(|n| replay::read(&golden(n)).unwrap())
        .collect();
    let timelines: Vec<Timeline> = replays.iter().map(|r| Timeline::new(r).unwrap()).collect();
    let infos: Vec<RunInfo> = replays
        .iter()
        .zip(&timelines)
        .map(|(r, tl)| RunInfo::of_replay(r, tl, "golden"))
        .collect();
    let runs: Vec<(&Timeline, &RunInfo)> = timelines.iter().zip(&infos).collect();
    let options = ScreenOptions {
        time: t,
        annotations,
        ..ScreenOptions::default()
    };
    let screen = oprc::render::screen::of_timelines(&Layout::new(width, height), &runs, &options);
    screen.scene
}

/// Compares `image` with the stored `name`, or stores it when blessing.
fn check(name: &str, image: &Image) {
    let path = golden(name);
    if std::env::var_os("OPRC_BLESS").is_some() {
        std::fs::write(&path, encode_png(image)).unwrap();
        return;
    }
    let stored = decode_png(&std::fs::read(&path).unwrap_or_else(|e| {
        panic!(
            "{}: {e}; make it with OPRC_BLESS=1 cargo test --test it golden::",
            path.display()
        )
    }))
    .unwrap();
    assert_eq!(
        (stored.width, stored.height),
        (image.width, image.height),
        "{name}"
    );
    let off = stored
        .rgba
        .chunks_exact(4)
        .zip(image.rgba.chunks_exact(4))
        .filter(|(a, b)| (0..3).any(|k| a[k].abs_diff(b[k]) > CHANNEL))
        .count();
    let share = off as f64 / (image.width * image.height) as f64;
    if share > SHARE {
        let actual = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
        std::fs::write(&actual, encode_png(image)).unwrap();
        panic!(
            "{name}: {off} pixels ({:.2}%) differ; the new picture is {} (bless it with \
             OPRC_BLESS=1 if the change is meant)",
            100.0 * share,
            actual.display()
        );
    }
}

#[test]
fn high_sweep_first_on_the_3x3_map_at_t_10() {
    check(
        "hsfp-3x3-t10.png",
        &draw(&["hsfp-3x3.json"], 10, 960, 540, false),
    );
}

#[test]
fn test_mixed1_with_a_failure_and_annotations_at_t_1200() {
    let image = draw(&["testMixed1-online.json"], 1200, 1280, 720, true);
    check("testMixed1-online-t1200.png", &image);
}

#[test]
fn compare_mode_of_two_policies_on_test_mixed1_at_t_1200() {
    let image = draw(
        &["testMixed1-online.json", "testMixed1-mstc.json"],
        1200,
        1280,
        720,
        false,
    );
    check("testMixed1-compare-t1200.png", &image);
}

/// The pixels a scene's commands cover, summed (what a GPU rasteriser pays for).
fn paint(scene: &Scene) -> f32 {
    let window = Rect::new(0.0, 0.0, scene.width as f32, scene.height as f32);
    scene
        .commands
        .iter()
        .filter_map(|c| c.bounds().intersect(&window))
        .map(|r| r.w * r.h)
        .sum()
}

#[test]
fn the_window_draws_the_same_pixels_with_the_panels_folded_into_the_background() {
    let cases: [(&[&str], u64, bool); 3] = [
        (&["hsfp-3x3.json"], 10, false),
        (&["testMixed1-online.json"], 1200, true),
        (
            &["testMixed1-online.json", "testMixed1-mstc.json"],
            1200,
            false,
        ),
    ];
    for (names, t, annotations) in cases {
        let s = scene(names, t, 1280, 720, annotations);
        let f = flatten(&s);
        let mut cpu = CpuRenderer::new();
        assert!(
            cpu.render(&s).rgba == cpu.render(&f).rgba,
            "{names:?}: the flattened scene draws other pixels"
        );
        let saved = (paint(&s) - paint(&f)) / (1280.0 * 720.0);
        assert!(saved > 0.5, "{names:?}: {saved:.2} of a window less paint");
    }
}
