//! Issue 14's check of `online` on every map family, ignored because it runs six policies
//! over 317 maps (the suite's and the nominal ones) with 3 and 8 drones, which takes long in
//! release mode while `online`'s planning grows faster than the map; the map-family section of
//! `docs/results.md` reports the same scenarios. Run it in release mode and read what it
//! prints:
//!
//!     cargo test --release --test it families:: -- --ignored --nocapture
//!
//! `OPRC_FAMILIES=warehouse,nominal` limits it to some families (the suite's folder names,
//! and `nominal`). Every result line is also written to `families-lines.jsonl` in the
//! test's scratch folder (printed at the end), for looking into a map without a rerun.
//!
//! With 3 and 8 drones, no dropout, it asserts issue 14's targets: on every map `online`
//! takes at most 1.05 × the best of the baselines; on every family its mean is the lowest;
//! its nominal 3-drone mean is at most 3545.7 (the figure when the suite was made).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use oprc::batch::{BatchEnv, DEFAULT_STALL_LIMIT, Settings, evaluate};
use oprc::formats::env_file;
use oprc::formats::result_line::ResultLine;
use oprc::policy::PolicySpec;
use oprc::world::Time;
use rayon::prelude::*;

const BASELINES: [&str; 5] = ["lsp", "hsfp", "stc", "mstc", "mfc"];
const DRONES: [u32; 2] = [3, 8];
/// How much longer than the best baseline `online` may take on a map.
const SLACK: f64 = 1.05;
/// `online`'s mean over the nominal maps with 3 drones when the suite was made.
const NOMINAL_MEAN_3: f64 = 3545.7;
/// Lsp with 3 drones takes about 400 000 steps on the largest suite maps.
const TIME_LIMIT: Time = 5_000_000;

/// A map of the check: its family and how batches name it.
struct Map {
    family: String,
    env: BatchEnv,
}

fn env_files(dir: &Path) -> Vec<PathBuf> {
    let mut files = Vec::new();
    let mut pending = vec![dir.to_path_buf()];
    while let Some(d) = pending.pop() {
        for entry in std::fs::read_dir(&d).unwrap_or_else(|e| panic!("{}: {e}", d.display())) {
            let path = entry.unwrap().path();
            if path.is_dir() {
                pending.push(path);
            } else if path.extension().is_some_and(|e| e == "env") {
                files.push(path);
            }
        }
    }
    files.sort();
    files
}

/// The suite's families and the nominal maps, valid maps only (one nominal map is not).
fn maps() -> Vec<Map> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("environments");
    let mut families: Vec<(String, PathBuf)> = std::fs::read_dir(root.join("suite"))
        .unwrap()
        .map(|e| {
            let path = e.unwrap().path();
            (
                path.file_name().unwrap().to_string_lossy().into_owned(),
                path,
            )
        })
        .collect();
    families.sort();
    families.push(("nominal".into(), root.join("oprc_env/nominal")));
    let only = std::env::var("OPRC_FAMILIES").ok();
    let wanted = |f: &str| only.as_ref().is_none_or(|o| o.split(',').any(|w| w == f));
    let mut maps = Vec::new();
    for (family, dir) in families.into_iter().filter(|(f, _)| wanted(f)) {
        for path in env_files(&dir) {
            let env = env_file::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            if env.validate(env.footprint().default_start()).is_err() {
                continue;
            }
            let name = path.strip_prefix(&root).unwrap().display().to_string();
            maps.push(Map {
                family: family.clone(),
                env: BatchEnv {
                    name,
                    env: Ok(Arc::new(env)),
                },
            });
        }
    }
    assert!(!maps.is_empty(), "no maps (OPRC_FAMILIES = {only:?})");
    maps
}

/// Every (map, policy, drones) scenario, largest maps first so the pool ends together.
fn run_all(maps: &[Map]) -> Vec<ResultLine> {
    let policies: Vec<&str> = std::iter::once("online").chain(BASELINES).collect();
    let mut jobs: Vec<(usize, &str, u32)> = (0..maps.len())
        .flat_map(|m| {
            let policies = &policies;
            DRONES
                .iter()
                .flat_map(move |&n| policies.iter().map(move |&p| (m, p, n)))
        })
        .collect();
    let cells = |m: usize| maps[m].env.env.as_ref().map_or(0, |e| e.footprint().len());
    jobs.sort_by_key(|&(m, _, _)| std::cmp::Reverse(cells(m)));
    let done = AtomicUsize::new(0);
    let clock = Instant::now();
    jobs.par_iter()
        .map(|&(m, policy, drones)| {
            let settings = Settings {
                policy: PolicySpec::named(policy),
                drones,
                dropout: 0.0,
                time_limit: TIME_LIMIT,
                stall_limit: Some(DEFAULT_STALL_LIMIT),
                record: false,
            };
            let line = evaluate(&maps[m].env, 0, &settings).line;
            let finished = done.fetch_add(1, Ordering::Relaxed) + 1;
            if finished.is_multiple_of(100) || finished == jobs.len() {
                eprintln!(
                    "{finished}/{} scenarios after {:.0} s",
                    jobs.len(),
                    clock.elapsed().as_secs_f64()
                );
            }
            line
        })
        .collect()
}

/// `online` on one map with the best baseline there.
struct Comparison<'a> {
    family: &'a str,
    map: &'a str,
    cells: usize,
    online: Option<Time>,
    best: Option<(&'a str, Time)>,
}

impl Comparison<'_> {
    /// online / best baseline; infinite when online did not complete.
    fn ratio(&self) -> f64 {
        match (self.online, self.best) {
            (Some(o), Some((_, b))) => o as f64 / b as f64,
            (None, Some(_)) => f64::INFINITY,
            _ => 1.0,
        }
    }
}

fn completed_time(line: &ResultLine) -> Option<Time> {
    line.completed.then_some(line.time)
}

#[test]
#[ignore = "minutes to hours in release mode; run with --ignored --nocapture"]
fn online_is_never_behind_a_baseline() {
    let maps = maps();
    let clock = Instant::now();
    let lines = run_all(&maps);
    let elapsed = clock.elapsed().as_secs_f64();
    let family_of: BTreeMap<&str, &str> = maps
        .iter()
        .map(|m| (m.env.name.as_str(), m.family.as_str()))
        .collect();
    let mut by: BTreeMap<(&str, u32, &str), &ResultLine> = BTreeMap::new();
    for line in &lines {
        by.insert((line.env.as_str(), line.drones, line.policy.as_str()), line);
    }
    let mut failures = Vec::new();
    for &drones in &DRONES {
        let comparisons: Vec<Comparison> = maps
            .iter()
            .map(|m| {
                let name = m.env.name.as_str();
                let time = |p: &str| completed_time(by[&(name, drones, p)]);
                let best = BASELINES
                    .iter()
                    .filter_map(|&p| time(p).map(|t| (p, t)))
                    .min_by_key(|&(_, t)| t);
                Comparison {
                    family: family_of[name],
                    map: name,
                    cells: by[&(name, drones, "online")].cells,
                    online: time("online"),
                    best,
                }
            })
            .collect();
        print_comparisons(drones, &comparisons);
        for c in comparisons.iter().filter(|c| c.ratio() > SLACK) {
            failures.push(format!(
                "{drones} drones, {}: online {:?} vs {} ({:.3}×)",
                c.map,
                c.online,
                c.best.map_or("-", |b| b.0),
                c.ratio()
            ));
        }
        let means = family_means(&maps, &by, drones);
        print_family_means(drones, &means);
        for (family, row) in &means {
            let online = row["online"].0;
            if let Some((p, (m, _))) = row
                .iter()
                .filter(|(p, _)| **p != "online")
                .min_by(|a, b| a.1.0.total_cmp(&b.1.0))
                && *m < online
            {
                failures.push(format!(
                    "{drones} drones, family {family}: online's mean {online:.1} is above {p}'s {m:.1}"
                ));
            }
            if *family == "nominal" && drones == 3 && online > NOMINAL_MEAN_3 + 0.05 {
                failures.push(format!(
                    "nominal 3-drone mean {online:.1} is above {NOMINAL_MEAN_3}"
                ));
            }
        }
    }
    let out = Path::new(env!("CARGO_TARGET_TMPDIR")).join("families-lines.jsonl");
    let text: String = lines
        .iter()
        .map(|l| serde_json::to_string(l).unwrap() + "\n")
        .collect();
    std::fs::write(&out, text).unwrap();
    println!(
        "\n{} scenarios in {elapsed:.0} s; every line in {}",
        lines.len(),
        out.display()
    );
    assert!(
        failures.is_empty(),
        "{} targets missed:\n{}",
        failures.len(),
        failures.join("\n")
    );
}

/// Per family, each policy's mean time over the maps every policy completed, and on how many.
fn family_means<'a>(
    maps: &'a [Map],
    by: &BTreeMap<(&str, u32, &str), &ResultLine>,
    drones: u32,
) -> BTreeMap<&'a str, BTreeMap<&'static str, (f64, usize)>> {
    let policies: Vec<&'static str> = std::iter::once("online").chain(BASELINES).collect();
    let mut sums: BTreeMap<&str, BTreeMap<&'static str, (f64, usize)>> = BTreeMap::new();
    for m in maps {
        let name = m.env.name.as_str();
        let times: Option<Vec<Time>> = policies
            .iter()
            .map(|&p| completed_time(by[&(name, drones, p)]))
            .collect();
        let Some(times) = times else {
            continue;
        };
        let row = sums.entry(m.family.as_str()).or_default();
        for (&p, t) in policies.iter().zip(times) {
            let e = row.entry(p).or_insert((0.0, 0));
            e.0 += t as f64;
            e.1 += 1;
        }
    }
    for row in sums.values_mut() {
        for (sum, n) in row.values_mut() {
            *sum /= *n as f64;
        }
    }
    sums
}

fn print_comparisons(drones: u32, comparisons: &[Comparison]) {
    let mut sorted: Vec<&Comparison> = comparisons.iter().collect();
    sorted.sort_by(|a, b| b.ratio().total_cmp(&a.ratio()));
    let behind = sorted.iter().filter(|c| c.ratio() > SLACK).count();
    println!(
        "\n## {drones} drones: online / best baseline, worst maps first ({behind} of {} over {SLACK})\n",
        sorted.len()
    );
    println!("| map | family | cells | online | best baseline | ratio |");
    println!("|---|---|---:|---:|---|---:|");
    for c in sorted.iter().take(25) {
        let online = c.online.map_or("incomplete".into(), |t| t.to_string());
        let best = c.best.map_or("none".into(), |(p, t)| format!("{p} {t}"));
        println!(
            "| {} | {} | {} | {online} | {best} | {:.3} |",
            c.map,
            c.family,
            c.cells,
            c.ratio()
        );
    }
    let mut per_family: BTreeMap<&str, (f64, usize, f64)> = BTreeMap::new();
    for c in comparisons {
        let e = per_family.entry(c.family).or_insert((0.0, 0, 0.0));
        e.0 += c.ratio();
        e.1 += 1;
        e.2 = e.2.max(c.ratio());
    }
    println!("\n| family | maps | mean ratio | worst ratio |");
    println!("|---|---:|---:|---:|");
    for (family, (sum, n, worst)) in per_family {
        println!("| {family} | {n} | {:.3} | {worst:.3} |", sum / n as f64);
    }
}

fn print_family_means(drones: u32, means: &BTreeMap<&str, BTreeMap<&'static str, (f64, usize)>>) {
    let policies: Vec<&str> = std::iter::once("online").chain(BASELINES).collect();
    println!("\n## {drones} drones: mean time per family (maps every policy completed)\n");
    println!("| family | maps | {} |", policies.join(" | "));
    println!("|---|---:|{}", "---:|".repeat(policies.len()));
    for (family, row) in means {
        let best = row.values().map(|v| v.0).fold(f64::INFINITY, f64::min);
        let cells: Vec<String> = policies
            .iter()
            .map(|p| {
                let mean = row[p].0;
                if mean == best {
                    format!("**{mean:.1}**")
                } else {
                    format!("{mean:.1}")
                }
            })
            .collect();
        println!("| {family} | {} | {} |", row["online"].1, cells.join(" | "));
    }
}
