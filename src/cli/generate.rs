//! `oprc generate`: write a dataset of environments drawn from a spec, or describe datasets.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, bail};
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use serde::Serialize;

use crate::formats::atomic::write_atomically;
use crate::formats::env_file;
use crate::generate::Generator;
use crate::generate::stats::{DatasetStats, MapStats};
use crate::world::rng::{Stream, seeded_item};

#[derive(Args, Debug)]
pub struct GenerateArgs {
    /// Generator spec (JSON, docs/generator-spec.md; examples in environments/specs/).
    #[arg(long, value_name = "SPEC.json", required_unless_present = "stats")]
    spec: Option<PathBuf>,
    /// Number of environments to write.
    #[arg(long, required_unless_present = "stats",
          value_parser = clap::value_parser!(u64).range(1..=10_000_000))]
    count: Option<u64>,
    /// Seed: the same spec and seed give the same files on every machine, whatever --jobs is.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Folder to write the .env files and manifest.json into (created if needed).
    #[arg(long, value_name = "DIR", required_unless_present = "stats")]
    out: Option<PathBuf>,
    /// Worker threads (default: one per core).
    #[arg(long, short, value_parser = clap::value_parser!(u64).range(1..=1024))]
    jobs: Option<u64>,
    /// Write into a folder that already holds files; an earlier dataset's maps there
    /// (map-N.env) that this one does not have are removed, so the folder holds what
    /// manifest.json lists (other files are left alone).
    #[arg(long)]
    force: bool,
    /// Instead of generating, print statistics of these dataset folders (read recursively).
    #[arg(long, value_name = "DIR", num_args = 1.., conflicts_with_all = ["spec", "count", "out"])]
    stats: Vec<PathBuf>,
}

/// `manifest.json`: how a dataset was made and what each file is.
#[derive(Serialize)]
struct Manifest<'a> {
    format: &'static str,
    version: u32,
    spec: &'a Generator,
    seed: u64,
    count: u64,
    maps: Vec<ManifestEntry>,
}

#[derive(Serialize)]
struct ManifestEntry {
    index: u64,
    file: String,
    /// Branch index taken at each mixture level, outermost first.
    branch: Vec<usize>,
    generator: &'static str,
    cells: usize,
    close_fraction: f64,
}

pub fn run(args: GenerateArgs) -> anyhow::Result<i32> {
    if !args.stats.is_empty() {
        return stats(&args.stats);
    }
    let (Some(spec_path), Some(count), Some(out)) = (&args.spec, args.count, &args.out) else {
        return Err(super::flags::bad_flag(
            "--spec, --count and --out are all needed to generate",
        ));
    };
    let text = std::fs::read_to_string(spec_path)
        .with_context(|| format!("cannot read spec {}", spec_path.display()))?;
    let generator =
        Generator::from_json(&text).with_context(|| format!("spec {}", spec_path.display()))?;
    prepare_folder(out, args.force)?;

    let digits = count.saturating_sub(1).to_string().len().max(4);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(args.jobs.unwrap_or(0) as usize)
        .build()?;
    let bar = ProgressBar::new(count).with_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} maps, {per_sec}, eta {eta}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let clock = Instant::now();
    let entries: anyhow::Result<Vec<ManifestEntry>> = pool.install(|| {
        (0..count)
            .into_par_iter()
            .map(|index| {
                let mut rng = seeded_item(args.seed, Stream::Generator, index);
                let made = generator
                    .generate(&mut rng)
                    .with_context(|| format!("spec {}", spec_path.display()))?;
                let file = format!("map-{index:0digits$}.env");
                write_atomically(&out.join(&file), env_file::write(&made.env).as_bytes())
                    .with_context(|| format!("cannot write {}", out.join(&file).display()))?;
                let stats = MapStats::of(&made.env);
                bar.inc(1);
                Ok(ManifestEntry {
                    index,
                    file,
                    branch: made.branch,
                    generator: made.kind,
                    cells: stats.cells,
                    close_fraction: stats.close_fraction,
                })
            })
            .collect()
    });
    bar.finish_and_clear();
    let entries = entries?;
    if args.force {
        remove_stale_maps(out, &entries)?;
    }
    let manifest = Manifest {
        format: "oprc-dataset",
        version: 1,
        spec: &generator,
        seed: args.seed,
        count,
        maps: entries,
    };
    let mut json = serde_json::to_string_pretty(&manifest)?;
    json.push('\n');
    write_atomically(&out.join("manifest.json"), json.as_bytes())
        .with_context(|| format!("cannot write {}", out.join("manifest.json").display()))?;
    super::say(&format!(
        "wrote {count} environments and manifest.json to {} in {:.2} s",
        out.display(),
        clock.elapsed().as_secs_f64()
    ));
    Ok(0)
}

/// Creates `out`, refusing one that already holds files unless forced: stale maps from an
/// earlier, larger run would otherwise mix into the dataset.
fn prepare_folder(out: &Path, force: bool) -> anyhow::Result<()> {
    if out.exists() {
        if !out.is_dir() {
            bail!("--out {} is a file, not a folder", out.display());
        }
        let occupied = std::fs::read_dir(out)
            .with_context(|| format!("cannot read folder {}", out.display()))?
            .next()
            .is_some();
        if occupied && !force {
            bail!(
                "output folder {} is not empty; choose a new folder or add --force",
                out.display()
            );
        }
    }
    std::fs::create_dir_all(out).with_context(|| format!("cannot create folder {}", out.display()))
}

/// Removes the maps of an earlier dataset in `out` (files named `map-<digits>.env`) that
/// this one does not have, so the folder holds what the manifest lists and no more. Other
/// files are left alone.
fn remove_stale_maps(out: &Path, kept: &[ManifestEntry]) -> anyhow::Result<()> {
    let kept: std::collections::HashSet<&str> = kept.iter().map(|e| e.file.as_str()).collect();
    let entries =
        std::fs::read_dir(out).with_context(|| format!("cannot read folder {}", out.display()))?;
    for entry in entries {
        let entry = entry.with_context(|| format!("cannot read folder {}", out.display()))?;
        let name = entry.file_name();
        let Some(name) = name.to_str() else { continue };
        let numbered = name
            .strip_prefix("map-")
            .and_then(|n| n.strip_suffix(".env"))
            .is_some_and(|n| !n.is_empty() && n.bytes().all(|b| b.is_ascii_digit()));
        if numbered && !kept.contains(name) && entry.path().is_file() {
            std::fs::remove_file(entry.path()).with_context(|| {
                format!("cannot remove the earlier map {}", entry.path().display())
            })?;
        }
    }
    Ok(())
}

/// Every `.env` file under `dir`, sorted.
fn env_files(dir: &Path) -> anyhow::Result<Vec<PathBuf>> {
    let mut files = Vec::new();
    let mut pending = vec![dir.to_path_buf()];
    while let Some(d) = pending.pop() {
        let entries =
            std::fs::read_dir(&d).with_context(|| format!("cannot read folder {}", d.display()))?;
        for entry in entries {
            let path = entry?.path();
            if path.is_dir() {
                pending.push(path);
            } else if path.extension().is_some_and(|e| e == "env") {
                files.push(path);
            }
        }
    }
    files.sort();
    Ok(files)
}

fn stats(dirs: &[PathBuf]) -> anyhow::Result<i32> {
    let mut out = format!(
        "{:<40} {:>6}  {:>18}  {:>15}  {:>15}\n",
        "dataset", "maps", "cells min/med/max", "close mean/med", "agree mean/med"
    );
    for dir in dirs {
        let files = env_files(dir)?;
        let maps: Vec<MapStats> = files
            .par_iter()
            .map(|f| Ok(MapStats::of(&env_file::read(f)?)))
            .collect::<anyhow::Result<_>>()?;
        let Some(s) = DatasetStats::of(&maps) else {
            bail!("{} holds no .env file", dir.display());
        };
        out.push_str(&format!(
            "{:<40} {:>6}  {:>18}  {:>15}  {:>15}\n",
            dir.display(),
            s.maps,
            format!("{}/{}/{}", s.cells.min, s.cells.median, s.cells.max),
            format!(
                "{:.3}/{:.3}",
                s.close_fraction.mean, s.close_fraction.median
            ),
            format!("{:.3}/{:.3}", s.agreement.mean, s.agreement.median),
        ));
    }
    super::emit(&out)?;
    Ok(0)
}
