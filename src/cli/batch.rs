//! `oprc batch`: a policy over many environments, one JSON result line per scenario
//! (docs/result-line.md, docs/cli.md).
//!
//! Lines are appended, one whole line at a time, as scenarios end, so they come in
//! completion order and an interrupted batch keeps every line it finished; `--out` is locked
//! by the batch writing it (`formats::results_file`). `--resume` skips the scenarios the
//! output already holds; `oprc summarize` and `sort` do not care about the order. Scenarios
//! are made as workers are ready for them (`batch::Plan`), so a batch of any size starts at
//! once in the same memory.

use std::path::{Component, Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Instant;

use anyhow::Context;
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;

use super::flags::bad_flag;
use super::run::{parse_param_arg, parse_probability};
use crate::batch::{
    self, BatchEnv, DEFAULT_STALL_LIMIT, Done, Evaluation, Matcher, Plan, Seeds, Settings, Shard,
};
use crate::formats::atomic::write_atomically;
use crate::formats::result_line::{self, ResultLine};
use crate::formats::results_file::ResultsFile;
use crate::formats::{env_file, replay};
use crate::policy::PolicySpec;
use crate::world::{DEFAULT_TIME_LIMIT, MAX_TIME_LIMIT, Time};

#[derive(Args, Debug)]
pub struct BatchArgs {
    /// Environment files (.env) and folders, read recursively for .env files in name order.
    #[arg(required = true, value_name = "PATH")]
    paths: Vec<PathBuf>,
    /// Policy name (see `oprc policies`).
    #[arg(long, short)]
    policy: String,
    /// Seconds an external policy (`cmd:PROGRAM ARGS…`) has to answer one decision
    /// (default 5).
    #[arg(long, value_name = "SECONDS", allow_negative_numbers = true,
          value_parser = super::flags::parse_seconds)]
    policy_timeout: Option<f64>,
    /// A policy parameter; the value is JSON when it parses as JSON, else a string.
    #[arg(long = "param", value_name = "KEY=VALUE", value_parser = parse_param_arg)]
    params: Vec<(String, serde_json::Value)>,
    /// Number of drones.
    #[arg(long, short, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=100_000))]
    drones: u32,
    /// A seed (repeatable: every environment runs once per seed). Default 0.
    #[arg(long = "seed", value_name = "S")]
    seed: Vec<u64>,
    /// A range of seeds, A..B meaning A to B - 1 (e.g. 0..8; any range of u64 seeds: they
    /// are drawn as they are due, never listed); combines with --seed.
    #[arg(long, value_name = "A..B", value_parser = parse_seed_range)]
    seeds: Option<std::ops::Range<u64>>,
    /// Probability per time step that one drone fails (never the last one).
    #[arg(long, default_value_t = 0.0, value_name = "P", value_parser = parse_probability)]
    dropout: f64,
    /// Stop an incomplete scenario at this time.
    #[arg(long, default_value_t = DEFAULT_TIME_LIMIT, value_name = "T",
          value_parser = clap::value_parser!(u64).range(1..=MAX_TIME_LIMIT))]
    time_limit: Time,
    /// Stop a scenario as failed when no new cell is covered for this many time steps
    /// (0: never).
    #[arg(long, default_value_t = DEFAULT_STALL_LIMIT, value_name = "T")]
    stall_limit: Time,
    /// Run the environments in order as one sequence per seed, each scenario's policy being
    /// the cleanup of the one before (thesis section 2.3); seeds then run in parallel.
    #[arg(long)]
    persistent: bool,
    /// Start the policy from this learned state (a file written by --save-policy-state);
    /// with --persistent.
    #[arg(long, value_name = "IN.json", requires = "persistent")]
    policy_state: Option<PathBuf>,
    /// Write what the policy learned by the end of the sequence to this file (versioned
    /// JSON); with --persistent and one seed.
    #[arg(long, value_name = "OUT.json", requires = "persistent")]
    save_policy_state: Option<PathBuf>,
    /// Write the learning curve to this CSV file: per seed and scenario, coverage time /
    /// lower bound and its moving average; with --persistent.
    #[arg(long, value_name = "FILE.csv", requires = "persistent")]
    curve: Option<PathBuf>,
    /// Draw the learning curve as SVG; with --persistent.
    #[arg(long, value_name = "FILE.svg", requires = "persistent")]
    curve_plot: Option<PathBuf>,
    /// Append the result lines to this file (JSON Lines) instead of printing them. The batch
    /// holds a lock on it: a second batch on the same file is refused.
    #[arg(long, value_name = "FILE.jsonl")]
    out: Option<PathBuf>,
    /// Write one replay per scenario into this folder (named after the environment's path,
    /// policy, drones and seed).
    #[arg(long, value_name = "DIR")]
    replays: Option<PathBuf>,
    /// Scenarios run at once (default: one per core).
    #[arg(long, short, value_name = "J", value_parser = clap::value_parser!(u32).range(1..=1024))]
    jobs: Option<u32>,
    /// Run only shard I of N (I from 1): the scenarios numbered I-1, I-1+N, … of the sorted
    /// list (in persistent mode: the seeds), e.g. --shard $SLURM_ARRAY_TASK_ID/8.
    #[arg(long, value_name = "I/N")]
    shard: Option<Shard>,
    /// Skip the scenarios whose results --out already holds (same environment, policy,
    /// parameters, drones, seed and dropout).
    #[arg(long, requires = "out")]
    resume: bool,
}

fn parse_seed_range(text: &str) -> Result<std::ops::Range<u64>, String> {
    text.split_once("..")
        .and_then(|(a, b)| Some(a.trim().parse().ok()?..b.trim().parse().ok()?))
        .filter(|r| r.start < r.end)
        .ok_or_else(|| {
            format!(
                "expected A..B with A < B <= {}, e.g. 0..8 (seeds 0 to 7)",
                u64::MAX
            )
        })
}

/// Where result lines go: one writer, one whole line at a time.
enum Sink {
    File(ResultsFile),
    Stdout,
}

/// The shared state of a running batch.
struct Progress {
    sink: Mutex<Sink>,
    bar: ProgressBar,
    /// Set when writing failed (or stdout closed): the remaining scenarios are not run.
    stop: AtomicBool,
    error: Mutex<Option<anyhow::Error>>,
    failed: AtomicUsize,
    written: AtomicUsize,
    replays: Option<PathBuf>,
}

impl Progress {
    /// Writes a finished scenario's replay and line.
    fn record(&self, mut evaluation: Evaluation) {
        if self.stop.load(Ordering::Relaxed) {
            return;
        }
        if let Err(e) = self.try_record(&mut evaluation) {
            self.stop.store(true, Ordering::Relaxed);
            let broken_pipe = e
                .downcast_ref::<std::io::Error>()
                .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe);
            if !broken_pipe {
                self.error
                    .lock()
                    .unwrap_or_else(|p| p.into_inner())
                    .get_or_insert(e);
            }
        }
        self.bar.inc(1);
    }

    fn try_record(&self, evaluation: &mut Evaluation) -> anyhow::Result<()> {
        let line = &mut evaluation.line;
        if let (Some(dir), Some(recorded)) = (&self.replays, &evaluation.replay) {
            let path = dir.join(replay_file_name(line));
            replay::write(&path, recorded)
                .with_context(|| format!("cannot write replay {}", path.display()))?;
            line.replay = Some(path.display().to_string());
        }
        if line.error.is_some() {
            self.failed.fetch_add(1, Ordering::Relaxed);
        }
        let mut sink = self.sink.lock().unwrap_or_else(|p| p.into_inner());
        match &mut *sink {
            Sink::File(file) => file.append(line).context("cannot append a result line")?,
            Sink::Stdout => result_line::append(&mut std::io::stdout().lock(), line)?,
        }
        self.written.fetch_add(1, Ordering::Relaxed);
        Ok(())
    }
}

/// A replay's file name: the environment's path with its folders joined by `__` (`..`
/// becomes `up`), so maps of the same name in different folders do not collide, then the
/// policy, drones and seed.
fn replay_file_name(line: &ResultLine) -> String {
    let path = Path::new(&line.env);
    let mut parts: Vec<String> = path
        .with_extension("")
        .components()
        .filter_map(|c| match c {
            Component::Normal(s) => Some(s.to_string_lossy().into_owned()),
            Component::ParentDir => Some("up".to_string()),
            _ => None,
        })
        .collect();
    if parts.is_empty() {
        parts.push("env".to_string());
    }
    let safe = |s: &str| -> String {
        s.chars()
            .map(|c| {
                if c.is_alphanumeric() || "-_.".contains(c) {
                    c
                } else {
                    '_'
                }
            })
            .collect()
    };
    format!(
        "{}.{}.d{}.s{}.json",
        safe(&parts.join("__")),
        safe(&line.policy),
        line.drones,
        line.seed
    )
}

/// The learning curve as CSV: one row per scenario of each persistent sequence.
fn curve_csv(rows: &[(u64, usize, ResultLine)]) -> String {
    let mut csv =
        String::from("seed,scenario,env,completed,time,lower_bound,ratio,moving_average\n");
    let quoted = |s: &str| format!("\"{}\"", s.replace('"', "\"\""));
    let number = |x: Option<f64>| x.map_or(String::new(), |x| x.to_string());
    for (seed, index, line) in rows {
        csv.push_str(&format!(
            "{seed},{index},{},{},{},{},{},{}\n",
            quoted(&line.env),
            line.completed,
            line.time,
            line.lower_bound.map_or(String::new(), |b| b.to_string()),
            number(line.ratio),
            number(line.moving_average),
        ));
    }
    csv
}

fn load(path: &Path) -> BatchEnv {
    BatchEnv {
        name: path.display().to_string(),
        env: env_file::read(path)
            .map(Arc::new)
            .map_err(|e| e.to_string()),
    }
}

pub fn run(args: BatchArgs) -> anyhow::Result<i32> {
    let paths = env_file::find(&args.paths)?;
    let names: Vec<String> = paths.iter().map(|p| p.display().to_string()).collect();
    let seeds = Seeds::new(&args.seed, args.seeds.clone())
        .map_err(|e| bad_flag(format!("--seed and --seeds give {e}")))?;
    let shard = args.shard.unwrap_or(Shard::ALL);
    let plan = Plan::new(paths.len(), seeds, shard, args.persistent).map_err(bad_flag)?;
    let first_seed = plan.seeds().get(0).unwrap_or_default();

    let mut spec = PolicySpec::named(&args.policy);
    spec.params.extend(args.params.iter().cloned());
    super::run::external_timeout(&mut spec, args.policy_timeout)?;
    super::flags::check_policy(&spec)?;
    let settings = Settings {
        policy: spec,
        drones: args.drones,
        dropout: args.dropout,
        time_limit: args.time_limit,
        stall_limit: (args.stall_limit > 0).then_some(args.stall_limit),
        record: args.replays.is_some(),
    };
    if args.save_policy_state.is_some() && plan.seeds().len() > 1 {
        return Err(bad_flag(format!(
            "--save-policy-state keeps one learned state: give one seed, not {}",
            plan.seeds().len()
        )));
    }
    // A policy that cannot be built fails every scenario alike: say so once, up front.
    let mut probe = settings
        .build_policy(first_seed)
        .map_err(super::flags::policy_error)?;
    let initial_state = match &args.policy_state {
        Some(path) => Some(super::run::restore_policy_state(
            path,
            probe.as_mut(),
            &settings.policy.name,
        )?),
        None => None,
    };
    drop(probe);

    let mut results = match &args.out {
        Some(out) => Some(ResultsFile::open(out)?),
        None => None,
    };
    // What the output already holds, as positions in this shard's order; lines of other
    // batches are passed over.
    let mut done = Done::default();
    if let (Some(file), true) = (&mut results, args.resume) {
        let matcher = Matcher::new(&names, &settings);
        file.for_each_line(|line| {
            if let Some(p) = matcher
                .scenario(&line)
                .and_then(|(env, seed)| plan.position(env, seed))
            {
                done.insert(p);
            }
        })?;
    }

    if let Some(dir) = &args.replays {
        std::fs::create_dir_all(dir)
            .with_context(|| format!("cannot create the replay folder {}", dir.display()))?;
    }
    let sink = match results {
        Some(file) => Sink::File(file),
        None => Sink::Stdout,
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(args.jobs.unwrap_or(0) as usize)
        .build()?;
    batch::install_quiet_hook();
    let skipped = done.len();
    let progress = Progress {
        sink: Mutex::new(sink),
        bar: ProgressBar::new(plan.scenarios() - skipped).with_style(
            ProgressStyle::with_template("{bar:40} {pos}/{len} scenarios, {per_sec}, eta {eta}")
                .unwrap_or_else(|_| ProgressStyle::default_bar()),
        ),
        stop: AtomicBool::new(false),
        error: Mutex::new(None),
        failed: AtomicUsize::new(0),
        written: AtomicUsize::new(0),
        replays: args.replays.clone(),
    };
    let running = || !progress.stop.load(Ordering::Relaxed);

    let clock = Instant::now();
    let curve_rows: Mutex<Vec<(u64, usize, ResultLine)>> = Mutex::new(Vec::new());
    let learned: Mutex<Option<serde_json::Value>> = Mutex::new(None);
    // Units are produced as the workers are ready for them, so memory does not grow with
    // the number of scenarios.
    if args.persistent {
        // One sequence per seed; a sequence already complete in the output is skipped, a
        // partial one runs again from its start (the policy must learn again) but writes
        // only the lines that are missing.
        let envs: Vec<BatchEnv> = paths.iter().map(|p| load(p)).collect();
        let todo = (0..plan.units())
            .take_while(|_| running())
            .filter(|&m| !done.contains_all(plan.sequence_positions(m)));
        pool.install(|| {
            todo.par_bridge().for_each(|m| {
                let seed = plan.sequence(m);
                let initial = initial_state.as_ref().and_then(|state| {
                    let mut policy = settings.build_policy(seed).ok()?;
                    policy.restore(state).ok()?;
                    Some(policy)
                });
                let first = plan.sequence_positions(m).start;
                let mut index = 0;
                let last =
                    batch::evaluate_sequence(&envs, seed, &settings, initial, |evaluation| {
                        let held = done.contains(first + index as u64);
                        index += 1;
                        curve_rows.lock().unwrap_or_else(|p| p.into_inner()).push((
                            seed,
                            index,
                            evaluation.line.clone(),
                        ));
                        if !held {
                            progress.record(evaluation);
                        }
                    });
                if let Some(state) = last.and_then(|p| p.state()) {
                    *learned.lock().unwrap_or_else(|p| p.into_inner()) = Some(state);
                }
            })
        });
    } else {
        let todo = (0..plan.units())
            .take_while(|_| running())
            .filter(|&m| !done.contains(m));
        pool.install(|| {
            todo.par_bridge().for_each(|m| {
                if running() {
                    let (env, seed) = plan.scenario(m);
                    progress.record(batch::evaluate(&load(&paths[env]), seed, &settings));
                }
            })
        });
    }
    progress.bar.finish_and_clear();
    if let Some(e) = progress
        .error
        .lock()
        .unwrap_or_else(|p| p.into_inner())
        .take()
    {
        return Err(e);
    }
    let mut rows = curve_rows.into_inner().unwrap_or_else(|p| p.into_inner());
    rows.sort_by_key(|(seed, index, _)| (*seed, *index));
    if let Some(path) = &args.curve {
        write_atomically(path, curve_csv(&rows).as_bytes())
            .with_context(|| format!("cannot write the learning curve {}", path.display()))?;
    }
    if let Some(path) = &args.curve_plot {
        let svg = batch::plot::learning_curve(&rows).map_err(|e| anyhow::anyhow!("{e}"))?;
        write_atomically(path, svg.as_bytes())
            .with_context(|| format!("cannot write the learning curve plot {}", path.display()))?;
    }
    if let Some(path) = &args.save_policy_state {
        let state = learned.into_inner().unwrap_or_else(|p| p.into_inner());
        super::run::save_policy_state(path, state, &settings.policy.name)?;
    }
    let written = progress.written.load(Ordering::Relaxed);
    let failed = progress.failed.load(Ordering::Relaxed);
    if !progress.stop.load(Ordering::Relaxed) {
        let mut summary = format!("oprc: batch: {written} scenarios run ({failed} failed)");
        if skipped > 0 {
            summary.push_str(&format!(", {skipped} already in the output"));
        }
        summary.push_str(&format!(" in {:.2} s", clock.elapsed().as_secs_f64()));
        if let Some(out) = &args.out {
            summary.push_str(&format!(", results in {}", out.display()));
        }
        super::say(&summary);
    }
    Ok(0)
}
