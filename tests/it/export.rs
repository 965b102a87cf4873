//! `oprc export` (docs/cli.md): frame names and counts, --every/--from/--to, the last step
//! always included, the GIF, the pixels of exported frames, and one-line errors.

use std::path::{Path, PathBuf};
use std::process::Command;

use oprc::render::{Layout, decode_png, palette};

const OPRC: &str = env!("CARGO_BIN_EXE_oprc");
const HSFP: &str = "1:Ascend 1:NE 1:Descend";

struct Run {
    ok: bool,
    stdout: String,
    stderr: String,
}

fn oprc(args: &[&str]) -> Run {
    let out = Command::new(OPRC).args(args).output().expect("oprc starts");
    Run {
        ok: out.status.success(),
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
    }
}

/// A replay of High Sweep First on the thesis's 3×3 map (coverage time 34).
fn hsfp_replay(dir: &Path) -> PathBuf {
    let path = dir.join("hsfp.json");
    let run = oprc(&[
        "run",
        "environments/thesis-fig3-1-3x3.env",
        "--script",
        HSFP,
        "--replay",
        path.to_str().unwrap(),
    ]);
    assert!(run.ok, "{}", run.stderr);
    path
}

fn names(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

fn export(replay: &Path, out: &Path, extra: &[&str]) -> Run {
    let mut args = vec![
        "export",
        replay.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--width",
        "320",
        "--height",
        "180",
    ];
    args.extend_from_slice(extra);
    oprc(&args)
}

#[test]
fn export_every_10_writes_frames_named_by_time_and_always_the_last_step() {
    let tmp = tempfile::tempdir().unwrap();
    let replay = hsfp_replay(tmp.path());
    let out = tmp.path().join("frames");
    let run = export(&replay, &out, &["--every", "10"]);
    assert!(run.ok, "{}", run.stderr);
    assert_eq!(
        names(&out),
        [
            "frame_000000.png",
            "frame_000010.png",
            "frame_000020.png",
            "frame_000030.png",
            "frame_000034.png"
        ]
    );
    assert_eq!(
        run.stdout,
        format!(
            "wrote 5 frames to {} (t = 0 to 34, every 10 steps)\n",
            out.display()
        )
    );
    let png = std::fs::read(out.join("frame_000034.png")).unwrap();
    let image = decode_png(&png).unwrap();
    assert_eq!((image.width, image.height), (320, 180));
}

#[test]
fn export_by_default_writes_every_step() {
    let tmp = tempfile::tempdir().unwrap();
    let replay = hsfp_replay(tmp.path());
    let out = tmp.path().join("frames");
    assert!(export(&replay, &out, &[]).ok);
    let all = names(&out);
    assert_eq!(all.len(), 35);
    assert_eq!(all[0], "frame_000000.png");
    assert_eq!(all[34], "frame_000034.png");
}

#[test]
fn export_from_to_and_every_choose_the_times() {
    let tmp = tempfile::tempdir().unwrap();
    let replay = hsfp_replay(tmp.path());
    let out = tmp.path().join("frames");
    let run = export(
        &replay,
        &out,
        &["--from", "5", "--to", "21", "--every", "8"],
    );
    assert!(run.ok, "{}", run.stderr);
    assert_eq!(
        names(&out),
        ["frame_000005.png", "frame_000013.png", "frame_000021.png"]
    );
    let out2 = tmp.path().join("one");
    assert!(export(&replay, &out2, &["--from", "34"]).ok);
    assert_eq!(names(&out2), ["frame_000034.png"]);
    // --speed 100 steps/s at --fps 10: a frame every 10 steps.
    let out3 = tmp.path().join("speed");
    assert!(export(&replay, &out3, &["--speed", "100", "--fps", "10"]).ok);
    assert_eq!(names(&out3).len(), 5);
}

#[test]
fn export_writes_an_animated_gif_with_one_frame_per_png() {
    let tmp = tempfile::tempdir().unwrap();
    let replay = hsfp_replay(tmp.path());
    let out = tmp.path().join("frames");
    let gif_path = tmp.path().join("anim.gif");
    let run = export(
        &replay,
        &out,
        &[
            "--every",
            "10",
            "--gif",
            gif_path.to_str().unwrap(),
            "--fps",
            "5",
        ],
    );
    assert!(run.ok, "{}", run.stderr);
    assert!(
        run.stdout
            .ends_with(&format!("wrote {}\n", gif_path.display()))
    );
    let file = std::fs::File::open(&gif_path).unwrap();
    let mut options = gif::DecodeOptions::new();
    options.set_color_output(gif::ColorOutput::RGBA);
    let mut decoder = options.read_info(file).unwrap();
    assert_eq!((decoder.width(), decoder.height()), (320, 180));
    let env = oprc::formats::env_file::parse("LLL\nLHL\nLLL\n").unwrap();
    let maps = Layout::new(320, 180).maps(env.grid());
    let mut frames = 0;
    while let Some(frame) = decoder.read_next_frame().unwrap() {
        assert_eq!(frame.delay, 20, "5 frames per second");
        // The fixed palette keeps every map colour exact: the GIF frame equals the PNG one
        // in every cell of both maps (at the middle of its lower edge, away from the `?`,
        // the drone's cross and its id, whose anti-aliased edges the palette approximates).
        let t = [0, 10, 20, 30, 34][frames];
        frames += 1;
        if t == 20 || t == 30 {
            // A drone in motion is drawn at fractional pixels: its edges blend into colours
            // the palette only approximates.
            continue;
        }
        let png =
            decode_png(&std::fs::read(out.join(format!("frame_{t:06}.png"))).unwrap()).unwrap();
        for map in &maps {
            for (pos, _) in env.patches() {
                let r = map.cell_rect(pos);
                let (x, y) = (r.center().x as usize, (r.y + r.h) as usize - 2);
                let i = 4 * (y * 320 + x);
                assert_eq!(
                    &frame.buffer[i..i + 3],
                    &png.rgba[i..i + 3],
                    "t {t} {pos:?}"
                );
            }
        }
    }
    assert_eq!(frames, 5);
    // No temporary file is left beside it.
    assert_eq!(names(tmp.path()), ["anim.gif", "frames", "hsfp.json"]);
}

#[test]
fn exported_frames_have_the_map_colours_where_the_layout_puts_the_cells() {
    let tmp = tempfile::tempdir().unwrap();
    let replay = hsfp_replay(tmp.path());
    let out = tmp.path().join("frames");
    let run = oprc(&[
        "export",
        replay.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--from",
        "34",
    ]);
    assert!(run.ok, "{}", run.stderr);
    let image = decode_png(&std::fs::read(out.join("frame_000034.png")).unwrap()).unwrap();
    let env = oprc::formats::env_file::parse("LLL\nLHL\nLLL\n").unwrap();
    let [truth, known] = Layout::new(1280, 720).maps(env.grid());
    let rgb = |c: oprc::render::Color| [c.r, c.g, c.b];
    let at = |p| {
        let c = image.at(p).unwrap();
        [c.r, c.g, c.b]
    };
    assert_eq!(at(truth.cell_rect((1, 1)).center()), rgb(palette::CLOSE));
    assert_eq!(at(truth.cell_rect((0, 0)).center()), rgb(palette::FAR));
    assert_eq!(at(known.cell_rect((2, 2)).center()), rgb(palette::FAR));
    assert_eq!(
        at(known.cell_square((1, 1)).center()),
        rgb(palette::drone_color(oprc::world::Drone(1)))
    );
}

#[test]
fn bad_export_input_gives_one_line_and_a_non_zero_exit() {
    let tmp = tempfile::tempdir().unwrap();
    let replay = hsfp_replay(tmp.path());
    let out = tmp.path().join("frames");
    let not_json = tmp.path().join("bad.json");
    std::fs::write(&not_json, "{ nope").unwrap();
    let blocker = tmp.path().join("file");
    std::fs::write(&blocker, "").unwrap();
    let cases: Vec<(Vec<String>, &str)> = vec![
        (
            vec!["--to".into(), "99".into()],
            "is after the replay's end at t = 34",
        ),
        (
            vec!["--from".into(), "20".into(), "--to".into(), "10".into()],
            "--from 20 is after --to 10",
        ),
        (vec!["--every".into(), "0".into()], "--every"),
        (vec!["--width".into(), "10".into()], "--width"),
        (vec!["--fps".into(), "0".into()], "positive number"),
        (
            vec!["--every".into(), "3".into(), "--speed".into(), "10".into()],
            "cannot be used with",
        ),
    ];
    for (extra, expected) in cases {
        let extra: Vec<&str> = extra.iter().map(String::as_str).collect();
        let run = export(&replay, &out, &extra);
        assert!(!run.ok, "{extra:?}");
        assert_eq!(run.stderr.lines().count(), 1, "{extra:?}: {}", run.stderr);
        assert!(run.stderr.contains(expected), "{extra:?}: {}", run.stderr);
        assert!(run.stdout.is_empty());
    }
    for (replay, out, expected) in [
        (not_json.clone(), out.clone(), "not valid JSON"),
        (
            tmp.path().join("missing.json"),
            out.clone(),
            "cannot read replay",
        ),
        (replay.clone(), blocker.join("sub"), "cannot create folder"),
    ] {
        let run = export(&replay, &out, &[]);
        assert!(!run.ok);
        assert_eq!(run.stderr.lines().count(), 1, "{}", run.stderr);
        assert!(run.stderr.contains(expected), "{}", run.stderr);
    }
}

/// A replay of one drone that ascends and then waits until the time limit, `limit` steps.
fn waiting_replay(dir: &Path, limit: u64) -> PathBuf {
    let path = dir.join("long.json");
    let run = oprc(&[
        "run",
        "environments/thesis-fig3-1-3x3.env",
        "--script",
        "1:Ascend",
        "--time-limit",
        &limit.to_string(),
        "--replay",
        path.to_str().unwrap(),
    ]);
    assert!(run.ok, "{}", run.stderr);
    path
}

#[test]
fn a_long_replay_is_exported_in_about_600_frames_unless_every_1_asks_for_all() {
    let tmp = tempfile::tempdir().unwrap();
    let replay = waiting_replay(tmp.path(), 1300);
    let out = tmp.path().join("frames");
    let small = ["--width", "96", "--height", "64"];
    let mut args = vec![
        "export",
        replay.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend(small);
    let run = oprc(&args);
    assert!(run.ok, "{}", run.stderr);
    // 1 301 steps: every 3rd, 434 frames, and the last step.
    assert_eq!(
        run.stderr,
        "oprc: 1301 steps, so a frame every 3 steps (435 frames); --every 1 draws every step\n"
    );
    let frames = names(&out);
    assert_eq!(frames.len(), 435);
    assert_eq!(frames[1], "frame_000003.png");
    assert_eq!(frames.last().unwrap(), "frame_001300.png");
    // A short range needs no thinning and says nothing.
    let all = tmp.path().join("all");
    let mut args = vec![
        "export",
        replay.to_str().unwrap(),
        "--out",
        all.to_str().unwrap(),
    ];
    args.extend(small);
    args.extend(["--from", "1000", "--to", "1300"]);
    let run = oprc(&args);
    assert!(run.ok, "{}", run.stderr);
    assert!(run.stderr.is_empty(), "{}", run.stderr);
    assert_eq!(names(&all).len(), 301);
    // --every 1 writes them all.
    let every = tmp.path().join("every");
    let mut args = vec![
        "export",
        replay.to_str().unwrap(),
        "--out",
        every.to_str().unwrap(),
    ];
    args.extend(small);
    args.extend(["--every", "1"]);
    let run = oprc(&args);
    assert!(run.ok && run.stderr.is_empty(), "{}", run.stderr);
    assert_eq!(names(&every).len(), 1301);
}

#[cfg(unix)]
fn mode(path: &Path) -> u32 {
    use std::os::unix::fs::PermissionsExt;
    std::fs::metadata(path).unwrap().permissions().mode() & 0o777
}

#[test]
#[cfg(unix)]
fn frames_and_gifs_are_ordinary_files() {
    let tmp = tempfile::tempdir().unwrap();
    let replay = hsfp_replay(tmp.path());
    let out = tmp.path().join("frames");
    let gif = tmp.path().join("anim.gif");
    let run = export(
        &replay,
        &out,
        &["--every", "17", "--gif", gif.to_str().unwrap()],
    );
    assert!(run.ok, "{}", run.stderr);
    assert_eq!(mode(&gif), 0o644);
    assert_eq!(mode(&out.join("frame_000017.png")), 0o644);
}

#[test]
fn maps_only_leaves_out_the_header_side_panel_and_legend() {
    let tmp = tempfile::tempdir().unwrap();
    let replay = hsfp_replay(tmp.path());
    let full = tmp.path().join("full");
    let bare = tmp.path().join("bare");
    assert!(export(&replay, &full, &["--from", "10", "--to", "10"]).ok);
    assert!(
        export(
            &replay,
            &bare,
            &["--from", "10", "--to", "10", "--maps-only"]
        )
        .ok
    );
    let read =
        |dir: &Path| decode_png(&std::fs::read(dir.join("frame_000010.png")).unwrap()).unwrap();
    let (full, bare) = (read(&full), read(&bare));
    // The header's top-left corner is white in the full frame; without it the grey
    // background shows there.
    let bg = palette::BACKGROUND;
    assert_eq!(bare.pixel(2, 2).unwrap(), bg);
    assert_ne!(full.pixel(2, 2).unwrap(), bg);
    // The side panel's right edge: white panel in the full frame, background bare.
    assert_ne!(full.pixel(318, 60).unwrap(), bg);
    assert_eq!(bare.pixel(318, 60).unwrap(), bg);
    // Bigger maps without the chrome.
    let grid = oprc::formats::env_file::parse("LLL\nLHL\nLLL\n")
        .unwrap()
        .grid();
    let mut layout = Layout::new(320, 180);
    let with = layout.maps(grid)[1].cell;
    layout.chrome = oprc::render::Chrome::MAPS_ONLY;
    assert!(layout.maps(grid)[1].cell > with);
}

/// Two replays of the thesis map, and one of another map.
fn three_replays(dir: &Path) -> [PathBuf; 3] {
    let a = hsfp_replay(dir);
    let b = dir.join("lsp.json");
    let run = oprc(&[
        "run",
        "environments/thesis-fig3-1-3x3.env",
        "--script",
        "1:E 1:E 1:N 1:W 1:W 1:N 1:E 1:E",
        "--replay",
        b.to_str().unwrap(),
    ]);
    assert!(run.ok, "{}", run.stderr);
    let c = dir.join("other.json");
    let run = oprc(&[
        "run",
        "environments/thesis-fig2-2-half-close.env",
        "--replay",
        c.to_str().unwrap(),
    ]);
    assert!(run.ok, "{}", run.stderr);
    [a, b, c]
}

#[test]
fn two_replays_of_one_map_export_side_by_side_and_of_two_maps_are_refused() {
    let tmp = tempfile::tempdir().unwrap();
    let [a, b, other] = three_replays(tmp.path());
    let out = tmp.path().join("cmp");
    let run = oprc(&[
        "export",
        a.to_str().unwrap(),
        b.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--every",
        "20",
    ]);
    assert!(run.ok, "{}", run.stderr);
    // One timeline to the longer run's end (Low Sweep, 80 steps).
    assert_eq!(
        names(&out),
        [
            "frame_000000.png",
            "frame_000020.png",
            "frame_000040.png",
            "frame_000060.png",
            "frame_000080.png"
        ]
    );
    let image = decode_png(&std::fs::read(out.join("frame_000080.png")).unwrap()).unwrap();
    let grid = oprc::formats::env_file::parse("LLL\nLHL\nLLL\n")
        .unwrap()
        .grid();
    let maps = Layout::new(1280, 720).regions(grid, 3, 2).maps;
    // Both knowledge maps are complete at 80: the Close centre in its colour.
    for map in &maps[1..] {
        let c = map.cell_rect((1, 1));
        let p = image
            .at(oprc::render::Point::new(c.x + 2.0, c.y + 2.0))
            .unwrap();
        assert_eq!(p, palette::CLOSE);
    }
    let run = oprc(&[
        "export",
        a.to_str().unwrap(),
        other.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(!run.ok);
    assert_eq!(run.stderr.lines().count(), 1, "{}", run.stderr);
    assert!(
        run.stderr.contains("are replays of different maps"),
        "{}",
        run.stderr
    );
}

#[test]
fn video_goes_through_ffmpeg_when_it_is_on_path_and_says_so_in_one_line_when_not() {
    let tmp = tempfile::tempdir().unwrap();
    let replay = hsfp_replay(tmp.path());
    let video = tmp.path().join("run.mp4");
    let have = |tool: &str| {
        Command::new(tool)
            .arg("-version")
            .output()
            .is_ok_and(|o| o.status.success())
    };
    let args = [
        "export",
        replay.to_str().unwrap(),
        "--video",
        video.to_str().unwrap(),
        "--width",
        "321",
        "--height",
        "181",
    ];
    // Without ffmpeg on PATH: one line, nothing written.
    let out = Command::new(OPRC)
        .args(args)
        .env("PATH", tmp.path())
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("--video needs ffmpeg"), "{err}");
    assert!(!video.exists());
    if !(have("ffmpeg") && have("ffprobe")) {
        eprintln!("ffmpeg or ffprobe is not installed: the video itself is not checked");
        return;
    }
    let run = oprc(&args);
    assert!(run.ok, "{}", run.stderr);
    assert!(run.stdout.contains(&format!("wrote {}", video.display())));
    let probe = Command::new("ffprobe")
        .args(["-v", "error", "-count_frames", "-select_streams", "v:0"])
        .args([
            "-show_entries",
            "stream=codec_name,width,height,nb_read_frames",
        ])
        .args(["-of", "default=noprint_wrappers=1"])
        .arg(&video)
        .output()
        .unwrap();
    let info = String::from_utf8_lossy(&probe.stdout);
    // Every step of the 35 (0 to 34), padded to even sides for H.264.
    for line in [
        "codec_name=h264",
        "width=322",
        "height=182",
        "nb_read_frames=35",
    ] {
        assert!(info.contains(line), "{line} missing from {info}");
    }
    #[cfg(unix)]
    assert_eq!(mode(&video), 0o644);
    assert_eq!(
        names(tmp.path()),
        ["hsfp.json", "run.mp4"],
        "no temporary file left"
    );
}
