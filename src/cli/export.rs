//! `oprc export`: PNG frames (and optionally an animated GIF or a video) of one replay, or of
//! two replays of one map side by side, drawn on the CPU, so it works with no display
//! (docs/cli.md, docs/viewer.md). Frames show what the viewer shows: header, maps, side panel
//! with the legend, time line; `--maps-only` leaves all but the maps and the time out.

use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, ChildStdin, Command, Stdio};
use std::sync::Arc;

use anyhow::{Context, bail};
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;

use super::flags::bad_flag;
use crate::formats::atomic::{make_ordinary, temp_file_beside, write_atomically};
use crate::formats::replay;
use crate::render::map::environment_image;
use crate::render::{
    Chrome, CpuRenderer, Frame, Image, IndexedPalette, Layout, RunInfo, RunView, ScreenOptions,
    Timeline, compose, encode_png,
};
use crate::world::Time;

#[derive(Args, Debug)]
pub struct ExportArgs {
    /// Replay file (.json) written by `oprc run --replay`; a second replay of the same map is
    /// drawn beside it on one timeline.
    #[arg(required = true, num_args = 1..=2, value_name = "REPLAY")]
    replays: Vec<PathBuf>,
    /// Folder for the frames (created if missing); frames are named frame_000120.png (the
    /// time step in the name). May be left out with --gif or --video.
    #[arg(long, value_name = "DIR", required_unless_present_any = ["gif", "video"])]
    out: Option<PathBuf>,
    /// A frame every N time steps (the last step is always included). Without it (and
    /// without --speed) the step is chosen so that about 600 frames are written at most;
    /// `--every 1` writes every step.
    #[arg(long, value_name = "N", conflicts_with = "speed",
          value_parser = clap::value_parser!(u64).range(1..))]
    every: Option<Time>,
    /// First time step to draw.
    #[arg(long, value_name = "T", default_value_t = 0)]
    from: Time,
    /// Last time step to draw (default: the replay's end).
    #[arg(long, value_name = "T")]
    to: Option<Time>,
    /// Image width in pixels.
    #[arg(long, default_value_t = 1280, value_parser = clap::value_parser!(u32).range(64..=8192))]
    width: u32,
    /// Image height in pixels.
    #[arg(long, default_value_t = 720, value_parser = clap::value_parser!(u32).range(64..=8192))]
    height: u32,
    /// Also write an animated GIF of the same frames.
    #[arg(long, value_name = "FILE")]
    gif: Option<PathBuf>,
    /// Also write an MP4 video (H.264) of the same frames, through `ffmpeg` on PATH.
    #[arg(long, value_name = "FILE.mp4")]
    video: Option<PathBuf>,
    /// Frames per second of playback: the GIF's and the video's frame rate, and with --speed
    /// the step between frames.
    #[arg(long, value_name = "F", default_value_t = 20.0, value_parser = parse_positive)]
    fps: f64,
    /// Playback speed in time steps per second: a frame every speed/fps steps.
    #[arg(long, value_name = "S", value_parser = parse_positive)]
    speed: Option<f64>,
    /// Draw the policy annotations recorded in the replay (`oprc run --annotations`).
    #[arg(long)]
    annotations: bool,
    /// Draw only the maps and the time: no header, side panel, legend or time line.
    #[arg(long)]
    maps_only: bool,
    /// Who draws: `cpu` (no display needed) or `gl` (macroquad offscreen; needs a display).
    #[arg(long, value_enum, default_value_t = Renderer::Cpu)]
    renderer: Renderer,
}

/// The renderers of `oprc export`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Renderer {
    Cpu,
    Gl,
}

fn parse_positive(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(v),
        _ => Err("expected a positive number, e.g. 20".to_string()),
    }
}

/// The time steps to draw: `from`, `from + every`, … up to `to`, and `to` itself.
pub fn frame_times(from: Time, to: Time, every: Time) -> Vec<Time> {
    let every = every.max(1);
    let mut times: Vec<Time> = (from..=to).step_by(every as usize).collect();
    if times.last() != Some(&to) {
        times.push(to);
    }
    times
}

/// File name of the frame at `t`, zero-padded to `digits` so names sort by time.
pub fn frame_name(t: Time, digits: usize) -> String {
    format!("frame_{t:0digits$}.png")
}

/// Frames drawn and encoded together: enough to keep every core busy, few enough that the
/// GIF and video frames waiting to be written stay small.
const BATCH: usize = 64;

/// Without --every, at most about this many frames are written.
pub const DEFAULT_MAX_FRAMES: Time = 600;

/// The step that keeps `from..=to` to at most [`DEFAULT_MAX_FRAMES`] frames (the last step
/// is added when it falls between).
pub fn default_every(from: Time, to: Time) -> Time {
    let steps = to - from + 1;
    steps.div_ceil(DEFAULT_MAX_FRAMES).max(1)
}

/// One replay to draw: its timeline and header.
struct Run {
    timeline: Timeline,
    info: RunInfo,
}

fn load(paths: &[PathBuf]) -> anyhow::Result<Vec<Run>> {
    let mut replays = Vec::new();
    for path in paths {
        replays.push(replay::read(path)?);
    }
    if let [a, b] = &replays[..]
        && a.environment != b.environment
    {
        bail!(
            "{} and {} are replays of different maps; two replays are drawn side by side only \
             when they are runs of one map",
            paths[0].display(),
            paths[1].display()
        );
    }
    replays
        .iter()
        .zip(paths)
        .map(|(r, path)| {
            let timeline =
                Timeline::new(r).with_context(|| format!("replay {}", path.display()))?;
            let stem = path
                .file_stem()
                .map_or_else(String::new, |s| s.to_string_lossy().into_owned());
            let info = RunInfo::of_replay(r, &timeline, &stem);
            Ok(Run { timeline, info })
        })
        .collect()
}

/// Each run's frames at `times`, each at the time or at its run's end, if sooner.
fn frames_of(runs: &[Run], times: &[Time]) -> Vec<Vec<Frame>> {
    let per_run: Vec<Vec<Frame>> = runs
        .iter()
        .map(|r| {
            let clamped: Vec<Time> = times.iter().map(|&t| t.min(r.timeline.end())).collect();
            r.timeline.frames_at(&clamped)
        })
        .collect();
    (0..times.len())
        .map(|i| per_run.iter().map(|f| f[i].clone()).collect())
        .collect()
}

/// Draws the picture of `frames` (one per run) at `t`.
fn picture(
    runs: &[Run],
    frames: &[Frame],
    t: Time,
    layout: &Layout,
    env_image: &Arc<crate::render::CellImage>,
    annotations: bool,
) -> crate::render::Scene {
    let views: Vec<RunView<'_>> = runs
        .iter()
        .zip(frames)
        .map(|(r, frame)| RunView {
            info: &r.info,
            frame,
            record: r.timeline.record(),
            events: r.timeline.events(),
            history: r.timeline.history(),
        })
        .collect();
    let options = ScreenOptions {
        time: t,
        annotations,
        ..ScreenOptions::default()
    };
    compose(layout, &views, Arc::clone(env_image), &options).scene
}

pub fn run(args: ExportArgs) -> anyhow::Result<i32> {
    let video = match &args.video {
        Some(path) => Some(VideoTarget::check(path, args.width, args.height)?),
        None => None,
    };
    let runs = load(&args.replays)?;
    let end = runs.iter().map(|r| r.timeline.end()).max().unwrap_or(0);
    let to = args.to.unwrap_or(end);
    if to > end {
        return Err(bad_flag(format!(
            "--to {to} is after the replay's end at t = {end}; leave --to out to export up to \
             the end"
        )));
    }
    if args.from > to {
        return Err(bad_flag(format!(
            "--from {} is after --to {to}; nothing to export",
            args.from
        )));
    }
    let every = match (args.every, args.speed) {
        (Some(n), _) => n,
        (None, Some(speed)) => ((speed / args.fps).round() as Time).max(1),
        (None, None) => {
            let every = default_every(args.from, to);
            if every > 1 {
                eprintln!(
                    "oprc: {} steps, so a frame every {every} steps ({} frames); --every 1 \
                     draws every step",
                    to - args.from + 1,
                    frame_times(args.from, to, every).len()
                );
            }
            every
        }
    };
    let times = frame_times(args.from, to, every);
    if args.renderer == Renderer::Gl {
        check_gl(&args)?;
    }
    if let Some(out) = &args.out {
        std::fs::create_dir_all(out)
            .with_context(|| format!("cannot create folder {}", out.display()))?;
    }
    let digits = end.to_string().len().max(6);
    let mut layout = Layout::new(args.width, args.height);
    if args.maps_only {
        layout.chrome = Chrome::MAPS_ONLY;
    }
    let env_image = Arc::new(environment_image(runs[0].timeline.env(), 0));
    let mut gif = match &args.gif {
        Some(path) => Some(GifWriter::create(path, &layout, args.fps)?),
        None => None,
    };

    if args.renderer == Renderer::Gl {
        let out = args.out.clone().expect("checked by check_gl");
        return run_gl(
            out,
            runs,
            times,
            digits,
            layout,
            every,
            env_image,
            args.annotations,
        );
    }
    let mut video = match video {
        Some(v) => Some(v.start(args.fps)?),
        None => None,
    };
    let progress = ProgressBar::new(times.len() as u64);
    progress.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} frames, {per_sec}, eta {eta}")
            .expect("the template is valid"),
    );
    let keep_images = gif.is_some() || video.is_some();
    for batch in times.chunks(BATCH) {
        let frames = frames_of(&runs, batch);
        // Drawn and encoded in parallel, written in time order: the first frame that cannot be
        // written (a full disk) ends the export, so the frames on disk never skip a step.
        let drawn: Vec<(Time, Option<Vec<u8>>, Option<Image>)> = frames
            .par_iter()
            .zip(batch)
            .map_init(CpuRenderer::new, |renderer, (frames, &t)| {
                let scene = picture(&runs, frames, t, &layout, &env_image, args.annotations);
                let image = renderer.render(&scene);
                let png = args.out.is_some().then(|| encode_png(&image));
                (t, png, keep_images.then_some(image))
            })
            .collect();
        for (t, png, image) in drawn {
            if let (Some(out), Some(png)) = (&args.out, png) {
                let path = out.join(frame_name(t, digits));
                write_atomically(&path, &png)
                    .with_context(|| format!("cannot write frame {}", path.display()))?;
            }
            progress.inc(1);
            let Some(image) = image else {
                continue;
            };
            if let Some(video) = video.as_mut() {
                video.write(&image)?;
            }
            if let Some(gif) = gif.as_mut() {
                gif.write(&gif_frame(image, args.fps))?;
            }
        }
    }
    progress.finish_and_clear();
    let mut summary = String::new();
    if let Some(out) = &args.out {
        summary.push_str(&format!(
            "wrote {} frame{} to {} (t = {} to {to}, every {every} steps)\n",
            times.len(),
            if times.len() == 1 { "" } else { "s" },
            out.display(),
            args.from
        ));
    }
    if let Some(gif) = gif {
        gif.finish()?;
        summary.push_str(&format!(
            "wrote {}\n",
            args.gif.as_ref().expect("set").display()
        ));
    }
    if let Some(video) = video {
        video.finish()?;
        summary.push_str(&format!(
            "wrote {}\n",
            args.video.as_ref().expect("set").display()
        ));
    }
    super::emit(&summary)?;
    Ok(0)
}

/// Whether `--renderer gl` can draw: before any file is written.
fn check_gl(args: &ExportArgs) -> anyhow::Result<()> {
    if args.gif.is_some() || args.video.is_some() {
        return Err(bad_flag(
            "--gif and --video need the CPU renderer; leave out --renderer gl",
        ));
    }
    if args.out.is_none() {
        return Err(bad_flag("--renderer gl writes PNG frames: give --out DIR"));
    }
    if !cfg!(feature = "viewer") {
        return Err(bad_flag(
            "--renderer gl: this oprc was built without the viewer (cargo feature `viewer`); use --renderer cpu",
        ));
    }
    super::view::check_window()
}

/// `--renderer gl`: the same frames drawn by macroquad into a render target and read back.
#[allow(clippy::too_many_arguments)]
fn run_gl(
    out: PathBuf,
    runs: Vec<Run>,
    times: Vec<Time>,
    digits: usize,
    layout: Layout,
    every: Time,
    env_image: Arc<crate::render::CellImage>,
    annotations: bool,
) -> anyhow::Result<i32> {
    #[cfg(not(feature = "viewer"))]
    {
        let _ = (
            out,
            runs,
            times,
            digits,
            layout,
            every,
            env_image,
            annotations,
        );
        Err(bad_flag(
            "--renderer gl needs the viewer (cargo feature `viewer`)",
        ))
    }
    #[cfg(feature = "viewer")]
    {
        let count = times.len();
        let from = times.first().copied().unwrap_or(0);
        let to = times.last().copied().unwrap_or(0);
        let scene_times = times.clone();
        let dir = out.clone();
        // The display was probed; should miniquad still panic, the panic is one error line.
        crate::batch::install_quiet_hook();
        crate::batch::catch(move || {
            crate::viewer::window::render_offscreen(
                layout.width,
                layout.height,
                move |i| {
                    let t = *scene_times.get(i)?;
                    let frames = frames_of(&runs, &[t]).pop()?;
                    Some(picture(&runs, &frames, t, &layout, &env_image, annotations))
                },
                move |i, image| {
                    let path = dir.join(frame_name(times[i], digits));
                    write_atomically(&path, &encode_png(&image))
                        .with_context(|| format!("cannot write frame {}", path.display()))
                },
            )
        })
        .map_err(|why| anyhow::anyhow!("the GL renderer failed: {why}"))??;
        super::emit(&format!(
            "wrote {count} frames to {} (t = {from} to {to}, every {every} steps, gl)\n",
            out.display()
        ))?;
        Ok(0)
    }
}

/// One image as a GIF frame in the fixed palette (the encoder's global one).
fn gif_frame(image: Image, fps: f64) -> gif::Frame<'static> {
    let pixels = IndexedPalette::get().indices(&image);
    let mut frame =
        gif::Frame::from_indexed_pixels(image.width as u16, image.height as u16, pixels, None);
    frame.delay = (100.0 / fps).round().clamp(1.0, 65535.0) as u16;
    frame
}

/// An animated GIF written to a temporary file and renamed into place when finished, so an
/// interrupted export leaves no truncated GIF.
struct GifWriter {
    encoder: gif::Encoder<BufWriter<tempfile::NamedTempFile>>,
    path: PathBuf,
}

impl GifWriter {
    fn create(path: &Path, layout: &Layout, _fps: f64) -> anyhow::Result<GifWriter> {
        if layout.width > u16::MAX as u32 || layout.height > u16::MAX as u32 {
            bail!("a GIF is at most 65535 pixels wide and high");
        }
        let tmp = temp_file_beside(path, ".tmp")
            .with_context(|| format!("cannot write GIF {}", path.display()))?;
        let mut encoder = gif::Encoder::new(
            BufWriter::new(tmp),
            layout.width as u16,
            layout.height as u16,
            &IndexedPalette::get().bytes(),
        )
        .with_context(|| format!("cannot write GIF {}", path.display()))?;
        encoder
            .set_repeat(gif::Repeat::Infinite)
            .with_context(|| format!("cannot write GIF {}", path.display()))?;
        Ok(GifWriter {
            encoder,
            path: path.to_path_buf(),
        })
    }

    fn write(&mut self, frame: &gif::Frame<'_>) -> anyhow::Result<()> {
        self.encoder
            .write_frame(frame)
            .with_context(|| format!("cannot write GIF {}", self.path.display()))
    }

    fn finish(self) -> anyhow::Result<()> {
        let context = || format!("cannot write GIF {}", self.path.display());
        let tmp = self
            .encoder
            .into_inner()
            .with_context(context)?
            .into_inner()
            .map_err(|e| anyhow::anyhow!("{}", e.error()))
            .with_context(context)?;
        tmp.as_file().sync_all().with_context(context)?;
        make_ordinary(tmp.as_file()).with_context(context)?;
        tmp.persist(&self.path)
            .map_err(|e| anyhow::anyhow!("{}", e.error))
            .with_context(context)?;
        Ok(())
    }
}

/// Where `--video` writes, checked before any frame is drawn.
struct VideoTarget {
    path: PathBuf,
    ffmpeg: PathBuf,
    width: u32,
    height: u32,
}

/// An `ffmpeg` process taking raw RGBA frames on its standard input and writing an MP4 to a
/// temporary file, renamed into place when it succeeds.
struct VideoWriter {
    target: VideoTarget,
    child: Child,
    stdin: Option<BufWriter<ChildStdin>>,
    tmp: tempfile::TempPath,
}

/// The first `name` among the folders of PATH.
fn on_path(name: &str) -> Option<PathBuf> {
    let path = std::env::var_os("PATH")?;
    std::env::split_paths(&path)
        .map(|dir| dir.join(name))
        .find(|p| p.is_file())
}

impl VideoTarget {
    fn check(path: &Path, width: u32, height: u32) -> anyhow::Result<VideoTarget> {
        if path
            .extension()
            .is_none_or(|e| !e.eq_ignore_ascii_case("mp4"))
        {
            bail!("--video writes an MP4 file (H.264); name it with .mp4, e.g. --video run.mp4");
        }
        let Some(ffmpeg) = on_path("ffmpeg") else {
            bail!(
                "--video needs ffmpeg, which is not on PATH (Debian: apt-get install ffmpeg); \
                 nothing was written"
            );
        };
        Ok(VideoTarget {
            path: path.to_path_buf(),
            ffmpeg,
            width,
            height,
        })
    }

    fn start(self, fps: f64) -> anyhow::Result<VideoWriter> {
        let context = || format!("cannot write video {}", self.path.display());
        let tmp = temp_file_beside(&self.path, ".mp4.tmp")
            .with_context(context)?
            .into_temp_path();
        let mut child = Command::new(&self.ffmpeg)
            .args(["-hide_banner", "-loglevel", "error", "-y", "-f", "rawvideo"])
            .args(["-pix_fmt", "rgba", "-s"])
            .arg(format!("{}x{}", self.width, self.height))
            .arg("-r")
            .arg(format!("{fps}"))
            .args(["-i", "-"])
            // H.264 in 4:2:0 needs even sides: a column or row of padding when odd.
            .args(["-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2"])
            .args(["-c:v", "libx264", "-pix_fmt", "yuv420p", "-crf", "20"])
            .args(["-movflags", "+faststart", "-f", "mp4"])
            .arg(tmp.as_os_str())
            .stdin(Stdio::piped())
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .with_context(|| format!("cannot start {}", self.ffmpeg.display()))?;
        let stdin = child.stdin.take().map(BufWriter::new);
        Ok(VideoWriter {
            target: self,
            child,
            stdin,
            tmp,
        })
    }
}

impl VideoWriter {
    fn write(&mut self, image: &Image) -> anyhow::Result<()> {
        let Some(stdin) = self.stdin.as_mut() else {
            return Ok(());
        };
        if stdin.write_all(&image.rgba).is_err() {
            // ffmpeg stopped: its own message says why, at finish.
            self.stdin = None;
        }
        Ok(())
    }

    fn finish(mut self) -> anyhow::Result<()> {
        let context = format!("cannot write video {}", self.target.path.display());
        if let Some(mut stdin) = self.stdin.take() {
            let _ = stdin.flush();
        }
        let output = self.child.wait_with_output().context(context.clone())?;
        if !output.status.success() {
            let err = String::from_utf8_lossy(&output.stderr);
            let last = err
                .lines()
                .rfind(|l| !l.trim().is_empty())
                .unwrap_or("no message");
            bail!("{context}: ffmpeg failed: {}", last.trim());
        }
        let file = std::fs::File::open(&self.tmp).context(context.clone())?;
        make_ordinary(&file).context(context.clone())?;
        self.tmp
            .persist(&self.target.path)
            .map_err(|e| anyhow::anyhow!("{}", e.error))
            .context(context)?;
        Ok(())
    }
}
