//! The thesis's two simple policies, `lsp` (Low Sweep, section 3.1.2) and `hsfp` (High Sweep
//! First, section 3.1.1): their figures on the thesis's maps, the same results whether the
//! engine skips quiet steps or not, completion with many drones and with failures, and more
//! drones finishing sooner.
//!
//! The full table over the 99 valid nominal maps is an ignored test (run it in release):
//! `cargo test --release --test it sweep_policies:: -- --ignored --nocapture`.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

use oprc::bound::lower_bound;
use oprc::formats::env_file;
use oprc::planning::{
    balanced_split, boustrophedon, improve_open_tour, nearest_neighbour_tour, octile,
};
use oprc::policy::{PolicyContext, PolicyError, PolicySpec, build};
use oprc::world::{
    Action, Drone, Environment, Failure, Outcome, Scenario, ScenarioConfig, Stepping, Time,
};

const POLICIES: [&str; 2] = ["lsp", "hsfp"];

fn datasets() -> PathBuf {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("environments/oprc_env");
    assert!(
        root.is_dir(),
        "these tests need the shared datasets at {}",
        root.display()
    );
    root
}

fn map(name: &str) -> Arc<Environment> {
    let path = datasets().join(name);
    Arc::new(env_file::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display())))
}

fn spec(name: &str, params: &[(&str, serde_json::Value)]) -> PolicySpec {
    let mut spec = PolicySpec::named(name);
    for (k, v) in params {
        spec.params.insert(k.to_string(), v.clone());
    }
    spec
}

fn run_with(env: &Arc<Environment>, policy: &PolicySpec, config: &ScenarioConfig) -> Outcome {
    let ctx = PolicyContext {
        drones: config.drones,
        seed: config.seed,
    };
    let policy = build(policy, &ctx).expect("the policy builds");
    let (outcome, _) = Scenario::new(env.clone(), policy, config)
        .expect("a valid scenario")
        .run();
    outcome
}

fn run(env: &Arc<Environment>, policy: &str, drones: u32, dropout: f64) -> Outcome {
    let config = ScenarioConfig {
        drones,
        dropout,
        ..ScenarioConfig::default()
    };
    run_with(env, &PolicySpec::named(policy), &config)
}

/// Drone 1's commands in order, as short names.
fn commands(outcome: &Outcome) -> Vec<String> {
    outcome
        .history
        .iter()
        .flat_map(|h| &h.commands)
        .filter(|(d, _)| *d == Drone(1))
        .map(|(_, a)| a.to_string())
        .collect()
}

fn words(text: &str) -> Vec<String> {
    text.split_whitespace().map(str::to_string).collect()
}

// ---- The thesis's figures, one drone, default start ----

#[test]
fn four_env_low_sweep_takes_80_steps_north_north_east_south_south_east_north_north() {
    let outcome = run(&map("examples/4.env"), "lsp", 1, 0.0);
    assert!(outcome.completed);
    assert_eq!(outcome.time, 80);
    assert_eq!(commands(&outcome), words("N N E S S E N N"));
    assert_eq!(outcome.rejected, 0);
}

#[test]
fn eleven_env_low_sweep_takes_60_steps_six_moves_east() {
    let outcome = run(&map("examples/11.env"), "lsp", 1, 0.0);
    assert!(outcome.completed);
    assert_eq!(outcome.time, 60);
    assert_eq!(commands(&outcome), words("E E E E E E"));
}

#[test]
fn four_env_high_sweep_first_takes_34_steps_ascend_northeast_descend() {
    let outcome = run(&map("examples/4.env"), "hsfp", 1, 0.0);
    assert!(outcome.completed);
    assert_eq!(outcome.time, 34);
    assert_eq!(commands(&outcome), words("Ascend NE Descend"));
}

/// "It ascends and flies most of the way across …, descend[s], move[s] to the right, then
/// sweep[s] almost all the way back": the start cell was covered at deployment, so the sweep
/// back stops one cell short of it.
#[test]
fn eleven_env_high_sweep_first_takes_130_steps_east_five_times_then_back() {
    let outcome = run(&map("examples/11.env"), "hsfp", 1, 0.0);
    assert!(outcome.completed);
    assert_eq!(outcome.time, 130);
    assert_eq!(
        commands(&outcome),
        words("Ascend E E E E E Descend E W W W W W")
    );
}

#[test]
fn the_named_thesis_maps_give_the_same_figures() {
    let named = |name: &str| {
        let path = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("environments")
            .join(name);
        Arc::new(env_file::read(&path).unwrap())
    };
    let fig31 = named("thesis-fig3-1-3x3.env");
    let fig35 = named("thesis-fig3-5-1x7-strip.env");
    assert_eq!(run(&fig31, "lsp", 1, 0.0).time, 80);
    assert_eq!(run(&fig31, "hsfp", 1, 0.0).time, 34);
    assert_eq!(run(&fig35, "lsp", 1, 0.0).time, 60);
    assert_eq!(run(&fig35, "hsfp", 1, 0.0).time, 130);
}

// ---- Engine modes ----

/// Skipping quiet steps changes nothing: same coverage time, history, failures and counts.
#[test]
fn event_driven_and_every_step_runs_are_identical() {
    let cases = [
        ("examples/8.env", 3, 0.002, 1),
        ("examples/high20low80complex.env", 3, 0.0005, 0),
        ("nominal/testMixed2.env", 3, 0.0005, 4),
        ("nominal/testMixed50.env", 8, 0.001, 2),
    ];
    for policy in POLICIES {
        for (name, drones, dropout, seed) in cases {
            let env = map(name);
            let outcome = |stepping| {
                let config = ScenarioConfig {
                    drones,
                    dropout,
                    seed,
                    scheduled_failures: vec![Failure {
                        t: 37,
                        drone: Drone(2),
                    }],
                    stepping,
                    ..ScenarioConfig::default()
                };
                run_with(&env, &PolicySpec::named(policy), &config)
            };
            let skipping = outcome(Stepping::EventDriven);
            let stepping = outcome(Stepping::EveryStep);
            assert!(skipping.completed, "{policy} on {name}");
            assert!(
                !skipping.failures.is_empty(),
                "{policy} on {name} had failures"
            );
            assert_eq!(skipping, stepping, "{policy} on {name}");
        }
    }
}

// ---- Completion ----

fn valid_examples() -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(datasets().join("examples"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".env"))
        .map(|n| format!("examples/{n}"))
        .collect();
    names.sort();
    names
}

/// A spread of the nominal maps (all but testMixed6, which is not connected).
const NOMINAL_SAMPLE: [&str; 5] = [
    "nominal/testMixed1.env",
    "nominal/testMixed12.env",
    "nominal/testMixed37.env",
    "nominal/testMixed78.env",
    "nominal/testMixed100.env",
];

#[test]
fn both_policies_complete_every_example_and_sampled_nominal_map_with_1_3_and_8_drones_within_the_bound()
 {
    let mut names = valid_examples();
    names.extend(NOMINAL_SAMPLE.iter().map(|s| s.to_string()));
    for name in &names {
        let env = map(name);
        for policy in POLICIES {
            for drones in [1, 3, 8] {
                for dropout in [0.0, 0.0005] {
                    let outcome = run(&env, policy, drones, dropout);
                    let case = format!("{policy} on {name}, {drones} drones, dropout {dropout}");
                    assert!(outcome.completed, "{case} did not complete");
                    assert_eq!(outcome.rejected, 0, "{case} had rejected commands");
                    let bound = lower_bound(&env, env.footprint().default_start(), drones);
                    assert!(outcome.time >= bound.value(), "{case} beat the lower bound");
                }
            }
        }
    }
}

/// Failed drones' work is taken over: with drones failing early and late, in the middle of
/// their sweeps, the survivors still cover everything, without a rejected command.
#[test]
fn the_survivors_take_over_the_work_of_failed_drones() {
    let env = map("nominal/testMixed1.env");
    for policy in POLICIES {
        let config = ScenarioConfig {
            drones: 3,
            scheduled_failures: vec![
                Failure {
                    t: 1,
                    drone: Drone(3),
                },
                Failure {
                    t: 900,
                    drone: Drone(1),
                },
            ],
            ..ScenarioConfig::default()
        };
        let outcome = run_with(&env, &PolicySpec::named(policy), &config);
        assert!(outcome.completed, "{policy}");
        assert_eq!(outcome.failures.len(), 2, "{policy}");
        assert_eq!(outcome.rejected, 0, "{policy}");
        // One drone left with most of the work is slower than three, and about as fast as one
        // drone alone: within 5 % (its plan was made for three, so it flew to the middle
        // first).
        let alone = run(&env, policy, 1, 0.0).time;
        let three = run(&env, policy, 3, 0.0).time;
        assert!(
            three < outcome.time && 20 * outcome.time <= 21 * alone,
            "{policy}: {three} < {} <= 1.05 × {alone}",
            outcome.time
        );
    }
}

/// Every drone but one failing at once leaves the last one all the work.
#[test]
fn a_single_survivor_finishes_alone() {
    let env = map("examples/8.env");
    for policy in POLICIES {
        let config = ScenarioConfig {
            drones: 8,
            scheduled_failures: (2..=8)
                .map(|d| Failure {
                    t: 50,
                    drone: Drone(d),
                })
                .collect(),
            ..ScenarioConfig::default()
        };
        let outcome = run_with(&env, &PolicySpec::named(policy), &config);
        assert!(outcome.completed, "{policy}");
        assert_eq!(outcome.failures.len(), 7, "{policy}");
        assert_eq!(outcome.rejected, 0, "{policy}");
    }
}

// ---- Many drones ----

/// On a ~50×50 nominal map more drones finish sooner: at least 2.2 times sooner with 3 than
/// with 1, and at least 1.8 times sooner with 8 than with 3.
#[test]
fn more_drones_finish_a_nominal_map_sooner() {
    for name in ["nominal/testMixed1.env", "nominal/testMixed50.env"] {
        let env = map(name);
        for policy in POLICIES {
            let [one, three, eight] = [1, 3, 8].map(|k| {
                let outcome = run(&env, policy, k, 0.0);
                assert!(outcome.completed);
                outcome.time
            });
            assert!(
                22 * three <= 10 * one && 9 * eight <= 5 * three,
                "{policy} on {name}: {one}, {three}, {eight}"
            );
        }
    }
}

/// Turning work stealing off still covers everything, and on a map where the drones' pieces
/// come out uneven it is no faster.
#[test]
fn stealing_can_be_turned_off() {
    let env = map("nominal/testMixed37.env");
    for policy in POLICIES {
        let config = ScenarioConfig {
            drones: 3,
            ..ScenarioConfig::default()
        };
        let off = run_with(&env, &spec(policy, &[("steal", false.into())]), &config);
        let on = run_with(&env, &PolicySpec::named(policy), &config);
        assert!(off.completed && on.completed, "{policy}");
        assert!(on.time <= off.time, "{policy}: {} > {}", on.time, off.time);
    }
}

// ---- Parameters and persistence ----

#[test]
fn parameters_are_checked() {
    let ctx = PolicyContext { drones: 1, seed: 0 };
    assert!(build(&spec("hsfp", &[("close_percent", 20.into())]), &ctx).is_ok());
    assert!(matches!(
        build(&spec("hsfp", &[("close_percent", 150.into())]), &ctx),
        Err(PolicyError::BadParam { .. })
    ));
    assert!(matches!(
        build(&spec("lsp", &[("steal", "maybe".into())]), &ctx),
        Err(PolicyError::BadParam { .. })
    ));
    assert!(matches!(
        build(&spec("lsp", &[("lanes", 3.into())]), &ctx),
        Err(PolicyError::UnknownParam { .. })
    ));
}

/// A policy carried into the next scenario (`cleanup`) plans afresh for that map.
#[test]
fn a_persistent_run_plans_each_map_afresh() {
    let first = map("examples/8.env");
    let second = map("examples/4.env");
    let config = ScenarioConfig::default();
    for policy in POLICIES {
        let built = build(
            &PolicySpec::named(policy),
            &PolicyContext { drones: 1, seed: 0 },
        )
        .unwrap();
        let (_, mut carried) = Scenario::new(first.clone(), built, &config).unwrap().run();
        let world = oprc::world::WorldState::new(second.clone(), (0, 0), 1);
        carried.cleanup(&world.view(0));
        let (outcome, _) = Scenario::new(second.clone(), carried, &config)
            .unwrap()
            .run();
        assert_eq!(outcome.time, if policy == "lsp" { 80 } else { 34 });
    }
}

// ---- The planning pieces the policies are built from ----

#[test]
fn the_sweep_orders_visit_every_cell_once() {
    for name in ["examples/high80low20complex.env", "nominal/testMixed1.env"] {
        let env = map(name);
        let footprint = env.footprint();
        for width in [1, 3] {
            let mut order = boustrophedon(footprint, footprint.default_start(), width);
            if width == 1 {
                assert_eq!(order[0], footprint.default_start(), "{name}");
            }
            order.sort_unstable();
            assert_eq!(order, footprint.positions(), "{name}, bands {width} wide");
        }
    }
}

#[test]
fn a_balanced_split_covers_everything_in_order_and_evens_out_the_work() {
    let n = 1000;
    for pieces in [1, 3, 8] {
        let ranges = balanced_split(n, pieces, |a| a as u64 / 10, |a, b| 10 * (b - a) as u64);
        assert!(ranges.len() <= pieces);
        assert_eq!(ranges[0].start, 0);
        assert_eq!(ranges.last().unwrap().end, n);
        assert!(ranges.windows(2).all(|w| w[0].end == w[1].start));
        let cost: Vec<u64> = ranges
            .iter()
            .map(|r| r.start as u64 / 10 + 10 * r.len() as u64)
            .collect();
        let (lo, hi) = (cost.iter().min().unwrap(), cost.iter().max().unwrap());
        assert!(hi - lo <= 20, "{pieces} pieces: {cost:?}");
    }
    // More pieces than items: one item each.
    assert_eq!(balanced_split(2, 8, |_| 0, |a, b| (b - a) as u64).len(), 2);
}

#[test]
fn improving_a_tour_never_lengthens_it_and_keeps_its_cells() {
    let env = map("examples/high80low20complex.env");
    let footprint = env.footprint();
    let targets: Vec<_> = footprint.positions().iter().copied().step_by(7).collect();
    let length = |t: &[(i32, i32)]| t.windows(2).map(|w| octile(w[0], w[1])).sum::<Time>();
    let mut tour = nearest_neighbour_tour(footprint, footprint.default_start(), &targets);
    tour.insert(0, footprint.default_start());
    let before = length(&tour);
    let mut improved = tour.clone();
    improve_open_tour(&mut improved, &mut |a, b| octile(a, b));
    assert!(length(&improved) <= before);
    assert!(
        length(&improved) < before,
        "a nearest-neighbour tour this long can be improved"
    );
    assert_eq!(improved[0], tour[0]);
    let (mut a, mut b) = (tour, improved);
    a.sort_unstable();
    b.sort_unstable();
    assert_eq!(a, b);
}

#[test]
fn lsp_command_sequence_is_only_ground_moves_and_hsfp_changes_altitude_twice_per_drone() {
    let env = map("examples/8.env");
    let lsp = run(&env, "lsp", 3, 0.0);
    assert!(
        lsp.history
            .iter()
            .flat_map(|h| &h.commands)
            .all(|(_, a)| !matches!(a, Action::MoveVertical(_) | Action::Hover))
    );
    let hsfp = run(&env, "hsfp", 1, 0.0);
    let vertical = commands(&hsfp)
        .iter()
        .filter(|c| *c == "Ascend" || *c == "Descend")
        .count();
    assert_eq!(vertical, 2);
}

// ---- The full table (ignored: run in release) ----

/// Mean coverage time, mean ratio to the lower bound and completed count over the 99 valid
/// nominal maps, for 1, 3 and 8 drones, with dropout 0 and 0.0005; and the wall time of each
/// 99-map batch (sequential, in this process).
#[test]
#[ignore]
fn nominal_table() {
    let dir = datasets().join("nominal");
    let mut names: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "env"))
        .filter(|p| !p.ends_with("testMixed6.env"))
        .collect();
    names.sort();
    assert_eq!(names.len(), 99);
    let envs: Vec<Arc<Environment>> = names
        .iter()
        .map(|p| Arc::new(env_file::read(p).unwrap()))
        .collect();
    println!(
        "| policy | drones | dropout | completed | mean time | mean time / lower bound | batch wall s |"
    );
    println!("|---|---|---|---|---|---|---|");
    let all = Instant::now();
    for policy in POLICIES {
        for dropout in [0.0, 0.0005] {
            for drones in [1, 3, 8] {
                let started = Instant::now();
                let outcomes: Vec<Outcome> = envs
                    .iter()
                    .map(|env| run(env, policy, drones, dropout))
                    .collect();
                let wall = started.elapsed().as_secs_f64();
                let done: Vec<(usize, &Outcome)> = outcomes
                    .iter()
                    .enumerate()
                    .filter(|(_, o)| o.completed)
                    .collect();
                let mean = done.iter().map(|(_, o)| o.time as f64).sum::<f64>() / done.len() as f64;
                let ratio = done
                    .iter()
                    .map(|&(i, o)| {
                        let env = &envs[i];
                        let bound =
                            lower_bound(env, env.footprint().default_start(), drones).value();
                        o.time as f64 / bound as f64
                    })
                    .sum::<f64>()
                    / done.len() as f64;
                println!(
                    "| {policy} | {drones} | {dropout} | {}/{} | {mean:.0} | {ratio:.3} | {wall:.3} |",
                    done.len(),
                    outcomes.len()
                );
            }
        }
    }
    println!("total wall time {:.2} s", all.elapsed().as_secs_f64());
}
