//! The spanning-tree family (thesis section 1.1): `stc`, `mstc` and `mfc` cover every valid
//! map with any number of drones, failing or not, at the exact times a hand-worked tour gives on
//! small maps.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use oprc::formats::env_file::parse;
use oprc::policy::{PolicyContext, PolicySpec, build};
use oprc::world::{Drone, Environment, Failure, Outcome, Scenario, ScenarioConfig, Stepping};

const FAMILY: [&str; 3] = ["stc", "mstc", "mfc"];
const FAMILY_HIGH: [&str; 3] = ["stc@high", "mstc@high", "mfc@high"];

fn dataset(path: &str) -> PathBuf {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("environments/oprc_env");
    assert!(
        root.is_dir(),
        "the bundled datasets {} are missing",
        root.display()
    );
    root.join(path)
}

fn load(path: &Path) -> Arc<Environment> {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    Arc::new(parse(&text).unwrap_or_else(|e| panic!("{}: {e}", path.display())))
}

/// A policy of the family; `name@high` sets `altitude=high`.
fn spec(policy: &str) -> PolicySpec {
    match policy.split_once('@') {
        Some((name, altitude)) => {
            let mut spec = PolicySpec::named(name);
            spec.params.insert("altitude".into(), altitude.into());
            spec
        }
        None => PolicySpec::named(policy),
    }
}

fn run_with(env: &Arc<Environment>, policy: &str, config: &ScenarioConfig) -> Outcome {
    let ctx = PolicyContext::new(config.drones, config.seed);
    let policy = build(&spec(policy), &ctx).unwrap();
    Scenario::new(Arc::clone(env), policy, config)
        .unwrap()
        .run()
        .0
}

fn run(env: &Arc<Environment>, policy: &str, drones: u32) -> Outcome {
    let config = ScenarioConfig {
        drones,
        ..ScenarioConfig::default()
    };
    run_with(env, policy, &config)
}

fn map(text: &str) -> Arc<Environment> {
    Arc::new(parse(text).unwrap())
}

fn example_maps() -> Vec<PathBuf> {
    let mut maps: Vec<PathBuf> = std::fs::read_dir(dataset("examples"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "env"))
        .collect();
    maps.sort();
    maps
}

#[test]
fn one_drone_circumnavigates_a_four_by_four_square_visiting_each_cell_once_in_150_steps() {
    // Four whole blocks: the loop visits the 16 cells once each, 15 side steps of 10.
    let square = map("LLLL\nLLLL\nLLLL\nLLLL\n");
    for policy in FAMILY {
        let outcome = run(&square, policy, 1);
        assert!(outcome.completed, "{policy}");
        assert_eq!(outcome.time, 150, "{policy}");
        assert_eq!(outcome.decisions, 15, "{policy}: one move per new cell");
        assert_eq!(outcome.rejected, 0, "{policy}");
    }
}

#[test]
fn two_stc_drones_fly_the_loop_both_ways_and_meet_at_the_far_end() {
    // The 2×4 loop (0,0) E E E N W W W: forward and backward meet at (3, 1) after 4 moves.
    let strip = map("LLLL\nLLLL\n");
    assert_eq!(run(&strip, "stc", 1).time, 70);
    assert_eq!(run(&strip, "stc", 2).time, 40);
}

#[test]
fn partial_blocks_still_give_one_visit_per_cell_on_the_thesis_maps() {
    // 4.env is 3×3 (no whole blocks on one side) and 11.env a 1×7 strip: the loop still visits
    // each cell once, the Low Sweep's 80 and 60 steps (thesis figures 3.1 and 3.5).
    for policy in FAMILY {
        assert_eq!(
            run(&load(&dataset("examples/4.env")), policy, 1).time,
            80,
            "{policy}"
        );
        assert_eq!(
            run(&load(&dataset("examples/11.env")), policy, 1).time,
            60,
            "{policy}"
        );
    }
}

#[test]
fn a_corner_only_link_between_blocks_is_crossed_diagonally() {
    // Two 2×2 squares touching at one corner: no side-neighbour blocks join them, a connector
    // block does. The loop covers (1,0) and (1,1), crosses NE, circles the far square E N W,
    // and, being a loop, comes back over the corner (S, SW, both covered) to (0,1) with W:
    // 7 side steps and 2 diagonals.
    let corner = map("LL\nLL\n  LL\n  LL\n");
    for policy in FAMILY {
        let outcome = run(&corner, policy, 1);
        assert!(outcome.completed, "{policy}");
        assert_eq!(outcome.time, 7 * 10 + 2 * 14, "{policy}");
    }
}

#[test]
fn every_example_map_is_covered_by_1_3_and_8_drones_with_and_without_dropout() {
    for path in example_maps() {
        let env = load(&path);
        for policy in FAMILY.iter().chain(&FAMILY_HIGH) {
            for drones in [1, 3, 8] {
                for dropout in [0.0, 0.0005, 0.01] {
                    let config = ScenarioConfig {
                        drones,
                        dropout,
                        seed: 3,
                        ..ScenarioConfig::default()
                    };
                    let outcome = run_with(&env, policy, &config);
                    assert!(
                        outcome.completed,
                        "{} {policy} {drones} drones dropout {dropout}",
                        path.display()
                    );
                    assert_eq!(outcome.rejected, 0, "{} {policy}", path.display());
                }
            }
        }
    }
}

#[test]
fn stc_with_more_drones_is_never_slower_than_with_one() {
    for path in example_maps() {
        let env = load(&path);
        let one = run(&env, "stc", 1).time;
        for drones in [2, 3, 8] {
            assert!(
                run(&env, "stc", drones).time <= one,
                "{} with {drones} drones",
                path.display()
            );
        }
    }
}

#[test]
fn more_drones_finish_sooner_on_a_nominal_map() {
    let env = load(&dataset("nominal/testMixed1.env"));
    for policy in ["mstc", "mfc"] {
        let times: Vec<u64> = [1, 3, 8]
            .iter()
            .map(|&d| run(&env, policy, d).time)
            .collect();
        assert!(
            times[0] > times[1] && times[1] > times[2],
            "{policy}: {times:?}"
        );
        assert!(
            times[1] * 2 < times[0],
            "{policy}: three drones take well under half the time of one: {times:?}"
        );
    }
    let stc: Vec<u64> = [1, 2].iter().map(|&d| run(&env, "stc", d).time).collect();
    assert!(stc[1] * 10 < stc[0] * 6, "stc: {stc:?}");
}

#[test]
fn event_driven_and_step_by_step_runs_agree_with_dropout() {
    let maps = [
        dataset("examples/8.env"),
        dataset("examples/7.env"),
        dataset("nominal/testMixed1.env"),
    ];
    for path in maps {
        let env = load(&path);
        for policy in FAMILY.iter().chain(&FAMILY_HIGH) {
            let config = |stepping| ScenarioConfig {
                drones: 4,
                dropout: 0.002,
                seed: 11,
                scheduled_failures: vec![Failure {
                    t: 95,
                    drone: Drone(3),
                }],
                stepping,
                ..ScenarioConfig::default()
            };
            let fast = run_with(&env, policy, &config(Stepping::EventDriven));
            let slow = run_with(&env, policy, &config(Stepping::EveryStep));
            assert_eq!(fast, slow, "{} {policy}", path.display());
            assert!(fast.completed && !fast.failures.is_empty());
        }
    }
}

#[test]
fn scheduled_failures_are_taken_over_and_coverage_completes() {
    let env = load(&dataset("nominal/testMixed1.env"));
    for policy in FAMILY {
        for drones in [3, 8] {
            let failures = (2..=drones)
                .map(|d| Failure {
                    t: 100 * u64::from(d),
                    drone: Drone(d),
                })
                .collect();
            let config = ScenarioConfig {
                drones,
                scheduled_failures: failures,
                ..ScenarioConfig::default()
            };
            let outcome = run_with(&env, policy, &config);
            assert!(outcome.completed, "{policy} {drones}");
            assert_eq!(outcome.failures.len(), drones as usize - 1);
            // The last drone covers everything left, so it is slower than no failure at all.
            assert!(outcome.time > run(&env, policy, drones).time, "{policy}");
        }
    }
}

#[test]
fn a_failed_mstc_drone_hands_its_segment_to_another() {
    // Drone 2 fails at once on the 4×4 square: drones 1 and 3 still cover all 16 cells.
    let square = map("LLLL\nLLLL\nLLLL\nLLLL\n");
    for policy in ["mstc", "mfc"] {
        let config = ScenarioConfig {
            drones: 3,
            scheduled_failures: vec![Failure {
                t: 1,
                drone: Drone(2),
            }],
            ..ScenarioConfig::default()
        };
        let outcome = run_with(&square, policy, &config);
        assert!(outcome.completed, "{policy}");
        assert!(outcome.time > run(&square, policy, 3).time, "{policy}");
    }
}

#[test]
fn rebalancing_is_a_parameter_and_the_plain_algorithms_still_cover() {
    let env = load(&dataset("nominal/testMixed1.env"));
    let ctx = PolicyContext::new(8, 0);
    let config = ScenarioConfig {
        drones: 8,
        dropout: 0.0005,
        ..ScenarioConfig::default()
    };
    for policy in ["mstc", "mfc"] {
        let mut spec = PolicySpec::named(policy);
        spec.params.insert("rebalance".into(), false.into());
        let plain = build(&spec, &ctx).unwrap();
        let outcome = Scenario::new(Arc::clone(&env), plain, &config)
            .unwrap()
            .run()
            .0;
        assert!(outcome.completed, "{policy}");
        spec.params.insert("rebalance".into(), "yes".into());
        assert!(build(&spec, &ctx).is_err(), "{policy}");
    }
    for policy in FAMILY {
        let mut spec = PolicySpec::named(policy);
        spec.params.insert("altitude".into(), "middle".into());
        let err = build(&spec, &ctx).err().expect("refused").to_string();
        assert_eq!(
            err,
            format!("policy '{policy}' parameter 'altitude' must be low or high, not \"middle\"")
        );
    }
}

#[test]
fn cleanup_plans_afresh_for_the_next_map() {
    use oprc::world::WorldState;
    let first = load(&dataset("examples/8.env"));
    let second = load(&dataset("examples/7.env"));
    let config = ScenarioConfig {
        drones: 3,
        ..ScenarioConfig::default()
    };
    let ctx = PolicyContext::new(3, 0);
    for policy in FAMILY {
        let built = build(&PolicySpec::named(policy), &ctx).unwrap();
        let (_, mut carried) = Scenario::new(Arc::clone(&first), built, &config)
            .unwrap()
            .run();
        let start = second.footprint().default_start();
        carried.cleanup(&WorldState::new(Arc::clone(&second), start, 3).view(0));
        let (again, _) = Scenario::new(Arc::clone(&second), carried, &config)
            .unwrap()
            .run();
        assert_eq!(again, run(&second, policy, 3), "{policy}");
    }
}

#[test]
fn at_high_one_drone_gives_the_high_sweep_first_figures() {
    // 4.env: Ascend, NE over the centre, Descend onto the Close centre: 34 steps. 11.env (a
    // 1×7 strip, Close but for one cell): the High pass sees it all in 3 + 3 moves, then the
    // drone comes back at Low over the six Close cells: 130 steps (thesis figure 3.5).
    for policy in FAMILY_HIGH {
        assert_eq!(
            run(&load(&dataset("examples/4.env")), policy, 1).time,
            34,
            "{policy}"
        );
        assert_eq!(
            run(&load(&dataset("examples/11.env")), policy, 1).time,
            130,
            "{policy}"
        );
    }
}

#[test]
fn at_high_an_all_far_map_needs_no_low_visit() {
    // 9×9 Far cells are nine 3×3 squares: Ascend, NE to the first centre, then 8 hops of three
    // side steps between centres, and nothing is left for Low.
    let far = map(&"LLLLLLLLL\n".repeat(9));
    for policy in FAMILY_HIGH {
        let outcome = run(&far, policy, 1);
        assert_eq!(outcome.time, 10 + 14 + 8 * 30, "{policy}");
        assert_eq!(outcome.decisions, 2 + 8 * 3, "{policy}");
    }
}

#[test]
fn at_high_failed_and_idle_drones_still_leave_nothing_uncovered() {
    let env = load(&dataset("nominal/testMixed1.env"));
    for policy in FAMILY_HIGH {
        for seed in 0..3 {
            let config = ScenarioConfig {
                drones: 8,
                dropout: 0.0005,
                seed,
                ..ScenarioConfig::default()
            };
            assert!(
                run_with(&env, policy, &config).completed,
                "{policy} seed {seed}"
            );
        }
    }
}
