//! The `online` policy: it completes the thesis maps and the oprc_env nominal maps with 1, 3
//! and 8 drones, with failures and dropout, deterministically, without rejected commands, and
//! with the same results whether the engine skips quiet steps or not.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use oprc::bound::lower_bound;
use oprc::formats::env_file::parse;
use oprc::policy::{PolicyContext, PolicySpec, build};
use oprc::world::{
    DetailReq, Drone, Environment, Failure, Outcome, Scenario, ScenarioConfig, Stepping,
};

fn load(path: &Path) -> Arc<Environment> {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    Arc::new(parse(&text).unwrap())
}

fn nominal(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("environments/oprc_env/nominal")
        .join(name)
}

fn thesis_maps() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("environments");
    let mut maps: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "env"))
        .collect();
    maps.sort();
    assert!(maps.len() >= 6);
    maps
}

/// A fixed sample of nominal maps: dense, sparse and clustered ones.
const SAMPLE: [&str; 10] = [
    "testMixed1.env",
    "testMixed2.env",
    "testMixed7.env",
    "testMixed15.env",
    "testMixed23.env",
    "testMixed38.env",
    "testMixed44.env",
    "testMixed59.env",
    "testMixed71.env",
    "testMixed90.env",
];

fn run(env: &Arc<Environment>, config: &ScenarioConfig) -> Outcome {
    run_policy(env, config, PolicySpec::named("online"))
}

fn run_policy(env: &Arc<Environment>, config: &ScenarioConfig, spec: PolicySpec) -> Outcome {
    let ctx = PolicyContext::new(config.drones, config.seed);
    let policy = build(&spec, &ctx).unwrap();
    Scenario::new(env.clone(), policy, config).unwrap().run().0
}

/// `online` with the hand-over to the spanning tree on dense maps turned off.
fn lanes_only() -> PolicySpec {
    let mut spec = PolicySpec::named("online");
    spec.params.insert("dense_percent".into(), 101.into());
    spec
}

fn config(drones: u32) -> ScenarioConfig {
    ScenarioConfig {
        drones,
        ..ScenarioConfig::default()
    }
}

fn fail(drone: u32, t: u64) -> Failure {
    Failure {
        t,
        drone: Drone(drone),
    }
}

fn assert_covers(name: &str, env: &Arc<Environment>, config: &ScenarioConfig) -> Outcome {
    let outcome = run(env, config);
    assert!(outcome.completed, "{name} with {config:?}");
    assert_eq!(outcome.rejected, 0, "{name} with {config:?}");
    let start = env.footprint().default_start();
    let bound = lower_bound(env, start, config.drones).value();
    assert!(
        outcome.time >= bound,
        "{name}: {} < bound {bound}",
        outcome.time
    );
    outcome
}

#[test]
fn online_covers_every_thesis_map_with_one_three_and_eight_drones() {
    for path in thesis_maps() {
        let env = load(&path);
        let name = path.display().to_string();
        for drones in [1, 3, 8] {
            assert_covers(&name, &env, &config(drones));
            let dropout = ScenarioConfig {
                dropout: 0.05,
                ..config(drones)
            };
            assert_covers(&name, &env, &dropout);
        }
    }
}

#[test]
fn online_covers_nominal_maps_with_failures_and_dropout() {
    for name in SAMPLE {
        let env = load(&nominal(name));
        for drones in [1, 3, 8] {
            assert_covers(name, &env, &config(drones));
            for seed in [0, 1] {
                let dropout = ScenarioConfig {
                    dropout: 0.0005,
                    seed,
                    ..config(drones)
                };
                assert_covers(name, &env, &dropout);
            }
        }
        let scheduled = ScenarioConfig {
            scheduled_failures: vec![fail(2, 100), fail(3, 500)],
            ..config(3)
        };
        let failed = assert_covers(name, &env, &scheduled);
        assert_eq!(failed.failures.len(), 2);
        let eight = ScenarioConfig {
            scheduled_failures: (2..=8).map(|d| fail(d, 50 * u64::from(d))).collect(),
            ..config(8)
        };
        assert_eq!(assert_covers(name, &env, &eight).failures.len(), 7);
    }
}

#[test]
fn online_gives_the_same_outcome_stepping_every_step() {
    for name in ["testMixed2.env", "testMixed15.env", "testMixed44.env"] {
        let env = load(&nominal(name));
        for seed in [0, 3] {
            let event = ScenarioConfig {
                dropout: 0.0005,
                seed,
                scheduled_failures: vec![fail(1, 300)],
                ..config(3)
            };
            let every = ScenarioConfig {
                stepping: Stepping::EveryStep,
                ..event.clone()
            };
            assert_eq!(run(&env, &event), run(&env, &every), "{name} seed {seed}");
        }
    }
}

#[test]
fn online_is_deterministic() {
    let env = load(&nominal("testMixed7.env"));
    let config = ScenarioConfig {
        dropout: 0.001,
        seed: 9,
        ..config(3)
    };
    assert_eq!(run(&env, &config), run(&env, &config));
}

/// A change detector, not a behaviour: the total coverage time of the sample with three
/// drones as the policy flies today. Any change of `online`'s behaviour shows here; update
/// the figure deliberately, saying why in the commit.
#[test]
fn change_detector_online_three_drone_total_on_the_sample() {
    let total: u64 = SAMPLE
        .iter()
        .map(|name| run(&load(&nominal(name)), &config(3)).time)
        .sum();
    assert_eq!(total, 32660);
}

/// A change detector, not a behaviour: coverage times on the maps the behaviour tests below
/// use, as the policy flies today (with and without the options they turn off). On
/// testMixed53 the chained walk leaves drone 2's piece ending in rows beside the end of drone
/// 1's, which the run-time hand-over gives to drone 1 (its choice is tested in
/// `hand_over`'s unit tests). Update deliberately.
#[test]
fn change_detector_online_times_on_named_maps() {
    let time =
        |name: &str, spec: PolicySpec| run_policy(&load(&nominal(name)), &config(3), spec).time;
    let online = || PolicySpec::named("online");
    let mut no_groups = online();
    no_groups.params.insert("isolated_percent".into(), 0.into());
    assert_eq!(time("testMixed53.env", online()), 2996);
    assert_eq!(time("testMixed10.env", online()), 4358);
    assert_eq!(time("testMixed10.env", lanes_only()), 5454);
    assert_eq!(time("testMixed33.env", online()), 3800);
    assert_eq!(time("testMixed33.env", lanes_only()), 4974);
    assert_eq!(time("testMixed29.env", online()), 1984);
    assert_eq!(time("testMixed29.env", PolicySpec::named("mstc")), 3300);
    assert_eq!(time("testMixed44.env", online()), 1688);
    assert_eq!(time("testMixed44.env", no_groups), 1868);
}

/// On a dense map whose start is Close, `online` sweeps the `mstc` tree from the first step
/// and the sample only confirms it: the same coverage times as `mstc`, where its lanes alone
/// are slower.
#[test]
fn online_sweeps_a_dense_map_with_a_close_start_as_mstc_does() {
    let env = load(&nominal("testMixed10.env"));
    for drones in [1, 3, 8] {
        let mstc = run_policy(&env, &config(drones), PolicySpec::named("mstc"));
        assert_eq!(
            run(&env, &config(drones)).time,
            mstc.time,
            "{drones} drones"
        );
    }
    let lanes = run_policy(&env, &config(3), lanes_only());
    assert!(lanes.completed);
    assert!(lanes.time > run(&env, &config(3)).time);
}

/// A dense map whose start is Far begins with the lanes and turns to the tree as soon as the
/// cells known (at least 9, a High view's worth) are `dense_percent` Close, planned from where
/// the drones then are: sooner than the lanes alone. A sparse map whose start is Close begins
/// with the tree and turns to the lanes once its first cells are plainly sparse: sooner than
/// the tree alone.
#[test]
fn online_changes_course_when_the_first_cells_contradict_the_start() {
    let dense = load(&nominal("testMixed33.env"));
    let start_detail = |env: &Environment| {
        env.patch(env.footprint().default_start())
            .map(|p| p.detail())
    };
    assert_eq!(start_detail(&dense), Some(DetailReq::Far));
    let online = run(&dense, &config(3));
    let lanes = run_policy(&dense, &config(3), lanes_only());
    assert!(online.completed && lanes.completed);
    assert!(
        online.time < lanes.time,
        "{} against {}",
        online.time,
        lanes.time
    );
    let sparse = load(&nominal("testMixed29.env"));
    assert_eq!(start_detail(&sparse), Some(DetailReq::Close));
    let online = run(&sparse, &config(3));
    let tree = run_policy(&sparse, &config(3), PolicySpec::named("mstc"));
    assert!(online.completed && tree.completed);
    assert!(
        online.time < tree.time,
        "{} against {}",
        online.time,
        tree.time
    );
}

/// A coast whose start lies on its Close side: the cells round the start say dense and the
/// tree begins, but as the cells known double the judgement is taken up again on all of them,
/// and the wide Far side, seen by the drones whose tree segments lie there, turns the team to
/// the lanes: well under the tree alone (`mstc`), which sweeps the Far side Low too.
#[test]
fn online_turns_to_the_lanes_when_a_close_start_proves_a_coast() {
    let env = suite_map("coast/sparse-close-start/map-0000.env");
    let start = env
        .patch(env.footprint().default_start())
        .map(|p| p.detail());
    assert_eq!(start, Some(DetailReq::Close));
    assert_online_beats_by_a_fifth(&env, PolicySpec::named("mstc"));
}

/// A building (walls out of bounds, 37 % Close, a Far start): too sparse for the first
/// judgement, but its walls cut the lanes into short rows and long jumps, and once the cells
/// known have doubled a few times the review finds a spanning tree of the cells left clearly
/// cheaper than the lanes' estimate and turns to it: well under the lanes alone.
#[test]
fn online_turns_to_the_tree_where_walls_cut_the_lanes_short() {
    let env = suite_map("building/small/map-0003.env");
    assert_online_beats_by_a_fifth(&env, lanes_only());
}

fn suite_map(name: &str) -> Arc<Environment> {
    load(
        &Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("environments/suite")
            .join(name),
    )
}

/// With 3 drones, `online` takes under four fifths of `other`'s time on `env`.
fn assert_online_beats_by_a_fifth(env: &Arc<Environment>, other: PolicySpec) {
    let online = run(env, &config(3));
    let other = run_policy(env, &config(3), other);
    assert!(online.completed && other.completed);
    assert!(
        10 * online.time < 8 * other.time,
        "{} against {}",
        online.time,
        other.time
    );
}

/// On a clustered map (testMixed44: 59 Close cells of 892 in small groups far apart),
/// covering lone groups on the spot saves most of the tour's travel (`isolated_percent` 0
/// turns only the groups off: single cells the tour would detour for are still covered).
#[test]
fn online_covers_lone_close_groups_on_the_spot_unless_told_not_to() {
    let env = load(&nominal("testMixed44.env"));
    let with = run(&env, &config(3));
    let mut never = PolicySpec::named("online");
    never.params.insert("isolated_percent".into(), 0.into());
    let without = run_policy(&env, &config(3), never);
    assert!(with.completed && without.completed);
    assert!(
        with.time < without.time,
        "{} against {}",
        with.time,
        without.time
    );
}

#[test]
fn online_plans_afresh_after_cleanup_for_the_next_map() {
    use oprc::world::WorldState;
    let first = load(&nominal("testMixed2.env"));
    let second = load(&nominal("testMixed15.env"));
    let ctx = PolicyContext::new(3, 0);
    let policy = build(&PolicySpec::named("online"), &ctx).unwrap();
    let (done, mut policy) = Scenario::new(first, policy, &config(3)).unwrap().run();
    assert!(done.completed);
    let start = second.footprint().default_start();
    policy.cleanup(&WorldState::new(second.clone(), start, 3).view(0));
    let (carried, _) = Scenario::new(second.clone(), policy, &config(3))
        .unwrap()
        .run();
    assert_eq!(
        carried,
        run(&second, &config(3)),
        "nothing carries over between maps"
    );
}
