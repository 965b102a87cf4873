//! Lower bounds and the exact optimum (issue 5): the thesis's optima, the
//! optimal routes replayed through the real engine, bound ≤ optimum ≤ any run, and
//! `oprc bound` on the command line.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::Arc;

use oprc::bound::{ExactError, MAX_EXACT_CELLS, exact_optimum, lower_bound};
use oprc::formats::env_file;
use oprc::planning::ground_path;
use oprc::policy::registry::registry;
use oprc::policy::{PolicyContext, PolicySpec, build};
use oprc::world::{
    DetailReq, Environment, NEIGHBOR_OFFSETS, Patch, Position, Scenario, ScenarioConfig, Time,
};
use proptest::prelude::*;

fn examples() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("environments/oprc_env/examples")
}

fn example(name: &str) -> Environment {
    env_file::read(&examples().join(name)).expect("example parses")
}

/// Coverage time of one drone deployed at `start` under policy `spec`; `None` if it does not
/// complete by the default time limit.
fn coverage_time(env: &Environment, start: Position, spec: &PolicySpec, seed: u64) -> Option<Time> {
    let policy = build(spec, &PolicyContext { drones: 1, seed }).expect("policy builds");
    let config = ScenarioConfig {
        start: Some(start),
        seed,
        ..ScenarioConfig::default()
    };
    let (outcome, _) = Scenario::new(Arc::new(env.clone()), policy, &config)
        .expect("valid scenario")
        .run();
    outcome.completed.then_some(outcome.time)
}

fn script(text: &str) -> PolicySpec {
    let mut spec = PolicySpec::named("script");
    spec.params.insert("script".into(), text.into());
    spec
}

/// The optimum at `start`, checked against the engine: its route, run as a `script` policy,
/// covers the map in exactly the optimal time.
fn checked_optimum(env: &Environment, start: Position) -> Time {
    let best = exact_optimum(env, start).expect("small connected map");
    let replayed = coverage_time(env, start, &script(&best.script()), 0);
    assert_eq!(
        replayed,
        Some(best.time),
        "route {} in the engine",
        best.script()
    );
    best.time
}

fn default_optimum(name: &str) -> Time {
    let env = example(name);
    checked_optimum(&env, env.footprint().default_start())
}

#[test]
fn four_env_optimum_is_24_steps() {
    assert_eq!(default_optimum("4.env"), 24);
}

#[test]
fn thirteen_env_optimum_is_10_steps_by_ascending() {
    assert_eq!(default_optimum("13.env"), 10);
    let env = example("13.env");
    let best = exact_optimum(&env, (0, 0)).unwrap();
    assert_eq!(best.script(), "1:Ascend");
}

#[test]
fn fourteen_env_optimum_is_24_steps() {
    assert_eq!(default_optimum("14.env"), 24);
}

#[test]
fn eleven_env_optimum_is_60_steps() {
    assert_eq!(default_optimum("11.env"), 60);
}

#[test]
fn a_one_cell_map_is_covered_at_deployment() {
    let env = example("5.env");
    let best = exact_optimum(&env, (0, 0)).unwrap();
    assert_eq!((best.time, best.actions.len()), (0, 0));
}

#[test]
fn large_and_disconnected_maps_are_refused() {
    let strip = env_file::parse(&"L".repeat(MAX_EXACT_CELLS + 1)).unwrap();
    assert_eq!(
        exact_optimum(&strip, (0, 0)),
        Err(ExactError::TooManyCells {
            limit: MAX_EXACT_CELLS,
            cells: MAX_EXACT_CELLS + 1
        })
    );
    let apart = env_file::parse("L L").unwrap();
    assert!(matches!(
        exact_optimum(&apart, (0, 0)),
        Err(ExactError::Environment(_))
    ));
}

/// Every example map small enough: bound ≤ optimum, and the optimum ≤ scripted sweeps and
/// random runs.
#[test]
fn bound_is_at_most_the_optimum_on_every_small_example() {
    let mut checked = 0;
    for entry in std::fs::read_dir(examples()).unwrap() {
        let path = entry.unwrap().path();
        let env = env_file::read(&path).unwrap();
        let start = env.footprint().default_start();
        if env.footprint().len() > 20 || env.validate(start).is_err() {
            continue;
        }
        let optimum = checked_optimum(&env, start);
        let bound = lower_bound(&env, start, 1).value();
        assert!(
            bound <= optimum,
            "{}: bound {bound} > optimum {optimum}",
            path.display()
        );
        for seed in 0..3 {
            let random = coverage_time(&env, start, &PolicySpec::named("random"), seed);
            if let Some(t) = random {
                assert!(
                    optimum <= t,
                    "{}: random seed {seed} took {t} < {optimum}",
                    path.display()
                );
            }
        }
        checked += 1;
    }
    assert!(checked >= 12, "only {checked} examples checked");
}

/// The thesis's hand-made routes (section 3.1) lie between the bound and the optimum.
#[test]
fn thesis_routes_lie_between_bound_and_optimum() {
    for (name, route, time) in [
        ("4.env", "1:N 1:N 1:E 1:S 1:S 1:E 1:N 1:N", 80),
        ("4.env", "1:Ascend 1:NE 1:Descend", 34),
        ("11.env", "1:E*6", 60),
    ] {
        let env = example(name);
        let start = env.footprint().default_start();
        assert_eq!(
            coverage_time(&env, start, &script(route), 0),
            Some(time),
            "{name}: {route}"
        );
        assert!(lower_bound(&env, start, 1).value() <= time);
        assert!(exact_optimum(&env, start).unwrap().time <= time);
    }
}

/// A Low tour of every cell in footprint order, joined by shortest ground paths: a scripted
/// run that always completes.
fn low_tour(env: &Environment, start: Position) -> PolicySpec {
    let mut at = start;
    let mut tokens = Vec::new();
    for &cell in env.footprint().positions() {
        for action in ground_path(env.footprint(), at, cell).expect("connected") {
            tokens.push(format!("1:{action}"));
        }
        at = cell;
    }
    script(&tokens.join(" "))
}

/// On a map of Far cells one drone's first Ascend sees 8 cells; with no Close cell to land
/// on, no phase pays for more Ascends, so High moves cover the rest, at 14/5 steps a cell in
/// open ground (a diagonal move reveals 5), more by the borders.
#[test]
fn far_only_maps_are_bounded_by_one_ascend_and_high_moves() {
    let far24 = env_file::parse(&"LLLL\n".repeat(6)).unwrap();
    let bound = lower_bound(&far24, (0, 0), 1);
    // 23 Far cells unseen: 8 by the Ascend (10 steps), 15 by High moves at 14/5: 10 + 42.
    assert_eq!((bound.distance, bound.work), (58, 52));
    assert_eq!(checked_optimum(&far24, (0, 0)), 74);
    let far100 = env_file::parse(&"LLLLLLLLLL\n".repeat(10)).unwrap();
    let bound = lower_bound(&far100, (0, 0), 1);
    // 10 + the 91 cheapest prices (256 steps); the old count of Ascends gave 238.
    assert_eq!(bound.work, 266);
    let toured = coverage_time(&far100, (0, 0), &low_tour(&far100, (0, 0)), 0).unwrap();
    assert!(bound.value() <= toured);
    let high_first = coverage_time(&far100, (0, 0), &PolicySpec::named("hsfp"), 0).unwrap();
    assert!(bound.value() <= high_first);
    // Two drones: their first Ascends from the start would see the same 8 cells, but after one
    // Low move the second drone's sees 7 more; shared, between 130 and 132 steps each, and
    // the next sum of 10s and 14s is 132 = 9 · 10 + 3 · 14.
    assert_eq!(lower_bound(&far100, (0, 0), 2).work, 132);
}

/// A connected map grown cell by cell: each new cell is a neighbour of an earlier one.
fn arb_map() -> impl Strategy<Value = (Environment, Position)> {
    (
        any::<bool>(),
        prop::collection::vec(
            (any::<prop::sample::Index>(), 0..8usize, any::<bool>()),
            0..12,
        ),
        any::<prop::sample::Index>(),
    )
        .prop_map(|(first_close, growth, start)| {
            let detail = |close: bool| {
                Patch(if close {
                    DetailReq::Close
                } else {
                    DetailReq::Far
                })
            };
            let mut cells: Vec<(Position, Patch)> = vec![((0, 0), detail(first_close))];
            for (from, offset, close) in growth {
                let (x, y) = from.get(&cells).0;
                let (dx, dy) = NEIGHBOR_OFFSETS[offset];
                let p = (x + dx, y + dy);
                if cells.iter().all(|(q, _)| *q != p) {
                    cells.push((p, detail(close)));
                }
            }
            let start = start.get(&cells).0;
            (Environment::from_patches(cells).unwrap(), start)
        })
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 200,
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    /// bound(k drones) ≤ bound(1 drone) ≤ optimum = its route in the engine ≤ random runs.
    #[test]
    fn bound_optimum_and_runs_are_ordered((env, start) in arb_map()) {
        let optimum = checked_optimum(&env, start);
        let bound = lower_bound(&env, start, 1);
        prop_assert!(bound.value() <= optimum, "bound {bound:?} > optimum {optimum}");
        prop_assert!(lower_bound(&env, start, 3).value() <= bound.value());
        for seed in 0..4 {
            if let Some(t) = coverage_time(&env, start, &PolicySpec::named("random"), seed) {
                prop_assert!(optimum <= t, "random seed {seed}: {t} < optimum {optimum}");
            }
        }
        let toured = coverage_time(&env, start, &low_tour(&env, start), 0);
        prop_assert!(toured.is_some_and(|t| optimum <= t), "Low tour {toured:?} < {optimum}");
    }
}

/// A connected map of at most 16 cells with holes and ragged borders: the 8-connected
/// component of a random cell in a random grid of up to 6×6 (each slot in bounds with
/// probability 0.8), cut to its first 16 cells in breadth-first order (which keeps it
/// connected); each cell Close with a random probability; a random start.
fn arb_ragged_map() -> impl Strategy<Value = (Environment, Position)> {
    (1..=6i32, 2..=6i32, 0.0..=1.0f64)
        .prop_flat_map(|(width, height, close_probability)| {
            let n = (width * height) as usize;
            (
                Just(width),
                prop::collection::vec(prop::bool::weighted(0.8), n),
                prop::collection::vec(prop::bool::weighted(close_probability), n),
                0..n,
                any::<prop::sample::Index>(),
            )
        })
        .prop_map(|(width, in_bounds, close, seed, start)| {
            let height = in_bounds.len() as i32 / width;
            let index = |(x, y): Position| (y * width + x) as usize;
            let first = (seed as i32 % width, seed as i32 / width);
            let inside = |p: Position| {
                (0..width).contains(&p.0)
                    && (0..height).contains(&p.1)
                    && (in_bounds[index(p)] || p == first)
            };
            let mut cells = vec![first];
            let mut next = 0;
            while next < cells.len() && cells.len() < 16 {
                let (x, y) = cells[next];
                next += 1;
                for (dx, dy) in NEIGHBOR_OFFSETS {
                    let p = (x + dx, y + dy);
                    if cells.len() < 16 && inside(p) && !cells.contains(&p) {
                        cells.push(p);
                    }
                }
            }
            let start = *start.get(&cells);
            let patches = cells.iter().map(|&p| {
                let detail = if close[index(p)] {
                    DetailReq::Close
                } else {
                    DetailReq::Far
                };
                (p, Patch(detail))
            });
            (Environment::from_patches(patches).unwrap(), start)
        })
}

/// Coverage time of `drones` drones under `spec` from `start`, with `dropout`.
fn team_time(
    env: &Environment,
    start: Position,
    spec: &PolicySpec,
    drones: u32,
    dropout: f64,
) -> Option<Time> {
    let policy = build(spec, &PolicyContext { drones, seed: 1 }).expect("policy builds");
    let config = ScenarioConfig {
        start: Some(start),
        drones,
        dropout,
        seed: 1,
        ..ScenarioConfig::default()
    };
    let (outcome, _) = Scenario::new(Arc::new(env.clone()), policy, &config)
        .expect("valid scenario")
        .run();
    outcome.completed.then_some(outcome.time)
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 256,
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    /// On ragged maps with holes: the bound for one drone is at most the exact optimum, and
    /// the bound for N = 1..4 drones is at most what every registered policy achieves with N
    /// drones, with and without failures; more drones never raise the bound.
    #[test]
    fn bound_is_below_the_optimum_and_every_policy_on_ragged_maps(
        (env, start) in arb_ragged_map()
    ) {
        let optimum = exact_optimum(&env, start).expect("small connected map").time;
        let one = lower_bound(&env, start, 1);
        prop_assert!(one.value() <= optimum, "bound {one:?} > optimum {optimum}");
        let mut previous = one.value();
        for drones in 1..=4 {
            let bound = lower_bound(&env, start, drones).value();
            prop_assert!(bound <= previous, "{drones} drones: bound {bound} > {previous}");
            previous = bound;
            for entry in registry().iter().filter(|e| e.name != "script") {
                for dropout in [0.0, 0.05] {
                    let spec = PolicySpec::named(entry.name);
                    if let Some(t) = team_time(&env, start, &spec, drones, dropout) {
                        prop_assert!(
                            bound <= t,
                            "{} with {drones} drones, dropout {dropout}: {t} < bound {bound}",
                            entry.name
                        );
                    }
                }
            }
        }
    }
}

fn oprc(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_oprc"))
        .args(args)
        .output()
        .expect("oprc runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn example_arg(name: &str) -> String {
    examples().join(name).display().to_string()
}

#[test]
fn cli_prints_the_bound_and_the_exact_route() {
    let four = example_arg("4.env");
    let (code, stdout, stderr) = oprc(&["bound", &four, "--exact"]);
    assert_eq!((code, stderr.as_str()), (0, ""));
    assert_eq!(
        stdout,
        format!(
            "{four}: lower bound 24 steps for 1 drone from (0, 0) (distance 24, work 20); 9 cells\n  \
             exact optimum 24 steps: NE Ascend\n"
        )
    );
    let (code, stdout, _) = oprc(&["bound", &four, "--drones", "3", "--start", "1,1", "--json"]);
    assert_eq!(code, 0);
    let value: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(
        value,
        serde_json::json!({"env": four, "drones": 3, "start": [1, 1], "cells": 9,
            "lower_bound": {"distance": 10, "work": 10, "value": 10}, "exact": null})
    );
    let (_, stdout, _) = oprc(&["bound", &example_arg("14.env"), "--exact", "--json"]);
    let value: serde_json::Value = serde_json::from_str(&stdout).unwrap();
    assert_eq!(value["exact"]["time"], 24);
    assert_eq!(value["exact"]["actions"].as_array().unwrap().len(), 2);
}

#[test]
fn cli_refuses_bad_input_with_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let apart = dir.path().join("apart.env");
    std::fs::write(&apart, "L L\n").unwrap();
    let apart = apart.display().to_string();
    let big = example_arg("10.env");
    let four = example_arg("4.env");
    let cases: [(&[&str], i32, &str); 6] = [
        (&["bound", &apart], 1, "not connected"),
        (&["bound", &big, "--exact"], 1, "--exact handles maps up to"),
        (&["bound", &four, "--drones", "0"], 2, "--drones"),
        (&["bound", &four, "--start", "one,two"], 2, "expected X,Y"),
        (&["bound", &four, "--start", "7,7"], 2, "out of bounds"),
        (
            &["bound", &four, "--exact", "--drones", "2"],
            2,
            "--exact is for one drone",
        ),
    ];
    for (args, expected_code, needle) in cases {
        let (code, stdout, stderr) = oprc(args);
        assert_eq!(code, expected_code, "{args:?}: {stderr}");
        assert_eq!(stdout, "", "{args:?}");
        assert_eq!(stderr.lines().count(), 1, "{args:?}: {stderr}");
        assert!(stderr.contains(needle), "{args:?}: {stderr}");
    }
    let (_, _, stderr) = oprc(&["bound", &big, "--exact"]);
    assert_eq!(
        stderr,
        format!("oprc: --exact handles maps up to {MAX_EXACT_CELLS} cells; this one has 2304\n")
    );
}

/// The maps of `datasets/oprc_env`: every example and generated map, and every twentieth
/// nominal map (all 100 would take minutes in a debug build).
fn dataset_maps() -> Vec<PathBuf> {
    let root = examples().join("..");
    let mut maps = Vec::new();
    for (folder, every) in [("examples", 1), ("generated", 1), ("nominal", 20)] {
        let mut names: Vec<PathBuf> = std::fs::read_dir(root.join(folder))
            .expect("dataset folder")
            .map(|e| e.expect("dataset entry").path())
            .filter(|p| p.extension().is_some_and(|x| x == "env"))
            .collect();
        names.sort();
        maps.extend(names.into_iter().step_by(every));
    }
    maps
}

/// Issue 5: the bound is at most every coverage time any registered policy achieves on the
/// datasets, with 1, 3 and 8 drones, and with 3 drones under dropout. `random` runs only on the
/// small maps: on the others it rarely completes, and an incomplete run has no time to check.
#[test]
fn every_policy_on_the_datasets_takes_at_least_the_bound() {
    use rayon::prelude::*;
    let mut runs = Vec::new();
    for path in dataset_maps() {
        let env = env_file::read(&path).expect("dataset map parses");
        for entry in registry().iter().filter(|e| e.name != "script") {
            if entry.name == "random" && env.footprint().positions().len() > 300 {
                continue;
            }
            for (drones, dropout) in [(1, 0.0), (3, 0.0), (3, 0.0005), (8, 0.0)] {
                runs.push((path.clone(), env.clone(), entry.name, drones, dropout));
            }
        }
    }
    let checked: usize = runs
        .par_iter()
        .map(|(path, env, name, drones, dropout)| {
            let start = env.footprint().default_start();
            let policy = build(
                &PolicySpec::named(name),
                &PolicyContext {
                    drones: *drones,
                    seed: 1,
                },
            )
            .expect("policy builds");
            let config = ScenarioConfig {
                drones: *drones,
                dropout: *dropout,
                seed: 1,
                ..ScenarioConfig::default()
            };
            // Disconnected maps are refused; nothing to check there.
            let Ok(scenario) = Scenario::new(Arc::new(env.clone()), policy, &config) else {
                return 0;
            };
            let (outcome, _) = scenario.run();
            if !outcome.completed {
                return 0;
            }
            let bound = lower_bound(env, start, *drones).value();
            assert!(
                bound <= outcome.time,
                "{} × {name} × {drones} drones × dropout {dropout}: {} < bound {bound}",
                path.display(),
                outcome.time
            );
            1
        })
        .sum();
    // 1690 completed runs today; the floor guards against a dataset folder going missing
    // and the test checking next to nothing.
    assert!(checked > 1500, "only {checked} runs checked");
}
