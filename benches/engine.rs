//! Benchmark of the engine alone (issue 2): re-simulating recorded replays of the 100
//! `nominal` maps (99 usable: `testMixed6.env` is disconnected) with 3 drones under `random`
//! with a time limit of 20000.
//!
//! Target: the engine costs under 1 µs per decision and under 1 ms per 50×50 scenario,
//! excluding the policy's own work.
//!
//! Run with `cargo bench --bench engine` (add `-- NAME` to run one benchmark). The maps are
//! read from `environments/oprc_env/nominal` relative to the crate root; when that folder
//! is absent the benchmark says so and measures nothing.
//!
//! Benchmarks (group `engine`), each over all usable maps unless its name says otherwise:
//!
//! - `resimulate_event_driven`: `Replay::resimulate(Stepping::EventDriven)`, what `oprc verify`
//!   does per replay after reading the JSON: parse the `.env` text, validate it, clone the
//!   history, run the engine with `HistoryPlayback`.
//! - `engine_event_driven`: the engine proper: a pre-parsed environment and a pre-cloned
//!   history; only `Scenario::new(..).run()` is timed, per scenario (`iter_custom`), so the
//!   clone before and the drop of the outcome after are not.
//! - `clone_histories`: cloning every replay's history into a `HistoryPlayback` (and dropping
//!   it), and `drop_outcomes`: dropping every outcome: with `parse_environments`, what
//!   `resimulate_event_driven` does besides `engine_event_driven`.
//! - `parse_environments`: `env_file::parse` of every replay's environment text.
//! - `scenario_new`: `Scenario::new` alone (validation by BFS, world set-up), with an empty
//!   playback: the fixed per-scenario cost inside `engine_event_driven`.
//! - `full_run_random`: building the `random` policy and running the scenario with it (the
//!   environment pre-parsed; timed like `engine_event_driven`): engine plus the policy's own
//!   work. `full_run_random − engine_event_driven` is the policy's share (less the playback's).
//! - `resimulate_event_driven_5` / `resimulate_every_step_5`: the first five maps, re-simulated
//!   event-driven and step by step, for the ratio.
//!
//! `OPRC_BENCH_CLOCK=cpu cargo bench --bench engine` measures the same benchmarks in thread CPU
//! time (group `engine_cpu`) instead of wall time: use it when other work shares the machine.
//!
//! Set-up (not timed) prints the totals (scenarios, decisions, simulated time steps) and, at
//! the end, a table of derived figures from criterion's median estimates.

use std::fs;
use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::OnceLock;
use std::time::{Duration, Instant, SystemTime};

use criterion::measurement::{Measurement, ValueFormatter, WallTime};
use criterion::{Criterion, Throughput};
use oprc::formats::env_file;
use oprc::formats::replay::Replay;
use oprc::policy::{self, HistoryPlayback, PolicyContext, PolicySpec};
use oprc::world::{Environment, Outcome, Scenario, ScenarioConfig, Stepping};

const DRONES: u32 = 3;
const TIME_LIMIT: oprc::world::Time = 20_000;
const GROUP: &str = "engine";
/// The same benchmarks measured in thread CPU time.
const GROUP_CPU: &str = "engine_cpu";
/// Maps used for the step-by-step ratio.
const FEW: usize = 5;

/// One usable map with its recorded run.
struct Case {
    name: String,
    env: Arc<Environment>,
    /// The configuration as a re-simulation builds it from the replay.
    replay_config: ScenarioConfig,
    /// The configuration of the original run.
    run_config: ScenarioConfig,
    replay: Replay,
    outcome: Outcome,
}

#[derive(Clone, Copy, Default)]
struct Totals {
    scenarios: usize,
    decisions: u64,
    steps: u64,
    history_entries: usize,
    /// Steps the event-driven engine visits (calls of `Scenario::advance`).
    visited: u64,
    completed: usize,
    cells: usize,
}

impl Totals {
    fn of(cases: &[Case]) -> Totals {
        Totals {
            scenarios: cases.len(),
            decisions: cases.iter().map(|c| c.outcome.decisions).sum(),
            steps: cases.iter().map(|c| c.outcome.time).sum(),
            history_entries: cases.iter().map(|c| c.outcome.history.len()).sum(),
            visited: cases.iter().map(visited_steps).sum(),
            completed: cases.iter().filter(|c| c.outcome.completed).count(),
            cells: cases.iter().map(|c| c.env.footprint().len()).sum(),
        }
    }
}

/// How many steps the event-driven engine visits when re-simulating `case`.
fn visited_steps(case: &Case) -> u64 {
    let pb = HistoryPlayback::new(case.replay.history.clone());
    let mut s = Scenario::new(Arc::clone(&case.env), pb, &case.replay_config).unwrap();
    let mut visited = 0;
    while !s.is_over() {
        s.advance();
        visited += 1;
    }
    visited
}

fn dataset_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("environments/oprc_env/nominal")
}

fn run_config() -> ScenarioConfig {
    ScenarioConfig {
        drones: DRONES,
        time_limit: TIME_LIMIT,
        ..Default::default()
    }
}

fn random_policy() -> Box<dyn policy::PersistentPolicy> {
    policy::build(&PolicySpec::named("random"), &PolicyContext::new(DRONES, 0))
        .expect("the random policy builds")
}

/// Runs `random` on every map and records the replays. Maps the engine refuses are reported
/// and skipped.
fn load_cases(dir: &Path) -> Vec<Case> {
    let mut paths: Vec<PathBuf> = fs::read_dir(dir)
        .expect("readable dataset folder")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "env"))
        .collect();
    paths.sort();
    let config = run_config();
    let mut cases = Vec::new();
    for path in paths {
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        let env = match env_file::read(&path) {
            Ok(env) => Arc::new(env),
            Err(e) => {
                eprintln!("engine bench: skipping {name}: {e}");
                continue;
            }
        };
        let scenario = match Scenario::new(Arc::clone(&env), random_policy(), &config) {
            Ok(s) => s,
            Err(e) => {
                eprintln!("engine bench: skipping {name}: {e}");
                continue;
            }
        };
        let (outcome, _) = scenario.run();
        let replay = Replay::record(&env, &config, PolicySpec::named("random"), &outcome);
        let replay_config = ScenarioConfig {
            drones: replay.drones,
            start: Some(replay.start),
            seed: replay.seed,
            dropout: 0.0,
            scheduled_failures: replay.failures.clone(),
            time_limit: replay.time_limit,
            stepping: Stepping::EventDriven,
        };
        cases.push(Case {
            name,
            env,
            replay_config,
            run_config: config.clone(),
            replay,
            outcome,
        });
    }
    cases
}

/// The benchmarks measure what they claim only if re-simulation reproduces the runs.
fn check_cases(cases: &[Case]) {
    for (i, case) in cases.iter().enumerate() {
        let steppings: &[Stepping] = if i < FEW {
            &[Stepping::EventDriven, Stepping::EveryStep]
        } else {
            &[Stepping::EventDriven]
        };
        for &stepping in steppings {
            let sim = case
                .replay
                .resimulate(stepping)
                .expect("replay re-simulates");
            assert_eq!(sim.outcome, case.outcome, "{} ({stepping:?})", case.name);
            assert_eq!(sim.unplayed, 0, "{}", case.name);
        }
        assert!(case.replay.verify().unwrap().is_empty(), "{}", case.name);
    }
}

fn resimulate_all(cases: &[Case], stepping: Stepping) {
    for case in cases {
        black_box(case.replay.resimulate(stepping).unwrap());
    }
}

fn main() {
    let dir = dataset_dir();
    if !dir.is_dir() {
        println!(
            "engine bench: dataset folder {} not found; nothing to measure \
             (it should hold the 100 nominal .env maps)",
            dir.display()
        );
        return;
    }
    let started = SystemTime::now();
    let cases = load_cases(&dir);
    if cases.is_empty() {
        println!("engine bench: no usable maps in {}", dir.display());
        return;
    }
    check_cases(&cases);
    let all = Totals::of(&cases);
    let few = Totals::of(&cases[..FEW.min(cases.len())]);
    print_totals("all usable maps", &all);
    print_totals(
        &format!("first {} maps (step-by-step ratio)", few.scenarios),
        &few,
    );

    let cpu = std::env::var("OPRC_BENCH_CLOCK").is_ok_and(|v| v == "cpu");
    let group = if cpu {
        println!("engine bench: measuring thread CPU time (OPRC_BENCH_CLOCK=cpu)");
        let mut c = configure(Criterion::default().with_measurement(ThreadCpuTime));
        run_benches(&mut c, GROUP_CPU, thread_cpu_now, &cases, &all, &few);
        c.final_summary();
        GROUP_CPU
    } else {
        let mut c = configure(Criterion::default());
        run_benches(&mut c, GROUP, wall_now, &cases, &all, &few);
        c.final_summary();
        GROUP
    };
    print_derived(group, started, &all, &few);
}

/// Modest measurement times: the machine is small and shared.
fn configure<M: Measurement>(c: Criterion<M>) -> Criterion<M> {
    c.sample_size(10)
        .warm_up_time(Duration::from_secs(2))
        .measurement_time(Duration::from_secs(8))
        .configure_from_args()
}

/// Every benchmark, measured with `M`; `now` reads the same clock for `iter_custom`.
fn run_benches<M: Measurement<Value = Duration>>(
    c: &mut Criterion<M>,
    group: &str,
    now: fn() -> Duration,
    cases: &[Case],
    all: &Totals,
    few: &Totals,
) {
    let mut g = c.benchmark_group(group);
    g.throughput(Throughput::Elements(all.decisions));

    g.bench_function("resimulate_event_driven", |b| {
        b.iter(|| resimulate_all(cases, Stepping::EventDriven))
    });

    // Per scenario, only `Scenario::new(..).run()` is timed: the history is cloned before and
    // the outcome dropped after the clock. Scenarios run one after the other as in
    // `resimulate_event_driven`, so the allocator sees the same pattern (`iter_batched` would
    // hold every input and output of a batch in memory at once, tens of MB, and measure page
    // faults).
    g.bench_function("engine_event_driven", |b| {
        b.iter_custom(|iters| {
            let mut timed = Duration::ZERO;
            for _ in 0..iters {
                for case in cases {
                    let pb = HistoryPlayback::new(case.replay.history.clone());
                    let start = now();
                    let out = Scenario::new(Arc::clone(&case.env), pb, &case.replay_config)
                        .unwrap()
                        .run();
                    timed += now() - start;
                    drop(black_box(out));
                }
            }
            timed
        })
    });

    // What `resimulate` adds besides parsing: cloning each history into a playback (and
    // dropping that playback at the end) ...
    g.bench_function("clone_histories", |b| {
        b.iter(|| {
            for case in cases {
                black_box(HistoryPlayback::new(
                    black_box(&case.replay.history).clone(),
                ));
            }
        })
    });

    // ... and dropping the outcome (its history) it returns; only the drop is timed.
    g.bench_function("drop_outcomes", |b| {
        b.iter_custom(|iters| {
            let mut timed = Duration::ZERO;
            for _ in 0..iters {
                for case in cases {
                    let out = black_box(case.outcome.clone());
                    let start = now();
                    drop(out);
                    timed += now() - start;
                }
            }
            timed
        })
    });

    g.bench_function("parse_environments", |b| {
        b.iter(|| {
            for case in cases {
                black_box(env_file::parse(black_box(&case.replay.environment)).unwrap());
            }
        })
    });

    g.bench_function("scenario_new", |b| {
        b.iter(|| {
            for case in cases {
                let pb = HistoryPlayback::new(Vec::new());
                black_box(Scenario::new(Arc::clone(&case.env), pb, &case.replay_config).unwrap());
            }
        })
    });

    // Timed like `engine_event_driven` (outcome dropped after the clock), with the policy
    // built inside the clock.
    g.bench_function("full_run_random", |b| {
        b.iter_custom(|iters| {
            let mut timed = Duration::ZERO;
            for _ in 0..iters {
                for case in cases {
                    let start = now();
                    let out =
                        Scenario::new(Arc::clone(&case.env), random_policy(), &case.run_config)
                            .unwrap()
                            .run();
                    timed += now() - start;
                    drop(black_box(out));
                }
            }
            timed
        })
    });

    let few_cases = &cases[..few.scenarios];
    g.throughput(Throughput::Elements(few.decisions));
    g.bench_function(format!("resimulate_event_driven_{FEW}"), |b| {
        b.iter(|| resimulate_all(few_cases, Stepping::EventDriven))
    });
    g.bench_function(format!("resimulate_every_step_{FEW}"), |b| {
        b.iter(|| resimulate_all(few_cases, Stepping::EveryStep))
    });
    g.finish();
}

/// Wall-clock time since the first call, for `iter_custom` under `WallTime`.
fn wall_now() -> Duration {
    static EPOCH: OnceLock<Instant> = OnceLock::new();
    EPOCH.get_or_init(Instant::now).elapsed()
}

/// CPU time of the calling thread: unlike wall time, it does not count the time other
/// processes hold the core, so it stays meaningful on a loaded machine (caches and memory
/// bandwidth are still shared). Falls back to wall time where unavailable.
fn thread_cpu_now() -> Duration {
    #[cfg(target_os = "linux")]
    {
        #[repr(C)]
        struct Timespec {
            tv_sec: i64,
            tv_nsec: i64,
        }
        unsafe extern "C" {
            fn clock_gettime(clock: i32, tp: *mut Timespec) -> i32;
        }
        const CLOCK_THREAD_CPUTIME_ID: i32 = 3;
        let mut ts = Timespec {
            tv_sec: 0,
            tv_nsec: 0,
        };
        // SAFETY: `ts` is a valid, writable timespec (64-bit Linux layout).
        if unsafe { clock_gettime(CLOCK_THREAD_CPUTIME_ID, &mut ts) } == 0 {
            return Duration::new(ts.tv_sec as u64, ts.tv_nsec as u32);
        }
    }
    wall_now()
}

/// Criterion measurement of [`thread_cpu_now`] (`OPRC_BENCH_CLOCK=cpu`).
struct ThreadCpuTime;

impl Measurement for ThreadCpuTime {
    type Intermediate = Duration;
    type Value = Duration;
    fn start(&self) -> Duration {
        thread_cpu_now()
    }
    fn end(&self, start: Duration) -> Duration {
        thread_cpu_now() - start
    }
    fn add(&self, a: &Duration, b: &Duration) -> Duration {
        *a + *b
    }
    fn zero(&self) -> Duration {
        Duration::ZERO
    }
    fn to_f64(&self, value: &Duration) -> f64 {
        value.as_nanos() as f64
    }
    fn formatter(&self) -> &dyn ValueFormatter {
        static WALL: WallTime = WallTime;
        WALL.formatter()
    }
}

fn print_totals(what: &str, t: &Totals) {
    println!(
        "engine bench totals, {what}: {} scenarios ({} completed), {} decisions, \
         {} simulated time steps ({} visited event-driven), {} history entries, {} cells \
         ({DRONES} drones, random, time limit {TIME_LIMIT})",
        t.scenarios, t.completed, t.decisions, t.steps, t.visited, t.history_entries, t.cells
    );
}

/// Where criterion writes its estimates (its own rule, without calling `cargo metadata`).
fn criterion_dir() -> PathBuf {
    if let Some(home) = std::env::var_os("CRITERION_HOME") {
        return PathBuf::from(home);
    }
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("target"));
    target.join("criterion")
}

/// Criterion's median estimate in ns for a benchmark measured by this run.
fn median_ns(group: &str, bench: &str, since: SystemTime) -> Option<f64> {
    let path = criterion_dir()
        .join(group)
        .join(bench)
        .join("new/estimates.json");
    let modified = fs::metadata(&path).ok()?.modified().ok()?;
    if modified < since {
        return None; // left over from an earlier run
    }
    let json: serde_json::Value = serde_json::from_str(&fs::read_to_string(&path).ok()?).ok()?;
    json["median"]["point_estimate"].as_f64()
}

fn print_derived(group: &str, since: SystemTime, all: &Totals, few: &Totals) {
    let few_ed = format!("resimulate_event_driven_{FEW}");
    let few_es = format!("resimulate_every_step_{FEW}");
    let rows: [(&str, &Totals); 9] = [
        ("resimulate_event_driven", all),
        ("engine_event_driven", all),
        ("clone_histories", all),
        ("drop_outcomes", all),
        ("parse_environments", all),
        ("scenario_new", all),
        ("full_run_random", all),
        (&few_ed, few),
        (&few_es, few),
    ];
    println!();
    println!("engine bench: derived from criterion medians (group {group})");
    println!(
        "{:<28} {:>12} {:>14} {:>10} {:>14} {:>14}",
        "benchmark", "median ms", "µs/scenario", "ns/dec", "decisions/s", "steps/s"
    );
    for (bench, t) in rows {
        let Some(ns) = median_ns(group, bench, since) else {
            println!("{bench:<28} (not measured in this run)");
            continue;
        };
        let s = ns / 1e9;
        println!(
            "{:<28} {:>12.3} {:>14.1} {:>10.1} {:>14.3e} {:>14.3e}",
            bench,
            ns / 1e6,
            ns / 1e3 / t.scenarios as f64,
            ns / t.decisions as f64,
            t.decisions as f64 / s,
            t.steps as f64 / s
        );
    }
    if let (Some(ed), Some(es)) = (
        median_ns(group, &few_ed, since),
        median_ns(group, &few_es, since),
    ) {
        println!(
            "step-by-step / event-driven on the first {} maps: {:.1}×",
            few.scenarios,
            es / ed
        );
    }
    if let (Some(full), Some(engine)) = (
        median_ns(group, "full_run_random", since),
        median_ns(group, "engine_event_driven", since),
    ) {
        println!(
            "policy share of full_run_random (full − engine): {:.1} ms ({:.0}%)",
            (full - engine) / 1e6,
            100.0 * (full - engine) / full
        );
    }
}
