//! `oprc export`: PNG frames (and optionally an animated GIF) of a replay, drawn on the CPU, so
//! it works with no display (docs/cli.md).

use std::io::BufWriter;
use std::path::{Path, PathBuf};

use anyhow::{Context, bail};
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;

use crate::formats::atomic::write_atomically;
use crate::formats::replay;
use crate::render::{
    CpuRenderer, Image, IndexedPalette, Layout, Scene, SceneOptions, Timeline, encode_png,
};
use crate::world::Time;

#[derive(Args, Debug)]
pub struct ExportArgs {
    /// Replay file (.json) written by `oprc run --replay`.
    replay: PathBuf,
    /// Folder for the frames (created if missing); frames are named frame_000120.png (the
    /// time step in the name).
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
    /// A frame every N time steps (default 1; the last step is always included).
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
    /// Frames per second of playback: the GIF's frame rate, and with --speed the step
    /// between frames.
    #[arg(long, value_name = "F", default_value_t = 20.0, value_parser = parse_positive)]
    fps: f64,
    /// Playback speed in time steps per second: a frame every speed/fps steps.
    #[arg(long, value_name = "S", value_parser = parse_positive)]
    speed: Option<f64>,
    /// Draw the policy annotations recorded in the replay (`oprc run --annotations`).
    #[arg(long)]
    annotations: bool,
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
/// GIF frames waiting to be written stay small.
const BATCH: usize = 64;

pub fn run(args: ExportArgs) -> anyhow::Result<i32> {
    let replay = replay::read(&args.replay)?;
    let timeline =
        Timeline::new(&replay).with_context(|| format!("replay {}", args.replay.display()))?;
    let end = timeline.end();
    let to = args.to.unwrap_or(end);
    if to > end {
        bail!(
            "--to {to} is after the replay's end at t = {end}; leave --to out to export up to \
             the end"
        );
    }
    if args.from > to {
        bail!("--from {} is after --to {to}; nothing to export", args.from);
    }
    let every = match (args.every, args.speed) {
        (Some(n), _) => n,
        (None, Some(speed)) => ((speed / args.fps).round() as Time).max(1),
        (None, None) => 1,
    };
    let times = frame_times(args.from, to, every);
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("cannot create folder {}", args.out.display()))?;
    let digits = end.to_string().len().max(6);
    let layout = Layout::new(args.width, args.height);
    let options = SceneOptions {
        annotations: args.annotations,
        ..SceneOptions::default()
    };
    let mut gif = match &args.gif {
        Some(path) => Some(GifWriter::create(path, &layout, args.fps)?),
        None => None,
    };

    if args.renderer == Renderer::Gl {
        return run_gl(&args, timeline, times, digits, layout, every, options);
    }
    let progress = ProgressBar::new(times.len() as u64);
    progress.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} frames, {per_sec}, eta {eta}")
            .expect("the template is valid"),
    );
    for batch in times.chunks(BATCH) {
        let frames = timeline.frames_at(batch);
        let want_gif = gif.is_some();
        let drawn: Vec<anyhow::Result<Option<gif::Frame<'static>>>> = frames
            .par_iter()
            .map_init(CpuRenderer::new, |renderer, frame| {
                let scene = Scene::of(frame, &layout, &options);
                let image = renderer.render(&scene);
                let path = args.out.join(frame_name(frame.time, digits));
                write_atomically(&path, &encode_png(&image))
                    .with_context(|| format!("cannot write frame {}", path.display()))?;
                progress.inc(1);
                Ok(want_gif.then(|| gif_frame(image, args.fps)))
            })
            .collect();
        for result in drawn {
            if let (Some(frame), Some(gif)) = (result?, gif.as_mut()) {
                gif.write(&frame)?;
            }
        }
    }
    progress.finish_and_clear();
    if let Some(gif) = gif {
        gif.finish()?;
    }
    let mut summary = format!(
        "wrote {} frame{} to {} (t = {} to {to}, every {every} steps)\n",
        times.len(),
        if times.len() == 1 { "" } else { "s" },
        args.out.display(),
        args.from
    );
    if let Some(path) = &args.gif {
        summary.push_str(&format!("wrote {}\n", path.display()));
    }
    super::emit(&summary)?;
    Ok(0)
}

/// `--renderer gl`: the same frames drawn by macroquad into a render target and read back.
fn run_gl(
    args: &ExportArgs,
    timeline: Timeline,
    times: Vec<Time>,
    digits: usize,
    layout: Layout,
    every: Time,
    options: SceneOptions,
) -> anyhow::Result<i32> {
    if args.gif.is_some() {
        bail!("--gif needs the CPU renderer; leave out --renderer gl");
    }
    #[cfg(not(feature = "viewer"))]
    {
        let _ = (timeline, times, digits, layout, every, options);
        bail!(
            "this oprc was built without the viewer (cargo feature `viewer`), so --renderer gl is not available; use --renderer cpu"
        )
    }
    #[cfg(feature = "viewer")]
    {
        let count = times.len();
        let from = times.first().copied().unwrap_or(0);
        let to = times.last().copied().unwrap_or(0);
        let scene_times = times.clone();
        let out = args.out.clone();
        crate::viewer::window::render_offscreen(
            layout.width,
            layout.height,
            move |i| {
                let t = *scene_times.get(i)?;
                let frame = timeline.frame_at(t);
                Some(Scene::of(&frame, &layout, &options))
            },
            move |i, image| {
                let path = out.join(frame_name(times[i], digits));
                write_atomically(&path, &encode_png(&image))
                    .with_context(|| format!("cannot write frame {}", path.display()))
            },
        )?;
        super::emit(&format!(
            "wrote {count} frames to {} (t = {from} to {to}, every {every} steps, gl)\n",
            args.out.display()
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
        let dir = match path.parent() {
            Some(p) if !p.as_os_str().is_empty() => p,
            _ => Path::new("."),
        };
        let tmp = tempfile::Builder::new()
            .prefix(".oprc-")
            .suffix(".tmp")
            .tempfile_in(dir)
            .map_err(|e| anyhow::anyhow!("{e}"))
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
        tmp.persist(&self.path)
            .map_err(|e| anyhow::anyhow!("{}", e.error))
            .with_context(context)?;
        Ok(())
    }
}
